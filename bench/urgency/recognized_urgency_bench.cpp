// Benchmarks of U_r (docs/model.md U4–U8), mirroring
// tests/urgency/recognized_urgency_test.cpp:
// - BM_UrgencyRecognized/{sundials,ref}/1: the crossing case (UAV along +x at
//   2 m/s, pedestrian crossing at 1.2 m/s, meeting at t = 1.5 s, P_o = 0.01·I,
//   t_o = 0), one obstacle per iteration;
// - BM_UrgencyRecognized/{sundials,ref}/2: SPEC's standard problem, a curved
//   3 s trajectory of 20 control points and 2 tracked obstacles.
// Serial (one solver per call), so no thread suffix.
// Counter evaluations/s (obstacles integrated per second); the time per
// iteration divided by the size is the time per obstacle.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "common/bench_util.hpp"
#include "spot/recognized_urgency.hpp"

namespace {

spot::UniformBSpline straight_x(double speed) {
  std::vector<Eigen::Vector3d> q;
  const double ts = 0.25;
  for (int i = 0; i < 15; ++i) q.emplace_back((i - 1) * speed * ts, 0.0, 1.5);
  return spot::UniformBSpline(q, ts);
}

// 20 control points, knot span 3/17 s (duration 3 s), a gentle S-curve.
spot::UniformBSpline s_curve() {
  std::vector<Eigen::Vector3d> q;
  const double ts = 3.0 / 17.0;
  for (int i = 0; i < 20; ++i) {
    const double x = (i - 1) * 2.0 * ts;
    q.emplace_back(x, 0.8 * std::sin(0.5 * x), 1.5);
  }
  return spot::UniformBSpline(q, ts);
}

spot::RecognizedObstacle obstacle(double x, double y, double vx, double vy, double cov,
                                  double age) {
  spot::RecognizedObstacle o;
  o.x = x;
  o.y = y;
  o.vx = vx;
  o.vy = vy;
  o.cov_xx = o.cov_yy = cov;
  o.age_s = age;
  return o;
}

void set_counters(benchmark::State& state, std::size_t obstacles) {
  state.counters["evaluations/s"] =
      benchmark::Counter(static_cast<double>(obstacles) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}

void BM_CrossingSundials(benchmark::State& state) {
  const spot::UniformBSpline trajectory = straight_x(2.0);
  const spot::RecognizedObstacle o = obstacle(3.0, -1.8, 0.0, 1.2, 0.01, 0.0);
  spot::RecognizedUrgency urgency;
  for (auto _ : state) benchmark::DoNotOptimize(urgency.evaluate(trajectory, o));
  set_counters(state, 1);
  state.counters["steps"] = static_cast<double>(urgency.last_stats().steps);
  state.counters["rhs_evals"] = static_cast<double>(urgency.last_stats().rhs_evaluations);
}

void BM_CrossingReference(benchmark::State& state) {
  const spot::UniformBSpline trajectory = straight_x(2.0);
  const spot::RecognizedObstacle o = obstacle(3.0, -1.8, 0.0, 1.2, 0.01, 0.0);
  for (auto _ : state) benchmark::DoNotOptimize(spot::recognized_urgency_reference(trajectory, o));
  set_counters(state, 1);
}

void BM_StandardSundials(benchmark::State& state) {
  const spot::UniformBSpline trajectory = s_curve();
  const std::vector<spot::RecognizedObstacle> obstacles = {
      obstacle(4.0, -2.0, 0.0, 1.5, 0.02, 0.0), obstacle(2.0, 3.0, 0.5, -0.8, 0.05, 1.0)};
  std::vector<double> out(obstacles.size());
  spot::RecognizedUrgency urgency;
  for (auto _ : state) {
    urgency.evaluate(trajectory, obstacles, {}, out);
    benchmark::DoNotOptimize(out.data());
  }
  set_counters(state, obstacles.size());
  state.counters["steps"] = static_cast<double>(urgency.last_stats().steps);
}

void BM_StandardReference(benchmark::State& state) {
  const spot::UniformBSpline trajectory = s_curve();
  const std::vector<spot::RecognizedObstacle> obstacles = {
      obstacle(4.0, -2.0, 0.0, 1.5, 0.02, 0.0), obstacle(2.0, 3.0, 0.5, -0.8, 0.05, 1.0)};
  for (auto _ : state) {
    double sum = 0.0;
    for (const auto& o : obstacles) sum += spot::recognized_urgency_reference(trajectory, o);
    benchmark::DoNotOptimize(sum);
  }
  set_counters(state, obstacles.size());
}

const bool kRegistered = [] {
  using spot::bench::name;
  benchmark::RegisterBenchmark(name("UrgencyRecognized", "sundials", 1).c_str(),
                               BM_CrossingSundials)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark(name("UrgencyRecognized", "ref", 1).c_str(), BM_CrossingReference)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark(name("UrgencyRecognized", "sundials", 2).c_str(),
                               BM_StandardSundials)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark(name("UrgencyRecognized", "ref", 2).c_str(), BM_StandardReference)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  return true;
}();

}  // namespace

// Benchmark of the recognized-obstacle tracker (docs/model.md K1–K7),
// mirroring tests/planner/tracker_test.cpp:
//   BM_TrackerUpdate/kalman/8 — one 30 Hz frame with 8 tracked pedestrians and
//     8 detections (σ 0.05 m noise, order rotated every frame): predict, gate,
//     associate, update, then obstacles(t). Counter: frames/s.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "bench/common/bench_util.hpp"
#include "spot/tracker.hpp"

namespace {

void BM_TrackerUpdate(benchmark::State& state, int n) {
  constexpr double kFrame = 1.0 / 30.0;
  constexpr int kTable = 1024;
  // Pedestrians 2 m apart on a line, walking in different directions at
  // 0.8–1.4 m/s.
  std::vector<double> x0(n), y0(n), vx(n), vy(n);
  for (int p = 0; p < n; ++p) {
    const double heading = 0.7 * p, speed = 0.8 + 0.6 * (p % 4) / 3.0;
    x0[p] = 2.0 * p;
    y0[p] = 0.0;
    vx[p] = speed * std::cos(heading);
    vy[p] = speed * std::sin(heading);
  }
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<double> noise_x(static_cast<std::size_t>(kTable) * n), noise_y(noise_x.size());
  for (auto& v : noise_x) v = noise(rng);
  for (auto& v : noise_y) v = noise(rng);
  std::vector<int> order(n);
  for (int p = 0; p < n; ++p) order[p] = p;
  std::vector<spot::Detection> detections(n);
  spot::Tracker tracker;
  // Everything visible: the replace rule is evaluated but never fires.
  const spot::VisibilityPredicate visible = [](double, double) { return true; };
  long frame = 0;
  auto step = [&] {
    const double t = frame * kFrame;
    const std::size_t row = static_cast<std::size_t>(frame % kTable) * n;
    std::rotate(order.begin(), order.begin() + 1, order.end());
    for (int k = 0; k < n; ++k) {
      const int p = order[k];
      detections[k].x = x0[p] + vx[p] * t + noise_x[row + p];
      detections[k].y = y0[p] + vy[p] * t + noise_y[row + p];
    }
    tracker.update(t, detections, visible);
    benchmark::DoNotOptimize(tracker.obstacles(t).data());
    ++frame;
  };
  for (int k = 0; k < 30; ++k) step();  // tracks established
  for (auto _ : state) step();
  if (tracker.size() != static_cast<std::size_t>(n)) state.SkipWithError("lost a track");
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

int register_all() {
  constexpr int n = 8;
  benchmark::RegisterBenchmark(spot::bench::name("TrackerUpdate", "kalman", n).c_str(),
                               BM_TrackerUpdate, n)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  return 0;
}
const int registered = register_all();

}  // namespace

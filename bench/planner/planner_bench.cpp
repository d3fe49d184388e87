// Benchmark of the whole planner loop (docs/model.md §5, SPEC 3.4) on the
// SPEC 6 standard scene, mirroring tests/planner/planner_test.cpp:
//   BM_PlannerCycle/spot/{200,400,1000}/threads:{1,2} — one replan cycle of
//     spot::Planner (default PlannerParams: SPOT, λ_v = 0.25, sector-urgency
//     camera yaw, U_p over T = 3 s, r_s = 6 m, HFOV 87°, range 6 m) with
//     window_size = size·0.1 m (20, 40, 100 m), in steady state.
// Scene: a corridor 8 m wide along +x with 1 m pillars alternating left and
// right every 5 m (a slalom), two pedestrians (dynamic cylinders) walking
// across it ahead of the UAV, a tools::BoxWorld rendered at 30 Hz into
// 160×90 depth images with detections of the cylinders (as
// tools/common/flight.cc does). The UAV follows the planned trajectory
// exactly (up to 2 m/s) and the camera servo turns toward the planner's yaw
// target at ω_max.
// Protocol: 3 s of simulated flight as warm-up; then every benchmark
// iteration advances simulated time by one replan period (80 ms), renders
// the 2–3 frames of that period (not timed) and times one Planner::step()
// with them, which replans (request_replan() makes sure of it). Fixed
// iteration count (kCycles, ~16 s of flight), manual timing of step() only;
// the OpenMP thread count is set with omp_set_num_threads (not
// benchmark's ->Threads()).
// Counters: mean wall time of each stage from PlannerOutput::times
// (<stage>_us), the median and p99 of the cycle time over the iterations
// (median_us, p99_us; the reported time is the mean), the
// share of cycles whose new trajectory passed the safety check (replanned),
// the mean optimizer iterations per cycle (opt_iterations) and the mean
// OpenMP threads a cycle ran with (threads: below the asked count when the
// planner's LoadGovernor saw the machine busy, PlannerParams::
// adapt_threads_to_load); the tail (p999_us, max_us: with kCycles cycles the
// p99.9 is close to the max; spot_soak's --cycles 10000 is the tail's
// measurement, docs/performance.md "Tail latency") and the mean solves and
// A* expansions per cycle (solves, guide_expansions: PlannerOutput::counters).
//   BM_PlannerCycle/spot_fixed/400/threads:2 — the same with
//     adapt_threads_to_load = false (two threads whatever the load).
//   BM_PlannerCycle/spot_visible/400 — J_v on the visible region (R4, R5)
//     with the weight and lateral setting of docs/results/vantage.md.
//   BM_PlannerCycle/{spot_star,ego}/400 — the same flight with λ_v = 0
//     (SPOT*), and with λ_v = 0 and the camera along the trajectory (the EGO
//     method of `spot eval`, tools/sim/trial.cc method_params): the cost of
//     J_v, and of sensing altogether, as ratios to the spot row of one run.
// The loop allocates nothing besides what the library does (buffers are
// sized during warm-up; BoxWorld::render reuses its vectors).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <utility>
#include <vector>

#include "bench/common/bench_util.hpp"
#include "spot/angle.hpp"
#include "spot/planner.hpp"
#include "tools/common/box_world.hpp"

namespace {

// The visible region's λ_v and lateral setting (docs/results/vantage.md).
constexpr double kVisibleLambdaV = 2.0;
constexpr bool kVisibleLateral = true;

constexpr int kCycles = 200;         // timed replans per run (16 s of flight)
constexpr double kWarmup = 3.0;      // s of simulated flight before timing
constexpr double kFrameRate = 30.0;  // Hz
constexpr int kWidth = 160, kHeight = 90;
constexpr int kMaxFrames = 4;          // frames per replan period (2 or 3 at 80 ms)
constexpr double kCorridorEnd = 80.0;  // m: beyond any point the UAV reaches

spot::tools::BoxWorld slalom_world() {
  spot::tools::BoxWorld w;
  w.boxes.push_back({-10.0, -4.4, kCorridorEnd, -4.0});
  w.boxes.push_back({-10.0, 4.0, kCorridorEnd, 4.4});
  for (int k = 0; 6.0 + 5.0 * k < kCorridorEnd; ++k) {
    const double x = 6.0 + 5.0 * k, y = k % 2 == 0 ? 1.5 : -1.5;
    w.boxes.push_back({x - 0.5, y - 0.5, x + 0.5, y + 0.5});
  }
  w.dynamics.resize(2, {0.0, 0.0, 0.3});
  return w;
}

// The closed loop around the planner: perfect tracking, a yaw servo, two
// pedestrians crossing the corridor 7 m apart, re-placed ahead once passed.
class Flight {
 public:
  explicit Flight(const spot::PlannerParams& params)
      : params_(params),
        planner_(params, start_),
        world_(slalom_world()),
        intrinsics_(spot::tools::intrinsics_for_hfov(params.sensor.hfov_deg, kWidth, kHeight)) {
    for (auto& d : detections_) d.reserve(world_.dynamics.size());
    input_.goal = {1000.0, 0.0, start_.z()};
    input_.position = start_;
  }

  // Advances simulated time by one replan period and steps the planner with
  // that period's frames; returns the wall time of step() in seconds.
  double cycle() {
    // Times from integer counts, frames never later than the step.
    const double t_end = static_cast<double>(++cycle_index_) * params_.replan_period;
    int n = 0;
    while (n < kMaxFrames && static_cast<double>(frame_index_ + 1) / kFrameRate <= t_end) {
      ++frame_index_;
      render(static_cast<double>(frame_index_) / kFrameRate, n++);
    }
    time_ = t_end;
    follow(time_);
    input_.time = time_;
    input_.frames = std::span<const spot::SensorFrame>(frames_.data(), n);
    planner_.request_replan();
    const auto t0 = std::chrono::steady_clock::now();
    const spot::PlannerOutput& out = planner_.step(input_);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    output_ = &out;
    yaw_target_ = out.camera_yaw_target;
    trajectory_ = out.trajectory;
    trajectory_start_ = out.trajectory_start;
    return wall;
  }

  const spot::PlannerOutput& output() const { return *output_; }
  double time() const { return time_; }

 private:
  // UAV state at time t from the current trajectory; the servo advances.
  void follow(double t) {
    if (trajectory_ != nullptr && !trajectory_->empty()) {
      const double tl = t - trajectory_start_;
      input_.position = trajectory_->position(tl);
      input_.velocity = trajectory_->velocity(tl);
      input_.acceleration = trajectory_->acceleration(tl);
    }
    const double dt = t - servo_time_;
    servo_time_ = t;
    const double err = spot::wrap_angle(yaw_target_ - input_.camera_yaw);
    const double step = params_.servo_rate * dt;
    input_.camera_yaw = spot::wrap_angle(input_.camera_yaw + std::clamp(err, -step, step));
  }

  void animate(double t) {
    const double ux = input_.position.x();
    for (std::size_t k = 0; k < world_.dynamics.size(); ++k) {
      while (crossing_x_[k] < ux - 1.5) crossing_x_[k] += 14.0;
      world_.dynamics[k].x = crossing_x_[k];
      world_.dynamics[k].y = 3.0 * std::sin(0.4 * t + 1.7 * static_cast<double>(k));
    }
  }

  void render(double t, int n) {
    follow(t);
    animate(t);
    spot::SensorFrame& f = frames_[n];
    spot::tools::DepthFrameBuffers& b = buffers_[n];
    std::vector<spot::Detection>& det = detections_[n];
    f.time = t;
    f.camera = {input_.position.x(), input_.position.y(),
                input_.position.z() + params_.camera_height, input_.camera_yaw};
    world_.render(f.camera, intrinsics_, params_.fov.range_max, b);
    det.clear();
    for (std::size_t o = 0; o < world_.dynamics.size(); ++o) {
      if (b.dynamic_hits[o] >= 3) {
        spot::Detection d;
        d.x = b.hit_sum_x[o] / b.dynamic_hits[o];
        d.y = b.hit_sum_y[o] / b.dynamic_hits[o];
        d.radius = world_.dynamics[o].radius;
        det.push_back(d);
      }
    }
    f.depth = b.depth.data();
    f.depth_stride = kWidth;
    f.intrinsics = intrinsics_;
    f.dynamic_mask = b.dynamic_mask.data();
    f.detections = det;
  }

  spot::PlannerParams params_;
  Eigen::Vector3d start_{0.0, 0.0, 1.2};
  spot::Planner planner_;
  spot::tools::BoxWorld world_;
  spot::DepthIntrinsics intrinsics_;
  std::array<spot::tools::DepthFrameBuffers, kMaxFrames> buffers_;
  std::array<std::vector<spot::Detection>, kMaxFrames> detections_;
  std::array<spot::SensorFrame, kMaxFrames> frames_;
  std::array<double, 2> crossing_x_{8.0, 15.0};
  spot::PlannerInput input_;
  const spot::UniformBSpline* trajectory_ = nullptr;
  double trajectory_start_ = 0.0;
  double yaw_target_ = 0.0;
  double time_ = 0.0, servo_time_ = 0.0;
  long frame_index_ = 0, cycle_index_ = 0;
  const spot::PlannerOutput* output_ = nullptr;
};

// The planner configurations of the cycle rows.
enum class CycleMethod { spot, spot_visible, spot_star, ego };

void BM_PlannerCycle(benchmark::State& state, int cells, int threads, bool adapt,
                     CycleMethod method) {
  omp_set_num_threads(threads);
  spot::PlannerParams params;
  params.window_size = cells * params.resolution;
  params.adapt_threads_to_load = adapt;
  if (method == CycleMethod::spot_visible) {  // as `spot eval --jv-region visible` flies it
    params.optimizer.observation_region = spot::ObservationRegion::visible;
    params.optimizer.lambda_v = kVisibleLambdaV;
    params.optimizer.urgency_lateral = kVisibleLateral;
  }
  if (method == CycleMethod::spot_star || method == CycleMethod::ego) params.optimizer.lambda_v = 0;
  if (method == CycleMethod::ego) params.camera_policy = spot::CameraPolicy::trajectory_ahead;
  Flight flight(params);
  while (flight.time() < kWarmup) flight.cycle();
  std::vector<double> wall(static_cast<std::size_t>(state.max_iterations), 0.0);
  spot::StageTimes sum;
  long replanned = 0, opt_iterations = 0, step_threads = 0;
  long solves = 0, guide_expansions = 0;  // StepCounters (docs/performance.md "Tail latency")
  std::size_t k = 0;
  for (auto _ : state) {
    const double w = flight.cycle();
    state.SetIterationTime(w);
    if (k < wall.size()) wall[k++] = w;
    const spot::PlannerOutput& out = flight.output();
    const spot::StageTimes& t = out.times;
    for (const auto& [name, field] : spot::kStageFields) sum.*field += t.*field;
    replanned += out.status == spot::PlanStatus::replanned;
    opt_iterations += out.optimizer.iterations;
    step_threads += out.threads;
    solves += out.counters.solves;
    guide_expansions += out.counters.guide_expansions;
  }
  const double n = static_cast<double>(state.iterations());
  const auto mean_us = [&](double s) { return 1e6 * s / n; };
  for (const auto& [name, field] : spot::kStageFields) {
    state.counters[std::string(name) + "_us"] = mean_us(sum.*field);
  }
  if (k > 0) {
    state.counters["p99_us"] = 1e6 * spot::bench::quantile(wall, k, 0.99);
    // The median (the SPEC 6.2 target is on it; the reported time is the mean).
    state.counters["median_us"] = 1e6 * spot::bench::quantile(wall, k, 0.5);
    // The tail (issue #18 item 4): p99.9 and max of the cycles run.
    state.counters["p999_us"] = 1e6 * spot::bench::quantile(wall, k, 0.999);
    state.counters["max_us"] = 1e6 * *std::max_element(wall.begin(), wall.begin() + k);
  }
  state.counters["replanned"] = static_cast<double>(replanned) / n;
  state.counters["opt_iterations"] = static_cast<double>(opt_iterations) / n;
  state.counters["threads"] = static_cast<double>(step_threads) / n;
  state.counters["solves"] = static_cast<double>(solves) / n;
  state.counters["guide_expansions"] = static_cast<double>(guide_expansions) / n;
}

int register_all() {
  for (const int cells : {200, 400, 1000}) {
    for (const int threads : {1, 2}) {
      benchmark::RegisterBenchmark(
          spot::bench::name("PlannerCycle", "spot", cells, threads).c_str(), BM_PlannerCycle, cells,
          threads, true, CycleMethod::spot)
          ->Unit(benchmark::kMicrosecond)
          ->Iterations(kCycles)
          ->UseManualTime();
    }
  }
  // The same at 400² on two threads that never adapt to the load
  // (adapt_threads_to_load = false: every region waits for its second
  // thread, as before issue #18).
  benchmark::RegisterBenchmark(spot::bench::name("PlannerCycle", "spot_fixed", 400, 2).c_str(),
                               BM_PlannerCycle, 400, 2, false, CycleMethod::spot)
      ->Unit(benchmark::kMicrosecond)
      ->Iterations(kCycles)
      ->UseManualTime();
  // J_v on the visible region (docs/model.md R4, R5) at 400².
  for (const int threads : {1, 2}) {
    benchmark::RegisterBenchmark(
        spot::bench::name("PlannerCycle", "spot_visible", 400, threads).c_str(), BM_PlannerCycle,
        400, threads, true, CycleMethod::spot_visible)
        ->Unit(benchmark::kMicrosecond)
        ->Iterations(kCycles)
        ->UseManualTime();
  }
  // λ_v = 0 (SPOT*), and the EGO method, at 400².
  for (const auto& [label, method] :
       {std::pair{"spot_star", CycleMethod::spot_star}, std::pair{"ego", CycleMethod::ego}}) {
    for (const int threads : {1, 2}) {
      benchmark::RegisterBenchmark(spot::bench::name("PlannerCycle", label, 400, threads).c_str(),
                                   BM_PlannerCycle, 400, threads, true, method)
          ->Unit(benchmark::kMicrosecond)
          ->Iterations(kCycles)
          ->UseManualTime();
    }
  }
  return 0;
}
const int registered = register_all();

}  // namespace

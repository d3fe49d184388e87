// `spot profile` (SPEC §5, §6): the planner in closed loop on scenarios with
// every step's stage times (spot::StageTimes) recorded, plus two scaling
// variants on one scenario (planner threads 1 vs 2; map window 20/40/100 m =
// 200²/400²/1000² cells). Statistics per stage, and the writers of
// report.md, report.html (self-contained, plots drawn by inline JavaScript
// into SVG) and trace.json (Chrome trace-event format, for Perfetto).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "spot/planner.hpp"
#include "tools/sim/scenario.hpp"
#include "tools/sim/trial.hpp"

namespace spot::sim {

// The timed stages in execution order (kStageFields without its last,
// `total`; also the order trace.json lays them out in), then "other": the
// part of the step no stage timer covers (safety checks, output assembly).
static_assert(kStageFields.back().field == &StageTimes::total, "total is the last field");
inline constexpr int kProfileStages = static_cast<int>(kStageFields.size());
const std::array<const char*, kProfileStages>& profile_stage_names();
// Seconds of stage `index` (0 ≤ index < kProfileStages) in `times`.
double stage_seconds(const StageTimes& times, int index);

// One planner step as recorded during a trial.
struct ProfileStep {
  double time = 0.0;        // s, simulated time of the frame
  double wall_start = 0.0;  // s since the profile started (wall clock) when the step began
  bool replan = false;      // a replan step (the full planner cycle) or a frame-only step
  StageTimes times;         // wall seconds per stage
};

// One trial: which variant it belongs to and every step it made.
struct ProfileRun {
  std::string scenario;
  int threads = 1;
  double window_size_m = 40.0;
  int cells = 400;  // cells per side of the window
  std::uint64_t seed = 1;
  std::string outcome;    // success, collision, timeout (at the time cap), stopped (wall cap)
  double end_time = 0.0;  // s of simulated time flown
  double wall_s = 0.0;    // wall time of the whole trial (simulator included)
  std::vector<ProfileStep> steps;
  std::string label() const;  // e.g. "corner 400² 2 threads seed 1"
};

struct ProfileOptions {
  std::vector<Scenario> scenarios;  // the main runs (SPEC targets: 400², 2 threads)
  Method method = Method::spot;
  std::uint64_t seed = 1;
  int seeds = 1;             // seeds seed … seed + seeds − 1 per main scenario
  double time_cap_s = 15.0;  // simulated seconds per trial at most
  // Wall seconds per trial at most (0: no cap): a trial past it stops after
  // the step in progress (outcome "stopped"), which keeps the default run
  // under a minute on a loaded 2-core machine. Only steps already made count.
  double trial_wall_cap_s = 5.0;
  int threads = 2;                          // planner threads of the main runs
  double window_size_m = 40.0;              // window of the main runs
  bool scaling = true;                      // also run the scaling variants
  Scenario scaling_scenario;                // the scenario of the variants (one seed: `seed`)
  std::vector<int> thread_counts = {1, 2};  // at window_size_m
  std::vector<double> window_sizes_m = {20.0, 40.0, 100.0};  // at `threads`
  SimConfig sim;  // the rest of the simulator configuration
  // Called before each trial (not during one): index, count, label.
  std::function<void(int, int, const std::string&)> progress;
  void validate() const;  // InvalidArgument naming the option
};

// What the report says about the machine and the build.
struct MachineInfo {
  std::string cpu_model;     // /proc/cpuinfo "model name"
  int cores = 0;             // hardware threads the OS reports
  std::string load_average;  // /proc/loadavg at the start (the machine is shared)
  std::string dispatch_target;
  std::string openmp_env;  // OMP_WAIT_POLICY, GOMP_SPINCOUNT, OMP_NUM_THREADS as set (they shape
                           // the timings)
  std::string compiler, build_type, flags, commit;
  bool dirty = false;
};
MachineInfo machine_info();

struct ProfileResult {
  ProfileOptions options;
  MachineInfo machine;
  std::vector<ProfileRun> runs;  // each distinct (scenario, threads, window, seed) once
  std::vector<int> main_runs;    // indices into runs
  std::vector<int> thread_runs;  // one per thread_counts entry (empty without scaling)
  std::vector<int> window_runs;  // one per window_sizes_m entry
  double wall_s = 0.0;
};

ProfileResult run_profile(const ProfileOptions& options);

// Order statistics of a sample (seconds); p99 by nearest rank. All zero
// (count 0) for an empty sample.
struct SampleStats {
  int count = 0;
  double min = 0.0, median = 0.0, p99 = 0.0, max = 0.0, mean = 0.0, sum = 0.0;
};
SampleStats sample_stats(std::vector<double> values);

// Writes DIR/report.md, DIR/report.html and DIR/trace.json (creating DIR).
// Throws std::runtime_error naming a file it cannot write.
void write_profile(const ProfileResult& result, const std::string& out_dir);

}  // namespace spot::sim

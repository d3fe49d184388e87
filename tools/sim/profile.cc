// `spot profile`: running the timed trials and their statistics
// (tools/sim/profile.hpp). The writers are in profile_report.cc.
#include "tools/sim/profile.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "spot/dispatch.hpp"
#include "spot/error.hpp"
#include "tools/common/build_info.hpp"

namespace spot::sim {
namespace {

using Clock = std::chrono::steady_clock;

// One trial to run; the variants that share a key share the trial.
struct RunSpec {
  const Scenario* scenario = nullptr;
  int threads = 1;
  double window_size_m = 40.0;
  std::uint64_t seed = 1;
  bool same(const RunSpec& o) const {
    return scenario->source == o.scenario->source && scenario->name == o.scenario->name &&
           threads == o.threads && window_size_m == o.window_size_m && seed == o.seed;
  }
};

// Thrown from the step callback to end a trial at the wall cap; caught in
// run_profile (run_trial holds its state in RAII objects only).
struct StopTrial {};

int add_spec(std::vector<RunSpec>& specs, const RunSpec& spec) {
  for (std::size_t i = 0; i < specs.size(); ++i)
    if (specs[i].same(spec)) return static_cast<int>(i);
  specs.push_back(spec);
  return static_cast<int>(specs.size()) - 1;
}

std::string first_line_value(const std::string& path, const std::string& key) {
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    if (line.compare(0, key.size(), key) != 0) continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::size_t b = colon + 1;
    while (b < line.size() && line[b] == ' ') ++b;
    return line.substr(b);
  }
  return "";
}

}  // namespace

const std::array<const char*, kProfileStages>& profile_stage_names() {
  static const std::array<const char*, kProfileStages> names = [] {
    std::array<const char*, kProfileStages> n{};
    for (int i = 0; i + 1 < kProfileStages; ++i)
      n[static_cast<std::size_t>(i)] = kStageFields[static_cast<std::size_t>(i)].name;
    n[kProfileStages - 1] = "other";
    return n;
  }();
  return names;
}

double stage_seconds(const StageTimes& t, int index) {
  if (index < 0 || index >= kProfileStages) return 0.0;
  if (index + 1 < kProfileStages) return t.*kStageFields[static_cast<std::size_t>(index)].field;
  double timed = 0.0;
  for (int i = 0; i + 1 < kProfileStages; ++i) timed += stage_seconds(t, i);
  return std::max(0.0, t.total - timed);
}

std::string ProfileRun::label() const {
  char buf[64];
  std::snprintf(buf, sizeof buf, " %d\xC2\xB2 %d thread%s seed %llu", cells, threads,
                threads == 1 ? "" : "s", static_cast<unsigned long long>(seed));
  std::string s = scenario;
  s.append(buf);
  return s;
}

void ProfileOptions::validate() const {
  if (scenarios.empty()) throw InvalidArgument("--scenario: no scenario to profile");
  if (!(std::isfinite(time_cap_s) && time_cap_s > 0.0))
    throw InvalidArgument("--time: must be finite and > 0");
  if (seeds < 1 || seeds > 1000) throw InvalidArgument("--seeds: must be in [1, 1000]");
  if (threads < 1 || threads > 256) throw InvalidArgument("--threads: must be in [1, 256]");
  if (!(std::isfinite(window_size_m) && window_size_m > 0.0))
    throw InvalidArgument("--window: must be finite and > 0");
  if (!(std::isfinite(trial_wall_cap_s) && trial_wall_cap_s >= 0.0))
    throw InvalidArgument("--trial-wall: must be finite and >= 0 (0: no cap)");
  for (int t : thread_counts)
    if (t < 1 || t > 256)
      throw InvalidArgument("thread scaling: thread counts must be in [1, 256]");
  for (double w : window_sizes_m)
    if (!(std::isfinite(w) && w > 0.0))
      throw InvalidArgument("map-size scaling: window sizes must be finite and > 0");
}

MachineInfo machine_info() {
  MachineInfo m;
  m.cpu_model = first_line_value("/proc/cpuinfo", "model name");
  if (m.cpu_model.empty()) m.cpu_model = "unknown";
  m.cores = static_cast<int>(std::thread::hardware_concurrency());
  {
    std::ifstream f("/proc/loadavg");
    std::string a, b, c;
    if (f >> a >> b >> c) m.load_average = a + " " + b + " " + c;
  }
  m.dispatch_target = current_target();
  for (const char* name : {"OMP_WAIT_POLICY", "GOMP_SPINCOUNT", "OMP_NUM_THREADS"}) {
    const char* value = std::getenv(name);
    if (value == nullptr) continue;
    if (!m.openmp_env.empty()) m.openmp_env.append(" ");
    m.openmp_env.append(name).append("=").append(value);
  }
  const tools::BuildInfo& b = tools::build_info();
  m.compiler = b.compiler;
  m.build_type = b.build_type;
  m.flags = b.flags;
  m.commit = b.commit;
  m.dirty = b.dirty;
  return m;
}

SampleStats sample_stats(std::vector<double> v) {
  SampleStats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  s.count = static_cast<int>(n);
  s.min = v.front();
  s.max = v.back();
  s.median = n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  const std::size_t rank =
      static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(n)));  // nearest rank
  s.p99 = v[std::clamp<std::size_t>(rank, 1, n) - 1];
  for (double x : v) s.sum += x;
  s.mean = s.sum / static_cast<double>(n);
  return s;
}

ProfileResult run_profile(const ProfileOptions& options) {
  options.validate();
  ProfileResult result;
  result.options = options;
  result.machine = machine_info();

  std::vector<RunSpec> specs;
  for (const Scenario& s : options.scenarios)
    for (int k = 0; k < options.seeds; ++k)
      result.main_runs.push_back(
          add_spec(specs, {&s, options.threads, options.window_size_m, options.seed + k}));
  if (options.scaling) {
    const Scenario* s = &options.scaling_scenario;
    for (int t : options.thread_counts)
      result.thread_runs.push_back(add_spec(specs, {s, t, options.window_size_m, options.seed}));
    for (double w : options.window_sizes_m)
      result.window_runs.push_back(add_spec(specs, {s, options.threads, w, options.seed}));
  }

  const Clock::time_point epoch = Clock::now();
  const auto since_epoch = [&epoch](Clock::time_point t) {
    return std::chrono::duration<double>(t - epoch).count();
  };
  result.runs.resize(specs.size());
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const RunSpec& spec = specs[i];
    Scenario scenario = *spec.scenario;
    scenario.time_limit = std::min(scenario.time_limit, options.time_cap_s);
    SimConfig config = options.sim;
    config.planner_threads = spec.threads;
    config.window_size = spec.window_size_m;
    const PlannerParams params = method_params(options.method, config);
    ProfileRun& run = result.runs[i];
    run.scenario = scenario.name;
    run.threads = spec.threads;
    run.window_size_m = spec.window_size_m;
    run.cells = params.window_cells();
    run.seed = spec.seed;
    if (options.progress)
      options.progress(static_cast<int>(i), static_cast<int>(specs.size()), run.label());
    // One step per frame: reserve them all, so recording allocates nothing.
    const auto frames =
        static_cast<std::size_t>(std::ceil(scenario.time_limit * config.frame_rate));
    run.steps.reserve(frames + 2);
    const Clock::time_point start = Clock::now();
    const double cap = options.trial_wall_cap_s;
    const auto on_step = [&run, &since_epoch, start, cap](double t, const PlannerOutput& out) {
      const Clock::time_point now = Clock::now();
      ProfileStep s;
      s.time = t;
      s.wall_start = since_epoch(now) - out.times.total;
      s.replan = out.status != PlanStatus::no_replan;
      s.times = out.times;
      run.steps.push_back(s);
      if (cap > 0.0 && std::chrono::duration<double>(now - start).count() > cap) throw StopTrial{};
    };
    try {
      const TrialLog log = run_trial(scenario, options.method, spec.seed, config, {}, on_step);
      run.outcome = to_string(log.outcome);
      run.end_time = log.end_time;
    } catch (const StopTrial&) {
      run.outcome = "stopped";
      run.end_time = run.steps.back().time;
    }
    run.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  }
  result.wall_s = since_epoch(Clock::now());
  return result;
}

}  // namespace spot::sim

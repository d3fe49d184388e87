// `spot eval` (the main job: scenarios × methods × trials → Table II shaped
// results, results.json/csv, report.md, pictures), `spot run` (one trial
// with its log and picture), `spot merge` (combine shards) and `spot generate`
// (one generated world as a scenario file).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "spot/error.hpp"
#include "tools/cli/commands.hpp"
#include "tools/common/atomic_file.hpp"
#include "tools/common/build_info.hpp"
#include "tools/common/output_dir.hpp"
#include "tools/sim/animation.hpp"
#include "tools/sim/evaluate.hpp"
#include "tools/sim/family.hpp"
#include "tools/sim/faults.hpp"
#include "tools/sim/metric_table.hpp"
#include "tools/sim/plot.hpp"
#include "tools/sim/report.hpp"
#include "tools/sim/scenario.hpp"
#include "tools/sim/trial.hpp"

namespace spot::cli {
namespace {

std::vector<sim::Method> parse_methods(const std::string& list) {
  std::vector<sim::Method> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const sim::Method m = sim::parse_method(item, "--methods");
    for (sim::Method e : out)
      if (e == m) throw InvalidArgument("--methods: '" + item + "' given twice");
    out.push_back(m);
  }
  if (out.empty()) throw InvalidArgument("--methods: empty list");
  return out;
}

void parse_shard(const std::string& text, int& k, int& n) {
  const auto slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t used = 0;
    k = std::stoi(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("k");
    const std::string tail = text.substr(slash + 1);
    n = std::stoi(tail, &used);
    if (used != tail.size()) throw std::invalid_argument("n");
  } catch (const std::exception&) {
    throw InvalidArgument("--shard: expected K/N (e.g. 0/4), got '" + text + "'");
  }
  if (n < 1 || k < 0 || k >= n)
    throw InvalidArgument("--shard: expected 0 <= K < N, got '" + text + "'");
}

// A decimal integer in [lo, hi] (CLI11's own conversion errors take two
// lines and accept "-1" for unsigned options).
std::uint64_t parse_integer(const std::string& text, const std::string& key, std::uint64_t lo,
                            std::uint64_t hi) {
  std::uint64_t v = 0;
  bool ok = !text.empty() && text.size() <= 20;
  for (char c : text) ok = ok && c >= '0' && c <= '9';
  if (ok) {
    try {
      std::size_t used = 0;
      v = std::stoull(text, &used);
      ok = used == text.size();
    } catch (const std::exception&) {
      ok = false;
    }
  }
  if (!ok || v < lo || v > hi) {
    std::ostringstream m;
    m << key << ": expected an integer in [" << lo << ", " << hi << "], got '" << text << "'";
    throw InvalidArgument(m.str());
  }
  return v;
}

// --family NAME[,NAME...] or all.
std::vector<std::string> parse_families(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream ss(list);
  std::string item;
  const auto add = [&](const std::string& name) {
    for (const std::string& e : out)
      if (e == name) throw InvalidArgument("--family: '" + name + "' given twice");
    out.push_back(name);
  };
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    if (item == "all") {
      for (const std::string& n : sim::family_names()) add(n);
      continue;
    }
    const auto& names = sim::family_names();
    if (std::find(names.begin(), names.end(), item) == names.end()) {
      std::ostringstream m;
      m << "--family: unknown family '" << item << "' (expected";
      for (const std::string& n : names) m << " " << n << ",";
      m << " or all)";
      throw InvalidArgument(m.str());
    }
    add(item);
  }
  if (out.empty()) throw InvalidArgument("--family: empty list");
  return out;
}

std::string format_duration(double s) {
  char buf[32];
  if (s >= 60.0) {
    std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s / 60.0),
                  static_cast<int>(std::fmod(s, 60.0)));
  } else {
    std::snprintf(buf, sizeof buf, "%.0fs", s);
  }
  return buf;
}

nlohmann::json build_json() {
  const tools::BuildInfo& b = tools::build_info();
  return {{"commit", b.commit},
          {"dirty", b.dirty},
          {"compiler", b.compiler},
          {"build_type", b.build_type}};
}

// The options of SPOT's sensing variants that spot eval and spot run share
// (docs/model.md Y8, Y9, O1, R4, R5).
struct MethodOptions {
  double recognized_weight = std::numeric_limits<double>::quiet_NaN();
  std::string camera_keep = "off";  // --camera-keep: off | approach | near (docs/model.md Y9)
  CameraKeepParams keep;            // --keep-weight, --keep-distance, --keep-horizon
  std::string jv_region = "disk";   // --jv-region: disk | visible (docs/model.md O1)
  double jv_weight = std::numeric_limits<double>::quiet_NaN();           // --jv-weight: SPOT's λ_v
  bool jv_lateral = false;                                               // --jv-lateral
  double velocity_shrinkage = std::numeric_limits<double>::quiet_NaN();  // --velocity-shrinkage
  double obstacle_growth = std::numeric_limits<double>::quiet_NaN();     // --obstacle-growth
  int reallocation_iterations = -1;                                  // --reallocation-iterations
  int escape_directions = -1;                                        // --escape
  double escape_time = std::numeric_limits<double>::quiet_NaN();     // --escape-time
  double escape_enough = std::numeric_limits<double>::quiet_NaN();   // --escape-enough
  double escape_trigger = std::numeric_limits<double>::quiet_NaN();  // --escape-trigger
};

// Into the simulator's configuration; throws InvalidArgument naming the
// option for a value that is not one of its choices.
void apply_method_options(const MethodOptions& a, sim::SimConfig& c) {
  c.recognized_weight = a.recognized_weight;
  c.camera_keep = a.keep;
  if (a.camera_keep == "approach") {
    c.camera_keep.mode = CameraKeep::approach;
  } else if (a.camera_keep == "near") {
    c.camera_keep.mode = CameraKeep::near;
  } else if (a.camera_keep != "off") {
    throw InvalidArgument("--camera-keep: must be off, approach or near (got " + a.camera_keep +
                          ")");
  }
  if (a.jv_region == "visible") {
    c.jv_region = ObservationRegion::visible;
  } else if (a.jv_region != "disk") {
    throw InvalidArgument("--jv-region: must be disk or visible (got " + a.jv_region + ")");
  }
  c.jv_weight = a.jv_weight;
  c.jv_lateral = a.jv_lateral;
  c.velocity_shrinkage = a.velocity_shrinkage;
  c.obstacle_growth = a.obstacle_growth;
  c.reallocation_iterations = a.reallocation_iterations;
  c.escape_directions = a.escape_directions;
  c.escape_time = a.escape_time;
  c.escape_enough = a.escape_enough;
  c.escape_trigger = a.escape_trigger;
}

void add_method_options(CLI::App* e, MethodOptions* a) {
  e->add_option(
      "--recognized-weight", a->recognized_weight,
      "SPOT/SPOT*: weight of the tracks' U_r in the camera's sector score (docs/model.md Y8)");
  e->add_option("--camera-keep", a->camera_keep,
                "SPOT/SPOT*: off (today's camera); approach: a track closing in to within "
                "--keep-distance of the planned path inside --keep-horizon weighs --keep-weight "
                "in the sector score instead of --recognized-weight; near: the same, closing or "
                "not (docs/model.md Y9)")
      ->capture_default_str();
  e->add_option("--jv-region", a->jv_region,
                "SPOT: the region of the urgency term J_v: disk (the paper's: all U_p within the "
                "range) or visible (the U_p in line of sight through the known occupancy; "
                "docs/model.md O1, R4, R5)")
      ->capture_default_str();
  e->add_option("--jv-weight", a->jv_weight,
                "SPOT: the weight lambda_v of J_v (default: the planner's 0.25)");
  e->add_flag("--jv-lateral", a->jv_lateral,
              "SPOT: J_v sees only each control point's sideways displacement from the solve's "
              "initial path (where the UAV looks from, not how fast it flies; docs/model.md O1)");
  e->add_option("--velocity-shrinkage", a->velocity_shrinkage,
                "every method: TrackerParams::velocity_shrinkage_sigmas k (docs/model.md K9; "
                "default the planner's 0, off)");
  e->add_option("--obstacle-growth", a->obstacle_growth,
                "every method: OptimizerParams::obstacle_growth, m/s (docs/model.md O2; default "
                "the planner's 0, off)");
  e->add_option("--reallocation-iterations", a->reallocation_iterations,
                "every method: PlannerParams::reallocation_max_iterations (docs/model.md O5; "
                "default the planner's 0: the optimizer's own limit)");
  e->add_option("--escape", a->escape_directions,
                "every method: PlannerParams::escape_directions, the directions of the escape "
                "manoeuvres flown when braking or the evasive candidate would hit a predicted "
                "pedestrian (docs/model.md O11; default the planner's 12; 0: off)");
  e->add_option("--escape-time", a->escape_time,
                "with --escape: PlannerParams::escape_time, s toward the escape velocity before "
                "braking (default the planner's 1)");
  e->add_option("--escape-enough", a->escape_enough,
                "with --escape: PlannerParams::escape_enough, the dynamic clearance (m) beyond "
                "which progress toward the goal chooses (default the planner's 0.6)");
  e->add_option("--escape-trigger", a->escape_trigger,
                "with --escape: PlannerParams::escape_trigger, m (<= 0): the fan is checked when "
                "the alternative's dynamic clearance is below it (default the planner's -0.2)");
  e->add_option("--keep-weight", a->keep.weight,
                "--camera-keep approach|near: weight w_k of a kept track's U_r")
      ->capture_default_str();
  e->add_option("--keep-distance", a->keep.distance,
                "--camera-keep approach|near: closest approach d_k that keeps a track, m")
      ->capture_default_str();
  e->add_option("--keep-horizon", a->keep.horizon,
                "--camera-keep approach|near: look-ahead T_k along the planned path, s")
      ->capture_default_str();
}

struct EvalArgs {
  std::vector<std::string> scenarios;
  std::string families;    // --family; empty: none
  std::string worlds;      // --worlds; empty: 50
  std::string world_seed;  // --world-seed; empty: 1
  std::string methods = "spot,spot_star,ego,aasa";
  int trials = 10;
  std::uint64_t seed = 1;
  std::string out = "out/eval";
  std::string shard;
  int jobs = 0;
  double d_f = 3.0;
  double range = 6.0;
  MethodOptions variant;  // --recognized-weight, --camera-keep, --keep-*, --jv-*
  std::string faults;     // --faults; empty: none
  bool pictures = true;
  bool bound = true;
  bool quiet = false;
  bool list_metrics = false;  // --list-metrics
};

// `spot eval --faults list`: the presets, one line per fault and level.
int list_faults() {
  std::printf(
      "fault presets of spot eval --faults NAME:LEVEL (combine with commas; docs/simulator.md, "
      "Faults):\n");
  for (const std::string& name : sim::fault_preset_names())
    for (const std::string& level : sim::fault_levels())
      std::printf("  %-26s %s\n", (name + ":" + level).c_str(),
                  sim::fault_preset_description(name, level).c_str());
  std::printf("  %-26s no fault, the robustness counters reported\n", "nominal");
  return 0;
}

// The names of the presets, comma-separated (the help text).
std::string fault_names_text() {
  std::string s;
  for (const std::string& n : sim::fault_preset_names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// `spot eval --list-metrics`: the metric table (tools/sim/metric_table.hpp)
// as JSON, one object per metric in results.csv's order, for tools that
// label results.json's keys (tools/results_doc.py).
int list_metrics() {
  nlohmann::json table = nlohmann::json::array();
  for (const sim::Metric& m : sim::metrics()) {
    table.push_back({{"key", std::string(m.key)},
                     {"label", std::string(m.label)},
                     {"unit", std::string(m.unit)},
                     {"decimals", m.decimals},
                     {"display_scale", m.display_scale},
                     {"aggregation", sim::to_string(m.aggregation)}});
  }
  std::printf("%s\n", table.dump(2).c_str());
  return 0;
}

int run_eval(const EvalArgs& a) {
  if (a.faults == "list") return list_faults();
  if (a.list_metrics) return list_metrics();
  sim::EvalOptions o;
  if (a.families.empty()) {
    if (!a.worlds.empty()) throw InvalidArgument("--worlds: needs --family");
    if (!a.world_seed.empty()) throw InvalidArgument("--world-seed: needs --family");
  } else {
    const int worlds =
        a.worlds.empty() ? 50 : static_cast<int>(parse_integer(a.worlds, "--worlds", 1, 100000));
    const std::uint64_t world_seed =
        a.world_seed.empty() ? 1
                             : parse_integer(a.world_seed, "--world-seed", 0, 9007199254740992ULL);
    for (const std::string& f : parse_families(a.families))
      o.families.push_back({f, worlds, world_seed});
  }
  // Without --scenario: the default scenarios, unless families are asked for.
  if (a.scenarios.empty() && o.families.empty()) {
    for (const std::string& n : sim::default_scenario_names())
      o.scenarios.push_back(sim::builtin_scenario(n));
  } else {
    for (const std::string& s : a.scenarios) o.scenarios.push_back(sim::resolve_scenario(s));
  }
  o.methods = parse_methods(a.methods);
  o.trials = a.trials;
  o.seed = a.seed;
  o.jobs = a.jobs;
  o.sim.d_f = a.d_f;
  o.sim.camera_range = a.range;
  o.sim.opportunity_bound = a.bound;
  apply_method_options(a.variant, o.sim);
  if (!a.faults.empty()) o.sim.faults = sim::parse_faults(a.faults, "--faults");
  if (!a.shard.empty()) parse_shard(a.shard, o.shard_index, o.shard_count);
  o.keep_logs = a.pictures;
  const bool tty = isatty(fileno(stderr)) != 0;
  const auto start = std::chrono::steady_clock::now();
  int last_printed = -1;
  o.progress = [&](int done, int total, const sim::TrialRecord& r) {
    if (a.quiet) return;
    const double el =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double eta = done > 0 ? el / done * (total - done) : 0.0;
    const int pct = 100 * done / total;
    if (!tty && pct / 10 == last_printed / 10 && done != total) return;
    last_printed = pct;
    std::fprintf(stderr, "%s[%d/%d] %3d%%  %-8s %-9s trial %-3d %-9s  elapsed %s, ETA %s%s",
                 tty ? "\r" : "", done, total, pct, r.scenario.c_str(), r.method.c_str(), r.trial,
                 sim::to_string(r.metrics.outcome), format_duration(el).c_str(),
                 format_duration(eta).c_str(), tty ? "   " : "\n");
    if (tty && done == total) std::fprintf(stderr, "\n");
  };
  tools::make_output_dir(a.out, "--out");
  const sim::EvalRun run = sim::evaluate(o);

  const sim::Results results = sim::summarize_run(
      o, run, {{"shard", a.shard.empty() ? std::string("0/1") : a.shard}, {"build", build_json()}});
  sim::write_results(results, a.out);
  if (a.pictures) {
    for (const sim::Scenario& s : o.scenarios) {
      for (sim::Method m : o.methods) {
        std::vector<const sim::TrialLog*> logs;
        for (const sim::TrialLog& l : run.logs)
          if (l.scenario == s.name && l.method == sim::to_string(m)) logs.push_back(&l);
        if (logs.empty()) continue;
        const std::string name = s.name + "_" + sim::to_string(m);
        sim::plot_trials(s, logs, o.sim.d_f, s.name + " — " + sim::to_string(m),
                         a.out + "/" + name + ".png");
      }
    }
    // A family: its first world only (evaluate keeps only world 0's logs).
    for (const sim::FamilySpec& f : o.families) {
      const sim::Scenario w = sim::generate_world(f.name, 0, f.world_seed, "--family");
      const std::string group = sim::family_group(f.name);
      for (sim::Method m : o.methods) {
        std::vector<const sim::TrialLog*> logs;
        for (const sim::TrialLog& l : run.logs)
          if (l.scenario == w.name && l.method == sim::to_string(m)) logs.push_back(&l);
        if (logs.empty()) continue;
        std::ostringstream title;
        title << group << " (world 0: " << w.name << ") — " << sim::to_string(m);
        sim::plot_trials(w, logs, o.sim.d_f, title.str(),
                         a.out + "/" + group + "_" + sim::to_string(m) + ".png");
      }
    }
    sim::plot_table2(results, a.out + "/table2.png");
    for (const std::string& s : results.scenario_order)
      sim::plot_bound(results, s, a.out + "/" + s + "_bound.png");
  }
  std::printf("%s", sim::table_text(results).c_str());
  int exceptions = 0, nonfinite = 0, failed_trials = 0;
  double gap = 0.0;
  for (const sim::TrialRecord& r : run.records) {
    const sim::RobustnessCounters& c = r.metrics.robustness;
    exceptions += c.planner_exceptions;
    nonfinite += c.nonfinite_outputs;
    failed_trials += c.any_failure() ? 1 : 0;
    gap = std::max(gap, c.max_replan_gap);
  }
  if (o.sim.faults.enabled || failed_trials > 0)
    std::printf(
        "faults %s: %d planner exception(s), %d non-finite output(s) in %d trial(s); longest gap "
        "between replans %.2f s\n",
        o.sim.faults.name.c_str(), exceptions, nonfinite, failed_trials, gap);
  std::printf("%zu trials in %s (wall); results in %s/ (results.json, results.csv, report.md%s)\n",
              run.records.size(), format_duration(run.wall_time_s).c_str(), a.out.c_str(),
              a.pictures ? ", pictures" : "");
  return 0;
}

nlohmann::json log_json(const sim::TrialLog& l, const sim::TrialMetrics& m) {
  nlohmann::json j;
  j["scenario"] = l.scenario;
  j["method"] = l.method;
  j["seed"] = l.seed;
  j["outcome"] = sim::to_string(l.outcome);
  j["end_time"] = l.end_time;
  j["collision_with"] = l.collision_with;
  j["metrics"] = sim::run_metrics_json(m);
  nlohmann::json samples = nlohmann::json::array();
  for (std::size_t i = 0; i < l.time.size(); ++i) {
    nlohmann::json s = {{"t", l.time[i]},
                        {"p", {l.position[i].x(), l.position[i].y(), l.position[i].z()}},
                        {"v", {l.velocity[i].x(), l.velocity[i].y(), l.velocity[i].z()}},
                        {"camera_yaw", l.camera_yaw[i]}};
    nlohmann::json obs = nlohmann::json::array();
    for (const sim::ObstacleTrace& o : l.obstacles)
      obs.push_back({{"p", {o.position[i].x(), o.position[i].y()}},
                     {"detected", o.detected[i] != 0},
                     {"detectable", i < o.detectable.size() && o.detectable[i] != 0}});
    s["obstacles"] = obs;
    samples.push_back(s);
  }
  j["samples"] = samples;
  j["planner_time_ms"] = nlohmann::json::array();
  for (double t : l.planner_time) j["planner_time_ms"].push_back(t * 1e3);
  return j;
}

struct RunArgs {
  std::string scenario = "corner";
  std::string method = "spot";
  std::uint64_t seed = 1;
  std::string out = "out/run";
  std::string animate;
  std::string trace;
  double d_f = 3.0;
  double range = 6.0;
  std::string faults;     // as spot eval --faults (empty: none)
  MethodOptions variant;  // as spot eval's
};

int run_one(const RunArgs& a) {
  const sim::Scenario sc = sim::resolve_scenario(a.scenario);
  const sim::Method m = sim::parse_method(a.method, "--method");
  sim::SimConfig cfg;
  cfg.d_f = a.d_f;
  cfg.camera_range = a.range;
  if (!a.faults.empty()) cfg.faults = sim::parse_faults(a.faults, "--faults");
  apply_method_options(a.variant, cfg);
  std::unique_ptr<sim::Animation> animation;
  if (!a.animate.empty()) {
    const std::filesystem::path parent = std::filesystem::path(a.animate).parent_path();
    if (!parent.empty()) tools::make_output_dir(parent.string(), "--animate");
    animation = std::make_unique<sim::Animation>(sc, a.animate);
  }
  // The trace goes to a temporary file, renamed over --trace only once the
  // run's other outputs are written: a run that fails keeps an earlier trace.
  std::string trace_temp;
  std::unique_ptr<std::FILE, void (*)(std::FILE*)> trace_file(nullptr,
                                                              [](std::FILE* f) { std::fclose(f); });
  struct RemoveTemp {
    const std::string& path;
    ~RemoveTemp() {
      if (!path.empty()) std::remove(path.c_str());
    }
  } remove_trace_temp{trace_temp};
  if (!a.trace.empty()) {
    const std::filesystem::path parent = std::filesystem::path(a.trace).parent_path();
    if (!parent.empty()) tools::make_output_dir(parent.string(), "--trace");
    trace_temp = tools::temp_path_for(a.trace);
    trace_file.reset(std::fopen(trace_temp.c_str(), "w"));
    if (trace_file == nullptr) {
      trace_temp.clear();
      throw InvalidArgument("--trace: cannot write " + a.trace);
    }
  }
  std::FILE* trace = trace_file.get();
  if (trace != nullptr) {
    std::fprintf(trace,
                 "t,x,y,speed,camera_yaw,yaw_target,sector_value,status,guide,optimizer,iterations,"
                 "J_initial,J_final,"
                 "J_collision,J_smoothness,J_feasibility,J_urgency,duration,static_clearance,"
                 "dynamic_clearance,"
                 "tracks,track0_x,track0_y,track0_vx,track0_vy,track0_urgency,cycle_ms\n");
  }
  const sim::TrialLog log = sim::run_trial(sc, m, a.seed, cfg, [&](const sim::ReplanView& v) {
    if (animation) animation->add(v);
    if (trace != nullptr) {
      const PlannerOutput& o = *v.output;
      std::fprintf(trace,
                   "%.3f,%.3f,%.3f,%.3f,%.4f,%.4f,%.5g,%s,%s,%s,%d,%.5g,%.5g,%.5g,%.5g,%.5g,%.5g,%."
                   "3f,%.3f,%.3f,%zu,%.3f,%.3f,%.3f,%.3f,%.5g,%.3f\n",
                   v.time, v.position.x(), v.position.y(), v.velocity.head<2>().norm(),
                   v.camera_yaw, o.camera_yaw_target, o.sector_value, to_string(o.status),
                   to_string(o.guide_status), to_string(o.optimizer.status), o.optimizer.iterations,
                   o.optimizer.initial.total, o.optimizer.final.total, o.optimizer.final.collision,
                   o.optimizer.final.smoothness, o.optimizer.final.feasibility,
                   o.optimizer.final.urgency, o.trajectory->duration(),
                   o.candidate_static_clearance, o.candidate_dynamic_clearance, o.obstacles.size(),
                   o.obstacles.empty() ? NAN : o.obstacles[0].x,
                   o.obstacles.empty() ? NAN : o.obstacles[0].y,
                   o.obstacles.empty() ? NAN : o.obstacles[0].vx,
                   o.obstacles.empty() ? NAN : o.obstacles[0].vy,
                   o.obstacle_urgency.empty() ? NAN : o.obstacle_urgency[0], o.times.total * 1e3);
    }
  });
  if (trace != nullptr && std::fclose(trace_file.release()) != 0)
    throw InvalidArgument("--trace: cannot write " + a.trace);
  const sim::TrialMetrics metrics = sim::compute_metrics(log, cfg.d_f);
  tools::make_output_dir(a.out, "--out");
  const std::string stem =
      a.out + "/" + sc.name + "_" + sim::to_string(m) + "_" + std::to_string(a.seed);
  tools::write_file_atomic(stem + ".json", log_json(log, metrics).dump() + "\n");
  sim::plot_trials(sc, {&log}, cfg.d_f,
                   sc.name + " — " + sim::to_string(m) + ", seed " + std::to_string(a.seed),
                   stem + ".png");
  if (animation) animation->finish();
  if (!trace_temp.empty()) {
    tools::commit_temp_file(trace_temp, a.trace);
    trace_temp.clear();
  }
  std::printf("%s %s seed %llu: %s after %.2f s", sc.name.c_str(), sim::to_string(m),
              static_cast<unsigned long long>(a.seed), sim::to_string(log.outcome), log.end_time);
  if (!log.collision_with.empty()) std::printf(" (%s)", log.collision_with.c_str());
  std::printf(
      "; %d encounter(s), lead time %.2f s (possible %.2f s), coverage %.0f %% (possible %.0f %%), "
      "path %.1f m, planner %.2f ms median\n",
      metrics.encounters, metrics.lead_time, metrics.lead_possible, 100.0 * metrics.coverage,
      100.0 * metrics.coverage_possible, metrics.path_length, metrics.planner_time_median * 1e3);
  std::printf("wrote %s.json, %s.png%s%s\n", stem.c_str(), stem.c_str(),
              a.animate.empty() ? "" : ", ", a.animate.c_str());
  return 0;
}

int run_merge(const std::vector<std::string>& inputs, const std::string& out) {
  std::vector<sim::Results> shards;
  for (const std::string& path : inputs) {
    std::ifstream f(path);
    if (!f) throw InvalidArgument(path + ": cannot open");
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(f);
    } catch (const nlohmann::json::exception& e) {
      throw InvalidArgument(path + ": not valid JSON (" + std::string(e.what()) + ")");
    }
    shards.push_back(sim::results_from_json(j, path));
  }
  sim::Results merged;
  try {
    merged = sim::merge(shards);
  } catch (const InvalidArgument& e) {
    std::string files;
    for (std::size_t i = 0; i < inputs.size(); ++i)
      files += (i ? ", " : "") + std::to_string(i + 1) + ": " + inputs[i];
    throw InvalidArgument(std::string(e.what()) + " (shards " + files + ")");
  }
  tools::make_output_dir(out, "--out");
  sim::write_results(merged, out);
  sim::plot_table2(merged, out + "/table2.png");
  for (const std::string& s : merged.scenario_order)
    sim::plot_bound(merged, s, out + "/" + s + "_bound.png");
  std::printf("%s", sim::table_text(merged).c_str());
  std::printf("merged %zu shard(s), %zu trials into %s/\n", shards.size(), merged.trials.size(),
              out.c_str());
  return 0;
}

struct GenerateArgs {
  std::string family, world, world_seed, out;
  bool force = false;
};

// spot generate: one world's YAML, written to a temporary file and renamed.
int run_generate(const GenerateArgs& a) {
  if (a.family.empty())
    throw InvalidArgument("--family: required (street, corridors, corner or forest)");
  if (a.world.empty()) throw InvalidArgument("--world: required (the world index, >= 0)");
  if (a.out.empty()) throw InvalidArgument("--out: required (the YAML file to write)");
  const int index = static_cast<int>(parse_integer(a.world, "--world", 0, 1000000));
  const std::uint64_t seed =
      a.world_seed.empty() ? 1
                           : parse_integer(a.world_seed, "--world-seed", 0, 9007199254740992ULL);
  const sim::Scenario s = sim::generate_world(a.family, index, seed, "--family");
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(a.out, ec) && !a.force)
    throw InvalidArgument("--out: " + a.out + " exists (--force overwrites it)");
  const fs::path parent = fs::path(a.out).parent_path();
  if (!parent.empty()) tools::make_output_dir(parent.string(), "--out");
  try {
    tools::write_file_atomic(a.out, sim::scenario_to_yaml(s));  // temporary file + rename
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string("--out: ") + e.what());
  }
  std::printf("wrote %s: %s (%zu boxes, %zu cylinders, %zu pedestrians, time limit %.0f s)\n",
              a.out.c_str(), s.name.c_str(), s.boxes.size(), s.cylinders.size(), s.dynamics.size(),
              s.time_limit);
  return 0;
}

}  // namespace

void register_eval(CLI::App& app, Action& action) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* e =
      app.add_subcommand("eval", "closed-loop evaluation: scenarios x methods x trials (Table II)");
  e->add_option("--scenario", a->scenarios,
                "scenario file or builtin name (street, corner, museum, forest, street_patrol, "
                "museum_patrol, "
                "corner_near); repeatable; default: street, corner, museum, forest");
  e->add_option(
      "--family", a->families,
      "generated families, comma-separated (street, corridors, corner, forest) or all; each is one "
      "group 'family-<name>' whose trial k flies world k (seed + k)");
  e->add_option("--worlds", a->worlds, "worlds per family (default 50)");
  e->add_option("--world-seed", a->world_seed, "seed of the families' worlds (default 1)");
  e->add_option("--methods", a->methods,
                "comma-separated methods: spot, spot_star, ego, aasa, and the 360° reference omni")
      ->capture_default_str();
  e->add_option("--trials", a->trials, "trials per scenario and method")->capture_default_str();
  e->add_option("--seed", a->seed, "seed of trial 0 (trial k uses seed + k)")
      ->capture_default_str();
  e->add_option("--out", a->out, "output directory")->capture_default_str();
  e->add_option("--shard", a->shard,
                "run shard K/N of the job list (0 <= K < N), e.g. $SLURM_ARRAY_TASK_ID/8");
  e->add_option("--jobs", a->jobs, "parallel trials (0: one per hardware thread)")
      ->capture_default_str();
  e->add_option("--d-f", a->d_f, "distance d_f of the lead-time and coverage metrics, m")
      ->capture_default_str();
  e->add_option("--range", a->range,
                "camera range, m: the depth returns, belief clearing, sector and J_v radius and "
                "the opportunity "
                "bound, for every method")
      ->capture_default_str();
  add_method_options(e, &a->variant);
  e->add_option(
      "--faults", a->faults,
      "faults in the planner's inputs, alike for every method: nominal, NAME:LEVEL[,NAME:LEVEL...] "
      "(LEVEL mild, moderate or severe; NAME " +
          fault_names_text() +
          ") or a YAML file (docs/simulator.md, Faults); `--faults list` prints the presets");
  e->add_flag("!--no-pictures", a->pictures, "skip the PNG pictures");
  e->add_flag("!--no-bound", a->bound,
              "skip the opportunity bound (the 360° detectability casts); its keys are then null");
  e->add_flag("--quiet", a->quiet, "no progress lines");
  e->add_flag("--list-metrics", a->list_metrics,
              "print the metric table (key, label, unit, decimals, display scale, aggregation) "
              "as JSON and exit");
  e->callback([&action, a]() { action = [a]() { return run_eval(*a); }; });

  auto r = std::make_shared<RunArgs>();
  CLI::App* run = app.add_subcommand("run", "one closed-loop trial with its log and picture");
  run->add_option("--scenario", r->scenario, "scenario file or builtin name")
      ->capture_default_str();
  run->add_option("--method", r->method, "spot, spot_star, ego, aasa or omni")
      ->capture_default_str();
  run->add_option("--seed", r->seed, "trial seed")->capture_default_str();
  run->add_option("--out", r->out, "output directory")->capture_default_str();
  run->add_option("--animate", r->animate,
                  "also write an animation (.gif) of the run: camera sector, belief, urgency");
  run->add_option("--trace", r->trace,
                  "also write one CSV line per replan (state, camera, planner diagnostics)");
  run->add_option("--d-f", r->d_f, "distance d_f of the metrics, m")->capture_default_str();
  run->add_option("--range", r->range, "camera range, m (see spot eval --range)")
      ->capture_default_str();
  run->add_option("--faults", r->faults,
                  "faults in the planner's inputs, as spot eval --faults (one trial: its seed)");
  add_method_options(run, &r->variant);
  run->callback([&action, r]() { action = [r]() { return run_one(*r); }; });

  auto inputs = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>("out/merged");
  CLI::App* mg = app.add_subcommand("merge", "combine the results.json of eval shards");
  mg->add_option("inputs", *inputs, "results.json of each shard")->required();
  mg->add_option("--out", *out, "output directory")->capture_default_str();
  mg->callback(
      [&action, inputs, out]() { action = [inputs, out]() { return run_merge(*inputs, *out); }; });

  auto g = std::make_shared<GenerateArgs>();
  CLI::App* gen = app.add_subcommand(
      "generate", "write one generated world (spot eval --family) as a scenario file");
  gen->add_option("--family", g->family, "street, corridors, corner or forest");
  gen->add_option("--world", g->world, "world index (>= 0)");
  gen->add_option("--world-seed", g->world_seed,
                  "seed of the family's worlds (default 1, as spot eval)");
  gen->add_option("--out", g->out, "the YAML file to write");
  gen->add_flag("--force", g->force, "overwrite an existing file");
  gen->callback([&action, g]() { action = [g]() { return run_generate(*g); }; });
}

}  // namespace spot::cli

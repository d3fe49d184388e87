// `spot profile` (SPEC §5): the planner in closed loop with every stage
// timed; writes report.md, report.html and trace.json (tools/sim/profile.hpp,
// docs/profiling.md).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "spot/error.hpp"
#include "tools/cli/commands.hpp"
#include "tools/common/output_dir.hpp"
#include "tools/sim/profile.hpp"
#include "tools/sim/scenario.hpp"

namespace spot::cli {
namespace {

struct ProfileArgs {
  std::vector<std::string> scenarios;
  std::string method = "spot";
  std::uint64_t seed = 1;
  int seeds = 1;
  double time = 15.0;
  double trial_wall = 5.0;
  int threads = 2;
  bool scaling = true;
  std::string scaling_scenario;
  std::string out = "out/profile";
  bool quiet = false;
};

sim::Scenario scenario_option(const std::string& value, const char* option) {
  try {
    return sim::resolve_scenario(value);
  } catch (const InvalidArgument& e) {
    std::string message = option;
    message.append(": ").append(e.what());
    throw InvalidArgument(message);
  }
}

int run_profile(const ProfileArgs& a) {
  sim::ProfileOptions o;
  if (a.scenarios.empty()) {
    for (const std::string& n : sim::default_scenario_names())
      o.scenarios.push_back(sim::builtin_scenario(n));
  } else {
    for (const std::string& s : a.scenarios)
      o.scenarios.push_back(scenario_option(s, "--scenario"));
  }
  o.method = sim::parse_method(a.method, "--method");
  o.seed = a.seed;
  o.seeds = a.seeds;
  o.time_cap_s = a.time;
  o.trial_wall_cap_s = a.trial_wall;
  o.threads = a.threads;
  o.scaling = a.scaling;
  // The variants run on one scenario: the given one, else the first
  // --scenario, else corner (the shipped scenario with the busiest cycle mix).
  if (!a.scaling_scenario.empty()) {
    o.scaling_scenario = scenario_option(a.scaling_scenario, "--scaling-scenario");
  } else if (!a.scenarios.empty()) {
    o.scaling_scenario = o.scenarios.front();
  } else {
    o.scaling_scenario = sim::builtin_scenario("corner");
  }
  if (!a.quiet) {
    o.progress = [](int index, int count, const std::string& label) {
      std::fprintf(stderr, "[%d/%d] %s\n", index + 1, count, label.c_str());
    };
  }
  o.validate();
  tools::make_output_dir(a.out, "--out");
  const sim::ProfileResult result = sim::run_profile(o);
  sim::write_profile(result, a.out);
  std::vector<double> cycles;
  for (int i : result.main_runs)
    for (const sim::ProfileStep& s : result.runs[static_cast<std::size_t>(i)].steps)
      if (s.replan) cycles.push_back(s.times.total);
  const sim::SampleStats st = sim::sample_stats(cycles);
  std::printf(
      "%zu trial(s) in %.1f s (wall); main runs: %d cycles, median %.3f ms, p99 %.3f ms, max %.3f "
      "ms\n",
      result.runs.size(), result.wall_s, st.count, st.median * 1e3, st.p99 * 1e3, st.max * 1e3);
  std::printf("wrote %s/report.md, %s/report.html, %s/trace.json\n", a.out.c_str(), a.out.c_str(),
              a.out.c_str());
  return 0;
}

}  // namespace

void register_profile(CLI::App& app, Action& action) {
  auto a = std::make_shared<ProfileArgs>();
  CLI::App* p = app.add_subcommand(
      "profile", "planner stage timings in closed loop: report.md/.html, trace.json (Perfetto)");
  p->add_option("--scenario", a->scenarios,
                "scenario file or builtin name; repeatable; default: all builtins");
  p->add_option("--method", a->method, "spot, spot_star, ego or aasa")->capture_default_str();
  p->add_option("--seed", a->seed, "seed of the first trial")->capture_default_str();
  p->add_option("--seeds", a->seeds, "trials per scenario (seeds seed .. seed+N-1)")
      ->capture_default_str();
  p->add_option("--time", a->time, "simulated seconds per trial at most")->capture_default_str();
  p->add_option("--trial-wall", a->trial_wall,
                "wall seconds per trial at most (0: no cap); a trial past it stops")
      ->capture_default_str();
  p->add_option("--threads", a->threads, "planner threads of the main runs")->capture_default_str();
  p->add_flag("!--no-scaling", a->scaling, "skip the thread and map-size scaling variants");
  p->add_option("--scaling-scenario", a->scaling_scenario,
                "scenario of the scaling variants (default: the first --scenario, else corner)");
  p->add_option("--out", a->out, "output directory")->capture_default_str();
  p->add_flag("--quiet", a->quiet, "no progress lines");
  p->callback([&action, a]() { action = [a]() { return run_profile(*a); }; });
}

}  // namespace spot::cli

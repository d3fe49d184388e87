// Running many trials on a thread pool (tools/sim/evaluate.hpp).
#include "tools/sim/evaluate.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <chrono>
#include <exception>
#include <mutex>
#include <thread>

#include "spot/error.hpp"
#include "tools/sim/family.hpp"

namespace spot::sim {

std::string family_group(const std::string& family) {
  return std::string("family-").append(family);
}

EvalRun evaluate(const EvalOptions& o) {
  if (o.scenarios.empty() && o.families.empty())
    throw InvalidArgument("--scenario: no scenario to run");
  for (const FamilySpec& f : o.families) {
    const auto& names = family_names();
    if (std::find(names.begin(), names.end(), f.name) == names.end())
      generate_world(f.name, 0, f.world_seed, "--family");  // throws, naming the families
    if (f.worlds < 1 || f.worlds > 100000)
      throw InvalidArgument("--worlds: must be in [1, 100000]");
  }
  if (o.methods.empty()) throw InvalidArgument("--methods: no method to run");
  if (o.trials < 1 || o.trials > 100000) throw InvalidArgument("--trials: must be in [1, 100000]");
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count)
    throw InvalidArgument("--shard: expected K/N with 0 <= K < N");
  o.sim.validate();
  struct Job {
    std::size_t scenario;  // index into o.scenarios, then o.scenarios.size() + family index
    Method method;
    int trial;
  };
  std::vector<Job> jobs;
  std::size_t index = 0;
  for (std::size_t s = 0; s < o.scenarios.size(); ++s)
    for (Method m : o.methods)
      for (int k = 0; k < o.trials; ++k, ++index)
        if (static_cast<int>(index % static_cast<std::size_t>(o.shard_count)) == o.shard_index)
          jobs.push_back({s, m, k});
  for (std::size_t f = 0; f < o.families.size(); ++f)
    for (Method m : o.methods)
      for (int k = 0; k < o.families[f].worlds; ++k, ++index)
        if (static_cast<int>(index % static_cast<std::size_t>(o.shard_count)) == o.shard_index)
          jobs.push_back({o.scenarios.size() + f, m, k});

  EvalRun run;
  run.records.resize(jobs.size());
  if (o.keep_logs) run.logs.resize(jobs.size());
  const auto t0 = std::chrono::steady_clock::now();
  std::atomic<std::size_t> next{0};
  std::mutex lock;
  int done = 0;
  std::exception_ptr failure;
  const auto worker = [&]() {
    for (;;) {
      const std::size_t j = next.fetch_add(1);
      if (j >= jobs.size()) return;
      {
        std::lock_guard<std::mutex> g(lock);
        if (failure) return;
      }
      try {
        const Job& job = jobs[j];
        const bool family = job.scenario >= o.scenarios.size();
        Scenario world;
        if (family) {
          const FamilySpec& f = o.families[job.scenario - o.scenarios.size()];
          world = generate_world(f.name, job.trial, f.world_seed, "--family");
        }
        const Scenario& sc = family ? world : o.scenarios[job.scenario];
        const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(job.trial);
        TrialLog log = run_trial(sc, job.method, seed, o.sim);
        TrialRecord rec;
        rec.scenario =
            family ? family_group(o.families[job.scenario - o.scenarios.size()].name) : sc.name;
        rec.method = to_string(job.method);
        rec.seed = seed;
        rec.trial = job.trial;
        rec.metrics = compute_metrics(log, o.sim.d_f);
        std::lock_guard<std::mutex> g(lock);
        run.records[j] = rec;
        if (o.keep_logs && (!family || job.trial == 0)) run.logs[j] = std::move(log);
        ++done;
        if (o.progress) o.progress(done, static_cast<int>(jobs.size()), rec);
      } catch (...) {
        std::lock_guard<std::mutex> g(lock);
        if (!failure) failure = std::current_exception();
        return;
      }
    }
  };
  int threads =
      o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::max(1, std::min<int>(threads, static_cast<int>(jobs.size())));
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  run.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return run;
}

nlohmann::json evaluation_config(const EvalOptions& o, const nlohmann::json& extra) {
  nlohmann::json config;
  config["scenarios"] = nlohmann::json::array();
  for (const Scenario& s : o.scenarios)
    config["scenarios"].push_back({{"name", s.name}, {"source", s.source}});
  config["methods"] = nlohmann::json::array();
  for (Method m : o.methods) config["methods"].push_back(to_string(m));
  config["trials"] = o.trials;
  if (!o.families.empty()) {  // absent without families: results.json as before them
    config["families"] = nlohmann::json::array();
    for (const FamilySpec& f : o.families)
      config["families"].push_back(
          {{"name", f.name}, {"worlds", f.worlds}, {"world_seed", f.world_seed}});
  }
  config["seed"] = o.seed;
  config["d_f"] = o.sim.d_f;
  config["camera_range"] = o.sim.camera_range;
  if (!o.sim.opportunity_bound) config["opportunity_bound"] = false;
  if (!std::isnan(o.sim.recognized_weight)) config["recognized_weight"] = o.sim.recognized_weight;
  // The planner options below: absent when not set (results.json as before them).
  if (!std::isnan(o.sim.velocity_shrinkage))
    config["velocity_shrinkage"] = o.sim.velocity_shrinkage;
  if (!std::isnan(o.sim.obstacle_growth)) config["obstacle_growth"] = o.sim.obstacle_growth;
  if (o.sim.reallocation_iterations >= 0)
    config["reallocation_iterations"] = o.sim.reallocation_iterations;
  if (o.sim.escape_directions >= 0) config["escape_directions"] = o.sim.escape_directions;
  if (!std::isnan(o.sim.escape_time)) config["escape_time"] = o.sim.escape_time;
  if (!std::isnan(o.sim.escape_enough)) config["escape_enough"] = o.sim.escape_enough;
  if (!std::isnan(o.sim.escape_trigger)) config["escape_trigger"] = o.sim.escape_trigger;
  if (o.sim.camera_keep.mode != CameraKeep::off) {  // absent when off: results.json as before
    const CameraKeepParams& k = o.sim.camera_keep;
    config["camera_keep"] = {{"mode", to_string(k.mode)},
                             {"weight", k.weight},
                             {"distance", k.distance},
                             {"horizon", k.horizon},
                             {"dt", k.dt}};
  }
  if (o.sim.faults.enabled) config["faults"] = o.sim.faults.to_json();  // absent without --faults
  for (const auto& [key, value] : extra.items()) config[key] = value;
  return config;
}

Results summarize_run(const EvalOptions& o, const EvalRun& run, const nlohmann::json& extra) {
  std::vector<std::string> scenario_order, method_order;
  for (const Scenario& s : o.scenarios) scenario_order.push_back(s.name);
  for (const FamilySpec& f : o.families) scenario_order.push_back(family_group(f.name));
  for (Method m : o.methods) method_order.push_back(to_string(m));
  return summarize(run.records, evaluation_config(o, extra), scenario_order, method_order);
}

}  // namespace spot::sim

// Running many trials (spot eval): the job list scenario × method × trial,
// optionally one shard of it, executed on a pool of threads. Trial k of every
// scenario and method uses seed base_seed + k (common random numbers across
// methods). Results come back in job order whatever the thread count, so a
// run is reproducible on any machine.
//
// Families (family.hpp) come after the fixed scenarios in the job list, as
// family × method × world: each family is one group whose records have
// scenario "family-<name>", and its trial k flies world k of
// generate_world(name, k, world_seed) with seed base_seed + k, so every
// method flies the same worlds with the same seeds. The worlds are
// generated inside the workers (a few ms each).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "tools/sim/report.hpp"
#include "tools/sim/scenario.hpp"
#include "tools/sim/trial.hpp"

namespace spot::sim {

struct FamilySpec {
  std::string name;  // one of family_names()
  int worlds = 0;    // worlds 0 .. worlds − 1, one trial each per method
  std::uint64_t world_seed = 1;
};

// The record (and table) name of a family's group: "family-<name>".
std::string family_group(const std::string& family);

struct EvalOptions {
  std::vector<Scenario> scenarios;
  std::vector<FamilySpec> families;  // evaluated after the scenarios
  std::vector<Method> methods;
  int trials = 10;
  std::uint64_t seed = 1;
  int jobs = 0;         // worker threads; 0 = the hardware's
  int shard_index = 0;  // run jobs j with j % shard_count == shard_index
  int shard_count = 1;
  SimConfig sim;
  bool keep_logs = true;  // keep every trial's log (for pictures); of a family only world 0's
  // Called after each finished trial (from the worker, under a lock).
  std::function<void(int done, int total, const TrialRecord& last)> progress;
};

struct EvalRun {
  std::vector<TrialRecord> records;  // job order
  std::vector<TrialLog> logs;        // same order when keep_logs
  double wall_time_s = 0.0;
};

// Throws spot::InvalidArgument for bad options (naming the option).
EvalRun evaluate(const EvalOptions& options);

// The "config" block of results.json for `options` (scenarios, methods,
// trials, families, seed, d_f, camera_range, recognized_weight), with the
// keys of `extra` (e.g. "shard", "build") added; and the run summarized with
// the tables' orders (fixed scenarios, then family groups; methods as
// given). What `spot eval` and spot.sim.evaluate write.
nlohmann::json evaluation_config(const EvalOptions& options,
                                 const nlohmann::json& extra = nlohmann::json::object());
Results summarize_run(const EvalOptions& options, const EvalRun& run,
                      const nlohmann::json& extra = nlohmann::json::object());

}  // namespace spot::sim

// Aggregating trials into the Table II shaped results and writing them:
// results.json (schema SPEC §7), results.csv (one row per trial),
// report.md; merging shard result files (spot merge).
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tools/sim/trial_log.hpp"

namespace spot::sim {

// One trial's identity and metrics (what a shard keeps of a trial).
struct TrialRecord {
  std::string scenario, method;
  std::uint64_t seed = 0;
  int trial = 0;  // index within (scenario, method)
  TrialMetrics metrics;
};

// Means and spreads over the trials of one (scenario, method).
struct MethodSummary {
  int trials = 0;
  double success_ratio = 0.0;              // [0, 1]
  double lead_time_s = 0.0, lead_time_sd = 0.0;    // over trials with an encounter
  double coverage_ratio = 0.0, coverage_sd = 0.0;  // [0, 1]
  int trials_with_encounter = 0;
  double path_length_m = 0.0, flight_time_s = 0.0;  // means over successful trials (NaN if none)
  double min_dynamic_clearance_m = 0.0;            // min over trials
  double planner_ms_median = 0.0, planner_ms_p99 = 0.0;  // over all cycles' medians / p99s
  int collisions = 0, timeouts = 0;
};

struct Results {
  nlohmann::json config;  // what produced them (scenarios, methods, trials, seed, d_f, commit)
  std::vector<std::string> scenario_order, method_order;
  std::map<std::string, std::map<std::string, MethodSummary>> scenarios;  // [scenario][method]
  std::map<std::string, MethodSummary> average;  // mean over the scenarios in `average_over`
  std::vector<std::string> average_over;          // scenarios averaged (default: all except forest? see report.cc)
  std::vector<TrialRecord> trials;
};

// The paper's Table II (averaged over its scenarios), for comparison.
struct PaperRow {
  double success, lead_time_s, coverage;
};
const std::map<std::string, PaperRow>& paper_table2();

Results summarize(std::vector<TrialRecord> trials, nlohmann::json config,
                  const std::vector<std::string>& scenario_order,
                  const std::vector<std::string>& method_order);

nlohmann::json to_json(const Results& results);          // SPEC §7 schema, plus "trials": [...]
Results results_from_json(const nlohmann::json& j, const std::string& source);  // InvalidArgument naming source/key
void write_results(const Results& results, const std::string& out_dir);  // results.json, results.csv, report.md
std::string table_text(const Results& results);  // the Table II shaped table for the terminal
// Combines shard results (same config apart from the shard) into one.
Results merge(const std::vector<Results>& shards);

}  // namespace spot::sim

// Aggregating trials into the Table II shaped results and writing them:
// results.json (schema SPEC §7), results.csv (one row per trial),
// report.md; merging shard result files (spot merge).
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tools/sim/stats.hpp"
#include "tools/sim/trial_log.hpp"

namespace spot::sim {

// One trial's identity and metrics (what a shard keeps of a trial).
struct TrialRecord {
  std::string scenario, method;
  std::uint64_t seed = 0;
  int trial = 0;  // index within (scenario, method)
  TrialMetrics metrics;
};

// Means and spreads over the trials of one (scenario, method). Spreads are
// sample standard deviations (n − 1; 0 for one value); a mean or spread over
// no values is NaN (null in JSON).
struct MethodSummary {
  int trials = 0;
  double success_ratio = 0.0;                      // [0, 1]
  double lead_time_s = 0.0, lead_time_sd = 0.0;    // over trials with an encounter
  double coverage_ratio = 0.0, coverage_sd = 0.0;  // [0, 1], over trials with an encounter
  int trials_with_encounter = 0;
  double path_length_m = 0.0, flight_time_s = 0.0;  // means over successful trials (NaN if none)
  double min_dynamic_clearance_m = 0.0;             // min over trials (+inf without pedestrians)
  // Means over the trials of each trial's median / p99 planner time (ms).
  double planner_ms_median = 0.0, planner_ms_p99 = 0.0;
  int collisions = 0, timeouts = 0;

  // Intervals and the opportunity bound (docs/simulator.md, "Opportunity
  // bound" and "Statistics"; tools/sim/stats.hpp). Per scenario they are
  // over its trials; in `average` over the pooled trials of the averaged
  // scenarios (the fields above stay means of the per-scenario values).
  Interval success_ci;                 // Wilson 95 %
  Interval lead_time_ci, coverage_ci;  // bootstrap 95 % of the means above
  int encounters = 0;                  // over all trials
  // Means over the trials with an encounter of each trial's possible lead
  // and possible coverage (NaN without the bound), with bootstrap 95 %.
  double lead_possible_s = 0.0, coverage_possible_ratio = 0.0;
  Interval lead_possible_ci, coverage_possible_ci;
  double missed_lead_s = 0.0;  // mean over encounters of lead_possible − lead
  // Σ lead / Σ lead_possible over the encounters with lead_possible >
  // kEfficiencyMinLead, and Σ time detected / Σ time detectable within d_f
  // over the encounters with detectable time; bootstrap 95 % over encounters.
  Ratio camera_efficiency, coverage_efficiency;
};

// Encounters whose possible lead is at most this (s) carry no lead to
// achieve: they are left out of camera_efficiency (SPEC §8).
inline constexpr double kEfficiencyMinLead = 0.2;

// A paired comparison of method `a` against `b` over the trials with the
// same (scenario, trial index), hence the same world and seed: per-trial
// differences a − b of the success, lead time, coverage and the bound.
struct PairedComparison {
  std::string a, b;
  PairedSuccess success;
  PairedDifference lead_time, coverage, lead_possible, coverage_possible;
};

struct Results {
  nlohmann::json config;  // what produced them (scenarios, methods, trials, seed, d_f, commit)
  std::vector<std::string> scenario_order, method_order;
  std::map<std::string, std::map<std::string, MethodSummary>> scenarios;  // [scenario][method]
  std::map<std::string, MethodSummary> average;  // mean over the scenarios in `average_over`
  // The scenarios averaged: the paper's {street, corner, museum} among those
  // present, or every present scenario when none of those is (see summarize).
  std::vector<std::string> average_over;
  std::vector<TrialRecord> trials;
  // SPOT against each other competitor present (spot_star, ego, aasa), per
  // scenario and over the trials of `average_over` pooled ("average").
  std::map<std::string, std::vector<PairedComparison>> paired;
};

// How much of what was possible a (scenario, method) achieved, from the
// summaries (docs/simulator.md "Verdicts"): "geometry-bound" when the
// possible lead is under 0.5 s for every method; else "trajectory-bound"
// when a paired difference of the possible lead between SPOT and another
// method is at least kVerdictMinDifference with an interval that excludes 0,
// "camera-bound" when some method's (omni aside) camera efficiency is under
// 0.8, both joined when both hold; else "none" (every camera gets what the
// geometry allows). "n/a" without the bound.
inline constexpr double kVerdictMinDifference = 0.2;  // s
std::string verdict(const Results& results, const std::string& scenario);

// The paper's Table II (averaged over its scenarios), for comparison.
struct PaperRow {
  double success, lead_time_s, coverage;
};
const std::map<std::string, PaperRow>&
paper_table2();  // keys spot, spot_star, ego, aasa; ratios in [0, 1]

// How tables and pictures name a method: "SPOT", "SPOT*", "EGO", "AASA";
// any other name unchanged.
std::string method_display_name(const std::string& method);

// Groups the records by (scenario, method) and summarizes them. The orders
// list the scenarios and methods in the order tables show them; names present
// in the records but not in an order are appended in order of appearance,
// names without records are dropped. Records are sorted by (scenario,
// method, trial).
Results summarize(std::vector<TrialRecord> trials, nlohmann::json config,
                  const std::vector<std::string>& scenario_order,
                  const std::vector<std::string>& method_order);

// SPEC §7 schema ("config", "scenarios", "average", "average_over") plus
// "scenario_order", "method_order", "paired" (the PairedComparisons),
// "verdicts" (verdict() per scenario) and "trials" (one record per trial
// with its metrics, planner times in ms, its encounters). JSON has no NaN or infinity: both are
// written as null; reading back gives NaN, except +inf for the clearances
// (their only non-finite value).
nlohmann::json to_json(const Results& results);
// The "metrics" block of one trial as `spot run` writes it (and
// spot.sim.run_trial returns it): success, encounters, the achieved and
// possible lead and coverage, path, flight time, clearance, planner times.
nlohmann::json run_metrics_json(const TrialMetrics& metrics);
// Throws InvalidArgument "<source>: <key path>: <reason>" (e.g.
// "a.json: trials[3].outcome: missing") on any missing or malformed field.
Results results_from_json(const nlohmann::json& j, const std::string& source);
// Creates out_dir and writes results.json, results.csv, report.md (which
// links the pictures <scenario>_<method>.png and table2.png in out_dir).
// Throws std::runtime_error naming the file it cannot write.
void write_results(const Results& results, const std::string& out_dir);
std::string table_text(const Results& results);  // the Table II shaped table for the terminal
// Combines shard results (same config apart from the "shard" key, which the
// merged config drops) into one by summarizing all their trial records.
// Throws InvalidArgument naming the conflict: differing configs, or the same
// (scenario, method, trial) in two shards.
Results merge(const std::vector<Results>& shards);

}  // namespace spot::sim

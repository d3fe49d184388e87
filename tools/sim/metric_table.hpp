// The metrics of the simulator's reports, each named once (issue #15): its
// key in results.json and results.csv, its column in the tables (the
// Table-II print of `spot eval`, report.md), unit, decimals, and how a
// method's trials are aggregated into its MethodSummary (report.hpp). The
// writers and the reader of results.json, the CSV writer and the tables
// take keys, labels and formats from here (tools/sim/report.cc).
#pragma once

#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "tools/sim/report.hpp"
#include "tools/sim/trial_log.hpp"

namespace spot::sim {

// How summarize() turns a method's trials into one value (docs/simulator.md
// "Metrics"; the means ignore NaN).
enum class Aggregation {
  share_of_trials,      // the fraction of the trials (success)
  mean_with_encounter,  // mean over the trials with an encounter (sd alongside)
  mean_of_successes,    // mean over the successful trials
  mean_of_trials,       // mean over all trials
  minimum,              // the smallest over the trials
  mean_of_encounters,   // mean over the encounters of all trials
  none,                 // per trial only
};
const char* to_string(Aggregation a);

struct Metric {
  std::string_view key;        // results.json (per trial and per summary) and results.csv
  std::string_view label;      // column header of the tables, unit included ("lead time s")
  std::string_view unit;       // of the shown value: "s", "m", "ms", "%" or ""
  int decimals = 2;            // of the shown value
  double display_scale = 1.0;  // stored value → shown (a ratio shown in % : 100)
  Aggregation aggregation = Aggregation::none;
  // The per-trial value (null: summary only) and its factor to the key's
  // unit (TrialMetrics holds s, the key ms: 1e3; the reader multiplies by
  // 1 / trial_scale).
  double TrialMetrics::*trial = nullptr;
  double trial_scale = 1.0;
  double MethodSummary::*summary = nullptr;  // the summary's value (null: per trial only)
  // What a null in results.json reads as (NaN; +inf for the clearance
  // without pedestrians), and whether the key may be absent (keys added
  // after the first schema: results of older runs still read).
  double null_value = std::numeric_limits<double>::quiet_NaN();
  bool optional = false;
  bool csv = true;  // a column of results.csv (in the table's order)
};

// Every metric, in results.csv's column order.
const std::vector<Metric>& metrics();
// The metric of `key`; throws std::out_of_range for an unknown key.
const Metric& metric(std::string_view key);

}  // namespace spot::sim

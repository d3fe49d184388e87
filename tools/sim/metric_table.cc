// The metric table (tools/sim/metric_table.hpp).
#include "tools/sim/metric_table.hpp"

#include <limits>
#include <stdexcept>
#include <string>

namespace spot::sim {

const char* to_string(Aggregation a) {
  switch (a) {
    case Aggregation::share_of_trials:
      return "share of the trials";
    case Aggregation::mean_with_encounter:
      return "mean over the trials with an encounter";
    case Aggregation::mean_of_successes:
      return "mean over the successful trials";
    case Aggregation::mean_of_trials:
      return "mean over the trials";
    case Aggregation::minimum:
      return "minimum over the trials";
    case Aggregation::mean_of_encounters:
      return "mean over the encounters";
    case Aggregation::none:
      return "per trial only";
  }
  return "?";
}

const std::vector<Metric>& metrics() {
  using A = Aggregation;
  using T = TrialMetrics;
  using S = MethodSummary;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  // key, label, unit, decimals, display scale, aggregation, trial value,
  // trial scale, summary value, null value, optional, csv
  static const std::vector<Metric> table = {
      {"success_ratio", "success %", "%", 1, 100.0, A::share_of_trials, nullptr, 1.0,
       &S::success_ratio, kNaN, false, false},
      {"lead_time_s", "lead time s", "s", 2, 1.0, A::mean_with_encounter, &T::lead_time, 1.0,
       &S::lead_time_s},
      {"coverage_ratio", "coverage %", "%", 1, 100.0, A::mean_with_encounter, &T::coverage, 1.0,
       &S::coverage_ratio},
      {"path_length_m", "path length m", "m", 1, 1.0, A::mean_of_successes, &T::path_length, 1.0,
       &S::path_length_m},
      {"flight_time_s", "flight time s", "s", 1, 1.0, A::mean_of_successes, &T::flight_time, 1.0,
       &S::flight_time_s},
      {"min_dynamic_clearance_m", "min dynamic clearance m", "m", 2, 1.0, A::minimum,
       &T::min_dynamic_clearance, 1.0, &S::min_dynamic_clearance_m, kInf},
      {"planner_ms_median", "planner ms median", "ms", 2, 1.0, A::mean_of_trials,
       &T::planner_time_median, 1e3, &S::planner_ms_median},
      {"planner_ms_p99", "planner ms p99", "ms", 2, 1.0, A::mean_of_trials, &T::planner_time_p99,
       1e3, &S::planner_ms_p99},
      {"lead_possible_s", "possible lead s", "s", 2, 1.0, A::mean_with_encounter, &T::lead_possible,
       1.0, &S::lead_possible_s, kNaN, true},
      {"coverage_possible_ratio", "possible coverage %", "%", 1, 100.0, A::mean_with_encounter,
       &T::coverage_possible, 1.0, &S::coverage_possible_ratio, kNaN, true},
      {"missed_lead_s", "missed s", "s", 2, 1.0, A::mean_of_encounters, &T::missed_lead, 1.0,
       &S::missed_lead_s, kNaN, true},
      {"planner_ms_max", "planner ms max", "ms", 2, 1.0, A::none, &T::planner_time_max, 1e3,
       nullptr, kNaN, false, false},
  };
  return table;
}

const Metric& metric(std::string_view key) {
  for (const Metric& m : metrics())
    if (m.key == key) return m;
  throw std::out_of_range("no metric '" + std::string(key) + "'");
}

}  // namespace spot::sim

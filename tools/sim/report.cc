// Aggregation of trials into Table II shaped results and their files
// (tools/sim/report.hpp): summaries per (scenario, method) and averaged over
// scenarios, results.json (SPEC §7) and its reader, results.csv, report.md,
// the terminal table, and the merge of shard results.
#include "tools/sim/report.hpp"
#include "tools/sim/metric_table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "spot/error.hpp"
#include "tools/common/atomic_file.hpp"

namespace spot::sim {

namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------- statistics

double mean_of(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

// Sample standard deviation (n − 1); 0 for one value, NaN for none.
double sd_of(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  if (v.size() == 1) return 0.0;
  const double m = mean_of(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

void push_finite(std::vector<double>& v, double x) {
  if (std::isfinite(x)) v.push_back(x);
}

// The fields of MethodSummary from the intervals on (over `group`'s trials).
void add_intervals_and_bound(MethodSummary& s, const std::vector<const TrialRecord*>& group) {
  int successes = 0;
  std::vector<double> lead, coverage, lead_possible, coverage_possible, missed;
  std::vector<double> eff_num, eff_den, cov_num, cov_den;
  s.encounters = 0;
  for (const TrialRecord* r : group) {
    const TrialMetrics& m = r->metrics;
    successes += m.success ? 1 : 0;
    s.encounters += m.encounters;
    if (m.encounters > 0) {
      push_finite(lead, m.lead_time);
      push_finite(coverage, m.coverage);
      push_finite(lead_possible, m.lead_possible);
      push_finite(coverage_possible, m.coverage_possible);
    }
    for (const Encounter& e : m.encounter_list) {
      if (std::isnan(e.lead_possible)) continue;
      missed.push_back(e.lead_possible - e.lead);
      if (e.lead_possible > kEfficiencyMinLead) {
        eff_num.push_back(e.lead);
        eff_den.push_back(e.lead_possible);
      }
      if (e.within_detectable > 0.0) {
        cov_num.push_back(e.within_detected);
        cov_den.push_back(e.within_detectable);
      }
    }
  }
  s.success_ci = wilson_interval(successes, static_cast<int>(group.size()));
  s.lead_time_ci = bootstrap_mean_interval(lead);
  s.coverage_ci = bootstrap_mean_interval(coverage);
  s.lead_possible_s = mean_of(lead_possible);
  s.lead_possible_ci = bootstrap_mean_interval(lead_possible);
  s.coverage_possible_ratio = mean_of(coverage_possible);
  s.coverage_possible_ci = bootstrap_mean_interval(coverage_possible);
  s.missed_lead_s = mean_of(missed);
  s.camera_efficiency = pooled_ratio(eff_num, eff_den);
  s.coverage_efficiency = pooled_ratio(cov_num, cov_den);
}

// SPOT against `b` over the trials of `scenarios` with the same (scenario,
// trial index).
PairedComparison compare(const std::vector<TrialRecord>& trials,
                         const std::vector<std::string>& scenarios, const std::string& a,
                         const std::string& b) {
  std::map<std::pair<std::string, int>, const TrialRecord*> of_b;
  for (const TrialRecord& r : trials)
    if (r.method == b) of_b[{r.scenario, r.trial}] = &r;
  std::vector<std::uint8_t> success_a, success_b;
  std::vector<double> lead_a, lead_b, cov_a, cov_b, lp_a, lp_b, cp_a, cp_b;
  for (const TrialRecord& r : trials) {
    if (r.method != a ||
        std::find(scenarios.begin(), scenarios.end(), r.scenario) == scenarios.end())
      continue;
    const auto it = of_b.find({r.scenario, r.trial});
    if (it == of_b.end()) continue;
    const TrialMetrics &ma = r.metrics, &mb = it->second->metrics;
    success_a.push_back(ma.success ? 1 : 0);
    success_b.push_back(mb.success ? 1 : 0);
    lead_a.push_back(ma.lead_time);
    lead_b.push_back(mb.lead_time);
    cov_a.push_back(ma.coverage);
    cov_b.push_back(mb.coverage);
    lp_a.push_back(ma.lead_possible);
    lp_b.push_back(mb.lead_possible);
    cp_a.push_back(ma.coverage_possible);
    cp_b.push_back(mb.coverage_possible);
  }
  PairedComparison c;
  c.a = a;
  c.b = b;
  c.success = paired_success(success_a, success_b);
  c.lead_time = paired_difference(lead_a, lead_b);
  c.coverage = paired_difference(cov_a, cov_b);
  c.lead_possible = paired_difference(lp_a, lp_b);
  c.coverage_possible = paired_difference(cp_a, cp_b);
  return c;
}

MethodSummary summarize_group(const std::vector<const TrialRecord*>& group) {
  MethodSummary s;
  s.trials = static_cast<int>(group.size());
  std::vector<double> lead, coverage, path, flight, planner_median, planner_p99;
  int successes = 0;
  s.min_dynamic_clearance_m = kInf;
  for (const TrialRecord* r : group) {
    const TrialMetrics& m = r->metrics;
    if (m.success) {
      ++successes;
      push_finite(path, m.path_length);
      push_finite(flight, m.flight_time);
    }
    if (m.outcome == TrialOutcome::collision) ++s.collisions;
    if (m.outcome == TrialOutcome::timeout) ++s.timeouts;
    if (m.encounters > 0) {
      ++s.trials_with_encounter;
      push_finite(lead, m.lead_time);
      push_finite(coverage, m.coverage);
    }
    // fmin ignores NaN (a record read back without a value).
    s.min_dynamic_clearance_m = std::fmin(s.min_dynamic_clearance_m, m.min_dynamic_clearance);
    push_finite(planner_median, m.planner_time_median * 1e3);
    push_finite(planner_p99, m.planner_time_p99 * 1e3);
  }
  s.success_ratio = s.trials > 0 ? static_cast<double>(successes) / s.trials : kNaN;
  s.lead_time_s = mean_of(lead);
  s.lead_time_sd = sd_of(lead);
  s.coverage_ratio = mean_of(coverage);
  s.coverage_sd = sd_of(coverage);
  s.path_length_m = mean_of(path);
  s.flight_time_s = mean_of(flight);
  s.planner_ms_median = mean_of(planner_median);
  s.planner_ms_p99 = mean_of(planner_p99);
  add_intervals_and_bound(s, group);
  return s;
}

// The average over scenarios of per-scenario summaries: counts are summed,
// the clearance is the minimum, every other field is the mean of the
// per-scenario values that are not NaN (so a scenario where a method had no
// encounter does not blank its averaged lead time).
MethodSummary average_of(const std::vector<const MethodSummary*>& parts) {
  MethodSummary a;
  a.min_dynamic_clearance_m = kInf;
  std::vector<double> success, lead, lead_sd, coverage, coverage_sd, path, flight, p50, p99;
  for (const MethodSummary* p : parts) {
    a.trials += p->trials;
    a.trials_with_encounter += p->trials_with_encounter;
    a.collisions += p->collisions;
    a.timeouts += p->timeouts;
    a.min_dynamic_clearance_m = std::fmin(a.min_dynamic_clearance_m, p->min_dynamic_clearance_m);
    push_finite(success, p->success_ratio);
    push_finite(lead, p->lead_time_s);
    push_finite(lead_sd, p->lead_time_sd);
    push_finite(coverage, p->coverage_ratio);
    push_finite(coverage_sd, p->coverage_sd);
    push_finite(path, p->path_length_m);
    push_finite(flight, p->flight_time_s);
    push_finite(p50, p->planner_ms_median);
    push_finite(p99, p->planner_ms_p99);
  }
  a.success_ratio = mean_of(success);
  a.lead_time_s = mean_of(lead);
  a.lead_time_sd = mean_of(lead_sd);
  a.coverage_ratio = mean_of(coverage);
  a.coverage_sd = mean_of(coverage_sd);
  a.path_length_m = mean_of(path);
  a.flight_time_s = mean_of(flight);
  a.planner_ms_median = mean_of(p50);
  a.planner_ms_p99 = mean_of(p99);
  return a;
}

// `order` entries that occur in `present`, then the rest of `present` in its order.
std::vector<std::string> ordered_names(const std::vector<std::string>& order,
                                       const std::vector<std::string>& present) {
  std::vector<std::string> out;
  const std::set<std::string> present_set(present.begin(), present.end());
  for (const std::string& name : order)
    if (present_set.count(name) && std::find(out.begin(), out.end(), name) == out.end())
      out.push_back(name);
  for (const std::string& name : present)
    if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
  return out;
}

std::size_t index_in(const std::vector<std::string>& names, const std::string& name) {
  return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
}

// ---------------------------------------------------------------- JSON

// JSON has no NaN or infinity: both are written as null.
json number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json interval_json(const Interval& i) { return json::array({number(i.lo), number(i.hi)}); }

json summary_json(const MethodSummary& s) {
  json j{{"trials", s.trials},
         {"lead_time_sd", number(s.lead_time_sd)},
         {"coverage_sd", number(s.coverage_sd)},
         {"trials_with_encounter", s.trials_with_encounter},
         {"collisions", s.collisions},
         {"timeouts", s.timeouts},
         {"success_ci", interval_json(s.success_ci)},
         {"lead_time_ci", interval_json(s.lead_time_ci)},
         {"coverage_ci", interval_json(s.coverage_ci)},
         {"encounters", s.encounters},
         {"lead_possible_ci", interval_json(s.lead_possible_ci)},
         {"coverage_possible_ci", interval_json(s.coverage_possible_ci)},
         {"camera_efficiency", number(s.camera_efficiency.value)},
         {"camera_efficiency_ci", interval_json(s.camera_efficiency.ci)},
         {"camera_efficiency_encounters", s.camera_efficiency.units},
         {"coverage_efficiency", number(s.coverage_efficiency.value)},
         {"coverage_efficiency_ci", interval_json(s.coverage_efficiency.ci)}};
  for (const Metric& def : metrics())  // the metric table's values (metric_table.hpp)
    if (def.summary != nullptr) j[std::string(def.key)] = number(s.*def.summary);
  return j;
}

json paired_difference_json(const PairedDifference& d) {
  return json{{"pairs", d.pairs},
              {"mean", number(d.mean)},
              {"ci", interval_json(d.ci)},
              {"plus", d.plus},
              {"minus", d.minus},
              {"ties", d.ties},
              {"sign_test_p", number(d.sign_p)}};
}

json paired_json(const PairedComparison& c) {
  return json{{"a", c.a},
              {"b", c.b},
              {"success",
               {{"pairs", c.success.pairs},
                {"both", c.success.both},
                {"only_a", c.success.only_a},
                {"only_b", c.success.only_b},
                {"neither", c.success.neither},
                {"difference", number(c.success.difference)},
                {"ci", interval_json(c.success.ci)},
                {"mcnemar_p", number(c.success.mcnemar_p)}}},
              {"lead_time_s", paired_difference_json(c.lead_time)},
              {"coverage_ratio", paired_difference_json(c.coverage)},
              {"lead_possible_s", paired_difference_json(c.lead_possible)},
              {"coverage_possible_ratio", paired_difference_json(c.coverage_possible)}};
}

}  // namespace

// The per-trial metrics of results.csv (metric_table.hpp) in their keys' units.
nlohmann::json run_metrics_json(const TrialMetrics& m) {
  json j{{"success", m.success}, {"encounters", m.encounters}};
  for (const Metric& def : metrics())
    if (def.trial != nullptr && def.csv)
      j[std::string(def.key)] = number(m.*def.trial * def.trial_scale);
  return j;
}

namespace {

json trial_json(const TrialRecord& r) {
  const TrialMetrics& m = r.metrics;
  json encounters = json::array();
  for (const Encounter& e : m.encounter_list)
    encounters.push_back({{"obstacle", e.obstacle},
                          {"t_enter_s", e.t_enter},
                          {"lead_s", e.lead},
                          {"lead_possible_s", number(e.lead_possible)},
                          {"within_s", e.within},
                          {"within_detected_s", e.within_detected},
                          {"within_detectable_s", number(e.within_detectable)}});
  json j = run_metrics_json(m);
  j["scenario"] = r.scenario;
  j["method"] = r.method;
  j["trial"] = r.trial;
  j["seed"] = r.seed;
  j["outcome"] = to_string(m.outcome);
  for (const Metric& def : metrics())  // the per-trial metrics not in results.csv
    if (def.trial != nullptr && !def.csv)
      j[std::string(def.key)] = number(m.*def.trial * def.trial_scale);
  j["first_detection_sample"] = m.first_detection_sample;
  j["first_detectable_sample"] = m.first_detectable_sample;
  j["encounter_list"] = encounters;
  if (m.report_robustness) {  // spot eval --faults, or a planner failure (tools/sim/faults.hpp)
    const RobustnessCounters& c = m.robustness;
    j["robustness"] = {
        {"planner_exceptions", c.planner_exceptions}, {"nonfinite_outputs", c.nonfinite_outputs},
        {"max_replan_gap_s", c.max_replan_gap},       {"frames_dropped", c.frames_dropped},
        {"frames_delivered", c.frames_delivered},     {"first_exception", c.first_exception}};
  }
  return j;
}

// Reads results.json back; every error names the source and the key path.
class JsonReader {
 public:
  explicit JsonReader(const std::string& source) : source_(source) {}

  [[noreturn]] void fail(const std::string& path, const std::string& reason) const {
    throw InvalidArgument(source_ + ": " + path + ": " + reason);
  }

  const json& field(const json& object, const std::string& path, const std::string& key) const {
    if (!object.is_object()) fail(path, "must be an object");
    const auto it = object.find(key);
    if (it == object.end()) fail(join(path, key), "missing");
    return *it;
  }

  const json& object(const json& parent, const std::string& path, const std::string& key) const {
    const json& v = field(parent, path, key);
    if (!v.is_object()) fail(join(path, key), "must be an object");
    return v;
  }

  const json& array(const json& parent, const std::string& path, const std::string& key) const {
    const json& v = field(parent, path, key);
    if (!v.is_array()) fail(join(path, key), "must be an array");
    return v;
  }

  // A number, or null for a value that was NaN (or `null_value`).
  double real(const json& parent, const std::string& path, const std::string& key,
              double null_value = kNaN) const {
    const json& v = field(parent, path, key);
    if (v.is_null()) return null_value;
    if (!v.is_number()) fail(join(path, key), "must be a number or null");
    return v.get<double>();
  }

  int integer(const json& parent, const std::string& path, const std::string& key) const {
    const json& v = field(parent, path, key);
    if (!v.is_number_integer()) fail(join(path, key), "must be an integer");
    const auto x = v.get<std::int64_t>();
    if (x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max())
      fail(join(path, key), "out of range");
    return static_cast<int>(x);
  }

  std::uint64_t unsigned_integer(const json& parent, const std::string& path,
                                 const std::string& key) const {
    const json& v = field(parent, path, key);
    if (!v.is_number_unsigned()) fail(join(path, key), "must be a non-negative integer");
    return v.get<std::uint64_t>();
  }

  bool boolean(const json& parent, const std::string& path, const std::string& key) const {
    const json& v = field(parent, path, key);
    if (!v.is_boolean()) fail(join(path, key), "must be true or false");
    return v.get<bool>();
  }

  std::string string(const json& parent, const std::string& path, const std::string& key) const {
    const json& v = field(parent, path, key);
    if (!v.is_string()) fail(join(path, key), "must be a string");
    return v.get<std::string>();
  }

  std::vector<std::string> strings(const json& parent, const std::string& path,
                                   const std::string& key) const {
    const json& v = array(parent, path, key);
    std::vector<std::string> out;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!v[i].is_string())
        fail(join(path, key) + "[" + std::to_string(i) + "]", "must be a string");
      out.push_back(v[i].get<std::string>());
    }
    return out;
  }

  // Keys added after the first schema (the opportunity bound, intervals):
  // optional, so results of older runs still read (as NaN / empty).
  double optional_real(const json& parent, const std::string& path, const std::string& key) const {
    return parent.is_object() && parent.contains(key) ? real(parent, path, key) : kNaN;
  }

  // A metric of the table (metric_table.hpp): null reads as its null value,
  // absent is NaN for an optional one.
  double value(const json& parent, const std::string& path, const Metric& def) const {
    const std::string key(def.key);
    if (def.optional) return optional_real(parent, path, key);
    return real(parent, path, key, def.null_value);
  }

  Interval interval(const json& parent, const std::string& path, const std::string& key) const {
    if (!parent.contains(key)) return {};
    const json& v = field(parent, path, key);
    if (!v.is_array() || v.size() != 2) fail(join(path, key), "must be an array [lo, hi]");
    Interval i;
    for (int k = 0; k < 2; ++k) {
      if (!v[k].is_null() && !v[k].is_number()) fail(join(path, key), "must hold numbers or null");
      (k == 0 ? i.lo : i.hi) = v[k].is_null() ? kNaN : v[k].get<double>();
    }
    return i;
  }

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  MethodSummary summary(const json& j, const std::string& path) const {
    if (!j.is_object()) fail(path, "must be an object");
    MethodSummary s;
    s.trials = integer(j, path, "trials");
    for (const Metric& def : metrics())  // the metric table's values (metric_table.hpp)
      if (def.summary != nullptr) s.*def.summary = value(j, path, def);
    s.lead_time_sd = real(j, path, "lead_time_sd");
    s.coverage_sd = real(j, path, "coverage_sd");
    s.trials_with_encounter = integer(j, path, "trials_with_encounter");
    s.collisions = integer(j, path, "collisions");
    s.timeouts = integer(j, path, "timeouts");
    s.success_ci = interval(j, path, "success_ci");
    s.lead_time_ci = interval(j, path, "lead_time_ci");
    s.coverage_ci = interval(j, path, "coverage_ci");
    s.encounters = j.contains("encounters") ? integer(j, path, "encounters") : 0;
    s.lead_possible_ci = interval(j, path, "lead_possible_ci");
    s.coverage_possible_ci = interval(j, path, "coverage_possible_ci");
    s.camera_efficiency.value = optional_real(j, path, "camera_efficiency");
    s.camera_efficiency.ci = interval(j, path, "camera_efficiency_ci");
    s.camera_efficiency.units = j.contains("camera_efficiency_encounters")
                                    ? integer(j, path, "camera_efficiency_encounters")
                                    : 0;
    s.coverage_efficiency.value = optional_real(j, path, "coverage_efficiency");
    s.coverage_efficiency.ci = interval(j, path, "coverage_efficiency_ci");
    return s;
  }

  TrialRecord trial(const json& j, const std::string& path) const {
    if (!j.is_object()) fail(path, "must be an object");
    TrialRecord r;
    r.scenario = string(j, path, "scenario");
    r.method = string(j, path, "method");
    r.trial = integer(j, path, "trial");
    r.seed = unsigned_integer(j, path, "seed");
    TrialMetrics& m = r.metrics;
    const std::string outcome = string(j, path, "outcome");
    if (outcome == "success")
      m.outcome = TrialOutcome::success;
    else if (outcome == "collision")
      m.outcome = TrialOutcome::collision;
    else if (outcome == "timeout")
      m.outcome = TrialOutcome::timeout;
    else
      fail(join(path, "outcome"),
           "must be success, collision or timeout (got \"" + outcome + "\")");
    m.success = boolean(j, path, "success");
    if (m.success != (m.outcome == TrialOutcome::success))
      fail(join(path, "success"), "disagrees with outcome \"" + outcome + "\"");
    m.encounters = integer(j, path, "encounters");
    if (m.encounters < 0) fail(join(path, "encounters"), "must be >= 0");
    for (const Metric& def : metrics())  // in the table's units (metric_table.hpp)
      if (def.trial != nullptr) m.*def.trial = value(j, path, def) * (1.0 / def.trial_scale);
    const json& first = array(j, path, "first_detection_sample");
    for (std::size_t i = 0; i < first.size(); ++i) {
      if (!first[i].is_number_integer())
        fail(join(path, "first_detection_sample") + "[" + std::to_string(i) + "]",
             "must be an integer");
      m.first_detection_sample.push_back(first[i].get<int>());
    }
    if (j.contains("robustness")) {  // optional: runs with --faults
      const json& c = j["robustness"];
      const std::string rp = join(path, "robustness");
      if (!c.is_object()) fail(rp, "must be an object");
      m.report_robustness = true;
      m.robustness.planner_exceptions = integer(c, rp, "planner_exceptions");
      m.robustness.nonfinite_outputs = integer(c, rp, "nonfinite_outputs");
      m.robustness.max_replan_gap = real(c, rp, "max_replan_gap_s");
      m.robustness.frames_dropped = integer(c, rp, "frames_dropped");
      m.robustness.frames_delivered = integer(c, rp, "frames_delivered");
      m.robustness.first_exception = string(c, rp, "first_exception");
    }
    if (j.contains("first_detectable_sample")) {
      const json& fd = array(j, path, "first_detectable_sample");
      for (std::size_t i = 0; i < fd.size(); ++i) {
        if (!fd[i].is_number_integer())
          fail(join(path, "first_detectable_sample") + "[" + std::to_string(i) + "]",
               "must be an integer");
        m.first_detectable_sample.push_back(fd[i].get<int>());
      }
    }
    if (j.contains("encounter_list")) {
      const json& list = array(j, path, "encounter_list");
      for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string at = join(path, "encounter_list") + "[" + std::to_string(i) + "]";
        Encounter e;
        e.obstacle = integer(list[i], at, "obstacle");
        e.t_enter = real(list[i], at, "t_enter_s");
        e.lead = real(list[i], at, "lead_s");
        e.lead_possible = real(list[i], at, "lead_possible_s");
        e.within = real(list[i], at, "within_s");
        e.within_detected = real(list[i], at, "within_detected_s");
        e.within_detectable = real(list[i], at, "within_detectable_s");
        m.encounter_list.push_back(e);
      }
    }
    return r;
  }

 private:
  std::string source_;
};

// ---------------------------------------------------------------- text

std::string format(const char* fmt, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, x);
  return buf;
}

// Fixed decimals, "n/a" for NaN.
std::string fixed(double x, int decimals) {
  if (std::isnan(x)) return "n/a";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char fmt[16];
  std::snprintf(fmt, sizeof fmt, "%%.%df", decimals);
  return format(fmt, x);
}

std::string percent(double ratio, int decimals = 1) { return fixed(ratio * 100.0, decimals); }

// "x [lo, hi]" with `scale` applied; "n/a" for NaN.
std::string with_ci(double x, const Interval& ci, int decimals, double scale = 1.0) {
  if (std::isnan(x)) return "n/a";
  return fixed(x * scale, decimals) + " [" + fixed(ci.lo * scale, decimals) + ", " +
         fixed(ci.hi * scale, decimals) + "]";
}

std::string p_value(double p) {
  if (std::isnan(p)) return "n/a";
  return p < 0.001 ? std::string("< 0.001") : fixed(p, 3);
}

std::string with_sd(double mean, double sd, int decimals, double scale = 1.0) {
  if (std::isnan(mean)) return "n/a";
  return fixed(mean * scale, decimals) + " ± " + fixed(sd * scale, decimals);
}

// A summary's value of metric `key` as the tables show it (metric_table.hpp:
// its decimals and display scale; "n/a" for NaN).
std::string cell(const MethodSummary& s, std::string_view key) {
  const Metric& def = metric(key);
  return fixed(s.*def.summary * def.display_scale, def.decimals);
}

// Its mean ± sd (the sd in the same display).
std::string cell_sd(const MethodSummary& s, std::string_view key, double sd) {
  const Metric& def = metric(key);
  return with_sd(s.*def.summary, sd, def.decimals, def.display_scale);
}

// A column header: the metric's label, then `suffix` (e.g. " (± sd)").
std::string label(std::string_view key, const std::string& suffix = "") {
  return std::string(metric(key).label) + suffix;
}

// Display width of UTF-8 text (code points; the tables use no wide glyphs).
std::size_t display_width(const std::string& s) {
  std::size_t n = 0;
  for (unsigned char c : s)
    if ((c & 0xC0) != 0x80) ++n;
  return n;
}

std::string pad(const std::string& s, std::size_t width, bool right_align) {
  const std::size_t w = display_width(s);
  if (w >= width) return s;
  const std::string fill(width - w, ' ');
  return right_align ? fill + s : s + fill;
}

// A fixed-width text table: first column left-aligned, the others right.
std::string text_table(const std::vector<std::string>& header,
                       const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> width(header.size());
  for (std::size_t c = 0; c < header.size(); ++c) width[c] = display_width(header[c]);
  for (const auto& row : rows)
    for (std::size_t c = 0; c < row.size() && c < width.size(); ++c)
      width[c] = std::max(width[c], display_width(row[c]));
  std::ostringstream out;
  auto line = [&](const std::vector<std::string>& cells) {
    for (std::size_t c = 0; c < width.size(); ++c) {
      if (c > 0) out << " | ";
      out << pad(c < cells.size() ? cells[c] : "", width[c], c > 0);
    }
    out << '\n';
  };
  line(header);
  std::size_t total = 0;
  for (std::size_t c = 0; c < width.size(); ++c) total += width[c] + (c > 0 ? 3 : 0);
  out << std::string(total, '-') << '\n';
  for (const auto& row : rows) line(row);
  return out.str();
}

std::string markdown_table(const std::vector<std::string>& header,
                           const std::vector<std::vector<std::string>>& rows) {
  std::ostringstream out;
  out << '|';
  for (const std::string& h : header) out << ' ' << h << " |";
  out << "\n|";
  for (std::size_t c = 0; c < header.size(); ++c) out << (c == 0 ? "---|" : "---:|");
  out << '\n';
  for (const auto& row : rows) {
    out << '|';
    for (const std::string& cell : row) out << ' ' << cell << " |";
    out << '\n';
  }
  return out.str();
}

std::string joined(const std::vector<std::string>& names, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? sep : "") + names[i];
  return out;
}

// CSV: numbers with 9 significant digits, NaN as an empty field.
std::string csv_number(double x) {
  if (std::isnan(x)) return "";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return format("%.9g", x);
}

std::string csv_text(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// Temporary file + rename (tools/common/atomic_file.hpp): a failing run
// never leaves a half-written file nor touches an earlier one.
void write_file(const std::filesystem::path& path, const std::string& text) {
  tools::write_file_atomic(path.string(), text);
}

std::string results_csv(const Results& results) {
  std::ostringstream out;
  out << "scenario,method,trial,seed,outcome,success,encounters";
  for (const Metric& def : metrics())  // the metric table's per-trial columns (metric_table.hpp)
    if (def.trial != nullptr && def.csv) out << ',' << def.key;
  out << '\n';
  for (const TrialRecord& r : results.trials) {
    const TrialMetrics& m = r.metrics;
    out << csv_text(r.scenario) << ',' << csv_text(r.method) << ',' << r.trial << ',' << r.seed
        << ',' << to_string(m.outcome) << ',' << (m.success ? 1 : 0) << ',' << m.encounters;
    for (const Metric& def : metrics())
      if (def.trial != nullptr && def.csv) out << ',' << csv_number(m.*def.trial * def.trial_scale);
    out << '\n';
  }
  return out.str();
}

// The opportunity-bound table and the paired comparisons of one block
// (a scenario, or "average" with its summaries).
void bound_and_paired_markdown(std::ostringstream& md, const Results& results,
                               const std::map<std::string, MethodSummary>& per_method,
                               const std::string& key) {
  std::vector<std::vector<std::string>> rows;
  for (const std::string& method : results.method_order) {
    const auto it = per_method.find(method);
    if (it == per_method.end()) continue;
    const MethodSummary& s = it->second;
    rows.push_back({method_display_name(method), with_ci(s.success_ratio, s.success_ci, 0, 100.0),
                    std::to_string(s.encounters), with_ci(s.lead_time_s, s.lead_time_ci, 2),
                    with_ci(s.lead_possible_s, s.lead_possible_ci, 2),
                    with_ci(s.camera_efficiency.value, s.camera_efficiency.ci, 2),
                    cell(s, "missed_lead_s"), with_ci(s.coverage_ratio, s.coverage_ci, 1, 100.0),
                    with_ci(s.coverage_possible_ratio, s.coverage_possible_ci, 1, 100.0),
                    with_ci(s.coverage_efficiency.value, s.coverage_efficiency.ci, 2)});
  }
  md << markdown_table(
            {"method", label("success_ratio", " [Wilson 95 %]"), "encounters",
             label("lead_time_s", " [95 %]"), label("lead_possible_s", " [95 %]"),
             "camera efficiency [95 %]", label("missed_lead_s"), label("coverage_ratio", " [95 %]"),
             label("coverage_possible_ratio", " [95 %]"), "coverage efficiency [95 %]"},
            rows)
     << '\n';
  const auto pit = results.paired.find(key);
  if (pit == results.paired.end() || pit->second.empty()) return;
  rows.clear();
  for (const PairedComparison& c : pit->second) {
    rows.push_back(
        {method_display_name(c.a) + " − " + method_display_name(c.b),
         std::to_string(c.success.pairs),
         with_ci(c.success.difference, c.success.ci, 0, 100.0) + " (p " +
             p_value(c.success.mcnemar_p) + ")",
         with_ci(c.lead_time.mean, c.lead_time.ci, 2) + " (p " + p_value(c.lead_time.sign_p) + ")",
         with_ci(c.lead_possible.mean, c.lead_possible.ci, 2),
         with_ci(c.coverage.mean, c.coverage.ci, 1, 100.0) + " (p " + p_value(c.coverage.sign_p) +
             ")",
         with_ci(c.coverage_possible.mean, c.coverage_possible.ci, 1, 100.0)});
  }
  md << "Paired differences (same world and seed; 95 % intervals; p: McNemar for success, sign "
        "test "
        "otherwise):\n\n"
     << markdown_table(
            {"pair", "pairs", "success points", "lead s", label("lead_possible_s", " (vantage)"),
             "coverage points", "possible coverage points"},
            rows)
     << '\n';
}

std::string report_markdown(const Results& results) {
  std::ostringstream md;
  md << "# SPOT evaluation\n\n"
     << "Closed-loop trials of the simulator (SPEC §4). Success: goal within 0.5 m in the time "
        "limit without collision. Lead time: from a pedestrian's first detection to its first "
        "entry within d_f of the UAV (0 when not detected before), mean over encounters, then "
        "mean ± sd over the trials with an encounter. Coverage: share of the time within d_f "
        "during which the pedestrian was detected. Path length and flight time: successful "
        "trials only.\n\n"
        "Opportunity bound (docs/simulator.md): the same detection rule with a 360° field of view "
        "from the flown camera positions. Possible lead and coverage: what that camera would have "
        "achieved; camera efficiency: Σ lead / Σ possible lead over encounters with a possible "
        "lead > 0.2 s; missed s: mean possible − achieved lead per encounter. Verdict: "
        "geometry-bound (possible lead < 0.5 s for every method), trajectory-bound (a paired "
        "difference of the possible lead of at least 0.2 s whose interval excludes 0), "
        "camera-bound "
        "(a method's camera efficiency < 0.8), or none.\n\n";

  md << "## Averaged over " << joined(results.average_over, ", ")
     << ", next to the paper's Table II\n\n";
  {
    std::vector<std::vector<std::string>> rows;
    for (const std::string& method : results.method_order) {
      const auto it = results.average.find(method);
      if (it == results.average.end()) continue;
      const MethodSummary& s = it->second;
      const auto paper = paper_table2().find(method);
      const bool has_paper = paper != paper_table2().end();
      rows.push_back({method_display_name(method), std::to_string(s.trials),
                      cell(s, "success_ratio"), has_paper ? percent(paper->second.success, 2) : "–",
                      cell_sd(s, "lead_time_s", s.lead_time_sd),
                      has_paper ? fixed(paper->second.lead_time_s, 2) : "–",
                      cell_sd(s, "coverage_ratio", s.coverage_sd),
                      has_paper ? percent(paper->second.coverage, 2) : "–",
                      std::to_string(s.collisions), std::to_string(s.timeouts),
                      cell(s, "planner_ms_median"), cell(s, "planner_ms_p99")});
    }
    md << markdown_table(
              {"method", "trials", label("success_ratio"), "paper " + label("success_ratio"),
               label("lead_time_s", " (± sd)"), "paper " + label("lead_time_s"),
               label("coverage_ratio", " (± sd)"), "paper " + label("coverage_ratio"), "collisions",
               "timeouts", label("planner_ms_median"), label("planner_ms_p99")},
              rows)
       << "\nMeans over the scenarios of the per-scenario values (counts summed).\n\n"
       << "![Table II: ours against the paper](table2.png)\n\n";
    md << "Opportunity bound and intervals over the pooled trials of "
       << joined(results.average_over, ", ") << ":\n\n";
    bound_and_paired_markdown(md, results, results.average, "average");
  }

  for (const std::string& scenario : results.scenario_order) {
    const auto sit = results.scenarios.find(scenario);
    if (sit == results.scenarios.end()) continue;
    md << "## " << scenario << "\n\n";
    std::vector<std::vector<std::string>> rows;
    for (const std::string& method : results.method_order) {
      const auto it = sit->second.find(method);
      if (it == sit->second.end()) continue;
      const MethodSummary& s = it->second;
      rows.push_back({method_display_name(method), std::to_string(s.trials),
                      cell(s, "success_ratio"), cell_sd(s, "lead_time_s", s.lead_time_sd),
                      cell_sd(s, "coverage_ratio", s.coverage_sd),
                      std::to_string(s.trials_with_encounter), std::to_string(s.collisions),
                      std::to_string(s.timeouts), cell(s, "path_length_m"),
                      cell(s, "flight_time_s"), cell(s, "min_dynamic_clearance_m"),
                      cell(s, "planner_ms_median"), cell(s, "planner_ms_p99")});
    }
    md << markdown_table({"method", "trials", label("success_ratio"),
                          label("lead_time_s", " (± sd)"), label("coverage_ratio", " (± sd)"),
                          "trials with encounter", "collisions", "timeouts", label("path_length_m"),
                          label("flight_time_s"), label("min_dynamic_clearance_m"),
                          label("planner_ms_median"), label("planner_ms_p99")},
                         rows)
       << '\n';
    md << "Opportunity bound — verdict: **" << verdict(results, scenario) << "**\n\n";
    bound_and_paired_markdown(md, results, sit->second, scenario);
    for (const std::string& method : results.method_order) {
      if (!sit->second.count(method)) continue;
      md << "![" << scenario << ", " << method_display_name(method) << "](" << scenario << '_'
         << method << ".png)\n";
    }
    md << "![" << scenario << ": achieved against possible lead](" << scenario << "_bound.png)\n\n";
  }

  md << "## Configuration\n\n```json\n"
     << results.config.dump(2) << "\n```\n\n"
     << "Per-trial values: results.csv; everything: results.json.\n";
  return md.str();
}

}  // namespace

// ---------------------------------------------------------------- public

const std::map<std::string, PaperRow>& paper_table2() {
  static const std::map<std::string, PaperRow> table = {
      {"spot", {1.00, 4.02, 0.4967}},
      {"spot_star", {0.64, 2.76, 0.4159}},
      {"ego", {0.40, 1.15, 0.1098}},
      {"aasa", {0.72, 3.06, 0.4853}},
  };
  return table;
}

std::string method_display_name(const std::string& method) {
  if (method == "spot") return "SPOT";
  if (method == "spot_star") return "SPOT*";
  if (method == "ego") return "EGO";
  if (method == "aasa") return "AASA";
  if (method == "omni") return "omni (ref.)";
  return method;
}

Results summarize(std::vector<TrialRecord> trials, nlohmann::json config,
                  const std::vector<std::string>& scenario_order,
                  const std::vector<std::string>& method_order) {
  Results results;
  results.config = std::move(config);
  std::vector<std::string> scenarios_present, methods_present;
  for (const TrialRecord& r : trials) {
    if (std::find(scenarios_present.begin(), scenarios_present.end(), r.scenario) ==
        scenarios_present.end())
      scenarios_present.push_back(r.scenario);
    if (std::find(methods_present.begin(), methods_present.end(), r.method) ==
        methods_present.end())
      methods_present.push_back(r.method);
  }
  results.scenario_order = ordered_names(scenario_order, scenarios_present);
  results.method_order = ordered_names(method_order, methods_present);

  std::stable_sort(trials.begin(), trials.end(), [&](const TrialRecord& a, const TrialRecord& b) {
    return std::make_tuple(index_in(results.scenario_order, a.scenario),
                           index_in(results.method_order, a.method), a.trial) <
           std::make_tuple(index_in(results.scenario_order, b.scenario),
                           index_in(results.method_order, b.method), b.trial);
  });
  results.trials = std::move(trials);

  std::map<std::pair<std::string, std::string>, std::vector<const TrialRecord*>> groups;
  for (const TrialRecord& r : results.trials) groups[{r.scenario, r.method}].push_back(&r);
  for (const auto& [key, group] : groups)
    results.scenarios[key.first][key.second] = summarize_group(group);

  // The paper's Table II averages its three scenarios (street, simple corner,
  // museum); the forest is ours. When a run has none of those (e.g. a single
  // scenario file), the average is over every scenario it has.
  static const std::vector<std::string> paper_scenarios = {"street", "corner", "museum"};
  for (const std::string& name : results.scenario_order)
    if (std::find(paper_scenarios.begin(), paper_scenarios.end(), name) != paper_scenarios.end())
      results.average_over.push_back(name);
  if (results.average_over.empty()) results.average_over = results.scenario_order;

  for (const std::string& method : results.method_order) {
    std::vector<const MethodSummary*> parts;
    for (const std::string& scenario : results.average_over) {
      const auto& per_method = results.scenarios[scenario];
      const auto it = per_method.find(method);
      if (it != per_method.end()) parts.push_back(&it->second);
    }
    if (!parts.empty()) {
      MethodSummary& a = results.average[method] = average_of(parts);
      std::vector<const TrialRecord*> pooled;
      for (const TrialRecord& r : results.trials)
        if (r.method == method &&
            std::find(results.average_over.begin(), results.average_over.end(), r.scenario) !=
                results.average_over.end())
          pooled.push_back(&r);
      add_intervals_and_bound(a, pooled);
    }
  }

  // SPOT against the competitors (omni is a reference, not a competitor).
  static const std::vector<std::string> competitors = {"spot_star", "ego", "aasa"};
  const auto has = [&](const std::string& m) {
    return std::find(results.method_order.begin(), results.method_order.end(), m) !=
           results.method_order.end();
  };
  if (has("spot")) {
    for (const std::string& b : competitors) {
      if (!has(b)) continue;
      for (const std::string& scenario : results.scenario_order)
        results.paired[scenario].push_back(compare(results.trials, {scenario}, "spot", b));
      results.paired["average"].push_back(compare(results.trials, results.average_over, "spot", b));
    }
  }
  return results;
}

std::string verdict(const Results& results, const std::string& scenario) {
  const auto sit = results.scenarios.find(scenario);
  if (sit == results.scenarios.end()) return "n/a";
  double most = -kInf;
  bool camera = false;
  for (const auto& [method, s] : sit->second) {
    if (std::isnan(s.lead_possible_s)) continue;
    most = std::max(most, s.lead_possible_s);
    if (method != "omni" && s.camera_efficiency.value < 0.8) camera = true;
  }
  if (most == -kInf) return "n/a";
  if (most < 0.5) return "geometry-bound";
  bool trajectory = false;
  const auto pit = results.paired.find(scenario);
  if (pit != results.paired.end())
    for (const PairedComparison& c : pit->second)
      trajectory = trajectory || (std::abs(c.lead_possible.mean) >= kVerdictMinDifference &&
                                  (c.lead_possible.ci.lo > 0.0 || c.lead_possible.ci.hi < 0.0));
  if (trajectory && camera) return "trajectory-bound, camera-bound";
  if (trajectory) return "trajectory-bound";
  if (camera) return "camera-bound";
  return "none";
}

nlohmann::json to_json(const Results& results) {
  json j;
  j["config"] = results.config;
  j["scenario_order"] = results.scenario_order;
  j["method_order"] = results.method_order;
  json scenarios = json::object();
  for (const auto& [scenario, per_method] : results.scenarios) {
    json methods = json::object();
    for (const auto& [method, summary] : per_method) methods[method] = summary_json(summary);
    scenarios[scenario] = methods;
  }
  j["scenarios"] = scenarios;
  json average = json::object();
  for (const auto& [method, summary] : results.average) average[method] = summary_json(summary);
  j["average"] = average;
  j["average_over"] = results.average_over;
  json paired = json::object();
  for (const auto& [scenario, list] : results.paired) {
    json l = json::array();
    for (const PairedComparison& c : list) l.push_back(paired_json(c));
    paired[scenario] = l;
  }
  j["paired"] = paired;
  json verdicts = json::object();
  for (const std::string& scenario : results.scenario_order)
    verdicts[scenario] = verdict(results, scenario);
  j["verdicts"] = verdicts;
  json trials = json::array();
  for (const TrialRecord& r : results.trials) trials.push_back(trial_json(r));
  j["trials"] = trials;
  return j;
}

Results results_from_json(const nlohmann::json& j, const std::string& source) {
  const JsonReader in(source);
  if (!j.is_object()) in.fail("(top level)", "must be an object");
  Results results;
  results.config = in.field(j, "", "config");
  if (!results.config.is_object() && !results.config.is_null())
    in.fail("config", "must be an object");
  results.scenario_order = in.strings(j, "", "scenario_order");
  results.method_order = in.strings(j, "", "method_order");
  for (const auto& [scenario, methods] : in.object(j, "", "scenarios").items()) {
    const std::string path = "scenarios." + scenario;
    if (!methods.is_object()) in.fail(path, "must be an object");
    for (const auto& [method, summary] : methods.items())
      results.scenarios[scenario][method] = in.summary(summary, path + "." + method);
  }
  for (const auto& [method, summary] : in.object(j, "", "average").items())
    results.average[method] = in.summary(summary, "average." + method);
  results.average_over = in.strings(j, "", "average_over");
  const json& trials = in.array(j, "", "trials");
  for (std::size_t i = 0; i < trials.size(); ++i)
    results.trials.push_back(in.trial(trials[i], "trials[" + std::to_string(i) + "]"));
  // The paired comparisons are recomputed from the trials (they are a
  // function of them), not read back.
  results.paired =
      summarize(results.trials, results.config, results.scenario_order, results.method_order)
          .paired;
  return results;
}

void write_results(const Results& results, const std::string& out_dir) {
  const std::filesystem::path dir(out_dir);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create " + dir.string() + ": " + ec.message());
  write_file(dir / "results.json", to_json(results).dump(2) + "\n");
  write_file(dir / "results.csv", results_csv(results));
  write_file(dir / "report.md", report_markdown(results));
}

std::string table_text(const Results& results) {
  const std::vector<std::string> header = {"method",
                                           label("success_ratio"),
                                           label("lead_time_s", " (± sd)"),
                                           label("coverage_ratio"),
                                           "collisions",
                                           "timeouts",
                                           label("planner_ms_median"),
                                           label("lead_possible_s"),
                                           "camera eff.",
                                           label("coverage_possible_ratio")};
  auto row = [](const std::string& method, const MethodSummary& s) {
    return std::vector<std::string>{method_display_name(method),
                                    cell(s, "success_ratio"),
                                    cell_sd(s, "lead_time_s", s.lead_time_sd),
                                    cell(s, "coverage_ratio"),
                                    std::to_string(s.collisions),
                                    std::to_string(s.timeouts),
                                    cell(s, "planner_ms_median"),
                                    cell(s, "lead_possible_s"),
                                    fixed(s.camera_efficiency.value, 2),
                                    cell(s, "coverage_possible_ratio")};
  };
  std::ostringstream out;
  for (const std::string& scenario : results.scenario_order) {
    const auto sit = results.scenarios.find(scenario);
    if (sit == results.scenarios.end()) continue;
    std::vector<std::vector<std::string>> rows;
    int trials = 0;
    for (const std::string& method : results.method_order) {
      const auto it = sit->second.find(method);
      if (it == sit->second.end()) continue;
      rows.push_back(row(method, it->second));
      trials = std::max(trials, it->second.trials);
    }
    out << scenario << " (" << trials << " trials per method)\n"
        << text_table(header, rows) << '\n';
  }
  std::vector<std::vector<std::string>> rows;
  for (const std::string& method : results.method_order) {
    const auto it = results.average.find(method);
    if (it == results.average.end()) continue;
    std::vector<std::string> cells = row(method, it->second);
    const auto paper = paper_table2().find(method);
    cells.push_back(paper == paper_table2().end() ? "–"
                                                  : percent(paper->second.success) + " / " +
                                                        fixed(paper->second.lead_time_s, 2) +
                                                        " / " + percent(paper->second.coverage));
    rows.push_back(cells);
  }
  std::vector<std::string> average_header = header;
  average_header.push_back("paper " + label("success_ratio") + " / " + label("lead_time_s") +
                           " / " + label("coverage_ratio"));
  out << "average over " << joined(results.average_over, ", ") << '\n'
      << text_table(average_header, rows);
  return out.str();
}

Results merge(const std::vector<Results>& shards) {
  if (shards.empty()) throw InvalidArgument("merge: no shard results given");
  auto without_shard = [](json config) {
    if (config.is_object()) config.erase("shard");
    return config;
  };
  const json config = without_shard(shards.front().config);
  std::vector<std::string> scenario_order, method_order;
  std::vector<TrialRecord> trials;
  std::map<std::tuple<std::string, std::string, int>, std::size_t> seen;  // → shard index
  for (std::size_t s = 0; s < shards.size(); ++s) {
    const json other = without_shard(shards[s].config);
    if (other != config) {
      std::string key = "config";
      if (config.is_object() && other.is_object()) {
        std::set<std::string> keys;
        for (const auto& item : config.items()) keys.insert(item.key());
        for (const auto& item : other.items()) keys.insert(item.key());
        for (const std::string& k : keys)
          if (!config.contains(k) || !other.contains(k) || config[k] != other[k]) {
            key = "config." + k;
            break;
          }
      }
      throw InvalidArgument("merge: shard " + std::to_string(s + 1) + " differs from shard 1 at " +
                            key + " (shards must come from the same run apart from \"shard\")");
    }
    for (const std::string& name : shards[s].scenario_order)
      if (std::find(scenario_order.begin(), scenario_order.end(), name) == scenario_order.end())
        scenario_order.push_back(name);
    for (const std::string& name : shards[s].method_order)
      if (std::find(method_order.begin(), method_order.end(), name) == method_order.end())
        method_order.push_back(name);
    for (const TrialRecord& r : shards[s].trials) {
      const auto [it, inserted] = seen.emplace(std::make_tuple(r.scenario, r.method, r.trial), s);
      if (!inserted)
        throw InvalidArgument("merge: trial " + std::to_string(r.trial) + " of " + r.scenario +
                              "/" + r.method + " is in shard " + std::to_string(it->second + 1) +
                              " and in shard " + std::to_string(s + 1));
      trials.push_back(r);
    }
  }
  return summarize(std::move(trials), config, scenario_order, method_order);
}

}  // namespace spot::sim

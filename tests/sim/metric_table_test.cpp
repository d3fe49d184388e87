// The metric table (tools/sim/metric_table.hpp): each metric named once, and the
// writers follow it — results.csv's columns and results.json's per-trial
// and per-summary keys are the table's, in its units, and read back.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "tools/sim/metric_table.hpp"
#include "tools/sim/report.hpp"

namespace spot::sim {
namespace {

TEST(MetricTable, EachKeyAndLabelOnce) {
  std::set<std::string> keys, labels;
  for (const Metric& m : metrics()) {
    EXPECT_TRUE(keys.insert(std::string(m.key)).second) << m.key;
    EXPECT_TRUE(labels.insert(std::string(m.label)).second) << m.label;
    EXPECT_TRUE(m.trial != nullptr || m.summary != nullptr) << m.key;
    EXPECT_GT(m.trial_scale, 0.0) << m.key;
    EXPECT_STRNE(to_string(m.aggregation), "?");
    // The label carries the unit of the shown value.
    EXPECT_NE(std::string(m.label).find(std::string(m.unit)), std::string::npos) << m.key;
  }
  EXPECT_EQ(&metric("lead_time_s"), &metrics()[1]);
  EXPECT_THROW(metric("speed"), std::out_of_range);
}

TEST(MetricTable, RunJsonAndCsvHaveTheTablesKeysInItsUnits) {
  TrialMetrics m;
  m.success = true;
  m.encounters = 1;
  m.lead_time = 1.5;
  m.coverage = 0.25;
  m.planner_time_median = 0.004;  // s
  m.planner_time_p99 = 0.008;
  const nlohmann::json j = run_metrics_json(m);
  int columns = 0;
  for (const Metric& def : metrics()) {
    if (def.trial == nullptr || !def.csv) continue;
    ++columns;
    ASSERT_TRUE(j.contains(std::string(def.key))) << def.key;
  }
  EXPECT_EQ(j.size(), static_cast<std::size_t>(columns) + 2);  // + success, encounters
  EXPECT_DOUBLE_EQ(j["planner_ms_median"].get<double>(), 4.0);
  EXPECT_DOUBLE_EQ(j["lead_time_s"].get<double>(), 1.5);
}

TEST(MetricTable, SummaryKeysRoundTrip) {
  TrialRecord r;
  r.scenario = "corner";
  r.method = "spot";
  r.metrics.success = true;
  r.metrics.outcome = TrialOutcome::success;
  r.metrics.encounters = 1;
  r.metrics.lead_time = 2.0;
  r.metrics.coverage = 0.5;
  r.metrics.planner_time_median = 0.002;
  r.metrics.planner_time_p99 = 0.003;
  r.metrics.planner_time_max = 0.004;
  r.metrics.min_dynamic_clearance = 0.7;
  const Results res = summarize({r}, nlohmann::json::object(), {"corner"}, {"spot"});
  const nlohmann::json j = to_json(res);
  const nlohmann::json& s = j["scenarios"]["corner"]["spot"];
  for (const Metric& def : metrics())
    if (def.summary != nullptr) {
      EXPECT_TRUE(s.contains(std::string(def.key))) << def.key;
    }
  const Results back = results_from_json(j, "test");
  const MethodSummary &a = res.scenarios.at("corner").at("spot"),
                      &b = back.scenarios.at("corner").at("spot");
  for (const Metric& def : metrics()) {
    if (def.summary == nullptr) continue;
    const double x = a.*def.summary, y = b.*def.summary;
    EXPECT_TRUE((std::isnan(x) && std::isnan(y)) || x == y) << def.key;
  }
  const TrialMetrics& t = back.trials.at(0).metrics;
  EXPECT_DOUBLE_EQ(t.planner_time_max, 0.004);
  EXPECT_DOUBLE_EQ(t.planner_time_median, 0.002);
}

}  // namespace
}  // namespace spot::sim

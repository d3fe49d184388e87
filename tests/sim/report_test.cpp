// Aggregation, output files and pictures of the evaluation
// (tools/sim/report.hpp, tools/sim/plot.hpp): summaries with hand-computed
// means and spreads, the average_over rule, results.json round trip (NaN ↔
// null) and its errors, merging shards, the written files, the PNGs.
#include <gtest/gtest.h>

#include <cairo.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "common/targets.hpp"
#include "tools/sim/plot.hpp"
#include "tools/sim/report.hpp"

namespace spot::sim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const std::vector<std::string> kScenarioOrder = {"street", "corner", "museum", "forest"};
const std::vector<std::string> kMethodOrder = {"spot", "spot_star", "ego", "aasa"};

TrialRecord record(const std::string& scenario, const std::string& method, int trial,
                   TrialOutcome outcome, int encounters, double lead, double coverage,
                   double path = 30.0, double flight = 20.0) {
  TrialRecord r;
  r.scenario = scenario;
  r.method = method;
  r.trial = trial;
  r.seed = 1000 + static_cast<std::uint64_t>(trial);
  TrialMetrics& m = r.metrics;
  m.outcome = outcome;
  m.success = outcome == TrialOutcome::success;
  m.encounters = encounters;
  m.lead_time = encounters > 0 ? lead : kNaN;
  m.coverage = encounters > 0 ? coverage : kNaN;
  m.path_length = path;
  m.flight_time = flight;
  m.min_dynamic_clearance = 1.0 + trial;
  m.planner_time_median = 0.001 * (trial + 1);
  m.planner_time_p99 = 0.002 * (trial + 1);
  m.planner_time_max = 0.003 * (trial + 1);
  m.first_detection_sample = {trial, -1};
  return r;
}

nlohmann::json test_config() {
  return {{"scenarios", kScenarioOrder},
          {"methods", kMethodOrder},
          {"trials", 3},
          {"seed", 7},
          {"d_f", 3.0}};
}

// street/spot: three trials with hand-computable statistics.
std::vector<TrialRecord> street_spot() {
  return {record("street", "spot", 0, TrialOutcome::success, 1, 1.0, 0.2, 10.0, 8.0),
          record("street", "spot", 1, TrialOutcome::success, 2, 2.0, 0.4, 20.0, 12.0),
          record("street", "spot", 2, TrialOutcome::collision, 1, 3.0, 0.6, 5.0, 4.0),
          record("street", "spot", 3, TrialOutcome::timeout, 0, kNaN, kNaN, 1.0, 40.0)};
}

std::vector<TrialRecord> sample_records() {
  std::vector<TrialRecord> all = street_spot();
  all.push_back(record("corner", "spot", 0, TrialOutcome::success, 1, 4.0, 0.8));
  all.push_back(record("corner", "ego", 0, TrialOutcome::timeout, 0, kNaN, kNaN));
  all.push_back(record("street", "ego", 0, TrialOutcome::success, 1, 0.5, 0.1));
  all.push_back(record("forest", "spot", 0, TrialOutcome::success, 1, 9.0, 0.9));
  return all;
}

TEST(PaperTable2, Values) {
  const auto& t = paper_table2();
  ASSERT_EQ(t.size(), 4u);
  EXPECT_DOUBLE_EQ(t.at("spot").success, 1.0);
  EXPECT_DOUBLE_EQ(t.at("spot").lead_time_s, 4.02);
  EXPECT_DOUBLE_EQ(t.at("spot").coverage, 0.4967);
  EXPECT_DOUBLE_EQ(t.at("spot_star").success, 0.64);
  EXPECT_DOUBLE_EQ(t.at("spot_star").lead_time_s, 2.76);
  EXPECT_DOUBLE_EQ(t.at("spot_star").coverage, 0.4159);
  EXPECT_DOUBLE_EQ(t.at("ego").success, 0.40);
  EXPECT_DOUBLE_EQ(t.at("ego").lead_time_s, 1.15);
  EXPECT_DOUBLE_EQ(t.at("ego").coverage, 0.1098);
  EXPECT_DOUBLE_EQ(t.at("aasa").success, 0.72);
  EXPECT_DOUBLE_EQ(t.at("aasa").lead_time_s, 3.06);
  EXPECT_DOUBLE_EQ(t.at("aasa").coverage, 0.4853);
  EXPECT_EQ(method_display_name("spot_star"), "SPOT*");
  EXPECT_EQ(method_display_name("mine"), "mine");
}

TEST(Summarize, MeansAndSpreads) {
  const Results r = summarize(street_spot(), test_config(), kScenarioOrder, kMethodOrder);
  const MethodSummary& s = r.scenarios.at("street").at("spot");
  EXPECT_EQ(s.trials, 4);
  EXPECT_DOUBLE_EQ(s.success_ratio, 0.5);
  EXPECT_EQ(s.trials_with_encounter, 3);
  EXPECT_DOUBLE_EQ(s.lead_time_s, 2.0);  // 1, 2, 3
  EXPECT_DOUBLE_EQ(s.lead_time_sd, 1.0);
  EXPECT_DOUBLE_EQ(s.coverage_ratio, 0.4);  // 0.2, 0.4, 0.6
  EXPECT_NEAR(s.coverage_sd, 0.2, 1e-15);
  EXPECT_DOUBLE_EQ(s.path_length_m, 15.0);  // successful trials only
  EXPECT_DOUBLE_EQ(s.flight_time_s, 10.0);
  EXPECT_DOUBLE_EQ(s.min_dynamic_clearance_m, 1.0);
  EXPECT_DOUBLE_EQ(s.planner_ms_median, 2.5);  // mean of 1, 2, 3, 4 ms
  EXPECT_DOUBLE_EQ(s.planner_ms_p99, 5.0);
  EXPECT_EQ(s.collisions, 1);
  EXPECT_EQ(s.timeouts, 1);
  EXPECT_EQ(r.scenario_order, std::vector<std::string>{"street"});
  EXPECT_EQ(r.method_order, std::vector<std::string>{"spot"});
}

TEST(Summarize, NoSuccessOrEncounterGivesNaN) {
  const Results r = summarize({record("museum", "ego", 0, TrialOutcome::timeout, 0, kNaN, kNaN)},
                              {}, kScenarioOrder, kMethodOrder);
  const MethodSummary& s = r.scenarios.at("museum").at("ego");
  EXPECT_DOUBLE_EQ(s.success_ratio, 0.0);
  EXPECT_TRUE(std::isnan(s.path_length_m));
  EXPECT_TRUE(std::isnan(s.flight_time_s));
  EXPECT_TRUE(std::isnan(s.lead_time_s));
  EXPECT_TRUE(std::isnan(s.lead_time_sd));
  EXPECT_TRUE(std::isnan(s.coverage_ratio));
  // One value: spread 0.
  const Results one = summarize({record("museum", "ego", 0, TrialOutcome::success, 1, 2.0, 0.5)},
                                {}, kScenarioOrder, kMethodOrder);
  EXPECT_DOUBLE_EQ(one.scenarios.at("museum").at("ego").lead_time_sd, 0.0);
}

TEST(Summarize, AverageOverThePapersScenarios) {
  const Results r = summarize(sample_records(), test_config(), kScenarioOrder, kMethodOrder);
  // The forest is present but not averaged; museum is absent.
  EXPECT_EQ(r.average_over, (std::vector<std::string>{"street", "corner"}));
  EXPECT_EQ(r.scenario_order, (std::vector<std::string>{"street", "corner", "forest"}));
  EXPECT_EQ(r.method_order, (std::vector<std::string>{"spot", "ego"}));
  const MethodSummary& spot = r.average.at("spot");
  EXPECT_DOUBLE_EQ(spot.success_ratio, (0.5 + 1.0) / 2);
  EXPECT_DOUBLE_EQ(spot.lead_time_s, (2.0 + 4.0) / 2);
  EXPECT_DOUBLE_EQ(spot.coverage_ratio, (0.4 + 0.8) / 2);
  EXPECT_DOUBLE_EQ(spot.lead_time_sd, (1.0 + 0.0) / 2);
  EXPECT_EQ(spot.trials, 5);
  EXPECT_EQ(spot.collisions, 1);
  EXPECT_EQ(spot.timeouts, 1);
  EXPECT_DOUBLE_EQ(spot.min_dynamic_clearance_m, 1.0);
  // ego had no encounter in the corner: its average lead time is street's.
  const MethodSummary& ego = r.average.at("ego");
  EXPECT_DOUBLE_EQ(ego.lead_time_s, 0.5);
  EXPECT_DOUBLE_EQ(ego.success_ratio, 0.5);
  // Records are sorted by (scenario, method, trial) in table order.
  EXPECT_EQ(r.trials.front().scenario, "street");
  EXPECT_EQ(r.trials.back().scenario, "forest");
}

TEST(Summarize, AverageOverEverythingWhenNoPaperScenarioIsPresent) {
  const Results r = summarize({record("forest", "spot", 0, TrialOutcome::success, 1, 2.0, 0.5),
                               record("mine", "spot", 0, TrialOutcome::success, 1, 4.0, 0.7)},
                              {}, kScenarioOrder, kMethodOrder);
  EXPECT_EQ(r.average_over, (std::vector<std::string>{"forest", "mine"}));
  EXPECT_DOUBLE_EQ(r.average.at("spot").lead_time_s, 3.0);
}

void expect_same_summary(const MethodSummary& a, const MethodSummary& b) {
  auto same = [](double x, double y) {
    if (std::isnan(x) || std::isnan(y)) return std::isnan(x) && std::isnan(y);
    if (std::isinf(x) || std::isinf(y)) return x == y;
    return std::abs(x - y) <= 1e-12 * std::max(1.0, std::abs(x));
  };
  EXPECT_EQ(a.trials, b.trials);
  EXPECT_TRUE(same(a.success_ratio, b.success_ratio));
  EXPECT_TRUE(same(a.lead_time_s, b.lead_time_s)) << a.lead_time_s << " " << b.lead_time_s;
  EXPECT_TRUE(same(a.lead_time_sd, b.lead_time_sd));
  EXPECT_TRUE(same(a.coverage_ratio, b.coverage_ratio));
  EXPECT_TRUE(same(a.coverage_sd, b.coverage_sd));
  EXPECT_EQ(a.trials_with_encounter, b.trials_with_encounter);
  EXPECT_TRUE(same(a.path_length_m, b.path_length_m));
  EXPECT_TRUE(same(a.flight_time_s, b.flight_time_s));
  EXPECT_TRUE(same(a.min_dynamic_clearance_m, b.min_dynamic_clearance_m));
  EXPECT_TRUE(same(a.planner_ms_median, b.planner_ms_median));
  EXPECT_TRUE(same(a.planner_ms_p99, b.planner_ms_p99));
  EXPECT_EQ(a.collisions, b.collisions);
  EXPECT_EQ(a.timeouts, b.timeouts);
}

void expect_same_results(const Results& a, const Results& b) {
  EXPECT_EQ(a.config, b.config);
  EXPECT_EQ(a.scenario_order, b.scenario_order);
  EXPECT_EQ(a.method_order, b.method_order);
  EXPECT_EQ(a.average_over, b.average_over);
  ASSERT_EQ(a.scenarios.size(), b.scenarios.size());
  for (const auto& [scenario, methods] : a.scenarios) {
    ASSERT_TRUE(b.scenarios.count(scenario)) << scenario;
    ASSERT_EQ(methods.size(), b.scenarios.at(scenario).size());
    for (const auto& [method, s] : methods) {
      SCOPED_TRACE(scenario + "/" + method);
      ASSERT_TRUE(b.scenarios.at(scenario).count(method));
      expect_same_summary(s, b.scenarios.at(scenario).at(method));
    }
  }
  ASSERT_EQ(a.average.size(), b.average.size());
  for (const auto& [method, s] : a.average) {
    SCOPED_TRACE("average/" + method);
    expect_same_summary(s, b.average.at(method));
  }
  ASSERT_EQ(a.trials.size(), b.trials.size());
  for (std::size_t i = 0; i < a.trials.size(); ++i) {
    const TrialRecord &x = a.trials[i], &y = b.trials[i];
    EXPECT_EQ(x.scenario, y.scenario);
    EXPECT_EQ(x.method, y.method);
    EXPECT_EQ(x.trial, y.trial);
    EXPECT_EQ(x.seed, y.seed);
    EXPECT_EQ(x.metrics.outcome, y.metrics.outcome);
    EXPECT_EQ(x.metrics.success, y.metrics.success);
    EXPECT_EQ(x.metrics.encounters, y.metrics.encounters);
    EXPECT_EQ(std::isnan(x.metrics.lead_time), std::isnan(y.metrics.lead_time));
    if (!std::isnan(x.metrics.lead_time)) {
      EXPECT_DOUBLE_EQ(x.metrics.lead_time, y.metrics.lead_time);
    }
    EXPECT_EQ(std::isnan(x.metrics.coverage), std::isnan(y.metrics.coverage));
    EXPECT_DOUBLE_EQ(x.metrics.path_length, y.metrics.path_length);
    EXPECT_DOUBLE_EQ(x.metrics.min_dynamic_clearance, y.metrics.min_dynamic_clearance);
    EXPECT_NEAR(x.metrics.planner_time_median, y.metrics.planner_time_median, 1e-15);
    EXPECT_NEAR(x.metrics.planner_time_max, y.metrics.planner_time_max, 1e-15);
    EXPECT_EQ(x.metrics.first_detection_sample, y.metrics.first_detection_sample);
  }
}

TEST(ResultsJson, SchemaAndRoundTripWithNullForNaN) {
  std::vector<TrialRecord> records = sample_records();
  records.back().seed = 0xFFFFFFFFFFFFFFFFull;  // the full seed range survives
  records.back().metrics.min_dynamic_clearance = std::numeric_limits<double>::infinity();
  const Results r = summarize(records, test_config(), kScenarioOrder, kMethodOrder);
  const nlohmann::json j = to_json(r);

  // SPEC §7 names.
  const auto& street_spot = j.at("scenarios").at("street").at("spot");
  EXPECT_EQ(street_spot.at("trials"), 4);
  EXPECT_DOUBLE_EQ(street_spot.at("success_ratio").get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(street_spot.at("lead_time_s").get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(street_spot.at("coverage_ratio").get<double>(), 0.4);
  EXPECT_TRUE(j.at("scenarios").at("corner").at("ego").at("lead_time_s").is_null());
  EXPECT_TRUE(j.at("scenarios").at("corner").at("ego").at("path_length_m").is_null());
  EXPECT_TRUE(j.at("average").contains("spot"));
  EXPECT_EQ(j.at("average_over"), (nlohmann::json{"street", "corner"}));
  EXPECT_EQ(j.at("config"), test_config());
  ASSERT_EQ(j.at("trials").size(), records.size());
  EXPECT_TRUE(
      j.at("trials").at(3).at("lead_time_s").is_null());  // street/spot trial 3: no encounter
  EXPECT_EQ(j.at("trials").at(3).at("outcome"), "timeout");

  const std::string text = j.dump();
  EXPECT_EQ(text.find("NaN"), std::string::npos);
  EXPECT_EQ(text.find("nan"), std::string::npos);
  EXPECT_EQ(text.find("inf"), std::string::npos);

  const Results back = results_from_json(nlohmann::json::parse(text), "results.json");
  expect_same_results(r, back);
  EXPECT_EQ(back.trials.back().seed, 0xFFFFFFFFFFFFFFFFull);
  EXPECT_TRUE(std::isnan(back.scenarios.at("corner").at("ego").lead_time_s));
}

TEST(ResultsJson, ErrorsNameTheSourceAndTheKey) {
  const nlohmann::json good =
      to_json(summarize(sample_records(), test_config(), kScenarioOrder, kMethodOrder));
  auto expect_error = [&](nlohmann::json j, const std::string& key) {
    SCOPED_TRACE(key);
    test::expect_throws_naming([&] { results_from_json(j, "shard_a.json"); }, "shard_a.json");
    test::expect_throws_naming([&] { results_from_json(j, "shard_a.json"); }, key);
  };
  {
    nlohmann::json j = good;
    j.erase("config");
    expect_error(j, "config");
  }
  {
    nlohmann::json j = good;
    j["trials"][1].erase("outcome");
    expect_error(j, "trials[1].outcome");
  }
  {
    nlohmann::json j = good;
    j["trials"][2]["outcome"] = "crashed";
    expect_error(j, "trials[2].outcome");
  }
  {
    nlohmann::json j = good;
    j["trials"][0]["trial"] = "zero";
    expect_error(j, "trials[0].trial");
  }
  {
    nlohmann::json j = good;
    j["scenarios"]["street"]["spot"]["success_ratio"] = "high";
    expect_error(j, "scenarios.street.spot.success_ratio");
  }
  {
    nlohmann::json j = good;
    j["average"]["spot"].erase("timeouts");
    expect_error(j, "average.spot.timeouts");
  }
  {
    nlohmann::json j = good;
    j["trials"] = nlohmann::json::object();
    expect_error(j, "trials");
  }
  test::expect_throws_naming([] { results_from_json(nlohmann::json::array(), "x.json"); },
                             "x.json");
}

TEST(Merge, EqualsSummarizingAllRecordsAtOnce) {
  const std::vector<TrialRecord> all = sample_records();
  std::vector<TrialRecord> a, b;
  for (std::size_t i = 0; i < all.size(); ++i) (i % 2 ? a : b).push_back(all[i]);
  nlohmann::json config_a = test_config(), config_b = test_config();
  config_a["shard"] = "1/2";
  config_b["shard"] = "2/2";
  const Results shard_a = summarize(a, config_a, kScenarioOrder, kMethodOrder);
  const Results shard_b = summarize(b, config_b, kScenarioOrder, kMethodOrder);
  const Results merged = merge({shard_a, shard_b});
  const Results direct = summarize(all, test_config(), kScenarioOrder, kMethodOrder);
  expect_same_results(direct, merged);
  EXPECT_FALSE(merged.config.contains("shard"));

  // Also through results.json, as `spot merge` reads the shards.
  const Results via_json = merge({results_from_json(to_json(shard_b), "b.json"),
                                  results_from_json(to_json(shard_a), "a.json")});
  expect_same_results(direct, via_json);
}

TEST(Merge, DuplicateTrialOrDifferentConfigIsAnError) {
  const Results a = summarize(street_spot(), test_config(), kScenarioOrder, kMethodOrder);
  const Results b = summarize({street_spot()[2]}, test_config(), kScenarioOrder, kMethodOrder);
  try {
    merge({a, b});
    ADD_FAILURE() << "no error for a duplicate trial";
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("street/spot"), std::string::npos) << what;
    EXPECT_NE(what.find("trial 2"), std::string::npos) << what;
    EXPECT_NE(what.find("shard 2"), std::string::npos) << what;
  }
  nlohmann::json other = test_config();
  other["trials"] = 10;
  const Results c = summarize({record("corner", "spot", 0, TrialOutcome::success, 1, 1.0, 1.0)},
                              other, kScenarioOrder, kMethodOrder);
  test::expect_throws_naming([&] { merge({a, c}); }, "config.trials");
  test::expect_throws_naming([] { merge({}); }, "no shard");
}

std::filesystem::path fresh_dir(const std::string& name) {
  // The process id keeps concurrent runs (ctest -j, several build trees) apart.
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) /
                                    ("spot_report_test_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(WriteResults, WritesJsonCsvAndReport) {
  const Results r = summarize(sample_records(), test_config(), kScenarioOrder, kMethodOrder);
  const std::filesystem::path dir = fresh_dir("write") / "nested";
  write_results(r, dir.string());

  const Results back =
      results_from_json(nlohmann::json::parse(read_text(dir / "results.json")), "results.json");
  expect_same_results(r, back);

  const std::string csv = read_text(dir / "results.csv");
  std::istringstream lines(csv);
  std::string header, line;
  std::getline(lines, header);
  EXPECT_EQ(
      header,
      "scenario,method,trial,seed,outcome,success,encounters,lead_time_s,coverage_ratio,path_"
      "length_m,"
      "flight_time_s,min_dynamic_clearance_m,planner_ms_median,planner_ms_p99,lead_possible_s,"
      "coverage_possible_ratio,missed_lead_s");
  int rows = 0;
  while (std::getline(lines, line)) {
    ++rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 16) << line;
  }
  EXPECT_EQ(rows, static_cast<int>(r.trials.size()));
  EXPECT_NE(csv.find("street,spot,0,1000,success,1,1,1,0.2,10,8,1,1,2,,,\n"), std::string::npos)
      << csv;
  EXPECT_NE(csv.find("street,spot,3,1003,timeout,0,0,,,"), std::string::npos) << csv;  // NaN: empty

  const std::string md = read_text(dir / "report.md");
  EXPECT_NE(md.find("street_spot.png"), std::string::npos);
  EXPECT_NE(md.find("corner_ego.png"), std::string::npos);
  EXPECT_NE(md.find("forest_spot.png"), std::string::npos);
  EXPECT_NE(md.find("table2.png"), std::string::npos);
  EXPECT_NE(md.find("| SPOT |"), std::string::npos);
  EXPECT_NE(md.find("4.02"), std::string::npos);  // the paper's lead time next to ours
  EXPECT_NE(md.find("Averaged over street, corner"), std::string::npos);
  std::filesystem::remove_all(dir.parent_path());
}

TEST(WriteResults, UnwritableDirectoryNamesThePath) {
  const std::filesystem::path file = fresh_dir("blocked");
  std::ofstream(file.string()) << "a file, not a directory";
  try {
    write_results(summarize({}, {}, {}, {}), (file / "out").string());
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
  std::filesystem::remove(file);
}

TEST(TableText, ShowsEveryScenarioAndTheAverage) {
  const std::string text =
      table_text(summarize(sample_records(), test_config(), kScenarioOrder, kMethodOrder));
  EXPECT_NE(text.find("street"), std::string::npos);
  EXPECT_NE(text.find("forest"), std::string::npos);
  EXPECT_NE(text.find("average over street, corner"), std::string::npos);
  EXPECT_NE(text.find("SPOT"), std::string::npos);
  EXPECT_NE(text.find("EGO"), std::string::npos);
  EXPECT_NE(text.find("2.00 ± 1.00"), std::string::npos) << text;  // street/spot lead time
  EXPECT_NE(text.find("planner ms median"), std::string::npos);
  EXPECT_NE(text.find("n/a"), std::string::npos);  // corner/ego had no encounter
  // Fixed width: within each table, every line has the same display width.
  std::istringstream lines(text);
  std::string line;
  std::size_t width = 0;
  while (std::getline(lines, line)) {
    if (line.find(" | ") == std::string::npos) {
      width = 0;
      continue;
    }
    std::size_t w = 0;
    for (unsigned char c : line) w += (c & 0xC0) != 0x80;
    if (width == 0) width = w;
    EXPECT_EQ(w, width) << line;
  }
}

// ------------------------------------------------------------------ pictures

struct Png {
  int width = 0, height = 0;
  bool all_white = true;
};

Png read_png(const std::string& path) {
  cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
  Png png;
  if (cairo_surface_status(s) == CAIRO_STATUS_SUCCESS) {
    png.width = cairo_image_surface_get_width(s);
    png.height = cairo_image_surface_get_height(s);
    cairo_surface_flush(s);
    const unsigned char* data = cairo_image_surface_get_data(s);
    const int stride = cairo_image_surface_get_stride(s);
    for (int y = 0; y < png.height && png.all_white; ++y)
      for (int x = 0; x < png.width; ++x) {
        const unsigned char* p = data + y * stride + 4 * x;
        if (p[0] != 255 || p[1] != 255 || p[2] != 255) {
          png.all_white = false;
          break;
        }
      }
  }
  cairo_surface_destroy(s);
  return png;
}

Scenario test_scenario() {
  Scenario s;
  s.name = "test";
  s.bounds = {0.0, -5.0, 20.0, 5.0};
  s.start = {1.0, 0.0, 1.2};
  s.goal = {19.0, 0.0, 1.2};
  StaticBox box;
  box.min = {6.0, 1.0, 0.0};
  box.max = {8.0, 5.0, 3.0};
  s.boxes.push_back(box);
  StaticCylinder cyl;
  cyl.center = {14.0, -3.0};
  cyl.radius = 0.5;
  cyl.height = 2.0;
  s.cylinders.push_back(cyl);
  DynamicSpec ped;
  ped.path = {{10.0, 4.0}, {10.0, -4.0}};
  s.dynamics.push_back(ped);
  return s;
}

TrialLog test_log(TrialOutcome outcome, double y_offset, double end_x) {
  TrialLog log;
  log.outcome = outcome;
  for (int k = 0; k * 0.1 <= end_x - 1.0; ++k) {
    const double t = k * 0.1;
    log.time.push_back(t);
    log.position.emplace_back(1.0 + t, y_offset * std::sin(t), 1.2);
  }
  ObstacleTrace o;
  for (double t : log.time) {
    o.position.emplace_back(10.0, 4.0 - 0.8 * t);
    o.detected.push_back(t > 3.0 ? 1 : 0);
  }
  log.obstacles.push_back(o);
  log.end_time = log.time.back();
  return log;
}

TEST(Plot, TrialsPicture) {
  const Scenario scenario = test_scenario();
  const TrialLog a = test_log(TrialOutcome::success, 0.5, 19.0);
  const TrialLog b = test_log(TrialOutcome::collision, -1.0, 10.0);
  const TrialLog c = test_log(TrialOutcome::timeout, 2.0, 15.0);
  const std::filesystem::path dir = fresh_dir("plot");
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "test_spot.png").string();
  plot_trials(scenario, {&a, &b, &c}, 3.0, "test, SPOT", path);

  const PictureSize expected = trials_picture_size(scenario.bounds);
  EXPECT_EQ(expected.width, 1000);
  // 20 m × 10 m: the map is half as high as it is wide, plus the margins.
  EXPECT_GT(expected.height, 450);
  EXPECT_LT(expected.height, 700);
  const PictureSize tall = trials_picture_size({0.0, 0.0, 10.0, 40.0});
  EXPECT_EQ(tall.width, 1000);
  EXPECT_LE(tall.height, 1400);
  const Png png = read_png(path);
  EXPECT_EQ(png.width, expected.width);
  EXPECT_EQ(png.height, expected.height);
  EXPECT_FALSE(png.all_white);
  EXPECT_GT(std::filesystem::file_size(path), 1000u);

  const std::string empty = (dir / "empty.png").string();
  plot_trials(scenario, {}, 3.0, "no trials", empty);  // an empty map is still a picture
  EXPECT_EQ(read_png(empty).width, 1000);
  std::filesystem::remove_all(dir);
}

TEST(Plot, Table2Picture) {
  const std::filesystem::path dir = fresh_dir("table2");
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "table2.png").string();
  plot_table2(summarize(sample_records(), test_config(), kScenarioOrder, kMethodOrder), path);
  const Png png = read_png(path);
  EXPECT_EQ(png.width, table2_picture_size().width);
  EXPECT_EQ(png.height, table2_picture_size().height);
  EXPECT_FALSE(png.all_white);
  const std::string empty = (dir / "empty.png").string();
  plot_table2(summarize({}, {}, {}, {}), empty);  // no results: empty panels
  EXPECT_EQ(read_png(empty).width, table2_picture_size().width);
  std::filesystem::remove_all(dir);
}

TEST(Plot, UnwritablePathNamesIt) {
  const std::string path = (fresh_dir("missing") / "sub" / "x.png").string();
  for (int which = 0; which < 2; ++which) {
    try {
      if (which == 0) {
        plot_trials(test_scenario(), {}, 3.0, "x", path);
      } else {
        plot_table2(summarize({}, {}, {}, {}), path);
      }
      ADD_FAILURE() << "no error";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace spot::sim

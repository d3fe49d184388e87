// Metrics of one trial (tools/sim/trial_log.hpp) on synthetic logs with
// answers known by hand: encounters within d_f, observation lead time,
// observation time coverage (time-weighted), path length, dynamic clearance
// and nearest-rank planner-time percentiles.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "tools/sim/trial_log.hpp"

namespace spot::sim {
namespace {

// Steps of 1/8 s keep every time and position exact in binary.
constexpr double kDt = 0.125;

// The UAV flies along +x at 1 m/s from the origin for `duration` seconds.
TrialLog straight_flight(double duration = 15.0) {
  TrialLog log;
  log.scenario = "synthetic";
  log.method = "spot";
  log.outcome = TrialOutcome::success;
  log.end_time = duration;
  const int samples = static_cast<int>(std::lround(duration / kDt)) + 1;
  for (int k = 0; k < samples; ++k) {
    const double t = k * kDt;
    log.time.push_back(t);
    log.position.emplace_back(t, 0.0, 1.2);
    log.velocity.emplace_back(1.0, 0.0, 0.0);
    log.camera_yaw.push_back(0.0);
  }
  return log;
}

int sample_at(double t) { return static_cast<int>(std::lround(t / kDt)); }

// A static obstacle at `where`, detected on samples whose time is in [from, to).
ObstacleTrace static_obstacle(const TrialLog& log, Eigen::Vector2d where, double from, double to) {
  ObstacleTrace o;
  for (double t : log.time) {
    o.position.push_back(where);
    o.detected.push_back(t >= from && t < to ? 1 : 0);
  }
  return o;
}

constexpr double kNever = 1e9;

TEST(TrialOutcome, Names) {
  EXPECT_STREQ(to_string(TrialOutcome::success), "success");
  EXPECT_STREQ(to_string(TrialOutcome::collision), "collision");
  EXPECT_STREQ(to_string(TrialOutcome::timeout), "timeout");
}

TEST(ComputeMetrics, LeadTimeIsEntryMinusFirstDetection) {
  TrialLog log = straight_flight();
  // Static at x = 10: the UAV comes within 3 m at t = 7; detected from t = 5.
  log.obstacles.push_back(static_obstacle(log, {10.0, 0.0}, 5.0, kNever));
  const TrialMetrics m = compute_metrics(log, 3.0);
  EXPECT_EQ(m.encounters, 1);
  EXPECT_DOUBLE_EQ(m.lead_time, 2.0);
  ASSERT_EQ(m.first_detection_sample.size(), 1u);
  EXPECT_EQ(m.first_detection_sample[0], sample_at(5.0));
  EXPECT_DOUBLE_EQ(m.coverage, 1.0);  // detected all the time within d_f
  EXPECT_TRUE(m.success);
  EXPECT_EQ(m.outcome, TrialOutcome::success);
  EXPECT_DOUBLE_EQ(m.flight_time, 15.0);
}

TEST(ComputeMetrics, LeadTimeScalesWithTheDetectionDistance) {
  for (double d_f : {2.0, 3.0, 4.0}) {
    TrialLog log = straight_flight();
    log.obstacles.push_back(static_obstacle(log, {10.0, 0.0}, 4.0, kNever));
    EXPECT_DOUBLE_EQ(compute_metrics(log, d_f).lead_time, 6.0 - d_f) << "d_f " << d_f;
  }
}

TEST(ComputeMetrics, DetectedOnlyAfterEnteringGivesZeroLeadTime) {
  TrialLog log = straight_flight();
  log.obstacles.push_back(static_obstacle(log, {10.0, 0.0}, 8.0, 9.0));
  const TrialMetrics m = compute_metrics(log, 3.0);
  EXPECT_EQ(m.encounters, 1);
  EXPECT_DOUBLE_EQ(m.lead_time, 0.0);
  EXPECT_EQ(m.first_detection_sample[0], sample_at(8.0));
  // Within d_f for t ∈ [7, 13]: 49 samples of 1/8 s; detected on 8 of them.
  EXPECT_DOUBLE_EQ(m.coverage, 8.0 / 49.0);
}

TEST(ComputeMetrics, DetectedExactlyAtEntryGivesZeroLeadTime) {
  TrialLog log = straight_flight();
  log.obstacles.push_back(static_obstacle(log, {10.0, 0.0}, 7.0, kNever));
  EXPECT_DOUBLE_EQ(compute_metrics(log, 3.0).lead_time, 0.0);
}

TEST(ComputeMetrics, CoverageCountsOnlyTheTimeWithinDf) {
  TrialLog log = straight_flight();
  // Detected on [2, 10): long before d_f (does not count) and in the first 3 s
  // of the 6 s within d_f (t ∈ [7, 13], 49 samples; [7, 10) is 24 of them).
  log.obstacles.push_back(static_obstacle(log, {10.0, 0.0}, 2.0, 10.0));
  const TrialMetrics m = compute_metrics(log, 3.0);
  EXPECT_DOUBLE_EQ(m.coverage, 24.0 / 49.0);
  EXPECT_DOUBLE_EQ(m.lead_time, 5.0);
}

TEST(ComputeMetrics, CoverageWithAnOnOffPattern) {
  TrialLog log = straight_flight();
  ObstacleTrace o = static_obstacle(log, {10.0, 0.0}, kNever, kNever);
  // Within d_f (samples 56..104), detected on every other sample starting at
  // the entry: 25 of 49.
  for (int k = sample_at(7.0); k <= sample_at(13.0); k += 2) o.detected[k] = 1;
  log.obstacles.push_back(o);
  const TrialMetrics m = compute_metrics(log, 3.0);
  EXPECT_DOUBLE_EQ(m.coverage, 25.0 / 49.0);
  EXPECT_DOUBLE_EQ(m.lead_time, 0.0);  // first detected at the entry itself
}

TEST(ComputeMetrics, SamplesAreWeightedByTheirTimeStep) {
  TrialLog log;
  log.time = {0.0, 1.0, 3.0};
  log.position = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  ObstacleTrace o;
  o.position = {{1, 0}, {1, 0}, {1, 0}};
  o.detected = {0, 1, 0};
  log.obstacles.push_back(o);
  // Weights: 1 (to the next), 2 (to the next), 2 (last: the previous step).
  const TrialMetrics m = compute_metrics(log, 3.0);
  EXPECT_DOUBLE_EQ(m.coverage, 2.0 / 5.0);
  EXPECT_DOUBLE_EQ(m.lead_time, 0.0);  // within d_f from t = 0, detected at t = 1
}

TEST(ComputeMetrics, NoEncounterGivesNaN) {
  TrialLog log = straight_flight();
  log.obstacles.push_back(static_obstacle(log, {10.0, 5.0}, 1.0, kNever));  // ≥ 5 m away
  const TrialMetrics m = compute_metrics(log, 3.0);
  EXPECT_EQ(m.encounters, 0);
  EXPECT_TRUE(std::isnan(m.lead_time));
  EXPECT_TRUE(std::isnan(m.coverage));
  EXPECT_EQ(m.first_detection_sample[0], sample_at(1.0));  // still recorded for the pictures
  EXPECT_DOUBLE_EQ(m.min_dynamic_clearance, 5.0 - 0.25 - 0.3);
}

TEST(ComputeMetrics, NeverDetectedEncounter) {
  TrialLog log = straight_flight();
  log.obstacles.push_back(static_obstacle(log, {10.0, 0.0}, kNever, kNever));
  const TrialMetrics m = compute_metrics(log, 3.0);
  EXPECT_EQ(m.encounters, 1);
  EXPECT_DOUBLE_EQ(m.lead_time, 0.0);
  EXPECT_DOUBLE_EQ(m.coverage, 0.0);
  EXPECT_EQ(m.first_detection_sample[0], -1);
}

TEST(ComputeMetrics, LeadTimeIsTheMeanOverEncountersAndCoveragePoolsTheirTime) {
  TrialLog log = straight_flight();
  log.obstacles.push_back(static_obstacle(log, {10.0, 0.0}, 5.0, kNever));  // lead 2, covered fully
  log.obstacles.push_back(static_obstacle(log, {10.0, 0.0}, kNever, kNever));  // lead 0, never seen
  log.obstacles.push_back(static_obstacle(log, {10.0, 9.0}, 0.0, kNever));     // no encounter
  const TrialMetrics m = compute_metrics(log, 3.0);
  EXPECT_EQ(m.encounters, 2);
  EXPECT_DOUBLE_EQ(m.lead_time, 1.0);
  EXPECT_DOUBLE_EQ(m.coverage, 0.5);
  EXPECT_EQ(m.first_detection_sample, (std::vector<int>{sample_at(5.0), -1, 0}));
}

TEST(ComputeMetrics, MovingObstacle) {
  TrialLog log = straight_flight(10.0);
  // A pedestrian walking toward the UAV along −x from x = 20 at 1 m/s: the
  // gap 20 − 2t reaches 3 at t = 8.5; detected from t = 6.
  ObstacleTrace o;
  for (double t : log.time) {
    o.position.emplace_back(20.0 - t, 0.0);
    o.detected.push_back(t >= 6.0 ? 1 : 0);
  }
  log.obstacles.push_back(o);
  const TrialMetrics m = compute_metrics(log, 3.0);
  EXPECT_DOUBLE_EQ(m.lead_time, 2.5);
  EXPECT_DOUBLE_EQ(m.min_dynamic_clearance, 0.0 - 0.25 - 0.3);  // passes through at t = 10
}

TEST(ComputeMetrics, MinDynamicClearance) {
  TrialLog log = straight_flight();
  log.uav_radius = 0.25;
  ObstacleTrace o = static_obstacle(log, {10.0, 2.0}, kNever, kNever);
  o.radius = 0.4;
  log.obstacles.push_back(o);
  log.obstacles.push_back(static_obstacle(log, {4.0, -3.0}, kNever, kNever));
  EXPECT_DOUBLE_EQ(compute_metrics(log, 3.0).min_dynamic_clearance, 2.0 - 0.25 - 0.4);
  log.obstacles.clear();
  EXPECT_EQ(compute_metrics(log, 3.0).min_dynamic_clearance,
            std::numeric_limits<double>::infinity());
}

TEST(ComputeMetrics, PathLengthIsHorizontal) {
  EXPECT_DOUBLE_EQ(compute_metrics(straight_flight(15.0)).path_length, 15.0);
  TrialLog log;
  log.time = {0.0, 1.0, 2.0};
  log.position = {{0, 0, 1}, {3, 0, 2}, {3, 4, 0}};  // the climbs do not count
  log.outcome = TrialOutcome::collision;
  const TrialMetrics m = compute_metrics(log);
  EXPECT_DOUBLE_EQ(m.path_length, 7.0);
  EXPECT_FALSE(m.success);
  EXPECT_EQ(m.outcome, TrialOutcome::collision);
  EXPECT_EQ(m.encounters, 0);
  EXPECT_TRUE(m.first_detection_sample.empty());
}

TEST(ComputeMetrics, EmptyLog) {
  const TrialMetrics m = compute_metrics(TrialLog{});
  EXPECT_EQ(m.encounters, 0);
  EXPECT_DOUBLE_EQ(m.path_length, 0.0);
  EXPECT_TRUE(std::isnan(m.lead_time));
  EXPECT_TRUE(std::isnan(m.planner_time_median));
  EXPECT_TRUE(std::isnan(m.planner_time_max));
}

TEST(NearestRankPercentile, KnownVectors) {
  EXPECT_DOUBLE_EQ(nearest_rank_percentile({5, 1, 4, 2, 3}, 0.5), 3.0);
  EXPECT_DOUBLE_EQ(nearest_rank_percentile({4, 3, 2, 1}, 0.5), 2.0);  // ⌈0.5·4⌉ = 2nd
  EXPECT_DOUBLE_EQ(nearest_rank_percentile({7}, 0.99), 7.0);
  std::vector<double> hundred, ten;
  for (int i = 100; i >= 1; --i) hundred.push_back(i);
  for (int i = 1; i <= 10; ++i) ten.push_back(i);
  EXPECT_DOUBLE_EQ(nearest_rank_percentile(hundred, 0.99), 99.0);
  EXPECT_DOUBLE_EQ(nearest_rank_percentile(hundred, 0.5), 50.0);
  EXPECT_DOUBLE_EQ(nearest_rank_percentile(ten, 0.99), 10.0);  // ⌈9.9⌉ = 10th
  EXPECT_DOUBLE_EQ(nearest_rank_percentile(ten, 0.9), 9.0);
  EXPECT_DOUBLE_EQ(nearest_rank_percentile(ten, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(nearest_rank_percentile(ten, 1.0), 10.0);
  EXPECT_TRUE(std::isnan(nearest_rank_percentile({}, 0.5)));
}

TEST(ComputeMetrics, PlannerTimes) {
  TrialLog log = straight_flight(1.0);
  for (int i = 1; i <= 200; ++i) log.planner_time.push_back(i * 1e-4);  // 0.1 … 20 ms
  const TrialMetrics m = compute_metrics(log);
  EXPECT_DOUBLE_EQ(m.planner_time_median, 100 * 1e-4);
  EXPECT_DOUBLE_EQ(m.planner_time_p99, 198 * 1e-4);
  EXPECT_DOUBLE_EQ(m.planner_time_max, 200 * 1e-4);
}

}  // namespace
}  // namespace spot::sim

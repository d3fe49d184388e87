// The opportunity bound (tools/sim/opportunity.hpp, trial_log.hpp,
// report.hpp): the 360° detection test on constructed worlds with answers
// known by geometry (a pedestrian stepping out from behind a wall, one
// approaching in the open, one hidden by another), and the bound's metrics:
// possible lead and coverage, missed seconds and camera efficiency.
#include "tools/sim/opportunity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "tools/common/box_world.hpp"
#include "tools/sim/report.hpp"
#include "tools/sim/trial.hpp"
#include "tools/sim/trial_log.hpp"

namespace spot::sim {
namespace {

constexpr double kFrame = 1.0 / 30.0;
// One pixel column of the 160-pixel, 87° camera spans 0.65°: at 5 m that is
// 6 cm, 0.06 s of a pedestrian walking at 1 m/s; two frames more for the
// min_hits rule and the tessellation.
constexpr double kTimeTolerance = 0.1;  // s
constexpr int kMinHits = 3;
constexpr double kRange = 6.0;

const DepthIntrinsics& camera_intrinsics() {
  static const DepthIntrinsics in = tools::intrinsics_for_hfov(87.0, 160, 90);
  return in;
}

DynamicSpec pedestrian() {
  DynamicSpec d;
  d.radius = 0.3;
  d.height = 1.8;
  d.path = {{0.0, 0.0}, {1.0, 0.0}};  // not used: the tests place it
  return d;
}

Scenario open_world(int pedestrians) {
  Scenario s;
  s.name = "opportunity";
  s.bounds = {-20, -20, 20, 20};
  for (int i = 0; i < pedestrians; ++i) s.dynamics.push_back(pedestrian());
  return s;
}

// The camera at the origin, 1.2 m up, looking along +x (the probe ignores
// its yaw: it looks everywhere).
CameraPose3D camera(double yaw = 0.0) { return {0.0, 0.0, 1.2, yaw}; }

// First time in [0, t_end] at which obstacle 0, placed by `at(t)` (and the
// others by `others(t)`), is detectable from camera(); -1 if never.
template <class At>
double first_detectable(const Scenario& scenario, At at, double t_end) {
  SimWorld world(scenario);
  OpportunityProbe probe;
  for (double t = 0.0; t <= t_end; t += kFrame) {
    const std::vector<Eigen::Vector2d> positions = at(t);
    world.set_dynamic_positions(positions);
    if (probe.hits(world, camera(std::numbers::pi), camera_intrinsics(), 0, positions[0], 0.3, 0.2,
                   kRange) >= kMinHits)
      return t;
  }
  return -1.0;
}

TEST(OpportunityProbe, PedestrianBehindAWallIsDetectableWhenItStepsOut) {
  // A wall x in [2, 2.2], y in [0, 10] hides every point beyond it at
  // positive bearing; the pedestrian at x = 5 walks toward -y from y = 3.3 at
  // 1 m/s: its disk reaches bearing 0 (y = 0.3 at its centre) at t = 3 s.
  Scenario s = open_world(1);
  StaticBox wall;
  wall.min = {2.0, 0.0, 0.0};
  wall.max = {2.2, 10.0, 3.0};
  s.boxes.push_back(wall);
  const double t = first_detectable(
      s,
      [](double time) {
        return std::vector<Eigen::Vector2d>{{5.0, 3.3 - time}};
      },
      6.0);
  EXPECT_NEAR(t, 3.0, kTimeTolerance);
  // Without the wall it is detectable from the start: the wall is the cause.
  EXPECT_EQ(first_detectable(
                open_world(1),
                [](double time) {
                  return std::vector<Eigen::Vector2d>{{5.0, 3.3 - time}};
                },
                6.0),
            0.0);
}

TEST(OpportunityProbe, PedestrianInTheOpenIsDetectableAtTheFirstTimeInRange) {
  // Walking toward the camera along +x... from x = 12 at 1 m/s, behind the
  // camera's back (yaw π): its nearest surface is within the 6 m range from
  // d = 6.3 m, at t = 5.7 s.
  const double t = first_detectable(
      open_world(1),
      [](double time) {
        return std::vector<Eigen::Vector2d>{{12.0 - time, 0.0}};
      },
      10.0);
  EXPECT_NEAR(t, 5.7, kTimeTolerance);
}

TEST(OpportunityProbe, PedestrianHiddenByAnotherPedestrian) {
  // B at (3, 0) covers ±5.7° seen from the camera, A at (5, 0) only ±3.4°:
  // A is hidden until B walks off the line of sight along +y at 1 m/s, i.e.
  // until B's lower tangent, atan(y/3) − asin(0.3/√(9 + y²)), rises above
  // A's lower tangent, −asin(0.3/5) (y ≈ 0.12 m, by bisection).
  const auto at = [](double time) { return std::vector<Eigen::Vector2d>{{5.0, 0.0}, {3.0, time}}; };
  Scenario s = open_world(2);
  const double t = first_detectable(s, at, 3.0);
  const auto gap = [](double y) {
    return std::atan(y / 3.0) - std::asin(0.3 / std::hypot(3.0, y)) + std::asin(0.3 / 5.0);
  };
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 60; ++i) (gap(0.5 * (lo + hi)) < 0.0 ? lo : hi) = 0.5 * (lo + hi);
  EXPECT_NEAR(t, lo, kTimeTolerance);
  EXPECT_GT(t, 0.05);  // not at once: it was hidden
  // At t = 0 it is fully hidden; B itself is seen.
  SimWorld world(s);
  OpportunityProbe probe;
  world.set_dynamic_positions(at(0.0));
  EXPECT_EQ(probe.hits(world, camera(), camera_intrinsics(), 0, {5.0, 0.0}, 0.3, 0.2, kRange), 0);
  EXPECT_GE(probe.hits(world, camera(), camera_intrinsics(), 1, {3.0, 0.0}, 0.3, 0.2, kRange),
            kMinHits);
}

TEST(OpportunityProbe, CountsWhatTheCameraWouldCountLookingAtIt) {
  // Same focal length and rows: the probe and the camera aimed at the
  // pedestrian count about the same pixels (the probe's columns are centred
  // on it, the camera's need not be).
  Scenario s = open_world(1);
  SimWorld world(s);
  OpportunityProbe probe;
  DepthRender render;
  for (double d : {1.5, 3.0, 5.5}) {
    const Eigen::Vector2d p(d * std::cos(0.4), d * std::sin(0.4));
    world.set_dynamic_positions(std::vector<Eigen::Vector2d>{p});
    world.render(camera(0.4), camera_intrinsics(), 0.2, kRange, render);
    const int probe_hits =
        probe.hits(world, camera(-2.0), camera_intrinsics(), 0, p, 0.3, 0.2, kRange);
    EXPECT_NEAR(probe_hits, render.dynamic_hits[0], 0.1 * render.dynamic_hits[0] + 90) << d;
    EXPECT_GE(probe_hits, kMinHits);
  }
  // Out of range: nothing.
  world.set_dynamic_positions(std::vector<Eigen::Vector2d>{{7.0, 0.0}});
  EXPECT_EQ(probe.hits(world, camera(), camera_intrinsics(), 0, {7.0, 0.0}, 0.3, 0.2, kRange), 0);
}

// ------------------------------------------------------------ the metrics

// The UAV at rest at the origin; one pedestrian approaching along +x from 12
// m at 1 m/s, detectable from `detectable_from`, detected over [from, to).
TrialLog approach_log(double detectable_from, double from, double to) {
  TrialLog log;
  log.outcome = TrialOutcome::success;
  ObstacleTrace o;
  for (int k = 0; k <= 96; ++k) {  // 1/8 s steps: times exact in binary
    const double t = k * 0.125;
    log.time.push_back(t);
    log.position.emplace_back(0.0, 0.0, 1.2);
    log.velocity.emplace_back(0.0, 0.0, 0.0);
    log.camera_yaw.push_back(0.0);
    o.position.emplace_back(12.0 - t, 0.0);
    o.detected.push_back(t >= from && t < to ? 1 : 0);
    o.detectable.push_back(t >= detectable_from ? 1 : 0);
  }
  log.obstacles.push_back(o);
  return log;
}

TEST(OpportunityMetrics, PossibleLeadCoverageAndMissedSeconds) {
  // Within d_f = 3 m from t = 9 s on (3 s until the end at 12 s). Detectable
  // from 5.75 s: possible lead 3.25 s. Detected over [8, 10.5): lead 1 s,
  // coverage 1.5 / 3.125 (the last sample weighs one step too).
  const TrialMetrics m = compute_metrics(approach_log(5.75, 8.0, 10.5), 3.0);
  ASSERT_EQ(m.encounters, 1);
  ASSERT_EQ(m.encounter_list.size(), 1u);
  EXPECT_DOUBLE_EQ(m.encounter_list[0].t_enter, 9.0);
  EXPECT_DOUBLE_EQ(m.lead_time, 1.0);
  EXPECT_DOUBLE_EQ(m.lead_possible, 3.25);
  EXPECT_DOUBLE_EQ(m.missed_lead, 2.25);
  EXPECT_DOUBLE_EQ(m.coverage, 1.5 / 3.125);
  EXPECT_DOUBLE_EQ(m.coverage_possible, 1.0);
  EXPECT_EQ(m.first_detectable_sample[0], 46);
  // What was detected counts as detectable even where the rig's flag is 0.
  const TrialMetrics early = compute_metrics(approach_log(9.5, 8.0, 10.5), 3.0);
  EXPECT_DOUBLE_EQ(early.lead_possible, 1.0);
  EXPECT_DOUBLE_EQ(early.missed_lead, 0.0);
  // Without the bound: NaN, and the achieved metrics unchanged.
  TrialLog none = approach_log(5.75, 8.0, 10.5);
  none.obstacles[0].detectable.clear();
  const TrialMetrics n = compute_metrics(none, 3.0);
  EXPECT_TRUE(std::isnan(n.lead_possible));
  EXPECT_TRUE(std::isnan(n.coverage_possible));
  EXPECT_TRUE(std::isnan(n.missed_lead));
  EXPECT_DOUBLE_EQ(n.lead_time, m.lead_time);
  EXPECT_DOUBLE_EQ(n.coverage, m.coverage);
}

TrialRecord record(const TrialLog& log, const std::string& method, int trial) {
  TrialRecord r;
  r.scenario = "approach";
  r.method = method;
  r.trial = trial;
  r.seed = static_cast<std::uint64_t>(trial);
  r.metrics = compute_metrics(log, 3.0);
  return r;
}

TEST(OpportunityMetrics, CameraThatAlwaysLooksHasEfficiencyOne) {
  // "looks": detected whenever detectable; "late": detected from 8 s.
  std::vector<TrialRecord> records;
  for (int k = 0; k < 4; ++k) {
    const double from = 5.0 + 0.25 * k;
    records.push_back(record(approach_log(from, from, 20.0), "looks", k));
    records.push_back(record(approach_log(from, 8.0, 20.0), "late", k));
  }
  const Results r = summarize(records, nlohmann::json::object(), {"approach"}, {"looks", "late"});
  const MethodSummary& looks = r.scenarios.at("approach").at("looks");
  const MethodSummary& late = r.scenarios.at("approach").at("late");
  EXPECT_DOUBLE_EQ(looks.camera_efficiency.value, 1.0);
  EXPECT_DOUBLE_EQ(looks.coverage_efficiency.value, 1.0);
  EXPECT_DOUBLE_EQ(looks.missed_lead_s, 0.0);
  // late: lead 1 s of possible 4, 3.75, 3.5, 3.25 → Σ 4 / Σ 14.5.
  EXPECT_DOUBLE_EQ(late.camera_efficiency.value, 4.0 / 14.5);
  EXPECT_DOUBLE_EQ(late.missed_lead_s, (14.5 - 4.0) / 4.0);
  EXPECT_EQ(late.camera_efficiency.units, 4);
  EXPECT_DOUBLE_EQ(late.lead_possible_s, looks.lead_possible_s);
}

TEST(OpportunityMetrics, EncountersWithoutPossibleLeadAreLeftOutOfTheEfficiency) {
  // Detectable only 0.125 s before t_enter (<= 0.2 s): no efficiency unit.
  const Results r = summarize({record(approach_log(8.875, 20.0, 20.0), "spot", 0)},
                              nlohmann::json::object(), {"approach"}, {"spot"});
  const MethodSummary& s = r.scenarios.at("approach").at("spot");
  EXPECT_EQ(s.camera_efficiency.units, 0);
  EXPECT_TRUE(std::isnan(s.camera_efficiency.value));
  EXPECT_DOUBLE_EQ(s.missed_lead_s, 0.125);
}

TEST(OpportunityMetrics, VerdictsFollowTheirRules) {
  // t_enter = 9 s in approach_log. Per trial k: SPOT detectable from 5 s,
  // EGO from `ego_from`; detected from `seen` (both).
  const auto verdict_of = [](double ego_from, double seen, double spot_from = 5.0) {
    std::vector<TrialRecord> records;
    for (int k = 0; k < 6; ++k) {
      const double jitter = 0.125 * k;
      records.push_back(record(
          approach_log(spot_from + jitter, std::max(spot_from, seen) + jitter, 20.0), "spot", k));
      records.push_back(record(
          approach_log(ego_from + jitter, std::max(ego_from, seen) + jitter, 20.0), "ego", k));
    }
    return verdict(summarize(records, nlohmann::json::object(), {"approach"}, {"spot", "ego"}),
                   "approach");
  };
  EXPECT_EQ(verdict_of(5.0, 5.0), "none");              // same bound, every camera gets it
  EXPECT_EQ(verdict_of(7.0, 5.0), "trajectory-bound");  // SPOT could see 2 s earlier
  EXPECT_EQ(verdict_of(5.125, 5.0), "none");            // 0.125 s: below the 0.2 s floor
  EXPECT_EQ(verdict_of(5.0, 8.0), "camera-bound");      // both see 1 s of 4 possible
  EXPECT_EQ(verdict_of(7.0, 8.0), "trajectory-bound, camera-bound");
  EXPECT_EQ(verdict_of(8.75, 8.75, 8.75), "geometry-bound");  // 0.25 s possible at best
}

TEST(OpportunityTrial, OmniAchievesItsOwnBoundAndNoMethodExceedsIt) {
  Scenario corner = builtin_scenario("corner");
  corner.time_limit = 14.0;
  for (Method m : {Method::ego, Method::omni}) {
    const TrialLog log = run_trial(corner, m, 2, {});
    const TrialMetrics metrics = compute_metrics(log, 3.0);
    ASSERT_EQ(metrics.encounters, 1) << to_string(m);
    const Encounter& e = metrics.encounter_list[0];
    EXPECT_LE(e.lead, e.lead_possible) << to_string(m);
    EXPECT_LE(e.within_detected, e.within_detectable) << to_string(m);
    EXPECT_GT(e.lead_possible, 0.5) << to_string(m);
    if (m == Method::omni) {
      EXPECT_EQ(e.lead, e.lead_possible);
      EXPECT_EQ(e.within_detected, e.within_detectable);
    }
  }
}

TEST(OpportunityTrial, TheBoundChangesNoFlight) {
  Scenario street = builtin_scenario("street");
  street.time_limit = 10.0;
  SimConfig off;
  off.opportunity_bound = false;
  const TrialLog a = run_trial(street, Method::spot, 1, {});
  const TrialLog b = run_trial(street, Method::spot, 1, off);
  ASSERT_EQ(a.time.size(), b.time.size());
  for (std::size_t k = 0; k < a.time.size(); ++k) ASSERT_EQ(a.position[k], b.position[k]) << k;
  for (std::size_t o = 0; o < a.obstacles.size(); ++o) {
    EXPECT_EQ(a.obstacles[o].detected, b.obstacles[o].detected);
    EXPECT_EQ(a.obstacles[o].detectable.size(), a.time.size());
    EXPECT_TRUE(b.obstacles[o].detectable.empty());
  }
}

}  // namespace
}  // namespace spot::sim

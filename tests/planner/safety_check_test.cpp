// Tests of the planner's safety check (docs/model.md O5) and the decisions
// that follow it (O10, braking, evasive, kept_previous), through step(): the
// map is built from depth frames of a small box world seen from a fixed
// pose, all integrated before the first replan, so that the first candidate
// does not depend on safety_margin or dynamic_margin (they enter the check
// only). The check is re-derived here from its definition — the minimum
// over the densely sampled trajectory of the distance field less the
// margin, of the predicted obstacles' gaps less dynamic_margin (and less
// optimizer.obstacle_growth per second of age and prediction), and the first
// failing sample — and the reported clearances, failure time and
// status must follow it as the margins cross the trajectory's distances.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "kernels/planner/escape.hpp"
#include "spot/distance_field.hpp"
#include "spot/error.hpp"
#include "spot/planner.hpp"
#include "tests/common/planner_params.hpp"
#include "tools/common/flight.hpp"

namespace spot {
namespace {

// The check's sampling (kernels/planner/planner.cc, Impl::check).
constexpr double kSampleStep = 0.05;

// A box beside the straight way from (0, 0) to the goal (6, 0): the
// trajectory passes it at a few tenths of a metre from the inflated map.
tools::BoxWorld box_world() {
  tools::BoxWorld w;
  w.boxes = {{2.0, 0.75, 3.5, 1.6}};
  return w;
}

// One detected pedestrian at (x, y) (the detection's defaults otherwise).
std::vector<Detection> one_pedestrian(double x, double y) {
  std::vector<Detection> d(1);
  d[0].x = x;
  d[0].y = y;
  return d;
}

struct Expected {
  double static_clearance = std::numeric_limits<double>::infinity();
  double dynamic_clearance = std::numeric_limits<double>::infinity();
  double failure = -1.0;
  double min_distance = std::numeric_limits<double>::infinity();  // to the inflated map
  double min_gap = std::numeric_limits<double>::infinity();       // obstacle disk to UAV disk
};

// The definition of the check of `traj` from local time 0.
Expected expected_check(const PlannerParams& params, const DistanceField& distance,
                        const UniformBSpline& traj, std::span<const RecognizedObstacle> obstacles) {
  Expected e;
  const double t_end = params.safety_fraction * traj.duration();
  const Eigen::Vector3d p0 = traj.position(0.0);
  const double margin = std::min(params.safety_margin, distance.distance(p0.x(), p0.y()) - 0.02);
  for (double t = 0.0; t <= t_end + 1e-9; t += kSampleStep) {
    const Eigen::Vector3d p = traj.position(t);
    const double d = distance.distance(p.x(), p.y());
    e.min_distance = std::min(e.min_distance, d);
    e.static_clearance = std::min(e.static_clearance, d - margin);
    for (const RecognizedObstacle& o : obstacles) {
      const double gap = std::hypot(p.x() - (o.x + o.vx * t), p.y() - (o.y + o.vy * t)) - o.radius -
                         params.optimizer.uav_radius;
      e.min_gap = std::min(e.min_gap, gap);
      e.dynamic_clearance =
          std::min(e.dynamic_clearance,
                   gap - params.dynamic_margin - params.optimizer.obstacle_growth * (o.age_s + t));
    }
    if (e.failure < 0.0 && (e.static_clearance < 0.0 || e.dynamic_clearance < 0.0)) e.failure = t;
  }
  return e;
}

// The first replan after `frames` depth frames from `start` looking along
// +x (with `detections` per frame, moved by `velocity` per second), all in
// one step at t = frames/30 s.
struct FirstReplan {
  PlannerParams params;
  Planner planner;
  tools::DepthFrameBuffers buffers;
  std::vector<SensorFrame> frames;
  std::vector<std::vector<Detection>> detections;
  PlannerInput input;
  FirstReplan(const PlannerParams& p, const tools::BoxWorld& world, const Eigen::Vector3d& start,
              const Eigen::Vector3d& goal, int count = 8, std::vector<Detection> seen = {},
              Eigen::Vector2d velocity = Eigen::Vector2d::Zero())
      : params(p), planner(p, start) {
    const DepthIntrinsics in = tools::intrinsics_for_hfov(p.sensor.hfov_deg, 160, 90);
    world.render({start.x(), start.y(), start.z(), 0.0}, in, p.sensor.range_max, buffers);
    frames.resize(count);
    detections.resize(count);
    for (int k = 0; k < count; ++k) {
      SensorFrame& f = frames[k];
      f.time = k / 30.0;
      f.camera = {start.x(), start.y(), start.z(), 0.0};
      f.depth = buffers.depth.data();
      f.depth_stride = 160;
      f.intrinsics = in;
      f.dynamic_mask = buffers.dynamic_mask.data();
      detections[k] = seen;
      for (Detection& d : detections[k]) {
        d.x += velocity.x() * f.time;
        d.y += velocity.y() * f.time;
      }
      f.detections = detections[k];
    }
    input.time = count / 30.0;
    input.position = start;
    input.goal = goal;
    input.frames = frames;
  }
  const PlannerOutput& step() { return planner.step(input); }
};

// The reported check of the candidate equals its definition (the
// candidate is the output trajectory for replanned, replanned_partial and
// evasive). Tolerance: the same arithmetic on the same samples, 1e-12 m.
void expect_reported_check(const PlannerParams& params, const Planner& planner,
                           const PlannerOutput& out) {
  const Expected e =
      expected_check(params, planner.distance_field(), *out.trajectory, out.obstacles);
  EXPECT_NEAR(out.candidate_static_clearance, e.static_clearance, 1e-12);
  if (std::isinf(e.dynamic_clearance)) {
    EXPECT_EQ(out.candidate_dynamic_clearance, e.dynamic_clearance);
  } else {
    EXPECT_NEAR(out.candidate_dynamic_clearance, e.dynamic_clearance, 1e-12);
  }
  EXPECT_NEAR(out.candidate_failure_time, e.failure, 1e-12);
}

void expect_same_trajectory(const UniformBSpline& a, const UniformBSpline& b) {
  ASSERT_EQ(a.duration(), b.duration());
  for (double t = 0.0; t <= a.duration(); t += 0.1) {
    ASSERT_EQ(a.position(t), b.position(t)) << "t = " << t;
  }
}

// The box world's first candidate passes the inflated box at min_d ≈ 0.52 m
// (its start is 1.87 m from it, so the start clamp of the margin does not
// bind). safety_margin below, at and above min_d: clearance = min_d − margin
// with the status and failure time that follow.
TEST(SafetyCheck, StaticMarginBelowAtAndAboveTheTrajectorysDistance) {
  const Eigen::Vector3d start(0, 0, 1.2), goal(6, 0, 1.2);
  PlannerParams base = test::deterministic_planner_params();
  base.safety_margin = 0.0;
  FirstReplan baseline(base, box_world(), start, goal);
  const PlannerOutput& b = baseline.step();
  ASSERT_EQ(b.status, PlanStatus::replanned);
  expect_reported_check(base, baseline.planner, b);
  const Expected e0 =
      expected_check(base, baseline.planner.distance_field(), *b.trajectory, b.obstacles);
  const double min_d = e0.min_distance;
  ASSERT_GT(min_d, 0.4);
  ASSERT_LT(min_d, 0.7);
  EXPECT_NEAR(b.candidate_static_clearance, min_d, 1e-12);
  EXPECT_EQ(b.candidate_failure_time, -1.0);
  EXPECT_EQ(b.candidate_dynamic_clearance, std::numeric_limits<double>::infinity());

  // Above the margin by 0.1 m, exactly at it: passes.
  for (const double above : {0.1, 0.0}) {
    SCOPED_TRACE("margin = min_d - " + std::to_string(above));
    PlannerParams p = base;
    p.safety_margin = min_d - above;
    FirstReplan r(p, box_world(), start, goal);
    const PlannerOutput& out = r.step();
    EXPECT_EQ(out.status, PlanStatus::replanned);
    expect_same_trajectory(*out.trajectory, *b.trajectory);
    EXPECT_NEAR(out.candidate_static_clearance, above, 1e-12);
    EXPECT_GE(out.candidate_static_clearance, 0.0);
    EXPECT_EQ(out.candidate_failure_time, -1.0);
    expect_reported_check(p, r.planner, out);
  }
  // Below it by 0.1 m: fails where the trajectory first comes within the
  // margin; that is later than min_safe_horizon (O10: its safe prefix is
  // flown), or earlier (braking: no obstacle to evade).
  PlannerParams below = base;
  below.safety_margin = min_d + 0.1;
  const Expected e =
      expected_check(below, baseline.planner.distance_field(), *b.trajectory, b.obstacles);
  ASSERT_GT(e.failure, below.min_safe_horizon);
  {
    FirstReplan r(below, box_world(), start, goal);
    const PlannerOutput& out = r.step();
    EXPECT_EQ(out.status, PlanStatus::replanned_partial);
    expect_same_trajectory(*out.trajectory, *b.trajectory);
    EXPECT_NEAR(out.candidate_static_clearance, -0.1, 1e-12);
    EXPECT_NEAR(out.candidate_failure_time, e.failure, 1e-12);
    // The failure is the first sample within the margin.
    const Eigen::Vector3d before = b.trajectory->position(e.failure - kSampleStep);
    const Eigen::Vector3d at = b.trajectory->position(e.failure);
    EXPECT_GE(r.planner.distance_field().distance(before.x(), before.y()), below.safety_margin);
    EXPECT_LT(r.planner.distance_field().distance(at.x(), at.y()), below.safety_margin);
  }
  {
    PlannerParams p = below;
    p.min_safe_horizon = e.failure + 0.01;
    FirstReplan r(p, box_world(), start, goal);
    const PlannerOutput& out = r.step();
    EXPECT_EQ(out.status, PlanStatus::braking);
    EXPECT_NEAR(out.candidate_static_clearance, -0.1, 1e-12);
    EXPECT_NEAR(out.candidate_failure_time, e.failure, 1e-12);
    // Braking from rest: the trajectory stays at the start.
    EXPECT_LT((out.trajectory->position(out.trajectory->duration()) - start).norm(), 1e-9);
  }
}

// The margin never asks for more than the start has, less 2 cm: with a
// margin beyond the start's distance the check uses d(start) − 0.02, and the
// candidate (the same as with no margin) fails at its first sample beyond
// the start, before min_safe_horizon: braking.
TEST(SafetyCheck, StaticMarginIsClampedAtTheStartsDistance) {
  const Eigen::Vector3d start(0, 0, 1.2), goal(6, 0, 1.2);
  PlannerParams base = test::deterministic_planner_params();
  base.safety_margin = 0.0;
  FirstReplan baseline(base, box_world(), start, goal);
  const PlannerOutput& b = baseline.step();
  ASSERT_EQ(b.status, PlanStatus::replanned);
  PlannerParams p = base;
  p.safety_margin = 5.0;
  FirstReplan r(p, box_world(), start, goal);
  const PlannerOutput& out = r.step();
  const double d0 = r.planner.distance_field().distance(start.x(), start.y());
  ASSERT_GT(d0, 1.0);
  ASSERT_LT(d0, p.safety_margin);
  const Expected e =
      expected_check(p, baseline.planner.distance_field(), *b.trajectory, b.obstacles);
  EXPECT_NEAR(out.candidate_static_clearance, e.min_distance - (d0 - 0.02), 1e-12);
  EXPECT_NEAR(out.candidate_failure_time, e.failure, 1e-12);
  EXPECT_GT(out.candidate_failure_time, 0.0);
  EXPECT_LT(out.candidate_failure_time, p.min_safe_horizon);
  EXPECT_EQ(out.status, PlanStatus::braking);
}

// A replan whose candidate fails the check while the previous trajectory
// still passes it (and still leads somewhere) keeps the previous one. The
// second replan heads for a goal beside the box: its candidate passes the
// inflated box at ≈ 0.33 m, within safety_margin = 0.45; the first one's
// (≈ 0.52 m) does not.
TEST(SafetyCheck, StaticMarginKeepsThePreviousTrajectory) {
  const Eigen::Vector3d start(0, 0, 1.2);
  for (const double margin : {0.45, 0.25}) {
    SCOPED_TRACE("safety_margin " + std::to_string(margin));
    PlannerParams p = test::deterministic_planner_params();
    p.safety_margin = margin;
    FirstReplan r(p, box_world(), start, {6, 0, 1.2});
    const PlannerOutput& first = r.step();
    ASSERT_EQ(first.status, PlanStatus::replanned);
    const double first_start = first.trajectory_start;
    const UniformBSpline previous = *first.trajectory;
    r.input.time += 0.1;
    r.input.frames = {};
    r.input.goal = {4.5, 0.3, 1.2};
    const PlannerOutput& out = r.step();
    if (margin > 0.4) {
      EXPECT_EQ(out.status, PlanStatus::kept_previous);
      EXPECT_LT(out.candidate_static_clearance, 0.0);
      EXPECT_GE(out.candidate_failure_time, 0.0);
      EXPECT_EQ(out.trajectory_start, first_start);
      expect_same_trajectory(*out.trajectory, previous);
    } else {
      EXPECT_EQ(out.status, PlanStatus::replanned);
      expect_reported_check(p, r.planner, out);
      const Expected e =
          expected_check(p, r.planner.distance_field(), *out.trajectory, out.obstacles);
      EXPECT_GT(e.min_distance, 0.25);
      EXPECT_LT(e.min_distance, 0.45);
      EXPECT_NEAR(out.candidate_static_clearance, e.min_distance - margin, 1e-12);
    }
  }
}

// The dynamic margin against a pedestrian walking toward the UAV. The O8
// dodge solves are off (dodge_clearance = −10) so that the candidate does
// not depend on dynamic_margin; the warm start needs a previous trajectory,
// which the first replan has not.
TEST(SafetyCheck, DynamicMarginBelowAtAndAboveTheTrajectorysGap) {
  const Eigen::Vector3d start(0, 0, 1.2), goal(6, 0, 1.2);
  const std::vector<Detection> pedestrian = one_pedestrian(4.0, 0.1);
  const Eigen::Vector2d walk(-1.0, 0.0);
  PlannerParams base = test::deterministic_planner_params();
  base.dodge_clearance = -10.0;
  base.dynamic_margin = 0.0;
  FirstReplan baseline(base, tools::BoxWorld{}, start, goal, 8, pedestrian, walk);
  const PlannerOutput& b = baseline.step();
  ASSERT_EQ(b.obstacles.size(), 1u);
  EXPECT_LT(b.obstacles[0].vx, -0.5);  // tracked as walking toward the UAV
  ASSERT_EQ(b.status, PlanStatus::replanned);
  expect_reported_check(base, baseline.planner, b);
  const Expected e0 =
      expected_check(base, baseline.planner.distance_field(), *b.trajectory, b.obstacles);
  const double gap = e0.min_gap;
  ASSERT_GT(gap, 0.1);
  EXPECT_NEAR(b.candidate_dynamic_clearance, gap, 1e-12);
  for (const double above : {0.05, 0.0}) {
    SCOPED_TRACE("dynamic_margin = gap - " + std::to_string(above));
    PlannerParams p = base;
    p.dynamic_margin = gap - above;
    FirstReplan r(p, tools::BoxWorld{}, start, goal, 8, pedestrian, walk);
    const PlannerOutput& out = r.step();
    EXPECT_EQ(out.status, PlanStatus::replanned);
    expect_same_trajectory(*out.trajectory, *b.trajectory);
    EXPECT_NEAR(out.candidate_dynamic_clearance, above, 1e-12);
    EXPECT_EQ(out.candidate_failure_time, -1.0);
    expect_reported_check(p, r.planner, out);
  }
  PlannerParams below = base;
  below.dynamic_margin = gap + 0.05;
  const Expected e =
      expected_check(below, baseline.planner.distance_field(), *b.trajectory, b.obstacles);
  ASSERT_GT(e.failure, 0.0);
  for (const bool partial : {true, false}) {
    SCOPED_TRACE(partial ? "failure after min_safe_horizon" : "failure before min_safe_horizon");
    PlannerParams p = below;
    p.min_safe_horizon = partial ? e.failure - 0.01 : e.failure + 0.01;
    FirstReplan r(p, tools::BoxWorld{}, start, goal, 8, pedestrian, walk);
    const PlannerOutput& out = r.step();
    EXPECT_NEAR(out.candidate_dynamic_clearance, -0.05, 1e-12);
    EXPECT_NEAR(out.candidate_failure_time, e.failure, 1e-12);
    if (partial) {
      EXPECT_EQ(out.status, PlanStatus::replanned_partial);
      expect_same_trajectory(*out.trajectory, *b.trajectory);
    } else {
      // Standing still keeps more distance from this slow pedestrian than
      // flying at it does: braking, not evasive.
      EXPECT_EQ(out.status, PlanStatus::braking);
      EXPECT_LT((out.trajectory->position(out.trajectory->duration()) - start).norm(), 1e-9);
    }
  }
}

// optimizer.obstacle_growth: the check asks for growth·(age + t) more gap
// at prediction time t (and J_c for the same, so the candidate changes too):
// the reported check follows the definition, and the same trajectory
// checked without the growth has the larger clearance.
TEST(SafetyCheck, ObstacleGrowthWidensTheGapWithPredictionTime) {
  const Eigen::Vector3d start(0, 0, 1.2), goal(6, 0, 1.2);
  const std::vector<Detection> pedestrian = one_pedestrian(4.0, 0.1);
  const Eigen::Vector2d walk(-1.0, 0.0);
  PlannerParams p = test::deterministic_planner_params();
  p.dodge_clearance = -10.0;
  p.optimizer.obstacle_growth = 0.3;
  FirstReplan r(p, tools::BoxWorld{}, start, goal, 8, pedestrian, walk);
  const PlannerOutput& out = r.step();
  ASSERT_EQ(out.obstacles.size(), 1u);
  expect_reported_check(p, r.planner, out);
  PlannerParams still = p;
  still.optimizer.obstacle_growth = 0.0;
  const Expected e0 =
      expected_check(still, r.planner.distance_field(), *out.trajectory, out.obstacles);
  EXPECT_GT(e0.dynamic_clearance, out.candidate_dynamic_clearance + 1e-3);
  PlannerParams bad = p;
  bad.optimizer.obstacle_growth = -0.1;
  EXPECT_THROW(bad.validate(), InvalidArgument);
}

// A fast pedestrian close ahead: no candidate clears it, and standing still
// is the worse collision, so the candidate is flown (evasive) for any
// dynamic_margin, its reported gap being the trajectory's less the margin —
// unless the candidate fails the static check too.
TEST(SafetyCheck, DynamicMarginEvasive) {
  const Eigen::Vector3d start(0, 0, 1.2), goal(6, 0, 1.2);
  const std::vector<Detection> pedestrian = one_pedestrian(2.5, 0.1);
  double gap = 0.0;
  for (const double margin : {0.0, 0.5}) {
    SCOPED_TRACE("dynamic_margin " + std::to_string(margin));
    PlannerParams p = test::deterministic_planner_params();
    p.dodge_clearance = -10.0;
    p.min_safe_horizon = 100.0;
    p.dynamic_margin = margin;
    p.escape_directions = 0;  // O10 alone (O11's fan would fly away: SafetyCheck.Escape*)
    FirstReplan r(p, tools::BoxWorld{}, start, goal, 8, pedestrian, {-1.5, 0.0});
    const PlannerOutput& out = r.step();
    EXPECT_EQ(out.status, PlanStatus::evasive);
    expect_reported_check(p, r.planner, out);
    const Expected e =
        expected_check(p, r.planner.distance_field(), *out.trajectory, out.obstacles);
    if (margin == 0.0) gap = e.min_gap;
    EXPECT_NEAR(out.candidate_dynamic_clearance, gap - margin, 1e-12);
    EXPECT_LT(out.candidate_dynamic_clearance, 0.0);
    EXPECT_GE(out.candidate_static_clearance, 0.0);
    EXPECT_GE(out.candidate_failure_time, 0.0);
  }
  // The same pedestrian, and the candidate also fails the static check (the
  // box beside the way, safety_margin clamped at the start's distance): a
  // trajectory too close to the map is never flown to evade: braking.
  PlannerParams p = test::deterministic_planner_params();
  p.dodge_clearance = -10.0;
  p.min_safe_horizon = 100.0;
  p.safety_margin = 5.0;
  p.max_rebound_rounds = 0;  // the rebound (O5) would push it clear of the pedestrian too
  p.escape_directions = 0;   // O10 alone (O11's fan would fly clear of both)
  FirstReplan r(p, box_world(), start, goal, 8, pedestrian, {-1.5, 0.0});
  const PlannerOutput& out = r.step();
  EXPECT_LT(out.candidate_static_clearance, 0.0);
  EXPECT_LT(out.candidate_dynamic_clearance, 0.0);
  EXPECT_EQ(out.status, PlanStatus::braking);
}

// (O11) Escape: the fast pedestrian of DynamicMarginEvasive, with
// escape_directions 12: the evasive candidate would hit it, so the fan is
// checked and one of its manoeuvres flown (escaping) — clear of the map,
// keeping more distance from the pedestrian (the check's definition on the
// flown trajectory) than the evasive candidate did, and at least escape_enough
// or as much as any manoeuvre of the fan (each re-derived here).
TEST(SafetyCheck, EscapeKeepsMoreDistanceThanTheEvasiveCandidate) {
  const Eigen::Vector3d start(0, 0, 1.2), goal(6, 0, 1.2);
  const std::vector<Detection> pedestrian = one_pedestrian(2.5, 0.1);
  PlannerParams p = test::deterministic_planner_params();
  p.dodge_clearance = -10.0;
  p.min_safe_horizon = 100.0;
  p.escape_directions = 0;  // off: O10's evasive candidate
  FirstReplan evasive(p, tools::BoxWorld{}, start, goal, 8, pedestrian, {-1.5, 0.0});
  const PlannerOutput& e = evasive.step();
  ASSERT_EQ(e.status, PlanStatus::evasive);
  const double evasive_clearance = e.candidate_dynamic_clearance;
  ASSERT_LT(evasive_clearance, 0.0);
  p.escape_directions = 12;
  p.escape_trigger = 0.0;  // any shortfall of dynamic_margin
  FirstReplan r(p, tools::BoxWorld{}, start, goal, 8, pedestrian, {-1.5, 0.0});
  const PlannerOutput& out = r.step();
  EXPECT_EQ(out.status, PlanStatus::escaping);
  EXPECT_STREQ(to_string(out.status), "escaping");
  const Expected flown =
      expected_check(p, r.planner.distance_field(), *out.trajectory, out.obstacles);
  EXPECT_GE(flown.static_clearance, 0.0);
  EXPECT_GT(flown.dynamic_clearance, evasive_clearance + 0.1);
  // The flown manoeuvre is the fan's best by escape_better's order.
  double best = -std::numeric_limits<double>::infinity();
  const double ts = p.optimizer.knot_span();
  std::vector<Eigen::Vector3d> q(p.brake_control_points);
  for (int k = 0; k < 2 * p.escape_directions; ++k) {
    planner::escape_control_points(start, Eigen::Vector3d::Zero(),
                                   planner::escape_target(k, 12, p.optimizer.v_max), p.escape_time,
                                   p.optimizer.a_max, ts, q);
    UniformBSpline s;
    s.set_control_points(q, ts);
    const Expected c = expected_check(p, r.planner.distance_field(), s, out.obstacles);
    if (c.static_clearance >= 0.0)
      best = std::max(best, std::min(c.dynamic_clearance, p.escape_enough));
  }
  EXPECT_NEAR(std::min(flown.dynamic_clearance, p.escape_enough), best, 1e-12);
  // escape_trigger just below the evasive candidate's clearance: the fan is
  // not checked, the candidate is flown; just above it: the fan again.
  for (const double above : {-0.01, 0.01}) {
    PlannerParams t = p;
    t.escape_trigger = std::min(0.0, evasive_clearance + above);
    FirstReplan tr(t, tools::BoxWorld{}, start, goal, 8, pedestrian, {-1.5, 0.0});
    EXPECT_EQ(tr.step().status, above < 0.0 ? PlanStatus::evasive : PlanStatus::escaping)
        << "escape_trigger " << t.escape_trigger;
  }
  // escape_time 0 from rest: every manoeuvre is standing still, which keeps
  // less distance than the evasive candidate: that is flown, as without the fan.
  p.escape_time = 0.0;
  FirstReplan still(p, tools::BoxWorld{}, start, goal, 8, pedestrian, {-1.5, 0.0});
  EXPECT_EQ(still.step().status, PlanStatus::evasive);
  // The default fan is this one (12 directions).
  EXPECT_EQ(PlannerParams{}.escape_directions, 12);
}

// Where the alternative does not hit the pedestrian (the slow one of
// DynamicMarginBelowAtAndAboveTheTrajectorysGap: braking keeps clear of it),
// the fan is not flown: braking, as without it.
TEST(SafetyCheck, EscapeOnlyWhenTheAlternativeWouldHit) {
  const Eigen::Vector3d start(0, 0, 1.2), goal(6, 0, 1.2);
  const std::vector<Detection> pedestrian = one_pedestrian(4.0, 0.1);
  PlannerParams p = test::deterministic_planner_params();
  p.dodge_clearance = -10.0;
  p.min_safe_horizon = 100.0;
  p.dynamic_margin = 1.2;  // the candidate fails, standing still does not
  p.escape_directions = 12;
  p.escape_trigger = 0.0;
  FirstReplan r(p, tools::BoxWorld{}, start, goal, 8, pedestrian, {-1.0, 0.0});
  const PlannerOutput& out = r.step();
  ASSERT_LT(out.candidate_dynamic_clearance, 0.0);
  EXPECT_EQ(out.status, PlanStatus::braking);
  EXPECT_LT((out.trajectory->position(out.trajectory->duration()) - start).norm(), 1e-9);
  const Expected braking =
      expected_check(p, r.planner.distance_field(), *out.trajectory, out.obstacles);
  EXPECT_GE(braking.dynamic_clearance, 0.0);
  // Even where a manoeuvre of the fan would keep more distance (escape_enough
  // 100: the largest clearance wins, and flying away from the pedestrian
  // beats standing still).
  p.escape_enough = 100.0;
  FirstReplan far(p, tools::BoxWorld{}, start, goal, 8, pedestrian, {-1.0, 0.0});
  EXPECT_EQ(far.step().status, PlanStatus::braking);
}

// The second replan heads for a goal past a pedestrian standing on the way
// there: its candidates (from the guide path and warm-started from the
// previous trajectory) pass the pedestrian at ≈ 0.21 m, the previous
// trajectory (along y = 0) at ≈ 0.68 m. dynamic_margin 0.6 keeps the
// previous one; 0.1 takes the new one.
TEST(SafetyCheck, DynamicMarginKeepsThePreviousTrajectory) {
  const Eigen::Vector3d start(0, 0, 1.2);
  for (const double margin : {0.6, 0.1}) {
    SCOPED_TRACE("dynamic_margin " + std::to_string(margin));
    PlannerParams p = test::deterministic_planner_params();
    p.dodge_clearance = -10.0;
    p.dynamic_margin = margin;
    FirstReplan r(p, tools::BoxWorld{}, start, {6, 0, 1.2});
    const PlannerOutput& first = r.step();
    ASSERT_EQ(first.status, PlanStatus::replanned);
    const double first_start = first.trajectory_start;
    const UniformBSpline previous = *first.trajectory;
    const std::vector<Detection> pedestrian = one_pedestrian(2.0, 1.25);
    r.detections[0] = pedestrian;
    r.frames[0].detections = r.detections[0];
    r.frames[0].time = r.input.time + 0.01;
    r.input.frames = std::span(r.frames.data(), 1);
    r.input.time += 0.1;
    r.input.goal = {5, 3, 1.2};
    const PlannerOutput& out = r.step();
    ASSERT_EQ(out.obstacles.size(), 1u);
    const Expected prev = expected_check(p, r.planner.distance_field(), previous, out.obstacles);
    EXPECT_GT(prev.min_gap, 0.6);  // the previous trajectory passes with either margin
    if (margin > 0.5) {
      EXPECT_EQ(out.status, PlanStatus::kept_previous);
      EXPECT_LT(out.candidate_dynamic_clearance, 0.0);
      EXPECT_GE(out.candidate_failure_time, 0.0);
      EXPECT_EQ(out.trajectory_start, first_start);
      expect_same_trajectory(*out.trajectory, previous);
    } else {
      EXPECT_EQ(out.status, PlanStatus::replanned);
      expect_reported_check(p, r.planner, out);
      const Expected e =
          expected_check(p, r.planner.distance_field(), *out.trajectory, out.obstacles);
      EXPECT_GT(e.min_gap, 0.1);
      EXPECT_LT(e.min_gap, 0.6);
      EXPECT_NEAR(out.candidate_dynamic_clearance, e.min_gap - margin, 1e-12);
    }
  }
}

}  // namespace
}  // namespace spot

// (O11) The escape manoeuvres (kernels/planner/escape.hpp): their
// kinematics against the definition (the velocity moves in a straight line
// toward the target at a_max until escape_time, then to rest at a_max), their
// control points, the fan's directions and the choice between two of them.
// The planner's use of them is in safety_check_test (SafetyCheck.Escape*).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "kernels/planner/escape.hpp"
#include "kernels/planner/seeds.hpp"
#include "spot/error.hpp"
#include "spot/optimizer.hpp"
#include "spot/trajectory.hpp"

namespace spot::planner {
namespace {

const Eigen::Vector3d kStart(1.0, -2.0, 1.2);

// Velocity by central differences of escape_position.
Eigen::Vector2d velocity(const Eigen::Vector3d& v0, const Eigen::Vector2d& target, double go,
                         double a_max, double t) {
  const double h = 1e-5;
  return ((escape_position(kStart, v0, target, go, a_max, t + h) -
           escape_position(kStart, v0, target, go, a_max, t - h)) /
          (2 * h))
      .head<2>();
}

// Reaching the target before go_time: the velocity is v0 + a_max·t·u
// (u the unit vector toward the target) until |target − v0|/a_max, the target
// until go_time, then target·(1 − a_max·(t − go)/|target|) to rest; the
// position is their integral, with rest at the end and z held.
TEST(Escape, PositionIntegratesTheVelocityProfile) {
  const Eigen::Vector3d v0(2.0, 0.0, 0.0);
  const Eigen::Vector2d target(0.0, 2.0);
  const double a_max = 3.0, go = 1.5;
  const double reach = (target - v0.head<2>()).norm() / a_max;  // 0.943 s
  ASSERT_LT(reach, go);
  const Eigen::Vector2d u = (target - v0.head<2>()).normalized();
  for (const double t : {0.1, 0.5, 0.9}) {
    EXPECT_LT((velocity(v0, target, go, a_max, t) - (v0.head<2>() + a_max * t * u)).norm(), 1e-6)
        << "t = " << t;
  }
  for (const double t : {1.0, 1.4}) {
    EXPECT_LT((velocity(v0, target, go, a_max, t) - target).norm(), 1e-6) << "t = " << t;
  }
  const double stop = target.norm() / a_max;
  for (const double s : {0.1, 0.5}) {
    const Eigen::Vector2d expect = target * (1.0 - a_max * s / target.norm());
    EXPECT_LT((velocity(v0, target, go, a_max, go + s) - expect).norm(), 1e-6) << "s = " << s;
  }
  // The end point: the integral of the three phases.
  const Eigen::Vector2d accel = v0.head<2>() * reach + 0.5 * a_max * u * reach * reach;
  const Eigen::Vector2d cruise = target * (go - reach);
  const Eigen::Vector2d brake = 0.5 * target * stop;
  const Eigen::Vector3d end = escape_position(kStart, v0, target, go, a_max, go + stop + 1.0);
  EXPECT_LT((end.head<2>() - (kStart.head<2>() + accel + cruise + brake)).norm(), 1e-12);
  EXPECT_EQ(end.z(), kStart.z());
  EXPECT_LT(velocity(v0, target, go, a_max, go + stop + 0.5).norm(), 1e-6);
}

// Not reaching it: the turn stops part way at go_time and the braking
// starts from there; the speed never exceeds max(|v0|, |target|) and the
// acceleration (second differences) never exceeds a_max.
TEST(Escape, ShortGoTimeBrakesFromWhereTheTurnStopped) {
  const Eigen::Vector3d v0(2.0, 0.0, 0.0);
  const Eigen::Vector2d target(-2.0, 0.0);
  const double a_max = 3.0, go = 0.5;
  const Eigen::Vector2d at_go = velocity(v0, target, go, a_max, go - 1e-3);
  EXPECT_NEAR(at_go.x(), 2.0 - a_max * go, 1e-2);
  const double h = 1e-3;
  for (double t = h; t < 3.0; t += 0.01) {
    EXPECT_LE(velocity(v0, target, go, a_max, t).norm(), 2.0 + 1e-6) << "t = " << t;
    const Eigen::Vector3d acc = (escape_position(kStart, v0, target, go, a_max, t + h) -
                                 2.0 * escape_position(kStart, v0, target, go, a_max, t) +
                                 escape_position(kStart, v0, target, go, a_max, t - h)) /
                                (h * h);
    EXPECT_LE(acc.head<2>().norm(), a_max * (1.0 + 1e-3)) << "t = " << t;
  }
  // Rest where the velocity 0.5 m/s along +x brakes to zero: its stopping distance.
  const Eigen::Vector3d end = escape_position(kStart, v0, target, go, a_max, 10.0);
  const double along_turn = 2.0 * go - 0.5 * a_max * go * go;  // 0.625 m
  const double v_go = 2.0 - a_max * go;                        // 0.5 m/s
  EXPECT_NEAR(end.x() - kStart.x(), along_turn + 0.5 * v_go * v_go / a_max, 1e-12);
  EXPECT_NEAR(end.y(), kStart.y(), 1e-12);
}

// The control points: the first three from the start state with zero
// acceleration (start_control_points), the others at the manoeuvre's
// positions of the knot times (i − 1)·ts; the spline starts at the start.
TEST(Escape, ControlPointsSampleTheManoeuvre) {
  const Eigen::Vector3d v0(1.5, 0.5, 0.0);
  const Eigen::Vector2d target(0.0, -2.0);
  const double ts = 0.24, a_max = 3.0, go = 1.0;
  std::vector<Eigen::Vector3d> q(12);
  escape_control_points(kStart, v0, target, go, a_max, ts, q);
  Eigen::Vector3d start[3];
  start_control_points(kStart, v0, Eigen::Vector3d::Zero(), ts, start);
  for (int i = 0; i < kFixedControlPoints; ++i) EXPECT_EQ(q[i], start[i]) << "i = " << i;
  for (int i = kFixedControlPoints; i < 12; ++i) {
    EXPECT_LT((q[i] - escape_position(kStart, v0, target, go, a_max, (i - 1) * ts)).norm(), 1e-12)
        << "i = " << i;
  }
  UniformBSpline s;
  s.set_control_points(q, ts);
  EXPECT_LT((s.position(0.0) - kStart).norm(), 1e-12);
  EXPECT_LT((s.velocity(0.0) - v0).norm(), 1e-12);
  std::vector<Eigen::Vector3d> few(6);
  EXPECT_THROW(escape_control_points(kStart, v0, target, go, a_max, ts, few), InvalidArgument);
}

// The fan: `directions` angles at v_max, then the same at v_max / 2.
TEST(Escape, TargetsFanOutAtTwoSpeeds) {
  const int n = 8;
  for (int k = 0; k < 2 * n; ++k) {
    const Eigen::Vector2d t = escape_target(k, n, 2.0);
    EXPECT_NEAR(t.norm(), k < n ? 2.0 : 1.0, 1e-12) << "k = " << k;
    const double angle = 2.0 * std::numbers::pi * (k % n) / n;
    EXPECT_NEAR(t.x(), t.norm() * std::cos(angle), 1e-12);
    EXPECT_NEAR(t.y(), t.norm() * std::sin(angle), 1e-12);
  }
}

// The choice: clear of the map first, then dynamic clearance up to
// `enough`, then progress toward the goal.
TEST(Escape, ChoiceOrdersMapThenClearanceUpToEnoughThenProgress) {
  const double enough = 0.3;
  const EscapeScore hits_map{-0.01, 2.0, 5.0}, close{0.1, 0.05, 5.0}, far{0.1, 0.2, 0.0};
  EXPECT_TRUE(escape_better(close, hits_map, enough));
  EXPECT_FALSE(escape_better(hits_map, close, enough));
  EXPECT_TRUE(escape_better(far, close, enough));
  EXPECT_FALSE(escape_better(close, far, enough));
  // Beyond `enough` the clearances count as equal: progress decides.
  const EscapeScore enough_slow{0.1, 0.4, 0.5}, enough_fast{0.1, 0.31, 1.5};
  EXPECT_TRUE(escape_better(enough_fast, enough_slow, enough));
  EXPECT_FALSE(escape_better(enough_slow, enough_fast, enough));
  EXPECT_TRUE(escape_better(enough_slow, enough_fast, 1.0));
  EXPECT_FALSE(escape_better(far, far, enough));  // strict
}

}  // namespace
}  // namespace spot::planner

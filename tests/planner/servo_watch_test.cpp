// Tests of (F2), the camera servo watch (ServoWatchParams,
// include/spot/planner.hpp; kernels/planner/servo_watch.hpp): a servo that
// follows its targets is never degraded, a stuck or lagging one is, and a
// planner whose camera is stuck looking sideways does not fly into space it
// never saw.
#include "kernels/planner/servo_watch.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "spot/angle.hpp"
#include "spot/error.hpp"
#include "spot/planner.hpp"
#include "tests/common/planner_params.hpp"
#include "tools/common/flight.hpp"

namespace spot {
namespace {

constexpr double kDt = 1.0 / 30.0;
constexpr double kRate = std::numbers::pi;  // rad/s, PlannerParams::servo_rate

// A servo of rate kRate toward targets that change every 0.08 s (replans),
// with measurement noise σ (rad); stuck from `stick_from` to `stick_to`.
// Returns, per step, whether the watch says degraded.
std::vector<bool> watch(double sigma, double stick_from, double stick_to, int steps) {
  planner::ServoWatch w(ServoWatchParams{}, kRate);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, sigma);
  std::uniform_real_distribution<double> target_draw(-3.0, 3.0);
  double yaw = 0.0, target = 0.0, last_replan = -1.0;
  std::vector<bool> degraded;
  for (int k = 0; k < steps; ++k) {
    const double t = k * kDt;
    if (k > 0) {
      const bool stuck = t > stick_from && t <= stick_to;
      if (!stuck) {
        yaw = wrap_angle(yaw + std::clamp(wrap_angle(target - yaw), -kRate * kDt, kRate * kDt));
      }
    }
    const double measured = wrap_angle(yaw + (sigma > 0.0 ? noise(rng) : 0.0));
    degraded.push_back(w.update(t, measured));
    if (t - last_replan >= 0.08 - 1e-9) {
      target = (k / 30) % 2 == 0 ? target_draw(rng) : target;  // new targets every other second
      w.commanded(target);
      last_replan = t;
    }
  }
  return degraded;
}

TEST(ServoWatch, ServoThatFollowsIsNeverDegraded) {
  for (double sigma : {0.0, 0.0087}) {  // exact, and the simulator's moderate yaw noise
    const std::vector<bool> d = watch(sigma, 1e9, 1e9, 3000);
    EXPECT_EQ(std::count(d.begin(), d.end(), true), 0) << "σ " << sigma;
  }
}

TEST(ServoWatch, StuckServoIsDegradedUntilHoldAfterItMovesAgain) {
  const std::vector<bool> d = watch(0.0, 2.0, 5.0, 300);  // stuck from 2 s to 5 s
  EXPECT_FALSE(d[static_cast<int>(1.9 / kDt)]);
  // Some step in [2, 2.5] s is degraded (as soon as a target is away), and
  // it stays degraded to the end of the stick.
  bool seen = false;
  for (int k = static_cast<int>(2.0 / kDt); k <= static_cast<int>(2.5 / kDt); ++k) seen |= d[k];
  EXPECT_TRUE(seen);
  EXPECT_TRUE(d[static_cast<int>(4.9 / kDt)]);
  EXPECT_FALSE(d[static_cast<int>(6.5 / kDt)]) << "hold 1 s after the servo moves again";
}

TEST(ServoWatch, ToleranceZeroSwitchesItOff) {
  ServoWatchParams p;
  p.tolerance = 0.0;
  planner::ServoWatch w(p, kRate);
  w.commanded(1.0);
  for (int k = 0; k < 30; ++k) EXPECT_FALSE(w.update(k * kDt, 0.0));  // never moves
}

TEST(ServoWatchParams, ValidateNamesTheField) {
  PlannerParams p;
  p.servo_watch.hold = -1.0;
  try {
    p.validate();
    FAIL() << "hold -1 accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("PlannerParams.servo_watch.hold"), std::string::npos);
  }
}

TEST(FirstUnobservedTime, FindsTheFirstSampleNotSeenRecently) {
  GridGeometry g;
  g.nx = g.ny = 100;
  g.resolution = 0.1;
  g.origin_x = g.origin_y = -5.0;
  Grid belief(g, 0.2f);  // P_prior everywhere ...
  for (int j = g.cell_y(-1.0); j <= g.cell_y(1.0); ++j)
    for (int i = g.cell_x(-0.1); i <= g.cell_x(3.0); ++i) belief(i, j) = 0.0f;  // ... but here
  // A straight line at 1 m/s along +x stays in the cleared strip; along −x
  // it leaves it beyond the skipped 0.2 m.
  const auto line = [](double dx) {
    std::vector<Eigen::Vector3d> q;
    for (int i = 0; i < 12; ++i) q.emplace_back(dx * 0.1 * (i - 1), 0.0, 1.2);
    return UniformBSpline(q, 0.1);
  };
  EXPECT_EQ(planner::first_unobserved_time(line(1.0), 0.0, 0.8, 0.05, belief.view(), 0.1f, 0.2),
            -1.0);
  const double t =
      planner::first_unobserved_time(line(-1.0), 0.0, 0.8, 0.05, belief.view(), 0.1f, 0.2);
  EXPECT_GE(t, 0.2);
  EXPECT_LE(t, 0.35);
  // A level above every cell: all seen.
  EXPECT_EQ(planner::first_unobserved_time(line(-1.0), 0.0, 0.8, 0.05, belief.view(), 0.3f, 0.2),
            -1.0);
}

// The camera stuck looking along +y (yaw π/2) whatever the planner
// commands, the goal 8 m along +x in an open room: the planner's last
// trajectory and the first time before 0.95 s (inside observed_horizon) it
// is in space not seen recently (−1: never).
double stuck_camera_flight(const PlannerParams& params, bool* degraded) {
  tools::BoxWorld w;
  w.boxes = {{-8, 6.0, 12, 6.5}};  // one far wall, in view
  const Eigen::Vector3d start(0, 0, 1.2);
  const double yaw = 0.5 * std::numbers::pi;
  const DepthIntrinsics in = tools::intrinsics_for_hfov(params.sensor.hfov_deg, 160, 90);
  tools::DepthFrameBuffers buffers;
  w.render({start.x(), start.y(), start.z(), yaw}, in, params.sensor.range_max, buffers);
  Planner planner(params, start);
  SensorFrame frame;
  frame.depth = buffers.depth.data();
  frame.depth_stride = 160;
  frame.intrinsics = in;
  frame.dynamic_mask = buffers.dynamic_mask.data();
  frame.camera = {start.x(), start.y(), start.z(), yaw};
  PlannerInput input;
  input.position = start;
  input.goal = {8, 0, 1.2};
  input.camera_yaw = yaw;
  double unobserved = -1.0;
  for (int k = 0; k < 30; ++k) {
    frame.time = input.time = k * kDt;
    input.frames = std::span(&frame, 1);
    const PlannerOutput& out = planner.step(input);
    *degraded = out.servo_degraded;
    if (out.status != PlanStatus::no_replan) {
      unobserved = planner::first_unobserved_time(*out.trajectory, 0.0, 0.95, 0.05,
                                                  planner.potential_belief(), 0.1f, 0.2);
    }
  }
  return unobserved;
}

TEST(Planner, StuckServoKeepsTheUAVInObservedSpace) {
  bool degraded = false;
  EXPECT_EQ(stuck_camera_flight(test::deterministic_planner_params(), &degraded), -1.0);
  EXPECT_TRUE(degraded);
  PlannerParams off = test::deterministic_planner_params();
  off.servo_watch.tolerance = 0.0;
  const double t = stuck_camera_flight(off, &degraded);
  EXPECT_FALSE(degraded);
  EXPECT_GE(t, 0.0) << "without the watch the trajectory must leave the observed wedge";
}

}  // namespace
}  // namespace spot

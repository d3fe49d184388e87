// Tests of (F1), the pose-jump detection and correction (PoseJumpParams,
// include/spot/planner.hpp; kernels/planner/pose_jump.hpp): the detector
// on steps, ramps, manoeuvres and white pose noise, and the planner keeping
// one map (no double wall) when its position estimate jumps.
#include "kernels/planner/pose_jump.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "spot/error.hpp"
#include "spot/planner.hpp"
#include "tests/common/planner_params.hpp"
#include "tools/common/flight.hpp"

namespace spot {
namespace {

constexpr double kDt = 1.0 / 30.0;

// A manoeuvring flight: x(t) = 2t + sin(3t), y(t) = cos(2t) (|a| up to 9 m/s²).
Eigen::Vector2d position_at(double t) { return {2 * t + std::sin(3 * t), std::cos(2 * t)}; }
Eigen::Vector2d velocity_at(double t) { return {2 + 3 * std::cos(3 * t), -2 * std::sin(2 * t)}; }

TEST(PoseJumpDetector, ManoeuvreWithoutAJumpIsNotOne) {
  planner::PoseJumpDetector d(PoseJumpParams{});
  for (int k = 0; k < 3000; ++k) {
    const double t = k * kDt;
    ASSERT_TRUE(d.update(t, position_at(t), velocity_at(t)).isZero()) << "step " << k;
  }
}

TEST(PoseJumpDetector, StepIsFoundOnceWithItsSize) {
  const PoseJumpParams p;
  planner::PoseJumpDetector d(p);
  const Eigen::Vector2d jump(0.2, -0.15);  // 0.25 m
  const int at = 100;
  int found = -1;
  Eigen::Vector2d size = Eigen::Vector2d::Zero();
  for (int k = 0; k < 400; ++k) {
    const double t = k * kDt;
    const Eigen::Vector2d e = k >= at ? jump : Eigen::Vector2d::Zero();
    const Eigen::Vector2d r = d.update(t, position_at(t) + e, velocity_at(t));
    if (!r.isZero()) {
      ASSERT_EQ(found, -1) << "a second jump at step " << k;
      found = k;
      size = r;
    }
  }
  EXPECT_EQ(found, at + p.window - 1);  // once the last window holds only jumped positions
  EXPECT_NEAR((size - jump).norm(), 0.0, 0.01);
}

TEST(PoseJumpDetector, RampIsNotAJump) {
  // Positions drifting at up to 3 m/s against a zero velocity (a caller that
  // sends no velocity): the windows' means differ, but they are not flat.
  for (double slope : {0.01, 0.05, 0.0667, 0.08, 0.1}) {
    planner::PoseJumpDetector d(PoseJumpParams{});
    for (int k = 0; k < 200; ++k) {
      ASSERT_TRUE(d.update(k * kDt, {slope * k, 0.0}, Eigen::Vector2d::Zero()).isZero())
          << "slope " << slope << " m/step, step " << k;
    }
  }
}

TEST(PoseJumpDetector, WhitePoseNoiseIsNotAJump) {
  // σ = 0.05 m per axis per step (the simulator's moderate pose noise), 10⁵ steps.
  planner::PoseJumpDetector d(PoseJumpParams{});
  std::mt19937_64 rng(17);
  std::normal_distribution<double> noise(0.0, 0.05);
  int jumps = 0;
  for (int k = 0; k < 100000; ++k) {
    const double t = k * kDt;
    const Eigen::Vector2d n(noise(rng), noise(rng));
    if (!d.update(t, position_at(t) + n, velocity_at(t)).isZero()) ++jumps;
  }
  EXPECT_EQ(jumps, 0);
}

TEST(PoseJumpDetector, ThresholdZeroSwitchesItOff) {
  PoseJumpParams p;
  p.threshold = 0.0;
  planner::PoseJumpDetector d(p);
  for (int k = 0; k < 100; ++k) {
    EXPECT_TRUE(d.update(k * kDt, {k < 50 ? 0.0 : 5.0, 0.0}, Eigen::Vector2d::Zero()).isZero());
  }
}

TEST(PoseJumpParams, ValidateNamesTheField) {
  PoseJumpParams p;
  p.window = 0;
  try {
    p.validate();
    FAIL() << "window 0 accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("PlannerParams.pose_jump.window"), std::string::npos);
  }
  PlannerParams pp;
  pp.pose_jump.threshold = -1.0;
  EXPECT_THROW(pp.validate(), InvalidArgument);
}

// A hovering UAV in front of a corridor's walls; from step 45 on its
// position estimate (and so the camera pose of its frames) is jump_x m
// off along +x. The occupied cells of the planner's map after the jump.
std::set<std::pair<int, int>> occupied_after_jump(const PlannerParams& params, double jump_x,
                                                  Eigen::Vector2d* offset) {
  tools::BoxWorld w;
  w.boxes = {{-4, -2.0, 9.5, -1.5}, {-4, 1.5, 6.0, 2.0}, {9.0, -2.0, 9.5, 16}};
  const Eigen::Vector3d start(0, 0, 1.2), goal(0.2, 0, 1.2);
  const DepthIntrinsics in = tools::intrinsics_for_hfov(params.sensor.hfov_deg, 160, 90);
  tools::DepthFrameBuffers buffers;
  w.render({start.x(), start.y(), start.z(), 0.0}, in, params.sensor.range_max, buffers);
  Planner planner(params, start);
  SensorFrame frame;
  frame.depth = buffers.depth.data();
  frame.depth_stride = 160;
  frame.intrinsics = in;
  frame.dynamic_mask = buffers.dynamic_mask.data();
  PlannerInput input;
  input.goal = goal;
  const Eigen::Vector3d jump(jump_x, 0.0, 0.0);
  for (int k = 0; k < 90; ++k) {
    const Eigen::Vector3d estimate = k >= 45 ? Eigen::Vector3d(start + jump) : start;
    frame.time = input.time = k * kDt;
    frame.camera = {estimate.x(), estimate.y(), estimate.z(), 0.0};
    input.position = estimate;
    input.frames = std::span(&frame, 1);
    const PlannerOutput& out = planner.step(input);
    *offset = out.frame_offset;
  }
  std::set<std::pair<int, int>> cells;
  const OccupancyMap& m = planner.occupancy();
  for (int j = 0; j < m.ny(); ++j)
    for (int i = 0; i < m.nx(); ++i)
      if (m.is_occupied(i, j)) cells.insert({i, j});
  return cells;
}

// The cells in which two maps differ.
int differing(const std::set<std::pair<int, int>>& a, const std::set<std::pair<int, int>>& b) {
  int n = 0;
  for (const auto& c : a) n += b.contains(c) ? 0 : 1;
  for (const auto& c : b) n += a.contains(c) ? 0 : 1;
  return n;
}

TEST(Planner, PoseJumpKeepsOneMap) {
  const PlannerParams p = test::deterministic_planner_params();
  Eigen::Vector2d offset;
  const auto reference = occupied_after_jump(p, 0.0, &offset);
  ASSERT_TRUE(offset.isZero());
  const auto corrected = occupied_after_jump(p, 0.3, &offset);
  EXPECT_NEAR(offset.x(), 0.3, 1e-9);
  EXPECT_NEAR(offset.y(), 0.0, 1e-9);
  PlannerParams off = p;
  off.pose_jump.threshold = 0.0;
  const auto doubled = occupied_after_jump(off, 0.3, &offset);
  EXPECT_TRUE(offset.isZero());
  // Without the correction the walls seen after the jump land 3 cells
  // further along +x (and the shifted rays carve the old ones); with it the
  // map is the one without a jump, but for the window - 1 frames integrated
  // before the jump was declared (too few hits to mark a cell, l_hit·2 <
  // logit(p_occupied)).
  EXPECT_GT(differing(doubled, reference), 10) << "the double wall must show without the fix";
  EXPECT_EQ(differing(corrected, reference), 0);
}

TEST(Planner, PoseJumpTrajectoryIsInTheCallersFrame) {
  // After the jump the returned trajectory starts where the caller's
  // (jumped) estimate is, so that a controller on that estimate holds still.
  const PlannerParams p = test::deterministic_planner_params();
  tools::BoxWorld w;
  w.boxes = {{-4, -2.0, 9.5, -1.5}, {-4, 1.5, 6.0, 2.0}};
  const Eigen::Vector3d start(0, 0, 1.2);
  Planner planner(p, start);
  PlannerInput input;
  input.goal = {5, 0, 1.2};
  const DepthIntrinsics in = tools::intrinsics_for_hfov(p.sensor.hfov_deg, 160, 90);
  tools::DepthFrameBuffers buffers;
  w.render({0, 0, 1.2, 0.0}, in, p.sensor.range_max, buffers);
  SensorFrame frame;
  frame.depth = buffers.depth.data();
  frame.depth_stride = 160;
  frame.intrinsics = in;
  frame.dynamic_mask = buffers.dynamic_mask.data();
  const Eigen::Vector3d jump(0.0, 0.25, 0.0);
  for (int k = 0; k < 63; ++k) {
    const Eigen::Vector3d estimate = k >= 60 ? Eigen::Vector3d(start + jump) : start;
    frame.time = input.time = k * kDt;
    frame.camera = {estimate.x(), estimate.y(), estimate.z(), 0.0};
    input.position = estimate;
    input.frames = std::span(&frame, 1);
    const PlannerOutput& out = planner.step(input);
    if (k == 62) {  // detected here (window 3): a forced replan from the measured state
      ASSERT_NE(out.status, PlanStatus::no_replan);
      EXPECT_NEAR(out.frame_offset.y(), 0.25, 1e-9);
      const Eigen::Vector3d p0 = out.trajectory->position(0.0);
      EXPECT_NEAR((p0 - estimate).head<2>().norm(), 0.0, 0.02) << p0.transpose();
    }
  }
}

}  // namespace
}  // namespace spot

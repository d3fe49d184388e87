// The camera that keeps tracks in view (docs/model.md Y9,
// kernels/planner/camera_policy.hpp): which tracks CameraKeep::approach keeps,
// and what that does to θ*: a track closing in on the planned path turns the
// camera to it, one moving away does not, and unseen space still wins when no
// track comes near. The default (off) is today's camera.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "kernels/planner/camera_policy.hpp"
#include "kernels/planner/local_map.hpp"
#include "spot/error.hpp"
#include "spot/planner.hpp"

namespace spot::planner {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kSpeed = 1.0;  // m/s, the UAV's speed along +x
constexpr double kSpan = 0.24;  // s, knot span

double angle_diff(double a, double b) { return std::abs(std::remainder(a - b, 2.0 * kPi)); }

// τ(t) = (kSpeed·t, 0, 0) for t in [0, 2.88] s (a uniform B-spline on
// equally spaced collinear control points moves at spacing / knot span).
UniformBSpline straight_path() {
  std::vector<Eigen::Vector3d> q;
  for (int k = 0; k < 15; ++k) q.emplace_back(kSpeed * kSpan * (k - 1), 0.0, 0.0);
  return UniformBSpline(q, kSpan);
}

RecognizedObstacle pedestrian(double x, double y, double vx, double vy) {
  RecognizedObstacle o;
  o.x = x;
  o.y = y;
  o.vx = vx;
  o.vy = vy;
  o.cov_xx = o.cov_yy = 0.01;
  o.age_s = 0.1;
  return o;
}

CameraKeepParams approach_keep() {
  CameraKeepParams k;
  k.mode = CameraKeep::approach;
  return k;
}

TEST(CameraKeep, ApproachingTrackIsKept) {
  const UniformBSpline path = straight_path();
  // Standing 4 m ahead: 2 m away after the 2 s horizon.
  EXPECT_TRUE(keeps_track(path, 0.0, pedestrian(4.0, 0.5, 0.0, 0.0), approach_keep()));
  // Crossing the path from the side, 2.5 m off now, closing.
  EXPECT_TRUE(keeps_track(path, 0.0, pedestrian(1.0, 2.5, 0.0, -1.0), approach_keep()));
}

TEST(CameraKeep, RecedingOrDistantTrackIsNotKept) {
  const UniformBSpline path = straight_path();
  // Behind and walking away: inside d_k now, but moving away.
  EXPECT_FALSE(keeps_track(path, 0.0, pedestrian(-1.0, 0.5, -1.0, 0.0), approach_keep()));
  // Passed: standing 0.5 m behind the UAV.
  EXPECT_FALSE(keeps_track(path, 0.0, pedestrian(-0.5, 0.5, 0.0, 0.0), approach_keep()));
  // Closing, but never within d_k = 3 m inside the horizon (4.3 m at 2 s).
  EXPECT_FALSE(keeps_track(path, 0.0, pedestrian(4.5, 3.5, 0.0, 0.0), approach_keep()));
  // 8 m ahead: 6 m away after 2 s; kept when the whole path (5.1 m at its
  // end) and d_k = 5.5 m are asked for.
  CameraKeepParams longer = approach_keep();
  EXPECT_FALSE(keeps_track(path, 0.0, pedestrian(8.0, 0.0, 0.0, 0.0), longer));
  longer.horizon = 2.88;  // the path's duration: 5.1 m at its end
  longer.distance = 5.5;
  EXPECT_TRUE(keeps_track(path, 0.0, pedestrian(8.0, 0.0, 0.0, 0.0), longer));
}

TEST(CameraKeep, NearKeepsATrackInsideTheDistanceClosingOrNot) {
  const UniformBSpline path = straight_path();
  CameraKeepParams near = approach_keep();
  near.mode = CameraKeep::near;
  const RecognizedObstacle receding = pedestrian(-1.0, 0.5, -1.0, 0.0);
  EXPECT_TRUE(keeps_track(path, 0.0, receding, near));
  // Receding at 3 m/s, but 1.5 m away now.
  EXPECT_TRUE(keeps_track(path, 0.0, pedestrian(-1.5, 0.0, -2.0, 0.0), near));
  EXPECT_FALSE(keeps_track(path, 0.0, pedestrian(-3.5, 0.0, -1.0, 0.0), near));
  EXPECT_FALSE(keeps_track(path, 0.0, pedestrian(4.5, 3.5, 0.0, 0.0), near));
  CameraKeepParams off = near;
  off.mode = CameraKeep::off;
  EXPECT_FALSE(keeps_track(path, 0.0, receding, off));
  EXPECT_FALSE(keeps_track(path, 0.0, pedestrian(4.0, 0.5, 0.0, 0.0), off));
}

TEST(CameraKeep, TimeAlongTheTrajectoryIsNow) {
  // 1 s into the trajectory the UAV is at x = 1: a pedestrian at x = 0.5 is
  // behind it then (receding), although ahead of the trajectory's start.
  const UniformBSpline path = straight_path();
  const RecognizedObstacle o = pedestrian(0.5, 0.5, 0.0, 0.0);
  EXPECT_TRUE(keeps_track(path, 0.0, o, approach_keep()));
  EXPECT_FALSE(keeps_track(path, 1.0, o, approach_keep()));
}

// One camera policy run from the start of straight_path() at the origin,
// camera looking along +x, with U_p = `hot` on the cell 3 m away at 120°.
struct Scene {
  PlannerParams params;
  Grid occupied, urgency;
  UniformBSpline path = straight_path();
  PlannerInput input;
  static constexpr double kHotAngle = 2.0 * kPi / 3.0;

  Scene() {
    params.yaw_min_urgency = 0.0;  // no Y7 fallback: a far track's U_r is small
    GridGeometry g;
    g.nx = g.ny = 160;
    g.origin_x = g.origin_y = -8.0;
    g.resolution = params.resolution;
    occupied = Grid(g, 0.0f);
    urgency = Grid(g, 0.0f);
  }

  // θ* and U_r of the one track.
  PlannerOutput run(const RecognizedObstacle& o, float hot, double* u_r) {
    const GridGeometry& g = urgency.geometry();
    urgency.fill(0.0f);
    urgency(g.cell_x(3.0 * std::cos(kHotAngle)), g.cell_y(3.0 * std::sin(kHotAngle))) = hot;
    CameraPolicyStage stage(params);
    stage.update_scene(occupied.cview());
    YawInputs in;
    in.input = &input;
    in.trajectory = &path;
    in.status = PlanStatus::replanned;
    in.urgency = urgency.cview();
    PlannerOutput out;
    const RecognizedObstacle obstacles[] = {o};
    stage.run(in, obstacles, out);
    if (u_r != nullptr) *u_r = stage.obstacle_urgency()[0];
    return out;
  }

  // θ* with the hot cell worth the geometric mean of the track's U_r at the
  // two weights, w_r·U_r < U_p·res² < w_k·U_r: a kept track wins, any other
  // loses (so the outcome tells which weight the track had).
  double target(const RecognizedObstacle& o) {
    double u_r = 0.0;
    run(o, 0.0f, &u_r);
    EXPECT_GT(u_r, 0.0);
    const double between = std::sqrt(params.recognized_weight * params.keep.weight) * u_r;
    const double res2 = params.resolution * params.resolution;
    return run(o, static_cast<float>(between / res2), nullptr).camera_yaw_target;
  }
};

TEST(CameraKeep, ApproachingTrackTurnsTheCameraToIt) {
  Scene s;
  const RecognizedObstacle o = pedestrian(4.0, 0.0, 0.0, 0.0);
  const double half_fov = 0.5 * s.params.sector.fov.hfov_deg * kPi / 180.0;
  // Today's camera (off): the unseen cell wins.
  EXPECT_LT(angle_diff(s.target(o), Scene::kHotAngle), half_fov);
  s.params.keep = approach_keep();
  const double t = s.target(o);
  EXPECT_LT(angle_diff(t, 0.0), half_fov) << t;
  EXPECT_GT(angle_diff(t, Scene::kHotAngle), half_fov) << t;
}

TEST(CameraKeep, RecedingTrackDoesNotTurnTheCamera) {
  Scene s;
  s.params.keep = approach_keep();
  const double half_fov = 0.5 * s.params.sector.fov.hfov_deg * kPi / 180.0;
  // 2.5 m away behind on the right (113° from the hot cell), walking away.
  EXPECT_LT(angle_diff(s.target(pedestrian(-1.5, -2.0, -1.0, -1.0)), Scene::kHotAngle), half_fov);
}

TEST(CameraKeep, NearTurnsTheCameraToARecedingTrackOnlyInsideTheDistance) {
  Scene s;
  s.params.keep = approach_keep();
  s.params.keep.mode = CameraKeep::near;
  const double half_fov = 0.5 * s.params.sector.fov.hfov_deg * kPi / 180.0;
  // 2.5 m away behind on the right, walking away: kept, the camera turns to it.
  const double t = s.target(pedestrian(-1.5, -2.0, -1.0, -1.0));
  EXPECT_GT(angle_diff(t, Scene::kHotAngle), half_fov) << t;
  // 3.5 m away and walking away: not kept, the unseen cell wins.
  EXPECT_LT(angle_diff(s.target(pedestrian(-2.1, -2.8, -1.0, -1.0)), Scene::kHotAngle), half_fov);
}

TEST(CameraKeep, UnseenSpaceWinsWhenNoTrackComesNear) {
  Scene s;
  s.params.keep = approach_keep();
  const double half_fov = 0.5 * s.params.sector.fov.hfov_deg * kPi / 180.0;
  // In range (5.7 m) and closing, but 4.3 m away at the end of the horizon.
  EXPECT_LT(angle_diff(s.target(pedestrian(4.5, -3.5, 0.0, 0.0)), Scene::kHotAngle), half_fov);
}

TEST(CameraKeep, OffIsTodaysCamera) {
  // mode off ignores the other keep fields: the same θ* and sector value.
  Scene a, b;
  b.params.keep.weight = 50.0;
  b.params.keep.distance = 100.0;
  const RecognizedObstacle o = pedestrian(4.0, 0.0, 0.0, 0.0);
  const PlannerOutput x = a.run(o, 3.0f, nullptr), y = b.run(o, 3.0f, nullptr);
  EXPECT_EQ(x.camera_yaw_target, y.camera_yaw_target);
  EXPECT_EQ(x.sector_value, y.sector_value);
}

TEST(CameraKeep, BadValuesThrowNamingTheField) {
  const auto expect_throw = [](const char* field, auto set) {
    PlannerParams p;
    p.keep.mode = CameraKeep::approach;
    set(p.keep);
    try {
      p.validate();
      ADD_FAILURE() << field << " accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("PlannerParams.keep.") + field),
                std::string::npos)
          << e.what();
    }
  };
  expect_throw("weight", [](CameraKeepParams& k) { k.weight = -1.0; });
  expect_throw("weight", [](CameraKeepParams& k) { k.weight = std::nan(""); });
  expect_throw("distance", [](CameraKeepParams& k) { k.distance = 0.0; });
  expect_throw("horizon", [](CameraKeepParams& k) { k.horizon = -0.5; });
  expect_throw("horizon", [](CameraKeepParams& k) { k.horizon = 61.0; });
  expect_throw("dt", [](CameraKeepParams& k) { k.dt = 0.0; });
  expect_throw("mode", [](CameraKeepParams& k) { k.mode = static_cast<CameraKeep>(7); });
  PlannerParams ok;
  ok.keep = approach_keep();
  EXPECT_NO_THROW(ok.validate());
  EXPECT_STREQ(to_string(CameraKeep::off), "off");
  EXPECT_STREQ(to_string(CameraKeep::approach), "approach");
  EXPECT_STREQ(to_string(CameraKeep::near), "near");
}

}  // namespace
}  // namespace spot::planner

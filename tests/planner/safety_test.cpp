// The dense safety check as a pure function (kernels/planner/safety.hpp,
// docs/model.md O5): a straight spline against a wall and against predicted
// obstacles, no planner, no flight.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "kernels/planner/safety.hpp"
#include "spot/distance_field.hpp"
#include "spot/grid.hpp"

namespace spot::planner {
namespace {

// 20 m × 20 m at 0.2 m, lower-left corner (−5, −10); occupied where the cell
// centre's x >= wall_x (no wall when wall_x is +inf).
DistanceField field_with_wall(double wall_x) {
  GridGeometry g;
  g.resolution = 0.2;
  g.nx = g.ny = 100;
  g.origin_x = -5.0;
  g.origin_y = -10.0;
  Grid occupied(g, 0.0f);
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      if (g.cell_centre_x(i) >= wall_x) occupied.row(j)[i] = 1.0f;
    }
  }
  DistanceField d(g.nx, g.ny);
  d.compute(occupied.view(), true);
  return d;
}

// Control points 0.8 m apart along +x from x = −4 at ts = 0.5 s: 1.6 m/s,
// 8.5 s long, starting at x = −3.2.
UniformBSpline straight() {
  std::vector<Eigen::Vector3d> q;
  for (int i = 0; i < 20; ++i) q.emplace_back(-4.0 + 0.8 * i, 0.0, 1.0);
  return UniformBSpline(q, 0.5);
}

TEST(SafetyCheck, FreeSpacePasses) {
  const DistanceField d = field_with_wall(std::numeric_limits<double>::infinity());
  const Safety s = check_safety(straight(), 0.0, d, {}, SafetyParams{});
  EXPECT_TRUE(s.ok());
  EXPECT_EQ(s.failure, -1.0);
  EXPECT_GT(s.static_clearance, 0.0);
  EXPECT_EQ(s.dynamic_clearance, std::numeric_limits<double>::infinity());  // no obstacles
}

TEST(SafetyCheck, WallFailsAtTheFirstSampleWithinTheMargin) {
  const DistanceField d = field_with_wall(4.0);
  const UniformBSpline traj = straight();
  const SafetyParams p;
  const Safety s = check_safety(traj, 0.0, d, {}, p);
  ASSERT_FALSE(s.ok());
  EXPECT_LT(s.static_clearance, 0.0);
  // The failure is a sample (a multiple of dt), inside the margin there and
  // clear of it one sample before.
  const double k = s.failure / p.dt;
  EXPECT_NEAR(k, std::round(k), 1e-6);
  const double margin = std::min(p.margin, d.distance(-3.2, 0.0) - p.start_slack);
  const Eigen::Vector3d at = traj.position(s.failure), before = traj.position(s.failure - p.dt);
  EXPECT_LT(d.distance(at.x(), at.y()) - margin, 0.0);
  EXPECT_GE(d.distance(before.x(), before.y()) - margin, 0.0);
  EXPECT_NEAR(at.x(), 4.0, 0.3);  // at the wall (first occupied centre 4.1 m)
}

TEST(SafetyCheck, OnlyTheFractionIsChecked) {
  const DistanceField d = field_with_wall(4.0);
  SafetyParams p;
  p.fraction = 0.25;  // 2.1 s: up to x ≈ 0.2 m, far from the wall
  EXPECT_TRUE(check_safety(straight(), 0.0, d, {}, p).ok());
  // From t = 4 s, the same fraction of what remains (to t ≈ 5.1 s, x ≈ 5 m)
  // reaches the wall.
  EXPECT_FALSE(check_safety(straight(), 4.0, d, {}, p).ok());
}

TEST(SafetyCheck, ObstaclesArePredictedFromTFrom) {
  const DistanceField d = field_with_wall(std::numeric_limits<double>::infinity());
  const SafetyParams p;
  RecognizedObstacle o;
  o.x = 0.0;
  o.y = 5.0;
  o.radius = 0.3;
  // Standing 5 m off the path: clearance 5 − r − uav − margin at its closest.
  std::vector<RecognizedObstacle> obstacles{o};
  Safety s = check_safety(straight(), 0.0, d, obstacles, p);
  EXPECT_TRUE(s.ok());
  EXPECT_NEAR(s.dynamic_clearance, 5.0 - o.radius - p.uav_radius - p.dynamic_margin, 1e-2);
  // Moving with the UAV (vx = 1.6 m/s) and toward its path (vy = −1 m/s)
  // from 5 m beside its start: the gap is 5 − t, so the check fails once it
  // is below r + uav + margin = 0.75 m, i.e. after t = 4.25 s.
  obstacles[0].vx = 1.6;
  obstacles[0].vy = -1.0;
  obstacles[0].x = -3.2;
  s = check_safety(straight(), 0.0, d, obstacles, p);
  EXPECT_FALSE(s.ok());
  EXPECT_LT(s.dynamic_clearance, 0.0);
  EXPECT_GT(s.failure, 4.25);
  EXPECT_LT(s.failure, 4.25 + p.dt + 1e-9);
}

}  // namespace
}  // namespace spot::planner

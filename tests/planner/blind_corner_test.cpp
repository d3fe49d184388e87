// The paper's Fig. 1 effect, measured on the optimizer alone (issues #4,
// #14): around a blind corner, the urgency term J_v (λ_v > 0) on the visible
// region (R4, R5) keeps the trajectory farther from the inner wall than the
// EGO-style solve (λ_v = 0) from the same initial control points, on the
// same distance field, with U_p computed once on the initial trajectory
// (SPEC 3.3), and a pedestrian standing in the hidden leg comes into line of
// sight earlier along the flown path.
//
// Scene: a corridor 3 m wide along +x (y ∈ [−1.5, 1.5]) turning left into a
// second leg x ∈ [6, 9]; the inner corner of the walls is at (6, 1.5). The
// UAV is at the origin flying +x at 1.5 m/s; M_p is the prior everywhere
// except the cells it has seen (cleared by spot::clear_visible from three
// poses along the first leg, returns cast against the walls) and the walls
// (clear_occupied). The initial trajectory is an A*-like guide path that
// hugs the inner corner.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "spot/belief.hpp"
#include "spot/distance_field.hpp"
#include "spot/optimizer.hpp"
#include "spot/region.hpp"
#include "spot/trajectory.hpp"
#include "spot/urgency.hpp"
#include "spot/visibility.hpp"
#include "spot/visible_region.hpp"
#include "tools/common/box_world.hpp"

namespace spot {
namespace {

constexpr double kHeight = 1.2;
constexpr double kCornerX = 6.0, kCornerY = 1.5;  // inner corner of the walls

tools::BoxWorld corner_world(bool solid) {
  tools::BoxWorld w;
  if (solid) {
    w.boxes = {{-6, -6, 16, -1.5},  // outer block, first leg
               {-6, 1.5, 6.0, 16},  // inner block
               {9.0, -6, 16, 16}};  // outer block, second leg
  } else {
    w.boxes = {{-6, -2.0, 9.5, -1.5},  // outer wall, first leg
               {-6, 1.5, 6.0, 2.0},    // inner wall, first leg
               {9.0, -2.0, 9.5, 16},   // outer wall, second leg
               {5.5, 1.5, 6.0, 16}};   // inner wall, second leg
  }
  return w;
}

// λ_v and the lateral setting of the visible region (the ones the held-out
// sweep chose, docs/results/vantage.md).
constexpr double kLambdaV = 2.0;
constexpr bool kLateral = true;

struct CornerScene {
  GridGeometry g;
  Grid occupancy, belief, urgency;
  DistanceField distance{200, 200};
  DiskIntegrator disks;
  VisibleRegion visible;
  tools::BoxWorld world;
  std::vector<Eigen::Vector3d> initial;  // control points
  double knot_span = OptimizerParams{}.knot_span();

  explicit CornerScene(bool solid) {
    g.nx = g.ny = 200;
    g.resolution = 0.1;
    g.origin_x = -4.0;
    g.origin_y = -4.0;
    world = corner_world(solid);
    occupancy = Grid(g, 0.0f);
    world.rasterize_static(occupancy.view());
    distance.compute(occupancy.view(), true);

    // M_p: prior, minus what the camera saw from three poses of the first
    // leg (yaw along +x), minus the walls.
    BeliefParams bp;
    belief = Grid(g, bp.prior);
    const FovParams fov;
    std::vector<float> returns(256);
    for (const double x : {-3.0, -1.5, 0.0}) {
      const CameraPose2D cam{x, 0.0, 0.0};
      const double half = fov.hfov_deg * M_PI / 360.0, w = 2 * half / returns.size();
      for (std::size_t b = 0; b < returns.size(); ++b) {
        const double a = cam.yaw - half + (b + 0.5) * w;
        const double o[3] = {cam.x, cam.y, kHeight}, d[3] = {std::cos(a), std::sin(a), 0.0};
        int dyn = -1;
        returns[b] = static_cast<float>(world.cast(o, d, fov.range_max, &dyn));
      }
      clear_visible(belief.view(), cam, fov, returns);
    }
    clear_occupied(belief.view(), occupancy.view(), bp);

    // Initial control points from a guide path that cuts the corner as A*
    // does (~0.6 m from the inner corner), then U_p on that trajectory.
    const std::vector<std::array<double, 2>> guide = {{0, 0}, {6.4, 1.0}, {6.7, 6.0}};
    initial.resize(34);
    fit_control_points(guide, {0, 0, kHeight}, {1.5, 0, 0}, {0, 0, 0}, knot_span, initial);
    urgency = Grid(g, 0.0f);
    PotentialUrgency workspace;
    potential_urgency(belief.view(), UniformBSpline(initial, knot_span), UrgencyParams{},
                      urgency.view(), workspace);
    disks.set_field(urgency.view(), DiskParams{});
    visible.set_field(urgency.view(), occupancy.view(), VisibleRegionParams{});
  }

  // Optimizes the initial points with λ_v = lambda_v; returns the optimized
  // control points.
  std::vector<Eigen::Vector3d> solve(double lambda_v, ObservationRegion region,
                                     OptimizerReport* report) const {
    OptimizerParams params;
    params.lambda_v = lambda_v;
    params.observation_region = region;
    params.urgency_lateral = kLateral;
    params.time_budget_s = 10.0;  // never binding: the result must not depend on the clock
    TrajectoryOptimizer opt(params);
    OptimizationContext ctx;
    ctx.knot_span = knot_span;
    ctx.distance = &distance;
    ctx.urgency = &disks;
    VisibleLattice lattice;
    lattice.reset(visible, params.visible_lattice);
    ctx.visible = &lattice;
    std::vector<Eigen::Vector3d> q = initial;
    *report = opt.optimize(q, ctx);
    return q;
  }
};

// Smallest distance of the trajectory (sampled every 5 ms) to the inner
// corner point and to the walls (the distance field).
struct Clearance {
  double corner = 1e9, walls = 1e9;
};
Clearance clearance(const std::vector<Eigen::Vector3d>& q, double ts, const DistanceField& d) {
  const UniformBSpline s(q, ts);
  Clearance c;
  for (double t = 0; t <= s.duration(); t += 0.005) {
    const Eigen::Vector3d p = s.position(t);
    c.corner = std::min(c.corner, std::hypot(p.x() - kCornerX, p.y() - kCornerY));
    c.walls = std::min(c.walls, d.distance(p.x(), p.y()));
  }
  return c;
}

// The first time along the trajectory (sampled every 5 ms) at which the
// point `target` is within `range` and in line of sight (no wall between):
// when a pedestrian standing there could first be detected with the camera
// turned toward it (the opportunity bound of the flown path); +inf if never.
double first_sight(const std::vector<Eigen::Vector3d>& q, double ts, const tools::BoxWorld& world,
                   const std::array<double, 2>& target, double range) {
  const UniformBSpline s(q, ts);
  for (double t = 0; t <= s.duration(); t += 0.005) {
    const Eigen::Vector3d p = s.position(t);
    const double dx = target[0] - p.x(), dy = target[1] - p.y(), d = std::hypot(dx, dy);
    if (d > range) continue;
    const double o[3] = {p.x(), p.y(), kHeight}, dir[3] = {dx / d, dy / d, 0.0};
    int dyn = -1;
    if (world.cast(o, dir, d, &dyn) >= d) return t;
  }
  return std::numeric_limits<double>::infinity();
}

// The paper's disk region (R1–R3) does not show the effect, which is why
// the visible region exists (issue #14; docs/model.md "Observation region").
// Measured with the default OptimizerParams / DiskParams, 100 L-BFGS
// iterations, both solves at the iteration limit, the initial trajectory
// 0.436 m from the corner:
//   thin walls   (prior M_p behind the walls, as in the planner):
//                λ_v = 0.25 → 0.192 m from the inner corner, λ_v = 0 → 0.223 m
//   solid blocks (M_p = 0 outside the corridor):
//                λ_v = 0.25 → 0.229 m,                      λ_v = 0 → 0.223 m
// J_v = −Σ_i U^disk(Q_i) over disks of r_s = 6 m that ignore occlusion, so
// its gradient (R2) pulls each control point toward U_p mass ~r_s away:
// with thin walls half of U_p sits in the never-seen space behind the inner
// wall, and at the turn the pull points toward the corner. The visible
// region counts only U_p in line of sight, so its gradient points to where
// more of the hidden leg comes into view: away from the inner corner.

class BlindCorner : public ::testing::TestWithParam<bool> {};
TEST_P(BlindCorner, VisibleRegionKeepsClearanceAndSeesTheHiddenLegEarlier) {
  const CornerScene scene(GetParam());
  OptimizerReport with_report, without_report;
  const auto with_jv = scene.solve(kLambdaV, ObservationRegion::visible, &with_report);
  const auto without_jv = scene.solve(0.0, ObservationRegion::visible, &without_report);
  const Clearance with_c = clearance(with_jv, scene.knot_span, scene.distance);
  const Clearance without_c = clearance(without_jv, scene.knot_span, scene.distance);
  // The margin: J_v must move the closest approach by more than 5 cm, well
  // above what the solver's stopping point alone changes.
  EXPECT_GT(with_c.corner, without_c.corner + 0.05)
      << "λ_v = " << kLambdaV << ": " << with_c.corner << " m from the corner, " << with_c.walls
      << " m from the walls (" << to_string(with_report.status) << ", J_v "
      << with_report.final.urgency << "); λ_v = 0: " << without_c.corner << " m, "
      << without_c.walls << " m (" << to_string(without_report.status) << ")";
  // Not bought with the walls: the trajectory stays as clear of them.
  EXPECT_GT(with_c.walls, 0.0);
  // A pedestrian standing in the hidden leg, 2.5 m past the corner, in the
  // middle of the leg: in sight earlier along the flown path.
  const std::array<double, 2> pedestrian{7.5, kCornerY + 2.5};
  const double range = VisibleRegionParams{}.range;
  const double t_with = first_sight(with_jv, scene.knot_span, scene.world, pedestrian, range);
  const double t_without = first_sight(without_jv, scene.knot_span, scene.world, pedestrian, range);
  EXPECT_LT(t_with, t_without - 0.05)
      << "first sight at t = " << t_with << " s with J_v, " << t_without << " s without";
  // The measured values, for docs/results/vantage.md (`ctest -R BlindCorner
  // -V`, or the XML report's properties).
  RecordProperty("corner_m_with_jv", testing::PrintToString(with_c.corner));
  RecordProperty("corner_m_without_jv", testing::PrintToString(without_c.corner));
  RecordProperty("first_sight_s_with_jv", testing::PrintToString(t_with));
  RecordProperty("first_sight_s_without_jv", testing::PrintToString(t_without));
  std::printf(
      "blind corner (%s): %.3f m from the corner with J_v, %.3f m without; first sight "
      "%.2f s with, %.2f s without\n",
      GetParam() ? "solid blocks" : "thin walls", with_c.corner, without_c.corner, t_with,
      t_without);
}
INSTANTIATE_TEST_SUITE_P(Walls, BlindCorner, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return std::string(info.param ? "solid_blocks" : "thin_walls");
                         });

}  // namespace
}  // namespace spot

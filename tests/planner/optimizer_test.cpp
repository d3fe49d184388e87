// Tests for the sensing-augmented B-spline optimizer (docs/model.md O1–O7):
// every cost term's gradient and the total against central finite
// differences (random and near-degenerate points), convergence on canned
// scenes to collision-free feasible trajectories, the initial fit, bad input.
#include "spot/optimizer.hpp"
#include "spot/visible_region.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "spot/distance_field.hpp"
#include "spot/error.hpp"
#include "spot/region.hpp"
#include "spot/trajectory.hpp"

namespace spot {
namespace {

GridGeometry window(int n = 200, double res = 0.1, double ox = -10.0, double oy = -10.0) {
  GridGeometry g;
  g.nx = g.ny = n;
  g.resolution = res;
  g.origin_x = ox;
  g.origin_y = oy;
  return g;
}

// Occupancy with axis-aligned boxes {x0, y0, x1, y1} set to 1.
Grid boxes(const GridGeometry& g, const std::vector<std::array<double, 4>>& list) {
  Grid occ(g, 0.0f);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      for (const auto& b : list) {
        const double x = g.cell_centre_x(i), y = g.cell_centre_y(j);
        if (x >= b[0] && x <= b[2] && y >= b[1] && y <= b[3]) occ(i, j) = 1.0f;
      }
  return occ;
}

// A smooth urgency field: a Gaussian blob.
Grid blob(const GridGeometry& g, double cx, double cy, double sigma, double peak) {
  Grid u(g, 0.0f);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const double dx = g.cell_centre_x(i) - cx, dy = g.cell_centre_y(j) - cy;
      u(i, j) = static_cast<float>(peak * std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma)));
    }
  return u;
}

std::vector<Eigen::Vector3d> line_points(int n, Eigen::Vector3d a, Eigen::Vector3d b, unsigned seed,
                                         double jitter) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, jitter);
  std::vector<Eigen::Vector3d> q(n);
  for (int i = 0; i < n; ++i) {
    q[i] = a + (b - a) * (static_cast<double>(i) / (n - 1));
    q[i] += Eigen::Vector3d(noise(rng), noise(rng), 0.2 * noise(rng));
  }
  return q;
}

// Central finite differences of J over every coordinate of the free points.
void expect_gradient_matches(const TrajectoryOptimizer& opt, std::vector<Eigen::Vector3d> q,
                             const OptimizationContext& ctx, double rel_tol, double abs_tol) {
  const int n = static_cast<int>(q.size());
  std::vector<Eigen::Vector3d> grad(n);
  opt.evaluate(q, ctx, grad);
  const double h = 1e-6;
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      const double saved = q[i][k];
      q[i][k] = saved + h;
      const double fp = opt.evaluate(q, ctx, {});
      q[i][k] = saved - h;
      const double fm = opt.evaluate(q, ctx, {});
      q[i][k] = saved;
      const double fd = (i < 3 || i >= n - 3) ? 0.0 : (fp - fm) / (2 * h);
      EXPECT_NEAR(grad[i][k], fd, abs_tol + rel_tol * std::abs(fd))
          << "point " << i << " axis " << k;
    }
  }
}

struct Scene {
  GridGeometry g = window();
  Grid occupancy = boxes(g, {{1.0, 0.6, 3.0, 2.0}, {-2.0, -3.0, -1.0, -0.7}});
  DistanceField distance{200, 200};
  Grid urgency = blob(g, 2.0, -2.0, 2.0, 0.05);
  DiskIntegrator disks;
  std::vector<RecognizedObstacle> obstacles;
  OptimizationContext ctx;
  Scene() {
    distance.compute(occupancy.view(), true);
    DiskParams dp;
    dp.radius = 3.0;
    disks.set_field(urgency.view(), dp);
    RecognizedObstacle a;
    a.x = 0.5;
    a.y = -0.4;
    a.vx = 0.3;
    a.radius = 0.3;
    RecognizedObstacle b = a;
    b.x = 4.0;
    b.y = 0.2;
    b.vx = -0.5;
    b.vy = 0.2;
    obstacles = {a, b};
    ctx.knot_span = 0.24;
    ctx.distance = &distance;
    ctx.urgency = &disks;
    ctx.obstacles = obstacles;
  }
};

TEST(Optimizer, GradientOfSmoothnessFeasibilityCollisionMatchesFiniteDifferences) {
  Scene scene;
  OptimizerParams params;
  params.lambda_v = 0.0;  // the disk term has its own test below
  params.v_max = 1.0;     // make feasibility active
  params.a_max = 1.0;
  params.j_max = 2.0;
  const TrajectoryOptimizer opt(params);
  for (unsigned seed = 1; seed <= 4; ++seed) {
    auto q = line_points(20, {-3, 0, 1.2}, {6, 1, 1.2}, seed, 0.3);
    expect_gradient_matches(opt, q, scene.ctx, 1e-4, 1e-5);
  }
}

TEST(Optimizer, GradientNearDegeneratePoints) {
  Scene scene;
  OptimizerParams params;
  params.lambda_v = 0.0;
  const TrajectoryOptimizer opt(params);
  // All control points equal (zero velocity), next to an obstacle.
  std::vector<Eigen::Vector3d> hover(12, Eigen::Vector3d(0.7, 0.3, 1.2));
  expect_gradient_matches(opt, hover, scene.ctx, 1e-4, 1e-5);
  // A free control point exactly on a dynamic obstacle's predicted centre
  // (distance 0: the direction is undefined, the gradient must stay finite).
  auto q = line_points(12, {-1, -0.4, 1.2}, {3, -0.4, 1.2}, 3, 0.0);
  q[4] = Eigen::Vector3d(0.5 + 0.3 * 3 * 0.24, -0.4, 1.2);  // t = (4 − 1)·ts
  std::vector<Eigen::Vector3d> grad(12);
  const double f = opt.evaluate(q, scene.ctx, grad);
  EXPECT_TRUE(std::isfinite(f));
  for (const auto& gi : grad) EXPECT_TRUE(gi.allFinite());
}

TEST(Optimizer, UrgencyGradientMatchesFiniteDifferencesOnASmoothField) {
  Scene scene;
  OptimizerParams params;
  params.lambda_c = params.lambda_s = params.lambda_d = 0.0;
  params.lambda_v = 1.0;
  const TrajectoryOptimizer opt(params);
  // The disk value (R1) integrates the cell-wise constant field and the
  // contour gradient (R2) the bilinear one: they agree to discretisation
  // error, ~1e-3 relative on this field (see tests/urgency/region_test).
  auto q = line_points(14, {-2, -3, 1.2}, {5, 0, 1.2}, 7, 0.2);
  expect_gradient_matches(opt, q, scene.ctx, 2e-2, 2e-4);
}

// On the lattice surrogate (R3) the gradient is the exact derivative of the
// value, so the whole J (every term on) matches central differences to
// rounding, unlike the exact (R1)/(R2) pair above; and the solve lands near
// the one on the exact sums.
TEST(Optimizer, LatticeUrgencyGradientIsExactAndSolvesAlike) {
  Scene scene;
  DiskLattice lattice;
  lattice.reset(scene.disks, 0.2);
  OptimizationContext ctx = scene.ctx;
  ctx.urgency_lattice = &lattice;
  OptimizerParams params;
  params.lambda_v = 1.0;
  const TrajectoryOptimizer opt(params);
  for (unsigned seed = 1; seed <= 3; ++seed) {
    auto q = line_points(14, {-2, -3, 1.2}, {5, 0, 1.2}, seed, 0.2);
    expect_gradient_matches(opt, q, ctx, 1e-4, 1e-5);
  }
  params.lambda_v = 0.25;
  params.time_budget_s = 10.0;
  TrajectoryOptimizer on_lattice(params), exact(params);
  auto q_lattice = line_points(14, {-2, -3, 1.2}, {5, 0, 1.2}, 0, 0.0);
  auto q_exact = q_lattice;
  const OptimizerReport a = on_lattice.optimize(q_lattice, ctx);
  const OptimizerReport b = exact.optimize(q_exact, scene.ctx);
  EXPECT_GT(lattice.nodes_computed(), 0);
  EXPECT_NEAR(a.final.total, b.final.total, 1e-3 * std::abs(b.final.total));  // measured 1e-5
  double worst = 0.0;
  for (std::size_t i = 0; i < q_exact.size(); ++i)
    worst = std::max(worst, (q_lattice[i] - q_exact[i]).norm());
  EXPECT_LT(worst, 0.005);  // m (measured 3e-5)
}

// J_v on the visible region (R5): the whole J matches central differences
// (the B-spline lattice's gradient is exact), the term is on (J_v < 0), and
// with urgency_lateral and fixed anchors J_v's gradient has no component
// along the anchors' polygon, and still matches central differences.
TEST(Optimizer, VisibleRegionGradientIsExactPlainAndLateral) {
  Scene scene;
  VisibleRegion region;
  region.set_field(scene.urgency.view(), scene.occupancy.view(),
                   VisibleRegionParams{3.0, 32, 0.2, 0.0});
  VisibleLattice lattice;
  lattice.reset(region, 0.5);
  OptimizationContext ctx = scene.ctx;
  ctx.visible = &lattice;
  OptimizerParams params;
  params.lambda_v = 1.0;
  params.observation_region = ObservationRegion::visible;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    auto q = line_points(14, {-2, -3, 1.2}, {5, 0, 1.2}, seed, 0.2);
    const TrajectoryOptimizer plain(params);
    CostTerms terms;
    plain.evaluate(q, ctx, {}, &terms);
    EXPECT_LT(terms.urgency, 0.0);
    expect_gradient_matches(plain, q, ctx, 1e-4, 1e-5);

    OptimizerParams lateral_params = params;
    lateral_params.urgency_lateral = true;
    lateral_params.lambda_c = lateral_params.lambda_s = lateral_params.lambda_d = 0.0;
    const TrajectoryOptimizer lateral(lateral_params);
    const auto anchors = line_points(14, {-2, -3, 1.2}, {5, 0, 1.2}, seed + 10, 0.2);
    OptimizationContext anchored = ctx;
    anchored.urgency_anchor = anchors;
    expect_gradient_matches(lateral, q, anchored, 1e-4, 1e-5);
    std::vector<Eigen::Vector3d> grad(q.size());
    lateral.evaluate(q, anchored, grad);
    double norm = 0.0;
    for (int i = 3; i + 3 < static_cast<int>(q.size()); ++i) {
      const Eigen::Vector3d t = anchors[i + 1] - anchors[i - 1];
      const double along = (grad[i].x() * t.x() + grad[i].y() * t.y()) / std::hypot(t.x(), t.y());
      EXPECT_NEAR(along, 0.0, 1e-12) << "point " << i;
      EXPECT_EQ(grad[i].z(), 0.0);
      norm += grad[i].norm();
    }
    EXPECT_GT(norm, 0.0);  // the sideways pull is there
  }
}

TEST(Optimizer, StartControlPointsReproduceTheStartState) {
  const Eigen::Vector3d p(1, 2, 1.2), v(0.5, -1.0, 0.1), a(0.3, 0.2, -0.4);
  std::vector<Eigen::Vector3d> q(8, Eigen::Vector3d::Zero());
  start_control_points(p, v, a, 0.24, q.data());
  for (int i = 3; i < 8; ++i) q[i] = q[2] + Eigen::Vector3d(i, 0, 0);
  const UniformBSpline s(q, 0.24);
  EXPECT_LT((s.position(0) - p).norm(), 1e-12);
  EXPECT_LT((s.velocity(0) - v).norm(), 1e-12);
  EXPECT_LT((s.acceleration(0) - a).norm(), 1e-12);
}

TEST(Optimizer, FitFollowsTheGuidePath) {
  const std::vector<std::array<double, 2>> path = {{0, 0}, {4, 0}, {4, 4}};
  std::vector<Eigen::Vector3d> q(20);
  fit_control_points(path, {0, 0, 1.2}, {0, 0, 0}, {0, 0, 0}, 0.24, q);
  const UniformBSpline s(q, 0.24);
  EXPECT_LT((s.position(s.duration()) - Eigen::Vector3d(4, 4, 1.2)).norm(), 1e-9);
  // Every spline point stays near the L-shaped polyline.
  for (double t = 0; t <= s.duration(); t += 0.05) {
    const Eigen::Vector3d x = s.position(t);
    const double d = std::min(std::abs(x.y()) + std::max(0.0, x.x() - 4.0),
                              std::abs(x.x() - 4.0) + std::max(0.0, -x.y()));
    EXPECT_LT(d, 0.35) << "t=" << t;
    EXPECT_NEAR(x.z(), 1.2, 1e-12);
  }
  EXPECT_THROW(
      fit_control_points(path, {0, 0, 1.2}, {0, 0, 0}, {0, 0, 0}, 0.24, std::span(q.data(), 5)),
      InvalidArgument);
}

// Dense check over a spline: min distance to the static map, max |v|, |a|.
struct Check {
  double min_distance = 1e9, max_speed = 0, max_acc = 0;
};
Check check(const UniformBSpline& s, const DistanceField& d) {
  Check c;
  for (double t = 0; t <= s.duration(); t += 0.01) {
    const Eigen::Vector3d p = s.position(t);
    c.min_distance = std::min(c.min_distance, d.distance(p.x(), p.y()));
    c.max_speed = std::max(c.max_speed, s.velocity(t).head<2>().lpNorm<Eigen::Infinity>());
    c.max_acc = std::max(c.max_acc, s.acceleration(t).head<2>().lpNorm<Eigen::Infinity>());
  }
  return c;
}

TEST(Optimizer, ConvergesInAStraightCorridor) {
  const GridGeometry g = window(200, 0.1, -2.0, -10.0);
  // Corridor 3 m wide along +x; the distance field is of the map inflated by
  // nothing here, so "collision-free" means d > 0 with the safe distance.
  const Grid occ = boxes(g, {{-2, -2.0, 18, -1.5}, {-2, 1.5, 18, 2.0}});
  DistanceField dist(200, 200);
  dist.compute(occ.view(), true);
  // Initial points wander towards a wall.
  auto q = line_points(20, {0, 0, 1.2}, {7, 0, 1.2}, 1, 0.0);
  for (int i = 3; i < 17; ++i) q[i].y() = 1.2 * std::sin(i * 0.5);
  start_control_points({0, 0, 1.2}, {1, 0, 0}, {0, 0, 0}, 0.24, q.data());
  OptimizationContext ctx;
  ctx.distance = &dist;
  OptimizerParams params;
  params.time_budget_s = 1.0;  // the test checks the result, not the speed
  TrajectoryOptimizer opt(params);
  const OptimizerReport r = opt.optimize(q, ctx);
  EXPECT_LT(r.final.total, r.initial.total);
  const Check c = check(UniformBSpline(q, 0.24), dist);
  EXPECT_GT(c.min_distance, 0.3) << to_string(r.status);
  EXPECT_LT(c.max_speed, 1.05 * params.v_max);
  EXPECT_LT(c.max_acc, 1.05 * params.a_max);
}

TEST(Optimizer, ConvergesAroundACorner) {
  const GridGeometry g = window(200, 0.1, -2.0, -2.0);
  // L-shaped corridor: along +x at y ∈ [−1.5, 1.5], turning left at x ∈ [6, 9].
  const Grid occ = boxes(g, {{-2, -2, 9.5, -1.5},    // outer wall, first leg
                             {-2, 1.5, 6.0, 2.0},    // inner wall, first leg
                             {9.0, -2, 9.5, 18},     // outer wall, second leg
                             {5.5, 1.5, 6.0, 18}});  // inner wall, second leg
  DistanceField dist(200, 200);
  dist.compute(occ.view(), true);
  const std::vector<std::array<double, 2>> guide = {{0, 0}, {7.5, 0}, {7.5, 6}};
  // One knot span per ctrl_pt_dist of path (13.5 m / 0.4 m), as the planner
  // allocates time: 1.67 m/s on average.
  std::vector<Eigen::Vector3d> q(37);
  fit_control_points(guide, {0, 0, 1.2}, {1.5, 0, 0}, {0, 0, 0}, 0.24, q);
  OptimizationContext ctx;
  ctx.distance = &dist;
  OptimizerParams params;
  params.time_budget_s = 1.0;
  TrajectoryOptimizer opt(params);
  OptimizerReport r = opt.optimize(q, ctx);
  // Time reallocation as the planner does it (O5): stretch ts, keep the start
  // state, solve again.
  for (int round = 0; round < 3 && feasibility_ratio(q, ctx.knot_span, params) > 1.05; ++round) {
    ctx.knot_span *= feasibility_ratio(q, ctx.knot_span, params);
    start_control_points({0, 0, 1.2}, {1.5, 0, 0}, {0, 0, 0}, ctx.knot_span, q.data());
    r = opt.optimize(q, ctx);
  }
  EXPECT_LE(feasibility_ratio(q, ctx.knot_span, params), 1.05);
  const Check c = check(UniformBSpline(q, ctx.knot_span), dist);
  EXPECT_GT(c.min_distance, 0.3) << to_string(r.status);
  EXPECT_LT(c.max_speed, 1.05 * params.v_max);
  EXPECT_LT(c.max_acc, 1.05 * params.a_max);
  EXPECT_LT((q.back() - Eigen::Vector3d(7.5, 6, 1.2)).norm(), 1e-12);  // goal kept fixed
}

TEST(Optimizer, BadInputsThrowNamingTheField) {
  OptimizerParams params;
  params.v_max = -1;
  try {
    TrajectoryOptimizer opt(params);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("OptimizerParams.v_max"), std::string::npos);
  }
  TrajectoryOptimizer opt;
  std::vector<Eigen::Vector3d> q(10, Eigen::Vector3d::Zero());
  q[4].x() = NAN;
  OptimizationContext ctx;
  EXPECT_THROW(opt.optimize(q, ctx), InvalidArgument);
}

}  // namespace
}  // namespace spot

// The replan's solves (kernels/planner/solve_pool.hpp, docs/model.md O5):
// the rebound. J_c reads the distance field at the control points only, so
// the spline between them cuts a tight corner; a solve whose result fails
// the check on the static map is optimized again with a heavier λ_c.
//
// Scene (the inflated map itself, so signed distance 0 is its surface): a
// corridor 0.8 m wide along +x (y ∈ [−0.4, 0.4]) turning left into a second
// leg x ∈ [1.2, 2] that is 0.8 m wide too; the inner corner is at (1.2, 0.4).
// The guide path follows the corridors' centre lines, so the fitted seed
// cuts the inner corner. The same scene without the turn (straight on)
// passes the check at once.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include <Eigen/Core>

#include "kernels/planner/seeds.hpp"
#include "kernels/planner/solve_pool.hpp"
#include "spot/distance_field.hpp"
#include "spot/error.hpp"
#include "spot/optimizer.hpp"
#include "spot/planner.hpp"
#include "tests/common/planner_params.hpp"

namespace spot::planner {
namespace {

struct TightCorner {
  GridGeometry g;
  Grid inflated;  // 1: inside the inflated map
  DistanceField distance{160, 160};

  explicit TightCorner(bool turn) {
    g.nx = g.ny = 160;
    g.resolution = 0.05;
    g.origin_x = -2.0;
    g.origin_y = -3.0;
    std::vector<std::array<double, 4>> boxes;  // x0, y0, x1, y1
    if (turn) {
      boxes = {{-6, -6, 2.0, -0.4},  // outer wall, first leg
               {-6, 0.4, 1.2, 16},   // inner block
               {2.0, -6, 16, 16}};   // outer wall, second leg
    } else {
      boxes = {{-6, -6, 16, -0.4}, {-6, 0.4, 16, 16}};
    }
    inflated = Grid(g, 0.0f);
    for (int j = 0; j < g.ny; ++j) {
      for (int i = 0; i < g.nx; ++i) {
        const double x = g.origin_x + (i + 0.5) * g.resolution;
        const double y = g.origin_y + (j + 0.5) * g.resolution;
        for (const auto& b : boxes) {
          if (x >= b[0] && x < b[2] && y >= b[1] && y < b[3]) inflated(i, j) = 1.0f;
        }
      }
    }
    distance.compute(inflated.view(), true);
  }
};

struct Outcome {
  Safety safety;
  int rebounds = 0;
  std::vector<Eigen::Vector3d> q;
  double knot_span = 0.0;  // s, after the time reallocation
};

struct SlotRun {
  Outcome outcome;
  int rounds = 0;  // time reallocations
  OptimizerReport report;
};

// One solve with `params` from the guide seed along `path`, starting at
// (0, 0) at `speed` m/s along +x.
SlotRun solve_with(const PlannerParams& params, const TightCorner& scene,
                   std::span<const PathPoint> path, double speed) {
  const Eigen::Vector3d p(0.0, 0.0, 1.2), v(speed, 0.0, 0.0), a = Eigen::Vector3d::Zero();
  const std::vector<Eigen::Vector3d> hover(kMaxControlPoints, p);
  SolvePool pool(params, hover);
  std::vector<PathPoint> local;
  const double length = local_path(path, {0.0, 0.0}, params.horizon_m, local);
  const int n = control_point_count(length, params.optimizer.ctrl_pt_dist);
  const double ts = params.optimizer.knot_span();
  fit_control_points(local, p, v, a, ts, std::span(pool.slot(0).q.data(), n));
  SolveProblem problem{n, {}, p, v, a, ts, &scene.distance, {Clock::now(), params.replan_budget}};
  problem.context.distance = &scene.distance;
  pool.run(1, problem);
  const SolveSlot& slot = pool.slot(0);
  return {{slot.safety, slot.rebounds, {slot.q.begin(), slot.q.begin() + n}, slot.knot_span},
          slot.rounds,
          slot.report};
}

// One solve from the guide seed along `path`, starting at (0, 0) at 1 m/s
// along +x, with `rounds` rebound rounds.
Outcome solve(const TightCorner& scene, std::span<const PathPoint> path, int rounds) {
  PlannerParams params = test::deterministic_planner_params();  // no wall-time limits
  params.max_rebound_rounds = rounds;
  return solve_with(params, scene, path, 1.0).outcome;
}

const std::array<PathPoint, 3> kTurn{{{0.0, 0.0}, {1.6, 0.0}, {1.6, 4.0}}};
const std::array<PathPoint, 2> kStraight{{{0.0, 0.0}, {6.0, 0.0}}};

TEST(SolvePool, ReboundClearsATightCornerTheFirstSolveCuts) {
  const TightCorner scene(true);
  const Outcome off = solve(scene, kTurn, 0);
  // Without the rebound the solve cuts the inner corner: the check fails on
  // the static map.
  ASSERT_FALSE(off.safety.ok());
  EXPECT_LT(off.safety.static_clearance, 0.0);
  EXPECT_EQ(off.rebounds, 0);

  const Outcome on = solve(scene, kTurn, 1);
  EXPECT_EQ(on.rebounds, 1);
  EXPECT_TRUE(on.safety.ok()) << "static clearance " << on.safety.static_clearance
                              << " m, failure at " << on.safety.failure << " s";
  // The heavier λ_c stretches the control polygon; the rebound's own time
  // reallocation keeps it within the limits' tolerance.
  const PlannerParams params;
  EXPECT_LE(feasibility_ratio(on.q, on.knot_span, params.optimizer), params.feasibility_tolerance);
}

TEST(SolvePool, NoReboundWhenTheFirstSolvePasses) {
  const TightCorner scene(false);
  const Outcome off = solve(scene, kStraight, 0);
  const Outcome on = solve(scene, kStraight, 1);
  ASSERT_TRUE(off.safety.ok());
  EXPECT_EQ(on.rebounds, 0);
  ASSERT_EQ(on.q.size(), off.q.size());
  for (std::size_t i = 0; i < on.q.size(); ++i) EXPECT_EQ(on.q[i], off.q[i]) << "point " << i;
}

// reallocation_max_iterations caps the L-BFGS iterations of each time
// reallocation round (the report kept is the last round's). A start at
// 3 m/s, beyond v_max = 2 m/s, makes the control polygon exceed the limit,
// so the solve is re-timed.
TEST(SolvePool, ReallocationRoundsAreCappedWhenAsked) {
  const TightCorner scene(false);
  PlannerParams params = test::deterministic_planner_params();
  const SlotRun full = solve_with(params, scene, kStraight, 3.0);
  ASSERT_GT(full.rounds, 0);
  const int cap = 2;
  ASSERT_GT(full.report.iterations, cap);  // else the cap below could not show
  params.reallocation_max_iterations = cap;
  const SlotRun capped = solve_with(params, scene, kStraight, 3.0);
  ASSERT_GT(capped.rounds, 0);
  EXPECT_LE(capped.report.iterations, cap);
  // 0 is the optimizer's own limit: the same solve bit for bit.
  params.reallocation_max_iterations = 0;
  const SlotRun zero = solve_with(params, scene, kStraight, 3.0);
  ASSERT_EQ(zero.outcome.q.size(), full.outcome.q.size());
  for (std::size_t i = 0; i < zero.outcome.q.size(); ++i)
    EXPECT_EQ(zero.outcome.q[i], full.outcome.q[i]);
  params.reallocation_max_iterations = -1;
  EXPECT_THROW(params.validate(), InvalidArgument);
}

}  // namespace
}  // namespace spot::planner

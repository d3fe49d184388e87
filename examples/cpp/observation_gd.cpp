// SPOT's kernels inside someone else's planner (docs/integration.md).
//
// An EGO-Planner-style loop that owns its occupancy map and its optimizer —
// here a hand-written gradient descent with backtracking in place of
// LBFGS-Lite — and calls only the public API (include/spot/) for:
//   1. the belief update of the never-seen layer M_p (predict, clear what the
//      camera sees, zero the occupied cells),
//   2. the observation urgency U_p on the initial trajectory,
//   3. the camera yaw that looks where urgency is highest (sector yaw),
//   4. J_v and its gradient at the control points (disk sums + contour
//      gradient), added to the planner's own smoothness cost.
// It links the shared library (spot::spot_shared), whose only exports are the
// spot:: API: no internals of our planner are reachable from here.
//
// Exit status 0 when the descent raised the observation term, moved the
// control points, kept everything finite, and the yaw points into the
// unseen space around the corner. Run: build/release/examples/cpp/spot_example_observation_gd
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include <Eigen/Core>

#include <spot/belief.hpp>
#include <spot/camera_yaw.hpp>
#include <spot/grid.hpp>
#include <spot/region.hpp>
#include <spot/trajectory.hpp>
#include <spot/urgency.hpp>
#include <spot/version.hpp>
#include <spot/visibility.hpp>

namespace {

// ---- The user's own planner state: map, control points, costs. ----------

// The user's occupancy map (any representation; SPOT wants a float grid view
// of it, 1 = occupied). Here: a 20 m window at 0.1 m with a wall that hides
// the space beyond x = 2 m on the left of a corridor (a blind corner).
struct UserMap {
  spot::GridGeometry geometry{
      .origin_x = -10, .origin_y = -10, .resolution = 0.1, .nx = 200, .ny = 200};
  spot::Grid occupancy{geometry, 0.0f};
  UserMap() {
    for (int j = 0; j < geometry.ny; ++j)
      for (int i = 0; i < geometry.nx; ++i) {
        const double x = geometry.cell_centre_x(i), y = geometry.cell_centre_y(j);
        if (x > 2.0 && x < 3.0 && y > 1.0) occupancy(i, j) = 1.0f;  // the wall around the corner
        if (y < -1.5) occupancy(i, j) = 1.0f;                       // the corridor's other side
      }
  }
};

// What the optimizer's cost callback needs: SPOT's disk integrator over U_p,
// and the user's own weights. The first three and the last three control
// points are fixed (start state, local goal), as in EGO-Planner.
struct CostContext {
  const spot::DiskIntegrator* urgency = nullptr;
  std::vector<Eigen::Vector3d> points;  // all control points; the free ones are overwritten
  double lambda_v = 1.0;                // weight of J_v (set from its start value below)
  double lambda_s = 1.0;                // weight of the user's smoothness cost
  // scratch, owned here so that a cost evaluation does not allocate
  std::vector<std::array<double, 2>> centres;
  std::vector<double> values;
  std::vector<std::array<double, 2>> gradients;
  double last_jv = 0.0;
};

constexpr int kFixed = 3;

// J(x) and its gradient, x = the free control points' xy stacked. The same
// shape as an LBFGS-Lite cost callback: double f(void*, const VectorXd&, VectorXd&).
double cost_function(void* instance, const Eigen::VectorXd& x, Eigen::VectorXd& g) {
  auto& c = *static_cast<CostContext*>(instance);
  const int n = static_cast<int>(c.points.size());
  const int free = n - 2 * kFixed;
  for (int k = 0; k < free; ++k) c.points[kFixed + k].head<2>() = x.segment<2>(2 * k);
  g.setZero(x.size());

  // J_v = −Σ_i U^disk(Q_i) (docs/model.md O1, R1), ∂J_v/∂Q_i = −(R2): one call for all points.
  for (int k = 0; k < free; ++k)
    c.centres[k] = {c.points[kFixed + k].x(), c.points[kFixed + k].y()};
  c.urgency->evaluate(c.centres, c.values, c.gradients);
  double jv = 0.0;
  for (int k = 0; k < free; ++k) {
    jv -= c.values[k];
    g[2 * k] -= c.lambda_v * c.gradients[k][0];
    g[2 * k + 1] -= c.lambda_v * c.gradients[k][1];
  }
  c.last_jv = jv;

  // The user's own smoothness cost: Σ ‖Q_{i−1} − 2Q_i + Q_{i+1}‖² over the polygon.
  double js = 0.0;
  for (int i = 1; i + 1 < n; ++i) {
    const Eigen::Vector2d a = (c.points[i - 1] - 2.0 * c.points[i] + c.points[i + 1]).head<2>();
    js += a.squaredNorm();
    for (int d : {-1, 0, 1}) {
      const int q = i + d - kFixed;  // free index of Q_{i+d}
      if (q >= 0 && q < free) g.segment<2>(2 * q) += c.lambda_s * (d == 0 ? -4.0 : 2.0) * a;
    }
  }
  return c.lambda_v * jv + c.lambda_s * js;
}

// The user's optimizer: gradient descent with Armijo backtracking.
int gradient_descent(CostContext& c, Eigen::VectorXd& x, int iterations) {
  Eigen::VectorXd g(x.size()), g_trial(x.size());
  double f = cost_function(&c, x, g);
  double step = 0.1;
  int taken = 0;
  for (int it = 0; it < iterations && g.norm() > 1e-9; ++it) {
    for (;;) {
      const Eigen::VectorXd trial = x - step * g;
      const double f_trial = cost_function(&c, trial, g_trial);
      if (f_trial <= f - 1e-4 * step * g.squaredNorm()) {
        x = trial, f = f_trial, g = g_trial, step *= 2.0, ++taken;
        break;
      }
      step *= 0.5;
      if (step < 1e-12) return taken;
    }
  }
  cost_function(&c, x, g);  // leave c.points and c.last_jv at x
  return taken;
}

bool finite(const std::vector<Eigen::Vector3d>& points) {
  for (const auto& p : points)
    if (!p.allFinite()) return false;
  return true;
}

}  // namespace

int main() {
  std::printf("spot %s\n", spot::version());
  UserMap map;
  const spot::GridGeometry& g = map.geometry;

  // ---- Buffers SPOT's calls need; the caller owns them, allocated once. ---
  spot::BeliefParams belief_params;               // paper Table I
  spot::Grid potential(g, belief_params.prior);   // M_p
  spot::Grid urgency(g);                          // U_p
  spot::GaussianDiffusion diffusion(g.nx, g.ny);  // scratch of the belief predict
  spot::PotentialUrgency urgency_workspace;       // scratch of U_p
  spot::DiskIntegrator disk;                      // J_v's prefix sums over U_p
  spot::OcclusionScene scene;                     // Embree scene of the user's map
  spot::SectorYawResult yaw;                      // sector yaw result + scratch

  // UAV at (−6, 0) flying +x along the corridor, camera looking ahead.
  const spot::CameraPose2D camera{.x = -6.0, .y = 0.0, .yaw = 0.0};
  const spot::FovParams fov;  // 87°, 0.2–6 m

  // 1. Belief update for one frame: predict, clear what the camera sees (its
  //    per-azimuth returns; nothing hit within range here), zero occupied cells.
  const std::vector<float> returns(64, INFINITY);
  spot::predict_potential_belief(potential.view(), belief_params, belief_params.dt, diffusion);
  spot::clear_visible(potential.view(), camera, fov, returns);
  spot::clear_occupied(potential.view(), map.occupancy.cview(), belief_params);

  // The user's initial trajectory (its own path search): straight along the
  // corridor, 0.5 m between control points, 0.5 s knot span (1 m/s).
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 14; ++i) points.emplace_back(-6.5 + 0.5 * i, 0.0, 1.0);
  const spot::UniformBSpline initial(points, 0.5);

  // 2. U_p on the initial trajectory, once per replan.
  spot::potential_urgency(potential.cview(), initial, spot::UrgencyParams{}, urgency.view(),
                          urgency_workspace);

  // 3. Camera yaw: the 87° window of highest occlusion-aware sector urgency.
  scene.update(map.occupancy.cview(), 0.5f);
  spot::sector_yaw(scene, urgency.cview(), {}, camera, spot::SectorYawParams{}, yaw);
  std::printf("sector yaw: %.1f deg (sector urgency %.4g)\n",
              yaw.best_yaw * 180.0 / std::numbers::pi, yaw.best_value);

  // 4. J_v inside the user's optimizer: set the field once per replan, then
  //    every cost evaluation asks for the disk sums and contour gradients.
  disk.set_field(urgency.cview(), spot::DiskParams{});  // r_s = 6 m
  CostContext context;
  context.urgency = &disk;
  context.points = points;
  const int free = static_cast<int>(points.size()) - 2 * kFixed;
  context.centres.resize(free);
  context.values.resize(free);
  context.gradients.resize(free);
  Eigen::VectorXd x(2 * free), grad(2 * free);
  for (int k = 0; k < free; ++k) x.segment<2>(2 * k) = points[kFixed + k].head<2>();
  cost_function(&context, x, grad);
  const double jv_start = context.last_jv;
  context.lambda_v = 1.0 / std::max(std::fabs(jv_start), 1e-12);  // J_v of order 1
  context.lambda_s = 0.02;  // the smoothness weight, per m² of second difference
  const Eigen::VectorXd x_start = x;

  const int steps = gradient_descent(context, x, 100);
  const double jv_end = context.last_jv;
  const double moved = (x - x_start).cwiseAbs().maxCoeff();
  double mean_dy = 0.0;
  for (int k = 0; k < free; ++k) mean_dy += (x[2 * k + 1] - x_start[2 * k + 1]) / free;
  std::printf(
      "gradient descent: %d steps, observation term Σ U^disk %.6g -> %.6g, "
      "control points moved up to %.3f m (mean dy %+.3f m)\n",
      steps, -jv_start, -jv_end, moved, mean_dy);

  int failures = 0;
  auto check = [&failures](bool ok, const char* what) {
    if (!ok) std::fprintf(stderr, "FAILED: %s\n", what), ++failures;
  };
  check(std::isfinite(jv_start) && std::isfinite(jv_end) && finite(context.points),
        "results are finite");
  check(-jv_start > 0.0, "there is urgency near the trajectory");
  check(-jv_end > -jv_start * 1.001, "the descent raised the observation term");
  check(moved > 0.01, "the control points moved");
  check(std::isfinite(yaw.best_yaw) && yaw.best_value > 0.0, "the yaw sees some urgency");
  // Unseen space: behind the camera (it only cleared its 87° cone ahead) and
  // around the corner beyond the wall; the best window is not straight ahead.
  check(std::fabs(yaw.best_yaw) > fov.hfov_deg / 2 * std::numbers::pi / 180.0,
        "the camera turns away from the seen cone");
  if (failures == 0) std::printf("ok\n");
  return failures == 0 ? 0 : 1;
}

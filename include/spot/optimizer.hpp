// spot/optimizer.hpp — the sensing-augmented B-spline trajectory optimizer
// (docs/model.md §9, O1–O7; paper "Sensing-augmented Trajectory Planning").
//
//   J = λ_v·J_v + λ_c·J_c + λ_s·J_s + λ_d·J_d
//
// over the free control points of a uniform cubic B-spline (the first three
// are fixed by the start state, the last three by the local goal), with
// analytic gradients and L-BFGS (LBFGSpp, strong-Wolfe line search), an
// iteration cap and a wall-time budget.
#pragma once

#include <array>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spot/belief.hpp"
#include "spot/export.hpp"

namespace spot SPOT_API {

class DistanceField;
class DiskIntegrator;
class DiskLattice;
class VisibleLattice;

// The region of J_v (O1) around each control point.
enum class ObservationRegion {
  disk,     // the paper's R_circ (R1–R3): all U within r_s, walls or not
  visible,  // the U within r_s in line of sight through the known occupancy (R4, R5)
};
const char* to_string(ObservationRegion region);

// validate() throws spot::InvalidArgument naming the field.
struct OptimizerParams {
  double lambda_v = 0.25;      // weight of the urgency term J_v (O1); 0 = EGO-style
  double lambda_c = 0.5;       // weight of the collision term J_c (O2)
  double lambda_s = 1.0;       // weight of the smoothness term J_s (O3)
  double lambda_d = 0.03;      // weight of the feasibility term J_d (O4)
  double safe_distance = 0.5;  // m: d_safe of h(·) (O2), clearance beyond the inflated map
  double uav_radius = 0.25;    // m: added to a dynamic obstacle's radius (O2)
  // m/s: a predicted dynamic obstacle's reach grows by this per second of
  // extrapolation — its age (time since last detected) plus the prediction
  // time — in J_c (O2) and in the planner's safety check (O5): a walker
  // may turn, stop or reverse, and the constant-velocity prediction knows it
  // less the longer it extrapolates. 0 = a constant reach. Finite in [0, 10].
  double obstacle_growth = 0.0;
  double v_max = 2.0;                                     // m/s (O4)
  double a_max = 3.0;                                     // m/s² (O4)
  double j_max = 6.0;                                     // m/s³ (O4)
  double weight_v = 1.0, weight_a = 1.0, weight_j = 1.0;  // ω_v, ω_a, ω_j of (O4)
  double ctrl_pt_dist = 0.4;     // m: spacing of the initial control points; ts = 1.2·dist/v_max
  int max_iterations = 100;      // L-BFGS iterations per solve
  int memory = 8;                // L-BFGS memory m, in [3, 32]
  double time_budget_s = 0.004;  // wall time per solve; the best point so far is returned
  double gradient_tolerance = 1e-4;  // stop when ‖∇J‖ <= tol·max(1, ‖x‖)
  // (R3) spacing of the DiskLattice the planner evaluates J_v on (m; finite,
  // 0 or in [resolution/4, r_s]); 0 = exact disk sums (R1, R2) at every
  // evaluation, ~10× slower per solve.
  double urgency_lattice = 0.2;
  // J_v's region (docs/model.md O1, "Observation region"). visible needs a
  // VisibleLattice in the context (the Planner builds it on the known
  // occupancy); disk is the paper's reading.
  ObservationRegion observation_region = ObservationRegion::disk;
  // (R5) node spacing of the VisibleLattice (m; finite in [resolution, r_s]).
  double visible_lattice = 0.5;
  // (O1, lateral) J_v sees only each free point's sideways displacement from
  // its anchor (the solve's initial point): U(a_i + n_i n_iᵀ(Q_i − a_i)),
  // n_i the xy normal of the anchors' polygon at a_i. So J_v chooses where
  // the UAV looks from, not how fast it flies there (docs/model.md O1).
  bool urgency_lateral = false;
  void validate() const;
  // Knot span the planner uses: 1.2·ctrl_pt_dist / v_max.
  double knot_span() const { return 1.2 * ctrl_pt_dist / v_max; }
};

// The value of each cost term at one point (unweighted).
struct CostTerms {
  double urgency = 0.0;      // J_v = −Σ_i U^disk(Q_i) (or −Σ_i V^lat(Q_i), R5)
  double collision = 0.0;    // J_c, static + dynamic
  double smoothness = 0.0;   // J_s = Σ‖Δ²Q‖² + Σ‖Δ³Q‖²
  double feasibility = 0.0;  // J_d
  double total = 0.0;        // the weighted sum J
};

// What a solve sees besides the control points.
struct OptimizationContext {
  double knot_span = 0.24;                       // ts, s
  const DistanceField* distance = nullptr;       // static map; null: no static J_c
  const DiskIntegrator* urgency = nullptr;       // U_p disk sums; null or λ_v = 0: no J_v
  const DiskLattice* urgency_lattice = nullptr;  // if bound: J_v on this lattice of `urgency`'s
                                                 // sums (R3) instead of (R1)/(R2) directly
  // observation_region = visible: J_v = −Σ_i V^lat(Q_i) on this lattice
  // (R5); null or unbound: no J_v. Ignored for the disk region.
  const VisibleLattice* visible = nullptr;
  // urgency_lateral: the anchors a_i (one per control point). Empty:
  // optimize() anchors at its initial points; evaluate() at the points it is
  // given (then ∂J_v/∂Q_i is the lateral part of the plain gradient).
  std::span<const Eigen::Vector3d> urgency_anchor;
  std::span<const RecognizedObstacle> obstacles;  // predicted as p + v·t (t from now)
  double time_offset = 0.0;  // s: time of the spline's t = 0 relative to the obstacles' "now"
  // s: caps OptimizerParams::time_budget_s for this solve (a caller's
  // remaining budget); <= 0 stops after the first evaluation. Not NaN.
  double time_budget_s = std::numeric_limits<double>::infinity();
};

enum class OptimizerStatus {
  converged,           // gradient tolerance reached
  iteration_limit,     // max_iterations reached
  time_budget,         // wall-time budget ran out (best point so far kept)
  line_search_failed,  // the line search could not progress (best point so far kept)
  too_few_points,      // fewer than 7 control points: nothing to optimize
  non_finite_step,     // the line search stepped to a point evaluate() rejects (a
                       // non-finite control point: InvalidArgument); best point so far kept
};
const char* to_string(OptimizerStatus status);

struct OptimizerReport {
  OptimizerStatus status = OptimizerStatus::converged;
  int iterations = 0;
  int evaluations = 0;
  double solve_time_s = 0.0;
  CostTerms initial, final;
};

// First three control points from a start state (O6):
//   Q1 = p − a·ts²/6,  Q0 = Q1 − v·ts + a·ts²/2,  Q2 = Q1 + v·ts + a·ts²/2,
// so that the spline starts at p with velocity v and acceleration a.
void start_control_points(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                          const Eigen::Vector3d& a, double knot_span, Eigen::Vector3d out[3]);

// (O7) Initial control points from a guide path (EGO-Planner's
// parameterisation, by least squares): `path` (xy polyline from the start to
// the local goal, >= 2 points) is resampled at N−2 points equally spaced in
// arc length, one per knot; the first three control points come from the
// start state (start_control_points), the last three equal the goal (rest),
// and the free ones minimise Σ_k ‖p(k·ts) − sample_k‖². The height is held
// at start_p.z(). out.size() = N >= 7. Throws spot::InvalidArgument for bad
// input. Allocation-free for N <= 64.
void fit_control_points(std::span<const std::array<double, 2>> path, const Eigen::Vector3d& start_p,
                        const Eigen::Vector3d& start_v, const Eigen::Vector3d& start_a,
                        double knot_span, std::span<Eigen::Vector3d> out);

// (O5) How far the control polygon exceeds the limits: max over the
// differences of max(|V|/v_max, sqrt(|A|/a_max), cbrt(|J|/j_max)) per axis.
// By the convex hull property of B-splines the curve's derivatives are
// within those of its control polygon, so a ratio <= 1 means feasible;
// scaling ts by the ratio makes it so (time reallocation).
double feasibility_ratio(std::span<const Eigen::Vector3d> control_points, double knot_span,
                         const OptimizerParams& params);

class TrajectoryOptimizer {
 public:
  // Reserves for splines of up to max_control_points (no allocation in
  // steady state for such splines).
  explicit TrajectoryOptimizer(const OptimizerParams& params = {}, int max_control_points = 64);
  ~TrajectoryOptimizer();
  TrajectoryOptimizer(TrajectoryOptimizer&&) noexcept;
  TrajectoryOptimizer& operator=(TrajectoryOptimizer&&) noexcept;

  void set_params(const OptimizerParams& params);
  const OptimizerParams& params() const { return params_; }

  // J at `control_points` (all N of them) and, if `gradient` is non-empty
  // (N entries), ∂J/∂Q_i for the free points 3..N−4 (0 for the fixed ones).
  double evaluate(std::span<const Eigen::Vector3d> control_points,
                  const OptimizationContext& context, std::span<Eigen::Vector3d> gradient,
                  CostTerms* terms = nullptr) const;

  // Minimises J over the free control points, in place. Throws
  // spot::InvalidArgument for non-finite control points or a bad context.
  OptimizerReport optimize(std::span<Eigen::Vector3d> control_points,
                           const OptimizationContext& context);

 private:
  struct Impl;  // the L-BFGS solver, its parameters (LBFGSpp keeps a reference to them) and x
  std::unique_ptr<Impl> impl_;
  OptimizerParams params_;
  // Work buffers (sized at construction).
  mutable std::vector<Eigen::Vector3d> gradient_, trial_;
  mutable std::vector<std::array<double, 2>> centres_, disk_gradients_;
  mutable std::vector<double> disk_values_;
  mutable std::vector<double> flat_;  // evaluate(): coordinates, difference coefficients, gradient
  std::vector<Eigen::Vector3d> anchor_;  // optimize(): the initial points (urgency_lateral)
  std::vector<double> best_;
};

}  // namespace SPOT_API

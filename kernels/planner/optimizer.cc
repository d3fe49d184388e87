// The sensing-augmented B-spline optimizer (include/spot/optimizer.hpp,
// docs/model.md O1–O7): cost terms with analytic gradients and the L-BFGS
// driver (LBFGSpp with its strong-Wolfe line search of Nocedal & Wright,
// "Numerical Optimization", 2nd ed., Algorithms 3.5–3.6; Debian's LBFGSpp
// offers More–Thuente only for the bound-constrained L-BFGS-B).
#include "spot/optimizer.hpp"

#include <LBFGS.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Cholesky>

#include "spot/distance_field.hpp"
#include "spot/error.hpp"
#include "spot/region.hpp"
#include "spot/visible_region.hpp"

namespace spot {

namespace {

constexpr int kFixed = 3;  // control points fixed at each end (O6)

// (O2) h(c): 0 for c <= 0, c³ up to d, then the quadratic that continues it
// with matching value and slope: 3d·c² − 3d²·c + d³.
inline double penalty(double c, double d, double* slope) {
  if (c <= 0.0) {
    *slope = 0.0;
    return 0.0;
  }
  if (c <= d) {
    *slope = 3.0 * c * c;
    return c * c * c;
  }
  *slope = 6.0 * d * c - 3.0 * d * d;
  return 3.0 * d * c * c - 3.0 * d * d * c + d * d * d;
}

struct BudgetExceeded {};

}  // namespace

const char* to_string(OptimizerStatus status) {
  switch (status) {
    case OptimizerStatus::converged:
      return "converged";
    case OptimizerStatus::iteration_limit:
      return "iteration_limit";
    case OptimizerStatus::time_budget:
      return "time_budget";
    case OptimizerStatus::line_search_failed:
      return "line_search_failed";
    case OptimizerStatus::too_few_points:
      return "too_few_points";
    case OptimizerStatus::non_finite_step:
      return "non_finite_step";
  }
  return "unknown";
}

void OptimizerParams::validate() const {
  const char* o = "OptimizerParams";
  detail::require_range(o, "lambda_v", lambda_v, 0.0, 1e6);
  detail::require_range(o, "lambda_c", lambda_c, 0.0, 1e6);
  detail::require_range(o, "lambda_s", lambda_s, 0.0, 1e6);
  detail::require_range(o, "lambda_d", lambda_d, 0.0, 1e6);
  detail::require_positive(o, "safe_distance", safe_distance);
  detail::require_non_negative(o, "uav_radius", uav_radius);
  detail::require_range(o, "obstacle_growth", obstacle_growth, 0.0, 10.0);
  detail::require_positive(o, "v_max", v_max);
  detail::require_positive(o, "a_max", a_max);
  detail::require_positive(o, "j_max", j_max);
  detail::require_non_negative(o, "weight_v", weight_v);
  detail::require_non_negative(o, "weight_a", weight_a);
  detail::require_non_negative(o, "weight_j", weight_j);
  detail::require_positive(o, "ctrl_pt_dist", ctrl_pt_dist);
  detail::require_range(o, "max_iterations", max_iterations, 1, 100000);
  detail::require_range(o, "memory", memory, 3, 32);
  detail::require_positive(o, "time_budget_s", time_budget_s);
  detail::require_positive(o, "gradient_tolerance", gradient_tolerance);
  detail::require_non_negative(o, "urgency_lattice", urgency_lattice);
  if (observation_region != ObservationRegion::disk &&
      observation_region != ObservationRegion::visible) {
    throw InvalidArgument("OptimizerParams.observation_region: must be disk or visible");
  }
  detail::require_positive(o, "visible_lattice", visible_lattice);
}

const char* to_string(ObservationRegion region) {
  switch (region) {
    case ObservationRegion::disk:
      return "disk";
    case ObservationRegion::visible:
      return "visible";
  }
  return "unknown";
}

void start_control_points(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                          const Eigen::Vector3d& a, double ts, Eigen::Vector3d out[3]) {
  out[1] = p - a * (ts * ts / 6.0);
  out[0] = out[1] - v * ts + a * (ts * ts / 2.0);
  out[2] = out[1] + v * ts + a * (ts * ts / 2.0);
}

namespace {

constexpr int kMaxFitPoints = 64;  // fit_control_points' largest n
// Knot intervals at each end over which the arc length per interval eases
// (to rest at the goal, from the start speed's share of the cruise speed).
constexpr int kEase = 4;
// The start speed's share of the cruise speed is at least this.
constexpr double kMinStartShare = 0.25;

void check_fit_inputs(std::span<const std::array<double, 2>> path, const Eigen::Vector3d& p,
                      const Eigen::Vector3d& v, const Eigen::Vector3d& a, double ts, int n) {
  if (n < 2 * kFixed + 1 || n > kMaxFitPoints) {
    throw InvalidArgument("fit_control_points.out: need 7 to 64 control points (got " +
                          std::to_string(n) + ")");
  }
  if (path.size() < 2) throw InvalidArgument("fit_control_points.path: need at least 2 points");
  for (std::size_t k = 0; k < path.size(); ++k) {
    if (!std::isfinite(path[k][0]) || !std::isfinite(path[k][1])) {
      throw InvalidArgument("fit_control_points.path[" + std::to_string(k) + "]: must be finite");
    }
  }
  if (!p.allFinite() || !v.allFinite() || !a.allFinite()) {
    throw InvalidArgument(
        "fit_control_points.start: position, velocity and acceleration must be finite");
  }
  detail::require_positive("fit_control_points", "knot_span", ts);
}

// Samples s_k, k = 0..knots−1, along the path at the eased arc lengths.
// Arc length per knot interval: constant, except over the last kEase
// intervals, where it falls linearly towards 0 so that the spline can come
// to rest at the goal (the last three control points) without overshoot,
// and over the first kEase, where it rises from the start speed's share of
// the cruise speed (so that a start from rest does not demand a jump).
void arc_samples(std::span<const std::array<double, 2>> path, const Eigen::Vector3d& v, double ts,
                 int knots, double* sx, double* sy) {
  double length = 0.0;
  for (std::size_t k = 1; k < path.size(); ++k) {
    length += std::hypot(path[k][0] - path[k - 1][0], path[k][1] - path[k - 1][1]);
  }
  std::size_t seg = 1;
  double walked = 0.0;
  const int intervals = knots - 1;
  const double cruise = length / std::max(1, intervals - kEase) / ts;  // m/s, about
  const double start_share =
      cruise > 0.0 ? std::clamp(v.head<2>().norm() / cruise, kMinStartShare, 1.0) : 1.0;
  double cumulative[kMaxFitPoints];
  cumulative[0] = 0.0;
  for (int k = 1; k <= intervals; ++k) {
    const int from_end = intervals - k;  // 0 for the last interval
    double weight = from_end >= kEase ? 1.0 : (from_end + 0.5) / kEase;
    if (k <= kEase)
      weight = std::min(weight, start_share + (1.0 - start_share) * (k - 0.5) / kEase);
    cumulative[k] = cumulative[k - 1] + weight;
  }
  for (int k = 0; k < knots; ++k) {
    const double target = length * cumulative[k] / cumulative[intervals];
    while (seg + 1 < path.size()) {
      const double l = std::hypot(path[seg][0] - path[seg - 1][0], path[seg][1] - path[seg - 1][1]);
      if (walked + l >= target) break;
      walked += l;
      ++seg;
    }
    const double l = std::hypot(path[seg][0] - path[seg - 1][0], path[seg][1] - path[seg - 1][1]);
    const double f = l > 0.0 ? std::clamp((target - walked) / l, 0.0, 1.0) : 1.0;
    sx[k] = path[seg - 1][0] + f * (path[seg][0] - path[seg - 1][0]);
    sy[k] = path[seg - 1][1] + f * (path[seg][1] - path[seg - 1][1]);
  }
}

// Normal equations of Σ_k ‖(Q_k + 4Q_{k+1} + Q_{k+2})/6 − s_k‖², k = 1..n−4,
// in the free points Q_3..Q_{n−4} (fixed stencil entries go to the right);
// the fixed points of `out` are set, the free ones are written at height z.
void fit_free_points(const double* sx, const double* sy, double z, std::span<Eigen::Vector3d> out) {
  const int n = static_cast<int>(out.size());
  const int m = n - 2 * kFixed;
  using Mat =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxFitPoints, kMaxFitPoints>;
  using Rhs = Eigen::Matrix<double, Eigen::Dynamic, 2, 0, kMaxFitPoints, 2>;
  Mat normal = Mat::Zero(m, m);
  Rhs rhs = Rhs::Zero(m, 2);
  const double stencil[3] = {1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0};
  for (int k = 1; k <= n - 4; ++k) {
    double bx = sx[k], by = sy[k];
    for (int s = 0; s < 3; ++s) {
      const int i = k + s;
      if (i < kFixed || i >= n - kFixed) {
        bx -= stencil[s] * out[i].x();
        by -= stencil[s] * out[i].y();
      }
    }
    for (int s = 0; s < 3; ++s) {
      const int i = k + s - kFixed;
      if (i < 0 || i >= m) continue;
      rhs(i, 0) += stencil[s] * bx;
      rhs(i, 1) += stencil[s] * by;
      for (int u = 0; u < 3; ++u) {
        const int jj = k + u - kFixed;
        if (jj >= 0 && jj < m) normal(i, jj) += stencil[s] * stencil[u];
      }
    }
  }
  const Eigen::LDLT<Mat> ldlt(normal);
  const Rhs solution = ldlt.solve(rhs);
  for (int i = 0; i < m; ++i) out[kFixed + i] = Eigen::Vector3d(solution(i, 0), solution(i, 1), z);
}

}  // namespace

void fit_control_points(std::span<const std::array<double, 2>> path, const Eigen::Vector3d& p,
                        const Eigen::Vector3d& v, const Eigen::Vector3d& a, double ts,
                        std::span<Eigen::Vector3d> out) {
  const int n = static_cast<int>(out.size());
  check_fit_inputs(path, p, v, a, ts, n);
  const int knots = n - 2;  // knot k at t = k·ts, k = 0..n−3
  double sx[kMaxFitPoints], sy[kMaxFitPoints];
  arc_samples(path, v, ts, knots, sx, sy);
  start_control_points(p, v, a, ts, out.data());
  const Eigen::Vector3d goal(sx[knots - 1], sy[knots - 1], p.z());
  for (int i = n - kFixed; i < n; ++i) out[i] = goal;
  fit_free_points(sx, sy, p.z(), out);
}

double feasibility_ratio(std::span<const Eigen::Vector3d> q, double ts, const OptimizerParams& p) {
  const int n = static_cast<int>(q.size());
  double ratio = 0.0;
  for (int i = 0; i + 1 < n; ++i) {
    const double v = ((q[i + 1] - q[i]) / ts).lpNorm<Eigen::Infinity>();
    ratio = std::max(ratio, v / p.v_max);
  }
  for (int i = 0; i + 2 < n; ++i) {
    const double a = ((q[i] - 2.0 * q[i + 1] + q[i + 2]) / (ts * ts)).lpNorm<Eigen::Infinity>();
    ratio = std::max(ratio, std::sqrt(a / p.a_max));
  }
  for (int i = 0; i + 3 < n; ++i) {
    const double j = ((q[i + 3] - 3.0 * q[i + 2] + 3.0 * q[i + 1] - q[i]) / (ts * ts * ts))
                         .lpNorm<Eigen::Infinity>();
    ratio = std::max(ratio, std::cbrt(j / p.j_max));
  }
  return ratio;
}

namespace {

// LBFGSpp's LBFGSSolver<double, LineSearchNocedalWright>::minimize
// (LBFGSpp 0.2, LBFGS.h; Copyright (C) 2016-2021 Yixuan Qiu, MIT license),
// copied with its structure and arithmetic unchanged but for one point: the
// correction pair s = x − x_p, y = g − g_p is evaluated into vectors s_, y_
// owned here before BFGSMat::add_correction copies it, where LBFGSpp passes
// the expressions and Eigen makes a temporary vector of each (two heap
// allocations per iteration: issue #17 item 4). Element-wise differences:
// the same values bit for bit.
class LbfgsSolver {
 public:
  using Vector = Eigen::VectorXd;
  explicit LbfgsSolver(const LBFGSpp::LBFGSParam<double>& param) : param_(param) {
    param_.check_param();
  }

  // Sizes the work vectors of every problem size n = step, 2·step, ..., max_n
  // now. Eigen reallocates a vector whose size changes, so each size keeps a
  // set of its own: minimize() then allocates nothing for those sizes, in
  // whatever order they come (issue #17 item 4).
  void reserve(int step, int max_n) {
    work_.resize(static_cast<std::size_t>(max_n) + 1);
    for (int n = step; n <= max_n; n += step) reset(work_[static_cast<std::size_t>(n)], n);
  }

  // Minimises f from x (in: the initial guess, out: the last point); fx: out,
  // f(x). Returns the iterations used. Throws what the line search throws.
  template <typename Foo>
  int minimize(Foo& f, Vector& x, double& fx) {
    const int n = static_cast<int>(x.size());
    if (static_cast<std::size_t>(n) >= work_.size()) work_.resize(static_cast<std::size_t>(n) + 1);
    Work& w = work_[static_cast<std::size_t>(n)];
    reset(w, n);
    const int fpast = param_.past;
    fx = f(x, w.grad);
    double gnorm = w.grad.norm();
    if (fpast > 0) w.fx[0] = fx;
    if (gnorm <= param_.epsilon || gnorm <= param_.epsilon_rel * x.norm()) return 1;
    w.drt.noalias() = -w.grad;
    double step = 1.0 / w.drt.norm();
    int k = 1;
    for (;;) {
      w.xp.noalias() = x;
      w.gradp.noalias() = w.grad;
      LBFGSpp::LineSearchNocedalWright<double>::LineSearch(f, fx, x, w.grad, step, w.drt, w.xp,
                                                           param_);
      gnorm = w.grad.norm();
      if (gnorm <= param_.epsilon || gnorm <= param_.epsilon_rel * x.norm()) return k;
      if (fpast > 0) {
        const double fxd = w.fx[k % fpast];
        if (k >= fpast && std::abs(fxd - fx) <=
                              param_.delta * std::max(std::max(std::abs(fx), std::abs(fxd)), 1.0)) {
          return k;
        }
        w.fx[k % fpast] = fx;
      }
      if (param_.max_iterations != 0 && k >= param_.max_iterations) return k;
      w.s.noalias() = x - w.xp;
      w.y.noalias() = w.grad - w.gradp;
      w.bfgs.add_correction(w.s, w.y);
      w.bfgs.apply_Hv(w.grad, -1.0, w.drt);
      step = 1.0;
      k++;
    }
  }

 private:
  // The solver's state and vectors for one problem size.
  struct Work {
    LBFGSpp::BFGSMat<double> bfgs;
    Vector fx, xp, grad, gradp, drt, s, y;
  };

  // Sizes that do not change are kept (Eigen's resize is then a no-op).
  void reset(Work& w, int n) const {
    w.bfgs.reset(n, param_.m);
    w.xp.resize(n);
    w.grad.resize(n);
    w.gradp.resize(n);
    w.drt.resize(n);
    w.s.resize(n);
    w.y.resize(n);
    if (param_.past > 0) w.fx.resize(param_.past);
  }

  const LBFGSpp::LBFGSParam<double>& param_;
  std::vector<Work> work_;  // indexed by the problem size n
};

}  // namespace

struct TrajectoryOptimizer::Impl {
  LBFGSpp::LBFGSParam<double> lbfgs_params;
  LbfgsSolver solver{lbfgs_params};
  // The free coordinates x of each problem size (3 per free point), indexed
  // by the number of free points: made once, so that a change of N does not
  // reallocate.
  std::vector<Eigen::VectorXd> x_by_free_points;
};

TrajectoryOptimizer::TrajectoryOptimizer(const OptimizerParams& params, int max_control_points)
    : impl_(std::make_unique<Impl>()) {
  set_params(params);
  const std::size_t n = static_cast<std::size_t>(std::max(max_control_points, 8));
  const int max_free = static_cast<int>(n) - 2 * kFixed;
  impl_->solver.reserve(3, 3 * max_free);
  impl_->x_by_free_points.resize(static_cast<std::size_t>(max_free) + 1);
  for (int k = 1; k <= max_free; ++k)
    impl_->x_by_free_points[static_cast<std::size_t>(k)].resize(3 * k);
  gradient_.resize(n);
  trial_.resize(n);
  centres_.resize(n);
  disk_gradients_.resize(n);
  disk_values_.resize(n);
  best_.resize(3 * n);
  flat_.resize(5 * (3 * n + 9));
  anchor_.resize(n);
}

TrajectoryOptimizer::~TrajectoryOptimizer() = default;
TrajectoryOptimizer::TrajectoryOptimizer(TrajectoryOptimizer&&) noexcept = default;
TrajectoryOptimizer& TrajectoryOptimizer::operator=(TrajectoryOptimizer&&) noexcept = default;

void TrajectoryOptimizer::set_params(const OptimizerParams& params) {
  params.validate();
  params_ = params;
  auto& lp = impl_->lbfgs_params;
  lp.m = params.memory;
  lp.epsilon = params.gradient_tolerance;
  lp.epsilon_rel = params.gradient_tolerance;
  lp.max_iterations = params.max_iterations;
  lp.max_linesearch = 40;
  lp.past = 3;  // also stop when J fell by < 1e-4 (relative) over 3 iterations
  lp.delta = 1e-4;
  lp.linesearch = LBFGSpp::LBFGS_LINESEARCH_BACKTRACKING_STRONG_WOLFE;
}

namespace {

// (O3) smoothness: Σ‖Δ²Q_i‖² + Σ‖Δ³Q_i‖², the control points' second and
// third differences, i.e. acceleration·ts² and jerk·ts³ (EGO-Planner's
// convention, the one the paper's weights were tuned with).
// (O4) feasibility on the physical V_i = ΔQ/ts, A_i = Δ²Q/ts², J_i = Δ³Q/ts³.
// The two terms share the differences (and their coefficient arrays), so
// one function computes both values and their weighted gradient into g.
//
// On the flat coordinates x[3i + k] = Q_i[k] the differences are plain
// stencils (Δ¹x[m] = x[m+3] − x[m], ...), so every loop below is
// elementwise and vectorises; the gradient is gathered from the padded
// per-difference coefficients (c1, c2, c3: ∂J/∂Δ¹, ∂J/∂Δ², ∂J/∂Δ³) instead
// of scattered point by point. `flat` holds 5·(3n + 9) doubles.
inline void difference_terms(std::span<const Eigen::Vector3d> q, double ts,
                             const OptimizerParams& p, double* flat, Eigen::Vector3d* g,
                             CostTerms& t) {
  const int n = static_cast<int>(q.size());
  const double inv_ts = 1.0 / ts, inv_ts2 = inv_ts * inv_ts, inv_ts3 = inv_ts2 * inv_ts;
  const double wv = 2.0 * p.lambda_d * p.weight_v * inv_ts,
               wa = 2.0 * p.lambda_d * p.weight_a * inv_ts2,
               wj = 2.0 * p.lambda_d * p.weight_j * inv_ts3, ws = 2.0 * p.lambda_s;
  const int len = 3 * n;
  constexpr int kPad = 9;  // zeros before each coefficient array (gather reads m − 9)
  double* __restrict x = flat;
  double* __restrict c1 = x + len + kPad;
  double* __restrict c2 = c1 + len + kPad;
  double* __restrict c3 = c2 + len + kPad;
  double* __restrict gf = c3 + len + kPad;
  for (int i = 0; i < n; ++i) {
    x[3 * i] = q[i].x();
    x[3 * i + 1] = q[i].y();
    x[3 * i + 2] = q[i].z();
  }
  std::fill(c1 - kPad, c1 + len, 0.0);
  std::fill(c2 - kPad, c2 + len, 0.0);
  std::fill(c3 - kPad, c3 + len, 0.0);
  double fv = 0.0, fa = 0.0, fj = 0.0, s2 = 0.0, s3 = 0.0;
  // (O4) F(x) = Σ max(0, |x| − limit)²: e and its slope 2e·sign(x).
  for (int m = 0; m + 3 < len; ++m) {
    const double v = (x[m + 3] - x[m]) * inv_ts;
    const double e = std::max(0.0, std::abs(v) - p.v_max);
    fv += e * e;
    c1[m] = wv * std::copysign(e, v);
  }
  for (int m = 0; m + 6 < len; ++m) {
    const double d2 = x[m] - 2.0 * x[m + 3] + x[m + 6];  // = A·ts²
    const double a = d2 * inv_ts2;
    const double e = std::max(0.0, std::abs(a) - p.a_max);
    s2 += d2 * d2;
    fa += e * e;
    c2[m] = ws * d2 + wa * std::copysign(e, a);
  }
  for (int m = 0; m + 9 < len; ++m) {
    const double d3 = x[m + 9] - 3.0 * x[m + 6] + 3.0 * x[m + 3] - x[m];  // = J·ts³
    const double j = d3 * inv_ts3;
    const double e = std::max(0.0, std::abs(j) - p.j_max);
    s3 += d3 * d3;
    fj += e * e;
    c3[m] = ws * d3 + wj * std::copysign(e, j);
  }
  // ∂/∂x[m] of Δ¹x[m'] is −1 at m' = m, +1 at m' = m − 3; of Δ²: 1, −2, 1 at
  // m, m − 3, m − 6; of Δ³: −1, 3, −3, 1 at m, m − 3, m − 6, m − 9.
  for (int m = 0; m < len; ++m) {
    gf[m] = -c1[m] + c1[m - 3] + c2[m] - 2.0 * c2[m - 3] + c2[m - 6] - c3[m] + 3.0 * c3[m - 3] -
            3.0 * c3[m - 6] + c3[m - 9];
  }
  for (int i = 0; i < n; ++i) g[i] = Eigen::Vector3d(gf[3 * i], gf[3 * i + 1], gf[3 * i + 2]);
  t.smoothness = s2 + s3;
  t.feasibility = p.weight_v * fv + p.weight_a * fa + p.weight_j * fj;
}

// (O2) collision: the static distance field and the predicted dynamic
// obstacles, at the free points [first, last); adds λ_c·∂J_c/∂Q_i to g.
inline void collision_term(std::span<const Eigen::Vector3d> q, int first, int last,
                           const OptimizationContext& ctx, const OptimizerParams& p,
                           Eigen::Vector3d* g, CostTerms& t) {
  const double ts = ctx.knot_span;
  for (int i = first; i < last; ++i) {
    double slope = 0.0;
    if (ctx.distance != nullptr && !ctx.distance->empty() && p.lambda_c > 0.0) {
      double gx = 0.0, gy = 0.0;
      const double d = ctx.distance->distance_gradient(q[i].x(), q[i].y(), &gx, &gy);
      t.collision += penalty(p.safe_distance - d, p.safe_distance, &slope);
      g[i].x() -= p.lambda_c * slope * gx;
      g[i].y() -= p.lambda_c * slope * gy;
    }
    const double time = ctx.time_offset + std::max(0.0, (i - 1) * ts);  // Q_i ~ t = (i−1)·ts
    for (const RecognizedObstacle& o : ctx.obstacles) {
      const double dx = q[i].x() - (o.x + o.vx * time), dy = q[i].y() - (o.y + o.vy * time);
      const double dist = std::sqrt(dx * dx + dy * dy);
      const double reach =
          o.radius + p.uav_radius + p.safe_distance + p.obstacle_growth * (o.age_s + time);
      t.collision += penalty(reach - dist, p.safe_distance, &slope);
      if (slope > 0.0 && dist > 1e-9) {
        const double s = p.lambda_c * slope / dist;
        g[i].x() -= s * dx;
        g[i].y() -= s * dy;
      }
    }
  }
}

// Anchors' polygon tangents shorter than this (m) give no lateral direction:
// J_v then reads the anchor itself (constant).
constexpr double kLateralMinTangent = 1e-9;

// Work buffers of the exact urgency term: disk centres, values, gradients.
struct DiskBuffers {
  std::array<double, 2>* centres;
  double* values;
  std::array<double, 2>* gradients;
};

// (O1) urgency: J_v = −Σ_i U^disk(Q_i), gradient −∮U n ds (R2); or the same
// on the lattice surrogate (R3) when the context has one; or, for the
// visible region, −Σ_i V^lat(Q_i) on the context's VisibleLattice (R5). Adds λ_v·∂J_v/∂Q_i
// to g when want_grad.
// The point J_v reads for control point i: Q_i itself, or with
// urgency_lateral its anchor plus the sideways part of Q_i − a_i; *nx, *ny
// the unit normal (0, 0 when J_v reads Q_i itself).
inline std::array<double, 2> urgency_point(std::span<const Eigen::Vector3d> q,
                                           std::span<const Eigen::Vector3d> anchor, int i,
                                           double* nx, double* ny) {
  *nx = *ny = 0.0;
  if (anchor.empty()) return {q[i].x(), q[i].y()};
  const int n = static_cast<int>(anchor.size());
  const Eigen::Vector3d& a = anchor[i];
  const double tx = anchor[std::min(i + 1, n - 1)].x() - anchor[std::max(i - 1, 0)].x();
  const double ty = anchor[std::min(i + 1, n - 1)].y() - anchor[std::max(i - 1, 0)].y();
  const double len = std::hypot(tx, ty);
  if (!(len > kLateralMinTangent)) return {a.x(), a.y()};  // no direction: the anchor
  *nx = -ty / len;
  *ny = tx / len;
  const double s = *nx * (q[i].x() - a.x()) + *ny * (q[i].y() - a.y());
  return {a.x() + s * *nx, a.y() + s * *ny};
}

// (O1, lateral) J_v = −Σ_i R(x̃_i), x̃_i = urgency_point(i), R the region's
// surrogate (R5 or R3; the exact disk sums when no lattice is bound);
// ∂J_v/∂Q_i = −n_i n_iᵀ ∇R(x̃_i) (the anchors are constants of the solve).
inline void lateral_urgency_term(std::span<const Eigen::Vector3d> q, int first, int last,
                                 const OptimizationContext& ctx, const OptimizerParams& p,
                                 bool want_grad, Eigen::Vector3d* g, CostTerms& t) {
  const bool visible = p.observation_region == ObservationRegion::visible;
  if (visible ? (ctx.visible == nullptr || !ctx.visible->bound())
              : (ctx.urgency == nullptr || !ctx.urgency->has_field())) {
    return;
  }
  const std::span<const Eigen::Vector3d> anchor =
      ctx.urgency_anchor.size() == q.size() ? ctx.urgency_anchor : q;
  for (int i = first; i < last; ++i) {
    double nx = 0.0, ny = 0.0, gx = 0.0, gy = 0.0;
    const std::array<double, 2> x = urgency_point(q, anchor, i, &nx, &ny);
    double* gxp = want_grad ? &gx : nullptr;
    double* gyp = want_grad ? &gy : nullptr;
    if (visible) {
      t.urgency -= ctx.visible->query(x[0], x[1], gxp, gyp);
    } else if (ctx.urgency_lattice != nullptr && ctx.urgency_lattice->bound()) {
      t.urgency -= ctx.urgency_lattice->query(x[0], x[1], gxp, gyp);
    } else {
      double v = 0.0;
      std::array<double, 2> grad{0.0, 0.0};
      ctx.urgency->evaluate({&x, 1}, {&v, 1},
                            want_grad ? std::span<std::array<double, 2>>(&grad, 1)
                                      : std::span<std::array<double, 2>>());
      t.urgency -= v;
      gx = grad[0];
      gy = grad[1];
    }
    if (want_grad) {
      const double along = nx * gx + ny * gy;  // n nᵀ ∇R
      g[i].x() -= p.lambda_v * along * nx;
      g[i].y() -= p.lambda_v * along * ny;
    }
  }
}

inline void urgency_term(std::span<const Eigen::Vector3d> q, int first, int last,
                         const OptimizationContext& ctx, const OptimizerParams& p, bool want_grad,
                         const DiskBuffers& buf, Eigen::Vector3d* g, CostTerms& t) {
  if (p.urgency_lateral && p.lambda_v > 0.0) {
    lateral_urgency_term(q, first, last, ctx, p, want_grad, g, t);
    return;
  }
  if (p.observation_region == ObservationRegion::visible) {
    // (R5) the visible region's B-spline surrogate: exact gradient.
    if (ctx.visible == nullptr || !ctx.visible->bound() || p.lambda_v <= 0.0) return;
    for (int i = first; i < last; ++i) {
      double gx = 0.0, gy = 0.0;
      t.urgency -= ctx.visible->query(q[i].x(), q[i].y(), want_grad ? &gx : nullptr,
                                      want_grad ? &gy : nullptr);
      if (want_grad) {
        g[i].x() -= p.lambda_v * gx;
        g[i].y() -= p.lambda_v * gy;
      }
    }
  } else if (ctx.urgency_lattice != nullptr && ctx.urgency_lattice->bound() && p.lambda_v > 0.0) {
    // (R3) the lattice surrogate: exact gradient of the interpolant.
    for (int i = first; i < last; ++i) {
      double gx = 0.0, gy = 0.0;
      t.urgency -= ctx.urgency_lattice->query(q[i].x(), q[i].y(), want_grad ? &gx : nullptr,
                                              want_grad ? &gy : nullptr);
      if (want_grad) {
        g[i].x() -= p.lambda_v * gx;
        g[i].y() -= p.lambda_v * gy;
      }
    }
  } else if (ctx.urgency != nullptr && ctx.urgency->has_field() && p.lambda_v > 0.0 &&
             last > first) {
    const int m = last - first;
    for (int k = 0; k < m; ++k) buf.centres[k] = {q[first + k].x(), q[first + k].y()};
    ctx.urgency->evaluate(
        std::span(buf.centres, m), std::span(buf.values, m),
        want_grad ? std::span(buf.gradients, m) : std::span<std::array<double, 2>>());
    for (int k = 0; k < m; ++k) {
      t.urgency -= buf.values[k];
      if (want_grad) {
        g[first + k].x() -= p.lambda_v * buf.gradients[k][0];
        g[first + k].y() -= p.lambda_v * buf.gradients[k][1];
      }
    }
  }
}

}  // namespace

double TrajectoryOptimizer::evaluate(std::span<const Eigen::Vector3d> q,
                                     const OptimizationContext& ctx,
                                     std::span<Eigen::Vector3d> gradient, CostTerms* terms) const {
  const int n = static_cast<int>(q.size());
  const bool want_grad = !gradient.empty();
  if (want_grad && gradient.size() != q.size()) {
    throw InvalidArgument(
        "TrajectoryOptimizer.evaluate.gradient: must have one entry per control point");
  }
  if (n > static_cast<int>(gradient_.size())) {
    throw InvalidArgument("TrajectoryOptimizer.evaluate.control_points: more than reserved (" +
                          std::to_string(gradient_.size()) + ")");
  }
  detail::require_positive("OptimizationContext", "knot_span", ctx.knot_span);
  const OptimizerParams& p = params_;
  Eigen::Vector3d* g = gradient_.data();
  CostTerms t;
  const int first = kFixed, last = n - kFixed;  // free points [first, last)
  difference_terms(q, ctx.knot_span, p, flat_.data(), g, t);
  collision_term(q, first, last, ctx, p, g, t);
  urgency_term(q, first, last, ctx, p, want_grad,
               {centres_.data(), disk_values_.data(), disk_gradients_.data()}, g, t);
  t.total = p.lambda_v * t.urgency + p.lambda_c * t.collision + p.lambda_s * t.smoothness +
            p.lambda_d * t.feasibility;
  if (want_grad) {
    for (int i = 0; i < n; ++i) {
      gradient[i] = (i >= first && i < last) ? g[i] : Eigen::Vector3d::Zero();
    }
  }
  if (terms != nullptr) *terms = t;
  return t.total;
}

OptimizerReport TrajectoryOptimizer::optimize(std::span<Eigen::Vector3d> q,
                                              const OptimizationContext& ctx) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  OptimizerReport report;
  const int n = static_cast<int>(q.size());
  for (int i = 0; i < n; ++i) {
    if (!q[i].allFinite()) {
      throw InvalidArgument("TrajectoryOptimizer.optimize.control_points[" + std::to_string(i) +
                            "]: must be finite");
    }
  }
  if (n > static_cast<int>(trial_.size())) {
    throw InvalidArgument("TrajectoryOptimizer.optimize.control_points: more than reserved (" +
                          std::to_string(trial_.size()) + ")");
  }
  std::span<Eigen::Vector3d> trial(trial_.data(), n);
  std::copy(q.begin(), q.end(), trial.begin());
  // (O1, lateral) anchored at the initial points unless the caller gave anchors.
  OptimizationContext anchored = ctx;
  if (params_.urgency_lateral && ctx.urgency_anchor.size() != q.size()) {
    std::copy(q.begin(), q.end(), anchor_.begin());
    anchored.urgency_anchor = std::span<const Eigen::Vector3d>(anchor_.data(), n);
  }
  report.final = report.initial = CostTerms{};
  evaluate(q, anchored, {}, &report.initial);
  if (n < 2 * kFixed + 1) {
    report.status = OptimizerStatus::too_few_points;
    report.final = report.initial;
    return report;
  }
  const int free_points = n - 2 * kFixed;
  const int dim = 3 * free_points;
  // LBFGSpp works on Eigen vectors of the problem's size: one set per size,
  // made at construction (up to max_control_points), so that no N allocates.
  std::vector<Eigen::VectorXd>& xs = impl_->x_by_free_points;
  if (static_cast<std::size_t>(free_points) >= xs.size())
    xs.resize(static_cast<std::size_t>(free_points) + 1);
  Eigen::VectorXd& x = xs[static_cast<std::size_t>(free_points)];
  if (x.size() != dim) x.resize(dim);
  for (int k = 0; k < free_points; ++k) x.segment<3>(3 * k) = q[kFixed + k];
  double best_f = std::numeric_limits<double>::infinity();
  if (std::isnan(ctx.time_budget_s)) {
    throw InvalidArgument("OptimizationContext.time_budget_s: must not be NaN");
  }
  const double budget = std::min(params_.time_budget_s, ctx.time_budget_s);
  int evaluations = 0;
  auto objective = [&](const Eigen::VectorXd& xv, Eigen::VectorXd& grad) -> double {
    if (evaluations > 0 && std::chrono::duration<double>(clock::now() - start).count() > budget) {
      throw BudgetExceeded{};
    }
    ++evaluations;
    for (int k = 0; k < free_points; ++k) trial[kFixed + k] = xv.segment<3>(3 * k);
    const double f = evaluate(trial, anchored, std::span(gradient_.data(), n), nullptr);
    // evaluate() wrote the gradient into gradient_[0..n) via its output span.
    for (int k = 0; k < free_points; ++k) grad.segment<3>(3 * k) = gradient_[kFixed + k];
    if (std::isfinite(f) && f < best_f) {
      best_f = f;
      for (int k = 0; k < dim; ++k) best_[k] = xv[k];
    }
    return f;
  };
  double fx = 0.0;
  report.status = OptimizerStatus::converged;
  try {
    report.iterations = impl_->solver.minimize(objective, x, fx);
    if (report.iterations >= params_.max_iterations)
      report.status = OptimizerStatus::iteration_limit;
  } catch (const BudgetExceeded&) {
    report.status = OptimizerStatus::time_budget;
  } catch (const InvalidArgument&) {
    // The line search stepped to a non-finite point that evaluate() rejects
    // (the default eval meets one): best point kept, reported as what it is.
    // Rethrowing would end the replan (docs/planner.md, optimizer).
    report.status = OptimizerStatus::non_finite_step;
  } catch (const std::exception&) {
    // LBFGSpp's line search gave up (std::runtime_error): best point kept.
    report.status = OptimizerStatus::line_search_failed;
  }
  if (std::isfinite(best_f)) {
    for (int k = 0; k < free_points; ++k) {
      q[kFixed + k] = Eigen::Vector3d(best_[3 * k], best_[3 * k + 1], best_[3 * k + 2]);
    }
  }
  report.evaluations = evaluations;
  evaluate(q, anchored, {}, &report.final);
  report.solve_time_s = std::chrono::duration<double>(clock::now() - start).count();
  return report;
}

}  // namespace spot

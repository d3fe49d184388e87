// U_r of recognized obstacles in production (include/spot/recognized_urgency.hpp,
// docs/model.md U4–U8): the integrand in double with an inline xy B-spline
// evaluation, a cheap scan that places breakpoints and step limits (U7, U8),
// and SUNDIALS ARKODE ERKStep (Dormand–Prince 5(4)) whose memory is created
// once and re-initialised per obstacle. Validation is recognized_urgency.cc,
// the definition recognized_urgency_reference.cc. Only *_sundials.cc files
// include SUNDIALS (this one and potential_urgency_sundials.cc).
#include "spot/recognized_urgency.hpp"

#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "spot/error.hpp"

namespace spot {
namespace {

// Below this distance (m) e = τ − p_o − v_o t counts as 0 in (U6).
constexpr double kZeroDistance = 1e-12;

// Everything the integrand needs, copied out of the inputs once per obstacle.
struct Problem {
  const Eigen::Vector3d* control_points = nullptr;
  int segments = 0;
  double inv_knot_span = 0.0;
  double px = 0, py = 0, vx = 0, vy = 0;  // p_o, v_o
  double cov_xx = 0, cov_xy = 0, cov_yy = 0;
  double age = 0;           // t_o
  double half_sigma_a = 0;  // ½σ_a
  double lambda = 0;        // λ_r
  double inv_discount = 0;  // 1/t_d, 0 = no discount
};

// xy position and velocity of the uniform cubic B-spline (T1) at t (clamped
// to [0, duration] like UniformBSpline).
inline void spline_xy(const Problem& pb, double t, double& x, double& y, double& dx, double& dy) {
  const double s = std::clamp(t * pb.inv_knot_span, 0.0, static_cast<double>(pb.segments));
  const int k = std::min(static_cast<int>(s), pb.segments - 1);
  const double u = s - k, u2 = u * u, u3 = u2 * u;
  const double b0 = (1 - 3 * u + 3 * u2 - u3) * (1.0 / 6);
  const double b1 = (4 - 6 * u2 + 3 * u3) * (1.0 / 6);
  const double b2 = (1 + 3 * u + 3 * u2 - 3 * u3) * (1.0 / 6);
  const double b3 = u3 * (1.0 / 6);
  const double d0 = -0.5 * (1 - u) * (1 - u);
  const double d1 = -2 * u + 1.5 * u2;
  const double d2 = 0.5 + u - 1.5 * u2;
  const double d3 = 0.5 * u2;
  const Eigen::Vector3d* q = pb.control_points + k;
  x = b0 * q[0].x() + b1 * q[1].x() + b2 * q[2].x() + b3 * q[3].x();
  y = b0 * q[0].y() + b1 * q[1].y() + b2 * q[2].y() + b3 * q[3].y();
  dx = (d0 * q[0].x() + d1 * q[1].x() + d2 * q[2].x() + d3 * q[3].x()) * pb.inv_knot_span;
  dy = (d0 * q[0].y() + d1 * q[1].y() + d2 * q[2].y() + d3 * q[3].y()) * pb.inv_knot_span;
}

// Obstacle relative to the trajectory at time t: s = t_o + t (>= t_min, the
// time since the last observation), e = τ − p_o − v_o t, ė = τ̇ − v_o.
struct Relative {
  double s, ex, ey, edx, edy, ne;  // ne = ‖e‖
  double e_dot_edot() const { return ex * edx + ey * edy; }
};

inline Relative relative(const Problem& pb, double t) {
  double tx, ty, tdx, tdy;
  spline_xy(pb, t, tx, ty, tdx, tdy);
  Relative r;
  r.s = pb.age + t;
  r.ex = tx - (pb.px + pb.vx * t);
  r.ey = ty - (pb.py + pb.vy * t);
  r.edx = tdx - pb.vx;
  r.edy = tdy - pb.vy;
  r.ne = std::sqrt(r.ex * r.ex + r.ey * r.ey);
  return r;
}

// (U6) J_acc = d/dt ‖g‖, g = 2e/s²: ‖g‖' = (g·g')/‖g‖ = (2/s²)(e·ė)/‖e‖ − 4‖e‖/s³.
// Where ‖e‖ = 0 the direction e/‖e‖ is undefined; |J_acc| has the two-sided
// limit (2/s²)‖ė‖ there (e ≈ ė·(t − t*) near a zero t*), which we return.
inline double signed_jacobian(const Relative& r) {
  const double inv_s2 = 1.0 / (r.s * r.s);
  if (r.ne <= kZeroDistance) return 2 * std::sqrt(r.edx * r.edx + r.edy * r.edy) * inv_s2;
  return (2 * r.e_dot_edot() / r.ne - 4 * r.ne / r.s) * inv_s2;
}

// λ_r(t) · N(p_o + v_o t; τ(t), Σ(t)) with (U5) Σ = P_o + ½σ_a s² I:
// N = exp(−½ eᵀΣ⁻¹e) / (2π √det Σ).
inline double weighted_density(const Problem& pb, const Relative& r, double t) {
  const double var = pb.half_sigma_a * r.s * r.s;
  const double a = pb.cov_xx + var, b = pb.cov_xy, c = pb.cov_yy + var;
  const double det = a * c - b * b;
  const double q = (c * r.ex * r.ex - 2 * b * r.ex * r.ey + a * r.ey * r.ey) / det;
  double weight = pb.lambda;
  if (pb.inv_discount > 0) weight *= std::exp(-t * pb.inv_discount);
  return weight * std::exp(-0.5 * q) / (2 * std::numbers::pi * std::sqrt(det));
}

// The integrand of (U4): λ_r(t) · N(p_o + v_o t; τ(t), Σ(t)) · |J_acc(t)|.
inline double integrand(const Problem& pb, double t) {
  const Relative r = relative(pb, t);
  return weighted_density(pb, r, t) * std::fabs(signed_jacobian(r));
}

int rhs(sunrealtype t, N_Vector /*y*/, N_Vector ydot, void* user_data) {
  NV_Ith_S(ydot, 0) = integrand(*static_cast<const Problem*>(user_data), t);
  return 0;
}

// y' = 0: the right-hand side of the constructor's warm-up step.
int zero_rhs(sunrealtype /*t*/, N_Vector /*y*/, N_Vector ydot, void* /*user_data*/) {
  NV_Ith_S(ydot, 0) = 0.0;
  return 0;
}

void check(int flag, const char* what) {
  if (flag < 0)
    throw std::runtime_error(std::string("RecognizedUrgency: SUNDIALS ") + what + " failed (flag " +
                             std::to_string(flag) + ")");
}

}  // namespace

struct RecognizedUrgency::Impl {
  SUNContext context = nullptr;
  N_Vector y = nullptr;
  void* arkode = nullptr;
  Problem problem;
  RecognizedUrgencyStats stats;

  Impl() {
    check(SUNContext_Create(nullptr, &context), "SUNContext_Create");
    y = N_VNew_Serial(1, context);
    if (y == nullptr) throw std::runtime_error("RecognizedUrgency: N_VNew_Serial failed");
    // Fused vector operations: fewer calls per RK stage (all later vectors
    // are cloned from y and inherit it).
    check(N_VEnableFusedOps_Serial(y, SUNTRUE), "N_VEnableFusedOps_Serial");
    NV_Ith_S(y, 0) = 0.0;
    arkode = ERKStepCreate(rhs, 0.0, y, context);
    if (arkode == nullptr) throw std::runtime_error("RecognizedUrgency: ERKStepCreate failed");
    // Dormand–Prince 5(4): of the ERK tables measured on random scenes
    // (Verner 6(5), Fehlberg 8(7) — whose error estimate vanishes on pure
    // quadratures — Dormand–Prince), the fewest steps for the accuracy.
    check(ERKStepSetTableNum(arkode, ARKODE_DORMAND_PRINCE_7_4_5), "ERKStepSetTableNum");
    // Output is only taken at stop times, which steps hit exactly: a linear
    // interpolant suffices and, unlike the default Hermite one, needs no
    // extra right-hand side evaluation per step.
    check(ERKStepSetInterpolantType(arkode, ARK_INTERP_LAGRANGE), "ERKStepSetInterpolantType");
    check(ERKStepSetInterpolantDegree(arkode, 1), "ERKStepSetInterpolantDegree");
    check(ERKStepSetUserData(arkode, &problem), "ERKStepSetUserData");
    check(ERKStepSetErrFile(arkode, nullptr), "ERKStepSetErrFile");
    warm_up();
    breakpoints_.reserve(kReservedBreakpoints);
    jerk_jump_.reserve(kReservedBreakpoints);
  }

  // ARKODE allocates its stage vectors, the fused-operation arrays and the
  // interpolant's history at the first ERKStepEvolve, not at creation: one
  // step of y' = 0 here makes them, so that evaluate() does not allocate
  // (issue #17 item 4). ERKStepReInit keeps them and re-initialises the
  // state, counters and step-size history that integrate() relies on.
  void warm_up() {
    NV_Ith_S(y, 0) = 0.0;
    check(ERKStepReInit(arkode, zero_rhs, 0.0, y), "ERKStepReInit");
    check(ERKStepSStolerances(arkode, kWarmUpTolerance, kWarmUpTolerance), "ERKStepSStolerances");
    check(ERKStepSetStopTime(arkode, kWarmUpTime), "ERKStepSetStopTime");
    double t = 0.0;
    check(ERKStepEvolve(arkode, kWarmUpTime, y, &t, ARK_ONE_STEP), "ERKStepEvolve");
  }

  ~Impl() {
    if (arkode != nullptr) ERKStepFree(&arkode);
    if (y != nullptr) N_VDestroy(y);
    if (context != nullptr) SUNContext_Free(&context);
  }

  // Per-trajectory data shared by all obstacles: an upper bound of ‖τ̇‖ (the
  // velocity is a quadratic B-spline with control points (Q_{i+1} − Q_i)/ts,
  // inside their convex hull) and, per knot k, the jump of the xy jerk there,
  // (Q_{k+3} − 4Q_{k+2} + 6Q_{k+1} − 4Q_k + Q_{k−1})/ts³ (0 where the
  // control points are collinear and equally spaced up to rounding).
  void prepare(const UniformBSpline& trajectory) {
    const auto& q = trajectory.control_points();
    double max_sq = 0, scale = 0;
    for (std::size_t i = 0; i + 1 < q.size(); ++i) {
      const double dx = q[i + 1].x() - q[i].x(), dy = q[i + 1].y() - q[i].y();
      max_sq = std::max(max_sq, dx * dx + dy * dy);
      scale = std::max({scale, std::fabs(q[i].x()), std::fabs(q[i].y())});
    }
    speed_bound_ = std::sqrt(max_sq) / trajectory.knot_span();
    const int segments = trajectory.size() - 3;
    jerk_jump_.assign(static_cast<std::size_t>(segments), 0.0);
    const double inv_ts3 = std::pow(trajectory.knot_span(), -3);
    for (int k = 1; k < segments; ++k) {
      const double d4 =
          (q[k + 3] - 4 * q[k + 2] + 6 * q[k + 1] - 4 * q[k] + q[k - 1]).head<2>().norm();
      jerk_jump_[k] = d4 > kStraightTolerance * (1 + scale) ? d4 * inv_ts3 : 0.0;
    }
  }

  // One obstacle, inputs validated and prepare() called; t_end = T.
  double integrate(const UniformBSpline& trajectory, const RecognizedObstacle& o,
                   const RecognizedUrgencyParams& params, double t_end) {
    set_problem(trajectory, o, params);
    const double magnitude = scan(trajectory, params, t_end);

    NV_Ith_S(y, 0) = 0.0;
    check(ERKStepReInit(arkode, rhs, params.t_min, y), "ERKStepReInit");
    check(ERKStepSStolerances(arkode, params.rtol, params.atol + params.rtol * magnitude),
          "ERKStepSStolerances");
    check(ERKStepSetMaxNumSteps(arkode, kMaxSteps), "ERKStepSetMaxNumSteps");
    check(ERKStepSetMaxStep(arkode, params.max_step), "ERKStepSetMaxStep");
    check(ERKStepSetInitStep(arkode, kInitialStepFraction * max_step_at(params.t_min, params)),
          "ERKStepSetInitStep");

    // Steps end at every breakpoint and are at most max_step_at(t) long; both
    // are imposed through the stop time, which (unlike ERKStepSetMaxStep, which
    // only bounds the step chosen after the current one) binds the step about
    // to be taken.
    double t = params.t_min;
    int flag = 0;
    long steps = 0;
    bool reached_end = false;
    const double min_segment = kMinSegment * (o.age_s + t_end);
    for (std::size_t k = 0; k < breakpoints_.size() && flag >= 0 && steps < kMaxSteps; ++k) {
      const double segment_end = breakpoints_[k];
      const bool last = k + 1 == breakpoints_.size();
      double stop = t;
      while (steps < kMaxSteps) {
        // A new stop only once the last one is reached: ARKODE shortens the
        // step after a partial one to land on the stop time.
        if (t >= stop) {
          stop = std::min(segment_end, t + max_step_at(t, params));
          if (segment_end - stop <= min_segment) stop = segment_end;
          check(ERKStepSetStopTime(arkode, stop), "ERKStepSetStopTime");
        }
        flag = ERKStepEvolve(arkode, stop, y, &t, ARK_ONE_STEP);
        ++steps;
        if (flag < 0) break;
        if (flag == ARK_TSTOP_RETURN && stop == segment_end) {
          reached_end = last;
          break;
        }
      }
    }
    long n = 0;
    ERKStepGetNumSteps(arkode, &n);
    stats.steps += n;
    ERKStepGetNumErrTestFails(arkode, &n);
    stats.error_test_failures += n;
    ERKStepGetNumRhsEvals(arkode, &n);
    stats.rhs_evaluations += n + scan_evaluations_;
    stats.breakpoints += static_cast<long>(breakpoints_.size()) - 1;
    stats.close_approaches += approaches_;
    if (!reached_end) {
      // The integrator gave up (step budget or too small a step): fall back to
      // the reference quadrature rather than return a partial integral.
      ++stats.fallbacks;
      return recognized_urgency_reference(trajectory, o, params);
    }
    // The integrand is >= 0; an RK step with negative weights could still
    // round a negligible integral below zero.
    return std::max(NV_Ith_S(y, 0), 0.0);
  }

  void set_problem(const UniformBSpline& trajectory, const RecognizedObstacle& o,
                   const RecognizedUrgencyParams& params) {
    problem.control_points = trajectory.control_points().data();
    problem.segments = trajectory.size() - 3;
    problem.inv_knot_span = 1.0 / trajectory.knot_span();
    problem.px = o.x;
    problem.py = o.y;
    problem.vx = o.vx;
    problem.vy = o.vy;
    problem.cov_xx = o.cov_xx;
    problem.cov_xy = o.cov_xy;
    problem.cov_yy = o.cov_yy;
    problem.age = o.age_s;
    problem.half_sigma_a = 0.5 * params.sigma_a;
    problem.lambda = params.lambda_r;
    problem.inv_discount = params.discount_time > 0 ? 1.0 / params.discount_time : 0.0;
    const double half_trace = 0.5 * (o.cov_xx + o.cov_yy);
    const double half_diff = 0.5 * (o.cov_xx - o.cov_yy);
    lambda_min_p_ =
        std::max(0.0, half_trace - std::sqrt(half_diff * half_diff + o.cov_xy * o.cov_xy));
    v_rel_ = speed_bound_ + std::hypot(o.vx, o.vy);
  }

  // (U7) the longest step allowed from t, the minimum of
  // - params.max_step;
  // - peak_fraction·σ_min(t)/v_rel: the Gaussian factor cannot rise and fall
  //   faster, σ_min(t)² = λ_min(P_o) + ½σ_a(t_o+t)² being the smallest
  //   variance of Σ(t) (it grows with t, so its value at a step's start holds
  //   for the whole step) and v_rel = max‖τ̇‖ + ‖v_o‖ >= ‖ė‖;
  // - within σ_min/v_rel of a significant close approach (δ = ‖e(t_z)‖):
  //   ½·peak_fraction·max(‖e(t)‖, δ)/v_rel, the time scale of the dip of
  //   |J_acc| (the ½ lets ‖e‖ at most halve per step on the way in);
  // - the scan limits of all scan intervals the step reaches (U8).
  double max_step_at(double t, const RecognizedUrgencyParams& params) const {
    double limit = params.max_step;
    if (v_rel_ > 0) {
      const double s = problem.age + t;
      double width = std::sqrt(lambda_min_p_ + problem.half_sigma_a * s * s);
      for (int k = 0; k < approaches_; ++k) {
        if (std::fabs(t - approach_t_[k]) <= approach_window_[k]) {
          width = std::min(width, 0.5 * std::max(relative(problem, t).ne, approach_distance_[k]));
        }
      }
      limit = std::min(limit, params.peak_fraction * width / v_rel_);
    }
    // Into each scan interval the step [t, t + h] reaches, it may extend at
    // most that interval's scan limit.
    int node = static_cast<int>(std::upper_bound(scan_t_, scan_t_ + kScanNodes, t) - scan_t_) - 1;
    for (node = std::clamp(node, 0, kScanNodes - 2); node < kScanNodes - 1; ++node) {
      if (scan_t_[node] >= t + limit) break;
      limit = std::min(limit, std::max(scan_t_[node] - t, 0.0) + scan_limit_[node]);
    }
    return limit;
  }

  // Scan (U8): the integrand at kScanNodes nodes uniform in log(t_o + t)
  // (its features scale with t_o + t). Returns their trapezoidal sum Û ≈ U,
  // which makes the tolerance relative to U rather than to the running
  // integral (~0 for most of the rise), and sets up
  // - breakpoints_ (sorted, ending with T), where steps must end:
  //   * around each sign change t_z of J_acc (bisection), see below;
  //   * knots where the spline's jerk jumps (τ̇ is only C¹ there) if a step
  //     across them could err by more than kKnotTolerance·rtol·Û;
  // - approaches_, the significant close approaches of (U7);
  // - scan_limit_: per scan interval where the integrand is not negligible,
  //   a step spans at most kMaxGrowth e-folds of it (an embedded RK error
  //   estimate can be fooled by a rise over many orders of magnitude).
  double scan(const UniformBSpline& trajectory, const RecognizedUrgencyParams& params,
              double t_end) {
    const double s_lo = problem.age + params.t_min, s_hi = problem.age + t_end;
    const double log_ratio = std::log(s_hi / s_lo);
    double magnitude = 0;
    breakpoints_.clear();
    approaches_ = 0;
    int candidates = 0;
    scan_evaluations_ = kScanNodes;
    for (int i = 0; i < kScanNodes; ++i) {
      const double t_i = i == 0 ? params.t_min
                         : i + 1 == kScanNodes
                             ? t_end
                             : s_lo * std::exp(log_ratio * i / (kScanNodes - 1)) - problem.age;
      const Relative r = relative(problem, t_i);
      scan_t_[i] = t_i;
      scan_j_[i] = signed_jacobian(r);
      scan_w_[i] = weighted_density(problem, r, t_i);
      scan_f_[i] = scan_w_[i] * std::fabs(scan_j_[i]);
      if (i == 0) continue;
      magnitude += 0.5 * (scan_f_[i - 1] + scan_f_[i]) * (t_i - scan_t_[i - 1]);
      const double j0 = scan_j_[i - 1], j1 = scan_j_[i];
      if (((j0 < 0 && j1 > 0) || (j0 > 0 && j1 < 0)) && candidates < kMaxApproaches) {
        candidate_lo_[candidates] = scan_t_[i - 1];
        candidate_hi_[candidates] = t_i;
        approach_t_[candidates++] = bisect(scan_t_[i - 1], t_i, j0 < 0, [this](double t) {
          return signed_jacobian(relative(problem, t));
        });
      }
    }
    // Each sign change t_z of J_acc with δ = ‖e(t_z)‖, ‖ė‖ = v: |J_acc| dips
    // from ~(2/s²)v to 0 over w = δ/v, removing A ≈ 4δ·λN/s² from U.
    // - A significant (> kDipTolerance·rtol·Û): break at t_z (|J_acc| has a
    //   kink there) and resolve the dip with the step limit of (U7);
    // - otherwise break at t_z ± kDipMargin·w instead: no RK node then sits at
    //   the bottom of the dip (where it would weigh 0 for a whole step), and a
    //   node that falls into it costs at most ~A. An exact crossing (δ = 0:
    //   J_acc jumps, |J_acc| is continuous) is the limit w → 0.
    for (int k = 0; k < candidates; ++k) {
      const double t_z = approach_t_[k];
      const Relative r = relative(problem, t_z);
      const double dip = 4 * r.ne * weighted_density(problem, r, t_z) / (r.s * r.s);
      if (dip > kDipTolerance * params.rtol * magnitude) {
        breakpoints_.push_back(t_z);
        const double s = problem.age + t_z;
        approach_t_[approaches_] = t_z;
        approach_distance_[approaches_] = r.ne;
        // Farther than ~σ_min from e = 0 the Gaussian limit is the tighter one.
        approach_window_[approaches_] =
            std::sqrt(lambda_min_p_ + problem.half_sigma_a * s * s) / std::max(v_rel_, 1e-300);
        ++approaches_;
      } else {
        const double v = std::sqrt(r.edx * r.edx + r.edy * r.edy);
        const double margin = v > 0 ? kDipMargin * r.ne / v : 0.0;
        breakpoints_.push_back(std::max(candidate_lo_[k], t_z - margin));
        breakpoints_.push_back(std::min(candidate_hi_[k], t_z + margin));
      }
    }
    // Where the integrand is not negligible, no step may span more than
    // kMaxGrowth e-folds of its Gaussian factor λN as seen on the scan: an
    // embedded RK error estimate can be fooled by a rise over many orders of
    // magnitude. (|J_acc| only varies algebraically.)
    for (int i = 0; i + 1 < kScanNodes; ++i) {
      const double dt = scan_t_[i + 1] - scan_t_[i];
      scan_limit_[i] = params.max_step;
      if (std::max(scan_f_[i], scan_f_[i + 1]) * dt < kNegligible * params.rtol * magnitude)
        continue;
      const double hi = std::max(scan_w_[i], scan_w_[i + 1]);
      const double lo = std::max(std::min(scan_w_[i], scan_w_[i + 1]), kGrowthFloor * hi);
      const double efolds = std::log(hi / lo);
      if (efolds > kMaxGrowth) scan_limit_[i] = kMaxGrowth * dt / efolds;
    }
    // A step across knot t_k, where f'' jumps by at most
    // |Δf''| <= λN(t_k)·(2/s²)·‖Δjerk_k‖, errs by ~|Δf''|·h³/24: the knot is
    // a breakpoint when that exceeds kKnotTolerance·rtol·Û for h = h_max(t_k).
    const double ts = trajectory.knot_span();
    for (int k = static_cast<int>(std::floor(params.t_min / ts)) + 1;
         k < problem.segments && k * ts < t_end; ++k) {
      if (jerk_jump_[k] == 0) continue;
      const double knot = k * ts;
      const Relative r = relative(problem, knot);
      const double h = max_step_at(knot, params);
      const double error =
          weighted_density(problem, r, knot) * 2 / (r.s * r.s) * jerk_jump_[k] * h * h * h / 24;
      if (error >= kKnotTolerance * params.rtol * magnitude) breakpoints_.push_back(knot);
    }
    // Sorted, each segment longer than kMinSegment·(t_o + T) (a kink that
    // close to a segment end costs nothing), ending with T.
    std::sort(breakpoints_.begin(), breakpoints_.end());
    const double min_segment = kMinSegment * s_hi;
    std::size_t kept = 0;
    double previous = params.t_min;
    for (const double b : breakpoints_) {
      if (b - previous > min_segment && t_end - b > min_segment)
        breakpoints_[kept++] = previous = b;
    }
    breakpoints_.resize(kept);
    breakpoints_.push_back(t_end);
    return magnitude;
  }

  // The t in (lo, hi) where g changes sign, to kBisections halvings;
  // `negative_at_lo` is the sign of g(lo).
  template <typename G>
  double bisect(double lo, double hi, bool negative_at_lo, const G& g) {
    for (int i = 0; i < kBisections; ++i) {
      const double mid = 0.5 * (lo + hi);
      if ((g(mid) < 0) == negative_at_lo) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    scan_evaluations_ += kBisections;
    return 0.5 * (lo + hi);
  }

  static constexpr int kScanNodes = 48;
  static constexpr int kBisections = 36;
  static constexpr int kMaxApproaches = 16;  // sign changes of J_acc handled
  static constexpr double kDipTolerance = 10.0;
  static constexpr double kDipMargin = 10.0;
  static constexpr double kMaxGrowth = 2.0;
  static constexpr double kGrowthFloor = 1e-8;
  static constexpr double kNegligible = 0.1;
  static constexpr double kKnotTolerance = 0.1;
  // Knots + 2 per sign change of J_acc + T: enough for 450-segment splines.
  static constexpr std::size_t kReservedBreakpoints = 512;
  static constexpr double kStraightTolerance = 1e-12;  // relative 4th difference
  static constexpr double kMinSegment = 1e-7;          // relative to t_o + T
  static constexpr long kMaxSteps = 20000;
  static constexpr double kInitialStepFraction = 0.25;
  static constexpr double kWarmUpTime = 1.0;        // s, warm_up()'s stop time
  static constexpr double kWarmUpTolerance = 1e-6;  // warm_up()'s rtol and atol

  // Per trajectory (prepare).
  double speed_bound_ = 0;
  std::vector<double> jerk_jump_;  // per knot k: ‖Δjerk_xy‖ there (T1), 0 if none
  // Per obstacle (set_problem, scan).
  double lambda_min_p_ = 0, v_rel_ = 0;
  std::vector<double> breakpoints_;
  double scan_t_[kScanNodes] = {}, scan_f_[kScanNodes] = {}, scan_j_[kScanNodes] = {};
  double scan_w_[kScanNodes] = {}, scan_limit_[kScanNodes] = {};
  int approaches_ = 0;
  double candidate_lo_[kMaxApproaches] = {}, candidate_hi_[kMaxApproaches] = {};
  double approach_t_[kMaxApproaches] = {}, approach_distance_[kMaxApproaches] = {},
         approach_window_[kMaxApproaches] = {};
  long scan_evaluations_ = 0;
};

RecognizedUrgency::RecognizedUrgency() : impl_(std::make_unique<Impl>()) {}
RecognizedUrgency::~RecognizedUrgency() = default;
RecognizedUrgency::RecognizedUrgency(RecognizedUrgency&&) noexcept = default;
RecognizedUrgency& RecognizedUrgency::operator=(RecognizedUrgency&&) noexcept = default;

double RecognizedUrgency::evaluate(const UniformBSpline& trajectory,
                                   const RecognizedObstacle& obstacle,
                                   const RecognizedUrgencyParams& params) {
  double out = 0;
  evaluate(trajectory, {&obstacle, 1}, params, {&out, 1});
  return out;
}

void RecognizedUrgency::evaluate(const UniformBSpline& trajectory,
                                 std::span<const RecognizedObstacle> obstacles,
                                 const RecognizedUrgencyParams& params, std::span<double> out) {
  const double t_end = validate_recognized_urgency(trajectory, obstacles, params);
  if (out.size() != obstacles.size()) {
    throw InvalidArgument(
        "out: size must equal obstacles.size() = " + std::to_string(obstacles.size()) + " (got " +
        std::to_string(out.size()) + ")");
  }
  impl_->stats = {};
  impl_->prepare(trajectory);
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    out[k] = impl_->integrate(trajectory, obstacles[k], params, t_end);
  }
}

const RecognizedUrgencyStats& RecognizedUrgency::last_stats() const { return impl_->stats; }

const void* RecognizedUrgency::solver_memory() const { return impl_->arkode; }

}  // namespace spot

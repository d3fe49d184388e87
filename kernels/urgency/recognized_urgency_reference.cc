// U_r of recognized obstacles, the definition (include/spot/recognized_urgency.hpp,
// docs/model.md U4–U6): input validation shared with the SUNDIALS version, and
// the reference quadrature — globally adaptive Gauss–Kronrod G7K15 in long
// double on top of a dense uniform partition. Plain C++.
#include <algorithm>
#include <cmath>
#include <queue>
#include <sstream>
#include <string>
#include <vector>

#include "spot/error.hpp"
#include "spot/recognized_urgency.hpp"

namespace spot {
namespace {

using Real = long double;

[[noreturn]] void fail(const std::string& field, const std::string& rule, double value) {
  std::ostringstream os;
  os << field << ": " << rule << " (got " << value << ")";
  throw InvalidArgument(os.str());
}

std::string obstacle_field(std::size_t k, const char* field) {
  return "obstacles[" + std::to_string(k) + "]." + field;
}

void check_obstacle(std::size_t k, const RecognizedObstacle& o) {
  const struct {
    const char* name;
    double value;
  } finite_fields[] = {{"x", o.x}, {"y", o.y}, {"vx", o.vx}, {"vy", o.vy}};
  for (const auto& f : finite_fields) {
    if (!std::isfinite(f.value)) fail(obstacle_field(k, f.name), "must be finite", f.value);
  }
  // Bounds keep Σ(t) = P_o + ½σ_a(t_o+t)² I far from overflow.
  if (!std::isfinite(o.age_s) || o.age_s < 0 || o.age_s > 1e6) {
    fail(obstacle_field(k, "age_s"), "must be finite and in [0, 1e6] s", o.age_s);
  }
  if (!std::isfinite(o.cov_xx) || o.cov_xx < 0 || o.cov_xx > 1e12) {
    fail(obstacle_field(k, "cov_xx"), "must be finite and in [0, 1e12]", o.cov_xx);
  }
  if (!std::isfinite(o.cov_yy) || o.cov_yy < 0 || o.cov_yy > 1e12) {
    fail(obstacle_field(k, "cov_yy"), "must be finite and in [0, 1e12]", o.cov_yy);
  }
  // P_o positive semidefinite: cov_xy² <= cov_xx·cov_yy (relative slack for
  // a covariance that is singular up to rounding).
  if (!std::isfinite(o.cov_xy) || o.cov_xy * o.cov_xy > o.cov_xx * o.cov_yy * (1.0 + 1e-12)) {
    fail(obstacle_field(k, "cov_xy"),
         "must be finite with cov_xy² <= cov_xx·cov_yy (P_o positive semidefinite)", o.cov_xy);
  }
}

// The integrand of (U4) in long double; τ, τ̇ from the trajectory's own
// evaluation (T1). Equations as in RecognizedUrgency (see
// recognized_urgency.cc), written independently.
struct ReferenceIntegrand {
  const UniformBSpline& trajectory;
  const RecognizedObstacle& o;
  const RecognizedUrgencyParams& params;

  Real operator()(double t) const {
    const Eigen::Vector3d p = trajectory.position(t);
    const Eigen::Vector3d v = trajectory.velocity(t);
    const Real tt = t;
    const Real s = static_cast<Real>(o.age_s) + tt;
    // e = τ − p_o − v_o t, ė = τ̇ − v_o.
    const Real ex = static_cast<Real>(p.x()) - (static_cast<Real>(o.x) + o.vx * tt);
    const Real ey = static_cast<Real>(p.y()) - (static_cast<Real>(o.y) + o.vy * tt);
    const Real edx = static_cast<Real>(v.x()) - o.vx;
    const Real edy = static_cast<Real>(v.y()) - o.vy;
    // Σ(t) (U5) and N(p_o + v_o t; τ, Σ) = exp(−½ eᵀΣ⁻¹e) / (2π √det Σ).
    const Real var = 0.5L * params.sigma_a * s * s;
    const Real a = o.cov_xx + var, b = o.cov_xy, c = o.cov_yy + var;
    const Real det = a * c - b * b;
    const Real q = (c * ex * ex - 2 * b * ex * ey + a * ey * ey) / det;
    const Real density =
        std::exp(-0.5L * q) / (2 * 3.141592653589793238462643383279503L * std::sqrt(det));
    // |J_acc| (U6): (2/s²)(e·ė)/‖e‖ − 4‖e‖/s³; at ‖e‖ = 0 its two-sided
    // limit in absolute value, (2/s²)‖ė‖.
    const Real ne = std::sqrt(ex * ex + ey * ey);
    Real jac;
    if (ne <= 1e-12L) {
      jac = 2 * std::sqrt(edx * edx + edy * edy) / (s * s);
    } else {
      jac = std::fabs(2 * (ex * edx + ey * edy) / (ne * s * s) - 4 * ne / (s * s * s));
    }
    Real weight = params.lambda_r;
    if (params.discount_time > 0) weight *= std::exp(-tt / static_cast<Real>(params.discount_time));
    return weight * density * jac;
  }
};

// Gauss–Kronrod 7–15 nodes and weights on [−1, 1] (QUADPACK qk15).
constexpr Real kXgk[8] = {
    0.991455371120812639206854697526329L, 0.949107912342758524526189684047851L,
    0.864864423359769072789712788640926L, 0.741531185599394439863864773280788L,
    0.586087235467691130294144845693013L, 0.405845151377397166906606412076961L,
    0.207784955007898467600689403773245L, 0.000000000000000000000000000000000L};
constexpr Real kWgk[8] = {
    0.022935322010529224963732008058970L, 0.063092092629978553290700663189204L,
    0.104790010322250183839876322541518L, 0.140653259715525918745189590510238L,
    0.169004726639267902826583426598550L, 0.190350578064785409913256402421014L,
    0.204432940075298892414161999234649L, 0.209482141084727828012999174891714L};
constexpr Real kWg[4] = {0.129484966168869693270611432679082L, 0.279705391489276667901467771423780L,
                         0.381830050505118944950369775488975L,
                         0.417959183673469387755102040816327L};

struct Panel {
  Real a, b, value, error;
  bool operator<(const Panel& other) const { return error < other.error; }
};

template <typename F>
Panel gauss_kronrod15(const F& f, Real a, Real b) {
  const Real centre = 0.5L * (a + b), half = 0.5L * (b - a);
  const Real fc = f(static_cast<double>(centre));
  Real kronrod = fc * kWgk[7];
  Real gauss = fc * kWg[3];
  for (int j = 0; j < 7; ++j) {
    const Real dx = half * kXgk[j];
    const Real sum = f(static_cast<double>(centre - dx)) + f(static_cast<double>(centre + dx));
    kronrod += kWgk[j] * sum;
    if (j % 2 == 1) gauss += kWg[j / 2] * sum;
  }
  return {a, b, kronrod * half, std::fabs((kronrod - gauss) * half)};
}

}  // namespace

void RecognizedUrgencyParams::validate() const {
  constexpr const char* kOwner = "RecognizedUrgencyParams";
  detail::require_positive(kOwner, "sigma_a", sigma_a);
  detail::require_non_negative(kOwner, "lambda_r", lambda_r);
  detail::require_non_negative(kOwner, "discount_time", discount_time);
  detail::require_positive(kOwner, "t_min", t_min);
  detail::require_finite(kOwner, "horizon_s", horizon_s);
  if (!(horizon_s > t_min)) {
    fail(std::string(kOwner) + ".horizon_s", "must be > t_min = " + std::to_string(t_min), horizon_s);
  }
  detail::require_range(kOwner, "rtol", rtol, 1e-13, 1e-2);
  detail::require_positive(kOwner, "atol", atol);
  detail::require_positive(kOwner, "peak_fraction", peak_fraction);
  detail::require_range(kOwner, "peak_fraction", peak_fraction, 0.0, 4.0);
  detail::require_positive(kOwner, "max_step", max_step);
}

double validate_recognized_urgency(const UniformBSpline& trajectory,
                                   std::span<const RecognizedObstacle> obstacles,
                                   const RecognizedUrgencyParams& params) {
  params.validate();
  if (trajectory.empty()) {
    throw InvalidArgument("trajectory: must not be empty (need >= 4 control points)");
  }
  const double duration = trajectory.duration();
  if (!(duration > params.t_min)) {
    fail("trajectory.duration",
         "must be > RecognizedUrgencyParams.t_min = " + std::to_string(params.t_min) + " s",
         duration);
  }
  for (std::size_t k = 0; k < obstacles.size(); ++k) check_obstacle(k, obstacles[k]);
  return std::min(params.horizon_s, duration);
}

double recognized_urgency_reference(const UniformBSpline& trajectory,
                                    const RecognizedObstacle& obstacle,
                                    const RecognizedUrgencyParams& params) {
  const double t_end = validate_recognized_urgency(trajectory, {&obstacle, 1}, params);
  const ReferenceIntegrand f{trajectory, obstacle, params};

  // Globally adaptive (QUADPACK QAG style): start from kInitialPanels equal
  // panels and bisect the panel with the largest |K15 − G7| until the summed
  // estimate is <= max(kRelTol·|U|, kAbsTol) (or the panel budget is spent).
  constexpr int kInitialPanels = 256;
  constexpr int kMaxPanels = 4096;  // ~300 suffice on the test scenes
  constexpr Real kRelTol = 1e-13L;
  constexpr Real kAbsTol = 1e-15L;  // far below the tolerance of RecognizedUrgency
  const Real a = params.t_min, b = t_end;
  std::vector<Panel> storage;
  storage.reserve(kMaxPanels + 2);
  std::priority_queue<Panel, std::vector<Panel>> queue(std::less<Panel>(), std::move(storage));
  Real value = 0, error = 0;
  for (int k = 0; k < kInitialPanels; ++k) {
    const Real lo = a + (b - a) * k / kInitialPanels;
    const Real hi = k + 1 == kInitialPanels ? b : a + (b - a) * (k + 1) / kInitialPanels;
    const Panel p = gauss_kronrod15(f, lo, hi);
    value += p.value;
    error += p.error;
    queue.push(p);
  }
  int panels = kInitialPanels;
  while (error > kRelTol * std::fabs(value) && error > kAbsTol && panels < kMaxPanels) {
    const Panel worst = queue.top();
    queue.pop();
    const Real mid = 0.5L * (worst.a + worst.b);
    if (!(mid > worst.a && mid < worst.b)) {  // panel at the resolution of t
      queue.push(worst);
      break;
    }
    const Panel left = gauss_kronrod15(f, worst.a, mid);
    const Panel right = gauss_kronrod15(f, mid, worst.b);
    value += left.value + right.value - worst.value;
    error += left.error + right.error - worst.error;
    queue.push(left);
    queue.push(right);
    ++panels;
  }
  // Re-sum the panels for a value free of the running-update rounding.
  Real total = 0;
  while (!queue.empty()) {
    total += queue.top().value;
    queue.pop();
  }
  return static_cast<double>(std::max<Real>(total, 0));
}

}  // namespace spot

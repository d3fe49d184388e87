// U_p of potential obstacles (include/spot/urgency.hpp, docs/model.md U1–U3):
// parameter and input validation, the fixed quadrature nodes (U3) and the
// workspace. The reference is potential_urgency_reference.cc, the Highway
// kernel potential_urgency_simd.cc, the adaptive quadrature
// potential_urgency_sundials.cc (docs/kernels.md, "Layout of a kernel").
#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include "kernels/urgency/potential_urgency_internal.hpp"
#include "spot/error.hpp"
#include "spot/urgency.hpp"

namespace spot {

void UrgencyParams::validate() const {
  detail::require_positive("UrgencyParams", "sigma_v", sigma_v);
  detail::require_positive("UrgencyParams", "t_min", t_min);
  detail::require_positive("UrgencyParams", "horizon_s", horizon_s);
  if (!(horizon_s > t_min)) {
    std::ostringstream os;
    os << "UrgencyParams.horizon_s: must be > t_min = " << t_min << " (got " << horizon_s << ")";
    throw InvalidArgument(os.str());
  }
  detail::require_non_negative("UrgencyParams", "discount_time", discount_time);
  detail::require_range("UrgencyParams", "nodes", nodes, 0, kMaxUrgencyNodes);
  detail::require_range("UrgencyParams", "cutoff_sigmas", cutoff_sigmas, 3.0, 10.0);
  detail::require_non_negative("UrgencyParams", "skip_threshold", skip_threshold);
}

double urgency_horizon(const UniformBSpline& trajectory, const UrgencyParams& params) {
  return std::min(params.horizon_s, trajectory.duration());
}

namespace urgency_detail {

double check_trajectory(const UniformBSpline& trajectory, const UrgencyParams& params) {
  params.validate();
  if (trajectory.empty()) throw InvalidArgument("trajectory: must not be empty");
  const double T = urgency_horizon(trajectory, params);
  if (!(T > params.t_min)) {
    std::ostringstream os;
    os << "UrgencyParams.t_min: must be < T = min(horizon_s, trajectory duration) = " << T
       << " (got " << params.t_min << ")";
    throw InvalidArgument(os.str());
  }
  return T;
}

double check_inputs(ConstGridView potential_belief, const UniformBSpline& trajectory,
                    const UrgencyParams& params, GridView out) {
  const double T = check_trajectory(trajectory, params);
  const GridGeometry& g = potential_belief.geometry();
  g.validate();
  if (potential_belief.empty() || potential_belief.data() == nullptr) {
    throw InvalidArgument("potential_belief: grid must not be empty");
  }
  if (potential_belief.stride() < g.nx) {
    throw InvalidArgument("potential_belief.stride: must be >= nx (got " +
                          std::to_string(potential_belief.stride()) + ")");
  }
  const GridGeometry& go = out.geometry();
  if (go.nx != g.nx || go.ny != g.ny || go.resolution != g.resolution ||
      go.origin_x != g.origin_x || go.origin_y != g.origin_y) {
    throw InvalidArgument("out: geometry must equal potential_belief's");
  }
  if (out.data() == nullptr || out.stride() < go.nx) {
    throw InvalidArgument("out.stride: must be >= nx with non-null data");
  }
  return T;
}

void fail_belief_value(int i, int j, float value) {
  std::ostringstream os;
  os << "potential_belief(" << i << ", " << j << "): must be finite and >= 0 (got " << value << ")";
  throw InvalidArgument(os.str());
}

void check_belief_values(ConstGridView potential_belief) {
  for (int j = 0; j < potential_belief.ny(); ++j) {
    const float* row = potential_belief.row(j);
    for (int i = 0; i < potential_belief.nx(); ++i) {
      if (!(row[i] >= 0.0f) || std::isinf(row[i])) fail_belief_value(i, j, row[i]);
    }
  }
}

double top_speed(const UniformBSpline& trajectory, double T) {
  const auto& q = trajectory.control_points();
  const double ts = trajectory.knot_span();
  // Segment k of [0, T] uses Q_k..Q_{k+3}, its velocity the differences
  // Q_{k+1} − Q_k .. Q_{k+3} − Q_{k+2}.
  const double segments = std::ceil(T / ts);
  const std::size_t last = std::min(q.size() - 1, static_cast<std::size_t>(segments) + 2);
  double v2 = 0.0;
  for (std::size_t k = 0; k < last; ++k) {
    const double dx = q[k + 1].x() - q[k].x(), dy = q[k + 1].y() - q[k].y();
    v2 = std::max(v2, dx * dx + dy * dy);
  }
  return std::sqrt(v2) / ts;
}

double discount(const UrgencyParams& params, double t) {
  return params.discount_time > 0 ? std::exp(-t / params.discount_time) : 1.0;
}

double integrand(double sigma_v, double t, double px, double py, double x, double y, double vx,
                 double vy) {
  const double dx = x - px, dy = y - py;  // τ − p
  const double d2 = dx * dx + dy * dy;
  const double d = std::sqrt(d2);
  double j_vel = -d / (t * t);
  if (d >= 1e-6) j_vel += (dx * vx + dy * vy) / (t * d);
  const double s = sigma_v * t;
  return std::exp(-d2 / (2 * s)) / (2 * std::numbers::pi * s) * std::abs(j_vel);
}

}  // namespace urgency_detail

namespace {

// Gauss–Legendre points and weights on [−1, 1] (kUrgencyGaussOrder = 4).
constexpr double kGaussX[4] = {-0.86113631159405257522, -0.33998104358485626480,
                               0.33998104358485626480, 0.86113631159405257522};
constexpr double kGaussW[4] = {0.34785484513745385737, 0.65214515486254614263,
                               0.65214515486254614263, 0.34785484513745385737};
static_assert(kUrgencyGaussOrder == 4);

// The grading of U3. Sub-intervals have width about
//   h(t) = min(kLogStep·t, kSpeedStep·sqrt(σ_v·t)/v_max):
// the first term resolves the Gaussian's own time scale (its covariance grows
// ∝ t), the second the time a point moving at v_max takes to cross one
// standard deviation sqrt(σ_v t). Breakpoints are equally spaced in
// φ(t) = ∫_{t_min}^{t} ds/h(s) and the automatic count is S = ceil(φ(T)).
// The steps were chosen with PotentialUrgency.DISABLED_NodeConvergenceTable
// (tests/urgency/potential_urgency_test.cpp) for a relative L1 error of about
// 3e-4 against the adaptive reference on the standard scenes.
constexpr double kLogStep = 0.6;
constexpr double kSpeedStep = 0.25;

struct Grading {
  double t_min, a, b;  // h(t) = min(a·t, b·sqrt(t))
  double tc;           // a·t = b·sqrt(t) at tc = (b/a)²
  double log_part;     // φ at max(t_min, tc)
  Grading(double t_min_in, double sigma_v, double v_max) : t_min(t_min_in) {
    a = kLogStep;
    b = v_max > 0 ? kSpeedStep * std::sqrt(sigma_v) / v_max : HUGE_VAL;
    tc = v_max > 0 ? (b / a) * (b / a) : HUGE_VAL;
    log_part = t_min < tc ? std::log(tc / t_min) / a : 0.0;
  }
  double phi(double t) const {
    if (t <= tc) return std::log(t / t_min) / a;
    const double t0 = std::max(t_min, tc);
    return log_part + 2 * (std::sqrt(t) - std::sqrt(t0)) / b;
  }
  double inverse(double y) const {
    if (t_min < tc && y <= log_part) return t_min * std::exp(a * y);
    const double s = std::sqrt(std::max(t_min, tc)) + b * (y - log_part) / 2;
    return s * s;
  }
};

}  // namespace

void urgency_nodes(const UniformBSpline& trajectory, const UrgencyParams& params,
                   UrgencyNodes& out) {
  const double T = urgency_detail::check_trajectory(trajectory, params);
  const Grading grading(params.t_min, params.sigma_v, urgency_detail::top_speed(trajectory, T));
  const double total = grading.phi(T);
  constexpr int kMaxSub = kMaxUrgencyNodes / kUrgencyGaussOrder;
  int sub = 0;
  if (params.nodes > 0) {
    sub = (params.nodes + kUrgencyGaussOrder - 1) / kUrgencyGaussOrder;
  } else {
    sub = static_cast<int>(std::clamp(std::ceil(total), 1.0, static_cast<double>(kMaxSub)));
  }
  out.t.resize(static_cast<std::size_t>(sub) * kUrgencyGaussOrder);
  out.weight.resize(out.t.size());
  out.t_begin = params.t_min;
  out.t_end = T;
  double a = params.t_min;
  for (int s = 0; s < sub; ++s) {
    const double b = s + 1 == sub ? T : grading.inverse(total * (s + 1) / sub);
    for (int q = 0; q < kUrgencyGaussOrder; ++q) {
      const std::size_t n = static_cast<std::size_t>(s) * kUrgencyGaussOrder + q;
      out.t[n] = 0.5 * (a + b) + 0.5 * (b - a) * kGaussX[q];
      out.weight[n] = 0.5 * (b - a) * kGaussW[q] * urgency_detail::discount(params, out.t[n]);
    }
    a = b;
  }
}

// The nodes and their samples are reserved for the most nodes urgency_nodes
// can place, so that no trajectory makes them grow later (issue #17 item 4).
PotentialUrgency::PotentialUrgency() : impl_(std::make_unique<Impl>()) {
  impl_->nodes.t.reserve(kMaxUrgencyNodes);
  impl_->nodes.weight.reserve(kMaxUrgencyNodes);
  TrajectorySamples& s = impl_->samples;
  for (std::vector<double>* v : {&s.t, &s.x, &s.y, &s.vx, &s.vy}) v->reserve(kMaxUrgencyNodes);
}
PotentialUrgency::~PotentialUrgency() = default;
PotentialUrgency::PotentialUrgency(PotentialUrgency&&) noexcept = default;
PotentialUrgency& PotentialUrgency::operator=(PotentialUrgency&&) noexcept = default;
const UrgencyNodes& PotentialUrgency::nodes() const { return impl_->nodes; }
const PotentialUrgencyStats& PotentialUrgency::stats() const { return impl_->stats; }

void potential_urgency(ConstGridView potential_belief, const UniformBSpline& trajectory,
                       const UrgencyParams& params, GridView out, PotentialUrgency& workspace) {
  urgency_detail::check_inputs(potential_belief, trajectory, params, out);
  PotentialUrgency::Impl& w = *workspace.impl_;
  urgency_nodes(trajectory, params, w.nodes);
  sample_xy(trajectory, w.nodes.t, w.samples);
  const GridGeometry& g = potential_belief.geometry();
  const int bad_row = urgency_detail::potential_urgency_fast(potential_belief, params, out, w);
  if (bad_row >= 0) {
    const int i = w.row_bad[bad_row];
    urgency_detail::fail_belief_value(i, bad_row, potential_belief.row(bad_row)[i]);
  }
  PotentialUrgencyStats& st = w.stats;
  st.nodes = static_cast<int>(w.nodes.size());
  st.cells = g.cells();
  st.cells_evaluated = 0;
  st.cell_node_evaluations = 0;
  for (int j = 0; j < g.ny; ++j) {
    st.cells_evaluated += w.row_cells[j];
    st.cell_node_evaluations += w.row_evals[j];
  }
}

}  // namespace spot

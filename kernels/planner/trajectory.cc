// Uniform cubic B-spline evaluation and xy sampling (include/spot/trajectory.hpp,
// docs/model.md T1).
#include "spot/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "spot/error.hpp"

namespace spot {
namespace {

void check_control_points(std::span<const Eigen::Vector3d> q, double ts) {
  if (q.size() < 4) {
    throw InvalidArgument("UniformBSpline.control_points: need at least 4 (got " +
                          std::to_string(q.size()) + ")");
  }
  detail::require_positive("UniformBSpline", "knot_span", ts);
  for (std::size_t k = 0; k < q.size(); ++k) {
    if (!q[k].allFinite()) {
      throw InvalidArgument("UniformBSpline.control_points[" + std::to_string(k) +
                            "]: must be finite");
    }
  }
}

}  // namespace

UniformBSpline::UniformBSpline(std::vector<Eigen::Vector3d> control_points, double knot_span) {
  check_control_points(control_points, knot_span);
  control_points_ = std::move(control_points);
  knot_span_ = knot_span;
}

void UniformBSpline::set_control_points(std::span<const Eigen::Vector3d> control_points,
                                        double knot_span) {
  check_control_points(control_points, knot_span);
  control_points_.assign(control_points.begin(), control_points.end());
  knot_span_ = knot_span;
}

double UniformBSpline::duration() const {
  return control_points_.size() < 4 ? 0.0 : (size() - 3) * knot_span_;
}

void UniformBSpline::locate(double t, int& segment, double& u) const {
  // NaN would survive std::clamp and make the cast below undefined.
  if (std::isnan(t)) throw InvalidArgument("UniformBSpline.t: must not be NaN");
  const int segments = size() - 3;
  const double s = std::clamp(t / knot_span_, 0.0, static_cast<double>(segments));
  segment = std::min(static_cast<int>(s), segments - 1);
  u = s - segment;
}

Eigen::Vector3d UniformBSpline::evaluate(double t, int derivative) const {
  if (control_points_.size() < 4) throw InvalidArgument("UniformBSpline: empty trajectory");
  int k = 0;
  double u = 0.0;
  locate(t, k, u);
  // Basis weights of Q_k..Q_{k+3}: the derivative of [1 u u² u³]·M (T1).
  double b[4];
  const double u2 = u * u, u3 = u2 * u;
  switch (derivative) {
    case 0:
      b[0] = (1 - 3 * u + 3 * u2 - u3) / 6;
      b[1] = (4 - 6 * u2 + 3 * u3) / 6;
      b[2] = (1 + 3 * u + 3 * u2 - 3 * u3) / 6;
      b[3] = u3 / 6;
      break;
    case 1:
      b[0] = (-3 + 6 * u - 3 * u2) / 6;
      b[1] = (-12 * u + 9 * u2) / 6;
      b[2] = (3 + 6 * u - 9 * u2) / 6;
      b[3] = 3 * u2 / 6;
      break;
    case 2:
      b[0] = (6 - 6 * u) / 6;
      b[1] = (-12 + 18 * u) / 6;
      b[2] = (6 - 18 * u) / 6;
      b[3] = 6 * u / 6;
      break;
    default:
      b[0] = -1;
      b[1] = 3;
      b[2] = -3;
      b[3] = 1;
      break;
  }
  const double scale = std::pow(knot_span_, -derivative);
  const Eigen::Vector3d p = b[0] * control_points_[k] + b[1] * control_points_[k + 1] +
                            b[2] * control_points_[k + 2] + b[3] * control_points_[k + 3];
  return scale * p;
}

Eigen::Vector3d UniformBSpline::position(double t) const { return evaluate(t, 0); }
Eigen::Vector3d UniformBSpline::velocity(double t) const { return evaluate(t, 1); }
Eigen::Vector3d UniformBSpline::acceleration(double t) const { return evaluate(t, 2); }
Eigen::Vector3d UniformBSpline::jerk(double t) const { return evaluate(t, 3); }

void TrajectorySamples::resize(std::size_t n) {
  t.resize(n);
  x.resize(n);
  y.resize(n);
  vx.resize(n);
  vy.resize(n);
}

void sample_xy(const UniformBSpline& trajectory, std::span<const double> times,
               TrajectorySamples& out) {
  if (trajectory.empty()) throw InvalidArgument("sample_xy: empty trajectory");
  for (std::size_t k = 0; k < times.size(); ++k) {
    if (!std::isfinite(times[k])) {
      throw InvalidArgument("sample_xy.times[" + std::to_string(k) + "]: must be finite");
    }
  }
  out.resize(times.size());
  for (std::size_t k = 0; k < times.size(); ++k) {
    const Eigen::Vector3d p = trajectory.position(times[k]);
    const Eigen::Vector3d v = trajectory.velocity(times[k]);
    out.t[k] = times[k];
    out.x[k] = p.x();
    out.y[k] = p.y();
    out.vx[k] = v.x();
    out.vy[k] = v.y();
  }
}

}  // namespace spot

// (O11) Escape manoeuvres (kernels/planner/escape.hpp).
#include "kernels/planner/escape.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "kernels/planner/seeds.hpp"
#include "spot/error.hpp"
#include "spot/optimizer.hpp"

namespace spot::planner {

namespace {

// One phase: the velocity moves from v0 toward v1 at rate a_max for at most
// `span` s. Returns the displacement after t (<= span) and the velocity then.
Eigen::Vector2d phase(const Eigen::Vector2d& v0, const Eigen::Vector2d& v1, double a_max, double t,
                      Eigen::Vector2d* v_end) {
  const Eigen::Vector2d dv = v1 - v0;
  const double change = dv.norm();
  const double reach = a_max > 0.0 ? change / a_max : 0.0;  // s to reach v1
  if (change <= 0.0 || t >= reach) {
    const double ta = std::min(t, reach);
    const Eigen::Vector2d a =
        change > 0.0 ? Eigen::Vector2d(dv * (a_max / change)) : Eigen::Vector2d::Zero();
    if (v_end) *v_end = v1;
    return v0 * ta + 0.5 * a * ta * ta + v1 * (t - ta);
  }
  const Eigen::Vector2d a = dv * (a_max / change);
  if (v_end) *v_end = v0 + a * t;
  return v0 * t + 0.5 * a * t * t;
}

}  // namespace

Eigen::Vector3d escape_position(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                const Eigen::Vector2d& v_target, double go_time, double a_max,
                                double t) {
  const Eigen::Vector2d v0 = v.head<2>();
  Eigen::Vector2d vg;
  const double t1 = std::clamp(t, 0.0, go_time);
  Eigen::Vector2d s = phase(v0, v_target, a_max, t1, &vg);
  if (t > go_time) s += phase(vg, Eigen::Vector2d::Zero(), a_max, t - go_time, nullptr);
  return {p.x() + s.x(), p.y() + s.y(), p.z()};
}

void escape_control_points(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                           const Eigen::Vector2d& v_target, double go_time, double a_max, double ts,
                           std::span<Eigen::Vector3d> out) {
  if (static_cast<int>(out.size()) < kMinControlPoints) {
    throw InvalidArgument("escape_control_points.out: need at least 7 control points");
  }
  start_control_points(p, v, Eigen::Vector3d::Zero(), ts, out.data());
  const Eigen::Vector3d q1 = out[1];
  for (int i = kFixedControlPoints; i < static_cast<int>(out.size()); ++i) {
    out[i] = q1 + (escape_position(p, v, v_target, go_time, a_max, (i - 1) * ts) - p);
  }
}

Eigen::Vector2d escape_target(int k, int directions, double v_max) {
  const double speed = k < directions ? v_max : 0.5 * v_max;
  const double angle = 2.0 * std::numbers::pi * (k % directions) / directions;
  return {speed * std::cos(angle), speed * std::sin(angle)};
}

bool escape_better(const EscapeScore& a, const EscapeScore& b, double enough) {
  const bool a_clear = a.static_clearance >= 0.0, b_clear = b.static_clearance >= 0.0;
  if (a_clear != b_clear) return a_clear;
  const double da = std::min(a.dynamic_clearance, enough);
  const double db = std::min(b.dynamic_clearance, enough);
  if (da != db) return da > db;
  return a.progress > b.progress;
}

}  // namespace spot::planner

// The dense safety check (kernels/planner/safety.hpp, docs/model.md O5).
#include "kernels/planner/safety.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "spot/distance_field.hpp"

namespace spot::planner {

namespace {
constexpr double kTimeEpsilon = 1e-9;  // s: the last sample at t_end despite rounding
}  // namespace

SafetyParams safety_params(const PlannerParams& p) {
  SafetyParams s;
  s.fraction = p.safety_fraction;
  s.margin = p.safety_margin;
  s.start_slack = p.safety_start_slack;
  s.dynamic_margin = p.dynamic_margin;
  s.uav_radius = p.optimizer.uav_radius;
  s.growth = p.optimizer.obstacle_growth;
  s.dt = p.safety_dt;
  s.max_samples = p.safety_max_samples;
  return s;
}

Safety check_safety(const UniformBSpline& traj, double t_from, const DistanceField& distance,
                    std::span<const RecognizedObstacle> obstacles, const SafetyParams& params) {
  const double t_end = t_from + params.fraction * std::max(0.0, traj.duration() - t_from);
  const double inf = std::numeric_limits<double>::infinity();
  Safety r{inf, inf, -1.0};
  const Eigen::Vector3d p0 = traj.position(t_from);
  const double margin =
      std::min(params.margin, distance.distance(p0.x(), p0.y()) - params.start_slack);
  const double step = std::max(params.dt, (t_end - t_from) / params.max_samples);
  for (double t = t_from; t <= t_end + kTimeEpsilon; t += step) {
    const Eigen::Vector3d p = traj.position(t);
    const double d = distance.distance(p.x(), p.y()) - margin;
    r.static_clearance = std::min(r.static_clearance, d);
    const double dt = t - t_from;  // obstacles are predicted from now
    const double reach = params.uav_radius + params.dynamic_margin;
    for (const RecognizedObstacle& o : obstacles) {
      const double dx = p.x() - (o.x + o.vx * dt), dy = p.y() - (o.y + o.vy * dt);
      const double grown = reach + params.growth * (o.age_s + dt);
      r.dynamic_clearance = std::min(r.dynamic_clearance, std::hypot(dx, dy) - o.radius - grown);
    }
    if (r.failure < 0.0 && (r.static_clearance < 0.0 || r.dynamic_clearance < 0.0)) r.failure = t;
  }
  return r;
}

}  // namespace spot::planner

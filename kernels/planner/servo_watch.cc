// (F2) The camera servo watch (kernels/planner/servo_watch.hpp).
#include "kernels/planner/servo_watch.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "spot/angle.hpp"
#include "spot/error.hpp"

namespace spot {

void ServoWatchParams::validate() const {
  const char* o = "PlannerParams.servo_watch";
  detail::require_range(o, "tolerance", tolerance, 0.0, std::numbers::pi);
  detail::require_range(o, "hold", hold, 0.0, 1e3);
  detail::require_range(o, "observed_horizon", observed_horizon, 0.0, 60.0);
  detail::require_range(o, "observed_level", observed_level, 0.0, 1.0);
  detail::require_positive(o, "observed_level", observed_level);
}

}  // namespace spot

namespace spot::planner {

bool ServoWatch::update(double time, double measured_yaw) {
  if (params_.tolerance <= 0.0) return false;
  if (has_last_ && has_target_) {
    const double step = servo_rate_ * std::max(0.0, time - last_time_);
    const double predicted = last_yaw_ + std::clamp(wrap_angle(target_ - last_yaw_), -step, step);
    if (std::abs(wrap_angle(measured_yaw - predicted)) > params_.tolerance) {
      last_excess_ = time;
      any_excess_ = true;
    }
  }
  has_last_ = true;
  last_time_ = time;
  last_yaw_ = measured_yaw;
  degraded_ = any_excess_ && time - last_excess_ <= params_.hold;
  return degraded_;
}

void ServoWatch::commanded(double target) {
  target_ = target;
  has_target_ = true;
}

double first_unobserved_time(const UniformBSpline& trajectory, double t_from, double horizon,
                             double dt, ConstGridView belief, float level, double skip_radius) {
  const double t_end = std::min(trajectory.duration(), t_from + horizon);
  const GridGeometry& g = belief.geometry();
  const Eigen::Vector3d first = trajectory.position(std::min(t_from, t_end));
  for (int k = 0;; ++k) {
    const double t = std::min(t_from + k * dt, t_end);
    const Eigen::Vector3d p = trajectory.position(t);
    if ((p - first).head<2>().norm() > skip_radius) {
      const int i = g.cell_x(p.x()), j = g.cell_y(p.y());
      if (!g.contains(i, j) || belief(i, j) >= level) return t;
    }
    if (t >= t_end) return -1.0;
  }
}

}  // namespace spot::planner

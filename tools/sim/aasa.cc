// The AASA baseline's camera policy (tools/sim/aasa.hpp).
#include "tools/sim/aasa.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "spot/angle.hpp"
#include "spot/error.hpp"

namespace spot::sim {
AasaPolicy::AasaPolicy(const AasaParams& params) : params_(params) {
  if (params.sectors < 4 || params.sectors > 64)
    throw InvalidArgument("AasaParams.sectors: must be in [4, 64]");
  if (!(params.staleness_range > 0.0))
    throw InvalidArgument("AasaParams.staleness_range: must be > 0");
  if (!(params.max_turn > 0.0)) throw InvalidArgument("AasaParams.max_turn: must be > 0");
  staleness_.fill(1.0);  // nothing seen yet
}

void AasaPolicy::observe(double dt, double speed, double camera_yaw) {
  const double half = 0.5 * params_.hfov_deg * std::numbers::pi / 180.0;
  const double width = 2.0 * std::numbers::pi / params_.sectors;
  for (int k = 0; k < params_.sectors; ++k) {
    double& s = staleness_[static_cast<std::size_t>(k)];
    if (std::abs(wrap_angle((k + 0.5) * width - camera_yaw)) <= half) {
      s = 0.0;
    } else {
      s = std::min(1.0, s + speed * dt / params_.staleness_range);
    }
  }
}

double AasaPolicy::decide(const Eigen::Vector2d& position, const Eigen::Vector2d& velocity,
                          const Eigen::Vector2d& planned_direction, double camera_yaw,
                          std::span<const RecognizedObstacle> obstacles) const {
  const double half = 0.5 * params_.hfov_deg * std::numbers::pi / 180.0;
  const double width = 2.0 * std::numbers::pi / params_.sectors;
  const double speed = velocity.norm();
  const double velocity_yaw = speed > 0.05 ? std::atan2(velocity.y(), velocity.x()) : camera_yaw;
  const double planned_yaw = planned_direction.norm() > 1e-6
                                 ? std::atan2(planned_direction.y(), planned_direction.x())
                                 : velocity_yaw;
  // Candidate head yaws every degree (the sectors only keep the staleness).
  double best = -1e300, best_yaw = camera_yaw;
  for (int c = 0; c < 360; ++c) {
    const double yaw = wrap_angle(c * std::numbers::pi / 180.0);
    double score =
        params_.weight_velocity * std::max(0.0, std::cos(yaw - velocity_yaw)) +
        params_.weight_planned * std::max(0.0, std::cos(yaw - planned_yaw)) +
        params_.weight_change * std::abs(wrap_angle(yaw - camera_yaw)) / std::numbers::pi;
    for (const RecognizedObstacle& o : obstacles) {
      const Eigen::Vector2d d(o.x - position.x(), o.y - position.y());
      const double r = d.norm();
      if (r > params_.obstacle_range || r < 1e-6) continue;
      const double closeness = 1.0 - r / params_.obstacle_range;
      if (std::abs(wrap_angle(std::atan2(d.y(), d.x()) - yaw)) <= half)
        score += params_.weight_obstacles * closeness;
    }
    double stale = 0.0;
    int seen = 0;
    for (int k = 0; k < params_.sectors; ++k) {
      if (std::abs(wrap_angle((k + 0.5) * width - yaw)) <= half) {
        stale += staleness_[static_cast<std::size_t>(k)];
        ++seen;
      }
    }
    if (seen > 0) score += params_.weight_staleness * stale / seen;
    if (score > best) {
      best = score;
      best_yaw = yaw;
    }
  }
  const double turn =
      std::clamp(wrap_angle(best_yaw - camera_yaw), -params_.max_turn, params_.max_turn);
  return wrap_angle(camera_yaw + turn);
}

}  // namespace spot::sim

// The AASA baseline's camera policy (tools/sim/aasa.hpp).
#include "tools/sim/aasa.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "spot/error.hpp"

namespace spot::sim {
namespace {

// Not spot::wrap_angle (include/spot/angle.hpp), on purpose: the two are not
// bit-identical (tried 2026-12-24: wrap_angle here moves the pinned output).
// std::remainder(a, 2π) is exact: for |a| < π it returns a itself, and π
// stays π. wrap_angle computes fmod(a + π, 2π) − π, whose a + π and − π each
// round: 0.1 → 0.10000000000000009, π → −π, and about 7 in 10 of the values
// in (−2π, 2π) sampled log-uniformly differ in the last bit(s) — exactly the
// yaws and yaw differences wrapped here. One function cannot match both: the
// planner (kernels/planner, digest-pinned) sees the same kind of inputs
// through wrap_angle. Swapping it in trial.cc fails the bit-identical Golden
// trial, in aasa.cc the pinned digest (tests/sim/golden): unify only with a
// re-pin.
double wrap(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

}  // namespace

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
    if (std::abs(wrap((k + 0.5) * width - camera_yaw)) <= half) {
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
    const double yaw = wrap(c * std::numbers::pi / 180.0);
    double score = params_.weight_velocity * std::max(0.0, std::cos(yaw - velocity_yaw)) +
                   params_.weight_planned * std::max(0.0, std::cos(yaw - planned_yaw)) +
                   params_.weight_change * std::abs(wrap(yaw - camera_yaw)) / std::numbers::pi;
    for (const RecognizedObstacle& o : obstacles) {
      const Eigen::Vector2d d(o.x - position.x(), o.y - position.y());
      const double r = d.norm();
      if (r > params_.obstacle_range || r < 1e-6) continue;
      const double closeness = 1.0 - r / params_.obstacle_range;
      if (std::abs(wrap(std::atan2(d.y(), d.x()) - yaw)) <= half)
        score += params_.weight_obstacles * closeness;
    }
    double stale = 0.0;
    int seen = 0;
    for (int k = 0; k < params_.sectors; ++k) {
      if (std::abs(wrap((k + 0.5) * width - yaw)) <= half) {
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
  const double turn = std::clamp(wrap(best_yaw - camera_yaw), -params_.max_turn, params_.max_turn);
  return wrap(camera_yaw + turn);
}

}  // namespace spot::sim

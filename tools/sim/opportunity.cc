// The opportunity bound's detection test (tools/sim/opportunity.hpp).
#include "tools/sim/opportunity.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace spot::sim {

int OpportunityProbe::hits(const SimWorld& world, const CameraPose3D& camera,
                           const DepthIntrinsics& camera_intrinsics, std::size_t obstacle,
                           const Eigen::Vector2d& centre, double radius, double range_min,
                           double range_max) {
  const Eigen::Vector2d to = centre - Eigen::Vector2d(camera.x, camera.y);
  const double d = to.norm();
  if (d > range_max + radius) return 0;
  // Half the angle the disk subtends, with 5 cm to spare for the
  // tessellation, at most 60° (closer than 0.4 m the UAV is colliding).
  const double half = std::min(std::asin(std::min(1.0, (radius + 0.05) / std::max(d, 1e-3))),
                               std::numbers::pi / 3.0);
  intrinsics_ = camera_intrinsics;
  intrinsics_.width = 2 * static_cast<int>(std::ceil(camera_intrinsics.fx * std::tan(half))) + 2;
  intrinsics_.cx = 0.5 * intrinsics_.width;
  CameraPose3D pose = camera;
  pose.yaw = std::atan2(to.y(), to.x());
  world.render(pose, intrinsics_, range_min, range_max, render_);
  return render_.dynamic_hits[obstacle];
}

}  // namespace spot::sim

// The opportunity bound's detection test (docs/simulator.md, "Opportunity
// bound"; SPEC §8): could a pedestrian have been detected from where the
// camera was, with the camera's own detection rule (>= min_hits depth pixels
// on it within range, occluded by the true world and the other pedestrians)
// but a 360° horizontal field of view?
#pragma once

#include <cstddef>

#include <Eigen/Core>

#include "spot/visibility.hpp"
#include "tools/sim/world.hpp"

namespace spot::sim {

// A pinhole camera with the real camera's focal length and rows, turned
// toward the pedestrian and just wide enough for every ray that can hit it.
// Those are the only rays of a 360° cast at the camera's pixel density that
// matter (no other ray can hit the pedestrian), so its hit count is what a
// 360° camera would count. Keeps its image buffer between calls.
class OpportunityProbe {
 public:
  // Pixels of `camera_intrinsics`' density that hit dynamic obstacle
  // `obstacle` (centre `centre`, radius `radius`) within [range_min,
  // range_max] from `camera`, in a 360° cast. 0 when its centre is beyond
  // range_max + radius horizontally (no ray can reach it).
  int hits(const SimWorld& world, const CameraPose3D& camera,
           const DepthIntrinsics& camera_intrinsics, std::size_t obstacle,
           const Eigen::Vector2d& centre, double radius, double range_min, double range_max);

 private:
  DepthIntrinsics intrinsics_;
  DepthRender render_;
};

}  // namespace spot::sim

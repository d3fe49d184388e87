// The simulator's true world in Embree (SPEC §4): static boxes and cylinders
// committed once, dynamic cylinders (pedestrians) as instances whose
// transforms are updated every step; a depth camera rendered by ray casting
// in 16-ray packets; analytic clearance and swept-disk collision.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "spot/visibility.hpp"
#include "tools/sim/scenario.hpp"

namespace spot::sim {

struct DepthRender {
  int width = 0, height = 0;
  std::vector<float> depth;                // width × height, z-depth in m; 0 = no return in range
  std::vector<std::uint8_t> dynamic_mask;  // 1 where the pixel's hit is a dynamic obstacle
  std::vector<int> dynamic_hits;           // per dynamic obstacle: pixels that hit it within range
  std::vector<Eigen::Vector3d> hit_sum;    // per dynamic obstacle: sum of its hit points (world)
};

class SimWorld {
 public:
  // Builds the Embree device (threads=1) and scene. Cylinders are
  // tessellated (circumscribed, `sides` segments, sides in [3, 4096]); the
  // dynamic obstacles start at their first waypoint. Throws
  // spot::InvalidArgument for bad sides, a box with min > max, non-finite or
  // negative sizes (zero for dynamic obstacles).
  explicit SimWorld(const Scenario& scenario, int sides = 48);
  ~SimWorld();
  SimWorld(const SimWorld&) = delete;
  SimWorld& operator=(const SimWorld&) = delete;

  // Moves the dynamic obstacles (one position per DynamicSpec, same order)
  // and recommits the scene. Throws spot::InvalidArgument for a wrong count
  // or a non-finite position.
  void set_dynamic_positions(std::span<const Eigen::Vector2d> positions);
  std::span<const Eigen::Vector2d> dynamic_positions() const;

  // Renders the depth image of a camera at `pose` (optical axis horizontal
  // along pose.yaw) with returns in [range_min, range_max] (Euclidean
  // distance along the ray; a surface nearer than range_min gives no return
  // and is not seen through); `out` is resized only when the image size or the
  // obstacle count changes. Pixel conventions as tools::BoxWorld::render:
  // pixel (u, v) is the ray through (u + 0.5, v + 0.5), camera x right, y
  // down, depth = z-depth along the optical axis. Single threaded (trials run
  // in parallel). Throws spot::InvalidArgument for bad intrinsics, a
  // non-finite pose, or not 0 <= range_min < range_max < inf.
  void render(const CameraPose3D& pose, const DepthIntrinsics& intrinsics, double range_min,
              double range_max, DepthRender& out) const;

  // Clearances are analytic in 2-D: every box and cylinder counts by its
  // footprint whatever its z-range (a box lower than the flight height is
  // still an obstacle), cylinders by their true (not tessellated) radius.
  // Inside a footprint the distance is minus the depth to its boundary.
  //
  // Smallest distance from the UAV disk (centre p, radius r) to any static
  // footprint (negative when overlapping; +inf in an empty world).
  double static_clearance(const Eigen::Vector2d& p, double r) const;
  // Same to dynamic obstacle i at its current position.
  double dynamic_clearance(std::size_t i, const Eigen::Vector2d& p, double r) const;
  // Swept-disk test of the segment p0 → p1 against the static footprints and
  // the dynamic obstacles at their current positions: the exact minimum of
  // the point clearance over the segment (negative = collision), so a thin
  // wall between two clear endpoints is not tunnelled through.
  double swept_clearance(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, double r) const;

  const Scenario& scenario() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spot::sim

// A small 2.5-D world of upright boxes and cylinders with a pinhole depth
// renderer by analytic ray casting — for the planner example and tests, which
// run without the Embree simulator. Dynamic cylinders (pedestrians) are
// rendered too and reported in a per-pixel mask.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "spot/grid.hpp"
#include "spot/visibility.hpp"

namespace spot::tools {

struct WorldBox {
  double x0, y0, x1, y1;      // m, footprint
  double z0 = 0.0, z1 = 3.0;  // m
};

struct WorldCylinder {
  double x, y, radius;
  double z0 = 0.0, z1 = 1.8;
};

struct DepthFrameBuffers {
  std::vector<float> depth;                // width × height, z-depth in m (0 = no return)
  std::vector<std::uint8_t> dynamic_mask;  // 1 where the nearest hit is a dynamic cylinder
  std::vector<int> dynamic_hits;           // per dynamic cylinder: pixels that hit it
  std::vector<double> hit_sum_x,
      hit_sum_y;  // per dynamic cylinder: sum of hit points (for centroids)
};

class BoxWorld {
 public:
  std::vector<WorldBox> boxes;
  std::vector<WorldCylinder> statics;   // static cylinders (trees)
  std::vector<WorldCylinder> dynamics;  // moving cylinders, positions set by the caller

  // Distance along the ray (origin o, unit direction d, 3-D) to the first hit,
  // +inf if none within max_range; *dynamic_index = index of the dynamic
  // cylinder hit, or −1.
  double cast(const double o[3], const double d[3], double max_range, int* dynamic_index) const;

  // Renders a depth image from `camera` (optical axis horizontal along yaw).
  void render(const CameraPose3D& camera, const DepthIntrinsics& intrinsics, double max_range,
              DepthFrameBuffers& out) const;

  // 1 in cells whose centre is inside a static box or cylinder footprint.
  void rasterize_static(GridView occupancy) const;

  // Clearance of a disk of radius r at (x, y) to every footprint (negative
  // when overlapping), static and dynamic.
  double clearance(double x, double y, double r) const;
};

// Intrinsics of a camera with the given horizontal FoV and image size
// (square pixels, principal point at the centre).
DepthIntrinsics intrinsics_for_hfov(double hfov_deg, int width, int height);

}  // namespace spot::tools

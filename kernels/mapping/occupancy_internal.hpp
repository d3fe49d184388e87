// Internal to kernels/mapping/occupancy*.cc: what the public members
// (occupancy.cc), the references (occupancy_reference.cc) and the fast
// integration and inflation (occupancy_simd.cc) share: the input checks, R²
// of (M3), one image column's ray of (M2), and OccupancyMap's per-cell frame
// marks (inline, so that both integrations' loops keep them inlined).
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "spot/occupancy.hpp"

namespace spot::occupancy_detail {

// Maps smaller than this inflate on one thread (an OpenMP region costs ~3 µs).
inline constexpr std::int64_t kParallelMinCells = 16384;

// Throws InvalidArgument naming the field (prefixed with `function`):
// intrinsics valid, depth non-null, row_stride >= intrinsics.width, pose
// finite.
void validate_frame(const char* function, const float* depth, int row_stride,
                    const DepthIntrinsics& intrinsics, const CameraPose3D& pose);

// Throws InvalidArgument naming `out`'s field (prefixed with `function`):
// nx and ny equal to the map's g, data non-null and stride >= nx unless empty.
void validate_output(const char* function, GridView out, const GridGeometry& g);

// R² of (M3) in cells²: (inflation_radius / res)², capped at
// (2·kMaxGridSide)², which already covers every offset within a grid.
std::int64_t inflation_r2(const OccupancyParams& p, double res);

// One image column's horizontal ray: x_n, k = sqrt(1 + x_n²) and the unit
// direction (f + x_n·s)/k with f = (cos yaw, sin yaw), s = (sin yaw, −cos yaw)
// (M2). Shared by both integrations.
struct ColumnRay {
  double k = 1.0, dir_x = 0.0, dir_y = 0.0;
};
inline ColumnRay column_ray(const DepthIntrinsics& in, double cos_yaw, double sin_yaw, int u) {
  const double xn = (u + 0.5 - in.cx) / in.fx;
  const double fx = cos_yaw, fy = sin_yaw;
  const double sx = fy, sy = -fx;
  ColumnRay c;
  c.k = std::sqrt(1.0 + xn * xn);
  c.dir_x = (fx + xn * sx) / c.k;
  c.dir_y = (fy + xn * sy) / c.k;
  return c;
}

}  // namespace spot::occupancy_detail

namespace spot {

// Frame marks of OccupancyMap (M1), used by both integrations: a miss counts
// once per frame per cell, a hit overrides a miss.
inline void OccupancyMap::mark_miss(int cell) {
  if (state_[cell] == kUntouched) {
    state_[cell] = kMissed;
    touched_.push_back(cell);
  }
}

inline void OccupancyMap::mark_hit(int cell) {
  if (state_[cell] == kUntouched) touched_.push_back(cell);
  state_[cell] = kHit;
}

}  // namespace spot

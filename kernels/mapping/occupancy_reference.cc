// The references of the occupancy map (include/spot/occupancy.hpp,
// docs/model.md (M2), (M3)): the depth integration one ray per pixel and the
// inflation cell by cell over the disk of R² cells², the definitions the fast
// members (occupancy_simd.cc) are compared against.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "kernels/mapping/occupancy_internal.hpp"
#include "kernels/mapping/ray_traversal.hpp"
#include "spot/occupancy.hpp"

namespace spot {

namespace {

using occupancy_detail::column_ray;
using occupancy_detail::ColumnRay;
using occupancy_detail::inflation_r2;
using occupancy_detail::validate_frame;
using occupancy_detail::validate_output;

constexpr double kInf = std::numeric_limits<double>::infinity();

// The height band and range of (M2), copied out of the params (locals the
// compiler can keep in registers across the stores of the pixel loop).
struct Band {
  double z_min, z_max, max_range;
};

// The pixel's ray length L and whether it ends in a hit (M2); false when the
// pixel does not count (invalid depth or outside the height band).
inline bool pixel_ray(float depth, double t, double k, double pose_z, const Band& band,
                      double* length, bool* hit) {
  const double z = depth;
  // 0, negative, NaN, +inf: no return, no information (nothing is carved:
  // a missing return proves no cell free).
  if (!(z > 0.0 && z < kInf)) return false;
  const double height = pose_z - t * z;
  if (!(height >= band.z_min && height <= band.z_max)) return false;
  const double r = z * k;
  *hit = r <= band.max_range;
  *length = *hit ? r : band.max_range;
  return true;
}

}  // namespace

void OccupancyMap::integrate_depth_reference(const float* depth, int row_stride,
                                             const DepthIntrinsics& intrinsics,
                                             const CameraPose3D& pose,
                                             const std::uint8_t* exclude_mask) {
  validate_frame("OccupancyMap::integrate_depth_reference", depth, row_stride, intrinsics, pose);
  const GridGeometry& g = log_odds_.geometry();
  if (g.nx == 0 || g.ny == 0) return;
  const Band band{params_.z_min, params_.z_max, params_.max_range};
  begin_frame();
  for (int v = 0; v < intrinsics.height; ++v) {
    const double t = (v + 0.5 - intrinsics.cy) / intrinsics.fy;
    for (int u = 0; u < intrinsics.width; ++u) {
      const std::size_t pixel = static_cast<std::size_t>(v) * intrinsics.width + u;
      if (exclude_mask != nullptr && exclude_mask[pixel] != 0) continue;
      const ColumnRay c = column_ray(intrinsics, std::cos(pose.yaw), std::sin(pose.yaw), u);
      double length;
      bool hit;
      if (!pixel_ray(depth[static_cast<std::size_t>(v) * row_stride + u], t, c.k, pose.z, band,
                     &length, &hit)) {
        continue;
      }
      double t_enter;
      const int n = detail::traverse_ray(g, log_odds_.stride(), pose.x, pose.y, c.dir_x, c.dir_y,
                                         length, ray_cells_.data(), ray_exit_.data(), &t_enter);
      if (n == 0) continue;
      for (int m = 0; m + 1 < n; ++m) mark_miss(ray_cells_[m]);
      if (hit && ray_exit_[n - 1] >= length) {
        mark_hit(ray_cells_[n - 1]);
      } else {
        mark_miss(ray_cells_[n - 1]);
      }
    }
  }
  end_frame();
}

void OccupancyMap::inflate_reference(GridView inflated) const {
  validate_output("OccupancyMap::inflate_reference", inflated, geometry());
  const std::int64_t r2 = inflation_r2(params_, geometry().resolution);
  const int r = inflation_cells_;
  for (int j = 0; j < inflated.ny(); ++j) {
    for (int i = 0; i < inflated.nx(); ++i) {
      bool any = false;
      for (int dj = -r; dj <= r && !any; ++dj) {
        for (int di = -r; di <= r && !any; ++di) {
          if (static_cast<std::int64_t>(di) * di + static_cast<std::int64_t>(dj) * dj > r2) {
            continue;
          }
          any = is_occupied(i + di, j + dj);
        }
      }
      inflated(i, j) = any ? 1.0f : 0.0f;
    }
  }
}

}  // namespace spot

// Depth image → per-azimuth returns, the definition
// (include/spot/visibility.hpp, docs/model.md V1): per pixel in double, the
// point's height, azimuth bin and distance, the nearest per bin. Plain C++.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include "kernels/visibility/depth_returns_internal.hpp"
#include "spot/visibility.hpp"

namespace spot {
namespace {

using visibility_detail::kPi;
constexpr float kInf = std::numeric_limits<float>::infinity();

// Bin of relative azimuth phi (rad, counter-clockwise from the yaw), or −1
// outside [−hfov/2, hfov/2).
int azimuth_bin(double phi, double hfov, double bin_width, int bins) {
  const double b = std::floor((phi + 0.5 * hfov) / bin_width);
  return b >= 0.0 && b < bins ? static_cast<int>(b) : -1;
}

}  // namespace

void depth_to_azimuth_returns_reference(const float* depth, int row_stride,
                                        const DepthIntrinsics& intrinsics, const CameraPose3D& pose,
                                        double z_min, double z_max, const FovParams& fov,
                                        std::span<float> ranges) {
  visibility_detail::validate_depth_inputs("depth_to_azimuth_returns_reference", depth, row_stride,
                                           intrinsics, pose, z_min, z_max, fov, ranges);
  std::fill(ranges.begin(), ranges.end(), kInf);
  const int bins = static_cast<int>(ranges.size());
  const double hfov = fov.hfov_deg * kPi / 180.0;
  const double bin_width = hfov / bins;
  for (int v = 0; v < intrinsics.height; ++v) {
    const float* row = depth + static_cast<std::ptrdiff_t>(v) * row_stride;
    const double t = (v + 0.5 - intrinsics.cy) / intrinsics.fy;
    for (int u = 0; u < intrinsics.width; ++u) {
      const double z = row[u];
      if (!(z > 0.0) || !std::isfinite(z)) continue;
      const double x_c = (u + 0.5 - intrinsics.cx) / intrinsics.fx * z;
      const double height = pose.z - t * z;
      if (!(height >= z_min && height <= z_max)) continue;
      const int b = azimuth_bin(std::atan2(-x_c, z), hfov, bin_width, bins);
      if (b < 0) continue;
      const auto dist = static_cast<float>(std::sqrt(z * z + x_c * x_c));
      ranges[b] = std::min(ranges[b], dist);
    }
  }
}

}  // namespace spot

// Depth image → per-azimuth returns (include/spot/visibility.hpp,
// docs/model.md V1): the public entry — validation of the intrinsics and the
// inputs, each failure naming its field — and the call into the factored
// kernel (depth_returns_simd.cc); the definition is depth_returns_reference.cc.
#include <cmath>
#include <cstddef>
#include <sstream>

#include "kernels/visibility/depth_returns_internal.hpp"
#include "spot/error.hpp"
#include "spot/visibility.hpp"

namespace spot {
namespace {

using detail::fail;

}  // namespace

namespace visibility_detail {

void validate_depth_inputs(const char* function, const float* depth, int row_stride,
                           const DepthIntrinsics& intrinsics, const CameraPose3D& pose,
                           double z_min, double z_max, const FovParams& fov,
                           std::span<float> ranges) {
  intrinsics.validate();
  fov.validate();
  if (depth == nullptr) fail(function, "depth", "must not be null", 0.0);
  if (row_stride < intrinsics.width) {
    fail(function, "row_stride", "must be >= intrinsics.width", row_stride);
  }
  detail::require_finite("CameraPose3D", "x", pose.x);
  detail::require_finite("CameraPose3D", "y", pose.y);
  detail::require_finite("CameraPose3D", "z", pose.z);
  detail::require_finite("CameraPose3D", "yaw", pose.yaw);
  detail::require_finite(function, "z_min", z_min);
  if (!(std::isfinite(z_max) && z_max >= z_min)) {
    fail(function, "z_max", "must be finite and >= z_min", z_max);
  }
  const auto n = static_cast<double>(ranges.size());
  if (ranges.empty() || ranges.size() > static_cast<std::size_t>(kMaxAzimuthBins)) {
    std::ostringstream rule;
    rule << "size() must be in [1, " << kMaxAzimuthBins << "]";
    fail(function, "ranges", rule.str().c_str(), n);
  }
  if (!(fov.hfov_deg * kPi / 180.0 / n >= kMinAzimuthBinWidth)) {
    fail(function, "ranges", "size() must leave bins of hfov/size() >= 1e-9 rad", n);
  }
}

}  // namespace visibility_detail

void DepthIntrinsics::validate() const {
  detail::require_range("DepthIntrinsics", "width", width, 1, 65536);
  detail::require_range("DepthIntrinsics", "height", height, 1, 65536);
  detail::require_positive("DepthIntrinsics", "fx", fx);
  detail::require_positive("DepthIntrinsics", "fy", fy);
  detail::require_finite("DepthIntrinsics", "cx", cx);
  detail::require_finite("DepthIntrinsics", "cy", cy);
}

void depth_to_azimuth_returns(const float* depth, int row_stride, const DepthIntrinsics& intrinsics,
                              const CameraPose3D& pose, double z_min, double z_max,
                              const FovParams& fov, std::span<float> ranges) {
  visibility_detail::validate_depth_inputs("depth_to_azimuth_returns", depth, row_stride,
                                           intrinsics, pose, z_min, z_max, fov, ranges);
  visibility_detail::depth_returns_fast(depth, row_stride, intrinsics, pose, z_min, z_max, fov,
                                        ranges);
}

}  // namespace spot

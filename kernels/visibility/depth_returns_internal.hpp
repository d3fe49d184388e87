// Internal to kernels/visibility/depth_returns*.cc: the input checks shared by
// the public entry (depth_returns.cc) and the reference
// (depth_returns_reference.cc), and the fast body's entry
// (depth_returns_simd.cc, dispatched per SIMD target).
#pragma once

#include <span>

#include "spot/visibility.hpp"

namespace spot::visibility_detail {

inline constexpr double kPi = 3.14159265358979323846;

// Throws InvalidArgument naming the field (prefixed with `function`):
// intrinsics and fov valid, depth non-null, row_stride >= width, pose finite,
// z_min finite, z_max finite >= z_min, 1 <= ranges.size() <= kMaxAzimuthBins
// with bins of at least kMinAzimuthBinWidth.
void validate_depth_inputs(const char* function, const float* depth, int row_stride,
                           const DepthIntrinsics& intrinsics, const CameraPose3D& pose,
                           double z_min, double z_max, const FovParams& fov,
                           std::span<float> ranges);

// (V1) by the factored kernel on checked inputs: per-column factors and bins,
// per-row depth bands, per-column minima on the best SIMD target, folded into
// `ranges` (+inf where no return).
void depth_returns_fast(const float* depth, int row_stride, const DepthIntrinsics& intrinsics,
                        const CameraPose3D& pose, double z_min, double z_max, const FovParams& fov,
                        std::span<float> ranges);

}  // namespace spot::visibility_detail

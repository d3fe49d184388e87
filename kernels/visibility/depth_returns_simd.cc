// Depth image → per-azimuth returns (include/spot/visibility.hpp,
// docs/model.md V1): the factored kernel — its Highway body and the schedule
// around it (public entry depth_returns.cc, definition
// depth_returns_reference.cc).
//
// The maths, per pixel (u, v) with depth z: x_c = x_n(u)·z, y_c = t(v)·z with
// x_n = (u + ½ − c_x)/f_x, t = (v + ½ − c_y)/f_y; keep the point when
// z_min <= pose.z − y_c <= z_max; it counts with distance sqrt(z² + x_c²) in
// the bin of its azimuth atan2(−x_c, z) relative to the yaw.
// The schedule: the azimuth and the distance factor sqrt(1 + x_n²) depend on
// the column only, and the height band is an interval of depths per row, so
// the per-pixel work is two compares, a multiply and a min into per-column
// minima (SIMD over columns); the columns are folded into bins at the end.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/visibility/depth_returns_simd.cc"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"
#include "hwy/contrib/math/math-inl.h"

#include <algorithm>
#include <cstddef>

HWY_BEFORE_NAMESPACE();
namespace spot {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// colmin[u] ← min(colmin[u], z·k[u]) over rows r < rows of `depth` (row r at
// depth + r·stride) whose z lies in [z_lo[r], z_hi[r]], for u < count.
void DepthColumnMinima(const float* HWY_RESTRICT depth, std::ptrdiff_t stride, int rows, int count,
                       const float* HWY_RESTRICT k, const float* HWY_RESTRICT z_lo,
                       const float* HWY_RESTRICT z_hi, float* HWY_RESTRICT colmin) {
  const hn::ScalableTag<float> d;
  const int N = static_cast<int>(hn::Lanes(d));
  const auto inf = hn::Inf(d);
  for (int r = 0; r < rows; ++r) {
    const float lo_s = z_lo[r], hi_s = z_hi[r];
    if (!(lo_s <= hi_s)) continue;
    const float* HWY_RESTRICT row = depth + r * stride;
    const auto lo = hn::Set(d, lo_s), hi = hn::Set(d, hi_s);
    int u = 0;
    for (; u + N <= count; u += N) {
      const auto z = hn::LoadU(d, row + u);
      const auto keep = hn::And(hn::Ge(z, lo), hn::Le(z, hi));
      const auto dist = hn::IfThenElse(keep, hn::Mul(z, hn::LoadU(d, k + u)), inf);
      hn::StoreU(hn::Min(hn::LoadU(d, colmin + u), dist), d, colmin + u);
    }
    for (; u < count; ++u) {
      const float z = row[u];
      if (z >= lo_s && z <= hi_s) colmin[u] = std::min(colmin[u], z * k[u]);
    }
  }
}

// Per column u0 + c, c < count: the distance factor k = sqrt(1 + x_n²) and
// the azimuth bin floor((φ + hfov/2)/w) as a double (range not checked),
// φ = atan(−x_n) the ray's azimuth relative to the yaw, x_n = (u + ½ − c_x)/f_x.
void DepthColumns(double cx, double fx, int u0, int count, double hfov, double bin_width,
                  float* HWY_RESTRICT k, double* HWY_RESTRICT bin) {
  const hn::ScalableTag<double> d;
  const hn::Rebind<float, decltype(d)> df;
  const int N = static_cast<int>(hn::Lanes(d));
  const auto lane = hn::Iota(d, 0.0);
  const auto offset = hn::Set(d, 0.5 - cx);
  const auto inverse_fx = hn::Set(d, 1.0 / fx);
  const auto one = hn::Set(d, 1.0);
  const auto half_fov = hn::Set(d, 0.5 * hfov);
  const auto inverse_width = hn::Set(d, 1.0 / bin_width);
  int c = 0;
  for (; c + N <= count; c += N) {
    const auto u = hn::Add(hn::Set(d, static_cast<double>(u0 + c)), lane);
    const auto xn = hn::Mul(hn::Add(u, offset), inverse_fx);
    const auto phi = hn::Neg(hn::Atan(d, xn));
    hn::StoreU(hn::Floor(hn::Mul(hn::Add(phi, half_fov), inverse_width)), d, bin + c);
    hn::StoreU(hn::DemoteTo(df, hn::Sqrt(hn::MulAdd(xn, xn, one))), df, k + c);
  }
  for (; c < count; ++c) {
    const double xn = (u0 + c + 0.5 - cx) / fx;
    bin[c] = std::floor((std::atan(-xn) + 0.5 * hfov) / bin_width);
    k[c] = static_cast<float>(std::sqrt(1.0 + xn * xn));
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace spot
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "kernels/common/dispatch_internal.hpp"
#include "kernels/visibility/depth_returns_internal.hpp"
#include "spot/visibility.hpp"

namespace spot {
namespace {

using visibility_detail::kPi;
constexpr int kColumnChunk = 1024;  // columns per pass (stack buffers)
constexpr int kRowBlock = 256;      // rows whose depth bands are computed at once
constexpr float kInf = std::numeric_limits<float>::infinity();

// Smallest float >= x, largest float <= x.
float float_at_or_above(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) < x) f = std::nextafter(f, kInf);
  return f;
}
float float_at_or_below(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) > x) f = std::nextafter(f, -kInf);
  return f;
}

// The depths of a row with ray slope t = y_c / z whose points have world
// height pose_z − t·z in [z_min, z_max], as a float interval [lo, hi] of
// positive finite depths (lo > hi: none).
void row_depth_band(double t, double pose_z, double z_min, double z_max, float& lo, float& hi) {
  double lo_d = 0.0, hi_d = std::numeric_limits<double>::infinity();
  if (t > 0.0) {  // height falls with depth
    lo_d = (pose_z - z_max) / t;
    hi_d = (pose_z - z_min) / t;
  } else if (t < 0.0) {  // height rises with depth
    lo_d = (pose_z - z_min) / t;
    hi_d = (pose_z - z_max) / t;
  } else if (!(pose_z >= z_min && pose_z <= z_max)) {
    hi_d = -1.0;
  }
  lo = std::max(float_at_or_above(lo_d), std::numeric_limits<float>::denorm_min());
  hi = std::min(float_at_or_below(hi_d), std::numeric_limits<float>::max());
}

}  // namespace

HWY_EXPORT(DepthColumnMinima);
HWY_EXPORT(DepthColumns);

namespace visibility_detail {

void depth_returns_fast(const float* depth, int row_stride, const DepthIntrinsics& intrinsics,
                        const CameraPose3D& pose, double z_min, double z_max, const FovParams& fov,
                        std::span<float> ranges) {
  detail::apply_target_from_env();
  std::fill(ranges.begin(), ranges.end(), kInf);
  const int bins = static_cast<int>(ranges.size());
  const double hfov = fov.hfov_deg * kPi / 180.0;
  const double bin_width = hfov / bins;
  std::array<float, kColumnChunk> k, colmin;
  std::array<double, kColumnChunk> column_bin;
  std::array<float, kRowBlock> z_lo, z_hi;
  for (int u0 = 0; u0 < intrinsics.width; u0 += kColumnChunk) {
    const int count = std::min(kColumnChunk, intrinsics.width - u0);
    HWY_DYNAMIC_DISPATCH(DepthColumns)
    (intrinsics.cx, intrinsics.fx, u0, count, hfov, bin_width, k.data(), column_bin.data());
    bool any = false;
    for (int c = 0; c < count; ++c) {
      colmin[c] = kInf;
      any = any || (column_bin[c] >= 0.0 && column_bin[c] < bins);
    }
    if (!any) continue;
    for (int v0 = 0; v0 < intrinsics.height; v0 += kRowBlock) {
      const int rows = std::min(kRowBlock, intrinsics.height - v0);
      for (int r = 0; r < rows; ++r) {
        const double t = (v0 + r + 0.5 - intrinsics.cy) / intrinsics.fy;
        row_depth_band(t, pose.z, z_min, z_max, z_lo[r], z_hi[r]);
      }
      HWY_DYNAMIC_DISPATCH(DepthColumnMinima)
      (depth + static_cast<std::ptrdiff_t>(v0) * row_stride + u0, row_stride, rows, count, k.data(),
       z_lo.data(), z_hi.data(), colmin.data());
    }
    for (int c = 0; c < count; ++c) {
      if (!(column_bin[c] >= 0.0 && column_bin[c] < bins)) continue;  // outside the wedge
      float& r = ranges[static_cast<int>(column_bin[c])];
      r = std::min(r, colmin[c]);
    }
  }
}

}  // namespace visibility_detail

}  // namespace spot
#endif  // HWY_ONCE

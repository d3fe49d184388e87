// Internal to the depth filter (include/spot/depth_filter.hpp, M0): what the
// reference (depth_filter_reference.cc), the fast kernels
// (depth_filter_simd.cc) and the public entries (depth_filter.cc) share.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "spot/depth_filter.hpp"

namespace spot::depth_filter_detail {

// A return: z > 0 and finite (false for 0, negatives, NaN, ±inf).
inline bool is_return(float z) { return z > 0.0f && z < std::numeric_limits<float>::infinity(); }

// Median of min(|X|, |Y|) for independent standard normals X, Y:
// Φ⁻¹(½ + (1 − 1/√2)/2).
inline constexpr double kMedianOfMinAbs = 0.3757445949145003;

// M0: the float k of "|second difference| > k·b", k = threshold·√6·0.37574.
inline float noise_slope(double threshold) {
  return static_cast<float>(threshold * std::sqrt(6.0) * kMedianOfMinAbs);
}

// The test's verdict from its counts.
inline bool noisy(std::int64_t samples, std::int64_t above, double min_sample_share, int width,
                  int height) {
  const double pixels = static_cast<double>(width) * height;
  return static_cast<double>(samples) >= min_sample_share * pixels && 2 * above > samples;
}

// Validation shared by the entries (each failure names its field).
void validate_image(const char* function, const float* depth, int row_stride, int width,
                    int height);
void validate_median(const char* function, const float* depth, int row_stride, int width,
                     int height, int radius, const float* out, int out_stride);

// One pixel of the median by its definition (the reference's and the fast
// kernel's fallback): the lower median of the returns in the clipped window,
// or the pixel itself when it is not a return.
float median_at(const float* depth, int row_stride, int width, int height, int radius, int u,
                int v);

// The fast kernels, inputs validated.
void noise_counts_fast(const float* depth, int row_stride, int width, int height, float slope,
                       std::int64_t* samples, std::int64_t* above);
void median_fast(const float* depth, int row_stride, int width, int height, int radius, float* out,
                 int out_stride);

}  // namespace spot::depth_filter_detail

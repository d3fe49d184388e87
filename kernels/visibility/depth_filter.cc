// The depth filter (include/spot/depth_filter.hpp, docs/model.md M0): the
// parameters, the validation of the public entries (each failure naming its
// field), the entries calling the fast kernels (depth_filter_simd.cc), and
// the planner's DepthFilter. The definitions: depth_filter_reference.cc.

#include "kernels/visibility/depth_filter_internal.hpp"
#include "spot/depth_filter.hpp"
#include "spot/error.hpp"

namespace spot {

namespace {

using detail::fail;

// Largest image side accepted (as DepthIntrinsics).
constexpr int kMaxSide = 65536;
constexpr int kMaxRadius = 3;

}  // namespace

void DepthFilterParams::validate() const {
  if (mode != DepthFilterMode::off && mode != DepthFilterMode::automatic &&
      mode != DepthFilterMode::always) {
    fail("DepthFilterParams", "mode", "must be off, automatic or always",
         static_cast<double>(static_cast<int>(mode)));
  }
  if (!(noise_threshold > 0.0 && noise_threshold < 1.0)) {
    fail("DepthFilterParams", "noise_threshold", "must be finite and in (0, 1)", noise_threshold);
  }
  detail::require_range("DepthFilterParams", "radius", radius, 1, kMaxRadius);
  if (!(min_sample_share > 0.0 && min_sample_share <= 1.0)) {
    fail("DepthFilterParams", "min_sample_share", "must be finite and in (0, 1]", min_sample_share);
  }
}

namespace depth_filter_detail {

void validate_image(const char* function, const float* depth, int row_stride, int width,
                    int height) {
  if (depth == nullptr) fail(function, "depth", "must not be null", 0.0);
  detail::require_range(function, "width", width, 1, kMaxSide);
  detail::require_range(function, "height", height, 1, kMaxSide);
  if (row_stride < width) fail(function, "row_stride", "must be >= width", row_stride);
}

void validate_median(const char* function, const float* depth, int row_stride, int width,
                     int height, int radius, const float* out, int out_stride) {
  validate_image(function, depth, row_stride, width, height);
  detail::require_range(function, "radius", radius, 1, kMaxRadius);
  if (out == nullptr) fail(function, "out", "must not be null", 0.0);
  if (out_stride < width) fail(function, "out_stride", "must be >= width", out_stride);
}

}  // namespace depth_filter_detail

DepthNoiseEstimate depth_noise_test(const float* depth, int row_stride, int width, int height,
                                    const DepthFilterParams& params) {
  params.validate();
  depth_filter_detail::validate_image("depth_noise_test", depth, row_stride, width, height);
  DepthNoiseEstimate e;
  depth_filter_detail::noise_counts_fast(depth, row_stride, width, height,
                                         depth_filter_detail::noise_slope(params.noise_threshold),
                                         &e.samples, &e.above);
  e.noisy = depth_filter_detail::noisy(e.samples, e.above, params.min_sample_share, width, height);
  return e;
}

void depth_median(const float* depth, int row_stride, int width, int height, int radius, float* out,
                  int out_stride) {
  depth_filter_detail::validate_median("depth_median", depth, row_stride, width, height, radius,
                                       out, out_stride);
  depth_filter_detail::median_fast(depth, row_stride, width, height, radius, out, out_stride);
}

DepthFilter::DepthFilter(const DepthFilterParams& params) : params_(params) { params_.validate(); }

const float* DepthFilter::apply(const float* depth, int row_stride, int width, int height,
                                int* out_stride) {
  depth_filter_detail::validate_image("DepthFilter::apply", depth, row_stride, width, height);
  estimate_ = {};
  filtered_ = false;
  *out_stride = row_stride;
  if (params_.mode == DepthFilterMode::off) return depth;
  if (params_.mode == DepthFilterMode::automatic) {
    estimate_ = depth_noise_test(depth, row_stride, width, height, params_);
    if (!estimate_.noisy) return depth;
  }
  const auto pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (buffer_.size() < pixels) buffer_.resize(pixels);
  depth_filter_detail::median_fast(depth, row_stride, width, height, params_.radius, buffer_.data(),
                                   width);
  filtered_ = true;
  *out_stride = width;
  return buffer_.data();
}

}  // namespace spot

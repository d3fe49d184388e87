// The depth filter's definitions (include/spot/depth_filter.hpp, M0): the
// noise test pixel by pixel, and the median by sorting each window. Plain
// C++; the fast kernels (depth_filter_simd.cc) are compared against these.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "kernels/visibility/depth_filter_internal.hpp"
#include "spot/depth_filter.hpp"

namespace spot {

namespace depth_filter_detail {

float median_at(const float* depth, int row_stride, int width, int height, int radius, int u,
                int v) {
  const float centre = depth[static_cast<std::ptrdiff_t>(v) * row_stride + u];
  if (!is_return(centre)) return centre;
  std::array<float, 49> window;  // (2·3 + 1)², the largest radius
  int n = 0;
  for (int y = std::max(0, v - radius); y <= std::min(height - 1, v + radius); ++y) {
    const float* row = depth + static_cast<std::ptrdiff_t>(y) * row_stride;
    for (int x = std::max(0, u - radius); x <= std::min(width - 1, u + radius); ++x) {
      if (is_return(row[x])) window[n++] = row[x];
    }
  }
  std::sort(window.begin(), window.begin() + n);
  return window[(n - 1) / 2];
}

}  // namespace depth_filter_detail

using depth_filter_detail::is_return;

DepthNoiseEstimate depth_noise_test_reference(const float* depth, int row_stride, int width,
                                              int height, const DepthFilterParams& params) {
  params.validate();
  depth_filter_detail::validate_image("depth_noise_test_reference", depth, row_stride, width,
                                      height);
  const float k = depth_filter_detail::noise_slope(params.noise_threshold);
  DepthNoiseEstimate e;
  for (int v = 1; v + 1 < height; ++v) {
    const float* row = depth + static_cast<std::ptrdiff_t>(v) * row_stride;
    for (int u = 1; u + 1 < width; ++u) {
      const float a = row[u - 1], b = row[u], c = row[u + 1];
      const float d = row[u - row_stride], e2 = row[u + row_stride];
      if (!(is_return(a) && is_return(b) && is_return(c) && is_return(d) && is_return(e2))) {
        continue;
      }
      ++e.samples;
      const float kb = k * b;
      if (std::abs((a + c) - (b + b)) > kb && std::abs((d + e2) - (b + b)) > kb) ++e.above;
    }
  }
  e.noisy = depth_filter_detail::noisy(e.samples, e.above, params.min_sample_share, width, height);
  return e;
}

void depth_median_reference(const float* depth, int row_stride, int width, int height, int radius,
                            float* out, int out_stride) {
  depth_filter_detail::validate_median("depth_median_reference", depth, row_stride, width, height,
                                       radius, out, out_stride);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      out[static_cast<std::ptrdiff_t>(v) * out_stride + u] =
          depth_filter_detail::median_at(depth, row_stride, width, height, radius, u, v);
    }
  }
}

}  // namespace spot

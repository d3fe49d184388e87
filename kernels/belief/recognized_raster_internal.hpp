// Internal to kernels/belief/recognized_raster*.cc: the per-obstacle Gaussian
// set-up of (B4) shared by the reference and the fast raster, the input
// checks, and the fast body's entry.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <span>

#include "spot/belief.hpp"
#include "spot/grid.hpp"

namespace spot::recognized_raster {

// One truncated Gaussian N(·; p̂_o, Σ_o) of (B4), in the row-wise form the
// kernels evaluate. Writing d = (dx, dy) = x − p̂_o,
//   dᵀΣ⁻¹d = (dx − s·dy)² / v + dy² / Σyy,   s = Σxy / Σyy,
//   v = Σxx − Σxy²/Σyy = det Σ / Σyy  (variance of x given y),
// a sum of two non-negative terms: no cancellation, however elongated and
// rotated Σ is (the expanded quadratic form loses digits in float).
struct Gaussian {
  double x = 0.0, y = 0.0;                 // m, mean p̂_o
  double sxx = 0.0, sxy = 0.0, syy = 0.0;  // m², Σ_o after the eigenvalue floor
  double inv_syy = 0.0;                    // 1/Σyy
  double slope = 0.0;                      // s = Σxy/Σyy
  double inv_cond_var = 0.0;               // 1/v
  double norm = 0.0;                       // 1/(2π·sqrt(det Σ))
  double k2 = 0.0;              // truncation_sigmas²: cells with dᵀΣ⁻¹d > k2 get 0
  int row_lo = 0, row_hi = -1;  // rows that may hold cells with dᵀΣ⁻¹d <= k2
};

// The terms of one grid row j: dy²/Σyy and the conditional mean x̄ = x + s·dy.
struct RowTerms {
  double dy_term = 0.0;
  double x_centre = 0.0;
};

// These three are defined once (recognized_raster.cc, compiled for the
// baseline target) and never inlined, so the reference and every SIMD target
// use bit-identical Gaussian parameters and make bit-identical truncation
// decisions (an FMA contraction in one of them would move cells across the
// cut, an error of e^{-k²/2} ≈ 3e-4 of the peak).
Gaussian make_gaussian(const RecognizedObstacle& obstacle, const BeliefParams& params,
                       const GridGeometry& geometry);
RowTerms row_terms(const Gaussian& g, const GridGeometry& geometry, int j);
double mahalanobis_sq(const Gaussian& g, const RowTerms& row, const GridGeometry& geometry, int i);

// Obstacles are processed in chunks of this many (parameters on the stack, so
// the fast path does not allocate); every cell still sums them in order.
inline constexpr std::size_t kChunk = 32;

// Cells whose float dᵀΣ⁻¹d is within this fraction of k² of the cut are
// re-decided with mahalanobis_sq (the float value is accurate to ~1e-6 of k²).
inline constexpr float kAmbiguousBand = 1e-5f;

// Clamps a real index to [lo, hi] before converting it (also for ±inf).
inline int clamp_index(double v, int lo, int hi) {
  if (!(v > lo)) return lo;
  if (!(v < hi)) return hi;
  return static_cast<int>(v);
}

// Throws InvalidArgument naming the field unless params, the grid (valid
// geometry, resolution in [1e-6, 1e6] m, data and stride) and the obstacles
// (validate_obstacles) are valid.
void validate_raster_inputs(GridView grid, std::span<const RecognizedObstacle> obstacles,
                            const BeliefParams& params);

// (B4) for one chunk of `count` obstacles' Gaussians on the best SIMD target
// (HWY_DYNAMIC_DISPATCH of RasterizeRecognizedImpl, recognized_raster_simd.cc):
// rows in parallel, obstacles in order; the rows are zeroed first if
// zero_first.
void rasterize_recognized_fast(float* data, std::ptrdiff_t stride, const GridGeometry& geometry,
                               const Gaussian* gaussians, std::size_t count, bool zero_first);

}  // namespace spot::recognized_raster

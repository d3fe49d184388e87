// The recognized-obstacle layer M_r (docs/model.md (B4)): input validation,
// the per-obstacle Gaussian set-up shared by both kernels, the double-precision
// reference raster, and the fast raster (Highway SIMD over the ellipse chord
// of each row, OpenMP over rows).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/belief/recognized_raster.cc"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"
#include "hwy/contrib/math/math-inl.h"

#ifndef SPOT_KERNELS_BELIEF_RECOGNIZED_RASTER_SHARED_
#define SPOT_KERNELS_BELIEF_RECOGNIZED_RASTER_SHARED_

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
  double x = 0.0, y = 0.0;       // m, mean p̂_o
  double sxx = 0.0, sxy = 0.0, syy = 0.0;  // m², Σ_o after the eigenvalue floor
  double inv_syy = 0.0;          // 1/Σyy
  double slope = 0.0;            // s = Σxy/Σyy
  double inv_cond_var = 0.0;     // 1/v
  double norm = 0.0;             // 1/(2π·sqrt(det Σ))
  double k2 = 0.0;               // truncation_sigmas²: cells with dᵀΣ⁻¹d > k2 get 0
  int row_lo = 0, row_hi = -1;   // rows that may hold cells with dᵀΣ⁻¹d <= k2
};

// The terms of one grid row j: dy²/Σyy and the conditional mean x̄ = x + s·dy.
struct RowTerms {
  double dy_term = 0.0;
  double x_centre = 0.0;
};

// These three are defined once (in the HWY_ONCE part, compiled for the
// baseline target) and never inlined, so the reference and every SIMD target
// use bit-identical Gaussian parameters and make bit-identical truncation
// decisions (an FMA contraction in one of them would move cells across the
// cut, an error of e^{-k²/2} ≈ 3e-4 of the peak).
Gaussian make_gaussian(const RecognizedObstacle& obstacle, const BeliefParams& params,
                       const GridGeometry& geometry);
RowTerms row_terms(const Gaussian& g, const GridGeometry& geometry, int j);
double mahalanobis_sq(const Gaussian& g, const RowTerms& row, const GridGeometry& geometry,
                      int i);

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

}  // namespace spot::recognized_raster

#endif  // SPOT_KERNELS_BELIEF_RECOGNIZED_RASTER_SHARED_

HWY_BEFORE_NAMESPACE();
namespace spot {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;
namespace rr = spot::recognized_raster;

// Per-obstacle constants of one row span, as float vectors.
template <class D>
struct SpanConstants {
  hn::Vec<D> res, u_centre, inv_cond_var, dy_term, norm, k2, band, neg_half;
};

// Mahalanobis distance² of the N cells starting at column i. u = x_cell − x̄
// is formed as u_c + (i − i_c)·res in float, relative to the cell i_c nearest
// the conditional mean (u_c computed in double), so it is accurate to a few
// ulps of u whatever the grid origin.
template <class D>
HWY_INLINE hn::Vec<D> MahalanobisSq(D d, const SpanConstants<D>& c, int i, int i_centre) {
  const auto index = hn::Iota(d, static_cast<float>(i - i_centre));
  const auto u = hn::MulAdd(index, c.res, c.u_centre);
  return hn::MulAdd(hn::Mul(u, u), c.inv_cond_var, c.dy_term);
}

template <class D>
HWY_INLINE hn::Vec<D> DensityOf(D d, const SpanConstants<D>& c, hn::Vec<D> q) {
  return hn::Mul(c.norm, hn::Exp(d, hn::Mul(q, c.neg_half)));
}

// Density of Gaussian g at the N cells starting at column i, zero beyond the
// cut.
template <class D>
HWY_INLINE hn::Vec<D> TruncatedDensity(D d, const SpanConstants<D>& c, int i, int i_centre,
                                       const rr::Gaussian& g, const rr::RowTerms& row,
                                       const GridGeometry& geometry) {
  const auto q = MahalanobisSq(d, c, i, i_centre);
  const auto value = DensityOf(d, c, q);
  const auto keep = hn::Le(q, c.k2);
  const auto ambiguous = hn::Lt(hn::Abs(hn::Sub(q, c.k2)), c.band);
  if (HWY_LIKELY(hn::AllFalse(d, ambiguous))) return hn::IfThenElseZero(keep, value);

  // Rare: a cell within float error of the cut. Decide it exactly as the
  // reference does.
  constexpr std::size_t kMaxLanes = HWY_MAX_BYTES / sizeof(float);
  alignas(HWY_MAX_BYTES) float values[kMaxLanes];
  alignas(HWY_MAX_BYTES) float qs[kMaxLanes];
  hn::Store(value, d, values);
  hn::Store(q, d, qs);
  const float k2 = hn::GetLane(c.k2);
  const float band = hn::GetLane(c.band);
  const std::size_t lanes = hn::Lanes(d);
  for (std::size_t l = 0; l < lanes; ++l) {
    bool inside = qs[l] <= k2;
    const int cell = i + static_cast<int>(l);
    if (std::abs(qs[l] - k2) < band && cell < geometry.nx) {
      inside = rr::mahalanobis_sq(g, row, geometry, cell) <= g.k2;
    }
    if (!inside) values[l] = 0.0f;
  }
  return hn::Load(d, values);
}

// The cells of one row that one Gaussian touches: [lo, hi] may hold cells
// within the cut; [inner_lo, inner_hi] holds only cells clearly within it
// (no mask needed); i_centre is the cell nearest the conditional mean and
// u_centre its offset from it (m).
struct RowSpan {
  int lo, hi, inner_lo, inner_hi, i_centre;
  double u_centre;
};

// row[span.lo..span.hi] += density of g.
HWY_INLINE void AccumulateSpan(float* HWY_RESTRICT row, const RowSpan& span,
                               const rr::Gaussian& g, const rr::RowTerms& row_terms,
                               const GridGeometry& geometry) {
  const hn::ScalableTag<float> d;
  const SpanConstants<hn::ScalableTag<float>> c{
      hn::Set(d, static_cast<float>(geometry.resolution)),
      hn::Set(d, static_cast<float>(span.u_centre)),
      hn::Set(d, static_cast<float>(g.inv_cond_var)),
      hn::Set(d, static_cast<float>(row_terms.dy_term)),
      hn::Set(d, static_cast<float>(g.norm)),
      hn::Set(d, static_cast<float>(g.k2)),
      hn::Set(d, static_cast<float>(g.k2) * rr::kAmbiguousBand),
      hn::Set(d, -0.5f)};
  const int lanes = static_cast<int>(hn::Lanes(d));
  int i = span.lo;
  // Masked vectors until the inner range, two unmasked vectors at a time
  // through it, masked vectors after it.
  for (; i + lanes <= span.hi + 1 && i < span.inner_lo; i += lanes) {
    const auto add = TruncatedDensity(d, c, i, span.i_centre, g, row_terms, geometry);
    hn::StoreU(hn::Add(hn::LoadU(d, row + i), add), d, row + i);
  }
  for (; i + 2 * lanes - 1 <= span.inner_hi; i += 2 * lanes) {
    const auto add0 = DensityOf(d, c, MahalanobisSq(d, c, i, span.i_centre));
    const auto add1 = DensityOf(d, c, MahalanobisSq(d, c, i + lanes, span.i_centre));
    hn::StoreU(hn::Add(hn::LoadU(d, row + i), add0), d, row + i);
    hn::StoreU(hn::Add(hn::LoadU(d, row + i + lanes), add1), d, row + i + lanes);
  }
  for (; i + lanes <= span.hi + 1; i += lanes) {
    const auto add = TruncatedDensity(d, c, i, span.i_centre, g, row_terms, geometry);
    hn::StoreU(hn::Add(hn::LoadU(d, row + i), add), d, row + i);
  }
  if (i <= span.hi) {
    // Tail: through a stack buffer, so that nothing past the row is touched.
    constexpr std::size_t kMaxLanes = HWY_MAX_BYTES / sizeof(float);
    alignas(HWY_MAX_BYTES) float tail[kMaxLanes] = {};
    const int count = span.hi + 1 - i;
    std::copy_n(row + i, count, tail);
    const auto add = TruncatedDensity(d, c, i, span.i_centre, g, row_terms, geometry);
    hn::Store(hn::Add(hn::Load(d, tail), add), d, tail);
    std::copy_n(tail, count, row + i);
  }
}

// Adds Gaussian g to row j (the cells of its truncation-ellipse chord).
HWY_INLINE void AccumulateRow(float* HWY_RESTRICT row, int j, const rr::Gaussian& g,
                              const GridGeometry& geometry) {
  if (j < g.row_lo || j > g.row_hi) return;
  const rr::RowTerms terms = rr::row_terms(g, geometry, j);
  if (!(terms.dy_term <= g.k2)) return;  // dᵀΣ⁻¹d >= dy²/Σyy > k² on the whole row
  // Chord |x − x̄| <= sqrt((k² − dy²/Σyy)·v), widened by one cell each side
  // so that rounding never drops a cell the reference keeps. Inside the
  // chord of k²·(1 − 1e-4), narrowed by one cell, every cell is within the
  // cut in any precision.
  const double res = geometry.resolution;
  const double centre = (terms.x_centre - geometry.origin_x) / res - 0.5;  // in cells
  const double half_chord = std::sqrt((g.k2 - terms.dy_term) / g.inv_cond_var) / res;
  const int last = geometry.nx - 1;
  if (!(centre + half_chord + 1.0 >= 0.0) || !(centre - half_chord - 1.0 <= last)) return;
  RowSpan span;
  span.lo = rr::clamp_index(std::floor(centre - half_chord) - 1.0, 0, last);
  span.hi = rr::clamp_index(std::ceil(centre + half_chord) + 1.0, 0, last);
  const double inner_sq = g.k2 * (1.0 - 1e-4) - terms.dy_term;
  span.inner_lo = last + 1;
  span.inner_hi = -1;
  if (inner_sq > 0.0) {
    const double inner = std::sqrt(inner_sq / g.inv_cond_var) / res;
    span.inner_lo = rr::clamp_index(std::ceil(centre - inner) + 1.0, 0, last + 1);
    span.inner_hi = rr::clamp_index(std::floor(centre + inner) - 1.0, -1, last);
  }
  span.i_centre = rr::clamp_index(std::nearbyint(centre), span.lo, span.hi);
  span.u_centre = geometry.cell_centre_x(span.i_centre) - terms.x_centre;
  AccumulateSpan(row, span, g, terms, geometry);
}

// (B4) for one chunk of obstacles: rows in parallel, obstacles in order.
void RasterizeRecognizedImpl(float* data, std::ptrdiff_t stride, const GridGeometry& geometry,
                             const rr::Gaussian* gaussians, std::size_t count, bool zero_first) {
  const int ny = geometry.ny;
  const int nx = geometry.nx;
#pragma omp parallel for schedule(static)
  for (int j = 0; j < ny; ++j) {
    float* row = data + static_cast<std::ptrdiff_t>(j) * stride;
    if (zero_first) std::fill_n(row, nx, 0.0f);
    for (std::size_t o = 0; o < count; ++o) AccumulateRow(row, j, gaussians[o], geometry);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace spot
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <sstream>
#include <string>
#include <vector>

#include "kernels/common/dispatch_internal.hpp"
#include "spot/error.hpp"

namespace spot {
namespace recognized_raster {

[[gnu::noinline]] Gaussian make_gaussian(const RecognizedObstacle& obstacle,
                                         const BeliefParams& params,
                                         const GridGeometry& geometry) {
  // Σ_o = P_o + ½σ_a t_o² I (B4), then its eigenvalues floored at (res/2)²:
  // a Dirac (P_o = 0, t_o = 0) or a rank-1 Σ cannot be rasterised.
  const double growth = 0.5 * params.sigma_a * obstacle.age_s * obstacle.age_s;
  const double a = obstacle.cov_xx + growth;
  const double b = obstacle.cov_xy;
  const double c = obstacle.cov_yy + growth;
  const double floor = 0.25 * geometry.resolution * geometry.resolution;
  const double mean = 0.5 * (a + c);
  const double radius = std::hypot(0.5 * (a - c), b);
  const double l1 = std::max(mean + radius, floor);
  const double l2 = std::max(mean - radius, floor);
  Gaussian g;
  g.x = obstacle.x;
  g.y = obstacle.y;
  if (mean - radius >= floor) {
    g.sxx = a;
    g.sxy = b;
    g.syy = c;
  } else if (radius == 0.0) {
    g.sxx = g.syy = l1;
  } else {
    // Same eigenvectors, floored eigenvalues: cos 2θ = (a−c)/2r, sin 2θ = b/r.
    const double m = 0.5 * (l1 + l2);
    const double r = 0.5 * (l1 - l2);
    g.sxx = m + r * (0.5 * (a - c) / radius);
    g.syy = m - r * (0.5 * (a - c) / radius);
    g.sxy = r * (b / radius);
  }
  // Rounding must not push a diagonal entry below the smallest eigenvalue.
  g.sxx = std::max(g.sxx, l2);
  g.syy = std::max(g.syy, l2);
  const double det = l1 * l2;
  g.inv_syy = 1.0 / g.syy;
  g.slope = g.sxy / g.syy;
  g.inv_cond_var = g.syy / det;
  g.norm = 1.0 / (2.0 * std::numbers::pi * std::sqrt(det));
  g.k2 = params.truncation_sigmas * params.truncation_sigmas;
  // Rows within k·sqrt(Σyy) of the mean (the ellipse's bounding box), plus
  // one row each side for rounding.
  const double half_height = params.truncation_sigmas * std::sqrt(g.syy);
  const double res = geometry.resolution;
  const double lo = (g.y - half_height - geometry.origin_y) / res - 0.5;
  const double hi = (g.y + half_height - geometry.origin_y) / res - 0.5;
  const int last = geometry.ny - 1;
  if (geometry.ny > 0 && hi + 1.0 >= 0.0 && lo - 1.0 <= last) {
    g.row_lo = clamp_index(std::floor(lo) - 1.0, 0, last);
    g.row_hi = clamp_index(std::ceil(hi) + 1.0, 0, last);
  }
  return g;
}

[[gnu::noinline]] RowTerms row_terms(const Gaussian& g, const GridGeometry& geometry, int j) {
  const double dy = geometry.cell_centre_y(j) - g.y;
  return {dy * dy * g.inv_syy, g.x + g.slope * dy};
}

[[gnu::noinline]] double mahalanobis_sq(const Gaussian& g, const RowTerms& row,
                                        const GridGeometry& geometry, int i) {
  const double dx = geometry.cell_centre_x(i) - row.x_centre;
  return dx * dx * g.inv_cond_var + row.dy_term;
}

}  // namespace recognized_raster

namespace {

namespace rr = recognized_raster;

// Bounds that keep Σ_o and its determinant far from overflow.
constexpr double kMaxPosition = 1e9;    // m
constexpr double kMaxCovariance = 1e12; // m²
constexpr double kMaxAge = 1e6;         // s
constexpr double kMinResolution = 1e-6; // m
constexpr double kMaxResolution = 1e6;  // m

void validate_raster_inputs(GridView grid, std::span<const RecognizedObstacle> obstacles,
                            const BeliefParams& params) {
  params.validate();
  grid.geometry().validate();
  detail::require_range("rasterize_recognized", "recognized_belief.resolution",
                        grid.resolution(), kMinResolution, kMaxResolution);
  if (!grid.empty()) {
    if (grid.data() == nullptr) {
      throw InvalidArgument("rasterize_recognized.recognized_belief: data must not be null");
    }
    if (grid.stride() < grid.nx()) {
      std::ostringstream os;
      os << "rasterize_recognized.recognized_belief.stride: must be >= nx = " << grid.nx()
         << " (got " << grid.stride() << ")";
      throw InvalidArgument(os.str());
    }
  }
  validate_obstacles(obstacles);
}

}  // namespace

void validate_obstacles(std::span<const RecognizedObstacle> obstacles) {
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    const RecognizedObstacle& o = obstacles[k];
    const std::string owner = "obstacles[" + std::to_string(k) + "]";
    const char* name = owner.c_str();
    detail::require_range(name, "x", o.x, -kMaxPosition, kMaxPosition);
    detail::require_range(name, "y", o.y, -kMaxPosition, kMaxPosition);
    detail::require_finite(name, "vx", o.vx);
    detail::require_finite(name, "vy", o.vy);
    detail::require_range(name, "cov_xx", o.cov_xx, 0.0, kMaxCovariance);
    detail::require_range(name, "cov_yy", o.cov_yy, 0.0, kMaxCovariance);
    detail::require_finite(name, "cov_xy", o.cov_xy);
    // Positive semidefinite: cov_xy² <= cov_xx·cov_yy, with a relative slack
    // of 1e-9·max(cov_xx, cov_yy)² for rounding in the tracker.
    const double det = o.cov_xx * o.cov_yy - o.cov_xy * o.cov_xy;
    const double scale = std::max(o.cov_xx, o.cov_yy);
    if (det < -1e-9 * scale * scale) {
      std::ostringstream os;
      os << owner << ".cov_xy: must satisfy cov_xy² <= cov_xx·cov_yy (positive semidefinite "
         << "covariance; cov_xx = " << o.cov_xx << ", cov_yy = " << o.cov_yy << ") (got "
         << o.cov_xy << ")";
      throw InvalidArgument(os.str());
    }
    detail::require_range(name, "age_s", o.age_s, 0.0, kMaxAge);
    detail::require_non_negative(name, "radius", o.radius);
  }
}

void rasterize_recognized_reference(GridView recognized_belief,
                                    std::span<const RecognizedObstacle> obstacles,
                                    const BeliefParams& params) {
  validate_raster_inputs(recognized_belief, obstacles, params);
  const GridGeometry& geometry = recognized_belief.geometry();
  std::vector<rr::Gaussian> gaussians;
  gaussians.reserve(obstacles.size());
  for (const RecognizedObstacle& o : obstacles) {
    gaussians.push_back(rr::make_gaussian(o, params, geometry));
  }
  std::vector<double> sum(static_cast<std::size_t>(geometry.nx));
  for (int j = 0; j < geometry.ny; ++j) {
    std::fill(sum.begin(), sum.end(), 0.0);
    for (const rr::Gaussian& g : gaussians) {
      const rr::RowTerms row = rr::row_terms(g, geometry, j);
      if (!(row.dy_term <= g.k2)) continue;  // every cell of the row is beyond the cut
      for (int i = 0; i < geometry.nx; ++i) {
        const double q = rr::mahalanobis_sq(g, row, geometry, i);
        if (q <= g.k2) sum[static_cast<std::size_t>(i)] += g.norm * std::exp(-0.5 * q);
      }
    }
    float* out = recognized_belief.row(j);
    for (int i = 0; i < geometry.nx; ++i) out[i] = static_cast<float>(sum[static_cast<std::size_t>(i)]);
  }
}

HWY_EXPORT(RasterizeRecognizedImpl);

void rasterize_recognized(GridView recognized_belief,
                          std::span<const RecognizedObstacle> obstacles,
                          const BeliefParams& params) {
  validate_raster_inputs(recognized_belief, obstacles, params);
  detail::apply_target_from_env();
  if (recognized_belief.empty()) return;
  const GridGeometry& geometry = recognized_belief.geometry();
  std::array<rr::Gaussian, rr::kChunk> chunk;
  std::size_t first = 0;
  do {
    const std::size_t count = std::min(rr::kChunk, obstacles.size() - first);
    for (std::size_t k = 0; k < count; ++k) {
      chunk[k] = rr::make_gaussian(obstacles[first + k], params, geometry);
    }
    HWY_DYNAMIC_DISPATCH(RasterizeRecognizedImpl)(recognized_belief.data(),
                                                  recognized_belief.stride(), geometry,
                                                  chunk.data(), count, first == 0);
    first += count;
  } while (first < obstacles.size());
}

}  // namespace spot
#endif  // HWY_ONCE

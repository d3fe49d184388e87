// The recognized-obstacle layer M_r (docs/model.md (B4)), the fast raster's
// Highway body: SIMD over the ellipse chord of each row, OpenMP over rows
// (public entry recognized_raster.cc, definition
// recognized_raster_reference.cc).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/belief/recognized_raster_simd.cc"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"
#include "hwy/contrib/math/math-inl.h"

#include "kernels/common/parallel.hpp"
#include "kernels/belief/recognized_raster_internal.hpp"

HWY_BEFORE_NAMESPACE();
namespace spot {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;
namespace rr = spot::recognized_raster;

// Held<D>, Hold(), Use(): broadcast values kept in a struct (scalars on the
// scalable targets, vectors elsewhere).
#include "kernels/common/held-inl.h"

// Per-obstacle constants of one row span, broadcast to float vectors by Use().
template <class D>
struct SpanConstants {
  Held<D> res, u_centre, inv_cond_var, dy_term, norm, k2, band, neg_half;
};

// Mahalanobis distance² of the N cells starting at column i. u = x_cell − x̄
// is formed as u_c + (i − i_c)·res in float, relative to the cell i_c nearest
// the conditional mean (u_c computed in double), so it is accurate to a few
// ulps of u whatever the grid origin.
template <class D>
HWY_INLINE hn::Vec<D> MahalanobisSq(D d, const SpanConstants<D>& c, int i, int i_centre) {
  const auto index = hn::Iota(d, static_cast<float>(i - i_centre));
  const auto u = hn::MulAdd(index, Use(d, c.res), Use(d, c.u_centre));
  return hn::MulAdd(hn::Mul(u, u), Use(d, c.inv_cond_var), Use(d, c.dy_term));
}

template <class D>
HWY_INLINE hn::Vec<D> DensityOf(D d, const SpanConstants<D>& c, hn::Vec<D> q) {
  return hn::Mul(Use(d, c.norm), hn::Exp(d, hn::Mul(q, Use(d, c.neg_half))));
}

// Density of Gaussian g at the N cells starting at column i, zero beyond the
// cut.
template <class D>
HWY_INLINE hn::Vec<D> TruncatedDensity(D d, const SpanConstants<D>& c, int i, int i_centre,
                                       const rr::Gaussian& g, const rr::RowTerms& row,
                                       const GridGeometry& geometry) {
  const auto q = MahalanobisSq(d, c, i, i_centre);
  const auto value = DensityOf(d, c, q);
  const auto keep = hn::Le(q, Use(d, c.k2));
  const auto ambiguous = hn::Lt(hn::Abs(hn::Sub(q, Use(d, c.k2))), Use(d, c.band));
  if (HWY_LIKELY(hn::AllFalse(d, ambiguous))) return hn::IfThenElseZero(keep, value);

  // Rare: a cell within float error of the cut. Decide it exactly as the
  // reference does.
  constexpr std::size_t kMaxLanes = HWY_MAX_BYTES / sizeof(float);
  alignas(HWY_MAX_BYTES) float values[kMaxLanes];
  alignas(HWY_MAX_BYTES) float qs[kMaxLanes];
  hn::Store(value, d, values);
  hn::Store(q, d, qs);
  const float k2 = hn::GetLane(Use(d, c.k2));
  const float band = hn::GetLane(Use(d, c.band));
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
HWY_INLINE void AccumulateSpan(float* HWY_RESTRICT row, const RowSpan& span, const rr::Gaussian& g,
                               const rr::RowTerms& row_terms, const GridGeometry& geometry) {
  const hn::ScalableTag<float> d;
  const SpanConstants<hn::ScalableTag<float>> c{
      Hold(d, static_cast<float>(geometry.resolution)),
      Hold(d, static_cast<float>(span.u_centre)),
      Hold(d, static_cast<float>(g.inv_cond_var)),
      Hold(d, static_cast<float>(row_terms.dy_term)),
      Hold(d, static_cast<float>(g.norm)),
      Hold(d, static_cast<float>(g.k2)),
      Hold(d, static_cast<float>(g.k2) * rr::kAmbiguousBand),
      Hold(d, -0.5f)};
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
  const auto one = [&](int j) {
    float* row = data + static_cast<std::ptrdiff_t>(j) * stride;
    if (zero_first) std::fill_n(row, nx, 0.0f);
    for (std::size_t o = 0; o < count; ++o) AccumulateRow(row, j, gaussians[o], geometry);
  };
  // No region at one thread (libgomp allocates a team for each one entered).
  if (spot::detail::team_worthwhile()) {
#pragma omp parallel for schedule(static)
    for (int j = 0; j < ny; ++j) one(j);
  } else {
    for (int j = 0; j < ny; ++j) one(j);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace spot
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace spot {

HWY_EXPORT(RasterizeRecognizedImpl);

namespace recognized_raster {

void rasterize_recognized_fast(float* data, std::ptrdiff_t stride, const GridGeometry& geometry,
                               const Gaussian* gaussians, std::size_t count, bool zero_first) {
  HWY_DYNAMIC_DISPATCH(RasterizeRecognizedImpl)
  (data, stride, geometry, gaussians, count, zero_first);
}

}  // namespace recognized_raster

}  // namespace spot
#endif  // HWY_ONCE

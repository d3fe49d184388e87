// Visibility of grid cells from the camera wedge, and the belief clearing
// (include/spot/visibility.hpp, docs/model.md V2, V3): the per-cell
// reference, and the fast kernel that visits, per row, only the span of
// columns inside the wedge and the disc and classifies it with SIMD.
//
// The maths is the predicate of V2 (class Sector, visibility_sector.hpp).
// The schedule:
//  - rows: the sector's bounding box; per row the exact interval of columns
//    inside the disc, the front half-plane and the outer edges (scalar);
//  - in that interval, N cells at a time: the bin from a polynomial atan
//    guess g (error < 1.2e-5 rad, much less than a bin), settled exactly by the
//    two cross products with e_g and e_{g+1} (b = g − [cross_g < 0] +
//    [cross_{g+1} >= 0], exact whenever the true bin is within g ± 1), then
//    the r_min and return tests; the result is a bitmask per row;
//  - runs of set bits are filled (zeroed for the belief).
// Every test is evaluated with the same double expressions as the reference
// (no FMA contraction, below), hence the exact agreement; rows are
// independent, hence the thread-count independence.
//
// Exact agreement needs every a·b ± c·d rounded the same way here and in the
// reference: forbid FMA contraction (GCC contracts by default when the target
// has FMA, as the AVX2/AVX-512 targets do).
#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/visibility/visibility_simd.cc"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

#include <algorithm>
#include <cstdint>

#include "kernels/visibility/visibility_sector.hpp"

HWY_BEFORE_NAMESPACE();
namespace spot {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Classifies columns i0..i1 (all inside the sector) of the row at offset dy.
// Visible cells are set to `value` in `row` (if not null) and flagged in
// `bits` (if not null; bit k <-> column i0 + k). Requires s.bin_width() >=
// 1e-4 rad, so that the atan guess is within one bin of the true bin.
void SectorRow(const visibility_internal::Sector& s, double dy, int i0, int i1,
               float* HWY_RESTRICT row, float value, uint64_t* HWY_RESTRICT bits) {
  const hn::ScalableTag<double> d;
  const hn::RebindToSigned<decltype(d)> di;
  const hn::Rebind<float, decltype(d)> df;  // as many float lanes as double lanes
  const int N = static_cast<int>(hn::Lanes(d));
  const int count = i1 - i0 + 1;
  if (bits != nullptr) std::fill(bits, bits + (count + 63) / 64, uint64_t{0});

  const auto v_dy = hn::Set(d, dy);
  const auto v_dy2 = hn::Set(d, dy * dy);
  const auto half = hn::Set(d, 0.5);
  const auto res = hn::Set(d, s.resolution());
  const auto origin = hn::Set(d, s.origin_x());
  const auto camera = hn::Set(d, s.camera_x());
  const auto r_min2 = hn::Set(d, s.r_min2());
  const auto e0x = hn::Set(d, s.edge_x()[0]);
  const auto e0y = hn::Set(d, s.edge_y()[0]);
  const auto inverse_width = hn::Set(d, 1.0 / s.bin_width());
  const auto last_bin = hn::Set(d, s.bins() - 1.0);
  const auto zero = hn::Zero(d);
  const auto half_pi = hn::Set(d, 0.5 * visibility_internal::kPi);
  const auto pi = hn::Set(d, visibility_internal::kPi);
  // Abramowitz & Stegun 4.4.47: atan(t) ≈ t·P(t²) on [0, 1], |error| <= 1.2e-5.
  const auto p1 = hn::Set(d, 0.9998660), p3 = hn::Set(d, -0.3302995);
  const auto p5 = hn::Set(d, 0.1801410), p7 = hn::Set(d, -0.0851330);
  const auto p9 = hn::Set(d, 0.0208351);
  const auto lane = hn::Iota(d, 0.0);
  const auto fill = hn::Set(df, value);
  const double* range2 = s.range2_padded();  // ranges[k]² at k + 1

  for (int k = 0; k < count; k += N) {
    const auto valid = hn::FirstN(d, static_cast<size_t>(count - k));
    // d = cell centre − camera, exactly as Sector::dx().
    const auto column = hn::Add(hn::Set(d, static_cast<double>(i0 + k)), lane);
    const auto dx = hn::Sub(hn::Add(origin, hn::Mul(hn::Add(column, half), res)), camera);
    const auto r2 = hn::Add(hn::Mul(dx, dx), v_dy2);

    // Guess g: angle of d from e_0 (in [0, hfov] inside the sector) / bin width.
    const auto u = hn::Add(hn::Mul(e0x, dx), hn::Mul(e0y, v_dy));
    const auto v = hn::Sub(hn::Mul(e0x, v_dy), hn::Mul(e0y, dx));
    const auto au = hn::Abs(u);
    const auto t = hn::Div(hn::Min(au, v), hn::Max(au, v));
    const auto t2 = hn::Mul(t, t);
    auto phi = hn::MulAdd(t2, p9, p7);
    phi = hn::MulAdd(t2, phi, p5);
    phi = hn::MulAdd(t2, phi, p3);
    phi = hn::MulAdd(t2, phi, p1);
    phi = hn::Mul(t, phi);
    phi = hn::IfThenElse(hn::Gt(v, au), hn::Sub(half_pi, phi), phi);
    phi = hn::IfThenElse(hn::Lt(u, zero), hn::Sub(pi, phi), phi);
    // Lanes past i1 may hold anything (even NaN): bin 0 for them.
    auto guess = hn::Min(hn::Max(hn::Floor(hn::Mul(phi, inverse_width)), zero), last_bin);
    guess = hn::IfThenElseZero(valid, guess);
    const auto g = hn::ConvertTo(di, guess);

    // The true bin is g − 1, g or g + 1: settle it with the cross products of
    // Sector::cross(), reading the three candidate returns at the same time.
    const auto cross_g = hn::Sub(hn::Mul(hn::GatherIndex(d, s.edge_x(), g), v_dy),
                                 hn::Mul(hn::GatherIndex(d, s.edge_y(), g), dx));
    const auto cross_g1 = hn::Sub(hn::Mul(hn::GatherIndex(d, s.edge_x() + 1, g), v_dy),
                                  hn::Mul(hn::GatherIndex(d, s.edge_y() + 1, g), dx));
    const auto below = hn::GatherIndex(d, range2, g);      // bin g − 1
    const auto at = hn::GatherIndex(d, range2 + 1, g);     // bin g
    const auto above = hn::GatherIndex(d, range2 + 2, g);  // bin g + 1
    const auto range2_bin = hn::IfThenElse(
        hn::Lt(cross_g, zero), below, hn::IfThenElse(hn::Ge(cross_g1, zero), above, at));

    const auto visible = hn::And(valid, hn::And(hn::Ge(r2, r_min2), hn::Lt(r2, range2_bin)));
    uint8_t lane_bits[8] = {0};
    hn::StoreMaskBits(d, visible, lane_bits);
    if (row != nullptr) hn::BlendedStore(fill, hn::LoadMaskBits(df, lane_bits), df, row + i0 + k);
    if (bits != nullptr) bits[k >> 6] |= static_cast<uint64_t>(lane_bits[0]) << (k & 63);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace spot
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <omp.h>

#include <bit>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "kernels/common/dispatch_internal.hpp"
#include "spot/error.hpp"
#include "spot/visibility.hpp"

namespace spot {

HWY_EXPORT(SectorRow);

namespace {

using visibility_internal::Sector;

// Narrowest bin for which the SIMD kernel's atan guess is within one bin
// (its error is 1.2e-5 rad); narrower bins take the scalar row walk.
constexpr double kGuessBinWidth = 1e-4;
// Above this many cells in the sector (~80 µs of work) the fast kernel uses
// OpenMP over rows. The standard problem (6 m, 87°, 0.1 m: ~2.7k cells) takes
// ~15 µs on one thread and ~10.5 µs on two with hot threads, but a 2-thread
// region on a loaded 2-core machine sometimes waits milliseconds for its
// second thread, so small sectors stay on the calling thread.
constexpr double kParallelSectorCells = 16384.0;
constexpr int kRowWords = (kMaxGridSide + 63) / 64;

[[noreturn]] void fail(const std::string& owner, const std::string& field, const char* rule,
                       double value) {
  std::ostringstream os;
  os << owner << "." << field << ": " << rule << " (got " << value << ")";
  throw InvalidArgument(os.str());
}

void validate_camera(const CameraPose2D& camera) {
  detail::require_finite("CameraPose2D", "x", camera.x);
  detail::require_finite("CameraPose2D", "y", camera.y);
  detail::require_finite("CameraPose2D", "yaw", camera.yaw);
}

void validate_ranges(const char* function, const FovParams& fov, AzimuthReturns ranges) {
  const auto n = static_cast<double>(ranges.size());
  if (ranges.empty() || ranges.size() > static_cast<std::size_t>(kMaxAzimuthBins)) {
    std::ostringstream rule;
    rule << "size() must be in [1, " << kMaxAzimuthBins << "]";
    fail(function, "ranges", rule.str().c_str(), n);
  }
  if (!(fov.hfov_deg * visibility_internal::kPi / 180.0 / n >= kMinAzimuthBinWidth)) {
    fail(function, "ranges", "size() must leave bins of hfov/size() >= 1e-9 rad", n);
  }
  for (std::size_t k = 0; k < ranges.size(); ++k) {
    const float r = ranges[k];
    if (std::isnan(r) || r < 0.0f) {
      fail(function, "ranges[" + std::to_string(k) + "]", "must be >= 0 or +inf", r);
    }
  }
}

void validate_view(const char* function, const char* name, GridView view) {
  view.geometry().validate();
  if (view.empty()) return;
  if (view.data() == nullptr) fail(function, name, "data must not be null", 0.0);
  if (view.stride() < view.nx()) {
    fail(function, std::string(name) + ".stride", "must be >= nx",
         static_cast<double>(view.stride()));
  }
}

void validate_all(const char* function, const char* view_name, GridView view,
                  const CameraPose2D& camera, const FovParams& fov, AzimuthReturns ranges) {
  fov.validate();
  validate_camera(camera);
  validate_ranges(function, fov, ranges);
  validate_view(function, view_name, view);
}

// The scalar equivalent of SectorRow for any bin width: the bin settled from
// an atan2 guess (Sector::settle_bin is exact from any start).
void scalar_row(const Sector& s, double dy, int i0, int i1, float* row, float value,
                uint64_t* bits) {
  const int count = i1 - i0 + 1;
  if (bits != nullptr) std::fill(bits, bits + (count + 63) / 64, uint64_t{0});
  const double dy2 = dy * dy;
  for (int k = 0; k < count; ++k) {
    const double dx = s.dx(i0 + k);
    const double r2 = dx * dx + dy2;
    if (r2 >= s.r_min2() && s.before_return(s.settle_bin(s.guess_bin(dx, dy), dx, dy), r2)) {
      if (row != nullptr) row[i0 + k] = value;
      if (bits != nullptr) bits[k >> 6] |= uint64_t{1} << (k & 63);
    }
  }
}

// Classifies the sector columns of row j: sets visible cells of `row` (if not
// null) to `value`, or writes their bits. Returns the first column; count
// (columns) in `count`.
int classify_row(const Sector& s, int j, float* row, float value, uint64_t* bits, int& count) {
  const double dy = s.dy(j);
  int i0 = 0, i1 = -1;
  s.sector_columns(dy, i0, i1);
  count = i1 - i0 + 1;
  if (count <= 0) return i0;
  if (s.bin_width() >= kGuessBinWidth) {
    HWY_DYNAMIC_DISPATCH(SectorRow)(s, dy, i0, i1, row, value, bits);
  } else {
    scalar_row(s, dy, i0, i1, row, value, bits);
  }
  return i0;
}

// First position >= pos in [0, count) whose bit equals `set`, or count.
int next_bit(const uint64_t* bits, int count, int pos, bool set) {
  int w = pos >> 6;
  uint64_t x = (set ? bits[w] : ~bits[w]) & (~uint64_t{0} << (pos & 63));
  while (x == 0) {
    if (++w * 64 >= count) return count;
    x = set ? bits[w] : ~bits[w];
  }
  return std::min(count, w * 64 + std::countr_zero(x));
}

// The fast kernel: sets every visible cell of `view` to `value`. Rows are
// independent, so the result does not depend on the thread count.
void fill_visible(GridView view, const Sector& s, float value) {
  int j0 = 0, j1 = -1;
  s.candidate_rows(j0, j1);
  const bool parallel = s.sector_cells() > kParallelSectorCells && omp_get_max_threads() > 1;
#pragma omp parallel for schedule(static) if (parallel)
  for (int j = j0; j <= j1; ++j) {
    int count = 0;
    classify_row(s, j, view.row(j), value, nullptr, count);
  }
}

// The reference: every cell of the grid through Sector::visible().
void fill_visible_reference(GridView view, const Sector& s, float value) {
  for (int j = 0; j < view.ny(); ++j) {
    const double dy = s.dy(j);
    float* row = view.row(j);
    for (int i = 0; i < view.nx(); ++i) {
      if (s.visible(s.dx(i), dy)) row[i] = value;
    }
  }
}

}  // namespace

void FovParams::validate() const {
  if (!(std::isfinite(hfov_deg) && hfov_deg > 0.0 && hfov_deg < 180.0)) {
    fail("FovParams", "hfov_deg", "must be finite and in (0, 180)", hfov_deg);
  }
  detail::require_non_negative("FovParams", "range_min", range_min);
  if (!(std::isfinite(range_max) && range_max > range_min && range_max <= kMaxCameraRange)) {
    fail("FovParams", "range_max", "must be finite, > range_min and <= 1e6", range_max);
  }
}

void mark_visible_reference(GridView mask, const CameraPose2D& camera, const FovParams& fov,
                            AzimuthReturns ranges) {
  validate_all("mark_visible_reference", "mask", mask, camera, fov, ranges);
  if (mask.empty()) return;
  const Sector sector(mask.geometry(), camera, fov, ranges);
  fill_visible_reference(mask, sector, 1.0f);
}

void mark_visible(GridView mask, const CameraPose2D& camera, const FovParams& fov,
                  AzimuthReturns ranges) {
  validate_all("mark_visible", "mask", mask, camera, fov, ranges);
  if (mask.empty()) return;
  detail::apply_target_from_env();
  const Sector sector(mask.geometry(), camera, fov, ranges);
  fill_visible(mask, sector, 1.0f);
}

void clear_visible_reference(GridView potential_belief, const CameraPose2D& camera,
                             const FovParams& fov, AzimuthReturns ranges) {
  validate_all("clear_visible_reference", "potential_belief", potential_belief, camera, fov,
               ranges);
  if (potential_belief.empty()) return;
  const Sector sector(potential_belief.geometry(), camera, fov, ranges);
  fill_visible_reference(potential_belief, sector, 0.0f);
}

void clear_visible(GridView potential_belief, const CameraPose2D& camera, const FovParams& fov,
                   AzimuthReturns ranges) {
  validate_all("clear_visible", "potential_belief", potential_belief, camera, fov, ranges);
  if (potential_belief.empty()) return;
  detail::apply_target_from_env();
  const Sector sector(potential_belief.geometry(), camera, fov, ranges);
  fill_visible(potential_belief, sector, 0.0f);
}

void visible_spans(const GridGeometry& geometry, const CameraPose2D& camera,
                   const FovParams& fov, AzimuthReturns ranges, std::vector<VisibleSpan>& spans) {
  fov.validate();
  validate_camera(camera);
  validate_ranges("visible_spans", fov, ranges);
  geometry.validate();
  spans.clear();
  if (geometry.nx == 0 || geometry.ny == 0) return;
  detail::apply_target_from_env();
  const Sector sector(geometry, camera, fov, ranges);
  int j0 = 0, j1 = -1;
  sector.candidate_rows(j0, j1);
  uint64_t bits[kRowWords];
  for (int j = j0; j <= j1; ++j) {
    int count = 0;
    const int i0 = classify_row(sector, j, nullptr, 0.0f, bits, count);
    for (int pos = count > 0 ? next_bit(bits, count, 0, true) : count; pos < count;) {
      const int end = next_bit(bits, count, pos, false);
      spans.push_back({j, i0 + pos, i0 + end});
      pos = end < count ? next_bit(bits, count, end, true) : count;
    }
  }
}

}  // namespace spot
#endif  // HWY_ONCE

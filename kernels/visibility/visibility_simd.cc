// The fast kernel of the visibility of grid cells from the camera wedge
// (include/spot/visibility.hpp, docs/model.md V2, V3): the Highway row body
// and its dispatch behind visibility_detail::classify_row. The public entries
// and the validation are in visibility.cc, the per-cell reference in
// visibility_reference.cc.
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
// has FMA, as the AVX2/AVX-512 targets do). visibility.cc and
// visibility_reference.cc carry the same pragma: Sector's inline arithmetic
// (visibility_sector.hpp) is compiled in each of them.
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
    const auto range2_bin = hn::IfThenElse(hn::Lt(cross_g, zero), below,
                                           hn::IfThenElse(hn::Ge(cross_g1, zero), above, at));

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
#include <algorithm>
#include <cstdint>

#include "kernels/visibility/visibility_internal.hpp"

namespace spot {

HWY_EXPORT(SectorRow);

namespace {

using visibility_internal::Sector;

// Narrowest bin for which the SIMD kernel's atan guess is within one bin
// (its error is 1.2e-5 rad); narrower bins take the scalar row walk.
constexpr double kGuessBinWidth = 1e-4;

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

}  // namespace

namespace visibility_detail {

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

}  // namespace visibility_detail

}  // namespace spot
#endif  // HWY_ONCE

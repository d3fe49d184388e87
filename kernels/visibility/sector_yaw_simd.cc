// Camera yaw by occlusion-aware sector urgency (include/spot/camera_yaw.hpp,
// docs/model.md Y1–Y5): the fast binning of the cells (Y3), its Highway row
// pass and, in the HWY_ONCE part, the schedule behind
// yaw_detail::bin_cells_disk. The entry is in sector_yaw.cc, the references
// in sector_yaw_reference.cc.
//
// Bin membership (Y1) is decided by cross products with the bin edge
// directions e_k = (cos kΔ, sin kΔ) from one table: d is in bin k iff
// e_k × d >= 0 and e_{k+1} × d < 0. Every d ≠ 0 is in exactly one bin (the
// sign of e_k × d changes exactly twice around the circle and the two bins
// next to the edge e_k read the same rounded product), so any search that
// ends in a bin satisfying the test finds the same bin: the references start
// from atan2, the fast kernel from a table on the pseudo-angle (within one
// bin) and corrects once, in SIMD. Sums run over the cells in row-major order
// in double in both, so B_k is bit-identical between the fast kernel and the
// brute-force reference given the same ρ_k.
//
// Schedule of the fast kernel: a SIMD pass (OpenMP over the rows of the disk)
// writes each cell's bin, or a dummy slot when the cell does not count, into a
// buffer; a scalar pass on one thread adds U·res² into the bins in cell order.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/visibility/sector_yaw_simd.cc"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#ifndef SPOT_KERNELS_VISIBILITY_SECTOR_YAW_ARGS_
#define SPOT_KERNELS_VISIBILITY_SECTOR_YAW_ARGS_
namespace spot::detail {
// What the SIMD row pass needs: cell centres x = origin_x + (i + ½)·res, the
// camera, the pseudo-angle guess table (per cell: bin g and the direction of
// edge g + 1) and ρ_k.
struct SectorRowArgs {
  double origin_x = 0.0, resolution = 0.0, camera_x = 0.0;
  double rmin2 = 0.0;
  int bins = 0;
  const std::int64_t* guess = nullptr;  // per table cell
  const double* next_cos = nullptr;     // per table cell: edge guess + 1
  const double* next_sin = nullptr;
  int guess_size = 0;
  double guess_scale = 0.0;  // table cells per unit of pseudo-angle
  const double* rho = nullptr;
};
}  // namespace spot::detail
#endif

HWY_BEFORE_NAMESPACE();
// The edge test and the cell centres must round exactly like the scalar
// references: no fused multiply-add here (GCC contracts by default in C++).
#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif
namespace spot {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// out[c] = bin of cell i0 + c of the row at dy (dy2 = dy·dy) when visible
// (r_min² <= d2 <= ρ_k²), else a dummy slot K + (lane mod 64), for c < count.
// The pseudo-angle q ∈ [0, 4) (one unit per quadrant, q = |·|/(|dx| + |dy|))
// picks a cell of the guess table; the bin is that cell's guess g or g + 1,
// and one exact test against edge g + 1 (the same products, in the same
// order, as the scalar BinEdges) decides.
// One vector of cells (x index i, as double) of RowBinsImpl.
template <class D, class DI, class V>
HWY_INLINE hn::Vec<DI> CellBins(D d, DI di, const detail::SectorRowArgs& a, V i, bool upper,
                                double dy, double dy2) {
  const auto zero = hn::Zero(d);
  const auto one = hn::Set(d, 1.0);
  const auto vdy = hn::Set(d, dy);
  const auto ady = hn::Set(d, std::abs(dy));
  const auto K = hn::Set(di, a.bins);
  // Quadrant offsets: dy >= 0: dx >= 0 → 0, dx < 0 → 1; dy < 0: dx < 0 → 2, dx >= 0 → 3.
  const auto base_pos = hn::Set(d, upper ? 0.0 : 3.0);
  const auto base_neg = hn::Set(d, upper ? 1.0 : 2.0);
  // dx = (origin_x + (i + ½)·res) − camera_x, rounded as GridGeometry::cell_centre_x.
  const auto centre = hn::Add(hn::Set(d, a.origin_x),
                              hn::Mul(hn::Add(i, hn::Set(d, 0.5)), hn::Set(d, a.resolution)));
  const auto dx = hn::Sub(centre, hn::Set(d, a.camera_x));
  const auto d2 = hn::Add(hn::Mul(dx, dx), hn::Set(d, dy2));
  const auto adx = hn::Abs(dx);
  const auto negative = hn::Lt(dx, zero);
  // q numerator: the coordinate that grows from 0 across the quadrant.
  const auto num = upper ? hn::IfThenElse(negative, adx, ady) : hn::IfThenElse(negative, ady, adx);
  const auto sum = hn::Add(adx, ady);
  const auto at_camera = hn::Eq(sum, zero);  // dx = dy = 0: bin 0 by definition
  const auto q = hn::Add(hn::IfThenElse(negative, base_neg, base_pos),
                         hn::Div(num, hn::IfThenElse(at_camera, one, sum)));
  // q >= 0, so truncation is floor.
  const auto cell = hn::ConvertTo(di, hn::Min(hn::Mul(q, hn::Set(d, a.guess_scale)),
                                              hn::Set(d, static_cast<double>(a.guess_size - 1))));
  const auto guess = hn::GatherIndex(di, a.guess, cell);
  const auto left = hn::Ge(hn::Sub(hn::Mul(hn::GatherIndex(d, a.next_cos, cell), vdy),
                                   hn::Mul(hn::GatherIndex(d, a.next_sin, cell), dx)),
                           zero);
  auto bin = hn::Add(guess, hn::IfThenElseZero(hn::RebindMask(di, left), hn::Set(di, 1)));
  bin = hn::IfThenZeroElse(hn::Or(hn::Eq(bin, K), hn::RebindMask(di, at_camera)), bin);
  const auto rho = hn::GatherIndex(d, a.rho, bin);
  const auto visible = hn::And(hn::Ge(d2, hn::Set(d, a.rmin2)), hn::Le(d2, hn::Mul(rho, rho)));
  const auto dummy = hn::Add(K, hn::And(hn::Iota(di, 0), hn::Set(di, 63)));
  return hn::IfThenElse(hn::RebindMask(di, visible), bin, dummy);
}

void RowBinsImpl(const detail::SectorRowArgs& a, int i0, int count, double dy, double dy2,
                 std::int64_t* HWY_RESTRICT out) {
  const hn::ScalableTag<double> d;
  const hn::RebindToSigned<decltype(d)> di;
  const int lanes = static_cast<int>(hn::Lanes(d));
  const bool upper = dy >= 0.0;
  const auto step = hn::Set(d, static_cast<double>(lanes));
  auto i = hn::Add(hn::Set(d, static_cast<double>(i0)), hn::Iota(d, 0.0));
  int c = 0;
  for (; c + lanes <= count; c += lanes, i = hn::Add(i, step)) {
    hn::StoreU(CellBins(d, di, a, i, upper, dy, dy2), di, out + c);
  }
  if (c < count) {  // the last, partial vector: never write past `count`
    HWY_ALIGN std::int64_t tail[hn::MaxLanes(di)];
    hn::Store(CellBins(d, di, a, i, upper, dy, dy2), di, tail);
    std::copy(tail, tail + (count - c), out + c);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace spot
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
// The scalar pass after the SIMD one must round like the references too: no
// FMA contraction here either (the pragma in the Highway part above is popped
// with its target attributes by HWY_AFTER_NAMESPACE under GCC).
#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>

#include "kernels/common/parallel.hpp"
#include "kernels/visibility/sector_yaw_internal.hpp"
#include "spot/camera_yaw.hpp"

namespace spot {

HWY_EXPORT(RowBinsImpl);

namespace {

// Slots after the K bins where the fast kernel adds cells that do not count
// (one per SIMD lane, so that they do not form one long dependency chain).
constexpr int kDummySlots = 64;

// Largest-index-first clamp of a real cell coordinate to [lo, hi] as int.
int clamp_index(double v, int lo, int hi) {
  if (!(v > lo)) return lo;
  if (!(v < hi)) return hi;
  return static_cast<int>(v);
}

// Cells of the disk below which the SIMD pass stays on one thread (an OpenMP
// region costs ~3 µs on this machine).
constexpr std::int64_t kParallelCells = 4096;

}  // namespace

namespace yaw_detail {

// B_k over the disk of radius r_s: rows whose centre is within r_s, cells
// within the chord (one cell of margin; the exact test is per cell). Pass 1
// (SIMD, OpenMP over rows) writes every cell's bin or dummy slot; pass 2
// (one thread) adds U·res² in cell order. Each cell's bin does not depend on
// the thread count, and pass 2 visits the counted cells in the same order as
// bin_cells_brute_force and adds the same products, so the sums are
// bit-identical to the reference for any thread count.
void bin_cells_disk(ConstGridView urgency, const CameraPose2D& camera, double range, double rmin2,
                    std::span<const double> rho, SectorYawScratch& s, std::span<double> bins) {
  const int K = s.bins;
  s.accum.assign(K + kDummySlots, 0.0);
  const GridGeometry& g = urgency.geometry();
  const double res = g.resolution;
  const double res2 = res * res;
  // Capacity for the largest disk this grid and range allow, so that a
  // moving camera does not reallocate.
  const double span_rows = std::min<double>(g.ny, 2.0 * range / res + 4.0);
  const double span_cols = std::min<double>(g.nx, 2.0 * range / res + 4.0);
  const auto max_rows = static_cast<std::size_t>(span_rows);
  const auto max_cells = static_cast<std::size_t>(span_rows * span_cols);
  if (s.row_spans.capacity() < 3 * max_rows) s.row_spans.reserve(3 * max_rows);
  if (s.row_offsets.capacity() < max_rows) s.row_offsets.reserve(max_rows);
  if (s.row_bins.size() < max_cells) s.row_bins.resize(max_cells);
  s.row_spans.clear();
  std::int64_t total = 0;
  if (!urgency.empty()) {
    const double range2 = range * range;
    const double fy = (camera.y - g.origin_y) / res - 0.5;  // camera in cell-centre units
    const double fx = (camera.x - g.origin_x) / res - 0.5;
    const double span_cells = range / res;
    const bool reaches = fy + span_cells + 1.0 >= 0.0 && fy - span_cells - 1.0 <= g.ny - 1 &&
                         fx + span_cells + 1.0 >= 0.0 && fx - span_cells - 1.0 <= g.nx - 1;
    const int j0 = clamp_index(std::floor(fy - span_cells) - 1.0, 0, g.ny - 1);
    const int j1 = clamp_index(std::ceil(fy + span_cells) + 1.0, 0, g.ny - 1);
    for (int j = j0; reaches && j <= j1; ++j) {
      const double dy = g.cell_centre_y(j) - camera.y;
      const double dy2 = dy * dy;
      if (dy2 > range2) continue;
      const double half = std::sqrt(range2 - dy2) / res;
      if (fx + half + 1.0 < 0.0 || fx - half - 1.0 > g.nx - 1) continue;
      const int i0 = clamp_index(std::floor(fx - half) - 1.0, 0, g.nx - 1);
      const int i1 = clamp_index(std::ceil(fx + half) + 1.0, 0, g.nx - 1);
      s.row_spans.insert(s.row_spans.end(), {j, i0, i1 - i0 + 1});
      total += i1 - i0 + 1;
    }
  }
  const int rows = static_cast<int>(s.row_spans.size() / 3);
  if (s.row_bins.size() < static_cast<std::size_t>(total)) s.row_bins.resize(total);  // defensive
  s.row_offsets.resize(rows);
  std::int64_t offset = 0;
  for (int r = 0; r < rows; ++r) {
    s.row_offsets[r] = offset;
    offset += s.row_spans[3 * r + 2];
  }
  detail::SectorRowArgs args;
  args.origin_x = g.origin_x;
  args.resolution = res;
  args.camera_x = camera.x;
  args.rmin2 = rmin2;
  args.bins = K;
  args.guess = s.guess.data();
  args.next_cos = s.next_cos.data();
  args.next_sin = s.next_sin.data();
  args.guess_size = static_cast<int>(s.guess.size());
  args.guess_scale = s.guess_scale;
  args.rho = rho.data();
  const int* spans = s.row_spans.data();
  const std::int64_t* offsets = s.row_offsets.data();
  std::int64_t* cell_bins = s.row_bins.data();
  const auto row_bins = [&](int r) {
    const double dy = g.cell_centre_y(spans[3 * r]) - camera.y;
    HWY_DYNAMIC_DISPATCH(RowBinsImpl)
    (args, spans[3 * r + 1], spans[3 * r + 2], dy, dy * dy, cell_bins + offsets[r]);
  };
  // Rows are independent. No region at one thread (libgomp allocates a team
  // for each one entered).
  if (total >= kParallelCells && detail::team_worthwhile()) {
#pragma omp parallel for schedule(static)
    for (int r = 0; r < rows; ++r) row_bins(r);
  } else {
    for (int r = 0; r < rows; ++r) row_bins(r);
  }
  double* accum = s.accum.data();
  for (int r = 0; r < rows; ++r) {
    const float* row = urgency.row(spans[3 * r]) + spans[3 * r + 1];
    const std::int64_t* k = cell_bins + offsets[r];
    const int count = spans[3 * r + 2];
    for (int c = 0; c < count; ++c) accum[k[c]] += static_cast<double>(row[c]) * res2;
  }
  std::copy(s.accum.begin(), s.accum.begin() + K, bins.begin());
}

}  // namespace yaw_detail

}  // namespace spot
#endif  // HWY_ONCE

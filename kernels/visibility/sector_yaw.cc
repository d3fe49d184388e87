// Camera yaw by occlusion-aware sector urgency (include/spot/camera_yaw.hpp,
// docs/model.md Y1–Y5): the parameters, the exact bin of a direction, the
// circular sliding window, the fast kernel and the three references.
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
#define HWY_TARGET_INCLUDE "kernels/visibility/sector_yaw.cc"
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
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "kernels/common/dispatch_internal.hpp"
#include "kernels/common/grid_ray_walk.hpp"
#include "spot/camera_yaw.hpp"
#include "spot/error.hpp"

namespace spot {

HWY_EXPORT(RowBinsImpl);

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Relative tolerance under which two window sums count as a tie (Y5).
constexpr double kTieTolerance = 1e-12;

// ---------------------------------------------------------------- validation

void validate_view(const char* name, ConstGridView view) {
  view.geometry().validate();
  if (!view.empty() && (view.data() == nullptr || view.stride() < view.nx())) {
    throw InvalidArgument(std::string(name) + ": must have data and stride >= nx (got stride " +
                          std::to_string(view.stride()) + ", nx " + std::to_string(view.nx()) +
                          ")");
  }
}

void validate_inputs(ConstGridView urgency, std::span<const ObstacleUrgency> obstacles,
                     const CameraPose2D& camera, const SectorYawParams& params) {
  params.validate();
  validate_view("urgency", urgency);
  detail::require_finite("CameraPose2D", "x", camera.x);
  detail::require_finite("CameraPose2D", "y", camera.y);
  for (const ObstacleUrgency& o : obstacles) {
    detail::require_finite("ObstacleUrgency", "x", o.x);
    detail::require_finite("ObstacleUrgency", "y", o.y);
    detail::require_non_negative("ObstacleUrgency", "value", o.value);
  }
}

void validate_occupancy(ConstGridView occupancy, float occupied_threshold) {
  validate_view("occupancy", occupancy);
  detail::require_finite("sector_yaw", "occupied_threshold", occupied_threshold);
}

// ------------------------------------------------------------------ bins (Y1)

// Slots after the K bins where the fast kernel adds cells that do not count
// (one per SIMD lane, so that they do not form one long dependency chain).
constexpr int kDummySlots = 64;

// Fills the direction tables for K bins (once per K) and sizes the outputs.
void build_guess_table(SectorYawScratch& s);

void prepare(const SectorYawParams& params, SectorYawResult& result) {
  const int K = params.bin_count();
  SectorYawScratch& s = result.scratch;
  if (s.bins != K) {
    s.edge_cos.resize(K + 1);
    s.edge_sin.resize(K + 1);
    s.ray_cos.resize(K);
    s.ray_sin.resize(K);
    for (int k = 0; k < K; ++k) {
      const double edge = kTwoPi * k / K;
      const double centre = kTwoPi * (k + 0.5) / K;
      s.edge_cos[k] = std::cos(edge);
      s.edge_sin[k] = std::sin(edge);
      s.ray_cos[k] = std::cos(centre);
      s.ray_sin[k] = std::sin(centre);
    }
    s.edge_cos[K] = s.edge_cos[0];  // so that edge k + 1 needs no wrap
    s.edge_sin[K] = s.edge_sin[0];
    s.bins = K;
    build_guess_table(s);
  }
  result.bins.assign(K, 0.0);
  result.curve.resize(K);
  result.window_bins = params.window_bins();
  result.bin_width = params.bin_width();
}

// The exact bin of direction (dx, dy) against the edge table (Y1).
class BinEdges {
 public:
  explicit BinEdges(const SectorYawScratch& s)
      : cos_(s.edge_cos.data()), sin_(s.edge_sin.data()), count_(s.bins) {}

  int count() const { return count_; }
  int next(int k) const { return k + 1 == count_ ? 0 : k + 1; }
  int prev(int k) const { return k == 0 ? count_ - 1 : k - 1; }

  // d on or to the left of edge k: e_k × d >= 0.
  bool left_of(int k, double dx, double dy) const { return cos_[k] * dy - sin_[k] * dx >= 0.0; }

  // From a nearby bin guess to the bin of d (d ≠ 0).
  int settle(int k, double dx, double dy) const {
    while (!left_of(k, dx, dy)) k = prev(k);
    while (left_of(next(k), dx, dy)) k = next(k);
    return k;
  }

  // Bin of d; the cell or obstacle at the camera position itself is in bin 0.
  int bin_of(double dx, double dy) const {
    if (dx == 0.0 && dy == 0.0) return 0;
    double azimuth = std::atan2(dy, dx);
    if (azimuth < 0.0) azimuth += kTwoPi;
    int guess = static_cast<int>(azimuth / kTwoPi * count_);
    guess = std::clamp(guess, 0, count_ - 1);
    return settle(guess, dx, dy);
  }

 private:
  const double* cos_;
  const double* sin_;
  int count_;
};

// The pseudo-angle q ∈ [0, 4) of the SIMD row pass, cut into M cells of
// width ≤ Δ/4 (q grows at least half as fast as the angle, so a cell spans
// ≤ Δ/2). guess[c] is the exact bin of the direction at q_c − ε, ε = 1e-9:
// a computed q in cell c (error < 1e-15) lies in [q_c − ε, q_{c+1}), which
// holds at most one edge, g + 1, and is ≥ ε away from edge g, so the bin is
// g or g + 1 and the test against edge g + 1 is robust.
void build_guess_table(SectorYawScratch& s) {
  const int K = s.bins;
  const int M = static_cast<int>(std::ceil(16.0 * K / kTwoPi));
  constexpr double kEpsilon = 1e-9;
  s.guess.resize(M);
  s.next_cos.resize(M);
  s.next_sin.resize(M);
  s.guess_scale = M / 4.0;
  const BinEdges edges(s);
  for (int c = 0; c < M; ++c) {
    double q = 4.0 * c / M - kEpsilon;
    if (q < 0.0) q += 4.0;
    const int quadrant = std::min(3, static_cast<int>(q));
    const double f = q - quadrant;
    const double dx[4] = {1.0 - f, -f, -(1.0 - f), f};
    const double dy[4] = {f, 1.0 - f, -f, -(1.0 - f)};
    const int g = edges.bin_of(dx[quadrant], dy[quadrant]);
    s.guess[c] = g;
    s.next_cos[c] = s.edge_cos[g + 1];  // entry K is edge 0
    s.next_sin[c] = s.edge_sin[g + 1];
  }
}

// Visible at squared distance d2 in a bin of visible radius rho (Y3).
inline bool within(double d2, double rmin2, double rho) { return d2 >= rmin2 && d2 <= rho * rho; }

// Unit directions from the camera to each obstacle (+x for one at the camera).
void obstacle_directions(std::span<const ObstacleUrgency> obstacles, const CameraPose2D& camera,
                         SectorYawScratch& s) {
  s.obstacle_cos.resize(obstacles.size());
  s.obstacle_sin.resize(obstacles.size());
  s.obstacle_reach.resize(obstacles.size());
  for (std::size_t o = 0; o < obstacles.size(); ++o) {
    const double dx = obstacles[o].x - camera.x, dy = obstacles[o].y - camera.y;
    const double r = std::sqrt(dx * dx + dy * dy);
    s.obstacle_cos[o] = r > 0.0 ? dx / r : 1.0;
    s.obstacle_sin[o] = r > 0.0 ? dy / r : 0.0;
  }
}

// Adds U_r^o of every obstacle in range, r_min ≤ r_o ≤ r_s, and unoccluded,
// r_o ≤ reach[o] (the free distance toward it; empty: no occlusion test), in
// span order (Y3); records which ones counted.
void add_obstacles(std::span<const ObstacleUrgency> obstacles, const CameraPose2D& camera,
                   double rmin2, double range, std::span<const double> reach, const BinEdges& edges,
                   std::span<double> bins, std::vector<std::uint8_t>& counted) {
  counted.resize(obstacles.size());
  for (std::size_t o = 0; o < obstacles.size(); ++o) {
    const double dx = obstacles[o].x - camera.x, dy = obstacles[o].y - camera.y;
    const double d2 = dx * dx + dy * dy;
    const bool visible = within(d2, rmin2, range) && (reach.empty() || within(d2, 0.0, reach[o]));
    counted[o] = visible ? 1 : 0;
    if (visible) bins[edges.bin_of(dx, dy)] += obstacles[o].value;
  }
}

void require_finite_bins(std::span<const double> bins) {
  for (double b : bins) {
    if (!std::isfinite(b)) {
      throw InvalidArgument(
          "urgency: the sector sums are not finite (non-finite or huge U_p "
          "values in range of the camera)");
    }
  }
}

// ------------------------------------------------------ windows and θ* (Y4, Y5)

// S_m by a circular sliding window; θ* is the middle of the first run of
// windows within the tie tolerance of the maximum (a single hot cell makes W
// windows tie: their middle points at it), or window 0 if all tie.
void best_window(SectorYawResult& r) {
  const int K = static_cast<int>(r.bins.size());
  const int W = r.window_bins;
  const std::vector<double>& B = r.bins;
  std::vector<double>& S = r.curve;
  double s = 0.0, scale = 0.0;
  for (int k = 0; k < W; ++k) s += B[k];
  for (int k = 0; k < K; ++k) scale += std::abs(B[k]);
  S[0] = s;
  for (int m = 1; m < K; ++m) {
    const int enter = m - 1 + W < K ? m - 1 + W : m - 1 + W - K;
    s = s - B[m - 1] + B[enter];
    S[m] = s;
  }
  double best = S[0];
  for (int m = 1; m < K; ++m) best = std::max(best, S[m]);
  const double floor_value = best - kTieTolerance * scale;
  auto tie = [&](int m) { return S[m] >= floor_value; };
  int start = -1;
  for (int m = 0; m < K; ++m) {
    if (tie(m) && !tie(m == 0 ? K - 1 : m - 1)) {
      start = m;
      break;
    }
  }
  int length = 1;
  if (start < 0) {
    start = 0;  // every window ties
  } else {
    while (length < K && tie((start + length) % K)) ++length;
  }
  const double middle = start + 0.5 * (length - 1);
  r.best_window = (start + (length - 1) / 2) % K;
  r.best_value = best;
  double yaw = std::remainder((middle + 0.5 * W) * r.bin_width, kTwoPi);
  if (yaw <= -std::numbers::pi) yaw += kTwoPi;
  r.best_yaw = yaw;
}

// --------------------------------------------------------- grid ray marching

// Visits, in order, the cells of grid g that the ray (x0, y0) + t·(ux, uy),
// t ∈ [0, tmax], passes through, with the t at which it enters each, on the
// one grid walk (kernels/common/grid_ray_walk.hpp: diagonal step at an exact
// corner, accumulated boundaries). Stops when visit(i, j, t) returns true, or
// before the first cell entered after min(tmax, the grid's exit).
template <typename Visit>
void march(const GridGeometry& g, double x0, double y0, double ux, double uy, double tmax,
           Visit&& visit) {
  const detail::RayClip clip = detail::clip_ray_to_grid(g, x0, y0, ux, uy, tmax);
  if (!clip.hit) return;
  detail::walk_grid_ray(g, x0, y0, ux, uy, clip, [&](int i, int j, double t_in, double) {
    return !(t_in <= clip.t1) || visit(i, j, t_in);
  });
}

bool occupied_cell(ConstGridView occupancy, float threshold, int i, int j) {
  return occupancy.row(j)[i] >= threshold;
}

bool camera_in_wall(ConstGridView occupancy, float threshold, const CameraPose2D& camera) {
  const GridGeometry& g = occupancy.geometry();
  if (occupancy.empty()) return false;
  const double fi = (camera.x - g.origin_x) / g.resolution;
  const double fj = (camera.y - g.origin_y) / g.resolution;
  if (!(fi >= 0.0 && fj >= 0.0 && fi < g.nx && fj < g.ny)) return false;
  return occupied_cell(occupancy, threshold, static_cast<int>(fi), static_cast<int>(fj));
}

// Line of sight from the camera to point (x, y): no occupied cell is entered
// before the point's own cell (or before the point, if outside the grid).
bool line_of_sight(ConstGridView occupancy, float threshold, const CameraPose2D& camera, double x,
                   double y) {
  const GridGeometry& g = occupancy.geometry();
  const double dx = x - camera.x, dy = y - camera.y;
  const double dist = std::sqrt(dx * dx + dy * dy);
  if (dist == 0.0) return true;
  const int ti = static_cast<int>(std::floor((x - g.origin_x) / g.resolution));
  const int tj = static_cast<int>(std::floor((y - g.origin_y) / g.resolution));
  bool visible = true;
  march(g, camera.x, camera.y, dx / dist, dy / dist, dist, [&](int i, int j, double t) {
    if ((i == ti && j == tj) || t >= dist) return true;
    if (occupied_cell(occupancy, threshold, i, j)) {
      visible = false;
      return true;
    }
    return false;
  });
  return visible;
}

// Distance from the camera along unit direction (ux, uy) to the first
// occupied cell, capped at `range` (0 when the camera's own cell is occupied).
double ray_reach(ConstGridView occupancy, float threshold, const CameraPose2D& camera, double ux,
                 double uy, double range) {
  double hit = range;
  march(occupancy.geometry(), camera.x, camera.y, ux, uy, range, [&](int i, int j, double t) {
    if (!occupied_cell(occupancy, threshold, i, j)) return false;
    hit = std::min(range, t);
    return true;
  });
  return hit;
}

// ρ_k (Y2) and the obstacles' reach by marching through the occupancy grid.
void march_fan(ConstGridView occupancy, float threshold, const CameraPose2D& camera, double range,
               std::span<const ObstacleUrgency> obstacles, SectorYawScratch& s,
               std::span<double> rho) {
  for (int k = 0; k < s.bins; ++k) {
    rho[k] = ray_reach(occupancy, threshold, camera, s.ray_cos[k], s.ray_sin[k], range);
  }
  obstacle_directions(obstacles, camera, s);
  for (std::size_t o = 0; o < obstacles.size(); ++o) {
    s.obstacle_reach[o] =
        ray_reach(occupancy, threshold, camera, s.obstacle_cos[o], s.obstacle_sin[o], range);
  }
}

// B_k from cells by brute force over the whole urgency grid (Y3); visible(i,
// j, d2, k) says whether cell (i, j) at squared distance d2 in bin k counts.
// Cells beyond max_d2 are skipped before binning (they never count).
template <typename Visible>
void bin_cells_brute_force(ConstGridView urgency, const CameraPose2D& camera, const BinEdges& edges,
                           double max_d2, Visible&& visible, std::span<double> bins) {
  const GridGeometry& g = urgency.geometry();
  const double res2 = g.resolution * g.resolution;
  for (int j = 0; j < g.ny; ++j) {
    const float* row = urgency.row(j);
    const double dy = g.cell_centre_y(j) - camera.y;
    for (int i = 0; i < g.nx; ++i) {
      const double dx = g.cell_centre_x(i) - camera.x;
      const double d2 = dx * dx + dy * dy;
      if (d2 > max_d2) continue;
      const int k = edges.bin_of(dx, dy);
      if (visible(i, j, d2, k)) bins[k] += static_cast<double>(row[i]) * res2;
    }
  }
}

// ------------------------------------------------------ fast binning (Y3)

// Largest-index-first clamp of a real cell coordinate to [lo, hi] as int.
int clamp_index(double v, int lo, int hi) {
  if (!(v > lo)) return lo;
  if (!(v < hi)) return hi;
  return static_cast<int>(v);
}

// Cells of the disk below which the SIMD pass stays on one thread (an OpenMP
// region costs ~3 µs on this machine).
constexpr std::int64_t kParallelCells = 4096;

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
#pragma omp parallel for schedule(static) if (total >= kParallelCells)
  for (int r = 0; r < rows; ++r) {
    const double dy = g.cell_centre_y(spans[3 * r]) - camera.y;
    HWY_DYNAMIC_DISPATCH(RowBinsImpl)
    (args, spans[3 * r + 1], spans[3 * r + 2], dy, dy * dy, cell_bins + offsets[r]);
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

}  // namespace

// ------------------------------------------------------------------ params

void SectorYawParams::validate() const {
  if (!(fov.hfov_deg > 0.0 && fov.hfov_deg < 180.0)) {
    throw InvalidArgument("SectorYawParams.fov.hfov_deg: must be in (0, 180) (got " +
                          std::to_string(fov.hfov_deg) + ")");
  }
  detail::require_non_negative("SectorYawParams.fov", "range_min", fov.range_min);
  detail::require_finite("SectorYawParams.fov", "range_max", fov.range_max);
  if (!(fov.range_max > fov.range_min)) {
    throw InvalidArgument("SectorYawParams.fov.range_max: must be > range_min (got " +
                          std::to_string(fov.range_max) + ")");
  }
  detail::require_range("SectorYawParams", "bin_deg", bin_deg, 0.01, 1.0);
  detail::require_non_negative("SectorYawParams", "range", range);
  if (range != 0.0 && !(range > fov.range_min)) {
    throw InvalidArgument(
        "SectorYawParams.range: must be 0 (= fov.range_max) or > "
        "fov.range_min (got " +
        std::to_string(range) + ")");
  }
}

int SectorYawParams::bin_count() const {
  // A hair below the exact quotient, so that 360/bin_deg = 360.0000000001
  // from rounding still gives 360 bins.
  return std::clamp(static_cast<int>(std::ceil(360.0 / bin_deg - 1e-9)), 1, kMaxSectorBins);
}

double SectorYawParams::bin_width() const { return kTwoPi / bin_count(); }

int SectorYawParams::window_bins() const {
  const double w = std::round(fov.hfov_deg * std::numbers::pi / 180.0 / bin_width());
  return std::clamp(static_cast<int>(w), 1, bin_count());
}

double SectorYawParams::sensing_range() const { return range == 0.0 ? fov.range_max : range; }

double SectorYawResult::window_yaw(int m) const {
  double yaw = std::remainder((m + 0.5 * window_bins) * bin_width, kTwoPi);
  if (yaw <= -std::numbers::pi) yaw += kTwoPi;
  return yaw;
}

// ------------------------------------------------------------------ kernels

void sector_yaw(const OcclusionScene& scene, ConstGridView urgency,
                std::span<const ObstacleUrgency> obstacles, const CameraPose2D& camera,
                const SectorYawParams& params, SectorYawResult& result) {
  validate_inputs(urgency, obstacles, camera, params);
  prepare(params, result);
  SectorYawScratch& s = result.scratch;
  const double range = params.sensing_range();
  const double rmin2 = params.fov.range_min * params.fov.range_min;
  result.visible_radius.resize(s.bins);
  scene.cast_rays(camera.x, camera.y, s.ray_cos, s.ray_sin, range, result.visible_radius);
  obstacle_directions(obstacles, camera, s);
  scene.cast_rays(camera.x, camera.y, s.obstacle_cos, s.obstacle_sin, range, s.obstacle_reach);
  detail::apply_target_from_env();
  bin_cells_disk(urgency, camera, range, rmin2, result.visible_radius, s, result.bins);
  const BinEdges edges(s);
  add_obstacles(obstacles, camera, rmin2, range, s.obstacle_reach, edges, result.bins,
                result.obstacle_visible);
  require_finite_bins(result.bins);
  best_window(result);
}

namespace {

// Y3–Y5 by brute force over every cell for the radii in result.visible_radius.
void brute_force_from_radii(ConstGridView urgency, std::span<const ObstacleUrgency> obstacles,
                            const CameraPose2D& camera, const SectorYawParams& params,
                            std::span<const double> obstacle_reach, SectorYawResult& result) {
  const double rmin2 = params.fov.range_min * params.fov.range_min;
  const BinEdges edges(result.scratch);
  const std::vector<double>& rho = result.visible_radius;
  const double max_rho = *std::max_element(rho.begin(), rho.end());
  bin_cells_brute_force(
      urgency, camera, edges, max_rho * max_rho,
      [&](int, int, double d2, int k) { return within(d2, rmin2, rho[k]); }, result.bins);
  add_obstacles(obstacles, camera, rmin2, params.sensing_range(), obstacle_reach, edges,
                result.bins, result.obstacle_visible);
  require_finite_bins(result.bins);
  best_window(result);
}

}  // namespace

void sector_yaw_from_radii_reference(ConstGridView urgency,
                                     std::span<const ObstacleUrgency> obstacles,
                                     const CameraPose2D& camera, const SectorYawParams& params,
                                     std::span<const double> visible_radius,
                                     SectorYawResult& result) {
  validate_inputs(urgency, obstacles, camera, params);
  const int K = params.bin_count();
  if (static_cast<int>(visible_radius.size()) != K) {
    throw InvalidArgument("visible_radius: must have bin_count() = " + std::to_string(K) +
                          " values (got " + std::to_string(visible_radius.size()) + ")");
  }
  for (double r : visible_radius) {
    if (!(r >= 0.0) || std::isinf(r)) {
      throw InvalidArgument("visible_radius: must be finite and >= 0 (got " + std::to_string(r) +
                            ")");
    }
  }
  prepare(params, result);
  if (result.visible_radius.data() != visible_radius.data()) {
    result.visible_radius.assign(visible_radius.begin(), visible_radius.end());
  }
  brute_force_from_radii(urgency, obstacles, camera, params, {}, result);
}

void sector_yaw_fan_reference(ConstGridView occupancy, float occupied_threshold,
                              ConstGridView urgency, std::span<const ObstacleUrgency> obstacles,
                              const CameraPose2D& camera, const SectorYawParams& params,
                              SectorYawResult& result) {
  validate_inputs(urgency, obstacles, camera, params);
  validate_occupancy(occupancy, occupied_threshold);
  prepare(params, result);
  result.visible_radius.resize(result.scratch.bins);
  march_fan(occupancy, occupied_threshold, camera, params.sensing_range(), obstacles,
            result.scratch, result.visible_radius);
  brute_force_from_radii(urgency, obstacles, camera, params, result.scratch.obstacle_reach, result);
}

void sector_yaw_reference(ConstGridView occupancy, float occupied_threshold, ConstGridView urgency,
                          std::span<const ObstacleUrgency> obstacles, const CameraPose2D& camera,
                          const SectorYawParams& params, SectorYawResult& result) {
  validate_inputs(urgency, obstacles, camera, params);
  validate_occupancy(occupancy, occupied_threshold);
  prepare(params, result);
  result.visible_radius.clear();
  SectorYawScratch& s = result.scratch;
  const double range = params.sensing_range();
  const double rmin2 = params.fov.range_min * params.fov.range_min;
  const BinEdges edges(s);
  const bool blind = camera_in_wall(occupancy, occupied_threshold, camera);
  if (!blind) {
    const GridGeometry& g = urgency.geometry();
    bin_cells_brute_force(
        urgency, camera, edges, range * range,
        [&](int i, int j, double d2, int) {
          return within(d2, rmin2, range) && line_of_sight(occupancy, occupied_threshold, camera,
                                                           g.cell_centre_x(i), g.cell_centre_y(j));
        },
        result.bins);
  }
  obstacle_directions(obstacles, camera, s);
  for (std::size_t o = 0; o < obstacles.size(); ++o) {
    s.obstacle_reach[o] = blind ? 0.0
                                : ray_reach(occupancy, occupied_threshold, camera,
                                            s.obstacle_cos[o], s.obstacle_sin[o], range);
  }
  add_obstacles(obstacles, camera, rmin2, range, s.obstacle_reach, edges, result.bins,
                result.obstacle_visible);
  require_finite_bins(result.bins);
  best_window(result);
}

}  // namespace spot
#endif  // HWY_ONCE

// spot/visible_region.hpp — the occlusion-aware observation region of J_v
// (docs/model.md R4, R5; issue #14): the urgency a camera at a point could
// see, cells in range and in line of sight through the known occupancy, and
// the lazily filled B-spline lattice of it that the optimizer evaluates.
//
// The paper's region (spot/region.hpp, R1) is the whole disk of radius r_s
// around a control point, walls or not; its gradient pulls the trajectory
// toward never-seen space wherever it lies, including behind the nearest
// wall (tests/planner/blind_corner_test.cpp). The visible region counts only
// what a camera at the point could see, so its gradient points to where more
// can be seen: away from the inner wall before a blind corner, into a
// doorway's line of sight.
//
// (R4) V(p) = Σ_k Δθ · Σ_{m < M_k(p)} Ū(cell(s_km)) · ρ_m · Δρ, the polar
// sum over K rays from p of the field U (a density >= 0, e.g. U_p) on the
// region's own grid of blocks of c × c cells (c = the `cell` parameter over
// the resolution):
//   Ū(block) = the mean of max(U, 0) over the block's cells (the cells that
//   exist, at the window's edge); a block holding an occupied cell
//   (occupied >= 0.5) is a wall;
//   θ_k = 2π(k + ½)/K, Δθ = 2π/K, ρ_m = (m + ½)·Δρ, m < ⌊r_s/Δρ⌋,
//   s_km = p + ρ_m·(cos θ_k, sin θ_k), the m-th sample of ray k;
//   M_k(p) the index of the first sample that is outside the window or in a
//   wall block: ray k stops there (a wall hides what is behind it; nothing
//   beyond the window is modelled).
// Blocks make the walk cheap (one gather per sample and lane, Δρ = the block
// side by default) and conservative: a wall thickened to whole blocks hides
// a little more, and a ray stepping one block at a time cannot step over a
// wall except where it clips a block's corner. Sample positions are in
// fixed point, 1/65536 of a block, from the rounded start p and the rounded
// step of each ray, so that the scalar reference and the SIMD kernel visit
// exactly the same blocks; only the summation differs (double against
// float). With nothing occupied, V is a midpoint rule for the disk sum (R1)
// of radius r_s.
//
// V is piecewise constant in p (samples jump from block to block), so the
// optimizer never sees it directly: (R5) is a C² surrogate with an exact
// gradient.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "spot/export.hpp"
#include "spot/grid.hpp"

namespace spot SPOT_API {

// Largest number of rays and of samples per ray.
inline constexpr int kMaxVisibleRays = 4096;
inline constexpr int kMaxVisibleSamples = 65536;

// Parameters of (R4). validate() throws spot::InvalidArgument naming the field.
struct VisibleRegionParams {
  double range = 6.0;  // m: r_s, the sensing range (PlannerParams::sensor.range_max); finite > 0
  int rays = 32;       // K, a multiple of 16 in [16, kMaxVisibleRays]
  double cell = 0.2;   // m: block side, rounded to c >= 1 cells of the grid; 0 = one cell
  double step = 0.0;   // m: Δρ; 0 = the block side; else finite in (0, range]
  void validate() const;
};

// c of (R4): max(1, round(cell/resolution)).
int visible_block_cells(const VisibleRegionParams& params, double resolution);

// (R4) in scalar double (the definition the fast path is tested against;
// builds the blocks on every call). `urgency` and `occupied` must have the
// same geometry. Throws InvalidArgument for empty or mismatched grids, a
// non-finite point or cell, bad params or more than kMaxVisibleSamples
// samples per ray.
double visible_value_reference(ConstGridView urgency, ConstGridView occupied, double x, double y,
                               const VisibleRegionParams& params);

// The fast (R4): set_field builds the blocks once (Ū, walls as −1, one
// float per block); a query runs the rays in SIMD lanes (Highway, runtime
// dispatch), one gather per sample and lane, a ray group finishing when all
// its rays have stopped. Sums in float per lane, then in double over rays:
// against visible_value_reference it differs by float rounding (tested
// <= 1e-5 of π r_s²·max U). Queries are const and thread-safe.
class VisibleRegion {
 public:
  VisibleRegion() = default;

  // Builds the blocks of `urgency` and `occupied` (same geometry) and the
  // ray tables: O(cells), OpenMP over block rows for large grids. Allocates
  // only when the blocks or K are more than any before. Throws
  // InvalidArgument for bad params, empty or mismatched grids, a non-finite
  // urgency cell (naming it), more than kMaxVisibleSamples samples per ray
  // or a window wider than 32767 blocks (the fixed-point positions).
  void set_field(ConstGridView urgency, ConstGridView occupied, const VisibleRegionParams& params);
  bool has_field() const { return has_field_; }
  const GridGeometry& geometry() const { return geometry_; }
  const VisibleRegionParams& params() const { return params_; }
  // Δρ in metres (params().step, or the block side when that is 0).
  double step() const { return step_; }

  // (R4) at (x, y), in m²·[U]. Throws InvalidArgument for a non-finite point
  // or without a field. At most K/lanes · M gathers (K = 32, M = 30).
  double value(double x, double y) const;
  // values[k] = (R4) at points[k] (same sizes). Allocates nothing.
  void evaluate(std::span<const std::array<double, 2>> points, std::span<double> values) const;

 private:
  void require_field(const char* where) const;

  bool has_field_ = false;
  GridGeometry geometry_{};         // the grid's
  GridGeometry blocks_geometry_{};  // the blocks': resolution c·res
  VisibleRegionParams params_{};
  double step_ = 0.0;
  std::vector<float> blocks_;  // Ū per block, −1 for a wall; row-major, blocks_geometry_.nx per row
  int samples_ = 0;            // M = ⌊r_s/Δρ⌋
  std::vector<std::int32_t> du_;  // per ray: step in 1/65536 cell, x then y (2K)
  std::vector<float> weight_;     // per sample: ρ_m·Δρ·Δθ (M)
};

// (R5) J_v's surrogate on the visible region: nodes n_kl = origin + (k·h,
// l·h) for k, l = −1 … L (L = ⌈extent/h⌉ + 1) hold V(n_kl) (R4), filled
// lazily (a node is computed the first time a query needs it and kept until
// reset), and
//   V^lat(x, y) = Σ_{a,b=0..3} V(n_(i−1+a, j−1+b)) · B_a(t) · B_b(s),
// the uniform cubic B-spline on the lattice cell (i, j) containing (x, y),
// t, s ∈ [0, 1) its local coordinates, B_0 = (1−t)³/6, B_1 = (3t³ − 6t² +
// 4)/6, B_2 = (−3t³ + 3t² + 3t + 1)/6, B_3 = t³/6. V^lat is C² and smooths
// V over ~2h (a quasi-interpolant, not an interpolant: V^lat(n) = (V(n−1) +
// 4V(n) + V(n+1))/6 along each axis); query() returns its exact gradient, so
// a line search sees a value and a gradient that agree. (x, y) are clamped
// to the window's extent first (outside it, V^lat is constant along the
// clamped axis and its gradient there is 0). A node's value depends only on
// its position, never on the order of the queries, so results are
// deterministic. Not thread-safe: one lattice per thread (queries write the
// cache).
class VisibleLattice {
 public:
  VisibleLattice() = default;

  // Binds to `region` (which must have a field and outlive the queries) and
  // forgets every node, O(1). Allocates only when the lattice has more nodes
  // than any before. Throws InvalidArgument for a region without a field or
  // h not finite in [resolution, range].
  void reset(const VisibleRegion& region, double spacing);
  bool bound() const { return region_ != nullptr; }
  double spacing() const { return h_; }

  // V^lat at (x, y); its gradient into *gx, *gy when both are non-null.
  // Throws InvalidArgument for a non-finite point or before reset().
  double query(double x, double y, double* gx, double* gy) const;

  // Nodes computed since reset() (each costs one (R4) evaluation).
  long nodes_computed() const { return computed_; }

 private:
  // Makes the 4 × 4 nodes of lattice cell (i, j) valid; returns the index
  // of node (i − 1, j − 1) in values_ (rows of lx_ + 2).
  std::size_t cell_nodes(int i, int j) const;

  const VisibleRegion* region_ = nullptr;
  double h_ = 0.0, inv_h_ = 0.0, ox_ = 0.0, oy_ = 0.0;
  double u_max_ = 0.0, v_max_ = 0.0;  // the window's extent in lattice units
  int lx_ = 0, ly_ = 0;               // L per axis: node indices −1 … L
  std::uint32_t generation_ = 0;
  mutable std::vector<double> values_;           // V per node, (L + 2)² (row-major)
  mutable std::vector<std::uint32_t> node_gen_;  // valid iff == generation_
  mutable std::vector<std::uint32_t> cell_gen_;  // all 16 nodes of cell valid iff == generation_
  mutable long computed_ = 0;
};

}  // namespace SPOT_API

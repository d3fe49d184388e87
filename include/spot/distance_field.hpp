// spot/distance_field.hpp — exact Euclidean distance transform of a 2-D
// occupancy grid and the distance field the optimizer's collision cost J_c
// queries (docs/model.md (D1)–(D3), SPEC 3.3).
//
// Distances are between cell centres: a cell's distance is res·sqrt(Δi² + Δj²)
// to the nearest occupied cell (0 in occupied cells). The squared distance in
// cell units is an integer, computed exactly by every variant; the variants
// differ only in the rounding of res·sqrt(·).
#pragma once

#include <cstdint>
#include <vector>

#include "spot/export.hpp"
#include "spot/grid.hpp"

namespace spot SPOT_API {

// Distance written where no occupied cell exists (empty map), and the largest
// distance ever written, in m: every distance is min(d, kDistanceCap).
inline constexpr double kDistanceCap = 1.0e4;

// Occupancy threshold of the distance transforms: a cell is occupied when its
// value is >= 0.5 (the inflated map holds 1 / 0). Anything else, NaN
// included, is free.
inline constexpr float kOccupiedThreshold = 0.5f;

// (D1) distance(i, j) = min(kDistanceCap, res · min_{(p, q) occupied}
// sqrt((i − p)² + (j − q)²)), with the minimum over the empty set = +∞.
// Felzenszwalb–Huttenlocher (Theory of Computing 8, 2012): the 1-D transform
// of each column, then the lower envelope of the parabolas g(q)² + (i − q)²
// along each row, in double precision (the definition). Cost O(nx·ny).
// Preconditions (else spot::InvalidArgument naming the argument): same nx,
// ny and resolution for both views, valid geometry, non-null data and
// stride >= nx for a non-empty grid. `distance` may be `occupied` (in place).
// It allocates its scratch (this is the reference).
void distance_transform_reference(ConstGridView occupied, GridView distance);

// (D2) The signed variant: distance(i, j) = (D1) in free cells, and
// −(res · distance to the nearest free cell centre − res) in occupied cells,
// i.e. 0 on an obstacle's boundary cells and decreasing by about res per cell
// towards its inside (Fast-Planner's convention: continuous across the
// boundary, a non-zero gradient inside obstacles). An all-occupied map gives
// −kDistanceCap everywhere. Same preconditions, cost two transforms.
void signed_distance_transform_reference(ConstGridView occupied, GridView distance);

// Scratch of the fast transforms. Calls after the first on a grid of the same
// or smaller size, with the same or a smaller thread count, do not allocate.
class DistanceTransformWorkspace {
 public:
  DistanceTransformWorkspace() = default;
  // Reserves for grids up to max_nx × max_ny and `threads` OpenMP threads
  // (0: omp_get_max_threads()).
  DistanceTransformWorkspace(int max_nx, int max_ny, int threads = 0);
  void reserve(int nx, int ny, int threads);

 private:
  friend struct DistanceTransformAccess;
  std::vector<std::int32_t> column_distance_;  // phase 1: 1-D distances in cells (two grids)
  std::vector<std::int32_t> envelope_;         // per thread: the envelopes' linked stacks
  std::vector<float> scratch_;                 // per thread: one row of squared distances
  std::vector<std::uint64_t> bits_;            // per thread: one row's occupancy bits
};

// The fast (D1): the 1-D distances along each row from the row's runs of
// occupied cells, then the lower envelope down the columns in exact int32
// arithmetic, one column per SIMD lane, all accesses contiguous (grids with
// ((nx − 1)² + (ny − 1)²)·2^(⌊log2 ny⌋ + 1) < 2³¹, e.g. 1000²; larger ones
// take the transposed schedule with a scalar int64 envelope per row). OpenMP:
// each thread one contiguous range of columns for both passes. Bit-identical
// for any thread count. Same preconditions as the reference; `distance` may
// be `occupied`; no allocation once the workspace is reserved.
// Tolerance: the squared cell distances equal the reference's exactly; the
// metres differ by float rounding only, |fast − reference| <= 3e-7·(d + res)
// (< 1e-4 m for d < 300 m).
// Cost O(nx·ny): 400² in ~230 µs on 1 thread, ~140 µs on 2 (AVX-512, this
// machine, best of many runs; see BM_DistanceTransform).
void distance_transform(ConstGridView occupied, GridView distance,
                        DistanceTransformWorkspace& workspace);
// (D2) fast; same tolerance (|fast − reference| <= 3e-7·(|d| + res)); about
// 1.8× the cost of (D1) (the free-cell envelope runs only for column blocks
// that hold an occupied cell).
void signed_distance_transform(ConstGridView occupied, GridView distance,
                               DistanceTransformWorkspace& workspace);

// The distance field of the inflated occupancy grid (SPEC 3.3, J_c): owns the
// distance grid and the transform's scratch; bilinear queries (D3).
class DistanceField {
 public:
  DistanceField() = default;
  // Reserves for grids up to max_nx × max_ny (no allocation in later
  // compute() calls on such grids).
  DistanceField(int max_nx, int max_ny);

  // Recomputes the field from `occupied` (>= 0.5 occupied): (D1), or (D2)
  // when `signed_distance`. Takes occupied's geometry. Same preconditions as
  // distance_transform.
  void compute(ConstGridView occupied, bool signed_distance = true);

  // (D3) The bilinear interpolant of the cell-centre distances at world
  // point (x, y), in m. Coordinates are clamped to the rectangle of cell
  // centres, so outside it the field continues with the border cells' values
  // (constant along the clamped axis). Throws spot::InvalidArgument for
  // non-finite x, y or an empty field (nothing computed yet).
  double distance(double x, double y) const;
  // (D3) The same value, and its exact gradient (m/m) in *gx, *gy (non-null):
  // the gradient of the bilinear interpolant within the cell, 0 along an
  // axis that is clamped (outside the centre rectangle, or a grid one cell
  // wide). On a cell edge the derivative across it is taken from the cell on
  // the upper side (one-sided). Cost O(1).
  double distance_gradient(double x, double y, double* gx, double* gy) const;

  bool is_signed() const { return signed_; }
  bool empty() const { return geometry_.nx == 0 || geometry_.ny == 0; }
  const GridGeometry& geometry() const { return geometry_; }
  // The distances (m) at the cell centres, with geometry().
  ConstGridView view() const { return {distance_.data(), distance_.stride(), geometry_}; }

 private:
  Grid distance_;          // storage; its origin is not maintained (see geometry_)
  GridGeometry geometry_;  // the geometry of the last compute()
  DistanceTransformWorkspace workspace_;
  bool signed_ = false;
};

}  // namespace SPOT_API

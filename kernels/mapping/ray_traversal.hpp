// Internal: the cells of a ray segment for the occupancy map (docs/model.md
// M2), on the one grid walk (kernels/common/grid_ray_walk.hpp); shared by the
// map's reference and fast depth integration so that both visit exactly the
// same cells in the same order.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "kernels/common/grid_ray_walk.hpp"
#include "spot/grid.hpp"

namespace spot::detail {

// The cells of `g` that the segment c + t·dir, t in [0, length], passes
// through, in order, in cells[], with exit[m] = the t at which
// the segment leaves cell m along the line (monotone non-decreasing); cells
// are numbered j·row_stride + i (row_stride >= nx, the caller's layout). The
// walk starts at the parameter *t_enter where the line enters the grid's
// rectangle (0 if c is inside) and stops at the first cell with exit >=
// length or when it leaves the grid; a corner crossing (equal boundary
// parameters) steps diagonally. Returns the number of cells: 0 when the
// segment misses the grid or length <= *t_enter. The walk does not depend on
// `length` except where it stops, so a longer segment visits a superset that
// starts with the shorter one's cells, with the same exits. The boundary
// parameters are accumulated (one add per step), so they may differ from the
// exact crossings by rounding (~1e-16·steps relative). cells/exit hold
// nx + ny + 1 entries. dir must be finite and non-zero, c finite.
inline int traverse_ray(const GridGeometry& g, std::ptrdiff_t row_stride, double cx, double cy,
                        double dx, double dy, double length, std::int32_t* cells, double* exit,
                        double* t_enter) {
  *t_enter = std::numeric_limits<double>::infinity();
  const RayClip clip = clip_ray_to_grid(g, cx, cy, dx, dy, std::numeric_limits<double>::infinity());
  if (!clip.hit) return 0;
  *t_enter = clip.t0;
  if (!(length > clip.t0)) return 0;
  const int capacity = g.nx + g.ny + 1;
  int n = 0;
  walk_grid_ray(g, cx, cy, dx, dy, clip, [&](int i, int j, double, double t_exit) {
    cells[n] = static_cast<std::int32_t>(j * row_stride + i);
    exit[n] = t_exit;
    ++n;
    return t_exit >= length || n >= capacity;
  });
  return n;
}

}  // namespace spot::detail

// Internal: exact 2-D grid traversal of a ray segment (Amanatides–Woo DDA,
// "A fast voxel traversal algorithm", Eurographics 1987), shared by the
// occupancy map's reference and fast depth integration so that both visit
// exactly the same cells in the same order.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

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
  constexpr double kInf = std::numeric_limits<double>::infinity();
  *t_enter = kInf;
  if (g.nx == 0 || g.ny == 0) return 0;
  const double res = g.resolution;
  double t0 = 0.0, t1 = kInf;
  // Clip the line to one slab [lo, hi] of the rectangle.
  const auto slab = [&](double c, double d, double lo, double hi) {
    if (d == 0.0) return c >= lo && c <= hi;
    double a = (lo - c) / d, b = (hi - c) / d;
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    return true;
  };
  if (!slab(cx, dx, g.origin_x, g.origin_x + g.width())) return 0;
  if (!slab(cy, dy, g.origin_y, g.origin_y + g.height())) return 0;
  if (!(t0 <= t1)) return 0;
  *t_enter = t0;
  if (!(length > t0)) return 0;
  int i = std::clamp(g.cell_x(cx + t0 * dx), 0, g.nx - 1);
  int j = std::clamp(g.cell_y(cy + t0 * dy), 0, g.ny - 1);
  const int si = dx > 0.0 ? 1 : (dx < 0.0 ? -1 : 0);
  const int sj = dy > 0.0 ? 1 : (dy < 0.0 ? -1 : 0);
  // Parameter of the first x / y cell boundary ahead, then the step between
  // boundaries (Amanatides–Woo: accumulated, so a step costs an add).
  double tx = si > 0   ? (g.origin_x + (i + 1) * res - cx) / dx
              : si < 0 ? (g.origin_x + i * res - cx) / dx
                       : kInf;
  double ty = sj > 0   ? (g.origin_y + (j + 1) * res - cy) / dy
              : sj < 0 ? (g.origin_y + j * res - cy) / dy
                       : kInf;
  const double step_x = si != 0 ? res / std::abs(dx) : kInf;
  const double step_y = sj != 0 ? res / std::abs(dy) : kInf;
  const int capacity = g.nx + g.ny + 1;
  int n = 0;
  while (n < capacity) {
    const double t_exit = std::min(tx, ty);
    cells[n] = static_cast<std::int32_t>(j * row_stride + i);
    exit[n] = t_exit;
    ++n;
    if (t_exit >= length) break;
    const bool step_i = tx <= ty, step_j = ty <= tx;
    if (step_i) {
      i += si;
      tx += step_x;
    }
    if (step_j) {
      j += sj;
      ty += step_y;
    }
    if (!g.contains(i, j)) break;
  }
  return n;
}

}  // namespace spot::detail

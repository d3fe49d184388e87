// Internal: the one exact 2-D grid walk of a ray (Amanatides–Woo DDA, "A fast
// voxel traversal algorithm", Eurographics 1987), used by the occupancy map's
// depth integration (kernels/mapping/ray_traversal.hpp) and by the sector
// yaw's line-of-sight and reach marches (kernels/visibility/sector_yaw_reference.cc).
//
// The walk visits the cells of `g` that the line (x0, y0) + t·(dx, dy) passes
// through from the parameter t0 at which it enters the clip interval (the
// grid's closed rectangle ∩ t ∈ [0, t_max]) on, in order, calling
// visit(i, j, t_in, t_out) for each: t_in the parameter at which the walk
// entered the cell (t0 for the first), t_out = min(tx, ty) the parameter of
// the first cell boundary ahead. It stops when visit returns true or the next
// cell is outside the grid (or there is none: t_out = +∞). Stopping at a
// length is the caller's rule (the two callers differ: mapping stops after
// the first cell with t_out >= L, sector yaw before the first cell with
// t_in > t1), so it is in the visitor.
//
// The rule at a tie (docs/kernels.md, "The grid ray walk"): when the next x
// and y boundaries are at the same parameter (tx == ty: the line passes
// exactly through a cell corner), the walk steps in i and j at once — the
// cell diagonal to the corner is next and neither side cell is visited. On
// an axis-aligned ray the other axis' boundary is at +∞, so there is no tie.
// The boundary parameters are accumulated: after a step, tx (ty) grows by
// the constant res/|dx| (res/|dy|), one add per step, so they may differ from
// the exact crossings by rounding (~1e-16·steps relative) and a near-corner
// crossing may count as a tie or not accordingly. This is the occupancy
// map's walk (its depth integration runs in every simulated frame, so the
// default evaluation's digest depends on it); sector yaw's references, which
// had their own walk (y first at a tie, boundaries recomputed from the cell
// index), use it too.
//
// Precondition: x0, y0, dx, dy, t_max finite or t_max = +∞. A zero direction
// visits the start cell only (t_out = +∞). A start on a cell boundary belongs
// to the cell above it (floor), clamped to the grid.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "spot/grid.hpp"

namespace spot::detail {

// The part of the line (x0, y0) + t·(dx, dy), t ∈ [0, t_max], inside the
// closed rectangle of g: [t0, t1], hit = false when empty (or g is empty).
// A zero component keeps the line only if its coordinate is inside [lo, hi].
struct RayClip {
  double t0 = 0.0, t1 = 0.0;
  bool hit = false;
};

inline RayClip clip_ray_to_grid(const GridGeometry& g, double x0, double y0, double dx, double dy,
                                double t_max) {
  RayClip c;
  if (g.nx == 0 || g.ny == 0) return c;
  c.t0 = 0.0;
  c.t1 = t_max;
  const auto slab = [&](double p, double u, double lo, double hi) {
    if (u == 0.0) return p >= lo && p <= hi;
    double a = (lo - p) / u, b = (hi - p) / u;
    if (a > b) std::swap(a, b);
    c.t0 = std::max(c.t0, a);
    c.t1 = std::min(c.t1, b);
    return true;
  };
  if (!slab(x0, dx, g.origin_x, g.origin_x + g.width())) return c;
  if (!slab(y0, dy, g.origin_y, g.origin_y + g.height())) return c;
  c.hit = c.t0 <= c.t1;
  return c;
}

// Walks from clip.t0 (clip.hit must be true); see the file comment.
template <class Visit>
void walk_grid_ray(const GridGeometry& g, double x0, double y0, double dx, double dy,
                   const RayClip& clip, Visit&& visit) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double res = g.resolution;
  const double t0 = clip.t0;
  int i = std::clamp(g.cell_x(x0 + t0 * dx), 0, g.nx - 1);
  int j = std::clamp(g.cell_y(y0 + t0 * dy), 0, g.ny - 1);
  const int si = dx > 0.0 ? 1 : (dx < 0.0 ? -1 : 0);
  const int sj = dy > 0.0 ? 1 : (dy < 0.0 ? -1 : 0);
  // Parameter of the first x / y cell boundary ahead, then the step between
  // boundaries (Amanatides–Woo: accumulated, so a step costs an add).
  double tx = si > 0   ? (g.origin_x + (i + 1) * res - x0) / dx
              : si < 0 ? (g.origin_x + i * res - x0) / dx
                       : kInf;
  double ty = sj > 0   ? (g.origin_y + (j + 1) * res - y0) / dy
              : sj < 0 ? (g.origin_y + j * res - y0) / dy
                       : kInf;
  const double step_x = si != 0 ? res / std::abs(dx) : kInf;
  const double step_y = sj != 0 ? res / std::abs(dy) : kInf;
  double t_in = t0;
  while (true) {
    const double t_out = std::min(tx, ty);
    if (visit(i, j, t_in, t_out) || t_out == kInf) return;  // (+∞: no boundary ahead)
    const bool step_i = tx <= ty, step_j = ty <= tx;        // both at a tie
    if (step_i) {
      i += si;
      tx += step_x;
    }
    if (step_j) {
      j += sj;
      ty += step_y;
    }
    t_in = t_out;
    if (!g.contains(i, j)) return;
  }
}

}  // namespace spot::detail

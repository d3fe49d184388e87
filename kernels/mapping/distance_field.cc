// The distance field of the inflated occupancy grid and its bilinear queries
// (include/spot/distance_field.hpp, docs/model.md (D3)).
#include <algorithm>
#include <cmath>

#include "spot/distance_field.hpp"
#include "spot/error.hpp"

namespace spot {
namespace {

[[noreturn]] void fail(const char* field, const char* rule, double value) {
  detail::fail("DistanceField", field, rule, value);
}

// One axis of (D3): the clamped cell-centre coordinate split into the lower
// cell index, the weight of the upper cell, and whether the derivative along
// the axis is that of the interpolant (false when clamped or n == 1).
struct Axis {
  int lo = 0;
  int hi = 0;
  double w = 0.0;
  bool varies = false;
};

Axis axis(double coord, double origin, double res, int n) {
  const double u = (coord - origin) / res - 0.5;  // in cell-centre units
  Axis a;
  if (n == 1 || !(u >= 0.0) || !(u <= n - 1.0)) {
    // Clamped (or a single cell): constant along this axis.
    a.lo = a.hi = (n == 1 || !(u >= 0.0)) ? 0 : n - 1;
    return a;
  }
  a.lo = std::min(static_cast<int>(std::floor(u)), n - 2);
  a.hi = a.lo + 1;
  a.w = u - a.lo;
  a.varies = true;
  return a;
}

}  // namespace

DistanceField::DistanceField(int max_nx, int max_ny) : workspace_(max_nx, max_ny) {
  GridGeometry g;
  g.nx = max_nx;
  g.ny = max_ny;
  distance_.reshape(g, 0.0f);
}

void DistanceField::compute(ConstGridView occupied, bool signed_distance) {
  const GridGeometry& g = occupied.geometry();
  g.validate();
  // Storage is reshaped (and refilled) only when the size changes: a window
  // that moved keeps its buffers and only takes the new origin.
  if (distance_.nx() != g.nx || distance_.ny() != g.ny ||
      distance_.geometry().resolution != g.resolution) {
    distance_.reshape(g, 0.0f);
  }
  const GridView out(distance_.data(), distance_.stride(), g);
  geometry_ = GridGeometry{};  // empty until the transform succeeded
  if (signed_distance) {
    signed_distance_transform(occupied, out, workspace_);
  } else {
    distance_transform(occupied, out, workspace_);
  }
  geometry_ = g;
  signed_ = signed_distance;
}

double DistanceField::distance(double x, double y) const {
  double gx, gy;
  return distance_gradient(x, y, &gx, &gy);
}

double DistanceField::distance_gradient(double x, double y, double* gx, double* gy) const {
  if (!std::isfinite(x)) fail("x", "must be finite", x);
  if (!std::isfinite(y)) fail("y", "must be finite", y);
  if (gx == nullptr || gy == nullptr) fail("gradient", "gx and gy must not be null", 0.0);
  if (empty()) fail("field", "must be computed on a non-empty grid first", 0.0);
  const GridGeometry& g = geometry_;
  const Axis ax = axis(x, g.origin_x, g.resolution, g.nx);
  const Axis ay = axis(y, g.origin_y, g.resolution, g.ny);
  const ConstGridView d = view();
  const double d00 = d(ax.lo, ay.lo), d10 = d(ax.hi, ay.lo);
  const double d01 = d(ax.lo, ay.hi), d11 = d(ax.hi, ay.hi);
  const double bottom = d00 + ax.w * (d10 - d00);
  const double top = d01 + ax.w * (d11 - d01);
  *gx = ax.varies ? ((1.0 - ay.w) * (d10 - d00) + ay.w * (d11 - d01)) / g.resolution : 0.0;
  *gy = ay.varies ? (top - bottom) / g.resolution : 0.0;
  return bottom + ay.w * (top - bottom);
}

}  // namespace spot

// Disk-region definitions (include/spot/region.hpp, docs/model.md R1, R2):
// DiskParams validation, the exact cell/circle-overlap disk integral and the
// scalar double contour-integral gradient the fast DiskIntegrator is tested
// against.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "kernels/urgency/region_internal.hpp"
#include "spot/error.hpp"
#include "spot/region.hpp"

namespace spot {

void DiskParams::validate() const {
  detail::require_range("DiskParams", "radius", radius, 0.0, 1e6);
  detail::require_positive("DiskParams", "radius", radius);
  if (contour_points != 0) {
    detail::require_range("DiskParams", "contour_points", contour_points, 4, kMaxContourPoints);
  }
}

int disk_contour_points(const DiskParams& params, double resolution) {
  params.validate();
  detail::require_positive("disk_contour_points", "resolution", resolution);
  if (params.contour_points > 0) return params.contour_points;
  const double n = std::ceil(2.0 * std::numbers::pi * params.radius / resolution);
  // Radii beyond kMaxDiskRadiusCells are rejected by the callers; cap so that
  // the conversion below is always defined.
  return static_cast<int>(std::clamp(n, 16.0, static_cast<double>(kMaxContourPoints)));
}

int disk_bands_per_row(const DiskParams& params, double resolution) {
  params.validate();
  detail::require_positive("disk_bands_per_row", "resolution", resolution);
  const double m = std::ceil(32.0 * resolution / params.radius);
  return static_cast<int>(std::clamp(m, 1.0, 65536.0));
}

namespace detail {

void require_disk_inputs(const char* where, ConstGridView urgency, double cx, double cy,
                         double radius) {
  urgency.geometry().validate();
  if (urgency.empty() || urgency.data() == nullptr) {
    throw InvalidArgument(std::string(where) + ": urgency grid must not be empty");
  }
  require_finite(where, "cx", cx);
  require_finite(where, "cy", cy);
  require_range(where, "radius", radius, 0.0, 1e6);
  require_positive(where, "radius", radius);
}

bool disk_misses_window(const GridGeometry& g, double cx, double cy, double radius) {
  return cx + radius < g.origin_x || cx - radius > g.origin_x + g.width() ||
         cy + radius < g.origin_y || cy - radius > g.origin_y + g.height();
}

double circle_antiderivative(double t, double radius) {
  // atan2(t, h) rather than asin(t/r): near t = ±r the rounding of t/r would
  // be amplified by r/h.
  t = std::clamp(t, -radius, radius);
  const double h = std::sqrt(std::max((radius - t) * (radius + t), 0.0));
  return 0.5 * (t * h + radius * radius * std::atan2(t, h));
}

double rect_disk_overlap(double x0, double x1, double y0, double y1, double radius) {
  const double r2 = radius * radius;
  // Nearest and farthest points of the rectangle from the centre (origin).
  const double nx = std::max({x0, 0.0, -x1}), ny = std::max({y0, 0.0, -y1});
  if (nx * nx + ny * ny >= r2) return 0.0;
  const double fx = std::max(std::abs(x0), std::abs(x1));
  const double fy = std::max(std::abs(y0), std::abs(y1));
  if (fx * fx + fy * fy <= r2) return (x1 - x0) * (y1 - y0);

  // ∫_a^b len([y0, y1] ∩ [−h(x), h(x)]) dx, h = sqrt(r² − x²), split where
  // h crosses |y0| or |y1| so that each piece has one closed form.
  const double a = std::max(x0, -radius), b = std::min(x1, radius);
  if (!(a < b)) return 0.0;
  double cuts[6];
  int n = 0;
  cuts[n++] = a;
  for (const double y : {y0, y1}) {
    if (std::abs(y) < radius) {
      const double s = std::sqrt(r2 - y * y);
      if (s > a && s < b) cuts[n++] = s;
      if (-s > a && -s < b) cuts[n++] = -s;
    }
  }
  cuts[n++] = b;
  // Insertion sort (at most 6 values; std::sort trips GCC 12's -Warray-bounds).
  for (int k = 1; k < n; ++k) {
    for (int m = k; m > 0 && cuts[m - 1] > cuts[m]; --m) std::swap(cuts[m - 1], cuts[m]);
  }
  double area = 0.0;
  for (int k = 0; k + 1 < n; ++k) {
    const double p = cuts[k], q = cuts[k + 1];
    if (!(q > p)) continue;
    const double m = 0.5 * (p + q);
    const double hm = std::sqrt(std::max(r2 - m * m, 0.0));
    if (std::min(y1, hm) <= std::max(y0, -hm)) continue;
    const double arc = circle_antiderivative(q, radius) - circle_antiderivative(p, radius);
    const double top = y1 < hm ? y1 * (q - p) : arc;
    const double bottom = y0 > -hm ? y0 * (q - p) : -arc;
    area += top - bottom;
  }
  return area;
}

double bilinear_reference(ConstGridView u, double x, double y) {
  const GridGeometry& g = u.geometry();
  const double px = (x - g.origin_x) / g.resolution;
  const double py = (y - g.origin_y) / g.resolution;
  if (!(px >= 0.0 && px <= g.nx && py >= 0.0 && py <= g.ny)) return 0.0;
  const double gx = px - 0.5, gy = py - 0.5;
  const double fx = std::floor(gx), fy = std::floor(gy);
  const double wx = gx - fx, wy = gy - fy;
  const int i0 = static_cast<int>(fx), j0 = static_cast<int>(fy);
  const int ia = std::clamp(i0, 0, g.nx - 1), ib = std::clamp(i0 + 1, 0, g.nx - 1);
  const int ja = std::clamp(j0, 0, g.ny - 1), jb = std::clamp(j0 + 1, 0, g.ny - 1);
  const double lo = (1.0 - wx) * u(ia, ja) + wx * u(ib, ja);
  const double hi = (1.0 - wx) * u(ia, jb) + wx * u(ib, jb);
  return (1.0 - wy) * lo + wy * hi;
}

}  // namespace detail

double disk_value_reference(ConstGridView urgency, double cx, double cy, double radius) {
  detail::require_disk_inputs("disk_value_reference", urgency, cx, cy, radius);
  const GridGeometry& g = urgency.geometry();
  if (detail::disk_misses_window(g, cx, cy, radius)) return 0.0;
  const double res = g.resolution;
  const int i0 = std::max(0, static_cast<int>(std::floor((cx - radius - g.origin_x) / res)));
  const int i1 = std::min(g.nx - 1, static_cast<int>(std::floor((cx + radius - g.origin_x) / res)));
  const int j0 = std::max(0, static_cast<int>(std::floor((cy - radius - g.origin_y) / res)));
  const int j1 = std::min(g.ny - 1, static_cast<int>(std::floor((cy + radius - g.origin_y) / res)));
  double sum = 0.0;
  for (int j = j0; j <= j1; ++j) {
    const double y0 = g.origin_y + j * res - cy;
    for (int i = i0; i <= i1; ++i) {
      const double x0 = g.origin_x + i * res - cx;
      const double area = detail::rect_disk_overlap(x0, x0 + res, y0, y0 + res, radius);
      sum += static_cast<double>(urgency(i, j)) * area;
    }
  }
  return sum;
}

std::array<double, 2> contour_gradient_reference(ConstGridView urgency, double cx, double cy,
                                                 const DiskParams& params) {
  params.validate();
  detail::require_disk_inputs("contour_gradient_reference", urgency, cx, cy, params.radius);
  const int n = disk_contour_points(params, urgency.resolution());
  const double r = params.radius;
  double gx = 0.0, gy = 0.0;
  for (int k = 0; k < n; ++k) {
    const double theta = 2.0 * std::numbers::pi * k / n;
    const double c = std::cos(theta), s = std::sin(theta);
    const double u = detail::bilinear_reference(urgency, cx + r * c, cy + r * s);
    gx += u * c;
    gy += u * s;
  }
  const double ds = 2.0 * std::numbers::pi * r / n;
  return {gx * ds, gy * ds};
}

}  // namespace spot

// Analytic ray casting against boxes and cylinders (tools/common/box_world.hpp).
#include "tools/common/box_world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace spot::tools {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Slab test: entry distance of the ray into the box, +inf if it misses.
double hit_box(const WorldBox& b, const double o[3], const double d[3]) {
  double t0 = 0.0, t1 = kInf;
  const double lo[3] = {b.x0, b.y0, b.z0}, hi[3] = {b.x1, b.y1, b.z1};
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-12) {
      if (o[k] < lo[k] || o[k] > hi[k]) return kInf;
      continue;
    }
    double a = (lo[k] - o[k]) / d[k], c = (hi[k] - o[k]) / d[k];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
    if (t0 > t1) return kInf;
  }
  return t0;
}

double hit_cylinder(const WorldCylinder& c, const double o[3], const double d[3]) {
  const double ox = o[0] - c.x, oy = o[1] - c.y;
  const double a = d[0] * d[0] + d[1] * d[1];
  if (a < 1e-12) return kInf;
  const double b = ox * d[0] + oy * d[1], cc = ox * ox + oy * oy - c.radius * c.radius;
  const double disc = b * b - a * cc;
  if (disc < 0) return kInf;
  double t = (-b - std::sqrt(disc)) / a;
  if (t < 0) t = cc <= 0 ? 0.0 : kInf;  // inside: hit at 0
  if (!std::isfinite(t)) return kInf;
  const double z = o[2] + t * d[2];
  return (z >= c.z0 && z <= c.z1) ? t : kInf;
}

}  // namespace

double BoxWorld::cast(const double o[3], const double d[3], double max_range,
                      int* dynamic_index) const {
  double best = kInf;
  *dynamic_index = -1;
  for (const WorldBox& b : boxes) best = std::min(best, hit_box(b, o, d));
  for (const WorldCylinder& c : statics) best = std::min(best, hit_cylinder(c, o, d));
  for (std::size_t k = 0; k < dynamics.size(); ++k) {
    const double t = hit_cylinder(dynamics[k], o, d);
    if (t < best) {
      best = t;
      *dynamic_index = static_cast<int>(k);
    }
  }
  if (best > max_range) {
    *dynamic_index = -1;
    return kInf;
  }
  return best;
}

void BoxWorld::render(const CameraPose3D& cam, const DepthIntrinsics& in, double max_range,
                      DepthFrameBuffers& out) const {
  const std::size_t pixels = static_cast<std::size_t>(in.width) * in.height;
  out.depth.assign(pixels, 0.0f);
  out.dynamic_mask.assign(pixels, 0);
  out.dynamic_hits.assign(dynamics.size(), 0);
  out.hit_sum_x.assign(dynamics.size(), 0.0);
  out.hit_sum_y.assign(dynamics.size(), 0.0);
  const double cy = std::cos(cam.yaw), sy = std::sin(cam.yaw);
  for (int v = 0; v < in.height; ++v) {
    for (int u = 0; u < in.width; ++u) {
      // Camera frame: x right, y down, z forward; world: forward, left, up.
      const double xc = (u + 0.5 - in.cx) / in.fx, yc = (v + 0.5 - in.cy) / in.fy;
      const double fwd = 1.0, left = -xc, up = -yc;
      double d[3] = {fwd * cy - left * sy, fwd * sy + left * cy, up};
      const double norm = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      for (double& c : d) c /= norm;
      const double o[3] = {cam.x, cam.y, cam.z};
      int dyn = -1;
      // max_range is horizontal in the model; cast a little farther in 3-D.
      const double t = cast(o, d, max_range * norm, &dyn);
      if (!std::isfinite(t)) continue;
      const std::size_t px = static_cast<std::size_t>(v) * in.width + u;
      out.depth[px] = static_cast<float>(t / norm);  // z-depth = t · (d · forward)
      if (dyn >= 0) {
        out.dynamic_mask[px] = 1;
        ++out.dynamic_hits[dyn];
        out.hit_sum_x[dyn] += o[0] + t * d[0];
        out.hit_sum_y[dyn] += o[1] + t * d[1];
      }
    }
  }
}

void BoxWorld::rasterize_static(GridView occupancy) const {
  const GridGeometry& g = occupancy.geometry();
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      const double x = g.cell_centre_x(i), y = g.cell_centre_y(j);
      float v = 0.0f;
      for (const WorldBox& b : boxes)
        if (x >= b.x0 && x <= b.x1 && y >= b.y0 && y <= b.y1) v = 1.0f;
      for (const WorldCylinder& c : statics)
        if (std::hypot(x - c.x, y - c.y) <= c.radius) v = 1.0f;
      occupancy(i, j) = v;
    }
  }
}

double BoxWorld::clearance(double x, double y, double r) const {
  double best = kInf;
  for (const WorldBox& b : boxes) {
    const double dx = std::max({b.x0 - x, 0.0, x - b.x1}), dy = std::max({b.y0 - y, 0.0, y - b.y1});
    double d = std::hypot(dx, dy);
    if (dx == 0.0 && dy == 0.0) d = -std::min({x - b.x0, b.x1 - x, y - b.y0, b.y1 - y});
    best = std::min(best, d - r);
  }
  for (const auto* list : {&statics, &dynamics})
    for (const WorldCylinder& c : *list)
      best = std::min(best, std::hypot(x - c.x, y - c.y) - c.radius - r);
  return best;
}

DepthIntrinsics intrinsics_for_hfov(double hfov_deg, int width, int height) {
  DepthIntrinsics in;
  in.width = width;
  in.height = height;
  in.fx = in.fy = 0.5 * width / std::tan(0.5 * hfov_deg * M_PI / 180.0);
  in.cx = 0.5 * width;
  in.cy = 0.5 * height;
  return in;
}

}  // namespace spot::tools

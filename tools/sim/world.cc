// The simulator's true world in Embree (tools/sim/world.hpp, SPEC §4).
//
// Scene layout: one top scene (RTC_SCENE_FLAG_DYNAMIC, build quality LOW)
// holding
//   - one triangle mesh with every static object (boxes as 12 triangles,
//     cylinders as circumscribed prisms with top caps), committed once with
//     build quality HIGH — a dynamic scene keeps one BVH per geometry, so
//     recommitting the top scene does not rebuild it;
//   - one instance per dynamic obstacle of a shared child scene holding a unit
//     cylinder (radius 1, height 1, z ∈ [0, 1]); the instance transform scales
//     it to the obstacle's radius and height and translates it to its position.
// A hit is static when instID[0] is invalid, else dynamic obstacle
// instance_obstacle[instID[0]].
//
// Clearances are analytic in 2-D (the footprints), not ray cast.
#include "tools/sim/world.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "spot/error.hpp"

namespace spot::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kPacket = 16;

[[noreturn]] void embree_failure(RTCDevice device, const char* where) {
  throw std::runtime_error(std::string("SimWorld: Embree error ") +
                           std::to_string(static_cast<int>(rtcGetDeviceError(device))) + " in " +
                           where);
}

// Triangle soup under construction: vertices (x, y, z) and index triples.
struct Mesh {
  std::vector<float> vertices;         // 3 per vertex, plus 1 float of padding at the end
  std::vector<std::uint32_t> indices;  // 3 per triangle

  std::uint32_t vertex(double x, double y, double z) {
    const auto id = static_cast<std::uint32_t>(vertices.size() / 3);
    vertices.push_back(static_cast<float>(x));
    vertices.push_back(static_cast<float>(y));
    vertices.push_back(static_cast<float>(z));
    return id;
  }
  void triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    indices.insert(indices.end(), {a, b, c});
  }
  void quad(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
    triangle(a, b, c);
    triangle(a, c, d);
  }
  std::size_t vertex_count() const { return vertices.size() / 3; }
  std::size_t triangle_count() const { return indices.size() / 3; }

  void add_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    std::uint32_t v[8];
    for (int k = 0; k < 8; ++k)
      v[k] = vertex(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
    quad(v[0], v[1], v[3], v[2]);  // z = lo
    quad(v[4], v[6], v[7], v[5]);  // z = hi
    quad(v[0], v[4], v[5], v[1]);  // y = lo
    quad(v[2], v[3], v[7], v[6]);  // y = hi
    quad(v[0], v[2], v[6], v[4]);  // x = lo
    quad(v[1], v[5], v[7], v[3]);  // x = hi
  }

  // Upright prism circumscribing the cylinder (its faces touch the circle, so
  // no point of the true cylinder is outside it; the largest gap, at the
  // vertices, is radius · (1/cos(π/sides) − 1): 0.64 mm at r 0.3 m, 48 sides),
  // side walls and a top cap; no bottom cap (it stands on z = 0).
  void add_cylinder(double cx, double cy, double radius, double z0, double z1, int sides) {
    const double rv = radius / std::cos(std::numbers::pi / sides);
    const std::uint32_t first = static_cast<std::uint32_t>(vertex_count());
    for (int k = 0; k < sides; ++k) {
      const double a = 2.0 * std::numbers::pi * k / sides;
      vertex(cx + rv * std::cos(a), cy + rv * std::sin(a), z0);
      vertex(cx + rv * std::cos(a), cy + rv * std::sin(a), z1);
    }
    const std::uint32_t top = vertex(cx, cy, z1);
    const auto s = static_cast<std::uint32_t>(sides);
    for (std::uint32_t k = 0; k < s; ++k) {
      const std::uint32_t b0 = first + 2 * k, b1 = first + 2 * ((k + 1) % s);
      quad(b0, b1, b1 + 1, b0 + 1);
      triangle(top, b0 + 1, b1 + 1);
    }
  }
};

RTCGeometry new_triangle_geometry(RTCDevice device, Mesh& mesh) {
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  if (geom == nullptr) embree_failure(device, "rtcNewGeometry");
  const std::size_t vertex_count = mesh.vertex_count();
  mesh.vertices.push_back(0.0f);  // Embree reads the last vertex with a 16-byte load
  rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                             mesh.vertices.data(), 0, 3 * sizeof(float), vertex_count);
  rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, mesh.indices.data(),
                             0, 3 * sizeof(std::uint32_t), mesh.triangle_count());
  rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
  rtcCommitGeometry(geom);
  return geom;
}

// Signed distance from p to the axis-aligned rectangle [lo, hi] (negative
// inside: minus the distance to the nearest edge).
double rectangle_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& lo,
                          const Eigen::Vector2d& hi) {
  const double dx = std::max({lo.x() - p.x(), 0.0, p.x() - hi.x()});
  const double dy = std::max({lo.y() - p.y(), 0.0, p.y() - hi.y()});
  if (dx > 0.0 || dy > 0.0) return std::hypot(dx, dy);
  return -std::min({p.x() - lo.x(), hi.x() - p.x(), p.y() - lo.y(), hi.y() - p.y()});
}

// Distance from q to the segment a + t (b − a), t ∈ [0, 1].
double segment_point_distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                              const Eigen::Vector2d& q) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((q - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - q).norm();
}

// min over t ∈ [0, 1] of rectangle_distance(a + t (b − a)), exactly.
// Disjoint: the distance between a segment and a convex polygon is attained
// at a vertex of one of them (segment endpoints, rectangle corners).
// Crossing: the depth inside, min of four linear functions of t, is concave
// and piecewise linear on the clipped interval [t0, t1]; its maximum is at t0,
// t1 or where two of the four are equal.
double segment_rectangle_distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                  const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  const Eigen::Vector2d d = b - a;
  // Liang–Barsky clip of the segment to the closed rectangle.
  double t0 = 0.0, t1 = 1.0;
  bool crosses = true;
  for (int k = 0; k < 2 && crosses; ++k) {
    if (d[k] == 0.0) {
      if (a[k] < lo[k] || a[k] > hi[k]) crosses = false;
      continue;
    }
    double ta = (lo[k] - a[k]) / d[k], tb = (hi[k] - a[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) crosses = false;
  }
  if (!crosses) {
    double best = std::min(rectangle_distance(a, lo, hi), rectangle_distance(b, lo, hi));
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d corner(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y());
      best = std::min(best, segment_point_distance(a, b, corner));
    }
    return best;
  }
  // depth_i(t) = c_i + s_i t for the four edges (x − lo.x, hi.x − x, ...).
  const std::array<double, 4> c = {a.x() - lo.x(), hi.x() - a.x(), a.y() - lo.y(), hi.y() - a.y()};
  const std::array<double, 4> s = {d.x(), -d.x(), d.y(), -d.y()};
  const auto depth = [&](double t) {
    double m = kInf;
    for (int i = 0; i < 4; ++i) m = std::min(m, c[i] + s[i] * t);
    return m;
  };
  double deepest = std::max(depth(t0), depth(t1));
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) {
      if (s[i] == s[j]) continue;
      const double t = (c[j] - c[i]) / (s[i] - s[j]);
      if (t > t0 && t < t1) deepest = std::max(deepest, depth(t));
    }
  }
  return -deepest;
}

}  // namespace

struct SimWorld::Impl {
  Scenario scenario;
  RTCDevice device = nullptr;
  RTCScene top = nullptr;       // static mesh + dynamic instances
  RTCScene cylinder = nullptr;  // the unit cylinder the instances refer to
  Mesh static_mesh, unit_cylinder;
  std::vector<RTCGeometry> instances;  // one per dynamic obstacle (owned)
  std::vector<unsigned> instance_ids;  // their geometry ids in `top`
  std::vector<int> instance_obstacle;  // geometry id in `top` → obstacle index, or −1
  std::vector<Eigen::Vector2d> dynamic_positions;  // current positions

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() {
    for (RTCGeometry g : instances) rtcReleaseGeometry(g);
    if (top != nullptr) rtcReleaseScene(top);
    if (cylinder != nullptr) rtcReleaseScene(cylinder);
    if (device != nullptr) rtcReleaseDevice(device);
  }

  // Column-major 3×4 affine map of the unit cylinder onto obstacle i.
  void set_transform(std::size_t i) {
    const DynamicSpec& spec = scenario.dynamics[i];
    const Eigen::Vector2d& p = dynamic_positions[i];
    const float r = static_cast<float>(spec.radius), h = static_cast<float>(spec.height);
    const float xfm[12] = {
        r, 0, 0, 0, r, 0, 0, 0, h, static_cast<float>(p.x()), static_cast<float>(p.y()), 0};
    rtcSetGeometryTransform(instances[i], 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
    rtcCommitGeometry(instances[i]);
  }
};

SimWorld::SimWorld(const Scenario& scenario, int sides) : impl_(std::make_unique<Impl>()) {
  if (sides < 3 || sides > 4096)
    throw InvalidArgument("SimWorld: sides must be in [3, 4096] (got " + std::to_string(sides) +
                          ")");
  Impl& s = *impl_;
  s.scenario = scenario;
  for (std::size_t i = 0; i < scenario.boxes.size(); ++i) {
    const StaticBox& b = scenario.boxes[i];
    if (!b.min.allFinite() || !b.max.allFinite() || (b.min.array() > b.max.array()).any())
      throw InvalidArgument("SimWorld: box " + std::to_string(i) +
                            ": min must be <= max and finite");
  }
  for (std::size_t i = 0; i < scenario.cylinders.size(); ++i) {
    const StaticCylinder& c = scenario.cylinders[i];
    if (!c.center.allFinite() || !(c.radius >= 0.0 && c.height >= 0.0) ||
        !std::isfinite(c.radius) || !std::isfinite(c.height))
      throw InvalidArgument("SimWorld: cylinder " + std::to_string(i) +
                            ": radius and height must be finite and >= 0");
  }
  for (std::size_t i = 0; i < scenario.dynamics.size(); ++i) {
    const DynamicSpec& d = scenario.dynamics[i];
    if (!(d.radius > 0.0 && d.height > 0.0) || !std::isfinite(d.radius) || !std::isfinite(d.height))
      throw InvalidArgument("SimWorld: dynamic " + std::to_string(i) +
                            ": radius and height must be finite and > 0");
  }

  s.device = rtcNewDevice("threads=1");
  if (s.device == nullptr) throw std::runtime_error("SimWorld: rtcNewDevice failed");
  s.top = rtcNewScene(s.device);
  s.cylinder = rtcNewScene(s.device);
  if (s.top == nullptr || s.cylinder == nullptr) embree_failure(s.device, "rtcNewScene");
  rtcSetSceneFlags(s.top, RTC_SCENE_FLAG_DYNAMIC);
  rtcSetSceneBuildQuality(s.top, RTC_BUILD_QUALITY_LOW);

  for (const StaticBox& b : scenario.boxes) s.static_mesh.add_box(b.min, b.max);
  for (const StaticCylinder& c : scenario.cylinders)
    s.static_mesh.add_cylinder(c.center.x(), c.center.y(), c.radius, 0.0, c.height, sides);
  if (s.static_mesh.triangle_count() > 0) {
    RTCGeometry geom = new_triangle_geometry(s.device, s.static_mesh);
    rtcAttachGeometry(s.top, geom);
    rtcReleaseGeometry(geom);
  }

  s.unit_cylinder.add_cylinder(0.0, 0.0, 1.0, 0.0, 1.0, sides);
  {
    RTCGeometry geom = new_triangle_geometry(s.device, s.unit_cylinder);
    rtcAttachGeometry(s.cylinder, geom);
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(s.cylinder);

  // Until set_dynamic_positions: each obstacle at its first waypoint.
  for (const DynamicSpec& d : scenario.dynamics)
    s.dynamic_positions.push_back(d.path.empty() ? Eigen::Vector2d::Zero() : d.path.front());
  for (std::size_t i = 0; i < scenario.dynamics.size(); ++i) {
    RTCGeometry inst = rtcNewGeometry(s.device, RTC_GEOMETRY_TYPE_INSTANCE);
    if (inst == nullptr) embree_failure(s.device, "rtcNewGeometry(instance)");
    s.instances.push_back(inst);
    rtcSetGeometryInstancedScene(inst, s.cylinder);
    s.set_transform(i);
    const unsigned id = rtcAttachGeometry(s.top, inst);
    s.instance_ids.push_back(id);
    if (s.instance_obstacle.size() <= id) s.instance_obstacle.resize(id + 1, -1);
    s.instance_obstacle[id] = static_cast<int>(i);
  }
  rtcCommitScene(s.top);
  if (rtcGetDeviceError(s.device) != RTC_ERROR_NONE) embree_failure(s.device, "rtcCommitScene");
}

SimWorld::~SimWorld() = default;

const Scenario& SimWorld::scenario() const { return impl_->scenario; }

std::span<const Eigen::Vector2d> SimWorld::dynamic_positions() const {
  return impl_->dynamic_positions;
}

void SimWorld::set_dynamic_positions(std::span<const Eigen::Vector2d> positions) {
  Impl& s = *impl_;
  if (positions.size() != s.dynamic_positions.size())
    throw InvalidArgument("SimWorld::set_dynamic_positions: expected " +
                          std::to_string(s.dynamic_positions.size()) + " positions (got " +
                          std::to_string(positions.size()) + ")");
  for (const Eigen::Vector2d& p : positions)
    if (!p.allFinite())
      throw InvalidArgument("SimWorld::set_dynamic_positions: non-finite position");
  if (positions.empty()) return;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    s.dynamic_positions[i] = positions[i];
    s.set_transform(i);
  }
  rtcCommitScene(s.top);
  if (rtcGetDeviceError(s.device) != RTC_ERROR_NONE) embree_failure(s.device, "rtcCommitScene");
}

void SimWorld::render(const CameraPose3D& pose, const DepthIntrinsics& in, double range_min,
                      double range_max, DepthRender& out) const {
  in.validate();
  if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.z) ||
      !std::isfinite(pose.yaw))
    throw InvalidArgument("SimWorld::render: pose must be finite");
  if (!(range_min >= 0.0) || !(range_max > range_min) || !std::isfinite(range_max))
    throw InvalidArgument("SimWorld::render: need 0 <= range_min < range_max < inf (got " +
                          std::to_string(range_min) + ", " + std::to_string(range_max) + ")");
  const Impl& s = *impl_;
  const std::size_t pixels =
      static_cast<std::size_t>(in.width) * static_cast<std::size_t>(in.height);
  const std::size_t obstacles = s.dynamic_positions.size();
  out.width = in.width;
  out.height = in.height;
  if (out.depth.size() != pixels) out.depth.resize(pixels);
  if (out.dynamic_mask.size() != pixels) out.dynamic_mask.resize(pixels);
  if (out.dynamic_hits.size() != obstacles) out.dynamic_hits.resize(obstacles);
  if (out.hit_sum.size() != obstacles) out.hit_sum.resize(obstacles);
  std::fill(out.dynamic_hits.begin(), out.dynamic_hits.end(), 0);
  std::fill(out.hit_sum.begin(), out.hit_sum.end(), Eigen::Vector3d::Zero());

  // Camera frame x right, y down, z forward (as tools/common/box_world.cc):
  // pixel (u, v) looks along forward − x_c·left − y_c·up, x_c = (u + 0.5 − cx)/fx,
  // y_c = (v + 0.5 − cy)/fy; depth is the z-depth t/|(1, x_c, y_c)| of the
  // Euclidean hit distance t along the unit direction.
  const double cos_yaw = std::cos(pose.yaw), sin_yaw = std::sin(pose.yaw);
  const float ox = static_cast<float>(pose.x), oy = static_cast<float>(pose.y),
              oz = static_cast<float>(pose.z);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;  // one origin, neighbouring directions
  alignas(64) RTCRayHit16 packet;
  alignas(64) int valid[kPacket];
  alignas(64) float inverse_norm[kPacket];
  const int width = in.width;
  for (std::size_t first = 0; first < pixels; first += kPacket) {
    const std::size_t count = std::min<std::size_t>(kPacket, pixels - first);
    for (int l = 0; l < kPacket; ++l) {
      const std::size_t px = first + static_cast<std::size_t>(l);
      const bool live = static_cast<std::size_t>(l) < count;
      const int u = live ? static_cast<int>(px % width) : 0,
                v = live ? static_cast<int>(px / width) : 0;
      const double xc = (u + 0.5 - in.cx) / in.fx, yc = (v + 0.5 - in.cy) / in.fy;
      const double left = -xc, up = -yc;
      const double inv = 1.0 / std::sqrt(1.0 + xc * xc + yc * yc);
      inverse_norm[l] = static_cast<float>(inv);
      valid[l] = live ? -1 : 0;
      packet.ray.org_x[l] = ox;
      packet.ray.org_y[l] = oy;
      packet.ray.org_z[l] = oz;
      packet.ray.dir_x[l] = static_cast<float>((cos_yaw - left * sin_yaw) * inv);
      packet.ray.dir_y[l] = static_cast<float>((sin_yaw + left * cos_yaw) * inv);
      packet.ray.dir_z[l] = static_cast<float>(up * inv);
      // tnear = 0, not range_min: a surface closer than range_min gives no
      // return, it must not be seen through.
      packet.ray.tnear[l] = 0.0f;
      packet.ray.tfar[l] = static_cast<float>(range_max);
      packet.ray.time[l] = 0.0f;
      packet.ray.mask[l] = 0xFFFFFFFFu;
      packet.ray.id[l] = static_cast<unsigned>(l);
      packet.ray.flags[l] = 0;
      packet.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
      packet.hit.instID[0][l] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, s.top, &context, &packet);
    for (std::size_t l = 0; l < count; ++l) {
      const std::size_t px = first + l;
      const float t = packet.ray.tfar[l];
      const bool hit =
          packet.hit.geomID[l] != RTC_INVALID_GEOMETRY_ID && t >= range_min && t <= range_max;
      out.depth[px] = hit ? t * inverse_norm[l] : 0.0f;
      out.dynamic_mask[px] = 0;
      if (!hit) continue;
      const unsigned inst = packet.hit.instID[0][l];
      if (inst == RTC_INVALID_GEOMETRY_ID) continue;
      const int k = s.instance_obstacle[inst];
      out.dynamic_mask[px] = 1;
      ++out.dynamic_hits[static_cast<std::size_t>(k)];
      out.hit_sum[static_cast<std::size_t>(k)] +=
          Eigen::Vector3d(packet.ray.org_x[l] + static_cast<double>(t) * packet.ray.dir_x[l],
                          packet.ray.org_y[l] + static_cast<double>(t) * packet.ray.dir_y[l],
                          packet.ray.org_z[l] + static_cast<double>(t) * packet.ray.dir_z[l]);
    }
  }
}

double SimWorld::static_clearance(const Eigen::Vector2d& p, double r) const {
  double best = kInf;
  for (const StaticBox& b : impl_->scenario.boxes)
    best = std::min(best, rectangle_distance(p, b.min.head<2>(), b.max.head<2>()));
  for (const StaticCylinder& c : impl_->scenario.cylinders)
    best = std::min(best, (p - c.center).norm() - c.radius);
  return best - r;
}

double SimWorld::dynamic_clearance(std::size_t i, const Eigen::Vector2d& p, double r) const {
  const Impl& s = *impl_;
  if (i >= s.dynamic_positions.size())
    throw InvalidArgument("SimWorld::dynamic_clearance: obstacle " + std::to_string(i) +
                          " out of range (" + std::to_string(s.dynamic_positions.size()) + ")");
  return (p - s.dynamic_positions[i]).norm() - s.scenario.dynamics[i].radius - r;
}

double SimWorld::swept_clearance(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                                 double r) const {
  const Impl& s = *impl_;
  double best = kInf;
  for (const StaticBox& b : s.scenario.boxes)
    best = std::min(best, segment_rectangle_distance(p0, p1, b.min.head<2>(), b.max.head<2>()));
  for (const StaticCylinder& c : s.scenario.cylinders)
    best = std::min(best, segment_point_distance(p0, p1, c.center) - c.radius);
  for (std::size_t i = 0; i < s.dynamic_positions.size(); ++i)
    best = std::min(best, segment_point_distance(p0, p1, s.dynamic_positions[i]) -
                              s.scenario.dynamics[i].radius);
  return best - r;
}

}  // namespace spot::sim

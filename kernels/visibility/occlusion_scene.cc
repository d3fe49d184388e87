// The static occupancy grid as an Embree scene (include/spot/camera_yaw.hpp,
// OcclusionScene): a SIMD scan turns the grid into one bitmask per row, the
// bitmask is compared with the previous one (no change: no rebuild), runs of
// occupied cells are merged with identical runs of the next rows into boxes,
// each box becomes four vertical quads (z ∈ [−1, 1]) in coordinates relative
// to the grid origin, and the BVH is rebuilt. Rays are cast in the plane z = 0
// in 16-ray packets. The scan's Highway body is occlusion_scene_simd.cc.
//
// Allocation: one quad geometry stays attached to the scene for the life of
// the object. Its vertex and index buffers are Embree shared buffers over our
// own vectors, reserved once per grid shape to the largest mesh that shape can
// give (every row alternating occupied/free: ny·⌈nx/2⌉ boxes); a rebuild
// rewrites them in place, resets the item counts (rtcSetGeometryBuffer on the
// same RTCBuffer objects) and commits geometry and scene. Only a new grid
// shape allocates on our side; what Embree's BVH build itself still
// allocates is counted by spot_soak (docs/performance.md "Soak").
#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "kernels/common/dispatch_internal.hpp"
#include "kernels/visibility/occlusion_gridwalk.hpp"
#include "kernels/visibility/occlusion_scene_internal.hpp"
#include "spot/camera_yaw.hpp"
#include "spot/error.hpp"

namespace spot {

namespace {

[[noreturn]] void embree_failure(RTCDevice device, const char* where) {
  throw std::runtime_error(std::string("OcclusionScene: Embree error ") +
                           std::to_string(static_cast<int>(rtcGetDeviceError(device))) + " in " +
                           where);
}

}  // namespace

struct OcclusionScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  RTCGeometry mesh = nullptr;         // the one quad geometry, attached once
  RTCBuffer vertex_buffer = nullptr;  // shares vertices' storage
  RTCBuffer index_buffer = nullptr;   // shares indices' storage
  std::size_t box_capacity = 0;       // boxes the reserved buffers hold
  bool mesh_enabled = false;

  GridGeometry geometry{};
  float threshold = 0.0f;
  bool built = false;
  bool has_version = false;
  std::uint64_t version = 0;
  std::int64_t rebuilds = 0;

  int words = 0;                     // 64-bit words per bitmask row
  std::vector<std::uint64_t> bits;   // occupied cells of the scene, ny·words
  std::vector<std::uint64_t> fresh;  // scan of the grid being updated to
  std::vector<OccupancyBox> boxes;
  std::vector<OccupancyBox> open, next_open;  // boxes still growing upwards
  std::vector<float> vertices;                // 8 per box (x, y, z), +1 float of padding
  std::vector<std::uint32_t> indices;         // 4 quads per box

  Impl() {
    device = rtcNewDevice("threads=1");
    if (device == nullptr) throw std::runtime_error("OcclusionScene: rtcNewDevice failed");
    scene = rtcNewScene(device);
    if (scene == nullptr) {
      rtcReleaseDevice(device);
      throw std::runtime_error("OcclusionScene: rtcNewScene failed");
    }
    // A dynamic scene keeps its acceleration structure objects from one
    // commit to the next (a static scene re-creates them on every commit:
    // ~20–35 heap allocations per rebuild in Embree 3.13); with the medium
    // (SAH) build quality a rebuild of the one mesh then makes 2, and a node
    // block more when the BVH outgrows the ones it kept (2.45 per commit
    // measured, docs/performance.md "Soak"; the low quality one makes ~20).
    // Ray distances do not depend on the BVH: each quad's hit distance is
    // computed the same way whichever tree finds it.
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_DYNAMIC);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_MEDIUM);
    mesh = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_QUAD);
    if (mesh == nullptr) {
      rtcReleaseScene(scene);
      rtcReleaseDevice(device);
      throw std::runtime_error("OcclusionScene: rtcNewGeometry failed");
    }
    rtcAttachGeometry(scene, mesh);
    rtcDisableGeometry(mesh);  // no buffers yet
    rtcCommitScene(scene);
  }
  ~Impl() {
    rtcReleaseGeometry(mesh);
    if (vertex_buffer != nullptr) rtcReleaseBuffer(vertex_buffer);
    if (index_buffer != nullptr) rtcReleaseBuffer(index_buffer);
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  bool is_occupied(int i, int j) const {
    if (!built || !geometry.contains(i, j)) return false;
    return (bits[static_cast<std::size_t>(j) * words + (i >> 6)] >> (i & 63)) & 1u;
  }

  // Reserves boxes, the open lists and the mesh buffers for the largest mesh
  // of an nx × ny grid (a row has at most ⌈nx/2⌉ runs and each run starts or
  // continues one box: at most ny·⌈nx/2⌉ boxes), and points new shared Embree
  // buffers at the mesh vectors. Called when the grid shape changes.
  void reserve_for_shape(int nx, int ny) {
    const std::size_t runs_per_row = static_cast<std::size_t>(nx + 1) / 2;
    const std::size_t capacity = runs_per_row * static_cast<std::size_t>(ny);
    if (capacity <= box_capacity) return;
    boxes.reserve(capacity);
    open.reserve(runs_per_row);
    next_open.reserve(runs_per_row);
    vertices.reserve(capacity * kFloatsPerBox + 1);
    indices.reserve(capacity * kIndicesPerBox);
    RTCBuffer v = rtcNewSharedBuffer(device, vertices.data(), vertices.capacity() * sizeof(float));
    RTCBuffer q =
        rtcNewSharedBuffer(device, indices.data(), indices.capacity() * sizeof(std::uint32_t));
    if (v == nullptr || q == nullptr) embree_failure(device, "rtcNewSharedBuffer");
    if (vertex_buffer != nullptr) rtcReleaseBuffer(vertex_buffer);
    if (index_buffer != nullptr) rtcReleaseBuffer(index_buffer);
    vertex_buffer = v;
    index_buffer = q;
    box_capacity = capacity;
  }

  // Runs → boxes, in the fixed order both backends share.
  void merge_boxes() {
    visibility_detail::merge_occupancy_boxes(bits.data(), words, geometry.nx, geometry.ny, boxes,
                                             open, next_open);
  }

  // Four vertical quads per box, in metres relative to the grid origin.
  void make_mesh() {
    const double res = geometry.resolution;
    vertices.resize(boxes.size() * kFloatsPerBox + 1);  // within the reserve: no reallocation
    indices.resize(boxes.size() * kIndicesPerBox);
    for (std::size_t b = 0; b < boxes.size(); ++b) {
      const OccupancyBox& box = boxes[b];
      const float x[2] = {static_cast<float>(box.i0 * res), static_cast<float>(box.i1 * res)};
      const float y[2] = {static_cast<float>(box.j0 * res), static_cast<float>(box.j1 * res)};
      // Corners counter-clockwise: (x0,y0), (x1,y0), (x1,y1), (x0,y1); z = −1 then +1.
      const int cx[4] = {0, 1, 1, 0};
      const int cy[4] = {0, 0, 1, 1};
      float* v = vertices.data() + b * kFloatsPerBox;
      for (int level = 0; level < 2; ++level) {
        for (int c = 0; c < 4; ++c) {
          float* p = v + (level * 4 + c) * 3;
          p[0] = x[cx[c]];
          p[1] = y[cy[c]];
          p[2] = level == 0 ? -1.0f : 1.0f;
        }
      }
      const auto base = static_cast<std::uint32_t>(b * 8);
      std::uint32_t* q = indices.data() + b * kIndicesPerBox;
      for (std::uint32_t side = 0; side < 4; ++side) {
        const std::uint32_t next = (side + 1) % 4;
        q[side * 4 + 0] = base + side;
        q[side * 4 + 1] = base + next;
        q[side * 4 + 2] = base + 4 + next;
        q[side * 4 + 3] = base + 4 + side;
      }
    }
    vertices.back() = 0.0f;
  }

  void rebuild() {
    reserve_for_shape(geometry.nx, geometry.ny);
    merge_boxes();
    make_mesh();
    if (boxes.empty()) {
      if (mesh_enabled) rtcDisableGeometry(mesh);
      mesh_enabled = false;
    } else {
      rtcSetGeometryBuffer(mesh, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, vertex_buffer, 0,
                           3 * sizeof(float), boxes.size() * 8);
      rtcSetGeometryBuffer(mesh, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4, index_buffer, 0,
                           4 * sizeof(std::uint32_t), boxes.size() * 4);
      rtcUpdateGeometryBuffer(mesh, RTC_BUFFER_TYPE_VERTEX, 0);
      rtcUpdateGeometryBuffer(mesh, RTC_BUFFER_TYPE_INDEX, 0);
      if (!mesh_enabled) rtcEnableGeometry(mesh);
      mesh_enabled = true;
      rtcCommitGeometry(mesh);
    }
    rtcCommitScene(scene);
    if (rtcGetDeviceError(device) != RTC_ERROR_NONE) embree_failure(device, "rtcCommitScene");
    ++rebuilds;
  }

  static constexpr std::size_t kFloatsPerBox = 24;   // 8 corners × (x, y, z)
  static constexpr std::size_t kIndicesPerBox = 16;  // 4 quads × 4 corners
};

OcclusionScene::OcclusionScene() : impl_(std::make_unique<Impl>()) {}
OcclusionScene::~OcclusionScene() = default;
OcclusionScene::OcclusionScene(OcclusionScene&&) noexcept = default;
OcclusionScene& OcclusionScene::operator=(OcclusionScene&&) noexcept = default;

bool OcclusionScene::update(ConstGridView occupancy, float occupied_threshold) {
  const GridGeometry& g = occupancy.geometry();
  g.validate();
  if (!occupancy.empty() && (occupancy.data() == nullptr || occupancy.stride() < g.nx)) {
    throw InvalidArgument("OcclusionScene.update: occupancy must have data and stride >= nx (got " +
                          std::to_string(occupancy.stride()) + ")");
  }
  detail::require_finite("OcclusionScene.update", "occupied_threshold", occupied_threshold);
  Impl& s = *impl_;
  s.has_version = false;

  const int words = (g.nx + 63) / 64;
  const std::size_t size = static_cast<std::size_t>(words) * g.ny;
  s.fresh.resize(size);
  if (size > 0) {
    detail::apply_target_from_env();
    visibility_detail::occupancy_bits(occupancy.data(), occupancy.stride(), g.nx, g.ny,
                                      occupied_threshold, s.fresh.data(), words);
  }
  const bool same_shape = s.built && s.geometry.nx == g.nx && s.geometry.ny == g.ny &&
                          s.geometry.resolution == g.resolution;
  s.threshold = occupied_threshold;
  if (same_shape && std::equal(s.fresh.begin(), s.fresh.end(), s.bits.begin())) {
    s.geometry = g;  // the scene is relative to the origin: moving an unchanged map is free
    return false;
  }
  std::swap(s.bits, s.fresh);
  s.fresh.resize(size);  // so that the next, unchanged, update does not allocate
  s.words = words;
  s.geometry = g;
  s.built = true;
  s.rebuild();
  return true;
}

bool OcclusionScene::update(ConstGridView occupancy, float occupied_threshold,
                            std::uint64_t version) {
  Impl& s = *impl_;
  const GridGeometry& g = occupancy.geometry();
  if (s.built && s.has_version && s.version == version && s.threshold == occupied_threshold &&
      s.geometry.nx == g.nx && s.geometry.ny == g.ny && s.geometry.resolution == g.resolution &&
      s.geometry.origin_x == g.origin_x && s.geometry.origin_y == g.origin_y) {
    return false;
  }
  const bool rebuilt = update(occupancy, occupied_threshold);
  s.has_version = true;
  s.version = version;
  return rebuilt;
}

void OcclusionScene::cast_rays(double x, double y, std::span<const double> dir_x,
                               std::span<const double> dir_y, double max_distance,
                               std::span<double> distance) const {
  visibility_detail::validate_cast_rays(x, y, dir_x, dir_y, max_distance, distance);
  const Impl& s = *impl_;
  const std::size_t n = distance.size();
  const GridGeometry& g = s.geometry;
  if (s.built && g.nx > 0 && g.ny > 0) {
    const double fi = (x - g.origin_x) / g.resolution;
    const double fj = (y - g.origin_y) / g.resolution;
    if (fi >= 0.0 && fj >= 0.0 && fi < g.nx && fj < g.ny &&
        s.is_occupied(static_cast<int>(fi), static_cast<int>(fj))) {
      std::fill(distance.begin(), distance.end(), 0.0);  // a camera inside a wall sees nothing
      return;
    }
  }
  if (s.boxes.empty()) {
    std::fill(distance.begin(), distance.end(), max_distance);
    return;
  }
  const float ox = static_cast<float>(x - g.origin_x);
  const float oy = static_cast<float>(y - g.origin_y);
  const float tfar = static_cast<float>(max_distance);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  // One origin, neighbouring directions: coherent traversal is 2x faster here.
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 packet;
  alignas(64) int valid[16];
  for (std::size_t first = 0; first < n; first += 16) {
    for (int l = 0; l < 16; ++l) {
      const std::size_t k = first + l;
      const bool live = k < n;
      valid[l] = live ? -1 : 0;
      packet.ray.org_x[l] = ox;
      packet.ray.org_y[l] = oy;
      packet.ray.org_z[l] = 0.0f;
      packet.ray.tnear[l] = 0.0f;
      packet.ray.dir_x[l] = live ? static_cast<float>(dir_x[k]) : 1.0f;
      packet.ray.dir_y[l] = live ? static_cast<float>(dir_y[k]) : 0.0f;
      packet.ray.dir_z[l] = 0.0f;
      packet.ray.time[l] = 0.0f;
      packet.ray.tfar[l] = tfar;
      packet.ray.mask[l] = 0xFFFFFFFFu;
      packet.ray.id[l] = static_cast<unsigned>(l);
      packet.ray.flags[l] = 0;
      packet.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
      packet.hit.instID[0][l] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, s.scene, &context, &packet);
    const std::size_t count = std::min<std::size_t>(16, n - first);
    for (std::size_t l = 0; l < count; ++l) {
      distance[first + l] = packet.hit.geomID[l] == RTC_INVALID_GEOMETRY_ID
                                ? max_distance
                                : std::min(max_distance, static_cast<double>(packet.ray.tfar[l]));
    }
  }
}

const GridGeometry& OcclusionScene::geometry() const { return impl_->geometry; }
std::span<const OccupancyBox> OcclusionScene::boxes() const { return impl_->boxes; }
bool OcclusionScene::occupied(int i, int j) const { return impl_->is_occupied(i, j); }
std::int64_t OcclusionScene::rebuild_count() const { return impl_->rebuilds; }

}  // namespace spot

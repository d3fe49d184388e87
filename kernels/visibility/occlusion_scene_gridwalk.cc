// The occlusion scene on the grid ray walk (occlusion_gridwalk.hpp): always
// compiled; with SPOT_WITH_EMBREE=OFF it is also spot::OcclusionScene
// (include/spot/camera_yaw.hpp), occlusion_scene.cc (Embree) being left out
// of that build (kernels/CMakeLists.txt).
//
// No fused multiply-add here, as in sector_yaw_reference.cc, so that the
// reach march rounds exactly like sector_yaw_fan_reference's (GCC contracts
// by default where the target has FMA, as aarch64 always does).
#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>

#include "kernels/common/dispatch_internal.hpp"
#include "kernels/common/grid_ray_walk.hpp"
#include "kernels/visibility/occlusion_gridwalk.hpp"
#include "kernels/visibility/occlusion_scene_internal.hpp"
#include "spot/camera_yaw.hpp"
#include "spot/error.hpp"

namespace spot {

namespace visibility_detail {

namespace {

// Calls f(i0, i1) for every maximal run [i0, i1) of set bits of one row.
template <typename F>
void for_each_run(const std::uint64_t* w, int words, int nx, F&& f) {
  bool inside = false;
  int start = 0;
  for (int q = 0; q < words; ++q) {
    const std::uint64_t word = w[q];
    std::uint64_t flips = inside ? ~word : word;  // bits where the state changes
    while (flips != 0) {
      const int b = std::countr_zero(flips);
      if (inside) {
        f(start, q * 64 + b);
      } else {
        start = q * 64 + b;
      }
      inside = !inside;
      const std::uint64_t above = b == 63 ? 0 : ~std::uint64_t{0} << (b + 1);
      flips = (inside ? ~word : word) & above;
    }
  }
  if (inside) f(start, nx);
}

}  // namespace

void validate_cast_rays(double x, double y, std::span<const double> dir_x,
                        std::span<const double> dir_y, double max_distance,
                        std::span<const double> distance) {
  if (dir_x.size() != distance.size() || dir_y.size() != distance.size()) {
    throw InvalidArgument(
        "OcclusionScene.cast_rays: dir_x, dir_y and distance must have equal "
        "sizes (got " +
        std::to_string(dir_x.size()) + ", " + std::to_string(dir_y.size()) + ", " +
        std::to_string(distance.size()) + ")");
  }
  detail::require_finite("OcclusionScene.cast_rays", "x", x);
  detail::require_finite("OcclusionScene.cast_rays", "y", y);
  detail::require_non_negative("OcclusionScene.cast_rays", "max_distance", max_distance);
}

// Runs → boxes: a run continues the box above-left of it when both cover
// exactly the same columns.
void merge_occupancy_boxes(const std::uint64_t* bits, int words, int nx, int ny,
                           std::vector<OccupancyBox>& boxes, std::vector<OccupancyBox>& open,
                           std::vector<OccupancyBox>& next_open) {
  boxes.clear();
  open.clear();
  for (int j = 0; j < ny; ++j) {
    next_open.clear();
    std::size_t p = 0;
    for_each_run(bits + static_cast<std::size_t>(j) * words, words, nx, [&](int a, int b) {
      while (p < open.size() && open[p].i0 < a) boxes.push_back(open[p++]);
      if (p < open.size() && open[p].i0 == a && open[p].i1 == b) {
        OccupancyBox box = open[p++];
        box.j1 = j + 1;
        next_open.push_back(box);
        return;
      }
      if (p < open.size() && open[p].i0 == a) boxes.push_back(open[p++]);
      next_open.push_back({a, j, b, j + 1});
    });
    while (p < open.size()) boxes.push_back(open[p++]);
    std::swap(open, next_open);
  }
  boxes.insert(boxes.end(), open.begin(), open.end());
}

bool GridWalkOcclusion::occupied(int i, int j) const {
  if (!built_ || !geometry_.contains(i, j)) return false;
  return (bits_[static_cast<std::size_t>(j) * words_ + (i >> 6)] >> (i & 63)) & 1u;
}

bool GridWalkOcclusion::update(ConstGridView occupancy, float occupied_threshold) {
  const GridGeometry& g = occupancy.geometry();
  g.validate();
  if (!occupancy.empty() && (occupancy.data() == nullptr || occupancy.stride() < g.nx)) {
    throw InvalidArgument("OcclusionScene.update: occupancy must have data and stride >= nx (got " +
                          std::to_string(occupancy.stride()) + ")");
  }
  detail::require_finite("OcclusionScene.update", "occupied_threshold", occupied_threshold);
  has_version_ = false;

  const int words = (g.nx + 63) / 64;
  const std::size_t size = static_cast<std::size_t>(words) * g.ny;
  fresh_.resize(size);
  if (size > 0) {
    detail::apply_target_from_env();
    occupancy_bits(occupancy.data(), occupancy.stride(), g.nx, g.ny, occupied_threshold,
                   fresh_.data(), words);
  }
  const bool same_shape = built_ && geometry_.nx == g.nx && geometry_.ny == g.ny &&
                          geometry_.resolution == g.resolution;
  threshold_ = occupied_threshold;
  if (same_shape && std::equal(fresh_.begin(), fresh_.end(), bits_.begin())) {
    geometry_ = g;  // cells are relative to the origin: moving an unchanged map is free
    return false;
  }
  std::swap(bits_, fresh_);
  fresh_.resize(size);  // so that the next, unchanged, update does not allocate
  words_ = words;
  geometry_ = g;
  built_ = true;
  merge_occupancy_boxes(bits_.data(), words_, g.nx, g.ny, boxes_, open_, next_open_);
  ++rebuilds_;
  return true;
}

bool GridWalkOcclusion::update(ConstGridView occupancy, float occupied_threshold,
                               std::uint64_t version) {
  const GridGeometry& g = occupancy.geometry();
  if (built_ && has_version_ && version_ == version && threshold_ == occupied_threshold &&
      geometry_.nx == g.nx && geometry_.ny == g.ny && geometry_.resolution == g.resolution &&
      geometry_.origin_x == g.origin_x && geometry_.origin_y == g.origin_y) {
    return false;
  }
  const bool rebuilt = update(occupancy, occupied_threshold);
  has_version_ = true;
  version_ = version;
  return rebuilt;
}

// The reach march of sector_yaw_fan_reference (sector_yaw_reference.cc,
// ray_reach): the walk clipped to [t0, t1] of the grid ∩ [0, max_distance],
// stopping at the first occupied cell entered at t_in ≤ t1.
double GridWalkOcclusion::reach(double x, double y, double ux, double uy,
                                double max_distance) const {
  double hit = max_distance;
  const detail::RayClip clip = detail::clip_ray_to_grid(geometry_, x, y, ux, uy, max_distance);
  if (!clip.hit) return hit;
  detail::walk_grid_ray(geometry_, x, y, ux, uy, clip, [&](int i, int j, double t_in, double) {
    if (!(t_in <= clip.t1)) return true;
    if (!occupied(i, j)) return false;
    hit = std::min(max_distance, t_in);
    return true;
  });
  return hit;
}

void GridWalkOcclusion::cast_rays(double x, double y, std::span<const double> dir_x,
                                  std::span<const double> dir_y, double max_distance,
                                  std::span<double> distance) const {
  visibility_detail::validate_cast_rays(x, y, dir_x, dir_y, max_distance, distance);
  const std::size_t n = distance.size();
  if (!built_ || boxes_.empty()) {
    std::fill(distance.begin(), distance.end(), max_distance);
    return;
  }
  const GridGeometry& g = geometry_;
  const double fi = (x - g.origin_x) / g.resolution;
  const double fj = (y - g.origin_y) / g.resolution;
  if (fi >= 0.0 && fj >= 0.0 && fi < g.nx && fj < g.ny &&
      occupied(static_cast<int>(fi), static_cast<int>(fj))) {
    std::fill(distance.begin(), distance.end(), 0.0);  // a camera inside a wall sees nothing
    return;
  }
  for (std::size_t k = 0; k < n; ++k) distance[k] = reach(x, y, dir_x[k], dir_y[k], max_distance);
}

}  // namespace visibility_detail

#if !SPOT_WITH_EMBREE
// spot::OcclusionScene without Embree: the grid walk behind the same API.
struct OcclusionScene::Impl {
  visibility_detail::GridWalkOcclusion walk;
};

OcclusionScene::OcclusionScene() : impl_(std::make_unique<Impl>()) {}
OcclusionScene::~OcclusionScene() = default;
OcclusionScene::OcclusionScene(OcclusionScene&&) noexcept = default;
OcclusionScene& OcclusionScene::operator=(OcclusionScene&&) noexcept = default;

bool OcclusionScene::update(ConstGridView occupancy, float occupied_threshold) {
  return impl_->walk.update(occupancy, occupied_threshold);
}
bool OcclusionScene::update(ConstGridView occupancy, float occupied_threshold,
                            std::uint64_t version) {
  return impl_->walk.update(occupancy, occupied_threshold, version);
}
void OcclusionScene::cast_rays(double x, double y, std::span<const double> dir_x,
                               std::span<const double> dir_y, double max_distance,
                               std::span<double> distance) const {
  impl_->walk.cast_rays(x, y, dir_x, dir_y, max_distance, distance);
}
const GridGeometry& OcclusionScene::geometry() const { return impl_->walk.geometry(); }
std::span<const OccupancyBox> OcclusionScene::boxes() const { return impl_->walk.boxes(); }
bool OcclusionScene::occupied(int i, int j) const { return impl_->walk.occupied(i, j); }
std::int64_t OcclusionScene::rebuild_count() const { return impl_->walk.rebuild_count(); }
#endif  // !SPOT_WITH_EMBREE

}  // namespace spot

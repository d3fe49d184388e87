// Internal: the occlusion scene on the project's own grid ray walk
// (kernels/common/grid_ray_walk.hpp) instead of Embree. Always compiled; the
// build with SPOT_WITH_EMBREE=OFF routes spot::OcclusionScene
// (include/spot/camera_yaw.hpp) to it (occlusion_scene_gridwalk.cc), and the
// Embree build keeps it for the tests that compare the two backends
// (tests/visibility/occlusion_gridwalk_test.cpp).
//
// Same contract as OcclusionScene: the occupied cells are those with
// value >= threshold (NaN: free), scanned into one bitmask per row by the
// same SIMD scan (occupancy_bits); update() "rebuilds" only when the occupied
// set, nx, ny or the resolution changed (here a rebuild is the box merge, kept
// so that boxes() is the same list as the Embree scene's); a new origin alone
// moves the scene.
//
// cast_rays: distance[k] = min(max_distance, t_in of the first occupied cell
// that the walk from (x, y) along (dir_x[k], dir_y[k]) enters), the walk
// clipped to the grid and to t ≤ max_distance; 0 for every ray when (x, y)
// lies in an occupied cell; max_distance when the ray meets none. This is
// exactly the reach march of sector_yaw_fan_reference (bit-identical ρ_k).
// Against the Embree scene (float rays against box faces): hit/miss agree and
// distances differ by < 1e-4 m, except for rays that pass within float
// rounding of an occupied cell's corner, where one backend may hit the corner
// and the other pass it (the walk steps diagonally at an exact corner,
// docs/kernels.md "The grid ray walk"). Cost O(cells crossed) per ray, no
// allocation. const and safe to call concurrently, but not during update().
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "spot/camera_yaw.hpp"
#include "spot/grid.hpp"

namespace spot::visibility_detail {

// Every maximal horizontal run of set bits of `bits` (ny rows of `words`
// 64-bit words, nx columns), merged with identical runs of the rows above it,
// as boxes in a fixed order (the order of the Embree scene's boxes). `open`
// and `next_open` are scratch.
void merge_occupancy_boxes(const std::uint64_t* bits, int words, int nx, int ny,
                           std::vector<OccupancyBox>& boxes, std::vector<OccupancyBox>& open,
                           std::vector<OccupancyBox>& next_open);

// OcclusionScene::cast_rays' argument checks, shared by both backends
// (spot::InvalidArgument naming the argument).
void validate_cast_rays(double x, double y, std::span<const double> dir_x,
                        std::span<const double> dir_y, double max_distance,
                        std::span<const double> distance);

class GridWalkOcclusion {
 public:
  // See OcclusionScene::update (same validation and messages).
  bool update(ConstGridView occupancy, float occupied_threshold);
  bool update(ConstGridView occupancy, float occupied_threshold, std::uint64_t version);

  // See the file comment; spans of equal sizes, unit directions.
  void cast_rays(double x, double y, std::span<const double> dir_x, std::span<const double> dir_y,
                 double max_distance, std::span<double> distance) const;

  const GridGeometry& geometry() const { return geometry_; }
  std::span<const OccupancyBox> boxes() const { return boxes_; }
  bool occupied(int i, int j) const;  // false outside the grid
  std::int64_t rebuild_count() const { return rebuilds_; }

 private:
  double reach(double x, double y, double ux, double uy, double max_distance) const;

  GridGeometry geometry_{};
  float threshold_ = 0.0f;
  bool built_ = false;
  bool has_version_ = false;
  std::uint64_t version_ = 0;
  std::int64_t rebuilds_ = 0;
  int words_ = 0;                     // 64-bit words per bitmask row
  std::vector<std::uint64_t> bits_;   // occupied cells, ny·words
  std::vector<std::uint64_t> fresh_;  // scan of the grid being updated to
  std::vector<OccupancyBox> boxes_, open_, next_open_;
};

}  // namespace spot::visibility_detail

// The replan's maps (kernels/planner/local_map.hpp).
#include "kernels/planner/local_map.hpp"

#include <algorithm>
#include <cmath>

#include "spot/distance_field.hpp"

namespace spot::planner {

LocalMap::LocalMap(const PlannerParams& params, const GridGeometry& geometry)
    : distance_window_(params.distance_window),
      geometry_(geometry),
      occupied_(geometry, 0.0f),
      inflated_(geometry, 0.0f),
      guide_grid_(geometry, 0.0f),
      distance_(geometry.nx, geometry.ny) {}

void LocalMap::shift(const WindowShift& s) {
  inflated_.shift(s, 0.0f);
  occupied_.shift(s, 0.0f);
  guide_grid_.shift(s, 0.0f);
  geometry_ = occupied_.geometry();
}

void LocalMap::update(OccupancyMap& occupancy, GridView potential, const BeliefParams& belief,
                      const Eigen::Vector3d& position) {
  occupancy.occupied_mask(occupied_.view());
  clear_occupied(potential, occupied_.view(), belief);
  occupancy.inflate(inflated_.view());
  distance_.compute(distance_view(position), true);
}

ConstGridView LocalMap::distance_view(const Eigen::Vector3d& position) {
  const GridGeometry& geo = geometry_;
  const int cells = static_cast<int>(std::lround(distance_window_ / geo.resolution));
  const int side = std::min(geo.nx, std::max(1, cells));
  const int side_y = std::min(geo.ny, side);
  i0_ = std::clamp(geo.cell_x(position.x()) - side / 2, 0, geo.nx - side);
  j0_ = std::clamp(geo.cell_y(position.y()) - side_y / 2, 0, geo.ny - side_y);
  GridGeometry g = geo;
  g.origin_x += i0_ * geo.resolution;
  g.origin_y += j0_ * geo.resolution;
  g.nx = side;
  g.ny = side_y;
  const std::ptrdiff_t offset = static_cast<std::ptrdiff_t>(j0_) * inflated_.stride() + i0_;
  return ConstGridView(inflated_.data() + offset, inflated_.stride(), g);
}

ConstGridView LocalMap::guide_grid(double clearance_m) {
  const ConstGridView dist = distance_.view();
  const float clearance = static_cast<float>(clearance_m);
  const int i0 = i0_, j0 = j0_, i1 = i0 + dist.nx(), j1 = j0 + dist.ny();
  const int nx = geometry_.nx;
  for (int j = 0; j < geometry_.ny; ++j) {
    const float* __restrict inf = inflated_.row(j);
    float* __restrict g = guide_grid_.row(j);
    if (j < j0 || j >= j1) {
      for (int i = 0; i < nx; ++i) g[i] = inf[i] >= kOccupiedLevel ? 1.0f : 0.0f;
      continue;
    }
    const float* __restrict d = dist.row(j - j0);
    for (int i = 0; i < i0; ++i) g[i] = inf[i] >= kOccupiedLevel ? 1.0f : 0.0f;
    for (int i = i0; i < i1; ++i) g[i] = d[i - i0] < clearance ? 1.0f : 0.0f;
    for (int i = i1; i < nx; ++i) g[i] = inf[i] >= kOccupiedLevel ? 1.0f : 0.0f;
  }
  return guide_grid_.view();
}

}  // namespace spot::planner

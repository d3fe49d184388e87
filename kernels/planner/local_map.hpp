// kernels/planner/local_map.hpp — the maps the replan plans on: the occupied
// mask, the inflated map, the signed distance field over distance_window
// around the UAV, and the guide path's blocked grid. Internal to the planner
// (not installed).
#pragma once

#include <Eigen/Core>

#include "spot/distance_field.hpp"
#include "spot/planner.hpp"

namespace spot::planner {

// Map values are 0 or 1: a cell is occupied (blocked) from this up.
constexpr float kOccupiedLevel = 0.5f;

class LocalMap {
 public:
  LocalMap(const PlannerParams& params, const GridGeometry& geometry);

  // Moves every layer with the window (new cells 0).
  void shift(const WindowShift& s);

  // From the occupancy map: the occupied mask, M_p cleared on it (the
  // potential belief has no obstacle where one is seen), the inflated map
  // and the distance field around `position`.
  void update(OccupancyMap& occupancy, GridView potential, const BeliefParams& belief,
              const Eigen::Vector3d& position);

  // The guide path's grid: inside the distance field's square, blocked
  // within `clearance` m of the inflated map; beyond it, the inflated map.
  ConstGridView guide_grid(double clearance);

  const Grid& occupied() const { return occupied_; }
  const Grid& inflated() const { return inflated_; }
  const DistanceField& distance() const { return distance_; }

 private:
  // The part of the inflated map the distance field covers: the square of
  // distance_window around the UAV, clamped to the window (its size is
  // fixed, so the field never reallocates). Sets i0_, j0_.
  ConstGridView distance_view(const Eigen::Vector3d& position);

  double distance_window_;
  GridGeometry geometry_;
  Grid occupied_, inflated_, guide_grid_;
  DistanceField distance_;
  int i0_ = 0, j0_ = 0;  // cell of the window where the distance field starts
};

}  // namespace spot::planner

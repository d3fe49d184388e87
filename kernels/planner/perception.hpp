// kernels/planner/perception.hpp — integrating one sensor frame: belief
// predict (B1), visibility clearing of M_p (V1, V2), the occupancy update
// (M1, M2) and the tracks. Internal to the planner (not installed).
#pragma once

#include <vector>

#include "spot/planner.hpp"

namespace spot::planner {

class Perception {
 public:
  Perception(const PlannerParams& params, const GridGeometry& geometry);

  // Moves M_p (new cells P_prior) and the occupancy map with the window.
  void shift(const WindowShift& s);

  // One frame, in time order: predicts M_p when belief.dt has passed since
  // the last predict, filters a noisy depth image (M0), then (one thread
  // each) clears M_p in the frame's view and updates the occupancy map, then
  // the tracker. Adds the stages' wall times to `times` and a filtered frame
  // to counters.filtered_frames. Throws spot::InvalidArgument for a bad frame.
  void integrate(const SensorFrame& frame, StageTimes& times, StepCounters& counters);

  Grid& potential() { return potential_; }
  const Grid& potential() const { return potential_; }
  OccupancyMap& occupancy() { return occupancy_; }
  const OccupancyMap& occupancy() const { return occupancy_; }
  Tracker& tracker() { return tracker_; }

 private:
  void warm_up();
  void predict(double time, StageTimes& times);
  void clear_and_map(const SensorFrame& frame, const CameraPose2D& cam, StageTimes& times);

  PlannerParams params_;
  Grid potential_;
  GaussianDiffusion diffusion_;
  DepthFilter depth_filter_;
  OccupancyMap occupancy_;
  Tracker tracker_;
  std::vector<float> returns_;  // one bin per degree of the FoV
  double last_predict_;
};

}  // namespace spot::planner

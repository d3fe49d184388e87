// kernels/planner/servo_watch.hpp — (F2) the camera servo watch
// (ServoWatchParams, include/spot/planner.hpp; docs/planner.md "Faults"):
// whether the measured camera yaw follows the planner's targets, and whether
// a trajectory keeps to observed cells. Internal to the planner (not installed).
#pragma once

#include "spot/grid.hpp"
#include "spot/planner.hpp"
#include "spot/trajectory.hpp"

namespace spot::planner {

class ServoWatch {
 public:
  ServoWatch(const ServoWatchParams& params, double servo_rate)
      : params_(params), servo_rate_(servo_rate) {}

  // One step: time (s) and measured yaw (rad). Returns whether the servo is
  // degraded at `time`. O(1).
  bool update(double time, double measured_yaw);
  // The target the servo was sent after this step's replan (rad).
  void commanded(double target);
  bool degraded() const { return degraded_; }

 private:
  ServoWatchParams params_;
  double servo_rate_;
  bool has_last_ = false, has_target_ = false, degraded_ = false;
  double last_time_ = 0.0, last_yaw_ = 0.0, target_ = 0.0;
  double last_excess_ = 0.0;  // s, time of the last step beyond tolerance
  bool any_excess_ = false;
};

// (F2) The local time of the first sample of `trajectory` in [t_from,
// t_from + horizon] (clamped to its duration, every dt s) that is not seen
// recently — its cell of the potential belief M_p holds at least `level`
// (or is outside the window) — or −1 when all are. Samples within
// `skip_radius` (m, horizontal) of the first one are not tested: the camera
// does not clear the cells nearer than its range_min. Preconditions: dt > 0.
double first_unobserved_time(const UniformBSpline& trajectory, double t_from, double horizon,
                             double dt, ConstGridView belief, float level, double skip_radius);

}  // namespace spot::planner

// kernels/planner/safety.hpp — the dense safety check (docs/model.md O5) as a
// pure function of the spline, the distance field, the predicted obstacles
// and the parameters. Internal to the planner (not installed).
#pragma once

#include <span>

#include "spot/planner.hpp"

namespace spot::planner {

// The check's result: the smallest distance to the inflated map less the
// margin and to a predicted obstacle's disk less dynamic_margin (m; < 0:
// failed), and the local time of the first failure (−1: passed).
struct Safety {
  double static_clearance = 0.0;
  double dynamic_clearance = 0.0;
  double failure = -1.0;
  bool ok() const { return failure < 0.0; }
};

// The parameters the check reads, all from PlannerParams.
struct SafetyParams {
  double fraction = 2.0 / 3.0;  // safety_fraction: share of the remaining duration checked
  double margin = 0.1;          // safety_margin, m
  double start_slack = 0.02;    // safety_start_slack, m
  double dynamic_margin = 0.2;  // dynamic_margin, m
  double uav_radius = 0.25;     // optimizer.uav_radius, m
  double growth = 0.0;          // optimizer.obstacle_growth, m/s
  double dt = 0.05;             // safety_dt, s
  int max_samples = 4096;       // safety_max_samples
};
SafetyParams safety_params(const PlannerParams& params);

// Checks `traj` from local time t_from over `fraction` of its remaining
// duration every dt (every (t_end − t_from)/max_samples when that is longer,
// so that a check takes at most max_samples + 1 samples): p(t) against the field (less the margin,
// which never asks for more than the start's distance less start_slack: a UAV closer to a wall than
// the margin may move along it or away, not closer) and against each obstacle predicted as p + v·(t
// − t_from).
Safety check_safety(const UniformBSpline& traj, double t_from, const DistanceField& distance,
                    std::span<const RecognizedObstacle> obstacles, const SafetyParams& params);

}  // namespace spot::planner

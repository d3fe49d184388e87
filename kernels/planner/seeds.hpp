// kernels/planner/seeds.hpp — the solves' initial control points: the guide
// seed (O7, the local guide path fitted), the warm seed (O9, the previous
// trajectory's remainder then the guide path) and the two dodge seeds (O8,
// the guide seed bent to either side of the closest predicted obstacle).
// Internal to the planner (not installed).
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

#include "spot/planner.hpp"

namespace spot::planner {

// Capacity of every control point buffer: splines of up to this many points
// (fit_control_points' limit).
constexpr int kMaxControlPoints = 64;
// Fewest control points a solve has: three fixed at each end and one free.
constexpr int kMinControlPoints = 7;
// Control points fixed by the start state (and by the goal) (O6).
constexpr int kFixedControlPoints = 3;

// The start of `path` from `start` up to `horizon_m` of arc length into
// `out` (the point at horizon_m interpolated); returns its length (m).
double local_path(std::span<const PathPoint> path, const PathPoint& start, double horizon_m,
                  std::vector<PathPoint>& out);

// Control points of a seed over `length` m: one per ctrl_pt_dist, plus 3,
// clamped to [kMinControlPoints, kMaxControlPoints].
int control_point_count(double length, double ctrl_pt_dist);

// (O9) The warm path: from p along the previous trajectory from its local
// time tl0 (sampled every warm_sample_dt), then along `local` beyond the
// point nearest to where that ends, up to `length` m, into `out`. Returns
// false (out unusable) when the previous trajectory has less than
// warm_min_remaining s left or the path is not longer than warm_min_length.
bool warm_path(const UniformBSpline& previous, double tl0, const Eigen::Vector3d& p,
               std::span<const PathPoint> local, double length, const PlannerParams& params,
               std::vector<PathPoint>& out);

// (O8) The two dodge seeds from the guide seed `q_init` (n points, knot span
// ts): the free points near the closest predicted approach to an obstacle
// pushed by `offset` = radius + uav_radius + safe_distance along ± the
// path's normal there, with a Gaussian weight over at least
// dodge_min_width m. Returns false (sides untouched) when the path has no
// direction there.
bool dodge_seeds(std::span<const Eigen::Vector3d> q_init, double ts,
                 std::span<const RecognizedObstacle> obstacles, const PlannerParams& params,
                 std::span<Eigen::Vector3d> side0, std::span<Eigen::Vector3d> side1);

}  // namespace spot::planner

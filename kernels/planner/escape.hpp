// kernels/planner/escape.hpp — (O11) escape manoeuvres: when neither the
// candidate, the previous trajectory nor braking is safe in front of a
// moving obstacle, a fan of short manoeuvres (accelerate toward a velocity
// in one of escape_directions directions for escape_time, then brake to a
// stop, both at a_max) is checked, and the one that keeps the most distance
// from the predicted obstacles is flown if it keeps more than the
// alternatives (docs/model.md O11). Internal to the planner (not installed).
#pragma once

#include <span>

#include <Eigen/Core>

#include "spot/trajectory.hpp"

namespace spot::planner {

// The manoeuvre's position at time t >= 0 from (p, v): the velocity moves
// in a straight line toward v_target at rate a_max until go_time (or until
// reached), then toward zero at a_max, and stays there. Horizontal only
// (z and v.z() are held).
Eigen::Vector3d escape_position(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                const Eigen::Vector2d& v_target, double go_time, double a_max,
                                double t);

// Control points of that manoeuvre with knot span ts into out (at least
// kMinControlPoints): the first three from the start state (p, v, zero
// acceleration), the others at the positions of the local times (i − 1)·ts.
void escape_control_points(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                           const Eigen::Vector2d& v_target, double go_time, double a_max, double ts,
                           std::span<Eigen::Vector3d> out);

// The k-th of `directions` target velocities (k in [0, 2·directions)):
// speed v_max for k < directions, v_max / 2 beyond, at the angle
// 2π·(k mod directions)/directions from the x axis.
Eigen::Vector2d escape_target(int k, int directions, double v_max);

// What the fan's choice reads of a checked manoeuvre.
struct EscapeScore {
  double static_clearance = 0.0;   // m, from the safety check (< 0: hits the map)
  double dynamic_clearance = 0.0;  // m, from the safety check
  double progress = 0.0;           // m, the end point's advance toward the goal
};

// Whether a beats b: clear of the map first; then the larger dynamic
// clearance, counted up to `enough` (m; beyond it the two are equal); then
// more progress.
bool escape_better(const EscapeScore& a, const EscapeScore& b, double enough);

}  // namespace spot::planner

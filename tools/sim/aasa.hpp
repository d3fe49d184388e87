// The AASA baseline's camera policy (SPEC §4; after Chen et al., TMECH 2021,
// "active sense and avoid"), decoupled from the planner: 16 azimuth sectors
// with a staleness value that is reset when a sector is seen and grows with
// the UAV's speed otherwise; the head yaw maximises a weighted score of the
// current velocity direction (1.0), the planned direction (0.4), the change
// from the current head yaw (−0.6, a fluctuation penalty), tracked dynamic
// obstacles (1.0) and sector staleness (0.15); the head turns at most 0.5
// rad per decision. Candidate head yaws are every degree; the staleness
// term is the mean staleness of the sectors whose centres the candidate's FoV
// covers.
#pragma once

#include <array>
#include <span>

#include <Eigen/Core>

#include "spot/belief.hpp"

namespace spot::sim {

struct AasaParams {
  int sectors = 16;
  double weight_velocity = 1.0, weight_planned = 0.4, weight_change = -0.6, weight_obstacles = 1.0,
         weight_staleness = 0.15;
  double max_turn = 0.5;         // rad per decision
  double staleness_range = 6.0;  // m: staleness grows by speed·dt / staleness_range (1 = stale)
  double hfov_deg = 87.0;        // a sector is seen when its centre is inside the FoV
  double obstacle_range = 8.0;   // m: tracks farther away do not attract the head
};

class AasaPolicy {
 public:
  explicit AasaPolicy(const AasaParams& params = {});
  // Ages the sectors over dt at the UAV's speed and resets those the camera
  // (yaw `camera_yaw`) sees.
  void observe(double dt, double speed, double camera_yaw);
  // One decision: the new head yaw target (within max_turn of camera_yaw).
  double decide(const Eigen::Vector2d& position, const Eigen::Vector2d& velocity,
                const Eigen::Vector2d& planned_direction, double camera_yaw,
                std::span<const RecognizedObstacle> obstacles) const;
  double staleness(int sector) const { return staleness_[static_cast<std::size_t>(sector)]; }

 private:
  AasaParams params_;
  std::array<double, 64> staleness_{};
};

}  // namespace spot::sim

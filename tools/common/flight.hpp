// A minimal closed loop around spot::Planner on a BoxWorld: 30 Hz depth
// frames, detections of the dynamic cylinders (centroid of the hit pixels),
// a UAV that follows the planned trajectory exactly (perfect tracking), a
// camera servo that turns toward the planner's yaw target at ω_max. It is the
// "drive the planner from your own stack" example (docs/planner.md) and the
// planner tests' harness; the full simulator (tools/sim) adds dynamics,
// noise, Embree rendering and metrics.
#pragma once

#include <functional>
#include <vector>

#include <Eigen/Core>

#include "spot/planner.hpp"
#include "tools/common/box_world.hpp"

namespace spot::tools {

struct FlightConfig {
  Eigen::Vector3d start{0, 0, 1.2}, goal{10, 0, 1.2};
  double duration = 20.0;    // s of simulated time at most
  double frame_rate = 30.0;  // Hz
  int image_width = 160, image_height = 90;
  double uav_radius = 0.25;
  // Moves the world's dynamic cylinders for time t and UAV position.
  std::function<void(double t, const Eigen::Vector3d& uav, BoxWorld& world)> animate;
};

struct FlightSample {
  double time;
  Eigen::Vector3d position;
  double camera_yaw;
  double clearance;  // to every footprint, UAV disk included
};

struct FlightResult {
  std::vector<FlightSample> samples;
  bool reached_goal = false;
  bool collided = false;
  double min_clearance = 1e9;
  std::vector<double> cycle_times;  // planner step wall times of replan steps, s
  int replans = 0, kept_previous = 0, braking = 0;
};

FlightResult fly(BoxWorld world, const PlannerParams& params, const FlightConfig& config);

}  // namespace spot::tools

// The minimal closed loop around spot::Planner (tools/common/flight.hpp).
#include "tools/common/flight.hpp"

#include <algorithm>
#include <cmath>

#include "spot/angle.hpp"

namespace spot::tools {

FlightResult fly(BoxWorld world, const PlannerParams& params, const FlightConfig& cfg) {
  FlightResult result;
  Planner planner(params, cfg.start);
  const DepthIntrinsics intrinsics =
      intrinsics_for_hfov(params.sensor.hfov_deg, cfg.image_width, cfg.image_height);
  DepthFrameBuffers buffers;
  std::vector<Detection> detections;
  Eigen::Vector3d position = cfg.start, velocity = Eigen::Vector3d::Zero(),
                  acceleration = Eigen::Vector3d::Zero();
  double camera_yaw = std::atan2(cfg.goal.y() - cfg.start.y(), cfg.goal.x() - cfg.start.x());
  double yaw_target = camera_yaw;
  const double frame_dt = 1.0 / cfg.frame_rate;
  const UniformBSpline* trajectory = nullptr;
  double trajectory_start = 0.0;
  SensorFrame frame;
  for (int k = 0; k * frame_dt <= cfg.duration; ++k) {
    const double t = k * frame_dt;
    if (trajectory != nullptr) {
      const double tl = t - trajectory_start;
      position = trajectory->position(tl);
      velocity = trajectory->velocity(tl);
      acceleration = trajectory->acceleration(tl);
    }
    // Servo toward the target at ω_max.
    const double err = wrap_angle(yaw_target - camera_yaw);
    const double step = params.servo_rate * frame_dt;
    camera_yaw = wrap_angle(camera_yaw + std::clamp(err, -step, step));
    if (cfg.animate) cfg.animate(t, position, world);
    const double clearance = world.clearance(position.x(), position.y(), cfg.uav_radius);
    result.samples.push_back({t, position, camera_yaw, clearance});
    result.min_clearance = std::min(result.min_clearance, clearance);
    if (clearance < 0.0) {
      result.collided = true;
      break;
    }
    if ((position.head<2>() - cfg.goal.head<2>()).norm() < 0.5) {
      result.reached_goal = true;
      break;
    }
    // Render and detect.
    frame.time = t;
    frame.camera = {position.x(), position.y(), position.z() + params.camera_height, camera_yaw};
    world.render(frame.camera, intrinsics, params.sensor.range_max, buffers);
    detections.clear();
    for (std::size_t o = 0; o < world.dynamics.size(); ++o) {
      if (buffers.dynamic_hits[o] >= 3) {
        Detection d;
        d.x = buffers.hit_sum_x[o] / buffers.dynamic_hits[o];
        d.y = buffers.hit_sum_y[o] / buffers.dynamic_hits[o];
        d.radius = world.dynamics[o].radius;
        detections.push_back(d);
      }
    }
    frame.depth = buffers.depth.data();
    frame.depth_stride = cfg.image_width;
    frame.intrinsics = intrinsics;
    frame.dynamic_mask = buffers.dynamic_mask.data();
    frame.detections = detections;
    PlannerInput in;
    in.time = t;
    in.position = position;
    in.velocity = velocity;
    in.acceleration = acceleration;
    in.camera_yaw = camera_yaw;
    in.goal = cfg.goal;
    in.frames = std::span(&frame, 1);
    const PlannerOutput& out = planner.step(in);
    if (out.status != PlanStatus::no_replan) {
      result.cycle_times.push_back(out.times.total);
      yaw_target = out.camera_yaw_target;
      result.replans += out.status == PlanStatus::replanned;
      result.kept_previous += out.status == PlanStatus::kept_previous;
      result.braking += out.status == PlanStatus::braking;
    }
    trajectory = out.trajectory;
    trajectory_start = out.trajectory_start;
  }
  return result;
}

}  // namespace spot::tools

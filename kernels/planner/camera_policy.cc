// The camera yaw after a replan (kernels/planner/camera_policy.hpp).
#include "kernels/planner/camera_policy.hpp"

#include <algorithm>
#include <cmath>

#include "kernels/planner/local_map.hpp"
#include "kernels/planner/stage_clock.hpp"
#include "spot/angle.hpp"

namespace spot::planner {

namespace {
// Obstacles the per-obstacle buffers are reserved for: as many as the
// planner's obstacle list (planner.cc).
constexpr std::size_t kReservedObstacles = 64;
}  // namespace

double ahead_yaw(const YawInputs& in, const PlannerParams& params) {
  const PlannerInput& pin = *in.input;
  double yaw = pin.camera_yaw;
  const double tl = in.now - in.trajectory_start;
  const Eigen::Vector3d ahead = in.trajectory->position(tl + params.yaw_lookahead);
  const Eigen::Vector2d d = ahead.head<2>() - pin.position.head<2>();
  if (d.norm() > params.yaw_ahead_min_distance) {
    yaw = std::atan2(d.y(), d.x());
  } else if (in.status != PlanStatus::at_goal && in.guide_path.size() >= 2) {
    const PathPoint g = local_goal(in.guide_path, params.yaw_lookahead * params.optimizer.v_max);
    const double gx = g[0] - pin.position.x(), gy = g[1] - pin.position.y();
    if (std::hypot(gx, gy) > params.yaw_ahead_min_distance) yaw = std::atan2(gy, gx);
  }
  return yaw;
}

bool keep_previous_target(const SectorYawResult& sector, double previous_target, double hysteresis,
                          double* value) {
  // The window centred at the previous target.
  const int K = static_cast<int>(sector.curve.size());
  const int m = static_cast<int>(
      std::lround(wrap_angle(previous_target) / sector.bin_width - 0.5 * sector.window_bins));
  const double previous = sector.curve[static_cast<std::size_t>(((m % K) + K) % K)];
  *value = previous;
  return previous >= (1.0 - hysteresis) * sector.best_value;
}

CameraPolicyStage::CameraPolicyStage(const PlannerParams& params) : params_(params) {
  // Per-obstacle buffers, here and in sector_yaw's result and scratch: no
  // growth in flight up to kReservedObstacles obstacles.
  obstacle_urgency_.reserve(kReservedObstacles);
  obstacle_points_.reserve(kReservedObstacles);
  sector_.obstacle_visible.reserve(kReservedObstacles);
  sector_.scratch.obstacle_cos.reserve(kReservedObstacles);
  sector_.scratch.obstacle_sin.reserve(kReservedObstacles);
  sector_.scratch.obstacle_reach.reserve(kReservedObstacles);
}

void CameraPolicyStage::update_scene(ConstGridView occupied) {
  scene_.update(occupied, kOccupiedLevel);
}

bool keeps_track(const UniformBSpline& trajectory, double t0, const RecognizedObstacle& obstacle,
                 const CameraKeepParams& keep) {
  if (keep.mode == CameraKeep::off) return false;
  const Eigen::Vector2d p_o{obstacle.x, obstacle.y}, v_o{obstacle.vx, obstacle.vy};
  if (keep.mode == CameraKeep::approach) {
    const Eigen::Vector2d e0 = p_o - trajectory.position(t0).head<2>();
    const Eigen::Vector2d de0 = v_o - trajectory.velocity(t0).head<2>();
    if (!(e0.dot(de0) < 0.0)) return false;  // receding or keeping its distance
  }
  const int steps = static_cast<int>(std::floor(keep.horizon / keep.dt));
  for (int j = 0; j <= steps; ++j) {
    const double t = j * keep.dt;
    const Eigen::Vector2d e = p_o + v_o * t - trajectory.position(t0 + t).head<2>();
    if (e.norm() <= keep.distance) return true;
  }
  return false;
}

// U_r on the chosen trajectory, and the obstacles as weighted points (Y8,
// and Y9 unless keep.mode is off).
void CameraPolicyStage::recognized(const YawInputs& in,
                                   std::span<const RecognizedObstacle> obstacles) {
  const UniformBSpline& trajectory = *in.trajectory;
  obstacle_urgency_.resize(obstacles.size());
  obstacle_points_.resize(obstacles.size());
  if (!obstacles.empty()) {
    recognized_urgency_.evaluate(trajectory, obstacles, params_.recognized_urgency,
                                 obstacle_urgency_);
  }
  const bool keep = params_.keep.mode != CameraKeep::off;
  const double t0 = std::max(0.0, in.now - in.trajectory_start);
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    const double w = keep && keeps_track(trajectory, t0, obstacles[k], params_.keep)
                         ? params_.keep.weight
                         : params_.recognized_weight;
    obstacle_points_[k] = {obstacles[k].x, obstacles[k].y, w * obstacle_urgency_[k]};
  }
}

// CameraPolicy::sector_urgency: θ* (Y1–Y5), the look-ahead when nothing is
// worth observing (Y7), the previous target while it is nearly as good (Y6).
double CameraPolicyStage::sector_target(const YawInputs& in, double ahead, PlannerOutput& out) {
  const PlannerInput& pin = *in.input;
  const CameraPose2D cam{pin.position.x(), pin.position.y(), pin.camera_yaw};
  sector_yaw(scene_, in.urgency, obstacle_points_, cam, params_.sector, sector_);
  double target = sector_.best_yaw;
  out.sector_value = sector_.best_value;
  if (sector_.best_value < params_.yaw_min_urgency) return ahead;  // (Y7)
  double previous = 0.0;
  if (has_yaw_target_ && !sector_.curve.empty() &&
      keep_previous_target(sector_, yaw_target_, params_.yaw_hysteresis, &previous)) {
    target = yaw_target_;
    out.sector_value = previous;
  }
  return target;
}

void CameraPolicyStage::run(const YawInputs& in, std::span<const RecognizedObstacle> obstacles,
                            PlannerOutput& out) {
  auto t0 = Clock::now();
  recognized(in, obstacles);
  out.times.recognized = seconds_since(t0);
  t0 = Clock::now();
  const PlannerInput& pin = *in.input;
  double target = pin.camera_yaw;
  out.sector_value = 0.0;
  const double ahead = ahead_yaw(in, params_);
  out.ahead_yaw = ahead;
  switch (in.look_ahead && params_.camera_policy != CameraPolicy::external
              ? CameraPolicy::trajectory_ahead
              : params_.camera_policy) {
    case CameraPolicy::sector_urgency:
      target = sector_target(in, ahead, out);
      break;
    case CameraPolicy::trajectory_ahead:
      target = ahead;
      break;
    case CameraPolicy::external:
      break;
  }
  yaw_target_ = wrap_angle(target);
  has_yaw_target_ = true;
  out.camera_yaw_target = wrap_angle(target);
  const double step = params_.servo_rate * params_.replan_period;
  out.camera_yaw_command =
      wrap_angle(pin.camera_yaw + std::clamp(wrap_angle(target - pin.camera_yaw), -step, step));
  out.times.yaw = seconds_since(t0);
}

}  // namespace spot::planner

// kernels/planner/camera_policy.hpp — the camera yaw after a replan: U_r of
// the tracked obstacles on the chosen trajectory (Y8), the look-ahead
// direction (Y7), the policy's target (Y1–Y6 for sector_urgency) and one
// replan period of servo motion toward it. Internal to the planner.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

#include "spot/planner.hpp"

namespace spot::planner {

// What the camera policy reads of the replan.
struct YawInputs {
  const PlannerInput* input = nullptr;
  double now = 0.0;  // s
  const UniformBSpline* trajectory = nullptr;
  double trajectory_start = 0.0;  // s
  PlanStatus status = PlanStatus::no_replan;
  std::span<const PathPoint> guide_path;
  ConstGridView urgency;  // U_p
  // (F2) The servo does not follow its targets: look along the trajectory
  // (the policy's trajectory_ahead target), so that the space the UAV flies
  // into is seen (ServoWatchParams).
  bool look_ahead = false;
};

// The direction the UAV is going: toward the trajectory yaw_lookahead ahead
// or, when the trajectory stands still there (holding, braking, stuck in
// front of a narrow passage), the guide path yaw_lookahead·v_max ahead, so
// that the camera observes the way the planner wants to go; else the
// camera's yaw.
double ahead_yaw(const YawInputs& in, const PlannerParams& params);

// (Y6) Whether the previous target's window keeps at least
// (1 − yaw_hysteresis) of the best window's value; *value = its value.
bool keep_previous_target(const SectorYawResult& sector, double previous_target, double hysteresis,
                          double* value);

// (Y9) Whether keep.mode keeps `obstacle`: min ‖e(t)‖ over t = 0, dt, … ≤
// horizon is at most keep.distance, with e(t) = p_o + v_o·t − τ(t0 + t)
// (xy), t0 the trajectory's time now (s, >= 0), and, for
// CameraKeep::approach, the track closes in now, e(0)·ė(0) < 0. Never for
// CameraKeep::off.
bool keeps_track(const UniformBSpline& trajectory, double t0, const RecognizedObstacle& obstacle,
                 const CameraKeepParams& keep);

class CameraPolicyStage {
 public:
  explicit CameraPolicyStage(const PlannerParams& params);

  // Rebuilds the occlusion scene (Embree BVH) of the occupied cells.
  void update_scene(ConstGridView occupied);

  // Fills out's U_r times, sector_value, ahead_yaw, camera_yaw_target and
  // camera_yaw_command.
  void run(const YawInputs& in, std::span<const RecognizedObstacle> obstacles, PlannerOutput& out);

  std::span<const double> obstacle_urgency() const { return obstacle_urgency_; }
  const SectorYawResult& sector() const { return sector_; }

 private:
  void recognized(const YawInputs& in, std::span<const RecognizedObstacle> obstacles);
  double sector_target(const YawInputs& in, double ahead, PlannerOutput& out);

  PlannerParams params_;
  RecognizedUrgency recognized_urgency_;
  OcclusionScene scene_;
  SectorYawResult sector_;
  std::vector<double> obstacle_urgency_;
  std::vector<ObstacleUrgency> obstacle_points_;
  double yaw_target_ = 0.0;  // the policy's last target (Y6)
  bool has_yaw_target_ = false;
};

}  // namespace spot::planner

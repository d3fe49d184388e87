// One closed-loop trial of the simulator (SPEC §4): the true world
// (tools/sim/world.hpp) renders a depth frame at 30 Hz from a camera on a yaw
// servo; pedestrians are detected (≥ 3 hits, centroid + noise); spot::Planner
// (include/spot/planner.hpp) maps, tracks and replans; the UAV tracks the
// planned trajectory with a second-order controller at 180 Hz; collisions
// are swept-disk tests. Simulated time is decoupled from wall time: the
// result depends only on (scenario, method, seed, config), on any machine
// and for any thread count.
#pragma once

#include <cstdint>
#include <limits>
#include <functional>
#include <string>
#include <vector>

#include "spot/planner.hpp"
#include "tools/sim/faults.hpp"
#include "tools/sim/rng.hpp"
#include "tools/sim/scenario.hpp"
#include "tools/sim/trial_log.hpp"

namespace spot::sim {

// The four methods of SPEC §4, identical except camera policy and λ_v, and
// the reference `omni` (SPEC §8): the SPOT* planner fed by a 360° sensor rig
// (four 90° depth cameras on the servo), an upper bound for any camera policy
// on the same planner, shown as a reference, never as a competitor.
enum class Method { spot, spot_star, ego, aasa, omni };
const std::vector<std::string>& method_names();  // spot, spot_star, ego, aasa, omni
const char* to_string(Method method);
// Throws spot::InvalidArgument naming `key` for an unknown name.
Method parse_method(const std::string& name, const std::string& key = "--methods");

struct SimConfig {
  double d_f = 3.0;          // m, metrics' encounter distance
  double frame_rate = 30.0;  // Hz, depth camera
  int substeps = 6;          // controller steps per frame (180 Hz at 30 Hz)
  int image_width = 160, image_height = 90;
  double uav_radius = 0.25;                      // m
  double detection_noise = 0.05;                 // m, σ of the detection centroid per axis
  int min_hits = 3;                              // pixels on an obstacle for a detection
  double tracking_kp = 16.0, tracking_kd = 8.0;  // 1/s², 1/s: second-order tracking
  double accel_limit = 6.0;                      // m/s², actuator limit of the tracking controller
  double speed_limit = 3.0;                      // m/s
  double servo_rate = 3.14159265358979;          // rad/s, ω_max of the camera servo
  // m: the camera's maximum return range (spot eval --range), applied alike
  // to every method: the rendered depth, the belief clearing (fov), the
  // sector (Y2) and J_v disk (O1) radius r_s, the occupancy's ray length and
  // the opportunity bound. 6 m = the planner's defaults.
  double camera_range = 6.0;
  // Compute the opportunity bound (ObstacleTrace::detectable): a 360° rig of
  // four 90° cameras rendered at the camera's position whenever a pedestrian
  // is within range and the camera did not detect it. Changes no flight.
  bool opportunity_bound = true;
  int planner_threads = 1;  // OpenMP threads inside one trial's planner
  // PlannerParams::adapt_threads_to_load (fewer threads when the machine is
  // busy; results are the same either way).
  bool adapt_planner_threads = true;
  double window_size = 40.0;  // m, PlannerParams.window_size (side of the local map)
  // The planner's per-solve wall-time budget (and its replan_budget, set to
  // 1000× this) binds on a loaded machine and would make results
  // machine-dependent: the simulator caps iterations only.
  double optimizer_time_budget_s = 10.0;
  // SPOT and SPOT*: PlannerParams::recognized_weight (docs/model.md Y8);
  // NaN keeps the planner's default.
  double recognized_weight = std::numeric_limits<double>::quiet_NaN();
  // SPOT and SPOT*: PlannerParams::keep (docs/model.md Y9; spot eval
  // --camera-keep, --keep-weight, --keep-distance, --keep-horizon); the
  // default is the planner's (off).
  CameraKeepParams camera_keep;
  // SPOT: the region of J_v (OptimizerParams::observation_region; spot eval
  // --jv-region) and its weight λ_v (--jv-weight; NaN keeps the planner's
  // 0.25). SPOT* and the baselines have no J_v, so neither applies to them.
  ObservationRegion jv_region = ObservationRegion::disk;
  double jv_weight = std::numeric_limits<double>::quiet_NaN();
  bool jv_lateral = false;  // --jv-lateral: OptimizerParams::urgency_lateral
  // Every method: options for uncertain pedestrian predictions and the
  // time-reallocation cap (spot eval --velocity-shrinkage,
  // --obstacle-growth, --reallocation-iterations; docs/model.md K9, O2,
  // O5). NaN / -1 keep the planner's defaults (off).
  double velocity_shrinkage = std::numeric_limits<double>::quiet_NaN();  // TrackerParams
  double obstacle_growth = std::numeric_limits<double>::quiet_NaN();     // OptimizerParams, m/s
  int reallocation_iterations = -1;                                      // PlannerParams
  // --escape: PlannerParams::escape_directions (docs/model.md O11); -1: the default (12).
  int escape_directions = -1;
  // --escape-time, --escape-enough: PlannerParams::escape_time (s) and
  // escape_enough (m); NaN: the planner's defaults.
  double escape_time = std::numeric_limits<double>::quiet_NaN();
  double escape_enough = std::numeric_limits<double>::quiet_NaN();
  double escape_trigger = std::numeric_limits<double>::quiet_NaN();  // --escape-trigger, m
  // What the planner's inputs suffer (spot eval --faults; none by default).
  FaultConfig faults;
  void validate() const;  // InvalidArgument naming the field
};

// The planner parameters of a method (SPEC §4: SPOT λ_v 0.25 + θ*; SPOT* λ_v
// 0 + θ*; EGO λ_v 0 + look along the trajectory 1 s ahead; AASA λ_v 0 + the
// simulator's active-sensing camera policy, tools/sim/aasa.hpp).
PlannerParams method_params(Method method, const SimConfig& config);

// What an observer sees after each replan (for animations).
struct ReplanView {
  double time = 0.0;
  const Planner* planner = nullptr;
  const PlannerOutput* output = nullptr;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  double camera_yaw = 0.0;
  std::span<const Eigen::Vector2d> obstacles;  // true pedestrian positions
  const TrialLog* log = nullptr;               // the trial's log up to this sample
};

// `on_step` (profiling) is called after every planner step, replan or not,
// with the frame time and the step's output (its StageTimes); it may throw
// to end the trial early (spot profile's wall cap), which leaves run_trial.
TrialLog run_trial(const Scenario& scenario, Method method, std::uint64_t seed,
                   const SimConfig& config,
                   const std::function<void(const ReplanView&)>& on_replan = {},
                   const std::function<void(double, const PlannerOutput&)>& on_step = {});

}  // namespace spot::sim

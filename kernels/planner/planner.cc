// The planner loop (include/spot/planner.hpp, docs/model.md §9; the stages:
// docs/planner.md): a short step() over the stages, each in its own file
// under kernels/planner/ — perception (a frame), local_map (the maps), seeds
// (initial control points), solve_pool (the solves), safety (the check),
// acceptance (the pure decisions) and camera_policy (the yaw). Every buffer
// is allocated at construction.
#include "spot/planner.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <limits>
#include <string>

#include "kernels/common/load_governor.hpp"
#include "kernels/common/parallel.hpp"
#include "kernels/planner/acceptance.hpp"
#include "kernels/planner/escape.hpp"
#include "kernels/planner/camera_policy.hpp"
#include "kernels/planner/local_map.hpp"
#include "kernels/planner/perception.hpp"
#include "kernels/planner/pose_jump.hpp"
#include "kernels/planner/safety.hpp"
#include "kernels/planner/servo_watch.hpp"
#include "kernels/planner/seeds.hpp"
#include "kernels/planner/solve_pool.hpp"
#include "kernels/planner/stage_clock.hpp"
#include "spot/distance_field.hpp"
#include "spot/error.hpp"

namespace spot {

using planner::Clock;
using planner::seconds_since;

namespace {
// s: the replan period is reached despite the rounding of summed frame times.
constexpr double kTimeEpsilon = 1e-9;
// m/s: slower than this the braking trajectory has no direction (holds).
constexpr double kMinBrakeSpeed = 1e-6;

// The calling thread's OpenMP thread count for one step, restored on exit
// (also when the step throws).
class ThreadScope {
 public:
  ThreadScope(int user_threads, int step_threads)
      : user_(user_threads), changed_(step_threads != user_threads) {
    if (changed_) omp_set_num_threads(step_threads);
  }
  ~ThreadScope() {
    if (changed_) omp_set_num_threads(user_);
  }
  ThreadScope(const ThreadScope&) = delete;
  ThreadScope& operator=(const ThreadScope&) = delete;

 private:
  int user_;
  bool changed_;
};
}  // namespace

const char* to_string(CameraPolicy policy) {
  switch (policy) {
    case CameraPolicy::sector_urgency:
      return "sector_urgency";
    case CameraPolicy::trajectory_ahead:
      return "trajectory_ahead";
    case CameraPolicy::external:
      return "external";
  }
  return "unknown";
}

const char* to_string(CameraKeep keep) {
  switch (keep) {
    case CameraKeep::off:
      return "off";
    case CameraKeep::approach:
      return "approach";
    case CameraKeep::near:
      return "near";
  }
  return "unknown";
}

void CameraKeepParams::validate() const {
  const char* o = "PlannerParams.keep";
  if (mode != CameraKeep::off && mode != CameraKeep::approach && mode != CameraKeep::near) {
    throw InvalidArgument("PlannerParams.keep.mode: must be off, approach or near");
  }
  detail::require_range(o, "weight", weight, 0.0, 1e6);
  detail::require_range(o, "distance", distance, 0.0, 1e3);
  detail::require_positive(o, "distance", distance);
  detail::require_range(o, "horizon", horizon, 0.0, 60.0);
  detail::require_range(o, "dt", dt, 1e-3, 10.0);
}

const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::replanned:
      return "replanned";
    case PlanStatus::kept_previous:
      return "kept_previous";
    case PlanStatus::braking:
      return "braking";
    case PlanStatus::evasive:
      return "evasive";
    case PlanStatus::escaping:
      return "escaping";
    case PlanStatus::replanned_partial:
      return "replanned_partial";
    case PlanStatus::no_replan:
      return "no_replan";
    case PlanStatus::at_goal:
      return "at_goal";
  }
  return "unknown";
}

int PlannerParams::window_cells() const {
  return static_cast<int>(std::lround(window_size / resolution));
}

namespace {

// The stages' thresholds (PlannerParams, "Thresholds of the stages").
void validate_thresholds(const PlannerParams& p) {
  const char* o = "PlannerParams";
  detail::require_range(o, "start_snap_distance", p.start_snap_distance, 0.0, 1e6);
  detail::require_range(o, "previous_progress_min", p.previous_progress_min, 0.0, 1e6);
  detail::require_range(o, "warm_min_remaining", p.warm_min_remaining, 0.0, 1e6);
  detail::require_range(o, "warm_sample_dt", p.warm_sample_dt, 1e-3, 10.0);
  detail::require_range(o, "warm_min_length", p.warm_min_length, 0.0, 1e6);
  detail::require_range(o, "feasibility_tolerance", p.feasibility_tolerance, 1.0, 10.0);
  detail::require_range(o, "max_reallocation_rounds", p.max_reallocation_rounds, 0, 100);
  detail::require_range(o, "reallocation_max_iterations", p.reallocation_max_iterations, 0, 100000);
  detail::require_range(o, "rebound_weight_factor", p.rebound_weight_factor, 1.0, 1e6);
  detail::require_range(o, "max_rebound_rounds", p.max_rebound_rounds, 0, 8);
  detail::require_range(o, "safety_dt", p.safety_dt, 1e-3, 10.0);
  detail::require_range(o, "safety_start_slack", p.safety_start_slack, 0.0, 10.0);
  detail::require_range(o, "safety_max_samples", p.safety_max_samples, 1, 1 << 24);
  detail::require_range(o, "max_abs_position", p.max_abs_position, 1.0, 1e9);
  detail::require_range(o, "max_speed_ratio", p.max_speed_ratio, 1.0, 1e3);
  detail::require_range(o, "dodge_min_width", p.dodge_min_width, 0.0, 1e3);
  detail::require_range(o, "escape_directions", p.escape_directions, 0, 64);
  detail::require_range(o, "escape_time", p.escape_time, 0.0, 10.0);
  detail::require_range(o, "escape_enough", p.escape_enough, 0.0, 100.0);
  detail::require_range(o, "escape_trigger", p.escape_trigger, -100.0, 0.0);
  detail::require_range(o, "brake_control_points", p.brake_control_points,
                        planner::kMinControlPoints, planner::kMaxControlPoints);
  detail::require_range(o, "hold_control_points", p.hold_control_points, planner::kMinControlPoints,
                        planner::kMaxControlPoints);
  detail::require_range(o, "window_recentre_cells", p.window_recentre_cells, 0,
                        p.window_cells() / 2);
  detail::require_range(o, "yaw_ahead_min_distance", p.yaw_ahead_min_distance, 0.0, 1e6);
  detail::require_range(o, "load_window", p.load_window, 1, 64);
  detail::require_range(o, "load_trigger", p.load_trigger, 1, p.load_window);
}

// One sensor and vehicle model (issue 15; docs/planner.md): a nested copy of
// a quantity that PlannerParams owns must be left at its struct's default
// (derived() sets it) or equal the owner; the message names both fields.
void require_copy(const char* owner, double owner_value, const char* copy, double copy_value,
                  double copy_default) {
  if (copy_value == copy_default || copy_value == owner_value) return;
  throw InvalidArgument(std::string("PlannerParams.") + copy + ": must equal PlannerParams." +
                        owner + " = " + std::to_string(owner_value) + " (got " +
                        std::to_string(copy_value) + "; set " + owner +
                        " only, derived() copies it)");
}

void validate_copies(const PlannerParams& p) {
  const SensorModel& s = p.sensor;
  const FovParams fov{};
  const SectorYawParams sector{};
  const DiskParams disk{};
  const VisibleRegionParams visible{};
  const OccupancyParams occupancy{};
  const OptimizerParams optimizer{};
  require_copy("sensor.hfov_deg", s.hfov_deg, "fov.hfov_deg", p.fov.hfov_deg, fov.hfov_deg);
  require_copy("sensor.hfov_deg", s.hfov_deg, "sector.fov.hfov_deg", p.sector.fov.hfov_deg,
               sector.fov.hfov_deg);
  require_copy("sensor.range_min", s.range_min, "fov.range_min", p.fov.range_min, fov.range_min);
  require_copy("sensor.range_min", s.range_min, "sector.fov.range_min", p.sector.fov.range_min,
               sector.fov.range_min);
  require_copy("sensor.range_max", s.range_max, "fov.range_max", p.fov.range_max, fov.range_max);
  require_copy("sensor.range_max", s.range_max, "sector.fov.range_max", p.sector.fov.range_max,
               sector.fov.range_max);
  require_copy("sensor.range_max", s.range_max, "sector.range", p.sector.range, sector.range);
  require_copy("sensor.range_max", s.range_max, "disk.radius", p.disk.radius, disk.radius);
  require_copy("sensor.range_max", s.range_max, "visible.range", p.visible.range, visible.range);
  require_copy("sensor.range_max", s.range_max, "occupancy.max_range", p.occupancy.max_range,
               occupancy.max_range);
  require_copy("sensor.z_min", s.z_min, "occupancy.z_min", p.occupancy.z_min, occupancy.z_min);
  require_copy("sensor.z_max", s.z_max, "occupancy.z_max", p.occupancy.z_max, occupancy.z_max);
  require_copy("uav_radius", p.uav_radius, "optimizer.uav_radius", p.optimizer.uav_radius,
               optimizer.uav_radius);
  require_copy("uav_radius", p.uav_radius, "occupancy.inflation_radius",
               p.occupancy.inflation_radius, occupancy.inflation_radius);
}

void validate_nested(const PlannerParams& p) {
  p.belief.validate();
  p.fov.validate();
  p.occupancy.validate();
  p.urgency.validate();
  p.recognized_urgency.validate();
  p.sector.validate();
  p.disk.validate();
  p.visible.validate();
  p.optimizer.validate();
  const double spacing = p.optimizer.visible_lattice;
  if (!(spacing >= p.resolution && spacing <= p.sensor.range_max)) {
    throw InvalidArgument(
        "PlannerParams.optimizer.visible_lattice: must be in [resolution, sensor.range_max] = [" +
        std::to_string(p.resolution) + ", " + std::to_string(p.sensor.range_max) + "] m (got " +
        std::to_string(spacing) + ")");
  }
  const double lattice = p.optimizer.urgency_lattice, res = p.resolution;
  if (lattice > 0.0 && !(lattice >= 0.25 * res && lattice <= p.sensor.range_max)) {
    throw InvalidArgument(
        "PlannerParams.optimizer.urgency_lattice: must be 0 or in [resolution/4, "
        "sensor.range_max] = [" +
        std::to_string(0.25 * res) + ", " + std::to_string(p.sensor.range_max) + "] m (got " +
        std::to_string(lattice) + ")");
  }
  // One belief step's diffusion (B1, B2) at the window's resolution; the
  // kernel's own message would not name the fields.
  const double sigma = diffusion_sigma_cells(p.belief, p.belief.dt, p.resolution);
  if (!(sigma <= kMaxDiffusionSigmaCells)) {
    throw InvalidArgument(
        "PlannerParams.belief.sigma_v: one step's diffusion sqrt(sigma_v*dt)/"
        "resolution must be at most " +
        std::to_string(kMaxDiffusionSigmaCells) + " cells (got " + std::to_string(sigma) +
        " with dt " + std::to_string(p.belief.dt) + " s, resolution " +
        std::to_string(p.resolution) + " m)");
  }
  p.guide.validate();
  p.tracker.validate();
  p.keep.validate();
  p.pose_jump.validate();
  p.servo_watch.validate();
  p.depth_filter.validate();
}

}  // namespace

void SensorModel::validate() const {
  const char* o = "SensorModel";
  if (!(std::isfinite(hfov_deg) && hfov_deg > 0.0 && hfov_deg < 180.0)) {
    throw InvalidArgument("SensorModel.hfov_deg: must be finite and in (0, 180) (got " +
                          std::to_string(hfov_deg) + ")");
  }
  detail::require_non_negative(o, "range_min", range_min);
  if (!(std::isfinite(range_max) && range_max > range_min && range_max <= kMaxCameraRange)) {
    throw InvalidArgument(
        "SensorModel.range_max: must be finite, > range_min and <= kMaxCameraRange (got " +
        std::to_string(range_max) + ")");
  }
  detail::require_finite(o, "z_min", z_min);
  detail::require_finite(o, "z_max", z_max);
  if (!(z_max > z_min)) throw InvalidArgument("SensorModel.z_max: must be > z_min");
}

PlannerParams PlannerParams::derived() const {
  PlannerParams p = *this;
  p.fov.hfov_deg = p.sector.fov.hfov_deg = sensor.hfov_deg;
  p.fov.range_min = p.sector.fov.range_min = sensor.range_min;
  p.fov.range_max = p.sector.fov.range_max = sensor.range_max;
  if (p.sector.range != 0.0) p.sector.range = sensor.range_max;
  p.disk.radius = sensor.range_max;
  p.visible.range = sensor.range_max;
  p.occupancy.max_range = sensor.range_max;
  p.occupancy.z_min = sensor.z_min;
  p.occupancy.z_max = sensor.z_max;
  p.optimizer.uav_radius = p.occupancy.inflation_radius = uav_radius;
  return p;
}

void PlannerParams::validate() const {
  const char* o = "PlannerParams";
  detail::require_positive(o, "resolution", resolution);
  detail::require_range(o, "window_size", window_size, 4.0 * resolution, kMaxGridSide * resolution);
  detail::require_positive(o, "replan_period", replan_period);
  detail::require_positive(o, "replan_budget", replan_budget);
  detail::require_positive(o, "horizon_m", horizon_m);
  detail::require_range(o, "distance_window", distance_window, 2.0 * horizon_m, 1e6);
  detail::require_non_negative(o, "urgency_update_period", urgency_update_period);
  detail::require_positive(o, "servo_rate", servo_rate);
  detail::require_finite(o, "camera_height", camera_height);
  sensor.validate();
  detail::require_range(o, "uav_radius", uav_radius, 0.0, 100.0);
  detail::require_non_negative(o, "yaw_lookahead", yaw_lookahead);
  detail::require_range(o, "yaw_hysteresis", yaw_hysteresis, 0.0, 1.0);
  detail::require_range(o, "recognized_weight", recognized_weight, 0.0, 1e6);
  detail::require_non_negative(o, "yaw_min_urgency", yaw_min_urgency);
  detail::require_range(o, "safety_fraction", safety_fraction, 0.0, 1.0);
  detail::require_non_negative(o, "safety_margin", safety_margin);
  detail::require_range(o, "dynamic_margin", dynamic_margin, 0.0, 10.0);
  detail::require_range(o, "min_safe_horizon", min_safe_horizon, 0.0, 100.0);
  detail::require_range(o, "dodge_clearance", dodge_clearance, -10.0, 10.0);
  detail::require_non_negative(o, "guide_clearance", guide_clearance);
  detail::require_non_negative(o, "goal_tolerance", goal_tolerance);
  validate_thresholds(*this);
  validate_copies(*this);
  validate_nested(derived());
}

namespace {

GridGeometry window_geometry(const PlannerParams& p, const Eigen::Vector3d& start) {
  GridGeometry g;
  const int n = p.window_cells();
  g.resolution = p.resolution;
  g.nx = g.ny = n;
  g.origin_x = start.x() - 0.5 * n * p.resolution;
  g.origin_y = start.y() - 0.5 * n * p.resolution;
  return g;
}

// The start state of a replan (O6).
struct StartState {
  Eigen::Vector3d p, v, a;
};

planner::SolveOutcome outcome(const planner::SolveSlot& s) {
  return {s.safety.ok(), s.report.final.total, s.safety.static_clearance,
          s.safety.dynamic_clearance};
}

}  // namespace

struct Planner::Impl {
  PlannerParams params;
  planner::Perception perception;
  planner::LocalMap map;
  planner::CameraPolicyStage camera;
  Grid recognized, urgency;
  GuidePlanner guide;
  std::vector<PathPoint> path, local_path, warm_path;
  PotentialUrgency urgency_workspace;
  DiskIntegrator disks;
  VisibleRegion visible;  // (R4) on urgency and map.occupied(), bound every replan
  UniformBSpline trajectory, candidate, alternative, escape;
  double trajectory_start = 0.0;
  bool has_trajectory = false;
  std::vector<Eigen::Vector3d> q, q_init;
  std::vector<RecognizedObstacle> obstacles;
  planner::SafetyParams safety;
  planner::SolvePool pool;
  double last_replan = -std::numeric_limits<double>::infinity();
  double last_urgency = -std::numeric_limits<double>::infinity();
  double last_time = -std::numeric_limits<double>::infinity();
  bool force_replan = true;
  PlannerOutput out;
  planner::Budget budget;  // replan_budget from step()'s entry
  detail::LoadGovernor governor;
  // (F1) The pose-jump correction c = out.frame_offset, the input with c
  // taken off and the outputs with it put back (used only while c != 0).
  planner::PoseJumpDetector pose_jump;
  planner::ServoWatch servo_watch;  // (F2)
  PlannerInput corrected_input;
  std::vector<SensorFrame> corrected_frames;
  std::vector<Detection> corrected_detections;
  UniformBSpline output_trajectory;
  std::vector<Eigen::Vector3d> output_points;
  std::vector<RecognizedObstacle> output_obstacles;

  static std::vector<Eigen::Vector3d> hover(const Eigen::Vector3d& start) {
    return std::vector<Eigen::Vector3d>(planner::kMaxControlPoints, start);
  }

  Impl(const PlannerParams& p, const Eigen::Vector3d& start)
      : params(p),
        perception(p, window_geometry(p, start)),
        map(p, window_geometry(p, start)),
        camera(p),
        recognized(window_geometry(p, start), 0.0f),
        urgency(window_geometry(p, start), 0.0f),
        guide(p.guide),
        q(hover(start)),
        q_init(hover(start)),
        safety(planner::safety_params(p)),
        pool(p, q),
        governor(p.load_window, p.load_trigger),
        pose_jump(p.pose_jump),
        servo_watch(p.servo_watch, p.servo_rate) {
    const int n = p.window_cells();
    guide.reserve(n, n);
    path.reserve(4 * n);
    local_path.reserve(4 * n);
    warm_path.reserve(4 * n);
    obstacles.reserve(64);
    // Reserve the splines' storage for the largest N, then start with a
    // hover trajectory so that outputs are always valid.
    const double ts = p.optimizer.knot_span();
    trajectory.set_control_points(q, ts);
    candidate.set_control_points(q, ts);
    alternative.set_control_points(q, ts);
    escape.set_control_points(q, ts);
    trajectory.set_control_points(std::span(q.data(), p.hold_control_points), ts);
    output_trajectory.set_control_points(q, ts);
    output_points.reserve(planner::kMaxControlPoints);
    output_obstacles.reserve(64);
    corrected_frames.reserve(8);
    corrected_detections.reserve(64);
    budget.seconds = p.replan_budget;
    warm_up();
  }

  // The first call of a stage's kernel sizes and first touches its buffers
  // (the disk sums' prefix tables, the lattices' nodes, U_p's workspace,
  // the occlusion scene's BVH): a Planner's first replan was the slowest of
  // its episode, with ~1000 minor page faults (docs/performance.md "Tail
  // latency"). Run each once here, on the
  // empty maps of construction, and leave the layers as they were (U_p 0).
  // Each kernel's result depends only on its inputs, never on an earlier
  // call, so every step gives what it gave without this.
  void warm_up() {
    camera.update_scene(map.occupied().view());
    // U_p needs T = min(horizon_s, duration) > t_min (else the first replan
    // throws as it did before; the hover spline is the longest one).
    const bool urgency_defined =
        std::min(params.urgency.horizon_s, candidate.duration()) > params.urgency.t_min;
    if (needs_urgency() && urgency_defined) {
      ::spot::potential_urgency(perception.potential().view(), candidate, params.urgency,
                                urgency.view(), urgency_workspace);
      urgency.fill(0.0f);
    }
    if (disk_jv()) {
      disks.set_field(urgency.view(), params.disk);
      if (params.optimizer.urgency_lattice > 0.0) {
        pool.reset_lattices(disks, params.optimizer.urgency_lattice);
      }
    }
    bind_visible();  // the blocks and both lattices' node arrays
  }

  // Whether U_p is computed: J_v or the camera policy reads it.
  bool needs_urgency() const {
    return params.optimizer.lambda_v > 0.0 || params.camera_policy == CameraPolicy::sector_urgency;
  }

  // Whether J_v reads the disk sums (R1, R2): only the optimizer does, so
  // with λ_v = 0 (SPOT*) their prefix tables and lattices are not built.
  bool disk_jv() const {
    return params.optimizer.lambda_v > 0.0 &&
           params.optimizer.observation_region == ObservationRegion::disk;
  }

  // (F1) A jump of the estimate detected at this step: c += d, and the
  // trajectory (planned from the jumped positions) restarts from the
  // measured state at once.
  void detect_pose_jump(const PlannerInput& in) {
    const Eigen::Vector2d d =
        pose_jump.update(in.time, in.position.head<2>(), in.velocity.head<2>());
    if (d.isZero()) return;
    out.frame_offset += d;
    has_trajectory = false;
    force_replan = true;
  }

  // (F1) The input in the planner's frame: positions, camera poses and
  // detections less c; the goal is a world point and stays.
  const PlannerInput& corrected(const PlannerInput& in) {
    const Eigen::Vector2d c = out.frame_offset;
    corrected_input = in;
    corrected_input.position.head<2>() -= c;
    corrected_frames.assign(in.frames.begin(), in.frames.end());
    std::size_t detections = 0;
    for (const SensorFrame& f : in.frames) detections += f.detections.size();
    corrected_detections.resize(detections);
    std::size_t k = 0;
    for (SensorFrame& f : corrected_frames) {
      f.camera.x -= c.x();
      f.camera.y -= c.y();
      const std::size_t first = k;
      for (const Detection& d : f.detections) {
        corrected_detections[k] = d;
        corrected_detections[k].x -= c.x();
        corrected_detections[k].y -= c.y();
        ++k;
      }
      f.detections = std::span(corrected_detections.data() + first, f.detections.size());
    }
    corrected_input.frames = corrected_frames;
    return corrected_input;
  }

  // (F1) The trajectory and the tracks in the caller's frame (+ c).
  void publish() {
    out.trajectory = &trajectory;
    out.obstacles = obstacles;
    if (out.frame_offset.isZero()) return;
    const Eigen::Vector3d c(out.frame_offset.x(), out.frame_offset.y(), 0.0);
    output_points.assign(trajectory.control_points().begin(), trajectory.control_points().end());
    for (Eigen::Vector3d& p : output_points) p += c;
    output_trajectory.set_control_points(output_points, trajectory.knot_span());
    output_obstacles.assign(obstacles.begin(), obstacles.end());
    for (RecognizedObstacle& o : output_obstacles) {
      o.x += c.x();
      o.y += c.y();
    }
    out.trajectory = &output_trajectory;
    out.obstacles = output_obstacles;
  }

  planner::Safety check(const UniformBSpline& traj, double t_from) const {
    return planner::check_safety(traj, t_from, map.distance(), obstacles, safety);
  }

  void shift_window(const Eigen::Vector3d& position) {
    const WindowShift s = window_shift_to_centre(perception.potential().geometry(), position.x(),
                                                 position.y(), params.window_recentre_cells);
    if (s.none()) return;
    const long n = params.window_cells(), di = std::min<long>(std::abs(s.di), n),
               dj = std::min<long>(std::abs(s.dj), n);
    out.counters.window_shift_cells = (di + dj) * n - di * dj;
    perception.shift(s);
    recognized.shift(s, 0.0f);
    urgency.shift(s, 0.0f);
    map.shift(s);
  }

  // Makes slot k's solve the candidate (into q, candidate and the output's
  // optimizer report and clearances); returns whether it passed the check.
  bool adopt(int k, int n) {
    const planner::SolveSlot& slot = pool.slot(k);
    std::copy(slot.q.begin(), slot.q.begin() + n, q.begin());
    candidate.set_control_points(std::span(q.data(), n), slot.knot_span);
    out.optimizer = slot.report;
    out.feasibility_rounds = slot.rounds;
    out.candidate_static_clearance = slot.safety.static_clearance;
    out.candidate_dynamic_clearance = slot.safety.dynamic_clearance;
    out.candidate_failure_time = slot.safety.failure;
    return slot.safety.ok();
  }

  // The guide path from p to the goal into `path` (out.guide_status). It
  // keeps guide_clearance from the inflated map where it can: the fit of
  // the control points cuts corners, and a path hugging the inflated walls
  // would start the optimizer inside them. Falls back to the inflated map.
  void plan_guide(const Eigen::Vector3d& p, const Eigen::Vector3d& goal) {
    const ConstGridView grid = map.guide_grid(params.guide_clearance);
    out.guide_status = guide.plan_reusing(grid, {p.x(), p.y()}, {goal.x(), goal.y()}, path);
    count_search();
    if (!has_path(out.guide_status) || out.guide_status == GuidePathStatus::start_blocked) {
      out.guide_status =
          guide.plan_reusing(map.inflated().view(), {p.x(), p.y()}, {goal.x(), goal.y()}, path);
      count_search();
    }
  }

  // The last guide search into out.counters (a reused path is no search).
  void count_search() {
    const GuidePathInfo& info = guide.last_info();
    if (info.reused) return;
    ++out.counters.guide_searches;
    out.counters.guide_expansions += info.expansions;
  }

  // Solves [0, count) of the pool, their work into out.counters.
  void run_solves(int count, const planner::SolveProblem& problem) {
    const long nodes = pool.lattice_nodes();
    pool.run(count, problem);
    StepCounters& c = out.counters;
    c.lattice_nodes += pool.lattice_nodes() - nodes;
    for (int k = 0; k < count; ++k) {
      const planner::SolveSlot& slot = pool.slot(k);
      ++c.solves;
      c.optimizations += 1 + slot.rounds + slot.rebounds;
      c.iterations += slot.report.iterations;
      c.evaluations += slot.report.evaluations;
      c.iteration_limited += slot.report.status == OptimizerStatus::iteration_limit ? 1 : 0;
      c.time_limited += slot.report.status == OptimizerStatus::time_budget ? 1 : 0;
      c.rebounds += slot.rebounds;
    }
  }

  // The guide path and the occlusion scene (the Embree BVH of the occupied
  // cells, for the camera yaw at the end) are independent serial work: one
  // thread each. The guide stage's time covers both.
  void guide_and_scene(const Eigen::Vector3d& p, const Eigen::Vector3d& goal) {
    const auto t0 = Clock::now();
    std::exception_ptr errors[2];
    const auto scene = [&]() {
      try {
        camera.update_scene(map.occupied().view());
      } catch (...) {
        errors[0] = std::current_exception();
      }
    };
    const auto guide = [&]() {
      try {
        plan_guide(p, goal);
      } catch (...) {
        errors[1] = std::current_exception();
      }
    };
    // A region that would run on one thread is not entered (libgomp
    // allocates a team for each one; LLVM's libomp carries a non-forking
    // region's num_threads(2) over to this thread's next plain region): the
    // two in sequence, in the order a one-thread team runs them.
    if (spot::detail::team_worthwhile()) {
#pragma omp parallel sections num_threads(2)
      {
#pragma omp section
        scene();
#pragma omp section
        guide();
      }
    } else {
      scene();
      guide();
    }
    for (const std::exception_ptr& e : errors) {
      if (e) std::rethrow_exception(e);
    }
    out.times.guide = seconds_since(t0);
  }

  void hold(const Eigen::Vector3d& p, double now) {
    const int n = params.hold_control_points;
    for (int i = 0; i < n; ++i) q[i] = p;
    trajectory.set_control_points(std::span(q.data(), n), params.optimizer.knot_span());
    trajectory_start = now;
    has_trajectory = true;
  }

  // A trajectory from (p, v) that stops along the current direction at a_max.
  void brake_into(UniformBSpline& out_traj, const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
    const double ts = params.optimizer.knot_span();
    const int n = params.brake_control_points;
    start_control_points(p, v, Eigen::Vector3d::Zero(), ts, q.data());
    const double speed = v.head<2>().norm();
    const Eigen::Vector3d dir = speed > kMinBrakeSpeed
                                    ? Eigen::Vector3d(v.x() / speed, v.y() / speed, 0.0)
                                    : Eigen::Vector3d::Zero();
    const double stop_time = speed / params.optimizer.a_max;
    for (int i = planner::kFixedControlPoints; i < n; ++i) {
      const double t = std::min((i - 1) * ts, stop_time);
      q[i] = q[1] + dir * (speed * t - 0.5 * params.optimizer.a_max * t * t);
    }
    out_traj.set_control_points(std::span(q.data(), n), ts);
  }

  // (O11) The escape fan from the measured state: when the alternative that
  // decide() left comes too close to a predicted obstacle (its dynamic
  // clearance `reference` < escape_trigger; the default: the disks touch),
  // the best manoeuvre (planner::escape_better) goes into `escape` and the
  // status becomes escaping if it keeps more distance. The manoeuvres are not
  // checked against space not seen recently (F2's first_unobserved_time),
  // even when the servo is degraded.
  void escape_if_better(const PlannerInput& in, double reference) {
    const int directions = params.escape_directions;
    if (directions <= 0 || obstacles.empty() || !(reference < params.escape_trigger)) return;
    const double ts = params.optimizer.knot_span();
    const int n = params.brake_control_points;
    const std::span<Eigen::Vector3d> qs(q.data(), n);
    const double goal_distance = (in.goal - in.position).head<2>().norm();
    int best = -1;
    planner::EscapeScore best_score;
    for (int k = 0; k < 2 * directions; ++k) {
      const Eigen::Vector2d target = planner::escape_target(k, directions, params.optimizer.v_max);
      planner::escape_control_points(in.position, in.velocity, target, params.escape_time,
                                     params.optimizer.a_max, ts, qs);
      escape.set_control_points(qs, ts);  // scratch: braking's `alternative` stays as it is
      const planner::Safety s = check(escape, 0.0);
      planner::EscapeScore score{s.static_clearance, s.dynamic_clearance,
                                 goal_distance - (in.goal.head<2>() - qs[n - 1].head<2>()).norm()};
      if (best < 0 || planner::escape_better(score, best_score, params.escape_enough)) {
        best = k;
        best_score = score;
      }
    }
    if (best < 0 || best_score.static_clearance < 0.0 ||
        !(best_score.dynamic_clearance > reference)) {
      return;
    }
    planner::escape_control_points(in.position, in.velocity,
                                   planner::escape_target(best, directions, params.optimizer.v_max),
                                   params.escape_time, params.optimizer.a_max, ts, qs);
    escape.set_control_points(qs, ts);
    out.status = PlanStatus::escaping;
  }

  // The tracks at `now`, M_r rasterized, and the local maps.
  void refresh_maps(const PlannerInput& in) {
    auto t0 = Clock::now();
    const auto tracks = perception.tracker().obstacles(in.time);
    obstacles.assign(tracks.begin(), tracks.end());
    rasterize_recognized(recognized.view(), obstacles, params.belief);
    out.times.raster = seconds_since(t0);
    t0 = Clock::now();
    map.update(perception.occupancy(), perception.potential().view(), params.belief, in.position);
    out.times.distance = seconds_since(t0);
  }

  // Whether the previous trajectory at `now` may be started from or kept
  // (planner::previous_point_usable: not inside the inflated map when the
  // UAV is outside it). Needs the distance field of this step.
  bool previous_usable(const PlannerInput& in) const {
    if (!has_trajectory) return false;
    const double tl = std::clamp(in.time - trajectory_start, 0.0, trajectory.duration());
    const Eigen::Vector3d p = trajectory.position(tl);
    const DistanceField& d = map.distance();
    return planner::previous_point_usable(d.distance(p.x(), p.y()),
                                          d.distance(in.position.x(), in.position.y()));
  }

  // The previous trajectory's state at `now` when the UAV follows it
  // (within start_snap_distance) and it is usable, else the measured state.
  StartState start_state(const PlannerInput& in, bool usable) const {
    StartState s{in.position, in.velocity, in.acceleration};
    if (!usable) return s;
    const double tl = in.time - trajectory_start;
    if (tl <= trajectory.duration() &&
        (trajectory.position(tl) - in.position).norm() < params.start_snap_distance) {
      s = {trajectory.position(tl), trajectory.velocity(tl), trajectory.acceleration(tl)};
    }
    return s;
  }

  // U_p on the initial trajectory (held fixed during the solve), every
  // urgency_update_period, when J_v or the camera policy reads it.
  void refresh_urgency(double now) {
    const auto t0 = Clock::now();
    if (needs_urgency() && now - last_urgency >= params.urgency_update_period) {
      ::spot::potential_urgency(perception.potential().view(), candidate, params.urgency,
                                urgency.view(), urgency_workspace);
      if (disk_jv()) {
        disks.set_field(urgency.view(), params.disk);
        if (params.optimizer.urgency_lattice > 0.0) {
          pool.reset_lattices(disks, params.optimizer.urgency_lattice);
        }
      }
      last_urgency = now;
      out.counters.urgency_refreshed = true;
      const PotentialUrgencyStats& u = urgency_workspace.stats();
      out.counters.urgency_nodes = u.nodes;
      out.counters.urgency_cells = u.cells_evaluated;
      out.counters.urgency_evaluations = u.cell_node_evaluations;
    }
    out.times.urgency = seconds_since(t0);
  }

  // (R4, R5) The visible region on this replan's U_p and known occupancy,
  // and the slots' lattices on it, when J_v uses it.
  void bind_visible() {
    if (params.optimizer.observation_region != ObservationRegion::visible ||
        params.optimizer.lambda_v <= 0.0) {
      return;
    }
    visible.set_field(urgency.view(), map.occupied().view(), params.visible);
    pool.reset_visible(visible, params.optimizer.visible_lattice);
  }

  // (O9) Warm start. With dynamic obstacles tracked, a second solve starts
  // from the previous trajectory (its remainder, then the guide path beyond
  // it), so that a side chosen to pass an obstacle is kept from one replan
  // to the next instead of being re-decided from the guide path, which runs
  // through the obstacle, every replan. Seeds slot 1; returns whether it did.
  bool warm_seed(const StartState& s, double now, double length, int n) {
    if (!has_trajectory || obstacles.empty()) return false;
    if (!planner::warm_path(trajectory, now - trajectory_start, s.p, local_path, length, params,
                            warm_path)) {
      return false;
    }
    fit_control_points(warm_path, s.p, s.v, s.a, params.optimizer.knot_span(),
                       std::span(pool.slot(1).q.data(), n));
    return true;
  }

  // (O8) A dynamic obstacle ahead: the collision gradient pushes a head-on
  // trajectory back along itself (it stops short in front of an oncoming
  // pedestrian). Solve from the two sides at once and adopt the better one
  // (acceptance: choose_dodge). Returns whether the adopted one passed.
  bool dodge(const planner::SolveProblem& problem) {
    const int n = problem.n;
    const double first_clearance = out.candidate_dynamic_clearance;
    bool passed = false;
    if (planner::dodge_seeds(std::span(q_init.data(), n), problem.knot_span, obstacles, params,
                             std::span(pool.slot(0).q.data(), n),
                             std::span(pool.slot(1).q.data(), n))) {
      run_solves(2, problem);
      const std::array<planner::SolveOutcome, 2> sides{outcome(pool.slot(0)),
                                                       outcome(pool.slot(1))};
      const int best = planner::choose_dodge(sides, first_clearance);
      if (best >= 0) passed = adopt(best, n);
    }
    ++out.dodge_attempts;
    return passed;
  }

  // The seeds' solves (guide seed, warm seed, dodge seeds) and the one
  // adopted as the candidate (into candidate and out).
  planner::CandidateSummary solve(const StartState& s, double now) {
    planner::CandidateSummary c;
    if (!has_path(out.guide_status) || path.size() < 2) return c;
    const double ts0 = params.optimizer.knot_span();
    const double length =
        planner::local_path(path, {s.p.x(), s.p.y()}, params.horizon_m, local_path);
    const int n = planner::control_point_count(length, params.optimizer.ctrl_pt_dist);
    std::span<Eigen::Vector3d> qs(q.data(), n);
    fit_control_points(local_path, s.p, s.v, s.a, ts0, qs);
    candidate.set_control_points(qs, ts0);
    refresh_urgency(now);
    bind_visible();

    const auto t0 = Clock::now();
    planner::SolveProblem problem{n, {}, s.p, s.v, s.a, ts0, &map.distance(), budget};
    problem.context.distance = &map.distance();
    problem.context.urgency = disk_jv() ? &disks : nullptr;
    problem.context.obstacles = obstacles;
    problem.context.time_offset = 0.0;
    std::copy(qs.begin(), qs.end(), q_init.begin());
    std::copy(qs.begin(), qs.end(), pool.slot(0).q.begin());
    const bool warm = warm_seed(s, now, length, n);
    run_solves(warm ? 2 : 1, problem);
    int chosen = 0;
    if (warm) {
      out.warm_started = planner::take_warm(outcome(pool.slot(0)), outcome(pool.slot(1)));
      chosen = out.warm_started ? 1 : 0;
    }
    bool passed = adopt(chosen, n);
    if (!passed && !obstacles.empty() && out.candidate_dynamic_clearance < params.dodge_clearance &&
        budget.left() > 0.0) {
      passed = dodge(problem);
    }
    out.times.optimize = seconds_since(t0);
    c.have = true;
    c.passed = passed;
    c.failure_time = out.candidate_failure_time;
    c.static_clearance = out.candidate_static_clearance;
    c.dynamic_clearance = out.candidate_dynamic_clearance;
    return c;
  }

  // (F2) The servo does not follow: the candidate fails at its first
  // sample in space not seen recently; the previous trajectory, if it has
  // one, is not kept when what would be flown instead passes the check (a
  // candidate safe for min_safe_horizon, or braking): braking never
  // replaces a safe previous trajectory by an unsafe one (ServoWatchParams).
  void keep_to_observed(planner::Alternatives& alt, const PlannerInput& in, double previous_t) {
    const ServoWatchParams& w = params.servo_watch;
    const ConstGridView belief = perception.potential().view();
    const float level = static_cast<float>(w.observed_level) * params.belief.prior;
    const auto unobserved = [&](const UniformBSpline& traj, double t_from) {
      return planner::first_unobserved_time(traj, t_from, w.observed_horizon, params.safety_dt,
                                            belief, level, params.sensor.range_min);
    };
    planner::CandidateSummary& c = alt.candidate;
    if (c.have) {
      const double t = unobserved(candidate, 0.0);
      if (t >= 0.0 && (c.passed || t < c.failure_time)) {
        c.passed = false;
        c.failure_time = t;
      }
    }
    if (!alt.previous.safe || unobserved(trajectory, previous_t) < 0.0) return;
    planner::Alternatives without = alt;
    without.previous.safe = false;
    const planner::AcceptanceParams ap = planner::acceptance_params(params);
    bool braking_safe = false;
    if (planner::needs_braking(without, ap)) {
      brake_into(alternative, in.position, in.velocity);
      const planner::Safety b = check(alternative, 0.0);
      without.braking_dynamic_clearance = b.dynamic_clearance;
      braking_safe = b.ok();
    }
    const PlanStatus instead = planner::decide(without, ap);
    if (instead == PlanStatus::replanned || instead == PlanStatus::replanned_partial ||
        (instead == PlanStatus::braking && braking_safe)) {
      alt.previous.safe = false;
    }
  }

  // The previous trajectory (when usable), the braking one when needed,
  // decide() and the trajectory it names.
  void accept(const PlannerInput& in, const planner::CandidateSummary& c, bool usable) {
    const double now = in.time;
    planner::Alternatives alt;
    alt.candidate = c;
    alt.obstacles = !obstacles.empty();
    const double previous_t = now - trajectory_start;
    alt.previous.safe =
        usable && previous_t < trajectory.duration() && check(trajectory, previous_t).ok();
    if (alt.previous.safe) {
      const Eigen::Vector3d end = trajectory.position(trajectory.duration());
      alt.previous.remaining_progress = (end - in.position).head<2>().norm();
    }
    if (out.servo_degraded) keep_to_observed(alt, in, previous_t);
    const planner::AcceptanceParams ap = planner::acceptance_params(params);
    if (planner::needs_braking(alt, ap)) {
      brake_into(alternative, in.position, in.velocity);
      alt.braking_dynamic_clearance = check(alternative, 0.0).dynamic_clearance;
    }
    out.status = planner::decide(alt, ap);
    if (out.status == PlanStatus::braking || out.status == PlanStatus::evasive) {
      escape_if_better(in, out.status == PlanStatus::evasive ? c.dynamic_clearance
                                                             : alt.braking_dynamic_clearance);
    }
    switch (out.status) {
      case PlanStatus::escaping:
        std::swap(trajectory, escape);
        break;
      case PlanStatus::replanned:
      case PlanStatus::replanned_partial:
      case PlanStatus::evasive:
        std::swap(trajectory, candidate);
        break;
      case PlanStatus::braking:
        std::swap(trajectory, alternative);
        break;
      default:
        return;  // kept_previous
    }
    trajectory_start = now;
    has_trajectory = true;
  }

  void finish_yaw(const PlannerInput& in) {
    planner::YawInputs y;
    y.input = &in;
    y.now = in.time;
    y.trajectory = &trajectory;
    y.trajectory_start = trajectory_start;
    y.status = out.status;
    y.guide_path = path;
    y.urgency = urgency.view();
    y.look_ahead = out.servo_degraded;
    camera.run(y, obstacles, out);
  }

  void replan(const PlannerInput& in) {
    refresh_maps(in);
    const bool usable = previous_usable(in);
    const StartState s = start_state(in, usable);
    if ((in.goal.head<2>() - in.position.head<2>()).norm() < params.goal_tolerance) {
      camera.update_scene(map.occupied().view());
      hold(in.position, in.time);
      out.status = PlanStatus::at_goal;
      finish_yaw(in);
      return;
    }
    guide_and_scene(s.p, in.goal);
    out.dodge_attempts = 0;
    out.warm_started = false;
    accept(in, solve(s, in.time), usable);
    finish_yaw(in);
  }
};

namespace {

// The state the window can follow: position and goal within
// max_abs_position (m) on each axis, speed within max_speed_ratio · v_max.
void validate_state_bounds(const PlannerInput& in, const PlannerParams& p) {
  if (in.position.cwiseAbs().maxCoeff() > p.max_abs_position) {
    throw InvalidArgument("PlannerInput.position: beyond PlannerParams.max_abs_position");
  }
  if (in.goal.cwiseAbs().maxCoeff() > p.max_abs_position) {
    throw InvalidArgument("PlannerInput.goal: beyond PlannerParams.max_abs_position");
  }
  if (in.velocity.norm() > p.max_speed_ratio * p.optimizer.v_max) {
    throw InvalidArgument(
        "PlannerInput.velocity: faster than PlannerParams.max_speed_ratio * optimizer.v_max");
  }
}

// The frames' times, checked before any frame is integrated so that a
// rejected step leaves the planner as it was: each finite, not after the
// step's time, in time order and not before the last integrated frame
// (`integrated`, s; -inf before the first).
void validate_frame_times(const PlannerInput& in, double integrated) {
  double previous = integrated;
  for (const SensorFrame& f : in.frames) {
    if (!std::isfinite(f.time)) throw InvalidArgument("SensorFrame.time: must be finite");
    if (f.time > in.time) {
      throw InvalidArgument(
          "SensorFrame.time: after PlannerInput.time (frames come before the step)");
    }
    if (f.time < previous) {
      throw InvalidArgument(
          "SensorFrame.time: out of order (before the previous frame or an integrated one)");
    }
    previous = f.time;
  }
}

}  // namespace

Planner::Planner(const PlannerParams& params, const Eigen::Vector3d& start) {
  params.validate();
  if (!start.allFinite()) throw InvalidArgument("Planner.start: must be finite");
  if (start.cwiseAbs().maxCoeff() > params.max_abs_position) {
    throw InvalidArgument("Planner.start: beyond PlannerParams.max_abs_position");
  }
  impl_ = std::make_unique<Impl>(params.derived(), start);
}

Planner::~Planner() = default;

void Planner::request_replan() { impl_->force_replan = true; }

const PlannerOutput& Planner::step(const PlannerInput& raw) {
  Impl& m = *impl_;
  const auto start = Clock::now();
  m.budget.start = start;
  if (!std::isfinite(raw.time) || !raw.position.allFinite() || !raw.velocity.allFinite() ||
      !raw.acceleration.allFinite() || !raw.goal.allFinite() || !std::isfinite(raw.camera_yaw)) {
    throw InvalidArgument(
        "PlannerInput: time, position, velocity, acceleration, goal and camera_yaw must be finite");
  }
  if (raw.time < m.last_time) throw InvalidArgument("PlannerInput.time: went backwards");
  validate_state_bounds(raw, m.params);
  validate_frame_times(raw, m.perception.tracker().time());
  m.last_time = raw.time;
  const int user_threads = omp_get_max_threads();
  const int threads =
      m.params.adapt_threads_to_load ? m.governor.threads(user_threads) : user_threads;
  const ThreadScope thread_scope(user_threads, threads);
  m.out.threads = threads;
  m.out.times = StageTimes{};
  m.out.counters = StepCounters{};
  m.out.status = PlanStatus::no_replan;
  m.detect_pose_jump(raw);
  const PlannerInput& in = m.out.frame_offset.isZero() ? raw : m.corrected(raw);
  m.out.servo_degraded = m.params.camera_policy != CameraPolicy::external &&
                         m.servo_watch.update(in.time, in.camera_yaw);
  const auto t0 = Clock::now();
  m.shift_window(in.position);
  m.out.times.shift = seconds_since(t0);
  for (const SensorFrame& f : in.frames) m.perception.integrate(f, m.out.times, m.out.counters);
  if (m.force_replan || in.time - m.last_replan >= m.params.replan_period - kTimeEpsilon) {
    m.replan(in);
    m.servo_watch.commanded(m.out.camera_yaw_target);
    m.last_replan = in.time;
    m.force_replan = false;
  }
  m.publish();
  m.out.trajectory_start = m.trajectory_start;
  m.out.obstacle_urgency = m.camera.obstacle_urgency();
  m.out.times.total = seconds_since(start);
  return m.out;
}

const PlannerParams& Planner::params() const { return impl_->params; }
ConstGridView Planner::potential_belief() const { return impl_->perception.potential().view(); }
ConstGridView Planner::recognized_belief() const { return impl_->recognized.view(); }
ConstGridView Planner::potential_urgency() const { return impl_->urgency.view(); }
ConstGridView Planner::inflated_occupancy() const { return impl_->map.inflated().view(); }
const OccupancyMap& Planner::occupancy() const { return impl_->perception.occupancy(); }
const DistanceField& Planner::distance_field() const { return impl_->map.distance(); }
std::span<const PathPoint> Planner::guide_path() const { return impl_->path; }
const SectorYawResult& Planner::sector() const { return impl_->camera.sector(); }

}  // namespace spot

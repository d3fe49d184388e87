// spot/planner.hpp — the thin planner loop (docs/model.md §9, O5–O10; SPEC 3.4): one
// object a user drops into an existing stack. Each step:
//
//   frames:  shift window → belief predict → visibility + belief update →
//            occupancy → tracks                                  (per frame)
//   replan:  M_r → distance transform → guide path / initial τ → U_p map →
//            optimize (+ time reallocation, safety check) → U_r + camera yaw
//
// Everything is allocated at construction; a step in steady state allocates
// nothing, is deterministic (same inputs → same outputs, any thread count),
// and times every stage.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "spot/belief.hpp"
#include "spot/camera_yaw.hpp"
#include "spot/depth_filter.hpp"
#include "spot/export.hpp"
#include "spot/guide_path.hpp"
#include "spot/occupancy.hpp"
#include "spot/optimizer.hpp"
#include "spot/recognized_urgency.hpp"
#include "spot/region.hpp"
#include "spot/tracker.hpp"
#include "spot/trajectory.hpp"
#include "spot/urgency.hpp"
#include "spot/visibility.hpp"
#include "spot/visible_region.hpp"

namespace spot SPOT_API {

// How the planner chooses the camera yaw target.
enum class CameraPolicy {
  sector_urgency,    // θ* of the occlusion-aware sector urgency (SPOT, SPOT*)
  trajectory_ahead,  // the direction to the trajectory point 1 s ahead (EGO-Planner's server)
  external,          // the caller decides (e.g. AASA in the simulator); target = current yaw
};
const char* to_string(CameraPolicy policy);

// The sensor and vehicle model (docs/planner.md, "One sensor and vehicle
// model"): the depth camera's field of view, sensing range and height band,
// each held once. The nested kernel structs of PlannerParams do not hold
// their own values of these: PlannerParams::derived() fills their copies
// from here (the Planner does at construction), as listed per field.
struct SensorModel {
  // Horizontal field of view, in (0, 180); one return bin per degree (ceil).
  // → fov.hfov_deg (V1, V2), sector.fov.hfov_deg (the window W of Y3).
  double hfov_deg = 87.0;
  // m, r_min >= 0: nearer cells are not cleared, nearer obstacles not
  // counted. → fov.range_min, sector.fov.range_min.
  double range_min = 0.2;
  // m, the sensing range r_s, in (range_min, kMaxCameraRange]. → fov.range_max
  // (V2), sector.fov.range_max (Y2), disk.radius (R1), occupancy.max_range (M2).
  double range_max = 6.0;
  // m: height band of the returns that occlude (V1) and are mapped (M2),
  // finite, z_max > z_min. → occupancy.z_min, occupancy.z_max.
  double z_min = 0.3;
  double z_max = 2.5;
  void validate() const;  // spot::InvalidArgument naming SensorModel.<field>
};

// (Y9) How the sector score weighs a tracked obstacle's U_r (docs/model.md
// Y8, Y9). CameraPolicy::sector_urgency only.
enum class CameraKeep {
  off,       // every track weighs recognized_weight (Y8): today's camera, the default
  approach,  // a track closing in on the planned trajectory (Y9) weighs keep.weight instead
  near,      // a track within keep.distance of it now or inside keep.horizon, closing or not (Y9)
};
const char* to_string(CameraKeep keep);

// (Y9) Track o is *kept* when its predicted path comes within `distance`
// of the planned trajectory inside `horizon` and, for CameraKeep::approach,
// it closes in now:
//   e(t) = p_o + v_o·t − τ(t),  d_o = min_{t = 0, dt, … ≤ horizon} ‖e(t)‖,
//   approach: kept ⇔ e(0)·ė(0) < 0 and d_o ≤ distance;  near: kept ⇔ d_o ≤ distance,
// t from now along the chosen trajectory τ (xy), p_o, v_o the track's
// estimate now. A kept track enters B_k with w = weight, any other with
// recognized_weight. validate() throws spot::InvalidArgument naming
// PlannerParams.keep.<field>.
struct CameraKeepParams {
  CameraKeep mode = CameraKeep::off;
  double weight = 0.01;   // w_k, weight of a kept track's U_r in B_k; in [0, 1e6]
  double distance = 3.0;  // m, d_k, closest approach that makes a track matter; in (0, 1e3]
  double horizon = 2.0;   // s, T_k, how far ahead along τ the approach is looked for; in [0, 60]
  double dt = 0.1;        // s, sampling step of the closest approach; in [1e-3, 10]
  void validate() const;
};

// (F1) Pose-jump detection (issue #17; docs/planner.md "Faults"): a step
// of the position estimate that the measured velocity does not explain
// (a relocalization, a VIO glitch) would leave the map in the old frame and
// put every new wall, detection and trajectory in the new one. Per step k
// (times t_k, horizontal position p_k and velocity v_k of PlannerInput):
//   D_k = D_{k−1} + ½(v_{k−1} + v_k)(t_k − t_{k−1}),  o_k = p_k − D_k  (dead-reckoning offset)
//   pre = mean of o over the `window` steps before the last `window`, post = mean over the last
//   jump ⇔ ‖post − pre‖ > threshold and every o of each window within threshold/4 of its
//   mean (a ramp, i.e. a velocity that does not match the positions, never passes).
// A jump d = post − pre is taken as an error of the estimate: the planner
// adds d to its correction c (PlannerOutput::frame_offset), subtracts c from
// every position, camera pose and detection it is given, keeps its map and
// its goal (a world point) where they are, restarts the trajectory from the
// measured state and returns trajectories and tracks in the caller's frame
// (+ c), so that a controller on the same estimate tracks them. A gap of
// more than max_step_dt between steps restarts the detector. Without a jump
// nothing changes (c = 0). validate() throws spot::InvalidArgument naming
// PlannerParams.pose_jump.<field>.
struct PoseJumpParams {
  // m, in [0, 1e3]; 0 switches the detection off. Above the integration
  // error of the dead reckoning (mm per step) and the pose noise of the
  // windows' means (σ·√(2/window)); a smaller step is not told from noise.
  double threshold = 0.2;
  int window = 3;            // steps per window, in [1, 16]
  double max_step_dt = 0.5;  // s, in (0, 1e3]
  void validate() const;
};

// (F2) Servo watch (issue #17; docs/planner.md "Faults"): a camera servo
// that lags, runs slow or sticks looks elsewhere than the planner commanded,
// and the UAV flies into space the camera never saw (unknown cells count as
// free). Per step k with the measured yaw y_k (PlannerInput::camera_yaw) and
// the target T of the last replan before it:
//   ŷ_k = y_{k−1} + clamp(wrap(T − y_{k−1}), ±servo_rate·(t_k − t_{k−1})),
//   degraded at t ⇔ |wrap(y_k − ŷ_k)| > tolerance at some step k with t_k ≥ t − hold.
// While degraded, a new trajectory (and the previous one, to be kept) must
// keep to space seen recently over its first observed_horizon s, sampled
// every safety_dt: cells whose potential belief M_p is below
// observed_level·belief.prior (a cell the camera cleared and the diffusion
// (B1) has not refilled; no return clears as far as the range, unlike the
// occupancy map's carving), beyond sensor.range_min of its start. The first
// sample outside is its failure time (O10), so the planner shortens, keeps
// or brakes instead;
// and the camera looks along the trajectory (the trajectory_ahead target),
// so that the space the UAV is to fly into gets seen.
// A servo that follows its targets (the model's rate) is never degraded;
// CameraPolicy::external (the caller moves the camera) has no target and is
// not watched. validate() throws spot::InvalidArgument naming
// PlannerParams.servo_watch.<field>.
struct ServoWatchParams {
  // rad per step, in [0, π]; 0 switches the watch off. Above the yaw noise
  // of the measurement (√2·σ) and below servo_rate·Δt (a servo that does not
  // move at all against a target farther than that).
  double tolerance = 0.05;
  double hold = 1.0;              // s, in [0, 1e3]
  double observed_horizon = 1.0;  // s, in [0, 60]
  double observed_level = 0.5;    // share of belief.prior, in (0, 1]
  void validate() const;
};

struct PlannerParams {
  double window_size = 40.0;    // m, side of the square local window
  double resolution = 0.1;      // m, cell side
  double replan_period = 0.08;  // s between replans (step() replans when this much time passed)
  // s of wall time per step, from step()'s entry: each solve gets at most
  // what is left (and the optimizer's own time_budget_s), returning its best
  // point so far; the O8 dodge solves are skipped when nothing is left. The
  // stages before the solves always run. 10 ms = the paper's budget.
  double replan_budget = 0.010;
  double horizon_m = 7.5;  // m, local goal distance along the guide path
  // m: side of the square around the UAV on which the signed distance field
  // is computed (clamped to the window; >= window_size: all of it). Queries
  // beyond it see its edge values; the guide path uses the inflated map
  // there (no guide_clearance). As Fast-Planner's local ESDF range: the
  // optimizer and the safety check only look within about horizon_m + a few m.
  double distance_window = 24.0;
  double urgency_update_period = 0.0;    // s; 0: U_p map every replan
  double servo_rate = 3.14159265358979;  // rad/s, ω_max of the camera yaw servo
  ServoWatchParams servo_watch;          // (F2) a servo that does not follow: fly in seen space
  double camera_height = 0.0;            // m above the UAV position (depth camera mount)
  double yaw_lookahead = 1.0;            // s, for CameraPolicy::trajectory_ahead (and Y7)
  SensorModel sensor;                    // range, FoV, height band: once (derived() copies them)
  // m, in [0, 100]: the UAV's radius, once. → optimizer.uav_radius (added to a
  // dynamic obstacle's radius, O2), occupancy.inflation_radius (M3).
  double uav_radius = 0.25;
  // CameraPolicy::sector_urgency (docs/model.md Y6, Y7): keep the previous
  // target while its window holds at least (1 − yaw_hysteresis) of the best
  // window's urgency, so that near-ties do not swing the servo back and
  // forth; with less than yaw_min_urgency in the best window (nothing to
  // observe in range) look along the trajectory as trajectory_ahead does.
  double yaw_hysteresis = 0.2;
  // (Y8) weight of the recognized obstacles' U_r against the potential
  // urgency in the camera's sector score, B_k = Σ U_p·res² + w_r·Σ U_r. The
  // paper adds them with weight 1; here U_r of a tracked pedestrian (1–250)
  // outweighs a whole unseen doorway's U_p (0.01–1) so much that the camera
  // became a tracker, staring at pedestrians it had passed (docs/results.md
  // has the sweep that chose 0.001, on seeds held out from the defaults).
  double recognized_weight = 0.001;
  // (Y9) Which tracks outweigh unseen space in the sector score: off (the
  // default) weighs all of them by recognized_weight. The held-out sweep
  // (docs/results/keep.md) chose mode near with the defaults below.
  CameraKeepParams keep;
  double yaw_min_urgency = 1e-3;
  double safety_fraction = 2.0 / 3.0;  // share of the duration checked densely (O5)
  double safety_margin = 0.1;          // m: required distance to the inflated map in the check
  double min_safe_horizon = 1.0;       // s: (O10) a candidate safe this long beats standing still
  double dynamic_margin = 0.2;         // m: required gap between the UAV disk and a predicted
                                       // obstacle's disk in the check (prediction error)
  double guide_clearance = 0.3;        // m: the guide path keeps this far from the inflated map
                                       // where it can (falls back to the inflated map itself)
  double goal_tolerance = 0.5;         // m: within this of the goal the planner holds position
  // (O8) When the candidate passes a predicted dynamic obstacle closer than
  // this (m, surface to UAV disk) and fails the safety check, two more solves
  // start from the initial trajectory bent to either side of the obstacle.
  double dodge_clearance = 0.0;
  // Thresholds of the stages (docs/planner.md lists where each is used).
  // m: the replan starts from the previous trajectory's state at `now` when
  // the UAV is closer than this to it (else from the measured state).
  double start_snap_distance = 0.5;
  // m: keeping the previous trajectory counts as progress (kept_previous
  // before O10's partial candidate) when its end is farther than this.
  double previous_progress_min = 0.3;
  // (O9) s: the warm seed needs this much of the previous trajectory left;
  // it samples the previous trajectory every warm_sample_dt (s) and is used
  // only when longer than warm_min_length (m).
  double warm_min_remaining = 0.2;
  double warm_sample_dt = 0.1;
  double warm_min_length = 0.5;
  // (O5) time reallocation while the control polygon exceeds the limits by
  // more than feasibility_tolerance (ratio, >= 1), at most
  // max_reallocation_rounds times per solve.
  double feasibility_tolerance = 1.05;
  int max_reallocation_rounds = 2;
  // (O5) L-BFGS iterations of a time-reallocation round, which starts from
  // the solve's own result (0: optimizer.max_iterations, as the first run).
  // The planner's slowest replans are these rounds (docs/performance.md,
  // "Tail latency"). In [0, 100000].
  int reallocation_max_iterations = 0;
  // (O5) Rebound: a solve whose result fails the check on the static map
  // (closer to the inflated map than the check's margin, whatever its
  // dynamic clearance) is optimized again from that
  // result with λ_c multiplied by rebound_weight_factor (>= 1), at most
  // max_rebound_rounds times (the factor compounds); a round's result is
  // kept only when it is safer (passes, or fails later). The spline between
  // control points cuts a tight corner that J_c, read at the control points,
  // does not see; without the rebound such a corner is a deadlock (every
  // candidate fails there, the UAV holds). 0 rounds: off.
  double rebound_weight_factor = 10.0;
  int max_rebound_rounds = 1;
  // (O5) s: sampling step of the dense safety check; m: the check's margin
  // never asks for more than the start's distance less safety_start_slack.
  double safety_dt = 0.05;
  double safety_start_slack = 0.02;
  // (O5) at most this many samples per check: a longer check spreads them
  // (step (t_end − t_from)/safety_max_samples instead of safety_dt).
  int safety_max_samples = 4096;
  // The input the window can follow (step() throws spot::InvalidArgument
  // beyond): m, the largest |x|, |y|, |z| of the position and the goal;
  // ratio, the largest |velocity| as a multiple of optimizer.v_max.
  double max_abs_position = 1e6;
  double max_speed_ratio = 10.0;
  // (F1) A step of the position estimate: detected, corrected (PoseJumpParams).
  PoseJumpParams pose_jump;
  // (O8) m: the dodge seeds' bump spans at least this (along the path).
  double dodge_min_width = 1.0;
  // (O11) Escape manoeuvres: when decide() leaves braking or the evasive
  // candidate and that would hit a predicted obstacle, 2·escape_directions
  // manoeuvres (toward v_max and v_max/2 in escape_directions directions for
  // escape_time s, then braking, at a_max; brake_control_points long) are
  // checked, and the one clear of the map that keeps the most distance from
  // the obstacles (counted up to escape_enough m, then progress toward the
  // goal) is flown when it keeps more than that alternative. 0: off. The
  // defaults were chosen on held-out worlds and seeds (docs/results/escape.md).
  int escape_directions = 12;
  double escape_time = 1.0;
  double escape_enough = 0.6;
  // m: the fan is checked only when that alternative's dynamic clearance is
  // below this (<= 0; 0: any shortfall of dynamic_margin; the default
  // −0.2 = −dynamic_margin: only when the predicted disks touch. At 0 an
  // oncoming pedestrian in a corridor pushed the UAV back down it, where it
  // stalled: 20 timeouts in 40 trials of the corner scene on held-out seeds).
  double escape_trigger = -0.2;
  // Control points of the braking trajectory and of the hover (at_goal) one.
  int brake_control_points = 12;
  int hold_control_points = 8;
  // cells: the window re-centres when the UAV is this far from its centre
  // (10 cells = 1 m at the default 0.1 m resolution).
  int window_recentre_cells = 10;
  // m: the camera's look-ahead direction needs a point at least this far.
  double yaw_ahead_min_distance = 0.1;
  // Threads on a shared computer (docs/planner.md "Threads under load"): before
  // each step the planner samples how many other tasks are runnable
  // (/proc/loadavg less its own threads; Linux) and, when in at least
  // load_trigger of the last load_window samples they left fewer CPUs free
  // than its helper threads need, runs the step on the CPUs that are free
  // (down to one thread) instead of waiting in every parallel region for a
  // thread the OS is not running. Results are the same for any thread
  // count; PlannerOutput::threads says what a step used. false: always
  // omp_get_max_threads().
  bool adapt_threads_to_load = true;
  int load_window = 4;   // samples (steps), 1..64
  int load_trigger = 2;  // 1..load_window
  CameraPolicy camera_policy = CameraPolicy::sector_urgency;
  BeliefParams belief;
  FovParams fov;
  // (M0) a median over each depth frame the noise test calls noisy, before
  // the frame reaches the occupancy map and the visibility returns
  // (spot/depth_filter.hpp). A frame without noise goes through untouched.
  DepthFilterParams depth_filter;
  OccupancyParams occupancy;
  UrgencyParams urgency;
  RecognizedUrgencyParams recognized_urgency;
  SectorYawParams sector;
  DiskParams disk;
  // (R4) the visible region of J_v when optimizer.observation_region =
  // visible (range: a copy of sensor.range_max).
  VisibleRegionParams visible;
  OptimizerParams optimizer;
  GuidePathParams guide;
  TrackerParams tracker;
  // The nested structs above hold copies of `sensor` and `uav_radius` (the
  // kernels take them): leave those copies at their struct's defaults.
  // Throws spot::InvalidArgument naming the field: every field and nested
  // struct of derived(), and a copy that is neither at its struct's default
  // nor equal to its owner, naming both (a copy set to exactly its struct's
  // default cannot be told from one left alone: derived() replaces it).
  void validate() const;
  // A copy with every copy of `sensor` and `uav_radius` in the nested structs
  // set from them (sector.range: 0 stays 0, i.e. sector.fov.range_max). The
  // Planner runs on derived(); derived().derived() == derived().
  PlannerParams derived() const;
  int window_cells() const;
};

// One depth frame (or per-azimuth returns) with its detections.
struct SensorFrame {
  double time = 0.0;    // s
  CameraPose3D camera;  // pose of the depth camera (world yaw)
  // Either a depth image ...
  const float* depth = nullptr;  // z-depth, m; 0/NaN/inf = no return
  int depth_stride = 0;          // floats per row
  DepthIntrinsics intrinsics;
  const std::uint8_t* dynamic_mask = nullptr;  // nullable: pixels on dynamic obstacles
  // ... or per-azimuth returns over the FoV (used when depth is null).
  std::span<const float> returns;
  std::span<const Detection> detections;  // dynamic obstacles seen in this frame
};

struct PlannerInput {
  double time = 0.0;  // s
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  double camera_yaw = 0.0;  // rad, current world yaw of the camera servo
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  std::span<const SensorFrame> frames;  // frames since the last step, in time order
};

// Wall time of each stage of the last step, seconds (0 when skipped).
// depth_filter: the noise test of each depth frame and the median of a noisy
// one (M0). distance: occupied mask, clearing M_p on it,
// inflation, signed distance field; guide: the A* guide path and, on the second thread at the same
// time, the occlusion scene's BVH; optimize: every solve of the replan (the independent ones two at
// a time). visibility and occupancy run at the same time, one thread each, so with two threads
// their sum exceeds the wall time they take.
struct StageTimes {
  double shift = 0, predict = 0, depth_filter = 0, visibility = 0, occupancy = 0, tracks = 0,
         raster = 0, distance = 0, guide = 0, urgency = 0, optimize = 0, recognized = 0, yaw = 0,
         total = 0;
};

// StageTimes' fields by name, in the struct's order (the order the stages
// run in, `total` last): the one list that reports, bindings and benchmarks
// iterate, e.g. `for (const auto& [name, field] : kStageFields) j[name] = t.*field;`.
struct StageField {
  const char* name;
  double StageTimes::*field;
};
inline constexpr std::array<StageField, 14> kStageFields = {{
    {"shift", &StageTimes::shift},
    {"predict", &StageTimes::predict},
    {"depth_filter", &StageTimes::depth_filter},
    {"visibility", &StageTimes::visibility},
    {"occupancy", &StageTimes::occupancy},
    {"tracks", &StageTimes::tracks},
    {"raster", &StageTimes::raster},
    {"distance", &StageTimes::distance},
    {"guide", &StageTimes::guide},
    {"urgency", &StageTimes::urgency},
    {"optimize", &StageTimes::optimize},
    {"recognized", &StageTimes::recognized},
    {"yaw", &StageTimes::yaw},
    {"total", &StageTimes::total},
}};
static_assert(sizeof(StageTimes) == kStageFields.size() * sizeof(double),
              "a StageTimes field is missing from kStageFields");

// Work counters of the last step (docs/performance.md "Tail latency"): what
// a step's cost is made of, 0 when the stage did not run. Unlike StageTimes
// they are a function of the inputs alone, except that a solve stopped by
// the wall-time budget (time_limited) did less work than it would have on a
// faster machine; every other field is deterministic.
struct StepCounters {
  long window_shift_cells = 0;     // cells of one layer that came into the window (shift)
  int filtered_frames = 0;         // depth frames the depth filter (M0) replaced by its median
  int guide_searches = 0;          // A* searches run (0: the previous path was reused)
  long guide_expansions = 0;       // A* nodes expanded, over those searches
  bool urgency_refreshed = false;  // the U_p map and its disk sums were recomputed
  int urgency_nodes = 0;           // its quadrature nodes (PotentialUrgencyStats::nodes)
  long urgency_cells = 0;          // cells evaluated (M_p above the skip threshold, in reach)
  long urgency_evaluations = 0;    // integrand evaluations (cell_node_evaluations)
  int solves = 0;                  // optimizer solves (guide seed, warm seed, dodge sides)
  int optimizations = 0;           // L-BFGS runs: a solve's first, one per time reallocation
                                   // and one per rebound
  // Over the last kept L-BFGS run of each solve (the slot's report; earlier
  // reallocation rounds and undone rebounds are not kept): iterations and
  // cost evaluations.
  long iterations = 0;
  long evaluations = 0;
  int iteration_limited = 0;  // solves whose last run stopped at max_iterations
  int time_limited = 0;       // solves whose last run stopped at the wall-time budget
  int rebounds = 0;           // (O5) rebound rounds run, over the solves (kept or not)
  // Lattice nodes the solves computed: the (R3) DiskLattice the slots share
  // and both slots' (R5) VisibleLattice.
  long lattice_nodes = 0;
};

enum class PlanStatus {
  replanned,          // a new trajectory passed the safety check
  replanned_partial,  // a new trajectory safe for min_safe_horizon, taken instead of holding (O10)
  kept_previous,      // the new one failed; the previous one is still safe
  braking,            // neither is safe: a braking trajectory
  evasive,            // neither is safe, nor is braking in front of a moving obstacle: the
                      // candidate, which keeps more distance from it than braking would
  escaping,           // (O11) braking or evasive would hit a predicted obstacle: an escape
                      // manoeuvre that keeps more distance from it (escape_directions > 0)
  no_replan,          // not a replan step (frames only)
  at_goal,            // within goal_tolerance: hold position
};
const char* to_string(PlanStatus status);

struct PlannerOutput {
  PlanStatus status = PlanStatus::no_replan;
  const UniformBSpline* trajectory =
      nullptr;                      // valid until the next step; starts at trajectory_start
  double trajectory_start = 0.0;    // s: time of the spline's t = 0
  double camera_yaw_target = 0.0;   // rad: θ* (or the policy's target)
  double camera_yaw_command = 0.0;  // rad: one replan period of servo motion toward the target
  double sector_value = 0.0;        // U^{R_θ*}
  double ahead_yaw = 0.0;           // rad: toward the trajectory yaw_lookahead ahead (or the
                                    // guide path when the trajectory stands still there)
  GuidePathStatus guide_status = GuidePathStatus::ok;
  OptimizerReport optimizer;
  int feasibility_rounds = 0;  // time reallocations this replan
  int dodge_attempts = 0;      // side solves around a dynamic obstacle (O8)
  bool warm_started = false;   // the result came from the previous trajectory (O9)
  // The safety check of the new trajectory (O5): smallest distance to the
  // inflated map less safety_margin and to a predicted dynamic obstacle's
  // disk less dynamic_margin (m; < 0: failed),
  // and the local time of the first failure (−1: passed).
  double candidate_static_clearance = 0.0;
  double candidate_dynamic_clearance = 0.0;
  double candidate_failure_time = -1.0;
  StageTimes times;
  StepCounters counters;  // the work this step did (docs/performance.md "Tail latency")
  int threads = 1;        // OpenMP threads this step ran with (adapt_threads_to_load)
  std::span<const RecognizedObstacle> obstacles;  // tracks at the step time
  std::span<const double> obstacle_urgency;       // U_r per track, same order
  // (F1) m: the correction c of the pose estimate (the sum of the detected
  // jumps; 0 without one): the caller's frame is the planner's + c. The
  // trajectory and obstacles above are in the caller's frame; the layers
  // (potential_belief(), occupancy(), guide_path(), ...) in the planner's.
  Eigen::Vector2d frame_offset = Eigen::Vector2d::Zero();
  // (F2) The servo watch declares the camera servo degraded (ServoWatchParams).
  bool servo_degraded = false;
};

class Planner {
 public:
  // Validates `params` (spot::InvalidArgument naming the field), derives the
  // nested structs' sensor fields (PlannerParams::derived()) and allocates
  // every buffer. `start` centres the first window.
  Planner(const PlannerParams& params, const Eigen::Vector3d& start);
  ~Planner();
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;

  // Integrates the frames, then replans if replan_period has passed since
  // the last replan (or there is no trajectory yet). Throws
  // spot::InvalidArgument for non-finite state, a state beyond
  // max_abs_position or max_speed_ratio, time going backwards or bad frames
  // (checked before any frame is integrated).
  const PlannerOutput& step(const PlannerInput& input);

  // Forces the next step to replan.
  void request_replan();

  // The parameters the planner runs on: params.derived().
  const PlannerParams& params() const;
  // The layers, for pictures and diagnostics.
  ConstGridView potential_belief() const;
  ConstGridView recognized_belief() const;
  ConstGridView potential_urgency() const;
  ConstGridView inflated_occupancy() const;
  const OccupancyMap& occupancy() const;
  const DistanceField& distance_field()
      const;  // over distance_window around the UAV (its geometry says where)
  std::span<const PathPoint> guide_path() const;
  const SectorYawResult& sector() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace SPOT_API

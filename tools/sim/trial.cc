// One closed-loop trial (tools/sim/trial.hpp).
#include "tools/sim/trial.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <numbers>
#include <omp.h>

#include "spot/angle.hpp"
#include "spot/error.hpp"
#include "tools/common/box_world.hpp"
#include "tools/sim/aasa.hpp"
#include "tools/sim/opportunity.hpp"
#include "tools/sim/world.hpp"

namespace spot::sim {
namespace {

// The 360° rig (omni's sensor and the opportunity bound): four pinhole
// cameras at yaw offsets 0, 90°, 180°, 270° from the servo, 90° wide each, so
// their pixel rays tile the horizon without overlap. Their focal length is
// the camera's (width = 2·fx), so a pedestrian covers as many pixels as it
// would in the camera and the same min_hits rule applies to the rig's sum.
constexpr int kRigCameras = 4;
constexpr double kRigHfovDeg = 90.0;

struct Rig {
  DepthIntrinsics intrinsics;
  std::array<DepthRender, kRigCameras> renders;
  std::vector<int> hits;  // per obstacle, over the four renders
  std::vector<Eigen::Vector3d> hit_sum;

  Rig(const DepthIntrinsics& camera, int height) {
    const int width = static_cast<int>(std::lround(2.0 * camera.fx));
    intrinsics = tools::intrinsics_for_hfov(kRigHfovDeg, width, height);
  }
  CameraPose3D pose(const CameraPose3D& camera, int c) const {
    CameraPose3D p = camera;
    p.yaw = wrap_angle(camera.yaw + c * 0.5 * std::numbers::pi);
    return p;
  }
  void render(const SimWorld& world, const CameraPose3D& camera, double range_min,
              double range_max) {
    for (int c = 0; c < kRigCameras; ++c)
      world.render(pose(camera, c), intrinsics, range_min, range_max, renders[c]);
    const std::size_t n = renders[0].dynamic_hits.size();
    hits.assign(n, 0);
    hit_sum.assign(n, Eigen::Vector3d::Zero());
    for (const DepthRender& r : renders)
      for (std::size_t o = 0; o < n; ++o) {
        hits[o] += r.dynamic_hits[o];
        hit_sum[o] += r.hit_sum[o];
      }
  }
};

// Seed of a trial's noise stream from (seed, scenario name).
std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  return splitmix64_mix(a ^ (b + 0x9e3779b97f4a7c15ULL + (a << 6) + (a >> 2)));
}

std::uint64_t hash_name(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  return h;
}

}  // namespace

const std::vector<std::string>& method_names() {
  static const std::vector<std::string> names = {"spot", "spot_star", "ego", "aasa", "omni"};
  return names;
}

const char* to_string(Method m) {
  switch (m) {
    case Method::spot:
      return "spot";
    case Method::spot_star:
      return "spot_star";
    case Method::ego:
      return "ego";
    case Method::aasa:
      return "aasa";
    case Method::omni:
      return "omni";
  }
  return "?";
}

Method parse_method(const std::string& name, const std::string& key) {
  if (name == "spot") return Method::spot;
  if (name == "spot_star" || name == "spot*") return Method::spot_star;
  if (name == "ego") return Method::ego;
  if (name == "aasa") return Method::aasa;
  if (name == "omni") return Method::omni;
  throw InvalidArgument(key + ": unknown method '" + name +
                        "' (expected spot, spot_star, ego, aasa or omni)");
}

void SimConfig::validate() const {
  const auto positive = [](const char* field, double v) {
    if (!(std::isfinite(v) && v > 0.0))
      throw InvalidArgument(std::string("SimConfig.") + field + ": must be finite and > 0");
  };
  positive("d_f", d_f);
  positive("frame_rate", frame_rate);
  positive("uav_radius", uav_radius);
  positive("tracking_kp", tracking_kp);
  positive("tracking_kd", tracking_kd);
  positive("accel_limit", accel_limit);
  positive("speed_limit", speed_limit);
  positive("servo_rate", servo_rate);
  positive("window_size", window_size);
  if (!(std::isfinite(camera_range) && camera_range > 0.5 && camera_range <= 50.0))
    throw InvalidArgument("--range (SimConfig.camera_range): must be in (0.5, 50] m");
  positive("optimizer_time_budget_s", optimizer_time_budget_s);
  if (!(std::isfinite(detection_noise) && detection_noise >= 0.0))
    throw InvalidArgument("SimConfig.detection_noise: must be finite and >= 0");
  if (!std::isnan(recognized_weight) &&
      !(std::isfinite(recognized_weight) && recognized_weight >= 0.0))
    throw InvalidArgument(
        "--recognized-weight (SimConfig.recognized_weight): must be finite and >= 0");
  if (!std::isnan(jv_weight) && !(std::isfinite(jv_weight) && jv_weight >= 0.0 && jv_weight <= 1e6))
    throw InvalidArgument("--jv-weight (SimConfig.jv_weight): must be finite in [0, 1e6]");
  if (!std::isnan(velocity_shrinkage) && !(std::isfinite(velocity_shrinkage) &&
                                           velocity_shrinkage >= 0.0 && velocity_shrinkage <= 1e3))
    throw InvalidArgument(
        "--velocity-shrinkage (SimConfig.velocity_shrinkage): must be finite in [0, 1000]");
  if (!std::isnan(obstacle_growth) &&
      !(std::isfinite(obstacle_growth) && obstacle_growth >= 0.0 && obstacle_growth <= 10.0))
    throw InvalidArgument("--obstacle-growth (SimConfig.obstacle_growth): must be in [0, 10] m/s");
  if (reallocation_iterations < -1 || reallocation_iterations > 100000)
    throw InvalidArgument(
        "--reallocation-iterations (SimConfig.reallocation_iterations): must be in [0, 100000]");
  if (escape_directions < -1 || escape_directions > 64)
    throw InvalidArgument("--escape (SimConfig.escape_directions): must be in [0, 64]");
  if (!std::isnan(escape_time) && !(escape_time >= 0.0 && escape_time <= 10.0))
    throw InvalidArgument("--escape-time (SimConfig.escape_time): must be in [0, 10] s");
  if (!std::isnan(escape_enough) && !(escape_enough >= 0.0 && escape_enough <= 100.0))
    throw InvalidArgument("--escape-enough (SimConfig.escape_enough): must be in [0, 100] m");
  if (!std::isnan(escape_trigger) && !(escape_trigger >= -100.0 && escape_trigger <= 0.0))
    throw InvalidArgument("--escape-trigger (SimConfig.escape_trigger): must be in [-100, 0] m");
  if (jv_region != ObservationRegion::disk && jv_region != ObservationRegion::visible)
    throw InvalidArgument("--jv-region (SimConfig.jv_region): must be disk or visible");
  try {
    camera_keep.validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string("--camera-keep/--keep-* (SimConfig.camera_keep): ") +
                          e.what());
  }
  if (substeps < 1 || substeps > 100)
    throw InvalidArgument("SimConfig.substeps: must be in [1, 100]");
  if (min_hits < 1) throw InvalidArgument("SimConfig.min_hits: must be >= 1");
  if (image_width < 8 || image_height < 8 || image_width > 4096 || image_height > 4096)
    throw InvalidArgument("SimConfig.image_width/image_height: must be in [8, 4096]");
  if (planner_threads < 1 || planner_threads > 256)
    throw InvalidArgument("SimConfig.planner_threads: must be in [1, 256]");
  faults.validate();
}

PlannerParams method_params(Method method, const SimConfig& config) {
  PlannerParams p;  // the paper's defaults (SPOT)
  p.servo_rate = config.servo_rate;
  p.window_size = config.window_size;
  p.uav_radius = config.uav_radius;  // the planner derives optimizer's and occupancy's copies
  p.optimizer.time_budget_s = config.optimizer_time_budget_s;
  p.replan_budget = 1e3 * config.optimizer_time_budget_s;  // lifted as well: never binding
  p.adapt_threads_to_load = config.adapt_planner_threads;
  if (!std::isnan(config.recognized_weight)) p.recognized_weight = config.recognized_weight;
  p.sensor.range_max = config.camera_range;  // --range: once (PlannerParams::derived())
  p.keep = config.camera_keep;
  if (!std::isnan(config.velocity_shrinkage))
    p.tracker.velocity_shrinkage_sigmas = config.velocity_shrinkage;
  if (!std::isnan(config.obstacle_growth)) p.optimizer.obstacle_growth = config.obstacle_growth;
  if (config.reallocation_iterations >= 0)
    p.reallocation_max_iterations = config.reallocation_iterations;
  if (config.escape_directions >= 0) p.escape_directions = config.escape_directions;
  if (!std::isnan(config.escape_time)) p.escape_time = config.escape_time;
  if (!std::isnan(config.escape_enough)) p.escape_enough = config.escape_enough;
  if (!std::isnan(config.escape_trigger)) p.escape_trigger = config.escape_trigger;
  switch (method) {
    case Method::spot:
      p.optimizer.observation_region = config.jv_region;
      if (!std::isnan(config.jv_weight)) p.optimizer.lambda_v = config.jv_weight;
      p.optimizer.urgency_lateral = config.jv_lateral;
      break;
    case Method::spot_star:
      p.optimizer.lambda_v = 0.0;
      break;
    case Method::ego:
      p.optimizer.lambda_v = 0.0;
      p.camera_policy = CameraPolicy::trajectory_ahead;
      break;
    case Method::aasa:
      p.optimizer.lambda_v = 0.0;
      p.camera_policy = CameraPolicy::external;
      break;
    case Method::omni:  // SPOT* with four 90° frames per step: each clears its own quarter
      p.optimizer.lambda_v = 0.0;
      p.sensor.hfov_deg = kRigHfovDeg;  // the frames' and the sector policy's FoV
      break;
  }
  return p;
}

TrialLog run_trial(const Scenario& scenario, Method method, std::uint64_t seed,
                   const SimConfig& config, const std::function<void(const ReplanView&)>& on_replan,
                   const std::function<void(double, const PlannerOutput&)>& on_step) {
  config.validate();
  omp_set_num_threads(config.planner_threads);  // this thread's ICV only
  const PlannerParams params = method_params(method, config);
  SimWorld world(scenario);
  std::vector<DynamicMotion> motions = make_motions(scenario, seed);
  Rng rng(mix(seed, hash_name(scenario.name)));
  // The faults' own streams (nothing is drawn without a fault).
  FaultInjector faults(config.faults, mix(mix(seed, hash_name(scenario.name)), 0xfa0175ULL),
                       1.0 / config.frame_rate);
  const bool faulty = faults.active();
  AasaPolicy aasa;

  TrialLog log;
  log.scenario = scenario.name;
  log.method = to_string(method);
  log.seed = seed;
  log.faults = config.faults.enabled;
  log.uav_radius = config.uav_radius;
  log.goal = scenario.goal;
  log.obstacles.resize(scenario.dynamics.size());
  for (std::size_t i = 0; i < scenario.dynamics.size(); ++i)
    log.obstacles[i].radius = scenario.dynamics[i].radius;

  Planner planner(params, scenario.start);
  // The camera of every method (omni's planner has 90° frames; its rig keeps
  // the camera's focal length, so its pixels are as dense as the camera's).
  const DepthIntrinsics intrinsics =
      tools::intrinsics_for_hfov(method_params(Method::spot_star, config).sensor.hfov_deg,
                                 config.image_width, config.image_height);
  DepthRender render;
  std::vector<Detection> detections;
  std::vector<Eigen::Vector2d> positions(motions.size());
  Eigen::Vector3d p = scenario.start, v = Eigen::Vector3d::Zero(), a = Eigen::Vector3d::Zero();
  double camera_yaw = std::atan2(scenario.goal.y() - p.y(), scenario.goal.x() - p.x());
  double yaw_target = camera_yaw;
  if (faulty) faults.command(-1e9, yaw_target);
  double last_good_replan = 0.0;  // the robustness counters' replan gap
  bool failed = false;            // since the planner's last failure: brake until a good replan
  const double frame_dt = 1.0 / config.frame_rate;
  const double h = frame_dt / config.substeps;
  const UniformBSpline* trajectory = nullptr;
  double trajectory_start = 0.0;
  const bool omni = method == Method::omni;
  Rig rig(intrinsics, config.image_height);
  OpportunityProbe probe;
  std::array<std::vector<Detection>, kRigCameras> rig_detections;
  std::array<SensorFrame, kRigCameras> sensor_frames;  // omni: one per rig camera; else frames[0]
  const auto move_obstacles = [&](double t) {
    for (std::size_t i = 0; i < motions.size(); ++i) positions[i] = motions[i].update(t, p);
    world.set_dynamic_positions(positions);
  };
  move_obstacles(0.0);

  const int frames = static_cast<int>(std::ceil(scenario.time_limit * config.frame_rate));
  log.outcome = TrialOutcome::timeout;
  log.end_time = scenario.time_limit;
  bool done = false;
  for (int k = 0; k <= frames && !done; ++k) {
    const double t = k * frame_dt;
    if (k > 0) {
      // Integrate the UAV, the servo and the pedestrians over one frame.
      for (int s = 1; s <= config.substeps && !done; ++s) {
        const double ts = (k - 1) * frame_dt + s * h;
        Eigen::Vector3d pr = p, vr = Eigen::Vector3d::Zero(), ar = Eigen::Vector3d::Zero();
        if (trajectory != nullptr) {
          const double tl = std::clamp(ts - trajectory_start, 0.0, trajectory->duration());
          pr = trajectory->position(tl);
          vr = trajectory->velocity(tl);
          ar = trajectory->acceleration(tl);
        }
        // The controller tracks with the pose estimate (faults: noisy, jumped).
        const Eigen::Vector3d pe = faulty ? Eigen::Vector3d(p + faults.position_error()) : p;
        Eigen::Vector3d acc = ar + config.tracking_kp * (pr - pe) + config.tracking_kd * (vr - v);
        if (acc.norm() > config.accel_limit) acc *= config.accel_limit / acc.norm();
        const Eigen::Vector3d p0 = p;
        v += h * acc;  // semi-implicit Euler
        if (v.norm() > config.speed_limit) v *= config.speed_limit / v.norm();
        p += h * v;
        a = acc;
        if (!faulty) {
          const double err = wrap_angle(yaw_target - camera_yaw);
          camera_yaw = wrap_angle(camera_yaw +
                                  std::clamp(err, -config.servo_rate * h, config.servo_rate * h));
        } else if (!faults.servo_stuck(ts)) {  // a lagging, slow or stuck servo
          const double err = wrap_angle(faults.servo_target(ts, yaw_target) - camera_yaw);
          const double step = faults.servo_rate(config.servo_rate) * h;
          camera_yaw = wrap_angle(camera_yaw + std::clamp(err, -step, step));
        }
        move_obstacles(ts);
        const Eigen::Vector2d q0 = p0.head<2>(), q1 = p.head<2>();
        if (world.swept_clearance(q0, q1, config.uav_radius) < 0.0) {
          log.outcome = TrialOutcome::collision;
          log.end_time = ts;
          log.collision_with = "static";
          for (std::size_t i = 0; i < motions.size(); ++i) {
            // The swept minimum may lie inside the segment: name the
            // obstacle that (nearly) touches at either end.
            if (std::min(world.dynamic_clearance(i, q0, config.uav_radius),
                         world.dynamic_clearance(i, q1, config.uav_radius)) < 1e-3) {
              log.collision_with = "dynamic " + std::to_string(i);
            }
          }
          done = true;
        }
      }
    }
    // Faults of this frame: lost, and the pose estimate's error.
    const bool dropped = faulty && faults.drop_frame(t);
    if (faulty) faults.draw_pose_error(t);
    // Render and detect: the camera, or for omni the rig.
    const CameraPose3D camera{p.x(), p.y(), p.z() + params.camera_height, camera_yaw};
    const double range_min = params.sensor.range_min, range_max = params.sensor.range_max;
    if (omni) {
      rig.render(world, camera, range_min, range_max);
    } else {
      world.render(camera, intrinsics, range_min, range_max, render);
    }
    const std::vector<int>& hits = omni ? rig.hits : render.dynamic_hits;
    const std::vector<Eigen::Vector3d>& hit_sum = omni ? rig.hit_sum : render.hit_sum;
    // The opportunity bound, at the camera's frame rate: a probe only for a
    // pedestrian the camera missed (what it saw was detectable), which
    // returns at once when no ray can reach it, so its cost follows the
    // encounters. Omni's rig is a 360° camera: its detections are the bound.
    if (config.opportunity_bound && !omni) {
      for (std::size_t o = 0; o < motions.size(); ++o) {
        bool detectable = hits[o] >= config.min_hits;
        if (!detectable) {
          detectable =
              probe.hits(world, camera, intrinsics, o, positions[o], scenario.dynamics[o].radius,
                         range_min, range_max) >= config.min_hits;
        }
        log.obstacles[o].detectable.push_back(detectable ? 1 : 0);
      }
    } else if (config.opportunity_bound) {
      for (std::size_t o = 0; o < motions.size(); ++o)
        log.obstacles[o].detectable.push_back(hits[o] >= config.min_hits);
    }
    for (SensorFrame& f : sensor_frames) f.time = t;
    detections.clear();
    for (std::vector<Detection>& d : rig_detections) d.clear();
    for (std::size_t o = 0; o < motions.size(); ++o) {
      // (Faults: a detection counts only when it reaches the planner.)
      const bool seen =
          hits[o] >= config.min_hits && !(faulty && (dropped || faults.miss_detection()));
      log.obstacles[o].position.push_back(positions[o]);
      log.obstacles[o].detected.push_back(seen ? 1 : 0);
      if (!seen) continue;
      Detection d;
      const Eigen::Vector3d c = hit_sum[o] / hits[o];
      d.x = c.x() + config.detection_noise * rng.normal();
      d.y = c.y() + config.detection_noise * rng.normal();
      if (faulty) {
        // The detector maps the centroid with the estimated pose: its
        // error (noise, jump) moves the detection too.
        const Eigen::Vector2d e = faults.detection_offset() + faults.position_error().head<2>();
        d.x += e.x();
        d.y += e.y();
      }
      const double var = std::max(config.detection_noise * config.detection_noise, 1e-6);
      d.cov_xx = d.cov_yy = var;
      d.radius = scenario.dynamics[o].radius;
      if (omni) {
        // The rig frame with the most hits reports it (once per step).
        int best = 0;
        for (int r = 1; r < kRigCameras; ++r)
          if (rig.renders[r].dynamic_hits[o] > rig.renders[best].dynamic_hits[o]) best = r;
        rig_detections[best].push_back(d);
      } else {
        detections.push_back(d);
      }
    }
    if (faulty && !dropped) {
      const double var = std::max(config.detection_noise * config.detection_noise, 1e-6);
      faults.add_false_positives(camera, params.sensor.hfov_deg, range_min, range_max, var,
                                 omni ? rig_detections[0] : detections);
    }
    log.time.push_back(t);
    log.position.push_back(p);
    log.velocity.push_back(v);
    log.camera_yaw.push_back(camera_yaw);
    if (done) break;
    if ((p.head<2>() - scenario.goal.head<2>()).norm() < params.goal_tolerance) {
      log.outcome = TrialOutcome::success;
      log.end_time = t;
      break;
    }
    if (omni) {
      for (int r = 0; r < kRigCameras; ++r) {
        SensorFrame& f = sensor_frames[r];
        f.camera = rig.pose(camera, r);
        f.depth = rig.renders[r].depth.data();
        f.depth_stride = rig.intrinsics.width;
        f.intrinsics = rig.intrinsics;
        f.dynamic_mask = rig.renders[r].dynamic_mask.data();
        f.detections = rig_detections[r];
      }
    } else {
      SensorFrame& f = sensor_frames[0];
      f.camera = camera;
      f.depth = render.depth.data();
      f.depth_stride = config.image_width;
      f.intrinsics = intrinsics;
      f.dynamic_mask = render.dynamic_mask.data();
      f.detections = detections;
    }
    PlannerInput in;
    in.time = t;
    in.position = p;
    in.velocity = v;
    in.acceleration = a;
    in.camera_yaw = camera_yaw;
    in.goal = scenario.goal;
    in.frames = std::span(sensor_frames.data(), omni ? kRigCameras : 1);
    if (faulty) {
      // The planner sees the estimated pose, and the frames that arrive now.
      const int n = omni ? kRigCameras : 1;
      for (int r = 0; r < n; ++r) {
        sensor_frames[r].camera.x += faults.position_error().x();
        sensor_frames[r].camera.y += faults.position_error().y();
        sensor_frames[r].camera.yaw = wrap_angle(sensor_frames[r].camera.yaw + faults.yaw_error());
      }
      if (dropped) {
        log.robustness.frames_dropped += n;
      } else {
        faults.push_frames(t, std::span(sensor_frames.data(), n),
                           omni ? rig.intrinsics.width : config.image_width, config.image_height);
      }
      in.position = p + faults.position_error();
      in.camera_yaw = wrap_angle(camera_yaw + faults.yaw_error());
    }
    if (method == Method::aasa) aasa.observe(frame_dt, v.head<2>().norm(), camera_yaw);
    if (faulty) {
      // The jittered replan clock: a late replan withholds the step (its
      // frames wait), an early one is forced.
      if (faults.withhold_step(t, params.replan_period)) continue;
      if (faults.force_replan(t, params.replan_period)) planner.request_replan();
      in.frames = faults.due_frames(t);
      log.robustness.frames_delivered += static_cast<int>(in.frames.size());
    }
    // A planner that throws is counted (the UAV brakes), not fatal.
    const PlannerOutput* step_out = nullptr;
    try {
      step_out = &planner.step(in);
    } catch (const std::exception& e) {
      if (log.robustness.planner_exceptions++ == 0) log.robustness.first_exception = e.what();
      trajectory = nullptr;
      failed = true;
      if (faulty) faults.release();
      continue;
    }
    if (faulty) faults.release();
    const PlannerOutput& out = *step_out;
    if (on_step) on_step(t, out);
    bool finite = true;
    if (out.status != PlanStatus::no_replan) {
      finite = std::isfinite(out.camera_yaw_target) && out.trajectory != nullptr &&
               std::isfinite(out.trajectory_start);
      if (finite)
        for (const Eigen::Vector3d& c : out.trajectory->control_points())
          finite = finite && c.allFinite();
      if (!finite) {
        ++log.robustness.nonfinite_outputs;
        trajectory = nullptr;
        failed = true;
        continue;
      }
      log.robustness.max_replan_gap = std::max(log.robustness.max_replan_gap, t - last_good_replan);
      last_good_replan = t;
      if (faulty) faults.replanned(t, params.replan_period);
      failed = false;
    }
    if (failed) continue;  // no good replan since the failure: keep braking
    trajectory = out.trajectory;
    trajectory_start = out.trajectory_start;
    if (out.status != PlanStatus::no_replan) {
      log.planner_time.push_back(out.times.total);
      if (method == Method::aasa) {
        const Eigen::Vector2d planned(std::cos(out.ahead_yaw), std::sin(out.ahead_yaw));
        yaw_target = aasa.decide(p.head<2>(), v.head<2>(), planned, camera_yaw, out.obstacles);
      } else {
        yaw_target = out.camera_yaw_target;
      }
      if (faulty) faults.command(t, yaw_target);
      if (on_replan) {
        ReplanView view;
        view.time = t;
        view.planner = &planner;
        view.output = &out;
        view.position = p;
        view.velocity = v;
        view.camera_yaw = camera_yaw;
        view.obstacles = positions;
        view.log = &log;
        on_replan(view);
      }
    }
  }
  log.robustness.max_replan_gap =
      std::max(log.robustness.max_replan_gap, log.end_time - last_good_replan);
  return log;
}

}  // namespace spot::sim

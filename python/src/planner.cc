// Bindings of spot::Planner (spot/planner.hpp): its parameters (every nested
// struct), step() with depth images as numpy arrays and detections as arrays
// or records, its output as a dict and its layers as arrays.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "python/src/common.hpp"
#include "spot/distance_field.hpp"
#include "spot/planner.hpp"

namespace spot::py_bind {

namespace {

// A frame as Python holds it: the arrays stay referenced here (and, during a
// step, in a local list), so their buffers outlive the GIL-free step.
struct PyFrame {
  double time = 0.0;
  CameraPose3D camera;
  py::object depth = py::none();  // float32 (height, width) or None
  DepthIntrinsics intrinsics;
  py::object dynamic_mask = py::none();  // uint8/bool (height, width) or None
  py::object returns = py::none();       // float32 (bins,) or None
  py::object detections = py::none();    // list of Detection or (n, 2..6) array or None
};

std::vector<Detection> detections_arg(const py::handle& obj, const std::string& name) {
  if (obj.is_none()) return {};
  return records<Detection>(
      obj, name, 2, 6, "2..6: x, y, cov_xx, cov_xy, cov_yy, radius", [](const double* r, int k) {
        Detection d;
        double* f[6] = {&d.x, &d.y, &d.cov_xx, &d.cov_xy, &d.cov_yy, &d.radius};
        for (int c = 0; c < k; ++c) *f[c] = r[c];
        return d;
      });
}

struct PyPlanner {
  PyPlanner(const PlannerParams& p, const Eigen::Vector3d& start) : planner(p, start) {}
  Planner planner;
  std::mutex mutex;
};

py::array_t<double> obstacles_array(std::span<const RecognizedObstacle> obs) {
  py::array_t<double> a({static_cast<py::ssize_t>(obs.size()), py::ssize_t{9}});
  for (std::size_t k = 0; k < obs.size(); ++k) {
    const RecognizedObstacle& o = obs[k];
    const double v[9] = {o.x, o.y, o.vx, o.vy, o.cov_xx, o.cov_xy, o.cov_yy, o.age_s, o.radius};
    for (int c = 0; c < 9; ++c) a.mutable_at(k, c) = v[c];
  }
  return a;
}

py::dict costs(const CostTerms& c) {
  py::dict d;
  d["urgency"] = c.urgency;
  d["collision"] = c.collision;
  d["smoothness"] = c.smoothness;
  d["feasibility"] = c.feasibility;
  d["total"] = c.total;
  return d;
}

py::dict output_dict(const PlannerOutput& o) {
  py::dict d;
  d["status"] = to_string(o.status);
  d["trajectory"] = o.trajectory != nullptr && !o.trajectory->empty() ? py::cast(*o.trajectory)
                                                                      : py::object(py::none());
  d["trajectory_start"] = o.trajectory_start;
  d["camera_yaw_target"] = o.camera_yaw_target;
  d["camera_yaw_command"] = o.camera_yaw_command;
  d["sector_value"] = o.sector_value;
  d["ahead_yaw"] = o.ahead_yaw;
  d["guide_status"] = to_string(o.guide_status);
  py::dict opt;
  opt["status"] = to_string(o.optimizer.status);
  opt["iterations"] = o.optimizer.iterations;
  opt["evaluations"] = o.optimizer.evaluations;
  opt["solve_time_s"] = o.optimizer.solve_time_s;
  opt["initial"] = costs(o.optimizer.initial);
  opt["final"] = costs(o.optimizer.final);
  d["optimizer"] = opt;
  d["feasibility_rounds"] = o.feasibility_rounds;
  d["dodge_attempts"] = o.dodge_attempts;
  d["threads"] = o.threads;
  d["warm_started"] = o.warm_started;
  d["candidate_static_clearance"] = o.candidate_static_clearance;
  d["candidate_dynamic_clearance"] = o.candidate_dynamic_clearance;
  d["candidate_failure_time"] = o.candidate_failure_time;
  const StageTimes& t = o.times;
  py::dict times;
  for (const auto& [name, field] : kStageFields) times[name] = t.*field;
  d["times"] = times;
  d["obstacles"] = obstacles_array(o.obstacles);
  d["obstacle_urgency"] = py::array_t<double>(o.obstacle_urgency.size(), o.obstacle_urgency.data());
  return d;
}

// The layers of the planner are copied (the next step overwrites them).
py::dict layer(ConstGridView v) {
  py::dict d;
  d["array"] = copy_grid(v);
  d["origin"] = std::make_pair(v.geometry().origin_x, v.geometry().origin_y);
  d["resolution"] = v.resolution();
  return d;
}

}  // namespace

void bind_planner(py::module_& m) {
  py::enum_<CameraPolicy>(m, "CameraPolicy", "How the planner chooses the camera yaw target.")
      .value("sector_urgency", CameraPolicy::sector_urgency)
      .value("trajectory_ahead", CameraPolicy::trajectory_ahead)
      .value("external", CameraPolicy::external);

  py::enum_<ObservationRegion>(m, "ObservationRegion",
                               "The region of the urgency term J_v (spot/optimizer.hpp).")
      .value("disk", ObservationRegion::disk)
      .value("visible", ObservationRegion::visible);

  py::enum_<DepthFilterMode>(m, "DepthFilterMode",
                             "When the depth filter (M0) replaces a frame by its median.")
      .value("off", DepthFilterMode::off)
      .value("automatic", DepthFilterMode::automatic)
      .value("always", DepthFilterMode::always);
  Params<DepthFilterParams>(m, "DepthFilterParams",
                            "The depth pre-filter of noisy frames (spot/depth_filter.hpp).")
      .rw("mode", &DepthFilterParams::mode, "DepthFilterMode")
      .rw("noise_threshold", &DepthFilterParams::noise_threshold,
          "relative depth σ above which `automatic` filters, in (0, 1)")
      .rw("radius", &DepthFilterParams::radius, "window (2r+1)², r in [1, 3]")
      .rw("min_sample_share", &DepthFilterParams::min_sample_share,
          "fewest samples for a noisy verdict, share of the pixels, in (0, 1]")
      .def("validate", &DepthFilterParams::validate,
           "Raises spot.InvalidArgument naming a bad field.")
      .done();

  Params<SensorModel>(m, "SensorModel",
                      "The depth camera's FoV, sensing range and height band, once "
                      "(spot/planner.hpp); PlannerParams.derived() copies them into the nested "
                      "structs.")
      .rw("hfov_deg", &SensorModel::hfov_deg, "degrees, in (0, 180)")
      .rw("range_min", &SensorModel::range_min, "m, r_min >= 0")
      .rw("range_max", &SensorModel::range_max, "m, the sensing range r_s")
      .rw("z_min", &SensorModel::z_min, "m, height band")
      .rw("z_max", &SensorModel::z_max, "m, height band, > z_min")
      .def("validate", &SensorModel::validate, "Raises spot.InvalidArgument naming a bad field.")
      .done();
  Params<OccupancyParams>(m, "OccupancyParams",
                          "Occupancy mapping parameters (spot/occupancy.hpp).")
      .rw("p_hit", &OccupancyParams::p_hit, "")
      .rw("p_miss", &OccupancyParams::p_miss, "")
      .rw("p_min", &OccupancyParams::p_min, "")
      .rw("p_max", &OccupancyParams::p_max, "")
      .rw("p_occupied", &OccupancyParams::p_occupied, "")
      .rw("z_min", &OccupancyParams::z_min, "m")
      .rw("z_max", &OccupancyParams::z_max, "m")
      .rw("inflation_radius", &OccupancyParams::inflation_radius, "m")
      .rw("max_range", &OccupancyParams::max_range, "m")
      .def("validate", &OccupancyParams::validate,
           "Raises spot.InvalidArgument naming a bad field.")
      .done();
  Params<OptimizerParams>(m, "OptimizerParams",
                          "Trajectory optimizer parameters (spot/optimizer.hpp).")
      .rw("lambda_v", &OptimizerParams::lambda_v, "urgency weight; 0 = EGO-style")
      .rw("lambda_c", &OptimizerParams::lambda_c, "")
      .rw("lambda_s", &OptimizerParams::lambda_s, "")
      .rw("lambda_d", &OptimizerParams::lambda_d, "")
      .rw("safe_distance", &OptimizerParams::safe_distance, "m")
      .rw("uav_radius", &OptimizerParams::uav_radius, "m")
      .rw("obstacle_growth", &OptimizerParams::obstacle_growth, "m/s (O2, O5)")
      .rw("v_max", &OptimizerParams::v_max, "m/s")
      .rw("a_max", &OptimizerParams::a_max, "m/s²")
      .rw("j_max", &OptimizerParams::j_max, "m/s³")
      .rw("weight_v", &OptimizerParams::weight_v, "")
      .rw("weight_a", &OptimizerParams::weight_a, "")
      .rw("weight_j", &OptimizerParams::weight_j, "")
      .rw("ctrl_pt_dist", &OptimizerParams::ctrl_pt_dist, "m")
      .rw("max_iterations", &OptimizerParams::max_iterations, "")
      .rw("memory", &OptimizerParams::memory, "L-BFGS memory")
      .rw("time_budget_s", &OptimizerParams::time_budget_s, "s per solve")
      .rw("gradient_tolerance", &OptimizerParams::gradient_tolerance, "")
      .rw("urgency_lattice", &OptimizerParams::urgency_lattice, "m; 0 = exact disk sums")
      .rw("observation_region", &OptimizerParams::observation_region, "ObservationRegion")
      .rw("visible_lattice", &OptimizerParams::visible_lattice, "m, node spacing of R5")
      .rw("urgency_lateral", &OptimizerParams::urgency_lateral,
          "J_v sees only sideways displacements from the solve's initial points")
      .def("validate", &OptimizerParams::validate,
           "Raises spot.InvalidArgument naming a bad field.")
      .def("knot_span", &OptimizerParams::knot_span, "1.2·ctrl_pt_dist / v_max")
      .done();
  Params<GuidePathParams>(m, "GuidePathParams", "A* guide path parameters (spot/guide_path.hpp).")
      .rw("horizon", &GuidePathParams::horizon, "m")
      .rw("max_expansions", &GuidePathParams::max_expansions, "")
      .rw("allow_diagonal", &GuidePathParams::allow_diagonal, "")
      .rw("snap_radius_cells", &GuidePathParams::snap_radius_cells, "")
      .rw("blocked_threshold", &GuidePathParams::blocked_threshold, "")
      .rw("shortcut", &GuidePathParams::shortcut, "")
      .rw("reuse_max_deviation", &GuidePathParams::reuse_max_deviation, "m")
      .def("validate", &GuidePathParams::validate,
           "Raises spot.InvalidArgument naming a bad field.")
      .done();
  Params<TrackerParams>(m, "TrackerParams", "Tracker parameters (spot/tracker.hpp).")
      .rw("accel_noise", &TrackerParams::accel_noise, "")
      .rw("initial_velocity_sigma", &TrackerParams::initial_velocity_sigma, "m/s")
      .rw("gate_distance", &TrackerParams::gate_distance, "m")
      .rw("gate_sigmas", &TrackerParams::gate_sigmas, "")
      .rw("missed_frames_to_remove", &TrackerParams::missed_frames_to_remove, "")
      .rw("max_age", &TrackerParams::max_age, "s")
      .rw("min_separation", &TrackerParams::min_separation, "m")
      .rw("visibility_margin_sigmas", &TrackerParams::visibility_margin_sigmas, "")
      .rw("max_visibility_margin", &TrackerParams::max_visibility_margin, "m")
      .rw("report_process_noise", &TrackerParams::report_process_noise, "")
      .rw("noise_adaptation_rate", &TrackerParams::noise_adaptation_rate, "1/detection")
      .rw("noise_scale_threshold", &TrackerParams::noise_scale_threshold, "")
      .rw("noise_max_scale", &TrackerParams::noise_max_scale, "")
      .rw("noise_max_span", &TrackerParams::noise_max_span, "s")
      .rw("velocity_shrinkage_sigmas", &TrackerParams::velocity_shrinkage_sigmas, "k (K9)")
      .def("validate", &TrackerParams::validate, "Raises spot.InvalidArgument naming a bad field.")
      .done();
  Params<Detection>(
      m, "Detection",
      "A detection of a dynamic obstacle. Array row: x, y, cov_xx, cov_xy, cov_yy, radius.")
      .rw("x", &Detection::x, "m")
      .rw("y", &Detection::y, "m")
      .rw("cov_xx", &Detection::cov_xx, "m²")
      .rw("cov_xy", &Detection::cov_xy, "m²")
      .rw("cov_yy", &Detection::cov_yy, "m²")
      .rw("radius", &Detection::radius, "m")
      .done();

  Params<PlannerParams> pp(
      m, "PlannerParams", "Every parameter of the planner (spot/planner.hpp), nested structs too.");
  pp.rw("window_size", &PlannerParams::window_size, "m")
      .rw("resolution", &PlannerParams::resolution, "m")
      .rw("replan_period", &PlannerParams::replan_period, "s")
      .rw("replan_budget", &PlannerParams::replan_budget, "s")
      .rw("horizon_m", &PlannerParams::horizon_m, "m")
      .rw("distance_window", &PlannerParams::distance_window, "m")
      .rw("urgency_update_period", &PlannerParams::urgency_update_period, "s")
      .rw("servo_rate", &PlannerParams::servo_rate, "rad/s")
      .rw("camera_height", &PlannerParams::camera_height, "m")
      .rw("sensor", &PlannerParams::sensor, "SensorModel: range, FoV, height band (once)")
      .rw("uav_radius", &PlannerParams::uav_radius, "m (once)")
      .rw("yaw_lookahead", &PlannerParams::yaw_lookahead, "s")
      .rw("yaw_hysteresis", &PlannerParams::yaw_hysteresis, "")
      .rw("recognized_weight", &PlannerParams::recognized_weight, "")
      .rw("yaw_min_urgency", &PlannerParams::yaw_min_urgency, "")
      .rw("safety_fraction", &PlannerParams::safety_fraction, "")
      .rw("safety_margin", &PlannerParams::safety_margin, "m")
      .rw("min_safe_horizon", &PlannerParams::min_safe_horizon, "s")
      .rw("dynamic_margin", &PlannerParams::dynamic_margin, "m")
      .rw("guide_clearance", &PlannerParams::guide_clearance, "m")
      .rw("goal_tolerance", &PlannerParams::goal_tolerance, "m")
      .rw("dodge_clearance", &PlannerParams::dodge_clearance, "m")
      .rw("start_snap_distance", &PlannerParams::start_snap_distance, "m")
      .rw("previous_progress_min", &PlannerParams::previous_progress_min, "m")
      .rw("warm_min_remaining", &PlannerParams::warm_min_remaining, "s")
      .rw("warm_sample_dt", &PlannerParams::warm_sample_dt, "s")
      .rw("warm_min_length", &PlannerParams::warm_min_length, "m")
      .rw("feasibility_tolerance", &PlannerParams::feasibility_tolerance, "ratio >= 1")
      .rw("max_reallocation_rounds", &PlannerParams::max_reallocation_rounds, "")
      .rw("reallocation_max_iterations", &PlannerParams::reallocation_max_iterations,
          "0: optimizer.max_iterations")
      .rw("rebound_weight_factor", &PlannerParams::rebound_weight_factor, "ratio >= 1")
      .rw("max_rebound_rounds", &PlannerParams::max_rebound_rounds, "")
      .rw("safety_dt", &PlannerParams::safety_dt, "s")
      .rw("safety_start_slack", &PlannerParams::safety_start_slack, "m")
      .rw("safety_max_samples", &PlannerParams::safety_max_samples, "")
      .rw("max_abs_position", &PlannerParams::max_abs_position, "m")
      .rw("max_speed_ratio", &PlannerParams::max_speed_ratio, "ratio of optimizer.v_max")
      .rw("dodge_min_width", &PlannerParams::dodge_min_width, "m")
      .rw("escape_directions", &PlannerParams::escape_directions,
          "(O11) directions of the escape manoeuvres; 0: off")
      .rw("escape_time", &PlannerParams::escape_time, "s, toward the escape velocity")
      .rw("escape_enough", &PlannerParams::escape_enough,
          "m, dynamic clearance beyond which progress decides")
      .rw("escape_trigger", &PlannerParams::escape_trigger,
          "m <= 0: the fan runs when the alternative's dynamic clearance is below it")
      .rw("brake_control_points", &PlannerParams::brake_control_points, "")
      .rw("hold_control_points", &PlannerParams::hold_control_points, "")
      .rw("window_recentre_cells", &PlannerParams::window_recentre_cells, "cells")
      .rw("yaw_ahead_min_distance", &PlannerParams::yaw_ahead_min_distance, "m")
      .rw("adapt_threads_to_load", &PlannerParams::adapt_threads_to_load, "")
      .rw("load_window", &PlannerParams::load_window, "samples")
      .rw("load_trigger", &PlannerParams::load_trigger, "samples")
      .rw("camera_policy", &PlannerParams::camera_policy, "CameraPolicy")
      .rw("belief", &PlannerParams::belief, "BeliefParams")
      .rw("fov", &PlannerParams::fov, "FovParams")
      .rw("depth_filter", &PlannerParams::depth_filter, "DepthFilterParams")
      .rw("occupancy", &PlannerParams::occupancy, "OccupancyParams")
      .rw("urgency", &PlannerParams::urgency, "UrgencyParams")
      .rw("recognized_urgency", &PlannerParams::recognized_urgency, "RecognizedUrgencyParams")
      .rw("sector", &PlannerParams::sector, "SectorYawParams")
      .rw("disk", &PlannerParams::disk, "DiskParams")
      .rw("visible", &PlannerParams::visible, "VisibleRegionParams")
      .rw("optimizer", &PlannerParams::optimizer, "OptimizerParams")
      .rw("guide", &PlannerParams::guide, "GuidePathParams")
      .rw("tracker", &PlannerParams::tracker, "TrackerParams")
      .def("validate", &PlannerParams::validate,
           "Raises spot.InvalidArgument naming a bad field (nested too; a nested copy of "
           "sensor or uav_radius that disagrees, naming both).")
      .def("derived", &PlannerParams::derived,
           "A copy with the nested structs' copies of sensor and uav_radius set from them "
           "(what the Planner runs on).")
      .def("window_cells", &PlannerParams::window_cells, "Cells per side of the window.")
      .done();

  py::class_<PyFrame>(m, "SensorFrame",
                      "One depth frame (or per-azimuth returns) with its detections, for "
                      "Planner.step(). The arrays "
                      "are referenced, not copied, and checked when step() runs.")
      .def(py::init([](double time, const CameraPose3D& camera, py::object depth,
                       const DepthIntrinsics& intr, py::object mask, py::object returns,
                       py::object detections) {
             PyFrame f;
             f.time = time;
             f.camera = camera;
             f.depth = std::move(depth);
             f.intrinsics = intr;
             f.dynamic_mask = std::move(mask);
             f.returns = std::move(returns);
             f.detections = std::move(detections);
             return f;
           }),
           py::arg("time"), py::arg("camera"), py::kw_only(), py::arg("depth") = py::none(),
           py::arg("intrinsics") = DepthIntrinsics{}, py::arg("dynamic_mask") = py::none(),
           py::arg("returns") = py::none(), py::arg("detections") = py::none(),
           "time (s), camera (CameraPose3D); depth: float32 (height, width) z-depth in m with "
           "intrinsics, or "
           "returns: float32 (bins,) per-azimuth returns over the FoV; dynamic_mask: uint8/bool "
           "(height, width) "
           "pixels on dynamic obstacles; detections: list of Detection or an (n, 2..6) array.")
      .def_readwrite("time", &PyFrame::time)
      .def_readwrite("camera", &PyFrame::camera)
      .def_readwrite("depth", &PyFrame::depth)
      .def_readwrite("intrinsics", &PyFrame::intrinsics)
      .def_readwrite("dynamic_mask", &PyFrame::dynamic_mask)
      .def_readwrite("returns", &PyFrame::returns)
      .def_readwrite("detections", &PyFrame::detections);

  py::class_<PyPlanner>(m, "Planner", "The planner loop (spot/planner.hpp, docs/planner.md).")
      .def(py::init<const PlannerParams&, const Eigen::Vector3d&>(), py::arg("params"),
           py::arg("start"),
           "Validates params (spot.InvalidArgument naming the field) and allocates every buffer; "
           "start (3,) "
           "centres the first window.")
      .def(
          "step",
          [](PyPlanner& p, double time, const Eigen::Vector3d& position,
             const Eigen::Vector3d& velocity, const Eigen::Vector3d& acceleration,
             double camera_yaw, const Eigen::Vector3d& goal, const py::object& frames_obj) {
            std::vector<py::object> keep;  // every array used, referenced until the step returns
            std::vector<std::vector<Detection>> dets;
            std::vector<SensorFrame> frames;
            std::vector<PyFrame> copies;
            if (!frames_obj.is_none()) {
              if (!py::isinstance<py::sequence>(frames_obj) || py::isinstance<py::str>(frames_obj))
                type_error("frames",
                           "expected a list of spot.SensorFrame, got " + describe(frames_obj));
              // py::object, not py::handle: an item of a sequence such as a
              // numpy array is a new object, freed with the accessor.
              for (const py::object h : py::reinterpret_borrow<py::sequence>(frames_obj)) {
                if (!py::isinstance<PyFrame>(h))
                  type_error("frames", "expected spot.SensorFrame items, got " + describe(h));
                copies.push_back(h.cast<PyFrame>());
              }
            }
            dets.resize(copies.size());
            for (std::size_t k = 0; k < copies.size(); ++k) {
              const PyFrame& f = copies[k];
              const std::string name = "frames[" + std::to_string(k) + "]";
              SensorFrame s;
              s.time = f.time;
              s.camera = f.camera;
              s.intrinsics = f.intrinsics;
              if (!f.depth.is_none()) {
                F32Array d = f32_array(f.depth, name + ".depth", 2, false);
                if (d.shape[0] != f.intrinsics.height || d.shape[1] != f.intrinsics.width)
                  value_error(name + ".depth",
                              "shape must be (intrinsics.height, intrinsics.width) = (" +
                                  std::to_string(f.intrinsics.height) + ", " +
                                  std::to_string(f.intrinsics.width) + ")");
                s.depth = d.data;
                s.depth_stride = static_cast<int>(d.row_stride);
                keep.push_back(d.array);
                if (!f.dynamic_mask.is_none()) {
                  if (!py::isinstance<py::array>(f.dynamic_mask))
                    type_error(
                        name + ".dynamic_mask",
                        "expected a uint8 or bool numpy array, got " + describe(f.dynamic_mask));
                  auto mk = py::reinterpret_borrow<py::array>(f.dynamic_mask);
                  if (!mk.dtype().is(py::dtype::of<std::uint8_t>()) &&
                      !mk.dtype().is(py::dtype::of<bool>()))
                    type_error(name + ".dynamic_mask", "dtype must be uint8 or bool, got " +
                                                           std::string(py::str(mk.dtype())));
                  if (mk.ndim() != 2 || mk.shape(0) != d.shape[0] || mk.shape(1) != d.shape[1] ||
                      !(mk.flags() & py::array::c_style))
                    value_error(name + ".dynamic_mask",
                                "must be C-contiguous with the depth image's shape");
                  if (d.row_stride != d.shape[1])
                    value_error(name + ".depth",
                                "must be C-contiguous when a dynamic_mask is given");
                  s.dynamic_mask = static_cast<const std::uint8_t*>(mk.data());
                  keep.push_back(mk);
                }
              } else if (!f.returns.is_none()) {
                F32Array r = f32_array(f.returns, name + ".returns", 1, false);
                s.returns = std::span<const float>(r.data, static_cast<std::size_t>(r.shape[0]));
                keep.push_back(r.array);
              } else {
                value_error(name, "needs depth= or returns=");
              }
              dets[k] = detections_arg(f.detections, name + ".detections");
              s.detections = dets[k];
              frames.push_back(s);
            }
            PlannerInput in;
            in.time = time;
            in.position = position;
            in.velocity = velocity;
            in.acceleration = acceleration;
            in.camera_yaw = camera_yaw;
            in.goal = goal;
            in.frames = frames;
            // The mutex is held from the step until its output is converted.
            const auto lock = lock_released(p.mutex);
            const PlannerOutput* out = nullptr;
            {
              py::gil_scoped_release release;
              out = &p.planner.step(in);
            }
            return output_dict(*out);
          },
          py::arg("time"), py::arg("position"), py::arg("velocity"), py::arg("acceleration"),
          py::arg("camera_yaw"), py::arg("goal"), py::arg("frames") = py::none(),
          "Integrates the frames (list of SensorFrame) and replans when replan_period passed. "
          "Vectors are (3,) "
          "arrays or sequences. Returns the output as a dict: status, trajectory (UniformBSpline, "
          "a copy), "
          "trajectory_start, camera_yaw_target, camera_yaw_command, sector_value, ahead_yaw, "
          "guide_status, optimizer, "
          "feasibility_rounds, dodge_attempts, threads, warm_started, candidate_* clearances, "
          "times (per "
          "stage, s), obstacles "
          "((n, 9) array: x, y, vx, vy, cov_xx, cov_xy, cov_yy, age_s, radius), obstacle_urgency "
          "((n,)).")
      .def(
          "request_replan",
          [](PyPlanner& p) {
            const auto l = lock_released(p.mutex);
            p.planner.request_replan();
          },
          "Forces the next step to replan.")
      .def_property_readonly(
          "params", [](PyPlanner& p) { return p.planner.params(); }, "A copy of the parameters.")
      .def(
          "layers",
          [](PyPlanner& p) {
            const auto lock = lock_released(p.mutex);
            py::dict d;
            d["potential_belief"] = layer(p.planner.potential_belief());
            d["recognized_belief"] = layer(p.planner.recognized_belief());
            d["potential_urgency"] = layer(p.planner.potential_urgency());
            d["inflated_occupancy"] = layer(p.planner.inflated_occupancy());
            d["occupancy_log_odds"] = layer(p.planner.occupancy().log_odds());
            d["distance_field"] = layer(p.planner.distance_field().view());
            return d;
          },
          "Copies of the layers: dict name → {array: float32 (ny, nx), origin: (x, y), "
          "resolution}. Names: "
          "potential_belief (M_p), recognized_belief (M_r), potential_urgency (U_p), "
          "inflated_occupancy, "
          "occupancy_log_odds, distance_field.")
      .def(
          "potential_belief",
          [](PyPlanner& p) {
            const auto l = lock_released(p.mutex);
            return copy_grid(p.planner.potential_belief());
          },
          "Copy of M_p, float32 (ny, nx) (origin: layers()).")
      .def(
          "potential_urgency",
          [](PyPlanner& p) {
            const auto l = lock_released(p.mutex);
            return copy_grid(p.planner.potential_urgency());
          },
          "Copy of the U_p map, float32 (ny, nx).")
      .def(
          "guide_path",
          [](PyPlanner& p) {
            const auto l = lock_released(p.mutex);
            const auto path = p.planner.guide_path();
            py::array_t<double> a({static_cast<py::ssize_t>(path.size()), py::ssize_t{2}});
            for (std::size_t k = 0; k < path.size(); ++k) {
              a.mutable_at(k, 0) = path[k][0];
              a.mutable_at(k, 1) = path[k][1];
            }
            return a;
          },
          "The guide path, (n, 2) float64.")
      .def(
          "sector",
          [](PyPlanner& p) {
            const auto l = lock_released(p.mutex);
            const SectorYawResult& r = p.planner.sector();
            py::dict d;
            d["best_yaw"] = r.best_yaw;
            d["best_value"] = r.best_value;
            d["bin_width"] = r.bin_width;
            d["window_bins"] = r.window_bins;
            d["bins"] = py::array_t<double>(r.bins.size(), r.bins.data());
            d["visible_radius"] =
                py::array_t<double>(r.visible_radius.size(), r.visible_radius.data());
            d["curve"] = py::array_t<double>(r.curve.size(), r.curve.data());
            return d;
          },
          "The last sector search (bins B_k, radii ρ_k, curve S_m, θ*), as a dict.");
}

}  // namespace spot::py_bind

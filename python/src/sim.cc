// Bindings of the simulator (tools/sim, the spot_tools library) as spot.sim:
// scenarios, one trial (its TrialLog as arrays, its metrics as the dict
// `spot run` writes) and an evaluation (the results.json document of `spot
// eval`, as a JSON string that spot/sim.py turns into dicts).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "python/src/common.hpp"
#include "tools/common/build_info.hpp"
#include "tools/sim/evaluate.hpp"
#include "tools/sim/report.hpp"
#include "tools/sim/scenario.hpp"
#include "tools/sim/trial.hpp"
#include "tools/sim/trial_log.hpp"
#include "tools/sim/family.hpp"

namespace spot::py_bind {

namespace {

using sim::Scenario;

Scenario scenario_arg(const py::handle& obj, const std::string& name) {
  if (py::isinstance<py::str>(obj)) return sim::resolve_scenario(obj.cast<std::string>());
  if (py::isinstance<Scenario>(obj)) return obj.cast<Scenario>();
  type_error(
      name, "expected a spot.sim.Scenario or a scenario file / builtin name, got " + describe(obj));
}

// The "metrics" object of `spot run`'s JSON (tools/cli/eval.cc log_json), key
// for key, non-finite values as None; plus the outcome.
py::dict metrics_dict(const sim::TrialMetrics& m) {
  py::dict d = py::module_::import("json").attr("loads")(sim::run_metrics_json(m).dump());
  d["outcome"] = sim::to_string(m.outcome);
  return d;
}

py::array_t<double> rows3(const std::vector<Eigen::Vector3d>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  for (std::size_t k = 0; k < v.size(); ++k)
    for (int c = 0; c < 3; ++c) a.mutable_at(k, c) = v[k][c];
  return a;
}

py::dict log_dict(const sim::TrialLog& l) {
  py::dict d;
  d["time"] = py::array_t<double>(l.time.size(), l.time.data());
  d["position"] = rows3(l.position);
  d["velocity"] = rows3(l.velocity);
  d["camera_yaw"] = py::array_t<double>(l.camera_yaw.size(), l.camera_yaw.data());
  d["planner_time"] = py::array_t<double>(l.planner_time.size(), l.planner_time.data());
  py::list obs;
  for (const sim::ObstacleTrace& o : l.obstacles) {
    py::dict t;
    t["radius"] = o.radius;
    py::array_t<double> p({static_cast<py::ssize_t>(o.position.size()), py::ssize_t{2}});
    for (std::size_t k = 0; k < o.position.size(); ++k) {
      p.mutable_at(k, 0) = o.position[k].x();
      p.mutable_at(k, 1) = o.position[k].y();
    }
    t["position"] = p;
    py::array_t<bool> det(static_cast<py::ssize_t>(o.detected.size()));
    for (std::size_t k = 0; k < o.detected.size(); ++k) det.mutable_at(k) = o.detected[k] != 0;
    t["detected"] = det;
    // The opportunity bound (empty when the trial did not compute it).
    py::array_t<bool> can(static_cast<py::ssize_t>(o.detectable.size()));
    for (std::size_t k = 0; k < o.detectable.size(); ++k) can.mutable_at(k) = o.detectable[k] != 0;
    t["detectable"] = can;
    obs.append(t);
  }
  d["obstacles"] = obs;
  return d;
}

py::dict trial_dict(const sim::TrialLog& log, const sim::TrialMetrics& m) {
  py::dict d;
  d["scenario"] = log.scenario;
  d["method"] = log.method;
  d["seed"] = log.seed;
  d["outcome"] = sim::to_string(log.outcome);
  d["end_time"] = log.end_time;
  d["collision_with"] = log.collision_with;
  d["uav_radius"] = log.uav_radius;
  d["goal"] = py::array_t<double>(3, log.goal.data());
  d["metrics"] = metrics_dict(m);
  d["log"] = log_dict(log);
  return d;
}

std::vector<sim::Method> methods_arg(const py::handle& obj) {
  std::vector<std::string> names;
  if (py::isinstance<py::str>(obj)) {
    const std::string s = obj.cast<std::string>();
    std::size_t start = 0;
    while (start <= s.size()) {
      const std::size_t comma = s.find(',', start);
      const std::string n =
          s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      if (!n.empty()) names.push_back(n);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  } else {
    names = obj.cast<std::vector<std::string>>();
  }
  if (names.empty()) value_error("methods", "no method given");
  std::vector<sim::Method> out;
  for (const std::string& n : names) out.push_back(sim::parse_method(n, "methods"));
  return out;
}

// The planner's state at one replan, copied inside the trial (GIL released)
// and turned into Python objects after it.
struct Layer {
  GridGeometry geometry;
  std::vector<float> data;  // ny × nx
};

Layer copy_layer(ConstGridView v) {
  Layer l{v.geometry(), std::vector<float>(static_cast<std::size_t>(v.nx()) * v.ny())};
  for (int j = 0; j < v.ny(); ++j)
    for (int i = 0; i < v.nx(); ++i) l.data[static_cast<std::size_t>(j) * v.nx() + i] = v(i, j);
  return l;
}

struct Snapshot {
  double time = 0.0;
  Eigen::Vector3d position, velocity;
  double camera_yaw = 0.0, yaw_target = 0.0, sector_value = 0.0, trajectory_start = 0.0;
  std::string status;
  std::vector<Eigen::Vector3d> control_points;
  double knot_span = 0.0;
  Layer potential_belief, recognized_belief, potential_urgency, inflated_occupancy;
  std::vector<double> bins, visible_radius, curve;
  double bin_width = 0.0;
  int window_bins = 0;
  std::vector<PathPoint> guide_path;
  std::vector<Eigen::Vector2d> pedestrians;
  std::vector<RecognizedObstacle> tracks;
};

py::dict layer_dict(const Layer& l) {
  py::dict d;
  py::array_t<float> a(
      {static_cast<py::ssize_t>(l.geometry.ny), static_cast<py::ssize_t>(l.geometry.nx)});
  std::copy(l.data.begin(), l.data.end(), a.mutable_data());
  d["array"] = a;
  d["origin"] = std::make_pair(l.geometry.origin_x, l.geometry.origin_y);
  d["resolution"] = l.geometry.resolution;
  return d;
}

py::dict snapshot_dict(const Snapshot& s) {
  py::dict d;
  d["time"] = s.time;
  d["position"] = py::array_t<double>(3, s.position.data());
  d["velocity"] = py::array_t<double>(3, s.velocity.data());
  d["camera_yaw"] = s.camera_yaw;
  d["camera_yaw_target"] = s.yaw_target;
  d["sector_value"] = s.sector_value;
  d["status"] = s.status;
  d["trajectory"] = s.control_points.size() >= 4
                        ? py::cast(UniformBSpline(s.control_points, s.knot_span))
                        : py::object(py::none());
  d["trajectory_start"] = s.trajectory_start;
  py::dict layers;
  layers["potential_belief"] = layer_dict(s.potential_belief);
  layers["recognized_belief"] = layer_dict(s.recognized_belief);
  layers["potential_urgency"] = layer_dict(s.potential_urgency);
  layers["inflated_occupancy"] = layer_dict(s.inflated_occupancy);
  d["layers"] = layers;
  py::dict sector;
  sector["bins"] = py::array_t<double>(s.bins.size(), s.bins.data());
  sector["visible_radius"] = py::array_t<double>(s.visible_radius.size(), s.visible_radius.data());
  sector["curve"] = py::array_t<double>(s.curve.size(), s.curve.data());
  sector["bin_width"] = s.bin_width;
  sector["window_bins"] = s.window_bins;
  d["sector"] = sector;
  py::array_t<double> g({static_cast<py::ssize_t>(s.guide_path.size()), py::ssize_t{2}});
  for (std::size_t k = 0; k < s.guide_path.size(); ++k) {
    g.mutable_at(k, 0) = s.guide_path[k][0];
    g.mutable_at(k, 1) = s.guide_path[k][1];
  }
  d["guide_path"] = g;
  py::array_t<double> p({static_cast<py::ssize_t>(s.pedestrians.size()), py::ssize_t{2}});
  for (std::size_t k = 0; k < s.pedestrians.size(); ++k) {
    p.mutable_at(k, 0) = s.pedestrians[k].x();
    p.mutable_at(k, 1) = s.pedestrians[k].y();
  }
  d["pedestrians"] = p;
  py::array_t<double> t({static_cast<py::ssize_t>(s.tracks.size()), py::ssize_t{9}});
  for (std::size_t k = 0; k < s.tracks.size(); ++k) {
    const RecognizedObstacle& o = s.tracks[k];
    const double v[9] = {o.x, o.y, o.vx, o.vy, o.cov_xx, o.cov_xy, o.cov_yy, o.age_s, o.radius};
    for (int c = 0; c < 9; ++c) t.mutable_at(k, c) = v[c];
  }
  d["tracks"] = t;
  return d;
}

}  // namespace

void bind_sim(py::module_& m) {
  Params<sim::SimConfig>(m, "SimConfig", "Simulator settings of a trial (tools/sim/trial.hpp).")
      .rw("d_f", &sim::SimConfig::d_f, "m, metrics' encounter distance")
      .rw("frame_rate", &sim::SimConfig::frame_rate, "Hz")
      .rw("substeps", &sim::SimConfig::substeps, "")
      .rw("image_width", &sim::SimConfig::image_width, "")
      .rw("image_height", &sim::SimConfig::image_height, "")
      .rw("uav_radius", &sim::SimConfig::uav_radius, "m")
      .rw("detection_noise", &sim::SimConfig::detection_noise, "m")
      .rw("min_hits", &sim::SimConfig::min_hits, "")
      .rw("tracking_kp", &sim::SimConfig::tracking_kp, "")
      .rw("tracking_kd", &sim::SimConfig::tracking_kd, "")
      .rw("accel_limit", &sim::SimConfig::accel_limit, "m/s²")
      .rw("speed_limit", &sim::SimConfig::speed_limit, "m/s")
      .rw("servo_rate", &sim::SimConfig::servo_rate, "rad/s")
      .rw("planner_threads", &sim::SimConfig::planner_threads, "")
      .rw("window_size", &sim::SimConfig::window_size, "m")
      .rw("optimizer_time_budget_s", &sim::SimConfig::optimizer_time_budget_s, "s")
      .rw("recognized_weight", &sim::SimConfig::recognized_weight, "NaN = the method's default")
      .rw("camera_range", &sim::SimConfig::camera_range,
          "m, the camera's range for every method (spot eval --range)")
      .rw("opportunity_bound", &sim::SimConfig::opportunity_bound,
          "compute the 360° opportunity bound")
      .def("validate", &sim::SimConfig::validate, "Raises spot.InvalidArgument naming a bad field.")
      .done();

  py::class_<Scenario>(m, "Scenario",
                       "A scenario (tools/sim/scenario.hpp): static map, pedestrians, start, goal.")
      .def_readonly("name", &Scenario::name)
      .def_readonly("source", &Scenario::source)
      .def_readonly("bounds", &Scenario::bounds, "(xmin, ymin, xmax, ymax), m")
      .def_readonly("start", &Scenario::start)
      .def_readonly("goal", &Scenario::goal)
      .def_readonly("time_limit", &Scenario::time_limit, "s")
      .def_property_readonly(
          "boxes",
          [](const Scenario& s) {
            py::array_t<double> a({static_cast<py::ssize_t>(s.boxes.size()), py::ssize_t{6}});
            for (std::size_t k = 0; k < s.boxes.size(); ++k)
              for (int c = 0; c < 3; ++c) {
                a.mutable_at(k, c) = s.boxes[k].min[c];
                a.mutable_at(k, 3 + c) = s.boxes[k].max[c];
              }
            return a;
          },
          "(n, 6): xmin, ymin, zmin, xmax, ymax, zmax of each static box.")
      .def_property_readonly(
          "cylinders",
          [](const Scenario& s) {
            py::array_t<double> a({static_cast<py::ssize_t>(s.cylinders.size()), py::ssize_t{4}});
            for (std::size_t k = 0; k < s.cylinders.size(); ++k) {
              a.mutable_at(k, 0) = s.cylinders[k].center.x();
              a.mutable_at(k, 1) = s.cylinders[k].center.y();
              a.mutable_at(k, 2) = s.cylinders[k].radius;
              a.mutable_at(k, 3) = s.cylinders[k].height;
            }
            return a;
          },
          "(n, 4): x, y, radius, height of each static cylinder.")
      .def_property_readonly(
          "dynamics",
          [](const Scenario& s) {
            py::list out;
            for (const sim::DynamicSpec& d : s.dynamics) {
              py::dict t;
              t["radius"] = d.radius;
              t["height"] = d.height;
              t["speed"] = d.speed;
              t["mode"] = sim::to_string(d.mode);
              py::array_t<double> p({static_cast<py::ssize_t>(d.path.size()), py::ssize_t{2}});
              for (std::size_t k = 0; k < d.path.size(); ++k) {
                p.mutable_at(k, 0) = d.path[k].x();
                p.mutable_at(k, 1) = d.path[k].y();
              }
              t["path"] = p;
              t["start_delay"] = d.start_delay;
              out.append(t);
            }
            return out;
          },
          "The pedestrians: list of dicts radius, height, speed, mode, path ((n, 2)), start_delay.")
      .def("__repr__", [](const Scenario& s) {
        return "<spot.sim.Scenario '" + s.name + "' from " + s.source + ">";
      });

  m.def("builtin_scenario_names", &sim::builtin_scenario_names,
        "Names of the shipped scenarios (paper table order).");
  m.def("builtin_scenario_yaml", &sim::builtin_scenario_yaml, py::arg("name"),
        "YAML text of a shipped scenario.");
  m.def(
      "load_scenario", [](const std::string& s, double r) { return sim::resolve_scenario(s, r); },
      py::arg("file_or_name"), py::arg("uav_radius") = 0.25,
      "A scenario from a YAML file or a builtin name (street, corner, museum, forest). Raises "
      "spot.InvalidArgument "
      "for unknown names or bad files.");
  m.def("parse_scenario", &sim::parse_scenario, py::arg("yaml_text"), py::arg("source") = "python",
        py::arg("uav_radius") = 0.25, "A scenario from YAML text (SPEC §4.1 format).");
  m.def("family_names", &sim::family_names, "Names of the generated scenario families.");
  m.def(
      "generate_world",
      [](const std::string& family, int world_index, std::uint64_t world_seed) {
        return sim::generate_world(family, world_index, world_seed, "family");
      },
      py::arg("family"), py::arg("world_index"), py::arg("world_seed") = 1,
      "World `world_index` of a generated family (street, corridors, corner, forest), exactly as "
      "`spot eval --family F --world-seed S` flies it (tools/sim/family.hpp). Raises "
      "spot.InvalidArgument "
      "for an unknown family or a bad index.");
  m.def("scenario_to_yaml", &sim::scenario_to_yaml, py::arg("scenario"),
        "The scenario as YAML (SPEC §4.1); parse_scenario reads it back exactly.");
  m.def("method_names", &sim::method_names, "spot, spot_star, ego, aasa, omni.");

  m.def(
      "run_trial",
      [](py::object scenario, const std::string& method, std::uint64_t seed,
         const sim::SimConfig& cfg, py::object snapshot_times) {
        const Scenario sc = scenario_arg(scenario, "scenario");
        const sim::Method mt = sim::parse_method(method, "method");
        cfg.validate();
        std::vector<double> times;
        if (!snapshot_times.is_none()) times = f64_vector(snapshot_times, "snapshots");
        std::sort(times.begin(), times.end());
        std::vector<Snapshot> snaps;
        std::size_t next = 0;
        const auto on_replan = [&](const sim::ReplanView& v) {
          if (next >= times.size() || v.time < times[next]) return;
          while (next < times.size() && v.time >= times[next]) ++next;
          const Planner& p = *v.planner;
          const PlannerOutput& o = *v.output;
          Snapshot s;
          s.time = v.time;
          s.position = v.position;
          s.velocity = v.velocity;
          s.camera_yaw = v.camera_yaw;
          s.yaw_target = o.camera_yaw_target;
          s.sector_value = o.sector_value;
          s.status = to_string(o.status);
          if (o.trajectory != nullptr && !o.trajectory->empty()) {
            s.control_points = o.trajectory->control_points();
            s.knot_span = o.trajectory->knot_span();
          }
          s.trajectory_start = o.trajectory_start;
          s.potential_belief = copy_layer(p.potential_belief());
          s.recognized_belief = copy_layer(p.recognized_belief());
          s.potential_urgency = copy_layer(p.potential_urgency());
          s.inflated_occupancy = copy_layer(p.inflated_occupancy());
          const SectorYawResult& r = p.sector();
          s.bins = r.bins;
          s.visible_radius = r.visible_radius;
          s.curve = r.curve;
          s.bin_width = r.bin_width;
          s.window_bins = r.window_bins;
          s.guide_path.assign(p.guide_path().begin(), p.guide_path().end());
          s.pedestrians.assign(v.obstacles.begin(), v.obstacles.end());
          s.tracks.assign(o.obstacles.begin(), o.obstacles.end());
          snaps.push_back(std::move(s));
        };
        sim::TrialLog log;
        sim::TrialMetrics metrics;
        {
          py::gil_scoped_release release;
          log = times.empty() ? sim::run_trial(sc, mt, seed, cfg)
                              : sim::run_trial(sc, mt, seed, cfg, on_replan);
          metrics = sim::compute_metrics(log, cfg.d_f);
        }
        py::dict d = trial_dict(log, metrics);
        if (!times.empty()) {
          py::list l;
          for (const Snapshot& s : snaps) l.append(snapshot_dict(s));
          d["snapshots"] = l;
        }
        return d;
      },
      py::arg("scenario"), py::arg("method") = "spot", py::arg("seed") = 1,
      py::arg("config") = sim::SimConfig{}, py::kw_only(), py::arg("snapshots") = py::none(),
      "One closed-loop trial, as `spot run`. Returns a dict: scenario, method, seed, outcome, "
      "end_time, "
      "collision_with, uav_radius, goal, metrics (the keys of `spot run`'s JSON metrics, None for "
      "non-finite, plus "
      "outcome) and log (time, position (n, 3), velocity (n, 3), camera_yaw, planner_time, "
      "obstacles: list of "
      "{radius, position (n, 2), detected (n,) bool}). "
      "snapshots=[t, ...]: also the planner's state at the first replan at or after each time, as "
      "result['snapshots']: list of dicts time, position, velocity, camera_yaw, camera_yaw_target, "
      "sector_value, "
      "status, trajectory (UniformBSpline from trajectory_start), layers (potential_belief, "
      "recognized_belief, "
      "potential_urgency, inflated_occupancy: {array, origin, resolution}), sector (bins, "
      "visible_radius, curve, "
      "bin_width, window_bins), guide_path, pedestrians (true positions), tracks ((n, 9)).");

  m.def(
      "_evaluate_json",
      [](py::object scenarios, py::object methods, int trials, std::uint64_t seed, int jobs,
         double d_f, double recognized_weight, const sim::SimConfig& cfg) {
        sim::EvalOptions o;
        if (scenarios.is_none()) {
          for (const std::string& n : sim::builtin_scenario_names())
            o.scenarios.push_back(sim::builtin_scenario(n));
        } else if (py::isinstance<py::str>(scenarios) || py::isinstance<Scenario>(scenarios)) {
          o.scenarios.push_back(scenario_arg(scenarios, "scenarios"));
        } else {
          int k = 0;
          for (const py::handle s : scenarios)
            o.scenarios.push_back(scenario_arg(s, "scenarios[" + std::to_string(k++) + "]"));
        }
        o.methods = methods_arg(methods);
        o.trials = trials;
        o.seed = seed;
        o.jobs = jobs;
        o.sim = cfg;
        o.sim.d_f = d_f;
        o.sim.recognized_weight = recognized_weight;
        o.keep_logs = false;
        std::string text;
        {
          py::gil_scoped_release release;
          const sim::EvalRun run = sim::evaluate(o);
          // The config block of `spot eval` (tools/cli/eval.cc run_eval).
          const tools::BuildInfo& b = tools::build_info();
          const sim::Results results = sim::summarize_run(o, run,
                                                          {{"shard", "0/1"},
                                                           {"build",
                                                            {{"commit", b.commit},
                                                             {"dirty", b.dirty},
                                                             {"compiler", b.compiler},
                                                             {"build_type", b.build_type}}}});
          text = sim::to_json(results).dump();
        }
        return text;
      },
      py::arg("scenarios"), py::arg("methods"), py::arg("trials"), py::arg("seed"), py::arg("jobs"),
      py::arg("d_f"), py::arg("recognized_weight"), py::arg("config"),
      "Runs spot::sim::evaluate and returns to_json(summarize(...)).dump(): use "
      "spot.sim.evaluate().");
}

}  // namespace spot::py_bind

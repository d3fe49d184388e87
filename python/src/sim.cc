// Bindings of the simulator (tools/sim, the spot_tools library) as spot.sim:
// scenarios, one trial (its TrialLog as arrays, its metrics as the dict
// `spot run` writes) and an evaluation (the results.json document of `spot
// eval`, as a JSON string that spot/sim.py turns into dicts).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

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
// Generated family worlds (another branch): when tools/sim/family.hpp is
// merged, include it here and enable the generate_world binding below.
// #include "tools/sim/family.hpp"

namespace spot::py_bind {

namespace {

using sim::Scenario;

Scenario scenario_arg(const py::handle& obj, const std::string& name) {
  if (py::isinstance<py::str>(obj)) return sim::resolve_scenario(obj.cast<std::string>());
  if (py::isinstance<Scenario>(obj)) return obj.cast<Scenario>();
  type_error(name, "expected a spot.sim.Scenario or a scenario file / builtin name, got " + describe(obj));
}

py::object num(double x) { return std::isfinite(x) ? py::object(py::float_(x)) : py::object(py::none()); }

// The "metrics" object of `spot run`'s JSON (tools/cli/eval.cc log_json), key
// for key, non-finite values as None; plus the outcome.
py::dict metrics_dict(const sim::TrialMetrics& m) {
  py::dict d;
  d["success"] = m.success;
  d["encounters"] = m.encounters;
  d["lead_time_s"] = num(m.lead_time);
  d["coverage_ratio"] = num(m.coverage);
  d["path_length_m"] = num(m.path_length);
  d["flight_time_s"] = num(m.flight_time);
  d["min_dynamic_clearance_m"] = num(m.min_dynamic_clearance);
  d["planner_ms_median"] = m.planner_time_median * 1e3;
  d["planner_ms_p99"] = m.planner_time_p99 * 1e3;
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
      const std::string n = s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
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

}  // namespace

void bind_sim(py::module_& m) {
  Params<sim::SimConfig>(m, "SimConfig", "Simulator settings of a trial (tools/sim/trial.hpp).")
      .rw("d_f", &sim::SimConfig::d_f, "m, metrics' encounter distance")
      .rw("frame_rate", &sim::SimConfig::frame_rate, "Hz").rw("substeps", &sim::SimConfig::substeps, "")
      .rw("image_width", &sim::SimConfig::image_width, "").rw("image_height", &sim::SimConfig::image_height, "")
      .rw("uav_radius", &sim::SimConfig::uav_radius, "m").rw("detection_noise", &sim::SimConfig::detection_noise, "m")
      .rw("min_hits", &sim::SimConfig::min_hits, "").rw("tracking_kp", &sim::SimConfig::tracking_kp, "")
      .rw("tracking_kd", &sim::SimConfig::tracking_kd, "").rw("accel_limit", &sim::SimConfig::accel_limit, "m/s²")
      .rw("speed_limit", &sim::SimConfig::speed_limit, "m/s").rw("servo_rate", &sim::SimConfig::servo_rate, "rad/s")
      .rw("planner_threads", &sim::SimConfig::planner_threads, "")
      .rw("window_size", &sim::SimConfig::window_size, "m")
      .rw("optimizer_time_budget_s", &sim::SimConfig::optimizer_time_budget_s, "s")
      .rw("recognized_weight", &sim::SimConfig::recognized_weight, "NaN = the method's default")
      .def("validate", &sim::SimConfig::validate, "Raises spot.InvalidArgument naming a bad field.")
      .done();

  py::class_<Scenario>(m, "Scenario", "A scenario (tools/sim/scenario.hpp): static map, pedestrians, start, goal.")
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
      .def("__repr__", [](const Scenario& s) { return "<spot.sim.Scenario '" + s.name + "' from " + s.source + ">"; });

  m.def("builtin_scenario_names", &sim::builtin_scenario_names, "Names of the shipped scenarios (paper table order).");
  m.def("builtin_scenario_yaml", &sim::builtin_scenario_yaml, py::arg("name"), "YAML text of a shipped scenario.");
  m.def(
      "load_scenario", [](const std::string& s, double r) { return sim::resolve_scenario(s, r); },
      py::arg("file_or_name"), py::arg("uav_radius") = 0.25,
      "A scenario from a YAML file or a builtin name (street, corner, museum, forest). Raises spot.InvalidArgument "
      "for unknown names or bad files.");
  m.def("parse_scenario", &sim::parse_scenario, py::arg("yaml_text"), py::arg("source") = "python",
        py::arg("uav_radius") = 0.25, "A scenario from YAML text (SPEC §4.1 format).");
  // Family worlds: bind spot::sim::generate_world(family, world_index, world_seed)
  // from tools/sim/family.hpp here once it is merged (and the include above):
  //   m.def("generate_world", &sim::generate_world, py::arg("family"), py::arg("world_index"),
  //         py::arg("world_seed"), "A generated scenario of a family (tools/sim/family.hpp).");
  // examples/python/family_sweep.py then switches to it in one line.
  m.def("method_names", &sim::method_names, "spot, spot_star, ego, aasa.");

  m.def(
      "run_trial",
      [](py::object scenario, const std::string& method, std::uint64_t seed, const sim::SimConfig& cfg) {
        const Scenario sc = scenario_arg(scenario, "scenario");
        const sim::Method mt = sim::parse_method(method, "method");
        cfg.validate();
        sim::TrialLog log;
        sim::TrialMetrics metrics;
        {
          py::gil_scoped_release release;
          log = sim::run_trial(sc, mt, seed, cfg);
          metrics = sim::compute_metrics(log, cfg.d_f);
        }
        return trial_dict(log, metrics);
      },
      py::arg("scenario"), py::arg("method") = "spot", py::arg("seed") = 1, py::arg("config") = sim::SimConfig{},
      "One closed-loop trial, as `spot run`. Returns a dict: scenario, method, seed, outcome, end_time, "
      "collision_with, uav_radius, goal, metrics (the keys of `spot run`'s JSON metrics, None for non-finite, plus "
      "outcome) and log (time, position (n, 3), velocity (n, 3), camera_yaw, planner_time, obstacles: list of "
      "{radius, position (n, 2), detected (n,) bool}).");

  m.def(
      "_evaluate_json",
      [](py::object scenarios, py::object methods, int trials, std::uint64_t seed, int jobs, double d_f,
         double recognized_weight, const sim::SimConfig& cfg) {
        sim::EvalOptions o;
        if (scenarios.is_none()) {
          for (const std::string& n : sim::builtin_scenario_names()) o.scenarios.push_back(sim::builtin_scenario(n));
        } else if (py::isinstance<py::str>(scenarios) || py::isinstance<Scenario>(scenarios)) {
          o.scenarios.push_back(scenario_arg(scenarios, "scenarios"));
        } else {
          int k = 0;
          for (const py::handle s : scenarios) o.scenarios.push_back(scenario_arg(s, "scenarios[" + std::to_string(k++) + "]"));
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
          nlohmann::json config;
          config["scenarios"] = nlohmann::json::array();
          for (const Scenario& s : o.scenarios) config["scenarios"].push_back({{"name", s.name}, {"source", s.source}});
          config["methods"] = nlohmann::json::array();
          for (sim::Method mt : o.methods) config["methods"].push_back(sim::to_string(mt));
          config["trials"] = o.trials;
          config["seed"] = o.seed;
          config["d_f"] = o.sim.d_f;
          if (!std::isnan(o.sim.recognized_weight)) config["recognized_weight"] = o.sim.recognized_weight;
          config["shard"] = "0/1";
          const tools::BuildInfo& b = tools::build_info();
          config["build"] = {{"commit", b.commit}, {"dirty", b.dirty}, {"compiler", b.compiler}, {"build_type", b.build_type}};
          std::vector<std::string> scenario_order, method_order;
          for (const Scenario& s : o.scenarios) scenario_order.push_back(s.name);
          for (sim::Method mt : o.methods) method_order.push_back(sim::to_string(mt));
          const sim::Results results = sim::summarize(run.records, config, scenario_order, method_order);
          text = sim::to_json(results).dump();
        }
        return text;
      },
      py::arg("scenarios"), py::arg("methods"), py::arg("trials"), py::arg("seed"), py::arg("jobs"), py::arg("d_f"),
      py::arg("recognized_weight"), py::arg("config"),
      "Runs spot::sim::evaluate and returns to_json(summarize(...)).dump(): use spot.sim.evaluate().");
}

}  // namespace spot::py_bind

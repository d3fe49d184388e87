// Bindings of the kernels of include/spot/: grid geometry, belief (diffusion,
// predict, clearing, recognized raster), visibility, urgency (U_p, U_r),
// region sums, sector yaw, distance transform, the B-spline. Every grid is a
// numpy view (python/src/common.hpp); the GIL is released inside the kernels.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <chrono>
#include <cmath>
#include <mutex>
#include <string>
#include <vector>

#include "python/src/common.hpp"
#include "spot/depth_filter.hpp"
#include "spot/belief.hpp"
#include "spot/camera_yaw.hpp"
#include "spot/distance_field.hpp"
#include "spot/grid.hpp"
#include "spot/recognized_urgency.hpp"
#include "spot/region.hpp"
#include "spot/visible_region.hpp"
#include "spot/trajectory.hpp"
#include "spot/urgency.hpp"
#include "spot/visibility.hpp"

namespace spot::py_bind {

namespace {

using Origin = std::pair<double, double>;
using Rows = py::array_t<double, py::array::c_style | py::array::forcecast>;

const char* const kGridDoc =
    " Grids are float32 numpy arrays of shape (ny, nx) with array[j, i] = cell (i, j) and "
    "contiguous "
    "rows; `origin` is the world (x, y) of cell (0, 0)'s lower-left corner and `resolution` the "
    "cell "
    "side in m.";

// --- records ---------------------------------------------------------------

std::vector<RecognizedObstacle> obstacles_arg(const py::handle& obj, const std::string& name) {
  return records<RecognizedObstacle>(
      obj, name, 2, 9, "2..9: x, y, vx, vy, cov_xx, cov_xy, cov_yy, age_s, radius",
      [](const double* r, int k) {
        RecognizedObstacle o;
        double* f[9] = {&o.x,      &o.y,      &o.vx,    &o.vy,    &o.cov_xx,
                        &o.cov_xy, &o.cov_yy, &o.age_s, &o.radius};
        for (int c = 0; c < k; ++c) *f[c] = r[c];
        return o;
      });
}

std::vector<ObstacleUrgency> obstacle_urgency_arg(const py::handle& obj, const std::string& name) {
  return records<ObstacleUrgency>(obj, name, 3, 3, "3: x, y, value", [](const double* r, int) {
    return ObstacleUrgency{r[0], r[1], r[2]};
  });
}

std::span<const float> ranges_span(const F32Array& a) {
  return {a.data, static_cast<std::size_t>(a.shape[0])};
}

UniformBSpline spline_from(const py::handle& control_points, double knot_span) {
  const Rows a = f64_rows(control_points, "control_points", 3, 3, "3: x, y, z");
  std::vector<Eigen::Vector3d> q;
  for (py::ssize_t r = 0; r < a.shape(0); ++r) q.emplace_back(a.at(r, 0), a.at(r, 1), a.at(r, 2));
  return UniformBSpline(std::move(q), knot_span);
}

py::array_t<double> vec3(const Eigen::Vector3d& v) {
  py::array_t<double> a(3);
  for (int k = 0; k < 3; ++k) a.mutable_at(k) = v[k];
  return a;
}

// position/velocity/... at a scalar t → (3,), at an array of times → (n, 3).
template <class F>
py::object spline_eval(const UniformBSpline& s, const py::object& t, F f) {
  if (s.empty()) throw spot::InvalidArgument("UniformBSpline: empty spline");
  if (py::isinstance<py::float_>(t) || py::isinstance<py::int_>(t))
    return vec3((s.*f)(t.cast<double>()));
  const std::vector<double> ts = f64_vector(t, "t");
  py::array_t<double> out({static_cast<py::ssize_t>(ts.size()), py::ssize_t{3}});
  for (std::size_t k = 0; k < ts.size(); ++k) {
    const Eigen::Vector3d v = (s.*f)(ts[k]);
    for (int c = 0; c < 3; ++c) out.mutable_at(k, c) = v[c];
  }
  return out;
}

py::array_t<double> to_array(const std::vector<double>& v) {
  return py::array_t<double>(v.size(), v.data());
}

py::dict sector_dict(const SectorYawResult& r) {
  py::dict d;
  d["best_yaw"] = r.best_yaw;
  d["best_value"] = r.best_value;
  d["best_window"] = r.best_window;
  d["window_bins"] = r.window_bins;
  d["bin_width"] = r.bin_width;
  d["bins"] = to_array(r.bins);
  d["visible_radius"] = to_array(r.visible_radius);
  d["curve"] = to_array(r.curve);
  std::vector<bool> vis(r.obstacle_visible.begin(), r.obstacle_visible.end());
  py::array_t<bool> v(static_cast<py::ssize_t>(vis.size()));
  for (std::size_t k = 0; k < vis.size(); ++k) v.mutable_at(k) = vis[k];
  d["obstacle_visible"] = v;
  return d;
}

}  // namespace

void bind_kernels(py::module_& m) {
  // --- grid geometry --------------------------------------------------------
  Params<GridGeometry>(m, "GridGeometry",
                       "Geometry of a grid (spot/grid.hpp): origin (m), resolution (m), nx, ny.")
      .rw("origin_x", &GridGeometry::origin_x, "m, world x of the lower-left corner of cell (0, 0)")
      .rw("origin_y", &GridGeometry::origin_y, "m, world y of that corner")
      .rw("resolution", &GridGeometry::resolution, "m, side of a cell")
      .rw("nx", &GridGeometry::nx, "cells along x (row length, numpy shape[1])")
      .rw("ny", &GridGeometry::ny, "cells along y (rows, numpy shape[0])")
      .def("validate", &GridGeometry::validate, "Raises spot.InvalidArgument naming a bad field.")
      .def("cells", &GridGeometry::cells, "nx·ny.")
      .def("contains", &GridGeometry::contains, "Whether cell (i, j) is inside the grid.")
      .def("cell_centre_x", &GridGeometry::cell_centre_x, "World x of the centre of column i.")
      .def("cell_centre_y", &GridGeometry::cell_centre_y, "World y of the centre of row j.")
      .def("cell_x", &GridGeometry::cell_x, "Column holding world x (floor; may be outside).")
      .def("cell_y", &GridGeometry::cell_y, "Row holding world y (floor; may be outside).")
      .def("width", &GridGeometry::width, "nx·resolution, m.")
      .def("height", &GridGeometry::height, "ny·resolution, m.")
      .done();
  m.attr("MAX_GRID_SIDE") = kMaxGridSide;
  m.def("padded_stride", &padded_stride, py::arg("nx"),
        "Row stride (floats) of an owning spot::Grid of width nx.");
  m.def(
      "window_shift_to_centre",
      [](const GridGeometry& g, double x, double y, int hysteresis) {
        const WindowShift s = window_shift_to_centre(g, x, y, hysteresis);
        return std::make_pair(s.di, s.dj);
      },
      py::arg("geometry"), py::arg("x"), py::arg("y"), py::arg("hysteresis_cells") = 0,
      "(di, dj): the whole-cell shift that puts world point (x, y) in the window's centre cell, "
      "(0, 0) while it stays within hysteresis_cells of the centre. New cell (i, j) = old (i + di, "
      "j + dj).");
  m.def(
      "shift_grid",
      [](py::object grid, int di, int dj, float entering, Origin origin, double resolution) {
        GridArg g = grid_arg(grid, "grid", true, origin, resolution);
        {
          py::gil_scoped_release release;
          Grid tmp(g.view.geometry());
          for (int j = 0; j < g.view.ny(); ++j)
            std::copy(g.view.row(j), g.view.row(j) + g.view.nx(), tmp.row(j));
          tmp.shift(WindowShift{di, dj}, entering);
          for (int j = 0; j < g.view.ny(); ++j)
            std::copy(tmp.row(j), tmp.row(j) + g.view.nx(), g.view.row(j));
        }
        return std::make_pair(origin.first + di * resolution, origin.second + dj * resolution);
      },
      py::arg("grid"), py::arg("di"), py::arg("dj"), py::arg("entering_value"), py::kw_only(),
      py::arg("origin") = Origin{0.0, 0.0}, py::arg("resolution") = 0.1,
      (std::string(
           "(G1) Moves the window by whole cells in place (spot::Grid::shift on a copy): new cell "
           "(i, j) = "
           "old (i + di, j + dj), entering cells take entering_value. Returns the new origin.") +
       kGridDoc)
          .c_str());

  // --- parameter structs ----------------------------------------------------
  Params<BeliefParams>(m, "BeliefParams",
                       "Parameters of the belief model (paper Table I, spot/belief.hpp).")
      .rw("sigma_v", &BeliefParams::sigma_v, "m²/s: diffusion covariance σ_v·Δt·I per step (B1)")
      .rw("sigma_a", &BeliefParams::sigma_a, "m²/s²: recognized covariance growth (B4)")
      .rw("dt", &BeliefParams::dt, "s: belief step")
      .rw("prior", &BeliefParams::prior, "P_prior: initial M_p and value outside the window")
      .rw("truncation_sigmas", &BeliefParams::truncation_sigmas,
          "Gaussian kernels cut at this many σ (>= 4)")
      .rw("zero_occupied", &BeliefParams::zero_occupied,
          "M_p = 0 in statically occupied cells (B3)")
      .rw("occupied_threshold", &BeliefParams::occupied_threshold,
          "occupancy value at/above which a cell is occupied")
      .def("validate", &BeliefParams::validate, "Raises spot.InvalidArgument naming a bad field.")
      .done();
  Params<RecognizedObstacle>(
      m, "RecognizedObstacle",
      "A tracked dynamic obstacle (spot/belief.hpp). As an array row: x, y, vx, vy, cov_xx, "
      "cov_xy, cov_yy, age_s, radius (trailing columns may be left out: defaults).")
      .rw("x", &RecognizedObstacle::x, "m")
      .rw("y", &RecognizedObstacle::y, "m")
      .rw("vx", &RecognizedObstacle::vx, "m/s")
      .rw("vy", &RecognizedObstacle::vy, "m/s")
      .rw("cov_xx", &RecognizedObstacle::cov_xx, "m²")
      .rw("cov_xy", &RecognizedObstacle::cov_xy, "m²")
      .rw("cov_yy", &RecognizedObstacle::cov_yy, "m²")
      .rw("age_s", &RecognizedObstacle::age_s, "s since last observed")
      .rw("radius", &RecognizedObstacle::radius, "m, footprint radius")
      .done();
  Params<FovParams>(m, "FovParams", "The camera's horizontal field of view (spot/visibility.hpp).")
      .rw("hfov_deg", &FovParams::hfov_deg, "degrees, in (0, 180)")
      .rw("range_min", &FovParams::range_min, "m, r_min >= 0")
      .rw("range_max", &FovParams::range_max, "m, r_max")
      .def("validate", &FovParams::validate, "Raises spot.InvalidArgument naming a bad field.")
      .done();
  Params<CameraPose2D>(m, "CameraPose2D",
                       "Camera position (m) and world yaw (rad, 0 = +x, CCW) in the plane.")
      .rw("x", &CameraPose2D::x, "m")
      .rw("y", &CameraPose2D::y, "m")
      .rw("yaw", &CameraPose2D::yaw, "rad")
      .done();
  Params<CameraPose3D>(m, "CameraPose3D",
                       "Pose of the depth camera: optical axis horizontal along yaw, at height z.")
      .rw("x", &CameraPose3D::x, "m")
      .rw("y", &CameraPose3D::y, "m")
      .rw("z", &CameraPose3D::z, "m")
      .rw("yaw", &CameraPose3D::yaw, "rad")
      .done();
  Params<DepthIntrinsics>(m, "DepthIntrinsics", "Pinhole intrinsics of a depth image (pixels).")
      .rw("width", &DepthIntrinsics::width, "pixels")
      .rw("height", &DepthIntrinsics::height, "pixels")
      .rw("fx", &DepthIntrinsics::fx, "")
      .rw("fy", &DepthIntrinsics::fy, "")
      .rw("cx", &DepthIntrinsics::cx, "")
      .rw("cy", &DepthIntrinsics::cy, "")
      .def("validate", &DepthIntrinsics::validate,
           "Raises spot.InvalidArgument naming a bad field.")
      .done();
  Params<UrgencyParams>(m, "UrgencyParams",
                        "Parameters of the potential urgency U_p (spot/urgency.hpp).")
      .rw("sigma_v", &UrgencyParams::sigma_v, "m²/s")
      .rw("t_min", &UrgencyParams::t_min, "s")
      .rw("horizon_s", &UrgencyParams::horizon_s, "s")
      .rw("discount_time", &UrgencyParams::discount_time, "s; 0 = off")
      .rw("nodes", &UrgencyParams::nodes, "quadrature nodes; 0 = automatic")
      .rw("cutoff_sigmas", &UrgencyParams::cutoff_sigmas, "k of the cut, [3, 10]")
      .rw("skip_threshold", &UrgencyParams::skip_threshold, "cells with M_p <= this get 0")
      .def("validate", &UrgencyParams::validate, "Raises spot.InvalidArgument naming a bad field.")
      .done();
  Params<AdaptiveQuadratureOptions>(m, "AdaptiveQuadratureOptions",
                                    "Options of the SUNDIALS adaptive quadrature.")
      .rw("rtol", &AdaptiveQuadratureOptions::rtol, "")
      .rw("atol", &AdaptiveQuadratureOptions::atol, "")
      .rw("max_step", &AdaptiveQuadratureOptions::max_step, "0 = automatic")
      .rw("max_steps", &AdaptiveQuadratureOptions::max_steps, "per cell")
      .def("validate", &AdaptiveQuadratureOptions::validate,
           "Raises spot.InvalidArgument naming a bad field.")
      .done();
  Params<RecognizedUrgencyParams>(m, "RecognizedUrgencyParams",
                                  "Parameters of U_r (spot/recognized_urgency.hpp).")
      .rw("sigma_a", &RecognizedUrgencyParams::sigma_a, "m²/s²")
      .rw("lambda_r", &RecognizedUrgencyParams::lambda_r, "weight λ_r")
      .rw("discount_time", &RecognizedUrgencyParams::discount_time, "s")
      .rw("t_min", &RecognizedUrgencyParams::t_min, "s")
      .rw("horizon_s", &RecognizedUrgencyParams::horizon_s, "s")
      .rw("rtol", &RecognizedUrgencyParams::rtol, "")
      .rw("atol", &RecognizedUrgencyParams::atol, "")
      .rw("peak_fraction", &RecognizedUrgencyParams::peak_fraction, "")
      .rw("max_step", &RecognizedUrgencyParams::max_step, "s")
      .def("validate", &RecognizedUrgencyParams::validate,
           "Raises spot.InvalidArgument naming a bad field.")
      .done();
  Params<DiskParams>(m, "DiskParams",
                     "Disk region sums (spot/region.hpp): radius r_s (m), contour points N.")
      .rw("radius", &DiskParams::radius, "m")
      .rw("contour_points", &DiskParams::contour_points, "0 = automatic")
      .def("validate", &DiskParams::validate, "Raises spot.InvalidArgument naming a bad field.")
      .done();
  Params<VisibleRegionParams>(m, "VisibleRegionParams",
                              "The visible region of J_v (spot/visible_region.hpp, R4): range r_s, "
                              "rays K, block side, radial step.")
      .rw("range", &VisibleRegionParams::range, "m")
      .rw("rays", &VisibleRegionParams::rays, "a multiple of 16")
      .rw("cell", &VisibleRegionParams::cell, "m, block side; 0 = one cell")
      .rw("step", &VisibleRegionParams::step, "m; 0 = the block side")
      .def("validate", &VisibleRegionParams::validate,
           "Raises spot.InvalidArgument naming a bad field.")
      .done();
  Params<SectorYawParams>(m, "SectorYawParams",
                          "Parameters of the sector search (spot/camera_yaw.hpp).")
      .rw("fov", &SectorYawParams::fov, "FovParams: hfov sets the window, range_min is r_min")
      .rw("bin_deg", &SectorYawParams::bin_deg, "requested bin width, [0.01, 1] degrees")
      .rw("range", &SectorYawParams::range, "m, sensing radius; 0 = fov.range_max")
      .def("validate", &SectorYawParams::validate,
           "Raises spot.InvalidArgument naming a bad field.")
      .def("bin_count", &SectorYawParams::bin_count, "K")
      .def("bin_width", &SectorYawParams::bin_width, "Δ, rad")
      .def("window_bins", &SectorYawParams::window_bins, "W")
      .def("sensing_range", &SectorYawParams::sensing_range, "r_s, m")
      .done();
  Params<ObstacleUrgency>(
      m, "ObstacleUrgency",
      "A recognized obstacle's urgency U_r^o at (x, y). Array row: x, y, value.")
      .rw("x", &ObstacleUrgency::x, "m")
      .rw("y", &ObstacleUrgency::y, "m")
      .rw("value", &ObstacleUrgency::value, "U_r^o")
      .done();

  // --- B-spline -------------------------------------------------------------
  py::class_<UniformBSpline>(m, "UniformBSpline",
                             "Uniform cubic B-spline in 3-D (T1, spot/trajectory.hpp).")
      .def(py::init(&spline_from), py::arg("control_points"), py::arg("knot_span"),
           "From an (N, 3) array of control points (N >= 4) and the knot span ts (s).")
      .def_property_readonly(
          "control_points",
          [](const UniformBSpline& s) {
            py::array_t<double> a({static_cast<py::ssize_t>(s.size()), py::ssize_t{3}});
            for (int k = 0; k < s.size(); ++k)
              for (int c = 0; c < 3; ++c) a.mutable_at(k, c) = s.control_points()[k][c];
            return a;
          },
          "(N, 3) copy of the control points.")
      .def_property_readonly("knot_span", &UniformBSpline::knot_span, "ts, s")
      .def("duration", &UniformBSpline::duration, "(N − 3)·ts, s")
      .def("__len__", &UniformBSpline::size, "Number of control points N.")
      .def(
          "position",
          [](const UniformBSpline& s, const py::object& t) {
            return spline_eval(s, t, &UniformBSpline::position);
          },
          py::arg("t"),
          "Position at t (clamped to [0, duration]): (3,) for a scalar t, (n, 3) for an array.")
      .def(
          "velocity",
          [](const UniformBSpline& s, const py::object& t) {
            return spline_eval(s, t, &UniformBSpline::velocity);
          },
          py::arg("t"), "Velocity at t, like position().")
      .def(
          "acceleration",
          [](const UniformBSpline& s, const py::object& t) {
            return spline_eval(s, t, &UniformBSpline::acceleration);
          },
          py::arg("t"), "Acceleration at t, like position().")
      .def(
          "jerk",
          [](const UniformBSpline& s, const py::object& t) {
            return spline_eval(s, t, &UniformBSpline::jerk);
          },
          py::arg("t"), "Jerk at t, like position().")
      .def(
          "sample_xy",
          [](const UniformBSpline& s, const py::object& times) {
            const std::vector<double> t = f64_vector(times, "times");
            TrajectorySamples out;
            sample_xy(s, t, out);
            py::dict d;
            d["t"] = to_array(out.t);
            d["x"] = to_array(out.x);
            d["y"] = to_array(out.y);
            d["vx"] = to_array(out.vx);
            d["vy"] = to_array(out.vy);
            return d;
          },
          py::arg("times"), "spot::sample_xy: dict of arrays t, x, y, vx, vy at the given times.");

  // --- belief ---------------------------------------------------------------
  m.def("diffusion_sigma_cells", &diffusion_sigma_cells, py::arg("params"), py::arg("elapsed_s"),
        py::arg("resolution"), "σ of the diffusion kernel in cells: sqrt(σ_v·elapsed)/res (B1).");
  m.def(
      "gaussian_taps",
      [](double sigma, double trunc) { return to_array(gaussian_taps(sigma, trunc)); },
      py::arg("sigma_cells"), py::arg("truncation_sigmas") = 4.0,
      "The 2R+1 normalised taps of (B2), float64.");
  m.def(
      "diffuse_reference",
      [](py::object in, double sigma, float border, double trunc, py::object out) {
        GridArg a = grid_arg(in, "field", false, {0, 0}, 1.0);
        GridArg o = out_grid(out, "out", a.view);
        if (overlaps(a, o))
          value_error("out", "must not overlap field (diffuse_reference is not in place)");
        {
          py::gil_scoped_release release;
          diffuse_reference(a.view, o.view, sigma, border, trunc);
        }
        return o.a.array;
      },
      py::arg("field"), py::arg("sigma_cells"), py::arg("border"),
      py::arg("truncation_sigmas") = 4.0, py::kw_only(), py::arg("out") = py::none(),
      "(B2) out = G_σ * field with `border` outside, in double precision. Returns out (new if not "
      "given).");
  py::class_<Guarded<GaussianDiffusion>>(
      m, "GaussianDiffusion", "The fast in-place diffusion with its scratch buffers (reuse it).")
      .def(py::init<>())
      .def(py::init<int, int, double, double>(), py::arg("max_nx"), py::arg("max_ny"),
           py::arg("max_sigma_cells") = 8.0, py::arg("truncation_sigmas") = 4.0,
           "Reserves scratch for grids up to max_nx × max_ny.")
      .def(
          "apply",
          [](Guarded<GaussianDiffusion>& d, py::object field, double sigma, float border,
             double trunc) {
            GridArg a = grid_arg(field, "field", true, {0, 0}, 1.0);
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(d.mutex);
            d.value.apply(a.view, sigma, border, trunc);
          },
          py::arg("field"), py::arg("sigma_cells"), py::arg("border"),
          py::arg("truncation_sigmas") = 4.0,
          "field ← G_σ * field in place (float32 array (ny, nx), written in place). Tolerance vs "
          "diffuse_reference: 1e-5.");
  m.def(
      "predict_potential_belief",
      [](py::object mp, const BeliefParams& p, double elapsed, Guarded<GaussianDiffusion>& d,
         Origin origin, double res) {
        GridArg a = grid_arg(mp, "potential_belief", true, origin, res);
        py::gil_scoped_release release;
        std::lock_guard<std::mutex> lock(d.mutex);
        predict_potential_belief(a.view, p, elapsed, d.value);
      },
      py::arg("potential_belief"), py::arg("params"), py::arg("elapsed_s"), py::arg("diffusion"),
      py::kw_only(), py::arg("origin") = Origin{0.0, 0.0}, py::arg("resolution") = 0.1,
      (std::string("(B1, B2) M_p ← G * M_p in place, P_prior outside the window.") + kGridDoc)
          .c_str());
  m.def(
      "clear_occupied",
      [](py::object mp, py::object occ, const BeliefParams& p) {
        GridArg a = grid_arg(mp, "potential_belief", true, {0, 0}, 1.0);
        GridArg b = grid_arg(occ, "occupancy", false, {0, 0}, 1.0);
        require_same_shape(a, "potential_belief", b, "occupancy");
        py::gil_scoped_release release;
        clear_occupied(a.view, b.view, p);
      },
      py::arg("potential_belief"), py::arg("occupancy"), py::arg("params"),
      "(B3) M_p ← 0 in place where occupancy >= params.occupied_threshold (if "
      "params.zero_occupied).");
  m.def(
      "validate_obstacles",
      [](py::object obs) { validate_obstacles(obstacles_arg(obs, "obstacles")); },
      py::arg("obstacles"),
      "Raises spot.InvalidArgument naming obstacles[k].field for an invalid obstacle.");
  for (const bool reference : {false, true}) {
    m.def(
        reference ? "rasterize_recognized_reference" : "rasterize_recognized",
        [reference](py::object obs, const BeliefParams& p, py::object out, py::object shape,
                    Origin origin, double res) {
          const std::vector<RecognizedObstacle> o = obstacles_arg(obs, "obstacles");
          if (out.is_none()) {
            if (shape.is_none())
              type_error("out", "give out= (an array written in place) or shape=(ny, nx)");
            const auto s = cast_arg<std::pair<int, int>>(shape, "shape", "a pair (ny, nx)");
            if (s.first < 0 || s.second < 0) value_error("shape", "must be >= 0");
            out = new_grid(s.first, s.second);
          }
          GridArg a = grid_arg(out, "out", true, origin, res);
          {
            py::gil_scoped_release release;
            if (reference)
              rasterize_recognized_reference(a.view, o, p);
            else
              rasterize_recognized(a.view, o, p);
          }
          return a.a.array;
        },
        py::arg("obstacles"), py::arg("params"), py::kw_only(), py::arg("out") = py::none(),
        py::arg("shape") = py::none(), py::arg("origin") = Origin{0.0, 0.0},
        py::arg("resolution") = 0.1,
        (std::string(reference ? "(B4) reference raster (double, every cell × obstacle). "
                               : "(B4) M_r = Σ_o N(x; p_o, Σ_o), the fast raster. ") +
         "Overwrites out (or a new (ny, nx) array for shape=). obstacles: list of "
         "RecognizedObstacle or an (n, 2..9) "
         "array. Returns the raster." +
         kGridDoc)
            .c_str());
  }

  // --- visibility -----------------------------------------------------------
  m.attr("MAX_AZIMUTH_BINS") = kMaxAzimuthBins;
  for (const bool reference : {false, true}) {
    m.def(
        reference ? "depth_to_azimuth_returns_reference" : "depth_to_azimuth_returns",
        [reference](py::object depth, const DepthIntrinsics& intr, const CameraPose3D& pose,
                    double z_min, double z_max, const FovParams& fov, py::object bins,
                    py::object out) {
          F32Array d = f32_array(depth, "depth", 2, false);
          if (d.shape[0] != intr.height || d.shape[1] != intr.width)
            value_error("depth",
                        "shape (" + std::to_string(d.shape[0]) + ", " + std::to_string(d.shape[1]) +
                            ") must be (intrinsics.height, intrinsics.width) = (" +
                            std::to_string(intr.height) + ", " + std::to_string(intr.width) + ")");
          if (out.is_none()) {
            if (bins.is_none())
              type_error("out", "give out= (a float32 array of the bins) or bins=n");
            const int n = cast_arg<int>(bins, "bins", "an int");
            if (n < 1 || n > kMaxAzimuthBins)
              value_error("bins", "must be in [1, " + std::to_string(kMaxAzimuthBins) + "]");
            out = py::array_t<float>(n);
          }
          F32Array r = f32_array(out, "out", 1, true);
          {
            py::gil_scoped_release release;
            const std::span<float> s(r.data, static_cast<std::size_t>(r.shape[0]));
            if (reference)
              depth_to_azimuth_returns_reference(d.data, static_cast<int>(d.row_stride), intr, pose,
                                                 z_min, z_max, fov, s);
            else
              depth_to_azimuth_returns(d.data, static_cast<int>(d.row_stride), intr, pose, z_min,
                                       z_max, fov, s);
          }
          return r.array;
        },
        py::arg("depth"), py::arg("intrinsics"), py::arg("pose"), py::arg("z_min"),
        py::arg("z_max"), py::arg("fov"), py::kw_only(), py::arg("bins") = py::none(),
        py::arg("out") = py::none(),
        "(V1) Per-azimuth returns (float32, +inf = no hit) of a depth image (float32 (height, "
        "width), z-depth in m). "
        "Give the number of bins or out= (1-D float32, written in place).");
  }
  // (M0) the depth pre-filter: noise test and window median.
  py::class_<DepthNoiseEstimate>(m, "DepthNoiseEstimate",
                                 "The depth filter's noise test (spot/depth_filter.hpp, M0).")
      .def_readonly("samples", &DepthNoiseEstimate::samples)
      .def_readonly("above", &DepthNoiseEstimate::above)
      .def_readonly("noisy", &DepthNoiseEstimate::noisy)
      .def("__repr__", [](const DepthNoiseEstimate& e) {
        return "DepthNoiseEstimate(samples=" + std::to_string(e.samples) +
               ", above=" + std::to_string(e.above) + ", noisy=" + (e.noisy ? "True" : "False") +
               ")";
      });
  for (const bool reference : {false, true}) {
    m.def(
        reference ? "depth_noise_test_reference" : "depth_noise_test",
        [reference](py::object depth, py::object params_arg) {
          // (DepthFilterParams is bound after the kernels: no typed default.)
          const DepthFilterParams params =
              params_arg.is_none() ? DepthFilterParams{} : params_arg.cast<DepthFilterParams>();
          F32Array d = f32_array(depth, "depth", 2, false);
          py::gil_scoped_release release;
          const int h = static_cast<int>(d.shape[0]), w = static_cast<int>(d.shape[1]);
          return reference ? depth_noise_test_reference(d.data, static_cast<int>(d.row_stride), w,
                                                        h, params)
                           : depth_noise_test(d.data, static_cast<int>(d.row_stride), w, h, params);
        },
        py::arg("depth"), py::arg("params") = py::none(),
        "(M0) Whether a depth image (float32 (height, width), z-depth in m) is noisy: the counts "
        "of samples whose two second differences both exceed the threshold's slope.");
    m.def(
        reference ? "depth_median_reference" : "depth_median",
        [reference](py::object depth, int radius) {
          F32Array d = f32_array(depth, "depth", 2, false);
          const auto h = d.shape[0], w = d.shape[1];
          py::array_t<float> out({h, w});
          float* o = out.mutable_data();
          {
            py::gil_scoped_release release;
            if (reference)
              depth_median_reference(d.data, static_cast<int>(d.row_stride), static_cast<int>(w),
                                     static_cast<int>(h), radius, o, static_cast<int>(w));
            else
              depth_median(d.data, static_cast<int>(d.row_stride), static_cast<int>(w),
                           static_cast<int>(h), radius, o, static_cast<int>(w));
          }
          return out;
        },
        py::arg("depth"), py::arg("radius") = 2,
        "(M0) The lower median of the returns in each (2r+1)² window of a depth image "
        "(float32 (height, width)); non-returns (0, negative, NaN, ±inf) pass unchanged. "
        "Returns a new array.");
  }

  using VisFn = void (*)(GridView, const CameraPose2D&, const FovParams&, AzimuthReturns);
  const struct {
    const char* name;
    VisFn fn;
    const char* grid;
    const char* doc;
  } vis[] = {
      {"mark_visible", &mark_visible, "mask",
       "(V2) mask ← 1 on visible cells, unchanged elsewhere (in place)."},
      {"mark_visible_reference", &mark_visible_reference, "mask",
       "(V2) reference: tests every cell."},
      {"clear_visible", &clear_visible, "potential_belief",
       "(V3) M_p ← 0 on visible cells (in place)."},
      {"clear_visible_reference", &clear_visible_reference, "potential_belief", "(V3) reference."},
  };
  for (const auto& v : vis) {
    const std::string gname = v.grid;
    m.def(
        v.name,
        [fn = v.fn, gname](py::object grid, const CameraPose2D& cam, const FovParams& fov,
                           py::object ranges, Origin origin, double res) {
          GridArg g = grid_arg(grid, gname, true, origin, res);
          F32Array r = f32_array(ranges, "ranges", 1, false);
          py::gil_scoped_release release;
          fn(g.view, cam, fov, ranges_span(r));
        },
        py::arg(v.grid), py::arg("camera"), py::arg("fov"), py::arg("ranges"), py::kw_only(),
        py::arg("origin") = Origin{0.0, 0.0}, py::arg("resolution") = 0.1,
        (std::string(v.doc) + " ranges: 1-D float32 per-azimuth returns (V1)." + kGridDoc).c_str());
  }
  m.def(
      "visible_spans",
      [](const GridGeometry& g, const CameraPose2D& cam, const FovParams& fov, py::object ranges) {
        F32Array r = f32_array(ranges, "ranges", 1, false);
        std::vector<VisibleSpan> spans;
        {
          py::gil_scoped_release release;
          visible_spans(g, cam, fov, ranges_span(r), spans);
        }
        py::array_t<std::int32_t> a({static_cast<py::ssize_t>(spans.size()), py::ssize_t{3}});
        for (std::size_t k = 0; k < spans.size(); ++k) {
          a.mutable_at(k, 0) = spans[k].row;
          a.mutable_at(k, 1) = spans[k].begin;
          a.mutable_at(k, 2) = spans[k].end;
        }
        return a;
      },
      py::arg("geometry"), py::arg("camera"), py::arg("fov"), py::arg("ranges"),
      "The visible cells of (V2) as an (n, 3) int32 array of row, begin, end (cells "
      "begin..end−1).");

  // --- urgency U_p ----------------------------------------------------------
  m.def("urgency_horizon", &urgency_horizon, py::arg("trajectory"), py::arg("params"),
        "T = min(horizon_s, duration).");
  m.def(
      "urgency_nodes",
      [](const UniformBSpline& s, const UrgencyParams& p) {
        UrgencyNodes n;
        urgency_nodes(s, p, n);
        return std::make_pair(to_array(n.t), to_array(n.weight));
      },
      py::arg("trajectory"), py::arg("params"),
      "(U3) quadrature nodes: (t, weight) float64 arrays.");
  py::class_<Guarded<PotentialUrgency>>(m, "PotentialUrgency",
                                        "Workspace of potential_urgency (reuse it).")
      .def(py::init<>(), "An empty workspace; the first call sizes it.")
      .def_property_readonly(
          "nodes",
          [](Guarded<PotentialUrgency>& w) {
            const auto lock = lock_released(w.mutex);
            return std::make_pair(to_array(w.value.nodes().t), to_array(w.value.nodes().weight));
          },
          "(t, weight) of the last call.")
      .def_property_readonly(
          "stats",
          [](Guarded<PotentialUrgency>& w) {
            const auto lock = lock_released(w.mutex);
            const PotentialUrgencyStats& s = w.value.stats();
            py::dict d;
            d["nodes"] = s.nodes;
            d["cells"] = s.cells;
            d["cells_evaluated"] = s.cells_evaluated;
            d["cell_node_evaluations"] = s.cell_node_evaluations;
            d["skipped_fraction"] = s.skipped_fraction();
            return d;
          },
          "Statistics of the last call, as a dict.");
  m.def(
      "potential_urgency",
      [](py::object mp, const UniformBSpline& s, const UrgencyParams& p, py::object out,
         py::object workspace, Origin origin, double res) {
        GridArg a = grid_arg(mp, "potential_belief", false, origin, res);
        GridArg o = out_grid(out, "out", a.view);
        if (overlaps(a, o) && !same_grid(a, o))
          value_error("out", "must be potential_belief itself or not overlap it");
        py::object ws = workspace.is_none() ? py::cast(new Guarded<PotentialUrgency>(),
                                                       py::return_value_policy::take_ownership)
                                            : workspace;
        if (!py::isinstance<Guarded<PotentialUrgency>>(ws))
          type_error("workspace", "expected spot.PotentialUrgency, got " + describe(ws));
        auto& w = ws.cast<Guarded<PotentialUrgency>&>();
        {
          py::gil_scoped_release release;
          std::lock_guard<std::mutex> lock(w.mutex);
          potential_urgency(a.view, s, p, o.view, w.value);
        }
        return o.a.array;
      },
      py::arg("potential_belief"), py::arg("trajectory"), py::arg("params"), py::kw_only(),
      py::arg("out") = py::none(), py::arg("workspace") = py::none(),
      py::arg("origin") = Origin{0.0, 0.0}, py::arg("resolution") = 0.1,
      (std::string(
           "(U1–U3) U_p map, fast float32 kernel. out may be potential_belief itself (in place) or "
           "None "
           "(new array). Pass a PotentialUrgency workspace to reuse buffers. Returns out.") +
       kGridDoc)
          .c_str());
  m.def(
      "potential_urgency_reference",
      [](py::object mp, const UniformBSpline& s, const UrgencyParams& p, py::object out,
         Origin origin, double res) {
        GridArg a = grid_arg(mp, "potential_belief", false, origin, res);
        GridArg o = out_grid(out, "out", a.view);
        if (overlaps(a, o) && !same_grid(a, o))
          value_error("out", "must be potential_belief itself or not overlap it");
        {
          py::gil_scoped_release release;
          potential_urgency_reference(a.view, s, p, o.view);
        }
        return o.a.array;
      },
      py::arg("potential_belief"), py::arg("trajectory"), py::arg("params"), py::kw_only(),
      py::arg("out") = py::none(), py::arg("origin") = Origin{0.0, 0.0},
      py::arg("resolution") = 0.1,
      "The definition of the discretisation of U_p (scalar, double). Returns out.");
  m.def(
      "potential_urgency_adaptive",
      [](py::object mp, const UniformBSpline& s, const UrgencyParams& p,
         const AdaptiveQuadratureOptions& opt, py::object out, Origin origin, double res) {
        GridArg a = grid_arg(mp, "potential_belief", false, origin, res);
        GridArg o = out_grid(out, "out", a.view);
        if (overlaps(a, o) && !same_grid(a, o))
          value_error("out", "must be potential_belief itself or not overlap it");
        {
          py::gil_scoped_release release;
          potential_urgency_adaptive(a.view, s, p, o.view, opt);
        }
        return o.a.array;
      },
      py::arg("potential_belief"), py::arg("trajectory"), py::arg("params"),
      py::arg("options") = AdaptiveQuadratureOptions{}, py::kw_only(), py::arg("out") = py::none(),
      py::arg("origin") = Origin{0.0, 0.0}, py::arg("resolution") = 0.1,
      "U_p by SUNDIALS adaptive quadrature per cell (the accuracy reference; slow). Returns out.");
  m.def(
      "potential_urgency_integral_adaptive",
      [](double x, double y, const UniformBSpline& s, const UrgencyParams& p,
         const AdaptiveQuadratureOptions& o) {
        py::gil_scoped_release release;
        return potential_urgency_integral_adaptive(x, y, s, p, o);
      },
      py::arg("x"), py::arg("y"), py::arg("trajectory"), py::arg("params"),
      py::arg("options") = AdaptiveQuadratureOptions{},
      "The time integral of U1 at one point (without M_p).");

  // --- urgency U_r ----------------------------------------------------------
  m.def(
      "validate_recognized_urgency",
      [](const UniformBSpline& s, py::object obs, const RecognizedUrgencyParams& p) {
        return validate_recognized_urgency(s, obstacles_arg(obs, "obstacles"), p);
      },
      py::arg("trajectory"), py::arg("obstacles"), py::arg("params"),
      "Validates U_r inputs (spot.InvalidArgument naming the field); returns T.");
  m.def(
      "recognized_urgency_reference",
      [](const UniformBSpline& s, const RecognizedObstacle& o, const RecognizedUrgencyParams& p) {
        py::gil_scoped_release release;
        return recognized_urgency_reference(s, o, p);
      },
      py::arg("trajectory"), py::arg("obstacle"), py::arg("params") = RecognizedUrgencyParams{},
      "(U4–U6) U_r^o of one obstacle by adaptive G7K15 in long double (the reference).");
  py::class_<Guarded<RecognizedUrgency>>(
      m, "RecognizedUrgency", "U_r with SUNDIALS ARKODE; holds the solver memory (reuse it).")
      .def(py::init<>(), "Creates the solver memory (once).")
      .def(
          "evaluate",
          [](Guarded<RecognizedUrgency>& r, const UniformBSpline& s, py::object obs,
             const RecognizedUrgencyParams& p) {
            const std::vector<RecognizedObstacle> o = obstacles_arg(obs, "obstacles");
            std::vector<double> out(o.size());
            {
              py::gil_scoped_release release;
              std::lock_guard<std::mutex> lock(r.mutex);
              r.value.evaluate(s, o, p, out);
            }
            return to_array(out);
          },
          py::arg("trajectory"), py::arg("obstacles"),
          py::arg("params") = RecognizedUrgencyParams{},
          "U_r of each obstacle (list of RecognizedObstacle or (n, 2..9) array) → float64 array.")
      .def_property_readonly(
          "last_stats",
          [](Guarded<RecognizedUrgency>& r) {
            const auto lock = lock_released(r.mutex);
            const RecognizedUrgencyStats& s = r.value.last_stats();
            py::dict d;
            d["steps"] = s.steps;
            d["error_test_failures"] = s.error_test_failures;
            d["rhs_evaluations"] = s.rhs_evaluations;
            d["breakpoints"] = s.breakpoints;
            d["close_approaches"] = s.close_approaches;
            d["fallbacks"] = s.fallbacks;
            return d;
          },
          "Integrator work of the last evaluate call.");

  // --- region sums ----------------------------------------------------------
  m.def("disk_contour_points", &disk_contour_points, py::arg("params"), py::arg("resolution"),
        "N of (R2).");
  m.def("disk_bands_per_row", &disk_bands_per_row, py::arg("params"), py::arg("resolution"),
        "m of (R1).");
  m.def(
      "disk_value_reference",
      [](py::object u, double cx, double cy, double radius, Origin origin, double res) {
        GridArg a = grid_arg(u, "urgency", false, origin, res);
        py::gil_scoped_release release;
        return disk_value_reference(a.view, cx, cy, radius);
      },
      py::arg("urgency"), py::arg("cx"), py::arg("cy"), py::arg("radius"), py::kw_only(),
      py::arg("origin") = Origin{0.0, 0.0}, py::arg("resolution") = 0.1,
      "Exact Σ U·area(cell ∩ disk) in double (the reference of (R1)).");
  m.def(
      "contour_gradient_reference",
      [](py::object u, double cx, double cy, const DiskParams& p, Origin origin, double res) {
        GridArg a = grid_arg(u, "urgency", false, origin, res);
        py::gil_scoped_release release;
        const auto g = contour_gradient_reference(a.view, cx, cy, p);
        return std::make_pair(g[0], g[1]);
      },
      py::arg("urgency"), py::arg("cx"), py::arg("cy"), py::arg("params"), py::kw_only(),
      py::arg("origin") = Origin{0.0, 0.0}, py::arg("resolution") = 0.1,
      "(R2) in double: (gx, gy).");
  py::class_<Guarded<DiskIntegrator>>(
      m, "DiskIntegrator", "Disk sums (R1) and contour gradients (R2) over a copied field.")
      .def(py::init<>(), "An integrator without a field: call set_field() first.")
      .def(
          "set_field",
          [](Guarded<DiskIntegrator>& d, py::object u, const DiskParams& p, Origin origin,
             double res) {
            GridArg a = grid_arg(u, "urgency", false, origin, res);
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(d.mutex);
            d.value.set_field(a.view, p);
          },
          py::arg("urgency"), py::arg("params") = DiskParams{}, py::kw_only(),
          py::arg("origin") = Origin{0.0, 0.0}, py::arg("resolution") = 0.1,
          "Copies the field (the array may change afterwards) and builds prefix sums.")
      .def(
          "has_field",
          [](Guarded<DiskIntegrator>& d) {
            const auto l = lock_released(d.mutex);
            return d.value.has_field();
          },
          "Whether set_field() was called.")
      .def(
          "disk_value",
          [](Guarded<DiskIntegrator>& d, double cx, double cy) {
            const auto lock = lock_released(d.mutex);
            return d.value.disk_value(cx, cy);
          },
          py::arg("cx"), py::arg("cy"), "(R1) at centre (cx, cy), m²·[U].")
      .def(
          "contour_gradient",
          [](Guarded<DiskIntegrator>& d, double cx, double cy) {
            const auto lock = lock_released(d.mutex);
            const auto g = d.value.contour_gradient(cx, cy);
            return std::make_pair(g[0], g[1]);
          },
          py::arg("cx"), py::arg("cy"), "(R2) (gx, gy) at centre (cx, cy).")
      .def(
          "evaluate",
          [](Guarded<DiskIntegrator>& d, py::object centres) {
            const Rows c = f64_rows(centres, "centres", 2, 2, "2: x, y");
            std::vector<std::array<double, 2>> pts(static_cast<std::size_t>(c.shape(0)));
            for (std::size_t k = 0; k < pts.size(); ++k) pts[k] = {c.at(k, 0), c.at(k, 1)};
            py::array_t<double> values(static_cast<py::ssize_t>(pts.size()));
            py::array_t<double> grads({static_cast<py::ssize_t>(pts.size()), py::ssize_t{2}});
            double* v = values.mutable_data();
            auto* g = reinterpret_cast<std::array<double, 2>*>(grads.mutable_data());
            {
              py::gil_scoped_release release;
              std::lock_guard<std::mutex> lock(d.mutex);
              d.value.evaluate(pts, std::span<double>(v, pts.size()),
                               std::span<std::array<double, 2>>(g, pts.size()));
            }
            return std::make_pair(values, grads);
          },
          py::arg("centres"),
          "(R1) and (R2) at an (n, 2) array of centres → (values (n,), gradients (n, 2)).");

  // --- sector yaw -----------------------------------------------------------
  py::class_<Guarded<OcclusionScene>>(m, "OcclusionScene",
                                      "The static map as an Embree scene (sector_yaw).")
      .def(py::init<>(), "An empty scene (Embree device created once); call update().")
      .def(
          "update",
          [](Guarded<OcclusionScene>& s, py::object occ, float threshold, Origin origin,
             double res) {
            GridArg a = grid_arg(occ, "occupancy", false, origin, res);
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(s.mutex);
            return s.value.update(a.view, threshold);
          },
          py::arg("occupancy"), py::arg("occupied_threshold") = 0.5f, py::kw_only(),
          py::arg("origin") = Origin{0.0, 0.0}, py::arg("resolution") = 0.1,
          "Rebuilds the scene from an occupancy grid when the occupied set changed; returns "
          "whether it rebuilt.")
      .def(
          "cast_rays",
          [](Guarded<OcclusionScene>& s, double x, double y, py::object dx, py::object dy,
             double max_distance) {
            const std::vector<double> a = f64_vector(dx, "dir_x"), b = f64_vector(dy, "dir_y");
            if (a.size() != b.size()) value_error("dir_y", "must have the size of dir_x");
            std::vector<double> out(a.size());
            {
              py::gil_scoped_release release;
              std::lock_guard<std::mutex> lock(s.mutex);
              s.value.cast_rays(x, y, a, b, max_distance, out);
            }
            return to_array(out);
          },
          py::arg("x"), py::arg("y"), py::arg("dir_x"), py::arg("dir_y"), py::arg("max_distance"),
          "Distance to the first box face along each unit direction (capped at max_distance).")
      .def(
          "rebuild_count",
          [](Guarded<OcclusionScene>& s) {
            const auto l = lock_released(s.mutex);
            return s.value.rebuild_count();
          },
          "BVH rebuilds so far.");
  py::class_<Guarded<SectorYawResult>>(
      m, "SectorYawResult", "Result and workspace of the sector kernels (reuse it across calls).")
      .def(py::init<>(), "An empty result; the first sector_yaw call sizes it.")
      .def(
          "to_dict",
          [](Guarded<SectorYawResult>& r) {
            const auto l = lock_released(r.mutex);
            return sector_dict(r.value);
          },
          "best_yaw, best_value, best_window, window_bins, bin_width, bins, visible_radius, curve, "
          "obstacle_visible.")
      .def_property_readonly(
          "best_yaw", [](Guarded<SectorYawResult>& r) { return r.value.best_yaw; }, "θ*, rad")
      .def_property_readonly(
          "best_value", [](Guarded<SectorYawResult>& r) { return r.value.best_value; },
          "the sector urgency at θ*");
  m.def(
      "sector_yaw",
      [](Guarded<OcclusionScene>& scene, py::object u, py::object obs, const CameraPose2D& cam,
         const SectorYawParams& p, py::object result, Origin origin, double res) {
        GridArg a = grid_arg(u, "urgency", false, origin, res);
        const std::vector<ObstacleUrgency> o = obstacle_urgency_arg(obs, "obstacles");
        py::object r = result.is_none() ? py::cast(new Guarded<SectorYawResult>(),
                                                   py::return_value_policy::take_ownership)
                                        : result;
        if (!py::isinstance<Guarded<SectorYawResult>>(r))
          type_error("result", "expected spot.SectorYawResult, got " + describe(r));
        auto& g = r.cast<Guarded<SectorYawResult>&>();
        {
          py::gil_scoped_release release;
          std::scoped_lock lock(scene.mutex, g.mutex);
          sector_yaw(scene.value, a.view, o, cam, p, g.value);
        }
        const auto lock = lock_released(g.mutex);
        return sector_dict(g.value);
      },
      py::arg("scene"), py::arg("urgency"), py::arg("obstacles"), py::arg("camera"),
      py::arg("params"), py::kw_only(), py::arg("result") = py::none(),
      py::arg("origin") = Origin{0.0, 0.0}, py::arg("resolution") = 0.1,
      "(Y1–Y5) the fast sector search: θ* and the sector curve as a dict. obstacles: list of "
      "ObstacleUrgency or an "
      "(n, 3) array (may be empty: []). Pass result= to reuse buffers.");
  for (const bool fan : {false, true}) {
    m.def(
        fan ? "sector_yaw_fan_reference" : "sector_yaw_reference",
        [fan](py::object occ, float threshold, py::object u, py::object obs,
              const CameraPose2D& cam, const SectorYawParams& p, Origin origin, double res) {
          GridArg a = grid_arg(occ, "occupancy", false, origin, res);
          GridArg b = grid_arg(u, "urgency", false, origin, res);
          require_same_shape(a, "occupancy", b, "urgency");
          const std::vector<ObstacleUrgency> o = obstacle_urgency_arg(obs, "obstacles");
          SectorYawResult r;
          {
            py::gil_scoped_release release;
            if (fan)
              sector_yaw_fan_reference(a.view, threshold, b.view, o, cam, p, r);
            else
              sector_yaw_reference(a.view, threshold, b.view, o, cam, p, r);
          }
          return sector_dict(r);
        },
        py::arg("occupancy"), py::arg("occupied_threshold"), py::arg("urgency"),
        py::arg("obstacles"), py::arg("camera"), py::arg("params"), py::kw_only(),
        py::arg("origin") = Origin{0.0, 0.0}, py::arg("resolution") = 0.1,
        fan ? "Reference with the fast path's one-ray-per-bin visibility (double, brute force)."
            : "Reference with per-cell line of sight by grid ray marching (the SPEC definition).");
  }

  // --- distance transform ---------------------------------------------------
  py::class_<Guarded<DistanceTransformWorkspace>>(m, "DistanceTransformWorkspace",
                                                  "Buffers of distance_transform (reuse it).")
      .def(py::init<>(), "Empty buffers; the first call sizes them.");
  using DtFn = void (*)(ConstGridView, GridView, DistanceTransformWorkspace&);
  using DtRef = void (*)(ConstGridView, GridView);
  const struct {
    const char* name;
    DtFn fast;
    DtRef ref;
    const char* doc;
  } dts[] = {
      {"distance_transform", &distance_transform, nullptr,
       "(D1) exact Euclidean distance (m) to the nearest occupied cell (>= 0.5), capped at 1e4."},
      {"signed_distance_transform", &signed_distance_transform, nullptr,
       "(D2) signed distance (m): negative inside obstacles."},
      {"distance_transform_reference", nullptr, &distance_transform_reference, "(D1) reference."},
      {"signed_distance_transform_reference", nullptr, &signed_distance_transform_reference,
       "(D2) reference."},
  };
  for (const auto& d : dts) {
    m.def(
        d.name,
        [fast = d.fast, ref = d.ref](py::object occ, py::object out, py::object workspace,
                                     Origin origin, double res) {
          GridArg a = grid_arg(occ, "occupied", false, origin, res);
          GridArg o = out_grid(out, "out", a.view);
          if (overlaps(a, o)) value_error("out", "must not overlap the input array");
          if (fast) {
            py::object ws = workspace.is_none()
                                ? py::cast(new Guarded<DistanceTransformWorkspace>(),
                                           py::return_value_policy::take_ownership)
                                : workspace;
            if (!py::isinstance<Guarded<DistanceTransformWorkspace>>(ws))
              type_error("workspace",
                         "expected spot.DistanceTransformWorkspace, got " + describe(ws));
            auto& w = ws.cast<Guarded<DistanceTransformWorkspace>&>();
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(w.mutex);
            fast(a.view, o.view, w.value);
          } else {
            py::gil_scoped_release release;
            ref(a.view, o.view);
          }
          return o.a.array;
        },
        py::arg("occupied"), py::kw_only(), py::arg("out") = py::none(),
        py::arg("workspace") = py::none(), py::arg("origin") = Origin{0.0, 0.0},
        py::arg("resolution") = 0.1,
        (std::string(d.doc) + " Returns out (new if not given)." + kGridDoc).c_str());
  }
  py::class_<Guarded<DistanceField>>(m, "DistanceField",
                                     "A distance field with bilinear queries (D3).")
      .def(py::init<>(), "An empty field: call compute() first.")
      .def(
          "compute",
          [](Guarded<DistanceField>& f, py::object occ, bool is_signed, Origin origin, double res) {
            GridArg a = grid_arg(occ, "occupied", false, origin, res);
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(f.mutex);
            f.value.compute(a.view, is_signed);
          },
          py::arg("occupied"), py::arg("signed_distance") = true, py::kw_only(),
          py::arg("origin") = Origin{0.0, 0.0}, py::arg("resolution") = 0.1,
          "Recomputes the field from an occupancy grid (>= 0.5 occupied).")
      .def(
          "distance",
          [](Guarded<DistanceField>& f, double x, double y) {
            const auto lock = lock_released(f.mutex);
            return f.value.distance(x, y);
          },
          py::arg("x"), py::arg("y"), "(D3) bilinear distance at world (x, y), m.")
      .def(
          "distance_gradient",
          [](Guarded<DistanceField>& f, double x, double y) {
            const auto lock = lock_released(f.mutex);
            double gx = 0, gy = 0;
            const double d = f.value.distance_gradient(x, y, &gx, &gy);
            return py::make_tuple(d, gx, gy);
          },
          py::arg("x"), py::arg("y"), "(D3) (distance, gx, gy) at world (x, y).")
      .def(
          "array",
          [](Guarded<DistanceField>& f) {
            const auto lock = lock_released(f.mutex);
            return copy_grid(f.value.view());
          },
          "Copy of the cell-centre distances, (ny, nx) float32.")
      .def_property_readonly(
          "geometry", [](Guarded<DistanceField>& f) { return f.value.geometry(); },
          "GridGeometry of the last compute().");

  // --- binding overhead probe (python/bench_bindings.py) ---------------------
  m.def(
      "_time_clear_visible_cpp",
      [](py::object grid, const CameraPose2D& cam, const FovParams& fov, py::object ranges,
         int repeats, Origin origin, double res) {
        GridArg g = grid_arg(grid, "grid", true, origin, res);
        F32Array r = f32_array(ranges, "ranges", 1, false);
        py::gil_scoped_release release;
        const auto t0 = std::chrono::steady_clock::now();
        for (int k = 0; k < repeats; ++k) clear_visible(g.view, cam, fov, ranges_span(r));
        const auto t1 = std::chrono::steady_clock::now();
        return std::chrono::duration<double>(t1 - t0).count() / std::max(1, repeats);
      },
      py::arg("grid"), py::arg("camera"), py::arg("fov"), py::arg("ranges"), py::arg("repeats"),
      py::kw_only(), py::arg("origin") = Origin{0.0, 0.0}, py::arg("resolution") = 0.1,
      "Benchmark helper: mean seconds of clear_visible called `repeats` times from C++ (no Python "
      "in the loop).");
}

}  // namespace spot::py_bind

// The planner loop (include/spot/planner.hpp, docs/model.md §5): glue
// between the kernels, every buffer allocated at construction.
#include "spot/planner.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <string>

#include "spot/distance_field.hpp"
#include "spot/error.hpp"

namespace spot {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double wrap_angle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a < 0) a += 2.0 * M_PI;
  return a - M_PI;
}

constexpr int kMaxControlPoints = 64;
constexpr int kWindowHysteresisCells = 10;  // re-centre only after 1 m of drift

}  // namespace

const char* to_string(CameraPolicy policy) {
  switch (policy) {
    case CameraPolicy::sector_urgency: return "sector_urgency";
    case CameraPolicy::trajectory_ahead: return "trajectory_ahead";
    case CameraPolicy::external: return "external";
  }
  return "unknown";
}

const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::replanned: return "replanned";
    case PlanStatus::kept_previous: return "kept_previous";
    case PlanStatus::braking: return "braking";
    case PlanStatus::evasive: return "evasive";
    case PlanStatus::replanned_partial: return "replanned_partial";
    case PlanStatus::no_replan: return "no_replan";
    case PlanStatus::at_goal: return "at_goal";
  }
  return "unknown";
}

int PlannerParams::window_cells() const {
  return static_cast<int>(std::lround(window_size / resolution));
}

void PlannerParams::validate() const {
  const char* o = "PlannerParams";
  detail::require_positive(o, "resolution", resolution);
  detail::require_range(o, "window_size", window_size, 4.0 * resolution, kMaxGridSide * resolution);
  detail::require_positive(o, "replan_period", replan_period);
  detail::require_positive(o, "replan_budget", replan_budget);
  detail::require_positive(o, "horizon", horizon);
  detail::require_range(o, "distance_window", distance_window, 2.0 * horizon, 1e6);
  detail::require_non_negative(o, "urgency_update_period", urgency_update_period);
  detail::require_positive(o, "servo_rate", servo_rate);
  detail::require_finite(o, "camera_height", camera_height);
  detail::require_finite(o, "depth_z_min", depth_z_min);
  detail::require_finite(o, "depth_z_max", depth_z_max);
  if (!(depth_z_max > depth_z_min)) {
    throw InvalidArgument("PlannerParams.depth_z_max: must be > depth_z_min");
  }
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
  belief.validate();
  fov.validate();
  occupancy.validate();
  urgency.validate();
  recognized_urgency.validate();
  sector.validate();
  disk.validate();
  optimizer.validate();
  if (optimizer.urgency_lattice > 0.0 &&
      !(optimizer.urgency_lattice >= 0.25 * resolution && optimizer.urgency_lattice <= disk.radius)) {
    throw InvalidArgument("PlannerParams.optimizer.urgency_lattice: must be 0 or in [resolution/4, disk.radius] = [" +
                          std::to_string(0.25 * resolution) + ", " + std::to_string(disk.radius) + "] m (got " +
                          std::to_string(optimizer.urgency_lattice) + ")");
  }
  guide.validate();
  tracker.validate();
}

struct Planner::Impl {
  PlannerParams params;
  GridGeometry geometry;
  Grid potential, recognized, urgency, inflated, occupied, guide_grid;
  GaussianDiffusion diffusion;
  OccupancyMap occupancy;
  DistanceField distance;
  Tracker tracker;
  GuidePlanner guide;
  std::vector<PathPoint> path, local_path, warm_path;
  PotentialUrgency urgency_workspace;
  DiskIntegrator disks;
  RecognizedUrgency recognized_urgency;
  OcclusionScene scene;
  SectorYawResult sector;
  UniformBSpline trajectory, candidate, alternative;
  double trajectory_start = 0.0;
  bool has_trajectory = false;
  std::vector<Eigen::Vector3d> q, q_init;
  std::vector<float> returns;
  std::vector<RecognizedObstacle> obstacles;
  std::vector<double> obstacle_urgency;
  std::vector<ObstacleUrgency> obstacle_points;
  double last_predict = -std::numeric_limits<double>::infinity();
  double last_replan = -std::numeric_limits<double>::infinity();
  double last_urgency = -std::numeric_limits<double>::infinity();
  double last_time = -std::numeric_limits<double>::infinity();
  bool force_replan = true;
  double yaw_target = 0.0;     // the camera policy's last target (Y6)
  bool has_yaw_target = false;
  PlannerOutput out;
  Clock::time_point step_start{};  // for replan_budget
  int dist_i0 = 0, dist_j0 = 0;     // cell of the window where the distance field starts

  // Wall time left of replan_budget, s (<= 0: spent).
  double budget_left() const { return params.replan_budget - seconds_since(step_start); }

  // Dense safety check result (O5), see check().
  struct Safety {
    double static_clearance, dynamic_clearance, failure;
    bool ok() const { return failure < 0.0; }
  };
  // One solve (O5: optimize, time reallocation, safety check). Independent
  // solves — the first and the warm-started one (O9), the two dodge sides
  // (O8) — run in two slots at once on the planner's two threads. Each slot
  // has its own optimizer and (R3) lattice (the lattice's cache is not
  // shared between threads); a lattice node's value depends only on its
  // position, so the results are those of running the solves one by one.
  struct SolveSlot {
    TrajectoryOptimizer optimizer;
    DiskLattice lattice;
    std::vector<Eigen::Vector3d> q;
    UniformBSpline spline;
    double knot_span = 0.0;
    OptimizerReport report;
    int rounds = 0;
    Safety safety{0.0, 0.0, -1.0};
    std::exception_ptr error;
  };
  std::array<SolveSlot, 2> slots;

  Impl(const PlannerParams& p, const Eigen::Vector3d& start)
      : params(p), tracker(p.tracker), guide(p.guide) {
    const int n = p.window_cells();
    geometry.resolution = p.resolution;
    geometry.nx = geometry.ny = n;
    geometry.origin_x = start.x() - 0.5 * n * p.resolution;
    geometry.origin_y = start.y() - 0.5 * n * p.resolution;
    potential = Grid(geometry, p.belief.prior);
    recognized = Grid(geometry, 0.0f);
    urgency = Grid(geometry, 0.0f);
    inflated = Grid(geometry, 0.0f);
    occupied = Grid(geometry, 0.0f);
    guide_grid = Grid(geometry, 0.0f);
    diffusion = GaussianDiffusion(n, n, 16.0, p.belief.truncation_sigmas);
    occupancy = OccupancyMap(geometry, p.occupancy);
    distance = DistanceField(n, n);
    guide.reserve(n, n);
    path.reserve(4 * n);
    local_path.reserve(4 * n);
    warm_path.reserve(4 * n);
    q.resize(kMaxControlPoints);
    q_init.resize(kMaxControlPoints);
    returns.resize(static_cast<std::size_t>(std::ceil(p.fov.hfov_deg)));
    obstacles.reserve(64);
    obstacle_urgency.reserve(64);
    obstacle_points.reserve(64);
    // Reserve both splines' storage for the largest N, then start with a
    // hover trajectory so that outputs are always valid.
    for (int i = 0; i < kMaxControlPoints; ++i) q[i] = start;
    trajectory.set_control_points(q, p.optimizer.knot_span());
    candidate.set_control_points(q, p.optimizer.knot_span());
    alternative.set_control_points(q, p.optimizer.knot_span());
    trajectory.set_control_points(std::span(q.data(), 8), p.optimizer.knot_span());
    for (SolveSlot& slot : slots) {
      slot.optimizer = TrajectoryOptimizer(p.optimizer, kMaxControlPoints);
      slot.q.assign(q.begin(), q.end());
      slot.spline.set_control_points(slot.q, p.optimizer.knot_span());
    }
  }

  CameraPose2D camera2d(const CameraPose3D& c) const { return {c.x, c.y, c.yaw}; }

  // (V2) for one point, with the frame's returns: used by the tracker's
  // replace rule.
  bool visible(const CameraPose2D& cam, double x, double y) const {
    const double dx = x - cam.x, dy = y - cam.y, r = std::hypot(dx, dy);
    if (r < params.fov.range_min || r > params.fov.range_max) return false;
    const double hfov = params.fov.hfov_deg * M_PI / 180.0;
    const double off = wrap_angle(std::atan2(dy, dx) - cam.yaw) + 0.5 * hfov;
    if (off < 0.0 || off >= hfov) return false;
    const std::size_t bin = std::min(returns.size() - 1, static_cast<std::size_t>(off / hfov * returns.size()));
    return r < returns[bin];
  }

  void shift_window(const Eigen::Vector3d& position) {
    const WindowShift s =
        window_shift_to_centre(potential.geometry(), position.x(), position.y(), kWindowHysteresisCells);
    if (s.none()) return;
    potential.shift(s, params.belief.prior);
    recognized.shift(s, 0.0f);
    urgency.shift(s, 0.0f);
    inflated.shift(s, 0.0f);
    occupied.shift(s, 0.0f);
    guide_grid.shift(s, 0.0f);
    occupancy.shift(s);
    geometry = potential.geometry();
  }

  void integrate(const SensorFrame& f) {
    auto t0 = Clock::now();
    if (!std::isfinite(f.time)) throw InvalidArgument("SensorFrame.time: must be finite");
    // (1e-9: frame times are sums of 1/30 s, so three frames after a predict
    // the elapsed time can round to just under Δt = 0.1 s; without it the
    // predicts fell every 4th frame, at Δt = 0.133 s, whose kernel radius
    // (21) misses the diffusion's unrolled R = 18 path: ~2.5× the cost.)
    if (f.time - last_predict >= params.belief.dt - 1e-9 || !std::isfinite(last_predict)) {
      if (std::isfinite(last_predict)) {
        predict_potential_belief(potential.view(), params.belief, f.time - last_predict, diffusion);
      }
      last_predict = f.time;
    }
    out.times.predict += seconds_since(t0);
    const CameraPose2D cam = camera2d(f.camera);
    std::span<const float> r = f.returns;
    if (f.depth == nullptr) {
      if (r.empty()) throw InvalidArgument("SensorFrame: needs a depth image or per-azimuth returns");
      if (r.size() != returns.size()) {
        throw InvalidArgument("SensorFrame.returns: expected " + std::to_string(returns.size()) +
                              " bins (one per degree of the FoV)");
      }
    }
    // Visibility clearing (M_p) and the occupancy update (log-odds) read the
    // same frame and write different maps: one thread each.
    std::exception_ptr errors[2];
    double visibility_s = 0.0, occupancy_s = 0.0;
#pragma omp parallel sections num_threads(2) if (f.depth != nullptr && omp_get_max_threads() > 1)
    {
#pragma omp section
      {
        const auto ts = Clock::now();
        try {
          if (f.depth != nullptr) {
            depth_to_azimuth_returns(f.depth, f.depth_stride, f.intrinsics, f.camera, params.depth_z_min,
                                     params.depth_z_max, params.fov, returns);
          } else {
            std::copy(r.begin(), r.end(), returns.begin());
          }
          clear_visible(potential.view(), cam, params.fov, returns);
        } catch (...) {
          errors[0] = std::current_exception();
        }
        visibility_s = seconds_since(ts);
      }
#pragma omp section
      {
        const auto ts = Clock::now();
        try {
          if (f.depth != nullptr) {
            occupancy.integrate_depth(f.depth, f.depth_stride, f.intrinsics, f.camera, f.dynamic_mask);
          }
        } catch (...) {
          errors[1] = std::current_exception();
        }
        occupancy_s = seconds_since(ts);
      }
    }
    for (const std::exception_ptr& e : errors) {
      if (e) std::rethrow_exception(e);
    }
    out.times.visibility += visibility_s;
    out.times.occupancy += occupancy_s;
    t0 = Clock::now();
    tracker.update(f.time, f.detections, [this, &cam](double x, double y) { return visible(cam, x, y); });
    out.times.tracks += seconds_since(t0);
  }

  // Dense safety check of `traj` from local time t_from over safety_fraction
  // of its remaining duration (O5): the smallest distances to the inflated
  // map (less safety_margin) and to the predicted dynamic obstacles' disks,
  // and the local time of the first failure (−1: passed).
  Safety check(const UniformBSpline& traj, double t_from) const {
    const double t_end = t_from + params.safety_fraction * std::max(0.0, traj.duration() - t_from);
    Safety r{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(), -1.0};
    // The margin never asks for more than the start already has (less 2 cm):
    // a UAV that ended up closer to a wall than safety_margin may move along
    // it or away from it, but not closer.
    const Eigen::Vector3d p0 = traj.position(t_from);
    const double margin = std::min(params.safety_margin, distance.distance(p0.x(), p0.y()) - 0.02);
    for (double t = t_from; t <= t_end + 1e-9; t += 0.05) {
      const Eigen::Vector3d p = traj.position(t);
      const double d = distance.distance(p.x(), p.y()) - margin;
      r.static_clearance = std::min(r.static_clearance, d);
      const double dt = t - t_from;  // obstacles are predicted from now
      for (const RecognizedObstacle& o : obstacles) {
        const double dx = p.x() - (o.x + o.vx * dt), dy = p.y() - (o.y + o.vy * dt);
        r.dynamic_clearance =
            std::min(r.dynamic_clearance,
                     std::hypot(dx, dy) - o.radius - params.optimizer.uav_radius - params.dynamic_margin);
      }
      if (r.failure < 0.0 && (r.static_clearance < 0.0 || r.dynamic_clearance < 0.0)) r.failure = t;
    }
    return r;
  }
  // One solve in `slot` from its control points q[0, n) (O5: with time
  // reallocation when the limits are exceeded by > 5 %), then its safety
  // check. Thread-safe for different slots: it writes only the slot.
  void run_solve(SolveSlot& slot, int n, OptimizationContext ctx, const Eigen::Vector3d& p,
                 const Eigen::Vector3d& v, const Eigen::Vector3d& a, double ts0) const {
    ctx.urgency_lattice = ctx.urgency != nullptr && slot.lattice.bound() ? &slot.lattice : nullptr;
    ctx.knot_span = ts0;
    std::span<Eigen::Vector3d> qs(slot.q.data(), n);
    ctx.time_budget_s = budget_left();
    slot.report = slot.optimizer.optimize(qs, ctx);
    slot.rounds = 0;
    for (int round = 0; round < 2; ++round) {
      const double ratio = feasibility_ratio(qs, ctx.knot_span, params.optimizer);
      if (ratio <= 1.05) break;
      ctx.knot_span *= ratio;
      start_control_points(p, v, a, ctx.knot_span, qs.data());
      ctx.time_budget_s = budget_left();
      slot.report = slot.optimizer.optimize(qs, ctx);
      ++slot.rounds;
    }
    slot.knot_span = ctx.knot_span;
    slot.spline.set_control_points(qs, ctx.knot_span);
    slot.safety = check(slot.spline, 0.0);
  }
  // Slots [0, count) (count 1 or 2), the two at once when the planner has
  // two threads. An exception in a slot is rethrown after both finished.
  void run_solves(int count, int n, const OptimizationContext& ctx, const Eigen::Vector3d& p,
                  const Eigen::Vector3d& v, const Eigen::Vector3d& a, double ts0) {
    const auto one = [&](int k) {
      slots[k].error = nullptr;
      try {
        run_solve(slots[k], n, ctx, p, v, a, ts0);
      } catch (...) {
        slots[k].error = std::current_exception();
      }
    };
    if (count == 2 && omp_get_max_threads() > 1) {
#pragma omp parallel num_threads(2)
      {
        // The team may have one thread (e.g. when step() is called inside
        // the caller's own parallel region): then it runs both.
        if (omp_get_num_threads() == 1) {
          one(0);
          one(1);
        } else {
          one(omp_get_thread_num());
        }
      }
    } else {
      for (int k = 0; k < count; ++k) one(k);
    }
    for (int k = 0; k < count; ++k) {
      if (slots[k].error) std::rethrow_exception(slots[k].error);
    }
  }
  // Makes `slot`'s solve the candidate (into q, candidate and the output's
  // optimizer report and clearances); returns whether it passed the check.
  bool adopt(const SolveSlot& slot, int n) {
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
  // would start the optimizer inside them.
  void plan_guide(const Eigen::Vector3d& p, const Eigen::Vector3d& goal) {
    // Inside the distance window: blocked within guide_clearance of the
    // inflated map; beyond it: the inflated map itself.
    const ConstGridView dist = distance.view();
    const float clearance = static_cast<float>(params.guide_clearance);
    const int i0 = dist_i0, j0 = dist_j0, i1 = i0 + dist.nx(), j1 = j0 + dist.ny();
    for (int j = 0; j < geometry.ny; ++j) {
      const float* __restrict inf = inflated.row(j);
      float* __restrict g = guide_grid.row(j);
      if (j < j0 || j >= j1) {
        for (int i = 0; i < geometry.nx; ++i) g[i] = inf[i] >= 0.5f ? 1.0f : 0.0f;
        continue;
      }
      const float* __restrict d = dist.row(j - j0);
      for (int i = 0; i < i0; ++i) g[i] = inf[i] >= 0.5f ? 1.0f : 0.0f;
      for (int i = i0; i < i1; ++i) g[i] = d[i - i0] < clearance ? 1.0f : 0.0f;
      for (int i = i1; i < geometry.nx; ++i) g[i] = inf[i] >= 0.5f ? 1.0f : 0.0f;
    }
    out.guide_status = guide.plan_reusing(guide_grid.view(), {p.x(), p.y()}, {goal.x(), goal.y()}, path);
    if (!has_path(out.guide_status) || out.guide_status == GuidePathStatus::start_blocked) {
      out.guide_status = guide.plan_reusing(inflated.view(), {p.x(), p.y()}, {goal.x(), goal.y()}, path);
    }
  }

  // The part of the inflated map the distance field covers: the square of
  // distance_window cells around the UAV, clamped to the window (its size
  // is fixed, so the field never reallocates). Sets dist_i0, dist_j0.
  ConstGridView distance_view(const Eigen::Vector3d& position) {
    const int side = std::min(geometry.nx, std::max(1, static_cast<int>(std::lround(params.distance_window / geometry.resolution))));
    const int side_y = std::min(geometry.ny, side);
    dist_i0 = std::clamp(geometry.cell_x(position.x()) - side / 2, 0, geometry.nx - side);
    dist_j0 = std::clamp(geometry.cell_y(position.y()) - side_y / 2, 0, geometry.ny - side_y);
    GridGeometry g = geometry;
    g.origin_x += dist_i0 * geometry.resolution;
    g.origin_y += dist_j0 * geometry.resolution;
    g.nx = side;
    g.ny = side_y;
    return ConstGridView(inflated.data() + static_cast<std::ptrdiff_t>(dist_j0) * inflated.stride() + dist_i0,
                         inflated.stride(), g);
  }

  // Local guide path from `start` to the point `horizon` along the path.
  double make_local_path(const PathPoint& start) {
    local_path.clear();
    local_path.push_back(start);
    double walked = 0.0;
    for (std::size_t k = 1; k < path.size(); ++k) {
      const PathPoint& a = local_path.back();
      const double l = std::hypot(path[k][0] - a[0], path[k][1] - a[1]);
      if (walked + l >= params.horizon) {
        const double f = l > 0 ? (params.horizon - walked) / l : 0.0;
        local_path.push_back({a[0] + f * (path[k][0] - a[0]), a[1] + f * (path[k][1] - a[1])});
        return params.horizon;
      }
      walked += l;
      local_path.push_back(path[k]);
    }
    return walked;
  }

  void hold(const Eigen::Vector3d& p, double now) {
    for (int i = 0; i < 8; ++i) q[i] = p;
    trajectory.set_control_points(std::span(q.data(), 8), params.optimizer.knot_span());
    trajectory_start = now;
    has_trajectory = true;
  }

  // A trajectory from (p, v) that stops along the current direction at a_max.
  void brake_into(UniformBSpline& out_traj, const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
    const double ts = params.optimizer.knot_span();
    const int n = 12;
    start_control_points(p, v, Eigen::Vector3d::Zero(), ts, q.data());
    const double speed = v.head<2>().norm();
    const Eigen::Vector3d dir = speed > 1e-6 ? Eigen::Vector3d(v.x() / speed, v.y() / speed, 0.0)
                                             : Eigen::Vector3d::Zero();
    const double stop_time = speed / params.optimizer.a_max;
    for (int i = 3; i < n; ++i) {
      const double t = std::min((i - 1) * ts, stop_time);
      q[i] = q[1] + dir * (speed * t - 0.5 * params.optimizer.a_max * t * t);
    }
    out_traj.set_control_points(std::span(q.data(), n), ts);
  }

  void replan(const PlannerInput& in) {
    const double now = in.time;
    auto t0 = Clock::now();
    const auto tracks = tracker.obstacles(now);
    obstacles.assign(tracks.begin(), tracks.end());
    rasterize_recognized(recognized.view(), obstacles, params.belief);
    out.times.raster = seconds_since(t0);

    t0 = Clock::now();
    occupancy.occupied_mask(occupied.view());
    clear_occupied(potential.view(), occupied.view(), params.belief);
    occupancy.inflate(inflated.view());
    distance.compute(distance_view(in.position), true);
    out.times.distance = seconds_since(t0);

    // Start state: the previous trajectory at `now` when the UAV follows it.
    Eigen::Vector3d p = in.position, v = in.velocity, a = in.acceleration;
    if (has_trajectory) {
      const double tl = now - trajectory_start;
      if (tl <= trajectory.duration() && (trajectory.position(tl) - in.position).norm() < 0.5) {
        p = trajectory.position(tl);
        v = trajectory.velocity(tl);
        a = trajectory.acceleration(tl);
      }
    }
    const double goal_distance = (in.goal.head<2>() - in.position.head<2>()).norm();
    if (goal_distance < params.goal_tolerance) {
      scene.update(occupied.view(), 0.5f);
      hold(in.position, now);
      out.status = PlanStatus::at_goal;
      finish_yaw(in, now);
      return;
    }

    t0 = Clock::now();
    // The guide path and the occlusion scene (the Embree BVH of the occupied
    // cells, for the camera yaw at the end) are independent serial work: one
    // thread each. The guide stage's time covers both.
    std::exception_ptr errors[2];
#pragma omp parallel sections num_threads(2) if (omp_get_max_threads() > 1)
    {
#pragma omp section
      {
        try {
          scene.update(occupied.view(), 0.5f);
        } catch (...) {
          errors[0] = std::current_exception();
        }
      }
#pragma omp section
      {
        try {
          plan_guide(p, in.goal);
        } catch (...) {
          errors[1] = std::current_exception();
        }
      }
    }
    for (const std::exception_ptr& e : errors) {
      if (e) std::rethrow_exception(e);
    }
    out.times.guide = seconds_since(t0);
    const double ts0 = params.optimizer.knot_span();
    bool have_candidate = false, candidate_passed = false;
    out.dodge_attempts = 0;
    out.warm_started = false;
    if (has_path(out.guide_status) && path.size() >= 2) {
      const double length = make_local_path({p.x(), p.y()});
      const int n = std::clamp(static_cast<int>(std::ceil(length / params.optimizer.ctrl_pt_dist)) + 3, 7,
                               kMaxControlPoints);
      std::span<Eigen::Vector3d> qs(q.data(), n);
      fit_control_points(local_path, p, v, a, ts0, qs);
      candidate.set_control_points(qs, ts0);

      // U_p on the initial trajectory (held fixed during the solve).
      const bool need_urgency = params.optimizer.lambda_v > 0.0 ||
                                params.camera_policy == CameraPolicy::sector_urgency;
      t0 = Clock::now();
      if (need_urgency && now - last_urgency >= params.urgency_update_period) {
        ::spot::potential_urgency(potential.view(), candidate, params.urgency, urgency.view(), urgency_workspace);
        disks.set_field(urgency.view(), params.disk);
        if (params.optimizer.urgency_lattice > 0.0) {
          for (SolveSlot& slot : slots) slot.lattice.reset(disks, params.optimizer.urgency_lattice);
        }
        last_urgency = now;
      }
      out.times.urgency = seconds_since(t0);

      t0 = Clock::now();
      OptimizationContext ctx;
      ctx.distance = &distance;
      ctx.urgency = params.optimizer.lambda_v > 0.0 ? &disks : nullptr;
      ctx.obstacles = obstacles;
      ctx.time_offset = 0.0;
      std::copy(qs.begin(), qs.end(), q_init.begin());
      std::copy(qs.begin(), qs.end(), slots[0].q.begin());
      // (O9) Warm start. With dynamic obstacles tracked, a second solve
      // starts from the previous trajectory (its remainder, then the guide
      // path beyond it), so that a side chosen to pass an obstacle is kept
      // from one replan to the next instead of being re-decided from the
      // guide path, which runs through the obstacle, every 80 ms. The safe
      // solution with the lower cost wins. Both solves run at once.
      bool warm = false;
      if (has_trajectory && !obstacles.empty()) {
        const double tl0 = now - trajectory_start;
        if (tl0 >= 0.0 && tl0 < trajectory.duration() - 0.2) {
          warm_path.clear();
          warm_path.push_back({p.x(), p.y()});
          double walked = 0.0;
          for (double t = tl0 + 0.1; t <= trajectory.duration() && walked < length; t += 0.1) {
            const Eigen::Vector3d w = trajectory.position(t);
            const PathPoint& last = warm_path.back();
            walked += std::hypot(w.x() - last[0], w.y() - last[1]);
            warm_path.push_back({w.x(), w.y()});
          }
          std::size_t nearest = 0;
          double nearest_d2 = std::numeric_limits<double>::infinity();
          for (std::size_t k = 0; k < local_path.size(); ++k) {
            const double dx = local_path[k][0] - warm_path.back()[0], dy = local_path[k][1] - warm_path.back()[1];
            if (dx * dx + dy * dy < nearest_d2) {
              nearest_d2 = dx * dx + dy * dy;
              nearest = k;
            }
          }
          for (std::size_t k = nearest + 1; k < local_path.size() && walked < length; ++k) {
            const PathPoint& last = warm_path.back();
            walked += std::hypot(local_path[k][0] - last[0], local_path[k][1] - last[1]);
            warm_path.push_back(local_path[k]);
          }
          if (warm_path.size() >= 2 && walked > 0.5) {
            fit_control_points(warm_path, p, v, a, ts0, std::span(slots[1].q.data(), n));
            warm = true;
          }
        }
      }
      run_solves(warm ? 2 : 1, n, ctx, p, v, a, ts0);
      int chosen = 0;
      if (warm) {
        const bool first_safe = slots[0].safety.ok(), warm_safe = slots[1].safety.ok();
        const bool take_warm = (warm_safe && !first_safe) ||
                               (warm_safe == first_safe && slots[1].report.final.total < slots[0].report.final.total);
        out.warm_started = take_warm;
        chosen = take_warm ? 1 : 0;
      }
      bool passed = adopt(slots[chosen], n);
      // (O8) A dynamic obstacle ahead: the collision gradient pushes a
      // head-on trajectory back along itself (it stops short in front of an
      // oncoming pedestrian). Try the two sides (at once): the initial
      // control points bent sideways around the obstacle's predicted
      // position, and keep the safe solution with the lowest cost.
      if (!passed && !obstacles.empty() && out.candidate_dynamic_clearance < params.dodge_clearance &&
          budget_left() > 0.0) {
        const double first_clearance = out.candidate_dynamic_clearance;
        // The control point and obstacle of the closest predicted approach.
        int i_star = 3;
        std::size_t o_star = 0;
        double closest = std::numeric_limits<double>::infinity();
        for (int i = 3; i + 3 < n; ++i) {
          const double time = (i - 1) * ts0;
          for (std::size_t k = 0; k < obstacles.size(); ++k) {
            const RecognizedObstacle& o = obstacles[k];
            const double d = std::hypot(q_init[i].x() - (o.x + o.vx * time), q_init[i].y() - (o.y + o.vy * time)) -
                             o.radius;
            if (d < closest) {
              closest = d;
              i_star = i;
              o_star = k;
            }
          }
        }
        const RecognizedObstacle& o = obstacles[o_star];
        const Eigen::Vector3d dir = q_init[std::min(i_star + 1, n - 1)] - q_init[std::max(i_star - 1, 0)];
        const double len = dir.head<2>().norm();
        if (len > 1e-6) {
          const Eigen::Vector3d normal(-dir.y() / len, dir.x() / len, 0.0);
          const double offset = o.radius + params.optimizer.uav_radius + params.optimizer.safe_distance;
          const double width = std::max(1.0, 2.0 * offset) / std::max(1e-3, len / 2.0);  // in control points
          for (int k = 0; k < 2; ++k) {
            const double side = k == 0 ? 1.0 : -1.0;
            for (int i = 0; i < n; ++i) {
              const double w = (i < 3 || i >= n - 3) ? 0.0 : std::exp(-0.5 * std::pow((i - i_star) / width, 2));
              slots[k].q[i] = q_init[i] + side * offset * w * normal;
            }
          }
          run_solves(2, n, ctx, p, v, a, ts0);
          int best = -1;
          bool best_safe = false;
          double best_cost = std::numeric_limits<double>::infinity();
          for (int k = 0; k < 2; ++k) {
            const bool ok = slots[k].safety.ok();
            const double cost = slots[k].report.final.total;
            if ((ok && (!best_safe || cost < best_cost)) ||
                (!ok && !best_safe && slots[k].safety.dynamic_clearance > first_clearance &&
                 slots[k].safety.static_clearance >= 0.0 && cost < best_cost)) {
              best = k;
              best_safe = ok;
              best_cost = cost;
            }
          }
          if (best >= 0) passed = adopt(slots[best], n);
        }
        ++out.dodge_attempts;
      }
      out.times.optimize = seconds_since(t0);
      have_candidate = true;
      candidate_passed = passed;
    }

    const double previous_t = now - trajectory_start;
    const bool previous_safe =
        has_trajectory && previous_t < trajectory.duration() && check(trajectory, previous_t).ok();
    // Whether keeping the previous trajectory still gets the UAV somewhere
    // (not just holding at its end).
    const bool previous_moving =
        previous_safe && (trajectory.position(trajectory.duration()) - in.position).head<2>().norm() > 0.3;
    if (have_candidate && candidate_passed) {
      std::swap(trajectory, candidate);
      trajectory_start = now;
      has_trajectory = true;
      out.status = PlanStatus::replanned;
    } else if (previous_moving) {
      out.status = PlanStatus::kept_previous;
    } else if (have_candidate && out.candidate_failure_time >= params.min_safe_horizon) {
      // (O10) The candidate is safe for min_safe_horizon (longer than it
      // takes to stop) but not over the whole checked span, and the
      // alternative is to stand still: fly its safe prefix and replan. A
      // planner that only accepts fully checked trajectories deadlocks where
      // the way ahead is unknown but passes a tight spot (the occupancy is
      // optimistic there; the next views decide).
      std::swap(trajectory, candidate);
      trajectory_start = now;
      has_trajectory = true;
      out.status = PlanStatus::replanned_partial;
    } else if (previous_safe) {
      out.status = PlanStatus::kept_previous;
    } else {
      // Neither is safe. Braking is the answer to a wall, not always to a
      // moving obstacle (standing still in front of an oncoming pedestrian
      // is a collision too): take the candidate instead when it is clear of
      // the map and keeps more distance from the predicted obstacles.
      const Eigen::Vector3d p0 = in.position, v0 = in.velocity;
      brake_into(alternative, p0, v0);
      const Safety b = check(alternative, 0.0);
      if (have_candidate && out.candidate_static_clearance >= 0.0 && !obstacles.empty() &&
          out.candidate_dynamic_clearance > b.dynamic_clearance) {
        std::swap(trajectory, candidate);
        out.status = PlanStatus::evasive;
      } else {
        std::swap(trajectory, alternative);
        out.status = PlanStatus::braking;
      }
      trajectory_start = now;
      has_trajectory = true;
    }
    finish_yaw(in, now);
  }

  // U_r on the chosen trajectory and the camera yaw target.
  void finish_yaw(const PlannerInput& in, double now) {
    auto t0 = Clock::now();
    obstacle_urgency.resize(obstacles.size());
    obstacle_points.resize(obstacles.size());
    if (!obstacles.empty()) {
      recognized_urgency.evaluate(trajectory, obstacles, params.recognized_urgency, obstacle_urgency);
    }
    for (std::size_t k = 0; k < obstacles.size(); ++k) {
      obstacle_points[k] = {obstacles[k].x, obstacles[k].y, params.recognized_weight * obstacle_urgency[k]};  // (Y8)
    }
    out.times.recognized = seconds_since(t0);
    t0 = Clock::now();
    double target = in.camera_yaw;
    out.sector_value = 0.0;
    // The direction the UAV is going: the trajectory yaw_lookahead ahead, or,
    // when the trajectory stands still there (holding, braking, stuck in
    // front of a narrow passage), the guide path yaw_lookahead·v_max ahead,
    // so that the camera observes the way the planner wants to go.
    double ahead_yaw = in.camera_yaw;
    {
      const double tl = now - trajectory_start;
      const Eigen::Vector3d ahead = trajectory.position(tl + params.yaw_lookahead);
      const Eigen::Vector2d d = ahead.head<2>() - in.position.head<2>();
      if (d.norm() > 0.1) {
        ahead_yaw = std::atan2(d.y(), d.x());
      } else if (out.status != PlanStatus::at_goal && path.size() >= 2) {
        const PathPoint g = local_goal(path, params.yaw_lookahead * params.optimizer.v_max);
        const double gx = g[0] - in.position.x(), gy = g[1] - in.position.y();
        if (std::hypot(gx, gy) > 0.1) ahead_yaw = std::atan2(gy, gx);
      }
    }
    out.ahead_yaw = ahead_yaw;
    const auto look_ahead = [&]() { target = ahead_yaw; };
    switch (params.camera_policy) {
      case CameraPolicy::sector_urgency: {
        const CameraPose2D cam{in.position.x(), in.position.y(), in.camera_yaw};
        sector_yaw(scene, urgency.view(), obstacle_points, cam, params.sector, sector);
        target = sector.best_yaw;
        out.sector_value = sector.best_value;
        if (sector.best_value < params.yaw_min_urgency) {
          look_ahead();  // (Y7)
        } else if (has_yaw_target && !sector.curve.empty()) {
          // (Y6) hysteresis: the window centred at the previous target.
          const int K = static_cast<int>(sector.curve.size());
          const int m = static_cast<int>(std::lround(wrap_angle(yaw_target) / sector.bin_width -
                                                     0.5 * sector.window_bins));
          const double previous = sector.curve[static_cast<std::size_t>(((m % K) + K) % K)];
          if (previous >= (1.0 - params.yaw_hysteresis) * sector.best_value) {
            target = yaw_target;
            out.sector_value = previous;
          }
        }
        break;
      }
      case CameraPolicy::trajectory_ahead:
        look_ahead();
        break;
      case CameraPolicy::external:
        break;
    }
    yaw_target = wrap_angle(target);
    has_yaw_target = true;
    out.camera_yaw_target = wrap_angle(target);
    const double step = params.servo_rate * params.replan_period;
    out.camera_yaw_command =
        wrap_angle(in.camera_yaw + std::clamp(wrap_angle(target - in.camera_yaw), -step, step));
    out.times.yaw = seconds_since(t0);
  }
};

Planner::Planner(const PlannerParams& params, const Eigen::Vector3d& start) {
  params.validate();
  if (!start.allFinite()) throw InvalidArgument("Planner.start: must be finite");
  impl_ = std::make_unique<Impl>(params, start);
}

Planner::~Planner() = default;

void Planner::request_replan() { impl_->force_replan = true; }

const PlannerOutput& Planner::step(const PlannerInput& in) {
  Impl& m = *impl_;
  const auto start = Clock::now();
  m.step_start = start;
  if (!std::isfinite(in.time) || !in.position.allFinite() || !in.velocity.allFinite() ||
      !in.acceleration.allFinite() || !in.goal.allFinite() || !std::isfinite(in.camera_yaw)) {
    throw InvalidArgument("PlannerInput: time, position, velocity, acceleration, goal and camera_yaw must be finite");
  }
  if (in.time < m.last_time) throw InvalidArgument("PlannerInput.time: went backwards");
  m.last_time = in.time;
  m.out.times = StageTimes{};
  m.out.status = PlanStatus::no_replan;
  auto t0 = Clock::now();
  m.shift_window(in.position);
  m.out.times.shift = seconds_since(t0);
  for (const SensorFrame& f : in.frames) m.integrate(f);
  if (m.force_replan || in.time - m.last_replan >= m.params.replan_period - 1e-9) {
    m.replan(in);
    m.last_replan = in.time;
    m.force_replan = false;
  }
  m.out.trajectory = &m.trajectory;
  m.out.trajectory_start = m.trajectory_start;
  m.out.obstacles = m.obstacles;
  m.out.obstacle_urgency = m.obstacle_urgency;
  m.out.times.total = seconds_since(start);
  return m.out;
}

const PlannerParams& Planner::params() const { return impl_->params; }
ConstGridView Planner::potential_belief() const { return impl_->potential.view(); }
ConstGridView Planner::recognized_belief() const { return impl_->recognized.view(); }
ConstGridView Planner::potential_urgency() const { return impl_->urgency.view(); }
ConstGridView Planner::inflated_occupancy() const { return impl_->inflated.view(); }
const OccupancyMap& Planner::occupancy() const { return impl_->occupancy; }
const DistanceField& Planner::distance_field() const { return impl_->distance; }
std::span<const PathPoint> Planner::guide_path() const { return impl_->path; }
const SectorYawResult& Planner::sector() const { return impl_->sector; }

}  // namespace spot

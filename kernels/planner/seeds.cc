// The solves' seeds (kernels/planner/seeds.hpp, docs/model.md O7–O9).
#include "kernels/planner/seeds.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace spot::planner {

namespace {
constexpr double kMinDirection = 1e-6;  // m: shorter path steps have no direction
constexpr double kMinHalfStep = 1e-3;   // m: floor of the half step in the bump's width
}  // namespace

double local_path(std::span<const PathPoint> path, const PathPoint& start, double horizon_m,
                  std::vector<PathPoint>& out) {
  out.clear();
  out.push_back(start);
  double walked = 0.0;
  for (std::size_t k = 1; k < path.size(); ++k) {
    const PathPoint& a = out.back();
    const double l = std::hypot(path[k][0] - a[0], path[k][1] - a[1]);
    if (walked + l >= horizon_m) {
      const double f = l > 0 ? (horizon_m - walked) / l : 0.0;
      out.push_back({a[0] + f * (path[k][0] - a[0]), a[1] + f * (path[k][1] - a[1])});
      return horizon_m;
    }
    walked += l;
    out.push_back(path[k]);
  }
  return walked;
}

int control_point_count(double length, double ctrl_pt_dist) {
  return std::clamp(static_cast<int>(std::ceil(length / ctrl_pt_dist)) + 3, kMinControlPoints,
                    kMaxControlPoints);
}

bool warm_path(const UniformBSpline& previous, double tl0, const Eigen::Vector3d& p,
               std::span<const PathPoint> local, double length, const PlannerParams& params,
               std::vector<PathPoint>& out) {
  if (!(tl0 >= 0.0 && tl0 < previous.duration() - params.warm_min_remaining)) return false;
  out.clear();
  out.push_back({p.x(), p.y()});
  double walked = 0.0;
  for (double t = tl0 + params.warm_sample_dt; t <= previous.duration() && walked < length;
       t += params.warm_sample_dt) {
    const Eigen::Vector3d w = previous.position(t);
    const PathPoint& last = out.back();
    walked += std::hypot(w.x() - last[0], w.y() - last[1]);
    out.push_back({w.x(), w.y()});
  }
  std::size_t nearest = 0;
  double nearest_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < local.size(); ++k) {
    const double dx = local[k][0] - out.back()[0], dy = local[k][1] - out.back()[1];
    if (dx * dx + dy * dy < nearest_d2) {
      nearest_d2 = dx * dx + dy * dy;
      nearest = k;
    }
  }
  for (std::size_t k = nearest + 1; k < local.size() && walked < length; ++k) {
    const PathPoint& last = out.back();
    walked += std::hypot(local[k][0] - last[0], local[k][1] - last[1]);
    out.push_back(local[k]);
  }
  return out.size() >= 2 && walked > params.warm_min_length;
}

bool dodge_seeds(std::span<const Eigen::Vector3d> q_init, double ts,
                 std::span<const RecognizedObstacle> obstacles, const PlannerParams& params,
                 std::span<Eigen::Vector3d> side0, std::span<Eigen::Vector3d> side1) {
  const int n = static_cast<int>(q_init.size());
  const int k0 = kFixedControlPoints;
  // The control point and obstacle of the closest predicted approach.
  int i_star = k0;
  std::size_t o_star = 0;
  double closest = std::numeric_limits<double>::infinity();
  for (int i = k0; i + k0 < n; ++i) {
    const double time = (i - 1) * ts;
    for (std::size_t k = 0; k < obstacles.size(); ++k) {
      const RecognizedObstacle& o = obstacles[k];
      const double d =
          std::hypot(q_init[i].x() - (o.x + o.vx * time), q_init[i].y() - (o.y + o.vy * time)) -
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
  if (!(len > kMinDirection)) return false;
  const Eigen::Vector3d normal(-dir.y() / len, dir.x() / len, 0.0);
  const double offset = o.radius + params.optimizer.uav_radius + params.optimizer.safe_distance;
  // The bump's width, in control points.
  const double width =
      std::max(params.dodge_min_width, 2.0 * offset) / std::max(kMinHalfStep, len / 2.0);
  std::span<Eigen::Vector3d> sides[2] = {side0, side1};
  for (int k = 0; k < 2; ++k) {
    const double side = k == 0 ? 1.0 : -1.0;
    for (int i = 0; i < n; ++i) {
      const double w =
          (i < k0 || i >= n - k0) ? 0.0 : std::exp(-0.5 * std::pow((i - i_star) / width, 2));
      sides[k][i] = q_init[i] + side * offset * w * normal;
    }
  }
  return true;
}

}  // namespace spot::planner

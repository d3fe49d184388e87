// spot/trajectory.hpp — the planned trajectory: a uniform cubic B-spline in
// 3-D (docs/model.md T1), and its xy samples at quadrature nodes, which the
// urgency kernels share across all cells.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

#include "spot/export.hpp"

namespace spot SPOT_API {

// Uniform cubic B-spline with control points Q_0..Q_{N-1} and knot span ts.
// Segment k (0 <= k < N-3) covers t ∈ [k·ts, (k+1)·ts] and, with
// u = t/ts − k,  p(t) = [1 u u² u³] · M · [Q_k Q_{k+1} Q_{k+2} Q_{k+3}]ᵀ,
// M = 1/6 [[1 4 1 0], [−3 0 3 0], [3 −6 3 0], [−1 3 −3 1]]   (T1)
// Duration (N−3)·ts; t outside [0, duration] is clamped.
class UniformBSpline {
 public:
  UniformBSpline() = default;
  // Throws spot::InvalidArgument unless N >= 4, ts finite > 0 and every
  // coordinate finite.
  UniformBSpline(std::vector<Eigen::Vector3d> control_points, double knot_span);

  // Replaces the control points (same rules), reusing storage.
  void set_control_points(std::span<const Eigen::Vector3d> control_points, double knot_span);

  const std::vector<Eigen::Vector3d>& control_points() const { return control_points_; }
  int size() const { return static_cast<int>(control_points_.size()); }
  double knot_span() const { return knot_span_; }
  double duration() const;
  bool empty() const { return control_points_.empty(); }

  Eigen::Vector3d position(double t) const;
  Eigen::Vector3d velocity(double t) const;
  Eigen::Vector3d acceleration(double t) const;
  Eigen::Vector3d jerk(double t) const;

 private:
  // Segment index and local parameter u ∈ [0, 1] for time t (clamped).
  void locate(double t, int& segment, double& u) const;
  Eigen::Vector3d evaluate(double t, int derivative) const;

  std::vector<Eigen::Vector3d> control_points_;
  double knot_span_ = 0.0;
};

// xy positions and velocities of a trajectory at a set of times, stored as
// structure of arrays so that kernels can stream them.
struct TrajectorySamples {
  std::vector<double> t, x, y, vx, vy;
  std::size_t size() const { return t.size(); }
  void resize(std::size_t n);
};

// Samples the xy projection of `trajectory` at `times` (any order) into `out`
// (resized; no allocation when its capacity suffices). Throws
// spot::InvalidArgument on an empty spline or a non-finite time.
void sample_xy(const UniformBSpline& trajectory, std::span<const double> times,
               TrajectorySamples& out);

}  // namespace SPOT_API

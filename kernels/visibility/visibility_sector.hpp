// Internal to kernels/visibility/visibility*.cc: the V2 visibility predicate
// for one call (class Sector), shared by the reference, the scalar row walk
// and the SIMD row kernel, so that all of them evaluate the same double
// expressions. Plain C++ (no Highway). The includer must forbid FMA
// contraction (exact agreement needs every a·b − c·d rounded the same way).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "spot/grid.hpp"
#include "spot/visibility.hpp"

namespace spot::visibility_internal {

inline constexpr double kPi = 3.14159265358979323846;

// Clamps v to [lo, hi] and converts to int; NaN goes to lo.
inline int clamp_to_int(double v, int lo, int hi) {
  if (!(v > lo)) return lo;
  if (v > hi) return hi;
  return static_cast<int>(v);
}

// The V2 predicate for one call: camera, grid geometry, bin edges e_k
// (structure of arrays, for gathers) and squared returns.
class Sector {
 public:
  Sector(const GridGeometry& g, const CameraPose2D& camera, const FovParams& fov,
         AzimuthReturns ranges)
      : origin_x_(g.origin_x),
        origin_y_(g.origin_y),
        res_(g.resolution),
        nx_(g.nx),
        ny_(g.ny),
        camera_x_(camera.x),
        camera_y_(camera.y),
        r_min2_(fov.range_min * fov.range_min),
        r_max2_(fov.range_max * fov.range_max),
        bins_(static_cast<int>(ranges.size())) {
    // Yaw reduced to [−π, π] so that the edge angles a_k are accurate to
    // ~1e-15 rad and strictly increasing for any finite yaw.
    const double yaw = std::remainder(camera.yaw, 2.0 * kPi);
    const double hfov = fov.hfov_deg * kPi / 180.0;
    bin_width_ = hfov / bins_;
    a0_ = yaw - 0.5 * hfov;
    front_x_ = std::cos(yaw);
    front_y_ = std::sin(yaw);
    for (int k = 0; k <= bins_; ++k) {
      const double a = a0_ + k * bin_width_;
      edge_x_[k] = std::cos(a);
      edge_y_[k] = std::sin(a);
    }
    // range2_[k + 1] = ranges[k]², +inf stays +inf (no return); one unused
    // entry at each end so that bins g − 1 .. g + 1 can be read for any g.
    range2_[0] = 0.0;
    for (int k = 0; k < bins_; ++k) {
      const double r = ranges[k];
      range2_[k + 1] = r * r;
    }
    range2_[bins_ + 1] = 0.0;
    sector_cells_ = 0.5 * (r_max2_ - r_min2_) * hfov / (res_ * res_);
  }

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int bins() const { return bins_; }
  double origin_x() const { return origin_x_; }
  double resolution() const { return res_; }
  double camera_x() const { return camera_x_; }
  double r_min2() const { return r_min2_; }
  double bin_width() const { return bin_width_; }
  double sector_cells() const { return sector_cells_; }
  const double* edge_x() const { return edge_x_.data(); }
  const double* edge_y() const { return edge_y_.data(); }
  // ranges[k]² at index k + 1 (k = −1 .. bins: padding).
  const double* range2_padded() const { return range2_.data(); }

  // d = cell centre − camera.
  double dx(int i) const { return (origin_x_ + (i + 0.5) * res_) - camera_x_; }
  double dy(int j) const { return (origin_y_ + (j + 0.5) * res_) - camera_y_; }

  double cross(int k, double dx, double dy) const { return edge_x_[k] * dy - edge_y_[k] * dx; }
  double front(double dx, double dy) const { return front_x_ * dx + front_y_ * dy; }

  // Disc of radius r_max, front half-plane and the outer edges of the wedge.
  bool in_sector(double dx, double dy) const {
    const double r2 = dx * dx + dy * dy;
    return r2 <= r_max2_ && front(dx, dy) > 0.0 && cross(0, dx, dy) >= 0.0 &&
           cross(bins_, dx, dy) < 0.0;
  }

  // The bin b with cross(e_b, d) >= 0 > cross(e_{b+1}, d), for d in the
  // sector, found by stepping from any start `b`. The signs of cross(e_k, d)
  // are non-increasing in k (edges strictly ordered, wedge < 180°), so the
  // answer does not depend on the start.
  int settle_bin(int b, double dx, double dy) const {
    while (b > 0 && cross(b, dx, dy) < 0.0) --b;
    while (b < bins_ - 1 && cross(b + 1, dx, dy) >= 0.0) ++b;
    return b;
  }

  // A starting bin: atan2 of d relative to the first edge.
  int guess_bin(double dx, double dy) const {
    double phi = std::atan2(dy, dx) - a0_;
    phi -= 2.0 * kPi * std::floor(phi / (2.0 * kPi));
    return static_cast<int>(std::min(phi / bin_width_, bins_ - 1.0));
  }

  // Occlusion test of bin b: |d|² < ranges[b]².
  bool before_return(int b, double r2) const { return r2 < range2_[b + 1]; }

  // V2 for one cell centre, evaluated from scratch (the reference).
  bool visible(double dx, double dy) const {
    const double r2 = dx * dx + dy * dy;
    if (r2 < r_min2_ || !in_sector(dx, dy)) return false;
    return before_return(settle_bin(guess_bin(dx, dy), dx, dy), r2);
  }

  // Rows [j0, j1] that may meet the sector: its bounding box plus one cell
  // (the predicate's rounding is ~1e-15 m, far below a cell).
  void candidate_rows(int& j0, int& j1) const {
    const double r = std::sqrt(r_max2_);
    double y_lo = std::min({0.0, r * edge_y_[0], r * edge_y_[bins_]});
    double y_hi = std::max({0.0, r * edge_y_[0], r * edge_y_[bins_]});
    if (contains_direction(0.0, 1.0)) y_hi = r;
    if (contains_direction(0.0, -1.0)) y_lo = -r;
    const double base = (camera_y_ - origin_y_) / res_ - 0.5;
    j0 = clamp_to_int(std::floor(base + y_lo / res_) - 1.0, 0, ny_);
    j1 = clamp_to_int(std::ceil(base + y_hi / res_) + 1.0, -1, ny_ - 1);
  }

  // Columns [i0, i1] of the row at offset dy whose centres satisfy
  // in_sector(), exactly: the columns whose centres lie in the analytic
  // interval (accurate to ~1e-12 cells), then extended while the neighbour
  // outside passes and trimmed while the end cell fails. Along a row the
  // passing cells form one interval, because d_x is non-decreasing in the
  // column and each test is monotone in d_x or |d_x|, also after rounding.
  // i0 > i1: none.
  void sector_columns(double dy, int& i0, int& i1) const {
    i0 = 0;
    i1 = -1;
    const double dy2 = dy * dy;
    if (!(dy2 <= r_max2_)) return;
    const double half = std::sqrt(r_max2_ - dy2);
    double x_lo = -half, x_hi = half;
    // Each half-plane as c1·dx + c0 >= 0 (strictness is left to the exact test).
    const auto clip = [&](double c1, double c0) {
      if (c1 > 0.0) {
        x_lo = std::max(x_lo, -c0 / c1);
      } else if (c1 < 0.0) {
        x_hi = std::min(x_hi, -c0 / c1);
      } else if (c0 < 0.0) {  // c1 == 0: the test is the constant c0, exactly
        x_hi = -2.0 * half - 1.0;
      }
    };
    clip(-edge_y_[0], edge_x_[0] * dy);
    clip(edge_y_[bins_], -edge_x_[bins_] * dy);
    clip(front_x_, front_y_ * dy);
    if (x_lo > x_hi) return;
    const double base = (camera_x_ - origin_x_) / res_ - 0.5;
    int lo = clamp_to_int(std::ceil(base + x_lo / res_), 0, nx_);
    int hi = clamp_to_int(std::floor(base + x_hi / res_), -1, nx_ - 1);
    if (lo > hi) {  // no centre strictly inside the guess: look at its neighbours
      lo = std::max(0, hi);
      hi = std::min(nx_ - 1, lo + 1);
      if (lo > hi) return;
    }
    while (lo > 0 && in_sector(dx(lo - 1), dy)) --lo;
    while (hi < nx_ - 1 && in_sector(dx(hi + 1), dy)) ++hi;
    while (lo <= hi && !in_sector(dx(lo), dy)) ++lo;
    while (hi >= lo && !in_sector(dx(hi), dy)) --hi;
    i0 = lo;
    i1 = hi;
  }

 private:
  // Whether unit direction u lies in the wedge, generously (used only for a
  // conservative bounding box).
  bool contains_direction(double ux, double uy) const {
    constexpr double kSlack = 1e-9;
    return edge_x_[0] * uy - edge_y_[0] * ux >= -kSlack &&
           edge_x_[bins_] * uy - edge_y_[bins_] * ux <= kSlack;
  }

  double origin_x_, origin_y_, res_;
  int nx_, ny_;
  double camera_x_, camera_y_;
  double r_min2_, r_max2_;
  int bins_;
  double bin_width_ = 0.0, a0_ = 0.0;
  double front_x_ = 0.0, front_y_ = 0.0;
  double sector_cells_ = 0.0;
  // Filled per call, not zeroed: only [0, bins] / [0, bins) are used.
  std::array<double, kMaxAzimuthBins + 1> edge_x_, edge_y_;
  std::array<double, kMaxAzimuthBins + 2> range2_;
};

}  // namespace spot::visibility_internal

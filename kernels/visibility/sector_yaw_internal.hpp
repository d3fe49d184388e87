// Internal to kernels/visibility/sector_yaw*.cc: what the public entry
// (sector_yaw.cc), the references (sector_yaw_reference.cc) and the fast
// binning (sector_yaw_simd.cc) share: the exact bin of a direction (Y1), the
// validation, the set-up of the tables, the obstacles and the window search
// (Y3–Y5). Every file that includes this header compiles it without FMA
// contraction (see the pragma at the top of each), so BinEdges rounds the
// same way in all of them.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#include <vector>

#include "spot/camera_yaw.hpp"

namespace spot::yaw_detail {

inline constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Throws InvalidArgument naming the field: params valid, urgency with a valid
// geometry (data and stride >= nx unless empty), camera position finite,
// every obstacle's position finite and value >= 0.
void validate_inputs(ConstGridView urgency, std::span<const ObstacleUrgency> obstacles,
                     const CameraPose2D& camera, const SectorYawParams& params);

// Throws InvalidArgument naming the field: occupancy as urgency above,
// occupied_threshold finite.
void validate_occupancy(ConstGridView occupancy, float occupied_threshold);

// Fills the direction tables of result.scratch for K = params.bin_count() bins
// (bin and ray edges, the SIMD guess table; once per K), zeroes result.bins and
// sizes result.curve, window_bins and bin_width.
void prepare(const SectorYawParams& params, SectorYawResult& result);

// The exact bin of direction (dx, dy) against the edge table (Y1).
class BinEdges {
 public:
  explicit BinEdges(const SectorYawScratch& s)
      : cos_(s.edge_cos.data()), sin_(s.edge_sin.data()), count_(s.bins) {}

  int count() const { return count_; }
  int next(int k) const { return k + 1 == count_ ? 0 : k + 1; }
  int prev(int k) const { return k == 0 ? count_ - 1 : k - 1; }

  // d on or to the left of edge k: e_k × d >= 0.
  bool left_of(int k, double dx, double dy) const { return cos_[k] * dy - sin_[k] * dx >= 0.0; }

  // From a nearby bin guess to the bin of d (d ≠ 0).
  int settle(int k, double dx, double dy) const {
    while (!left_of(k, dx, dy)) k = prev(k);
    while (left_of(next(k), dx, dy)) k = next(k);
    return k;
  }

  // Bin of d; the cell or obstacle at the camera position itself is in bin 0.
  int bin_of(double dx, double dy) const {
    if (dx == 0.0 && dy == 0.0) return 0;
    double azimuth = std::atan2(dy, dx);
    if (azimuth < 0.0) azimuth += kTwoPi;
    int guess = static_cast<int>(azimuth / kTwoPi * count_);
    guess = std::clamp(guess, 0, count_ - 1);
    return settle(guess, dx, dy);
  }

 private:
  const double* cos_;
  const double* sin_;
  int count_;
};

// Visible at squared distance d2 in a bin of visible radius rho (Y3).
inline bool within(double d2, double rmin2, double rho) { return d2 >= rmin2 && d2 <= rho * rho; }

// Unit directions from the camera to each obstacle (+x for one at the camera).
void obstacle_directions(std::span<const ObstacleUrgency> obstacles, const CameraPose2D& camera,
                         SectorYawScratch& s);

// Adds U_r^o of every obstacle in range, r_min ≤ r_o ≤ r_s, and unoccluded,
// r_o ≤ reach[o] (the free distance toward it; empty: no occlusion test), in
// span order (Y3); records which ones counted.
void add_obstacles(std::span<const ObstacleUrgency> obstacles, const CameraPose2D& camera,
                   double rmin2, double range, std::span<const double> reach, const BinEdges& edges,
                   std::span<double> bins, std::vector<std::uint8_t>& counted);

// Throws InvalidArgument when a sector sum is not finite.
void require_finite_bins(std::span<const double> bins);

// S_m by a circular sliding window; θ* is the middle of the first run of
// windows within the tie tolerance of the maximum (a single hot cell makes W
// windows tie: their middle points at it), or window 0 if all tie (Y4, Y5).
void best_window(SectorYawResult& r);

// B_k over the disk of radius r_s (Y3) by the fast kernel (SIMD pass on the
// best target, then one scalar pass in cell order): bit-identical to the
// brute-force reference given the same ρ_k (rho), for any thread count.
// Requires prepare() for this K; `bins` has K values.
void bin_cells_disk(ConstGridView urgency, const CameraPose2D& camera, double range, double rmin2,
                    std::span<const double> rho, SectorYawScratch& s, std::span<double> bins);

}  // namespace spot::yaw_detail

// Internal to kernels/urgency/potential_urgency*.cc: input validation shared
// by the three U_p implementations, the fast kernel's workspace layout, and
// the entry of its Highway body (potential_urgency_fast).
#pragma once

#include <cstdint>
#include <vector>

#include "spot/grid.hpp"
#include "spot/trajectory.hpp"
#include "spot/urgency.hpp"

namespace spot::urgency_detail {

// Validates params and the trajectory (non-empty, T > t_min); returns T.
double check_trajectory(const UniformBSpline& trajectory, const UrgencyParams& params);

// Validates params, the trajectory (non-empty, T > t_min) and the grids
// (non-empty, valid geometry, out matching M_p); does not look at M_p values.
// Returns T.
double check_inputs(ConstGridView potential_belief, const UniformBSpline& trajectory,
                    const UrgencyParams& params, GridView out);

// Throws the InvalidArgument for an M_p value that is negative or not finite
// at cell (i, j).
[[noreturn]] void fail_belief_value(int i, int j, float value);

// Scans M_p for a negative or non-finite value (scalar; for the reference and
// the adaptive kernel) and throws naming the first one.
void check_belief_values(ConstGridView potential_belief);

// Largest xy speed of the control polygon over the segments that [0, T]
// touches: max ‖(Q_{k+1} − Q_k)_xy‖ / ts. The B-spline's velocity is a convex
// combination of these, so it bounds ‖τ̇(t)‖ on [0, T].
double top_speed(const UniformBSpline& trajectory, double T);

// λ_p(t) (U1).
double discount(const UrgencyParams& params, double t);

// The normalised integrand of U1 at time t for the point (px, py), given the
// trajectory's xy position (x, y) and velocity (vx, vy) at t; no cut.
double integrand(double sigma_v, double t, double px, double py, double x, double y, double vx,
                 double vy);

}  // namespace spot::urgency_detail

namespace spot {

// Per-thread scratch of the fast kernel for one row: per node, the Gaussian's
// y factor g = c_n·exp(−dy²/(2σ_v t_n)) folded into the velocity and 1/t
// terms, dy², and the cell span [lo, hi) of its disk in the row.
struct UrgencyRowNodes {
  static constexpr int kCapacity = kMaxUrgencyNodes + 16;  // nodes, padded to lanes
  alignas(64) float dy2[kCapacity];
  alignas(64) float gvx[kCapacity];     // g·vx
  alignas(64) float gay[kCapacity];     // g·dy·vy
  alignas(64) float ginv_t[kCapacity];  // g/t
  alignas(64) std::int32_t lo[kCapacity];
  alignas(64) std::int32_t hi[kCapacity];
};

// The fast kernel's workspace. Per-node data are float32 copies of the node
// table in the grid's local frame (origin at the grid centre), padded to a
// multiple of 16 nodes (padding nodes have r2 = −1: no disk).
struct PotentialUrgency::Impl {
  UrgencyNodes nodes;
  TrajectorySamples samples;
  PotentialUrgencyStats stats;

  // Per node n (U2, U3): local position and velocity, 1/t, cut radius²
  // k²σ_v t, exponent factor −1/(2σ_v t), coefficient
  // c_n = w_n / (2 · 2π σ_v t_n · t_n) (the 1/t of |J_vel| and the 1/2 of the
  // Newton step folded in), the disk centre in cell units, and the cell range
  // of its disk.
  std::vector<float> tx, ty, vx, vy, inv_t, r2, expo, coef, centre_i;
  std::vector<int> i_lo, i_hi;  // cells [i_lo, i_hi)
  // Gaussian x factors: gx[n·sx + i] = exp(−(x_i − τx)²/(2σ_v t_n)) over the
  // node's cell range (the y factor is computed per row).
  std::vector<float> gx;
  std::ptrdiff_t sx = 0;      // floats per gx node row and per accumulator (padded nx)
  std::vector<float> xs, ys;  // local cell-centre coordinates (padded)
  double resolution = 0.0;    // m
  float threshold = 0.0f;     // skip_threshold

  // Per row j: active lane-chunk range and flags (M_p > threshold), whether
  // every chunk of that range is active, the first bad M_p cell (-1: none)
  // and the statistics.
  std::vector<int> row_c_lo, row_c_hi, row_full, row_bad;
  std::vector<std::uint8_t> chunk_active;  // ny × chunks
  std::vector<std::int64_t> row_evals, row_cells;
  // Threads of the kernel's parallel region (its num_threads clause), and one
  // row accumulator (sx floats) and row node table per thread.
  int threads = 1;
  std::vector<float> acc;
  std::vector<UrgencyRowNodes> row_nodes;
};

}  // namespace spot

namespace spot::urgency_detail {

// The fast kernel (potential_urgency_simd.cc) on inputs the public entry
// (potential_urgency.cc) has checked and with w.nodes, w.samples filled: the
// node constants and buffers for this grid, then the Highway body on the best
// SIMD target. Returns the first row with a bad M_p value (its cell in
// w.row_bad[row]), or -1; fills w.row_cells, w.row_evals.
int potential_urgency_fast(ConstGridView potential_belief, const UrgencyParams& params,
                           GridView out, PotentialUrgency::Impl& w);

}  // namespace spot::urgency_detail

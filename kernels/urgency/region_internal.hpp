// Internal helpers of the disk-region kernels (kernels/urgency/region*.cc),
// shared by the scalar references and the fast DiskIntegrator.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "spot/grid.hpp"

namespace spot::detail {

// Throws InvalidArgument (prefixed with `where`) for an invalid or empty
// grid, a non-finite centre, or a radius not finite in (0, 1e6].
void require_disk_inputs(const char* where, ConstGridView urgency, double cx, double cy,
                         double radius);

// True when the disk of `radius` around (cx, cy) cannot meet the window
// (its bounding box is outside): value and gradient are then 0.
bool disk_misses_window(const GridGeometry& geometry, double cx, double cy, double radius);

// H(t) = ∫_0^t sqrt(r² − s²) ds = ½(t·h + r²·atan2(t, h)), h = sqrt(r² − t²),
// t clamped to [−r, r].
double circle_antiderivative(double t, double radius);

// Area of [x0, x1] × [y0, y1] ∩ the disk of `radius` centred at the origin.
double rect_disk_overlap(double x0, double x1, double y0, double y1, double radius);

// U at world point (x, y): bilinear on the cell-centre lattice, lattice
// indices clamped to the grid inside the window, 0 outside the window.
double bilinear_reference(ConstGridView urgency, double x, double y);

// What the SIMD kernels of kernels/urgency/region_simd.cc read: the integrator's
// buffers and geometry, plain pointers.
struct DiskKernelArgs {
  const double* prefix = nullptr;  // row prefix sums, prefix_stride doubles per row
  std::ptrdiff_t prefix_stride = 0;
  // The quad table: the bordered copy F of U (F(jj, ii) = U(clamp(ii − 1),
  // clamp(jj − 1)), field_stride = nx + 2 cells per row, ny + 2 rows) as row
  // pairs: row pair jj (0..ny) holds F(jj, ii), F(jj + 1, ii) at floats
  // 2·(jj·field_stride + ii) and + 1, so the 4 floats from 2·s, s = jj·stride + ii,
  // are the 2×2 corners (F(jj, ii), F(jj + 1, ii), F(jj, ii + 1), F(jj + 1, ii + 1)).
  const float* quads = nullptr;
  std::ptrdiff_t field_stride = 0;
  int nx = 0, ny = 0;
  double origin_x = 0.0, origin_y = 0.0, resolution = 0.0, radius = 0.0;
  const float* offset_x = nullptr;    // (r/res)·cos θ_k, zero-padded to contour_padded
  const float* offset_y = nullptr;    // (r/res)·sin θ_k
  const float* weight_x = nullptr;    // cos θ_k
  const float* weight_y = nullptr;    // sin θ_k
  std::ptrdiff_t contour_padded = 0;  // multiple of kContourPad
  double contour_scale = 0.0;         // ds = 2π r / N
  int bands_per_row = 1;              // m of (R1)
  bool series_exact = true;           // r >= 32·res/m: every band's Δφ <= 0.2507
  bool gathers = false;               // read the tables by gathers on every target (the
                                      // previous schedule; the same values)
};

// Contour arrays are padded with zeros to a multiple of this many floats (the
// widest vector), so the SIMD loop needs no tail.
inline constexpr std::ptrdiff_t kContourPad = 16;

// Values (R1) and/or contour gradients (R2) of n centres on the best SIMD
// target (region_simd.cc, HWY_DYNAMIC_DISPATCH of DiskEvaluateImpl); a null
// values or gradients pointer skips that output.
void disk_evaluate_fast(const DiskKernelArgs& a, const std::array<double, 2>* centres,
                        std::int64_t n, double* values, std::array<double, 2>* gradients);

}  // namespace spot::detail

// Internal helpers of the visible-region kernels (kernels/urgency/visible_region*.cc),
// shared by the scalar reference and the fast VisibleRegion (R4): the ray
// tables and the fixed-point start of a query, computed once so that both
// walk exactly the same cells.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "spot/grid.hpp"
#include "spot/visible_region.hpp"

namespace spot::detail {

// Fixed point of the sample positions: 1/65536 of a cell.
inline constexpr int kVisibleFixedBits = 16;
inline constexpr double kVisibleFixedOne = 65536.0;
// Largest window side (blocks) plus twice the range (blocks) that the int32
// positions hold without overflow.
inline constexpr int kVisibleMaxCells = 32767;
// The value of a wall block (Ū >= 0 elsewhere).
inline constexpr float kVisibleWall = -1.0f;

// The blocks' grid of (R4) over `grid` with c cells per block side: the same
// origin, resolution c·res, ⌈nx/c⌉ × ⌈ny/c⌉ blocks.
GridGeometry visible_blocks_geometry(const GridGeometry& grid, int c);

// Throws InvalidArgument unless urgency and occupied are non-empty with the
// same geometry and strides >= nx.
void require_visible_grids(const char* where, ConstGridView urgency, ConstGridView occupied);

// The tables of (R4) for `params` on the blocks' grid `blocks`: du holds 4K int32 (step x,
// step y, half step x, half step y per ray, each array K long, in 1/65536
// cell), weight holds M floats ρ_m·Δρ·Δθ (m²), *step_m the Δρ in metres.
// Validates (throws InvalidArgument naming `where`): params, the sample
// count, the window size.
void visible_tables(const char* where, const GridGeometry& geometry,
                    const VisibleRegionParams& params, std::vector<std::int32_t>& du,
                    std::vector<float>& weight, double* step_m);

// The fixed-point block coordinates of (x, y) on the blocks' grid:
// round((x − origin)/(c·res) · 2^16).
// False when (x, y) is so far outside the window that no sample can fall
// inside it (then V = 0); otherwise *u, *v fit int32 with room for the
// walk's overflow margin.
bool visible_start(const GridGeometry& geometry, double x, double y, double range, std::int32_t* u,
                   std::int32_t* v);

// What the SIMD kernel reads.
struct VisibleKernelArgs {
  const float* blocks = nullptr;  // Ū or kVisibleWall, geometry.nx per row
  GridGeometry geometry{};        // the blocks'
  double range = 0.0;
  int rays = 0;                      // K (a multiple of 16)
  int samples = 0;                   // M
  const std::int32_t* du = nullptr;  // 4K: step x, step y, half x, half y
  const float* weight = nullptr;     // M
};

// (R4) at n points on the best SIMD target (visible_region_simd.cc).
void visible_evaluate_fast(const VisibleKernelArgs& a, const std::array<double, 2>* points,
                           std::int64_t n, double* values);

}  // namespace spot::detail

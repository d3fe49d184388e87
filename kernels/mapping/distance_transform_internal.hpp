// Internal to kernels/mapping/distance_transform*.cc (docs/model.md (D1)):
// the input checks shared by the public entry and the reference, the fast
// body's entry, the scratch layout and schedule choice, and the exact integer
// lower envelope of one row (phase 2 of schedule B, shared by every SIMD
// target).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>

#include "spot/distance_field.hpp"
#include "spot/grid.hpp"

namespace spot::detail {

// Throws InvalidArgument (prefixed with `function`) unless both views have a
// valid geometry, non-null data and stride >= nx (when not empty), and
// distance matches occupied in nx, ny and resolution.
void validate_distance_pair(const char* function, ConstGridView occupied, GridView distance);

// (D1) (signed_field: (D2)) by the fast kernel on checked, non-empty inputs:
// the workspace grown for this grid, then both phases on the best SIMD target
// (HWY_DYNAMIC_DISPATCH of DistanceTransformImpl, distance_transform_simd.cc).
void distance_transform_fast(ConstGridView occupied, GridView distance,
                             DistanceTransformWorkspace& workspace, bool signed_field);

// Column distance (cells) of a column that holds no site; larger than any
// real one (kMaxGridSide) and far from int32 overflow after a few +1.
inline constexpr std::int32_t kNoSite = 1 << 28;

// Row distance of schedule A (int16) where a row holds no site; larger than
// any real one (grid sides are at most kMaxGridSide = 8192).
inline constexpr std::int16_t kNoSite16 = 0x7FFF;

// Columns per block of schedule B's column sweeps (a multiple of every SIMD
// width).
inline constexpr int kColumnBlock = 64;

// Aligns p up to a 64-byte boundary (the buffers carry 64 bytes of slack).
template <typename T>
T* align64(T* p) {
  const auto a = reinterpret_cast<std::uintptr_t>(p);
  return reinterpret_cast<T*>((a + 63) / 64 * 64);
}

// Most columns the lockstep envelope of schedule A handles at once (one per
// lane; 16 for AVX-512); the workspace is sized for it.
inline constexpr int kMaxLanes = 16;

// Column blocks the lockstep envelope runs at once (independent dependency
// chains that interleave).
inline constexpr int kBlocksPerStep = 2;

// Per-thread scratch sizes of the fast transform and the schedule it takes.
struct DistanceTransformLayout {
  std::ptrdiff_t bits_stride = 0;  // uint64 words: one row's occupancy bits (schedule A)
  // int32: kBlocksPerStep link arrays of 2^shift·kMaxLanes (schedule A) or
  // the scalar envelope's v, f of nx + 1 each (B).
  std::ptrdiff_t envelope_stride = 0;
  std::ptrdiff_t scratch_stride = 0;  // floats: one row of d²_free (B)
  int lockstep_shift = -1;            // >= 0: schedule A with this packing shift
};

// Schedule A packs F << shift | site into an int32 with 2^shift > ny (site
// 2^shift − 1 means "none"), and needs F <= (nx − 1)² + (ny − 1)² below
// 2^(31 − shift); else schedule B.
inline DistanceTransformLayout distance_transform_layout(int nx, int ny) {
  DistanceTransformLayout l;
  int shift = 0;
  while ((1 << shift) <= ny) ++shift;
  const std::int64_t far =
      static_cast<std::int64_t>(nx - 1) * (nx - 1) + static_cast<std::int64_t>(ny - 1) * (ny - 1);
  l.lockstep_shift = (far << shift) < (std::int64_t{1} << 31) ? shift : -1;
  // Whole cache lines per thread (no false sharing between threads).
  l.bits_stride = ((nx + 63) / 64 + 1 + 7) / 8 * 8;
  const std::ptrdiff_t a =
      l.lockstep_shift >= 0 ? (std::ptrdiff_t{kBlocksPerStep} << shift) * kMaxLanes : 0;
  const std::ptrdiff_t b = 2 * (static_cast<std::ptrdiff_t>(nx) + 1);
  l.envelope_stride = a > b ? a : b;
  l.envelope_stride =
      (l.envelope_stride + 16 * kBlocksPerStep - 1) / (16 * kBlocksPerStep) * (16 * kBlocksPerStep);
  l.scratch_stride = (static_cast<std::ptrdiff_t>(nx) + 15) / 16 * 16;
  return l;
}

// Smallest integer >= n / d, for d > 0.
inline std::int32_t ceil_div(std::int32_t n, std::int32_t d) {
  const std::int32_t q = n / d;  // truncates towards 0: the ceiling for n <= 0
  return q + (n % d > 0 ? 1 : 0);
}

struct EnvelopeRow {
  int sites = 0;               // sites with a column distance < kNoSite
  bool has_zero_site = false;  // some site at column distance 0 (an occupied cell in this row)
};

// d2[x] = min over sites q of g[q]² + (x − q)² for x in [0, n), as float
// (+inf where there is no site at all): the lower envelope of parabolas of
// Felzenszwalb–Huttenlocher, with the "hidden parabola" test and the region
// boundaries in exact integer arithmetic. g[q] < kNoSite marks a site (and
// g[q] <= kMaxGridSide then). `v` and `f` hold n entries each.
// Envelope test: with sites a < b < q on the stack and F(p) = g[p]² + p², b
// is hidden when the b–q intersection is not right of the a–b one:
//   (F(q) − F(b))·(b − a) <= (F(b) − F(a))·(q − b).
// Region of stack entry m >= 1 starts at ceil((F_m − F_{m−1}) / (2(v_m − v_{m−1}))).
inline EnvelopeRow envelope_row(const std::int32_t* g, int n, std::int32_t* v, std::int32_t* f,
                                float* d2) {
  EnvelopeRow result;
  int k = -1;
  for (int q = 0; q < n; ++q) {
    const std::int32_t gq = g[q];
    if (gq >= kNoSite) continue;
    result.has_zero_site |= gq == 0;
    const std::int32_t fq = gq * gq + q * q;
    while (k > 0) {
      const std::int64_t lhs = static_cast<std::int64_t>(fq - f[k]) * (v[k] - v[k - 1]);
      const std::int64_t rhs = static_cast<std::int64_t>(f[k] - f[k - 1]) * (q - v[k]);
      if (lhs > rhs) break;
      --k;
    }
    ++k;
    v[k] = q;
    f[k] = fq;
  }
  result.sites = k + 1;
  if (k < 0) {
    for (int x = 0; x < n; ++x) d2[x] = std::numeric_limits<float>::infinity();
    return result;
  }
  int begin = 0;
  for (int m = 0; m <= k; ++m) {
    int end = n;
    if (m < k) {
      const std::int32_t s = ceil_div(f[m + 1] - f[m], 2 * (v[m + 1] - v[m]));
      end = s < begin ? begin : (s > n ? n : s);
    }
    const std::int32_t vm = v[m];
    const std::int32_t g2 = f[m] - vm * vm;
    for (int x = begin; x < end; ++x) {
      const std::int32_t dx = x - vm;
      d2[x] = static_cast<float>(dx * dx + g2);
    }
    begin = end;
  }
  return result;
}

}  // namespace spot::detail

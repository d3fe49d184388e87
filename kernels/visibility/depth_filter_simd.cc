// The depth filter's fast kernels (include/spot/depth_filter.hpp, M0): the
// noise test's counts and the window median, Highway bodies and the schedule
// around them (entries depth_filter.cc, definitions
// depth_filter_reference.cc).
//
// The noise test: five unaligned loads per vector of samples (the row
// shifted by −1, 0, +1 and the rows above and below), the validity of all
// five and the two comparisons as masks, CountTrue per vector.
// The median: a sorting network over the K = (2r+1)² window values, one
// vector of K adjacent pixels at a time. The network is Batcher's odd-even
// merge sort of the next power of two, with the comparators that only touch
// the padding (+inf) left out and those that cannot reach rank ⌊K/2⌋ pruned
// at compile time (3×3: 24 min/max pairs, 5×5: 113, 7×7: 319). A vector whose window holds a
// pixel that is not a return (and the image border, r pixels wide) is
// finished pixel by pixel by the definition (median_at). Rows run on the
// team for large images; the result does not depend on the thread count.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/visibility/depth_filter_simd.cc"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "kernels/visibility/depth_filter_internal.hpp"

#ifndef SPOT_DEPTH_FILTER_NETWORK_ONCE
#define SPOT_DEPTH_FILTER_NETWORK_ONCE
#include <array>
#include <cstddef>
#include <cstdint>
#include <utility>

namespace spot::depth_filter_detail {

struct Exchange {
  int lo, hi;  // indices: min → lo, max → hi
};

// Batcher's odd-even merge sort of P = 2^m >= K values, restricted to the
// first K (the rest are +inf and never move) and pruned to the comparators
// that can reach output rank K/2.
template <int K>
struct MedianNetwork {
  static constexpr int kPow2 = K <= 16 ? 16 : K <= 32 ? 32 : 64;
  static constexpr int kCapacity = 600;  // >= Batcher's 543 comparators for 64
  struct List {
    std::array<Exchange, kCapacity> at{};
    int size = 0;
  };
  static constexpr List build() {
    List all;
    for (int p = 1; p < kPow2; p <<= 1) {
      for (int k = p; k >= 1; k >>= 1) {
        for (int j = k % p; j + k < kPow2; j += 2 * k) {
          for (int i = 0; i < k && i + j + k < kPow2; ++i) {
            const int a = i + j, b = i + j + k;
            if (a / (2 * p) == b / (2 * p) && b < K) all.at[all.size++] = {a, b};
          }
        }
      }
    }
    std::array<bool, 64> live{};
    live[K / 2] = true;
    std::array<bool, kCapacity> keep{};
    for (int c = all.size - 1; c >= 0; --c) {
      const Exchange e = all.at[c];
      if (live[e.lo] || live[e.hi]) {
        keep[c] = true;
        live[e.lo] = live[e.hi] = true;
      }
    }
    List kept;
    for (int c = 0; c < all.size; ++c) {
      if (keep[c]) kept.at[kept.size++] = all.at[c];
    }
    return kept;
  }
  static constexpr List kList = build();
};

}  // namespace spot::depth_filter_detail
#endif  // SPOT_DEPTH_FILTER_NETWORK_ONCE

HWY_BEFORE_NAMESPACE();
namespace spot {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Adds to *samples and *above the noise test's counts over the rows
// [v0, v1) (1 <= v0, v1 <= height − 1: each row reads the rows around it).
void NoiseCounts(const float* HWY_RESTRICT depth, std::ptrdiff_t stride, int width, int v0, int v1,
                 float slope, std::int64_t* samples, std::int64_t* above) {
  const hn::ScalableTag<float> d;
  const int N = static_cast<int>(hn::Lanes(d));
  const auto zero = hn::Zero(d), inf = hn::Inf(d), k = hn::Set(d, slope);
  const auto is_return = [&](const auto z) { return hn::And(hn::Gt(z, zero), hn::Lt(z, inf)); };
  const auto scalar_return = [](float z) { return z > 0.0f && z < HUGE_VALF; };
  std::int64_t ns = 0, na = 0;
  for (int v = v0; v < v1; ++v) {
    const float* HWY_RESTRICT row = depth + v * stride;
    int u = 1;
    for (; u + N <= width - 1; u += N) {
      const auto a = hn::LoadU(d, row + u - 1), b = hn::LoadU(d, row + u),
                 c = hn::LoadU(d, row + u + 1), up = hn::LoadU(d, row + u - stride),
                 down = hn::LoadU(d, row + u + stride);
      const auto valid = hn::And(
          hn::And(hn::And(is_return(a), is_return(b)), hn::And(is_return(c), is_return(up))),
          is_return(down));
      const auto twice = hn::Add(b, b), kb = hn::Mul(k, b);
      const auto across = hn::Gt(hn::Abs(hn::Sub(hn::Add(a, c), twice)), kb);
      const auto along = hn::Gt(hn::Abs(hn::Sub(hn::Add(up, down), twice)), kb);
      ns += static_cast<std::int64_t>(hn::CountTrue(d, valid));
      na += static_cast<std::int64_t>(hn::CountTrue(d, hn::And(valid, hn::And(across, along))));
    }
    for (; u + 1 < width; ++u) {
      const float a = row[u - 1], b = row[u], c = row[u + 1], up = row[u - stride],
                  down = row[u + stride];
      if (!(scalar_return(a) && scalar_return(b) && scalar_return(c) && scalar_return(up) &&
            scalar_return(down))) {
        continue;
      }
      ++ns;
      const float kb = slope * b;
      if (std::abs((a + c) - (b + b)) > kb && std::abs((up + down) - (b + b)) > kb) ++na;
    }
  }
  *samples += ns;
  *above += na;
}

#if !HWY_HAVE_SCALABLE
template <int A, int B, class V>
HWY_INLINE void CompareExchange(V* w) {
  const V lo = hn::Min(w[A], w[B]);
  w[B] = hn::Max(w[A], w[B]);
  w[A] = lo;
}

template <int K, class V, std::size_t... I>
HWY_INLINE void RunNetwork(V* w, std::index_sequence<I...>) {
  using Net = depth_filter_detail::MedianNetwork<K>;
  (CompareExchange<Net::kList.at[I].lo, Net::kList.at[I].hi>(w), ...);
}

// Row v of the median for columns [u0, u1) (u0 >= R, u1 <= width − R,
// R <= v < height − R); lanes whose window holds a non-return are left for
// the caller, flagged in fix[u − u0] (1) — the others are 0.
template <int R>
void MedianRowInterior(const float* HWY_RESTRICT depth, std::ptrdiff_t stride, int v, int u0,
                       int u1, float* HWY_RESTRICT out, std::uint8_t* HWY_RESTRICT fix) {
  constexpr int K = (2 * R + 1) * (2 * R + 1);
  constexpr int kCount = depth_filter_detail::MedianNetwork<K>::kList.size;
  const hn::ScalableTag<float> d;
  using V = hn::Vec<decltype(d)>;
  const int N = static_cast<int>(hn::Lanes(d));
  const auto zero = hn::Zero(d), inf = hn::Inf(d);
  int u = u0;
  for (; u + N <= u1; u += N) {
    V w[K];
    auto invalid = hn::FirstN(d, 0);
    int k = 0;
    for (int dy = -R; dy <= R; ++dy) {
      const float* HWY_RESTRICT row = depth + (v + dy) * stride + u;
      for (int dx = -R; dx <= R; ++dx, ++k) {
        w[k] = hn::LoadU(d, row + dx);
        invalid = hn::Or(invalid, hn::Not(hn::And(hn::Gt(w[k], zero), hn::Lt(w[k], inf))));
      }
    }
    RunNetwork<K>(w, std::make_index_sequence<kCount>());
    hn::StoreU(w[K / 2], d, out + u);
    if (hn::AllFalse(d, invalid)) {
      for (int i = 0; i < N; ++i) fix[u - u0 + i] = 0;
    } else {
      alignas(64) std::uint8_t bits[(HWY_MAX_BYTES / 4 + 7) / 8] = {};
      hn::StoreMaskBits(d, invalid, bits);
      for (int i = 0; i < N; ++i) fix[u - u0 + i] = (bits[i / 8] >> (i % 8)) & 1;
    }
  }
  for (; u < u1; ++u) fix[u - u0] = 1;
}
#endif  // !HWY_HAVE_SCALABLE

// Row v of the median over every column: interior vectors by the network,
// the rest (border, windows with a non-return, scalable targets) by the
// definition. fix: scratch of width bytes.
void MedianRow(const float* HWY_RESTRICT depth, std::ptrdiff_t stride, int width, int height,
               int radius, int v, float* HWY_RESTRICT out, std::uint8_t* HWY_RESTRICT fix) {
  const int r = radius;
  const bool interior_row = v >= r && v < height - r && width > 2 * r;
  int u0 = 0, u1 = 0;  // [u0, u1): columns the network handled (flagged in fix)
#if !HWY_HAVE_SCALABLE
  if (interior_row) {
    u0 = r;
    u1 = width - r;
    if (r == 1) MedianRowInterior<1>(depth, stride, v, u0, u1, out, fix);
    if (r == 2) MedianRowInterior<2>(depth, stride, v, u0, u1, out, fix);
    if (r == 3) MedianRowInterior<3>(depth, stride, v, u0, u1, out, fix);
  }
#else
  (void)interior_row;
#endif
  for (int u = 0; u < width; ++u) {
    if (u >= u0 && u < u1 && fix[u - u0] == 0) continue;
    out[u] =
        depth_filter_detail::median_at(depth, static_cast<int>(stride), width, height, r, u, v);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace spot
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <omp.h>

#include <vector>

#include "kernels/common/dispatch_internal.hpp"
#include "kernels/common/parallel.hpp"
#include "kernels/visibility/depth_filter_internal.hpp"

namespace spot {

HWY_EXPORT(NoiseCounts);
HWY_EXPORT(MedianRow);

namespace depth_filter_detail {

namespace {
// Pixels from which the median's rows run on the team (a 160×90 frame, ~15
// µs, stays on the calling thread).
constexpr std::int64_t kParallelMinPixels = 1 << 17;
// The widest row whose per-row scratch lives on the stack.
constexpr int kStackRow = 4096;
}  // namespace

void noise_counts_fast(const float* depth, int row_stride, int width, int height, float slope,
                       std::int64_t* samples, std::int64_t* above) {
  detail::apply_target_from_env();
  *samples = 0;
  *above = 0;
  if (height < 3) return;
  HWY_DYNAMIC_DISPATCH(NoiseCounts)(depth, row_stride, width, 1, height - 1, slope, samples, above);
}

void median_fast(const float* depth, int row_stride, int width, int height, int radius, float* out,
                 int out_stride) {
  detail::apply_target_from_env();
  // Per-thread scratch: the row's "finish by the definition" flags.
  const auto with_scratch = [width](auto&& body) {
    std::uint8_t stack_fix[kStackRow];
    std::vector<std::uint8_t> heap_fix;
    std::uint8_t* fix = stack_fix;
    if (width > kStackRow) {
      heap_fix.resize(static_cast<std::size_t>(width));
      fix = heap_fix.data();
    }
    body(fix);
  };
  const auto row = [&](int v, std::uint8_t* fix) {
    HWY_DYNAMIC_DISPATCH(MedianRow)
    (depth, row_stride, width, height, radius, v, out + static_cast<std::ptrdiff_t>(v) * out_stride,
     fix);
  };
  const std::int64_t pixels = static_cast<std::int64_t>(width) * height;
  if (pixels >= kParallelMinPixels && detail::team_worthwhile()) {
    // Rows claimed in chunks (a late thread holds back at most one chunk).
#pragma omp parallel
    with_scratch([&](std::uint8_t* fix) {
#pragma omp for schedule(dynamic, 8)
      for (int v = 0; v < height; ++v) row(v, fix);
    });
  } else {
    with_scratch([&](std::uint8_t* fix) {
      for (int v = 0; v < height; ++v) row(v, fix);
    });
  }
}

}  // namespace depth_filter_detail

}  // namespace spot
#endif  // HWY_ONCE

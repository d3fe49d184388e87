// The depth filter's fast kernels (include/spot/depth_filter.hpp, M0): the
// noise test's counts and the window median, Highway bodies and the schedule
// around them (entries depth_filter.cc, definitions
// depth_filter_reference.cc).
//
// The noise test: five unaligned loads per vector of samples (the row
// shifted by −1, 0, +1 and the rows above and below), the validity of all
// five and the two comparisons as masks, CountTrue per vector.
// The median: a sorting network over the K = (2r+1)² window values, one
// vector of N adjacent pixels at a time. The network is Batcher's odd-even
// merge sort of the next power of two, with the comparators that only touch
// the padding (+inf) left out and those that cannot reach rank ⌊K/2⌋ pruned
// at compile time. Pixels that are not returns enter as +inf and each lane
// picks the rank of its own count of returns, so windows with holes and the
// image border (padded with non-returns) take the same path. Rows run on
// the team for large images; the result does not depend on the thread count.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/visibility/depth_filter_simd.cc"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

#include <algorithm>
#include <cmath>
#include <limits>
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
// that can reach the output ranks 0…K/2 (the lower median of n <= K values
// has rank ⌊(n − 1)/2⌋ <= K/2).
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
    for (int rank = 0; rank <= K / 2; ++rank) live[rank] = true;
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

template <int K, int kStart, class V, std::size_t... I>
HWY_INLINE void RunChunk(V* w, std::index_sequence<I...>) {
  using Net = depth_filter_detail::MedianNetwork<K>;
  (CompareExchange<Net::kList.at[kStart + I].lo, Net::kList.at[kStart + I].hi>(w), ...);
}

// The network's comparators in order, unrolled, in folds of at most 128
// (clang limits a fold expression's nesting to 256; 7×7 has 352).
template <int K, int kStart = 0, class V>
HWY_INLINE void RunNetwork(V* w) {
  constexpr int kCount = depth_filter_detail::MedianNetwork<K>::kList.size;
  if constexpr (kStart < kCount) {
    constexpr int kChunk = kCount - kStart < 128 ? kCount - kStart : 128;
    RunChunk<K, kStart>(w, std::make_index_sequence<kChunk>());
    RunNetwork<K, kStart + kChunk>(w);
  }
}

// Rows [v0, v1) of the median. Per row, the 2R + 1 source rows are copied
// into `scratch` with R NaN (not a return) on the left and at least R + N on
// the right, rows outside the image all NaN, so that every pixel (border
// included) reads a full window: the non-returns become +inf (they sort
// last), n counts the returns, and the lane takes sorted rank ⌊(n − 1)/2⌋.
template <int R>
void MedianRowsT(const float* HWY_RESTRICT depth, std::ptrdiff_t stride, int width, int height,
                 int v0, int v1, float* HWY_RESTRICT out, std::ptrdiff_t out_stride,
                 float* HWY_RESTRICT scratch) {
  constexpr int K = (2 * R + 1) * (2 * R + 1);
  const hn::ScalableTag<float> d;
  using V = hn::Vec<decltype(d)>;
  const int N = static_cast<int>(hn::Lanes(d));
  const std::ptrdiff_t padded = width + 2 * R + N;
  float* HWY_RESTRICT tail = scratch + (2 * R + 1) * padded;  // N floats
  const auto zero = hn::Zero(d), inf = hn::Inf(d), one = hn::Set(d, 1.0f), half = hn::Set(d, 0.5f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = v0; v < v1; ++v) {
    for (int dy = 0; dy <= 2 * R; ++dy) {
      float* row = scratch + dy * padded;
      const int y = v + dy - R;
      std::fill(row, row + padded, nan);
      if (y >= 0 && y < height) std::copy(depth + y * stride, depth + y * stride + width, row + R);
    }
    float* HWY_RESTRICT out_row = out + v * out_stride;
    for (int u = 0; u < width; u += N) {
      V w[K];
      auto count = zero;
      int k = 0;
      for (int dy = 0; dy <= 2 * R; ++dy) {
        const float* HWY_RESTRICT row = scratch + dy * padded + u;
        for (int dx = 0; dx <= 2 * R; ++dx, ++k) {
          const auto z = hn::LoadU(d, row + dx);
          const auto valid = hn::And(hn::Gt(z, zero), hn::Lt(z, inf));
          w[k] = hn::IfThenElse(valid, z, inf);
          count = hn::Add(count, hn::IfThenElseZero(valid, one));
        }
      }
      const auto centre = hn::LoadU(d, scratch + R * padded + u + R);
      RunNetwork<K>(w);
      const auto rank = hn::Floor(hn::Mul(hn::Sub(count, one), half));
      auto median = w[0];
      for (int i = 1; i <= K / 2; ++i) {
        median = hn::IfThenElse(hn::Eq(rank, hn::Set(d, static_cast<float>(i))), w[i], median);
      }
      const auto result =
          hn::IfThenElse(hn::And(hn::Gt(centre, zero), hn::Lt(centre, inf)), median, centre);
      if (u + N <= width) {
        hn::StoreU(result, d, out_row + u);
      } else {
        hn::StoreU(result, d, tail);
        std::copy(tail, tail + (width - u), out_row + u);
      }
    }
  }
}
#endif  // !HWY_HAVE_SCALABLE

// Rows [v0, v1) of the median; scratch: (2r + 2)·(width + 2r + N) floats. On a
// scalable target (SVE, RVV: no arrays of vectors) pixel by pixel by the
// definition.
void MedianRows(const float* HWY_RESTRICT depth, std::ptrdiff_t stride, int width, int height,
                int radius, int v0, int v1, float* HWY_RESTRICT out, std::ptrdiff_t out_stride,
                float* HWY_RESTRICT scratch) {
#if !HWY_HAVE_SCALABLE
  if (radius == 1) MedianRowsT<1>(depth, stride, width, height, v0, v1, out, out_stride, scratch);
  if (radius == 2) MedianRowsT<2>(depth, stride, width, height, v0, v1, out, out_stride, scratch);
  if (radius == 3) MedianRowsT<3>(depth, stride, width, height, v0, v1, out, out_stride, scratch);
#else
  (void)scratch;
  for (int v = v0; v < v1; ++v) {
    for (int u = 0; u < width; ++u) {
      out[v * out_stride + u] = depth_filter_detail::median_at(depth, static_cast<int>(stride),
                                                               width, height, radius, u, v);
    }
  }
#endif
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
HWY_EXPORT(MedianRows);

namespace depth_filter_detail {

namespace {
// Pixels from which the median's rows run on the team (a 160×90 frame, ~15
// µs, stays on the calling thread).
constexpr std::int64_t kParallelMinPixels = 1 << 17;
// The widest row whose scratch lives on the stack (~70 KB); wider frames
// allocate it per call.
constexpr int kStackRow = 2048;
// Upper bound of the float lanes of any target.
constexpr int kMaxLanes = HWY_MAX_BYTES / sizeof(float);
// Rows per claimed block on the team.
constexpr int kRowChunk = 8;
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
  // Per thread: 2r + 1 padded rows and a tail (MedianRowsT), on the stack
  // up to kStackRow columns.
  const std::size_t floats = static_cast<std::size_t>(2 * radius + 2) *
                             (static_cast<std::size_t>(width) + 2 * radius + kMaxLanes);
  const auto with_scratch = [&](auto&& body) {
    alignas(64) float stack_scratch[(2 * 3 + 2) * (kStackRow + 2 * 3 + kMaxLanes)];
    std::vector<float> heap_scratch;
    float* scratch = stack_scratch;
    if (width > kStackRow) {
      heap_scratch.resize(floats);
      scratch = heap_scratch.data();
    }
    body(scratch);
  };
  const auto rows = [&](int v0, int v1, float* scratch) {
    HWY_DYNAMIC_DISPATCH(MedianRows)
    (depth, row_stride, width, height, radius, v0, v1, out, out_stride, scratch);
  };
  const std::int64_t pixels = static_cast<std::int64_t>(width) * height;
  if (pixels >= kParallelMinPixels && detail::team_worthwhile()) {
    // Blocks of rows claimed one at a time (a late thread holds back one).
#pragma omp parallel
    with_scratch([&](float* scratch) {
#pragma omp for schedule(dynamic, 1)
      for (int v = 0; v < height; v += kRowChunk) rows(v, std::min(height, v + kRowChunk), scratch);
    });
  } else {
    with_scratch([&](float* scratch) { rows(0, height, scratch); });
  }
}

}  // namespace depth_filter_detail

}  // namespace spot
#endif  // HWY_ONCE

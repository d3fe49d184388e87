// Gaussian diffusion of the potential belief M_p (docs/model.md B1, B2): the
// Highway body of GaussianDiffusion::apply (kernels/belief/diffusion.cc), the
// fast separable kernel
//   horizontal pass  T[j][i] = Σ_m w_m · F[j][i+m−R]   (SIMD over i)
//   vertical pass    F[j][i] = Σ_m w_m · T[j+m−R][i]   (SIMD over i, tiled)
// with F = border outside the grid. The maths is those two lines (the
// definition is diffuse_reference, diffusion_reference.cc); the rest is the
// schedule: symmetric taps (w_m = w_{2R−m}, one FMA per tap pair),
// register-blocked rows with sliding windows so that each source vector is
// loaded about once per block, one OpenMP region for both passes.
// On AVX-512 with a 64-byte aligned field, the horizontal pass is done as a
// vertical pass on the transpose (both passes vertical, each writing its
// result transposed in 16×16 register tiles: F → (V F)ᵀ → (V (V F)ᵀ)ᵀ):
// the raw AVX-512 transposes and tile kernels are in diffusion_avx512-inl.h,
// the band split and its lock-free pass-1-done flags in diffusion_bands-inl.h.
// Elsewhere the horizontal pass runs on rows (or on 16-row tiles transposed
// into L1 on AVX-512 for unaligned caller views). Every output cell is
// computed by the same instruction sequence whatever the thread count, so
// results are bit-identical across threads.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/belief/diffusion_simd.cc"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

#include "kernels/common/parallel.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <new>
#include <thread>

HWY_BEFORE_NAMESPACE();
namespace spot {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Scalar tail of one output value at position p of a padded row: the same
// pairing of taps as the vector body.
inline float HorizontalTap(const float* pad, const float* w, int r, int p) {
  float acc = w[r] * pad[p + r];
  for (int m = 0; m < r; ++m) acc = std::fma(w[m], pad[p + m] + pad[p + 2 * r - m], acc);
  return acc;
}

// out[i] = Σ_m w_m pad[i+m], i < n; `pad` has n + 2r floats plus slack of one
// vector; `out` may be written up to n rounded up to the vector length.
void HorizontalRow(const float* HWY_RESTRICT pad, float* HWY_RESTRICT out, int n,
                   const float* HWY_RESTRICT w, int r) {
  const hn::ScalableTag<float> d;
  const int N = static_cast<int>(hn::Lanes(d));
  const auto wc = hn::Set(d, w[r]);
  int i = 0;
  for (; i + 4 * N <= n; i += 4 * N) {
    auto a0 = hn::Mul(wc, hn::LoadU(d, pad + i + r));
    auto a1 = hn::Mul(wc, hn::LoadU(d, pad + i + N + r));
    auto a2 = hn::Mul(wc, hn::LoadU(d, pad + i + 2 * N + r));
    auto a3 = hn::Mul(wc, hn::LoadU(d, pad + i + 3 * N + r));
    for (int m = 0; m < r; ++m) {
      const auto wm = hn::Set(d, w[m]);
      const float* lo = pad + i + m;
      const float* hi = pad + i + 2 * r - m;
      a0 = hn::MulAdd(wm, hn::Add(hn::LoadU(d, lo), hn::LoadU(d, hi)), a0);
      a1 = hn::MulAdd(wm, hn::Add(hn::LoadU(d, lo + N), hn::LoadU(d, hi + N)), a1);
      a2 = hn::MulAdd(wm, hn::Add(hn::LoadU(d, lo + 2 * N), hn::LoadU(d, hi + 2 * N)), a2);
      a3 = hn::MulAdd(wm, hn::Add(hn::LoadU(d, lo + 3 * N), hn::LoadU(d, hi + 3 * N)), a3);
    }
    hn::StoreU(a0, d, out + i);
    hn::StoreU(a1, d, out + i + N);
    hn::StoreU(a2, d, out + i + 2 * N);
    hn::StoreU(a3, d, out + i + 3 * N);
  }
  // Remaining whole and partial vectors: `out` is a padded scratch row and
  // `pad` has a vector of slack, so full-vector loads and stores are safe.
  for (; i < n; i += N) {
    auto a = hn::Mul(wc, hn::LoadU(d, pad + i + r));
    for (int m = 0; m < r; ++m) {
      a = hn::MulAdd(hn::Set(d, w[m]),
                     hn::Add(hn::LoadU(d, pad + i + m), hn::LoadU(d, pad + i + 2 * r - m)), a);
    }
    hn::StoreU(a, d, out + i);
  }
}

// Scalar value of the vertical pass at column i for the output row whose
// taps are rows[0..2R] (same pairing of taps as the vector code).
inline float VerticalTap(const float* const* rows, const float* w, int r, int i) {
  float acc = w[r] * rows[r][i];
  for (int m = 0; m < r; ++m) acc = std::fma(w[m], rows[m][i] + rows[2 * r - m][i], acc);
  return acc;
}

// One output row of the vertical pass over columns [0, nx): rows[m] points
// at the source row for tap m (a border row where j+m−R is outside).
// Columns past the last whole vector (i >= vec_end) are done in scalar code,
// so the caller's row padding is never written.
void VerticalRow(const float* const* HWY_RESTRICT rows, float* HWY_RESTRICT out, int nx,
                 int vec_end, const float* HWY_RESTRICT w, int r, int i0 = 0) {
  const hn::ScalableTag<float> d;
  const int N = static_cast<int>(hn::Lanes(d));
  const auto wc = hn::Set(d, w[r]);
  int i = i0;
  for (; i < vec_end; i += N) {
    auto a = hn::Mul(wc, hn::Load(d, rows[r] + i));
    for (int m = 0; m < r; ++m) {
      a = hn::MulAdd(hn::Set(d, w[m]),
                     hn::Add(hn::Load(d, rows[m] + i), hn::Load(d, rows[2 * r - m] + i)), a);
    }
    hn::StoreU(a, d, out + (i - i0));
  }
  for (; i < nx; ++i) out[i - i0] = VerticalTap(rows, w, r, i);
}

// The register-blocked kernels (VerticalBlock, VerticalBlockFixed) hold
// arrays of vectors: fixed-width targets only (SVE vectors are sizeless).
#if !HWY_HAVE_SCALABLE
// kBlock consecutive output rows of the vertical pass. src[s], s = 0 ..
// 2R + kBlock − 1, are the source rows j0 − R .. j0 + kBlock − 1 + R; out[k]
// is output row j0 + k. For each column vector the taps slide over two
// register windows (one moving down for the low partner of each tap pair,
// one moving up for the high partner), so each source vector is loaded once
// per block instead of once per tap: ~(2R + kBlock)/kBlock loads per output
// vector instead of 2R + 1. Same pairing and order of operations as
// VerticalRow, hence bit-identical results.
template <int kBlock>
void VerticalBlock(const float* const* HWY_RESTRICT src, float* const* HWY_RESTRICT out, int nx,
                   int vec_end, const float* HWY_RESTRICT w, int r, int i0 = 0) {
  const hn::ScalableTag<float> d;
  using V = hn::Vec<decltype(d)>;
  const int N = static_cast<int>(hn::Lanes(d));
  const auto wc = hn::Set(d, w[r]);
  for (int i = i0; i < vec_end; i += N) {
    V acc[kBlock], lo[kBlock], hi[kBlock];
#pragma GCC unroll 16
    for (int k = 0; k < kBlock; ++k) {
      acc[k] = hn::Mul(wc, hn::Load(d, src[r + k] + i));
      lo[k] = hn::Load(d, src[k] + i);          // x[j0 + k − R + m], m = 0
      hi[k] = hn::Load(d, src[2 * r + k] + i);  // x[j0 + k + R − m], m = 0
    }
    for (int m = 0; m < r; ++m) {
      const auto wm = hn::Set(d, w[m]);
#pragma GCC unroll 16
      for (int k = 0; k < kBlock; ++k) acc[k] = hn::MulAdd(wm, hn::Add(lo[k], hi[k]), acc[k]);
      if (m + 1 == r) break;
        // Slide: lo moves one row down, hi one row up.
#pragma GCC unroll 16
      for (int k = 0; k + 1 < kBlock; ++k) lo[k] = lo[k + 1];
      lo[kBlock - 1] = hn::Load(d, src[kBlock + m] + i);
#pragma GCC unroll 16
      for (int k = kBlock - 1; k > 0; --k) hi[k] = hi[k - 1];
      hi[0] = hn::Load(d, src[2 * r - m - 1] + i);
    }
#pragma GCC unroll 16
    for (int k = 0; k < kBlock; ++k) hn::StoreU(acc[k], d, out[k] + (i - i0));
  }
  for (int k = 0; k < kBlock; ++k) {
    for (int i = vec_end; i < nx; ++i) out[k][i - i0] = VerticalTap(src + k, w, r, i);
  }
}

// VerticalBlock with the kernel radius known at compile time: the tap loop
// unrolls completely, so the sliding windows become plain register renaming
// (no moves). Same pairing and order of operations as VerticalBlock.
template <int kBlock, int R>
void VerticalBlockFixed(const float* const* HWY_RESTRICT src, float* const* HWY_RESTRICT out,
                        int nx, int vec_end, const float* HWY_RESTRICT w, int i0 = 0) {
  const hn::ScalableTag<float> d;
  using V = hn::Vec<decltype(d)>;
  const int N = static_cast<int>(hn::Lanes(d));
  const auto wc = hn::Set(d, w[R]);
  for (int i = i0; i < vec_end; i += N) {
    V acc[kBlock];
#pragma GCC unroll 16
    for (int k = 0; k < kBlock; ++k) acc[k] = hn::Mul(wc, hn::Load(d, src[R + k] + i));
#pragma GCC unroll 64
    for (int m = 0; m < R; ++m) {
      const auto wm = hn::Set(d, w[m]);
#pragma GCC unroll 16
      for (int k = 0; k < kBlock; ++k) {
        acc[k] = hn::MulAdd(
            wm, hn::Add(hn::Load(d, src[k + m] + i), hn::Load(d, src[k + 2 * R - m] + i)), acc[k]);
      }
    }
#pragma GCC unroll 16
    for (int k = 0; k < kBlock; ++k) hn::StoreU(acc[k], d, out[k] + (i - i0));
  }
  for (int k = 0; k < kBlock; ++k) {
    for (int i = vec_end; i < nx; ++i) out[k][i - i0] = VerticalTap(src + k, w, R, i);
  }
}

#else  // HWY_HAVE_SCALABLE
// The scalable targets' VerticalBlockFixed: four consecutive output rows,
// src[s], s = 0 .. 2R + 3, and out[k] as in VerticalBlock, with four named
// accumulators (sizeless vectors cannot form an array). With the tap loop
// unrolled, the rows' shared source vectors are loaded once per column
// vector. Same pairing and order of operations as VerticalRow, hence the
// same values.
template <int R>
void VerticalQuadFixed(const float* const* HWY_RESTRICT src, float* const* HWY_RESTRICT out, int nx,
                       int vec_end, const float* HWY_RESTRICT w, int i0) {
  const hn::ScalableTag<float> d;
  const int N = static_cast<int>(hn::Lanes(d));
  const auto wc = hn::Set(d, w[R]);
  for (int i = i0; i < vec_end; i += N) {
    auto a0 = hn::Mul(wc, hn::Load(d, src[R] + i));
    auto a1 = hn::Mul(wc, hn::Load(d, src[R + 1] + i));
    auto a2 = hn::Mul(wc, hn::Load(d, src[R + 2] + i));
    auto a3 = hn::Mul(wc, hn::Load(d, src[R + 3] + i));
#pragma GCC unroll 64
    for (int m = 0; m < R; ++m) {
      const auto wm = hn::Set(d, w[m]);
      const auto tap = [&](int k) {
        return hn::Add(hn::Load(d, src[k + m] + i), hn::Load(d, src[k + 2 * R - m] + i));
      };
      a0 = hn::MulAdd(wm, tap(0), a0);
      a1 = hn::MulAdd(wm, tap(1), a1);
      a2 = hn::MulAdd(wm, tap(2), a2);
      a3 = hn::MulAdd(wm, tap(3), a3);
    }
    hn::StoreU(a0, d, out[0] + (i - i0));
    hn::StoreU(a1, d, out[1] + (i - i0));
    hn::StoreU(a2, d, out[2] + (i - i0));
    hn::StoreU(a3, d, out[3] + (i - i0));
  }
  for (int k = 0; k < 4; ++k) {
    for (int i = vec_end; i < nx; ++i) out[k][i - i0] = VerticalTap(src + k, w, R, i);
  }
}
#endif  // HWY_HAVE_SCALABLE

// (Re-evaluated for every target that foreach_target.h compiles.)
#undef SPOT_DIFFUSION_TRANSPOSED_HORIZONTAL
// Picks the unrolled instantiation for the default radius (R = 18: σ = 4.47
// cells cut at 4σ), the generic loop otherwise.
// Only the default radius is unrolled (each instantiation is large; under
// the sanitizers none is, to keep the asan build's compile time sane).
// On the scalable targets: four rows at a time by VerticalQuadFixed at the
// default radius, the rows one by one by VerticalRow otherwise (the same
// pairing and order of operations, so the same values).
template <int kBlock>
void VerticalBlockAny(const float* const* src, float* const* out, int nx, int vec_end,
                      const float* w, int r, int i0 = 0) {
#if HWY_HAVE_SCALABLE
#if !defined(__SANITIZE_ADDRESS__)
  if (r == 18 && kBlock % 4 == 0) {
    for (int k = 0; k < kBlock; k += 4) VerticalQuadFixed<18>(src + k, out + k, nx, vec_end, w, i0);
    return;
  }
#endif
  for (int k = 0; k < kBlock; ++k) VerticalRow(src + k, out[k], nx, vec_end, w, r, i0);
#else
#if !defined(__SANITIZE_ADDRESS__)
  if (r == 18) return VerticalBlockFixed<kBlock, 18>(src, out, nx, vec_end, w, i0);
#endif
  VerticalBlock<kBlock>(src, out, nx, vec_end, w, r, i0);
#endif
}

#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
#define SPOT_DIFFUSION_TRANSPOSED_HORIZONTAL 1
// The AVX-512 helpers, then the band schedule that uses them (both are
// per-target fragments, included here inside HWY_NAMESPACE once per target).
#include "kernels/belief/diffusion_avx512-inl.h"
#include "kernels/belief/diffusion_bands-inl.h"
#endif

// Both passes in one OpenMP region. scratch: ny rows of `sstride` floats;
// pads: one padded row buffer of `pad_len` floats per thread; border_row:
// sstride floats equal to `border`.
void DiffuseImpl(float* field, std::ptrdiff_t stride, int nx, int ny, const float* w, int r,
                 float border, float* scratch, std::ptrdiff_t sstride, float* pads,
                 std::ptrdiff_t pad_len, const float* border_row, std::ptrdiff_t bstride,
                 int max_threads, std::uint64_t* flags, std::uint64_t epoch) {
  const bool parallel = static_cast<long>(nx) * ny * (2 * r + 1) > 200000 && max_threads > 1;
#if SPOT_DIFFUSION_TRANSPOSED_HORIZONTAL
  if (reinterpret_cast<std::uintptr_t>(field) % 64 == 0 && stride % 16 == 0) {
    DiffuseTwoVertical(field, stride, nx, ny, w, r, scratch, pads, pad_len, bstride, border_row,
                       parallel, max_threads, flags, epoch);
    return;
  }
#else
  (void)bstride;
  (void)flags;
  (void)epoch;
#endif
  const hn::ScalableTag<float> d;
  const int N = static_cast<int>(hn::Lanes(d));
  const int vec_end = nx / N * N;
  constexpr int kBlock = 8;  // output rows per vertical block
  const int blocks = (ny + kBlock - 1) / kBlock;
  // No region at one thread (libgomp allocates a team for each one entered):
  // the body runs as is, its worksharing loops orphaned (serial).
  const auto team = [&]() {
    const int thread = omp_get_thread_num();
    float* pad = pads + thread * pad_len;
#if SPOT_DIFFUSION_TRANSPOSED_HORIZONTAL
    // Whole blocks of 16 rows through the transposed path, the rest by rows.
    const int hblocks = ny / 16;
#pragma omp for schedule(static)
    for (int b = 0; b < hblocks; ++b) {
      HorizontalBlock16(field, stride, 16 * b, nx, border, w, r, scratch, sstride, pad);
    }
    const int first_row = 16 * hblocks;
#else
    const int first_row = 0;
#endif
#pragma omp for schedule(static)
    for (int j = first_row; j < ny; ++j) {
      std::fill(pad, pad + r, border);
      std::copy(field + j * stride, field + j * stride + nx, pad + r);
      std::fill(pad + r + nx, pad + pad_len, border);
      HorizontalRow(pad, scratch + j * sstride, nx, w, r);
    }
    // (implicit barrier: the vertical pass reads rows written by others)
    const float* src[2 * 1024 + kBlock];
    float* out[kBlock];
#pragma omp for schedule(static)
    for (int b = 0; b < blocks; ++b) {
      const int j0 = b * kBlock;
      for (int s = 0; s < 2 * r + kBlock; ++s) {
        const int row = j0 - r + s;
        src[s] = (row < 0 || row >= ny) ? border_row : scratch + row * sstride;
      }
      if (j0 + kBlock <= ny) {
        for (int k = 0; k < kBlock; ++k) out[k] = field + (j0 + k) * stride;
        VerticalBlockAny<kBlock>(src, out, nx, vec_end, w, r);
      } else {
        for (int j = j0; j < ny; ++j)
          VerticalRow(src + (j - j0), field + j * stride, nx, vec_end, w, r);
      }
    }
  };
  if (spot::detail::team_region_needed(parallel ? max_threads : 1)) {
#pragma omp parallel num_threads(max_threads) if (parallel)
    team();
  } else {
    team();
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace spot
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include "kernels/belief/diffusion_internal.hpp"

namespace spot {

HWY_EXPORT(DiffuseImpl);

namespace belief_detail {

void diffuse_fast(float* field, std::ptrdiff_t stride, int nx, int ny, const float* w, int r,
                  float border, float* scratch, std::ptrdiff_t sstride, float* pads,
                  std::ptrdiff_t pad_len, const float* border_row, std::ptrdiff_t bstride,
                  int max_threads, std::uint64_t* flags, std::uint64_t epoch) {
  HWY_DYNAMIC_DISPATCH(DiffuseImpl)
  (field, stride, nx, ny, w, r, border, scratch, sstride, pads, pad_len, border_row, bstride,
   max_threads, flags, epoch);
}

}  // namespace belief_detail
}  // namespace spot
#endif  // HWY_ONCE

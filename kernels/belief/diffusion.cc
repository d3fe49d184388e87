// Gaussian diffusion of the potential belief M_p (docs/model.md B1, B2):
// the double-precision reference, and the fast separable kernel
//   horizontal pass  T[j][i] = Σ_m w_m · F[j][i+m−R]   (SIMD over i)
//   vertical pass    F[j][i] = Σ_m w_m · T[j+m−R][i]   (SIMD over i, tiled)
// with F = border outside the grid. The maths is those two lines; the rest of
// this file is the schedule: symmetric taps (w_m = w_{2R−m}, one FMA per tap
// pair), register-blocked rows with sliding windows so that each source
// vector is loaded about once per block, one OpenMP region for both passes.
// On AVX-512 with a 64-byte aligned field, the horizontal pass is done as a
// vertical pass on the transpose (both passes vertical, each writing its
// result transposed in 16×16 register tiles: F → (V F)ᵀ → (V (V F)ᵀ)ᵀ);
// elsewhere the horizontal pass runs on rows (or on 16-row tiles transposed
// into L1 on AVX-512 for unaligned caller views). Every output cell is
// computed by the same instruction sequence whatever the thread count, so
// results are bit-identical across threads.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/belief/diffusion.cc"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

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
      lo[k] = hn::Load(d, src[k] + i);            // x[j0 + k − R + m], m = 0
      hi[k] = hn::Load(d, src[2 * r + k] + i);    // x[j0 + k + R − m], m = 0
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

// (Re-evaluated for every target that foreach_target.h compiles.)
#undef SPOT_DIFFUSION_TRANSPOSED_HORIZONTAL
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
        acc[k] = hn::MulAdd(wm, hn::Add(hn::Load(d, src[k + m] + i), hn::Load(d, src[k + 2 * R - m] + i)),
                            acc[k]);
      }
    }
#pragma GCC unroll 16
    for (int k = 0; k < kBlock; ++k) hn::StoreU(acc[k], d, out[k] + (i - i0));
  }
  for (int k = 0; k < kBlock; ++k) {
    for (int i = vec_end; i < nx; ++i) out[k][i - i0] = VerticalTap(src + k, w, R, i);
  }
}

// Picks the unrolled instantiation for the default radius (R = 18: σ = 4.47
// cells cut at 4σ), the generic loop otherwise.
// Only the default radius is unrolled (each instantiation is large; under
// the sanitizers none is, to keep the asan build's compile time sane).
template <int kBlock>
void VerticalBlockAny(const float* const* src, float* const* out, int nx, int vec_end,
                      const float* w, int r, int i0 = 0) {
#if !defined(__SANITIZE_ADDRESS__)
  if (r == 18) return VerticalBlockFixed<kBlock, 18>(src, out, nx, vec_end, w, i0);
#endif
  VerticalBlock<kBlock>(src, out, nx, vec_end, w, r, i0);
}

#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
#define SPOT_DIFFUSION_TRANSPOSED_HORIZONTAL 1
// In-register transpose of a 16×16 float block (AVX-512): r[k] is row k on
// entry and column k on exit.
inline void Transpose16(__m512 r[16]) {
  __m512 t[16];
  for (int k = 0; k < 16; k += 2) {
    t[k] = _mm512_unpacklo_ps(r[k], r[k + 1]);
    t[k + 1] = _mm512_unpackhi_ps(r[k], r[k + 1]);
  }
  for (int k = 0; k < 16; k += 4) {
    r[k] = _mm512_castpd_ps(_mm512_unpacklo_pd(_mm512_castps_pd(t[k]), _mm512_castps_pd(t[k + 2])));
    r[k + 1] = _mm512_castpd_ps(_mm512_unpackhi_pd(_mm512_castps_pd(t[k]), _mm512_castps_pd(t[k + 2])));
    r[k + 2] = _mm512_castpd_ps(_mm512_unpacklo_pd(_mm512_castps_pd(t[k + 1]), _mm512_castps_pd(t[k + 3])));
    r[k + 3] = _mm512_castpd_ps(_mm512_unpackhi_pd(_mm512_castps_pd(t[k + 1]), _mm512_castps_pd(t[k + 3])));
  }
  for (int h = 0; h < 16; h += 8) {
    for (int k = 0; k < 4; ++k) {
      t[h + k] = _mm512_shuffle_f32x4(r[h + k], r[h + k + 4], 0x88);
      t[h + k + 4] = _mm512_shuffle_f32x4(r[h + k], r[h + k + 4], 0xdd);
    }
  }
  for (int k = 0; k < 8; ++k) {
    r[k] = _mm512_shuffle_f32x4(t[k], t[k + 8], 0x88);
    r[k + 8] = _mm512_shuffle_f32x4(t[k], t[k + 8], 0xdd);
  }
}

// 1-D convolution along a tile of 16-float column vectors, in place: on
// entry tile + 16·s holds input column s − R (s = 0 .. ncols + 2R − 1), on
// exit tile + 16·c holds output column c (c < ncols, a multiple of kBlock).
// Output columns c0 .. c0 + kBlock − 1 read tile columns c0 .. c0 + kBlock −
// 1 + 2R and are stored over tile columns c0 .. c0 + kBlock − 1, which no
// later block reads, so the tile (ncols + 2R vectors, ~28 KB at 400 columns)
// stays in L1. Addresses are fixed offsets from one pointer (no row table).
// Same pairing and order of operations as VerticalBlock. kR > 0 fixes the
// radius at compile time (the tap loop unrolls completely); kR = 0 takes r.
template <int kBlock, int kR = 0>
void TileConvolve(float* tile, int ncols, const float* HWY_RESTRICT w, int r_runtime) {
  constexpr int kLanes = 16;
  const int r = kR > 0 ? kR : r_runtime;
  const __m512 wc = _mm512_set1_ps(w[r]);
  for (int c0 = 0; c0 < ncols; c0 += kBlock) {
    const float* x = tile + kLanes * c0;
    __m512 acc[kBlock];
#pragma GCC unroll 16
    for (int k = 0; k < kBlock; ++k) acc[k] = _mm512_mul_ps(wc, _mm512_load_ps(x + kLanes * (r + k)));
    const auto tap_pair = [&](int m) {
      const __m512 wm = _mm512_set1_ps(w[m]);
#pragma GCC unroll 16
      for (int k = 0; k < kBlock; ++k) {
        acc[k] = _mm512_fmadd_ps(wm, _mm512_add_ps(_mm512_load_ps(x + kLanes * (k + m)),
                                                   _mm512_load_ps(x + kLanes * (k + 2 * r - m))),
                                 acc[k]);
      }
    };
    if constexpr (kR > 0) {
#pragma GCC unroll 64
      for (int m = 0; m < kR; ++m) tap_pair(m);
    } else {
      for (int m = 0; m < r; ++m) tap_pair(m);
    }
#pragma GCC unroll 16
    for (int k = 0; k < kBlock; ++k) _mm512_store_ps(tile + kLanes * (c0 + k), acc[k]);
  }
}

// Horizontal pass of 16 rows at once: the rows are transposed 16×16 at a
// time into a tile of column vectors (one vector = one column of the 16
// rows, border columns = border), the 1-D convolution then runs along the
// tile in place (TileConvolve), and the result is transposed back into the
// scratch rows. `tile` holds at least 16·(nx rounded up to 16 + 2R) floats.
void HorizontalBlock16(const float* field, std::ptrdiff_t stride, int j0, int nx, float border,
                       const float* HWY_RESTRICT w, int r, float* HWY_RESTRICT scratch,
                       std::ptrdiff_t sstride, float* HWY_RESTRICT tile) {
  constexpr int kLanes = 16;
  const int chunks = (nx + kLanes - 1) / kLanes;
  float* in = tile;  // input column c at in + 16·(c + R)
  const __m512 b = _mm512_set1_ps(border);
  for (int c = 0; c < r; ++c) _mm512_store_ps(in + kLanes * c, b);
  for (int c = r + nx; c < chunks * kLanes + 2 * r; ++c) _mm512_store_ps(in + kLanes * c, b);
  __m512 v[16];
  for (int q = 0; q < chunks; ++q) {
    const int c0 = q * kLanes, width = std::min(kLanes, nx - c0);
    for (int k = 0; k < kLanes; ++k) {
      const float* row = field + (j0 + k) * stride + c0;
      v[k] = width == kLanes ? _mm512_loadu_ps(row)
                             : _mm512_mask_loadu_ps(b, static_cast<__mmask16>((1u << width) - 1), row);
    }
    Transpose16(v);
    for (int k = 0; k < width; ++k) _mm512_store_ps(in + kLanes * (c0 + r + k), v[k]);
  }
  constexpr int kBlock = 8;
#if !defined(__SANITIZE_ADDRESS__)
  if (r == 18) {
    TileConvolve<kBlock, 18>(tile, chunks * kLanes, w, r);
  } else
#endif
  {
    TileConvolve<kBlock>(tile, chunks * kLanes, w, r);
  }
  for (int q = 0; q < chunks; ++q) {
    for (int k = 0; k < kLanes; ++k) v[k] = _mm512_load_ps(tile + kLanes * (q * kLanes + k));
    Transpose16(v);
    // Scratch rows are padded to 16 floats: whole-vector stores are safe.
    for (int k = 0; k < kLanes; ++k) _mm512_store_ps(scratch + (j0 + k) * sstride + q * kLanes, v[k]);
  }
}

// `rows` (≤ 16) output rows of the vertical pass, columns [col, col + 16)
// of the source rows, into dst[0 .. rows−1].
void VerticalRows16(const float* const* src, float* const* dst, int rows, int col,
                    const float* HWY_RESTRICT w, int r) {
  int k = 0;
  for (; k + 8 <= rows; k += 8) VerticalBlockAny<8>(src + k, dst + k, col + 16, col + 16, w, r, col);
  for (; k < rows; ++k) VerticalRow(src + k, dst[k], col + 16, col + 16, w, r, col);
}

// The vertical pass down the 16-float column strip [col, col + 16), blocks
// b ∈ [0, blocks) of 16 output rows (of n): rows[s] is source row s − R
// (one row table serves every strip of a pass). Each block's output vectors
// go to `tile` (row k at tile + 16k; rows past n keep the previous block's
// values, don't-care), then sink(b) consumes them.
template <class Sink>
void VerticalStrip(const float* const* rows, int n, int blocks, int col,
                   const float* HWY_RESTRICT w, int r, float* HWY_RESTRICT tile, const Sink& sink) {
  constexpr int kLanes = 16;
  float* dst[kLanes];
  for (int k = 0; k < kLanes; ++k) dst[k] = tile + k * kLanes;
  for (int b = 0; b < blocks; ++b) {
    VerticalRows16(rows + kLanes * b, dst, std::min(kLanes, n - kLanes * b), col, w, r);
    sink(b);
  }
}

// Work split of both passes: thread t of p owns the output rows [y0, y1) =
// [ny·t/p, ny·(t+1)/p) of F, in both passes, with a transposed intermediate
// T_t of its own (T_t(i, j − y0) = (V F)(i, j), laid out as in
// TransposedLayout). Pass 1 (along y, on F) needs R rows of F on each
// side of [y0, y1), the halo; pass 2 (along x, on T_t) reads only T_t and
// writes F rows [y0, y1). The only rows that cross between cores are the 2R
// halo rows, and a thread overwrites its rows in pass 2 only once the
// threads that read them have finished pass 1 (DiffuseTwoVertical). (A
// split of the tiles along x instead made the second pass read R lines of
// every row of the neighbour's part of T, one line per row, which slowed
// both threads down; bench/history.jsonl has BM_Diffuse/simd/400/threads:2
// before and after the change.) Which thread computes a cell does not
// change the instruction sequence that computes it, so results are
// bit-identical for any thread count.
struct RowRange {
  int y0, y1;
  RowRange(int ny, int thread, int threads)
      : y0(static_cast<int>(static_cast<long>(ny) * thread / threads)),
        y1(static_cast<int>(static_cast<long>(ny) * (thread + 1) / threads)) {}
};

// Layout of one thread's T_t: strip-major. Strip c holds the T_t columns
// 16c .. 16c+15 (rows 16c .. 16c+15 of the thread's part of F) for the T
// rows i = −R .. 16·nq + R − 1 (the columns of F, nx rounded up to 16, with
// R rows of border on either side), 16 floats per row, one row after the
// other. Pass 1 then stores each 16×16 tile as 1 KB of consecutive lines,
// and pass 2 reads each strip as consecutive lines, with the border rows
// in place.
struct TransposedLayout {
  int strips;                 // per thread: ceil(ceil(ny/threads)/16)
  std::ptrdiff_t strip_rows;  // 16·nq + 2R
  TransposedLayout(int nx, int ny, int threads, int r)
      : strips(((ny + threads - 1) / threads + 15) / 16),
        strip_rows((nx + 15) / 16 * 16 + 2 * static_cast<std::ptrdiff_t>(r)) {}
  std::ptrdiff_t floats_per_thread() const { return strips * strip_rows * 16; }
  // Offset of T row i (i ≥ −R) of strip c.
  std::ptrdiff_t at(int c, int i, int r) const { return (c * strip_rows + i + r) * 16; }
};

// Pass 1 of one thread: for every 16-float column strip q of F, the vertical
// pass over the output rows [y0, y1), each 16×16 tile stored transposed in
// registers into T_t (strip b, rows 16q .. 16q+15, for block b of the
// thread's rows). Source rows come from `src_row(row)`: F, the copies of
// the thread's shared rows and of the last row, or the border row. Columns
// past nx and T_t columns past y1 − y0 get don't-care values.
//
// The `halo_below` rows under y0 and `halo_above` rows from y1 on are other
// threads' rows of F, last written by their cores: each of their lines is a
// transfer between cores, and loading them strip by strip where they are
// needed stalled the pass. So the blocks that do not read them come first,
// strip after strip, each also asking for a few halo lines into this core's
// L2 (prefetch, which does not stall), and the blocks that read them last.
template <class SrcRow>
void VerticalPassToT(int nq, int r, int y0, int y1, int halo_below, int halo_above,
                     const float* HWY_RESTRICT w, const SrcRow& src_row, float* tt,
                     const TransposedLayout& layout, float* HWY_RESTRICT tile, const float** rows) {
  constexpr int kLanes = 16;
  const int n = y1 - y0, blocks = (n + kLanes - 1) / kLanes;
  for (int s = 0; s < kLanes * blocks + 2 * r; ++s) rows[s] = src_row(y0 - r + s);
  float* dst[kLanes];
  for (int k = 0; k < kLanes; ++k) dst[k] = tile + k * kLanes;
  const auto block = [&](int q, int b) {
    const int c0 = q * kLanes;
    VerticalRows16(rows + kLanes * b, dst, std::min(kLanes, n - kLanes * b), c0, w, r);
    __m512 v[16];
    for (int k = 0; k < kLanes; ++k) v[k] = _mm512_load_ps(tile + k * kLanes);
    Transpose16(v);
    float* o = tt + layout.at(b, c0, r);
    for (int k = 0; k < kLanes; ++k) _mm512_store_ps(o + k * kLanes, v[k]);
  };
  // Block b reads the table entries [16b, 16b + 16 + 2R); the halo rows are
  // entries [R − halo_below, R) and [R + n, R + n + halo_above).
  const auto reads_halo = [&](int b) {
    return (halo_below > 0 && kLanes * b < r) || (halo_above > 0 && kLanes * b + kLanes + r > n);
  };
  int interior = 0;
  for (int b = 0; b < blocks; ++b) interior += reads_halo(b) ? 0 : 1;
  // Halo line k: row entry halo_entry(k / nq), column strip k % nq.
  const int halo_rows = halo_below + halo_above, halo_lines = halo_rows * nq;
  const auto halo_entry = [&](int h) {
    return h < halo_below ? r - halo_below + h : r + n + h - halo_below;
  };
  const int per_block = interior > 0 ? (halo_lines + interior * nq - 1) / (interior * nq) : 0;
  int next_line = 0;
  for (int q = 0; q < nq; ++q) {
    for (int b = 0; b < blocks; ++b) {
      if (reads_halo(b)) continue;
      for (int k = 0; k < per_block && next_line < halo_lines; ++k, ++next_line) {
        const float* line = rows[halo_entry(next_line / nq)] + kLanes * (next_line % nq);
        _mm_prefetch(reinterpret_cast<const char*>(line), _MM_HINT_T1);
      }
      block(q, b);
    }
  }
  for (int q = 0; q < nq; ++q) {
    for (int b = 0; b < blocks; ++b) {
      if (reads_halo(b)) block(q, b);
    }
  }
}

// Pass 2 of one thread: the vertical pass on T_t (nx rows, with the border
// rows on either side in place), F(i, j) = Σ_m w_m · T_t(i+m−R, j − y0),
// strip by strip of 16 T_t columns (16 rows of F), each tile transposed
// back in registers into rows j, columns i of `field`, masking the columns
// past nx and the rows past y1. `before_strip(a, b)` is called before the strip that writes F
// rows [a, b); the strips for which `shared(a, b)` holds are done last.
template <class Shared, class BeforeStrip>
void VerticalPassFromT(const float* tt, const TransposedLayout& layout, int nx, int y0, int y1,
                       const float* HWY_RESTRICT w, int r, float* field,
                       std::ptrdiff_t stride, float* HWY_RESTRICT tile, const float** rows,
                       const Shared& shared, const BeforeStrip& before_strip) {
  constexpr int kLanes = 16;
  const int n = y1 - y0, strips = (n + kLanes - 1) / kLanes, nq = (nx + kLanes - 1) / kLanes;
  // The table of strip 0; strip c is at column offset layout.at(c, −R, r).
  for (int s = 0; s < kLanes * nq + 2 * r; ++s) rows[s] = tt + s * kLanes;
  const auto strip = [&](int c) {
    const int j0 = c * kLanes, height = std::min(kLanes, n - j0);
    before_strip(y0 + j0, y0 + j0 + height);
    const auto sink = [&](int q) {
      const int i0 = q * kLanes, width = std::min(kLanes, nx - i0);
      __m512 v[16];
      for (int k = 0; k < kLanes; ++k) v[k] = _mm512_load_ps(tile + k * kLanes);
      Transpose16(v);
      float* o = field + (y0 + j0) * stride + i0;
      if (width == kLanes) {
        for (int k = 0; k < height; ++k) _mm512_store_ps(o + k * stride, v[k]);
      } else {
        const __mmask16 mask = static_cast<__mmask16>((1u << width) - 1);
        for (int k = 0; k < height; ++k) _mm512_mask_storeu_ps(o + k * stride, mask, v[k]);
      }
    };
    VerticalStrip(rows, nx, nq, static_cast<int>(layout.at(c, -r, r)), w, r, tile, sink);
  };
  const auto is_shared = [&](int c) {
    return shared(y0 + c * kLanes, y0 + std::min(n, (c + 1) * kLanes));
  };
  for (int c = 0; c < strips; ++c) {
    if (!is_shared(c)) strip(c);
  }
  for (int c = 0; c < strips; ++c) {
    if (is_shared(c)) strip(c);
  }
}

// Both passes as vertical passes (the horizontal one on the transpose):
//   T = (V F)ᵀ,  F = (V T)ᵀ,
// the transposes fused into the passes as 16×16 in-register transposes, so
// that both passes use the vertical kernel (aligned loads, sliding register
// windows) and no pass re-reads the grid only to transpose it. Requires
// 64-byte aligned rows of F (the caller checks). One OpenMP region, the
// rows split as in RowRange. `t`: the threads' T_t one after the other.
// Per-thread buffer (`buffer_len` floats): a padded copy of the last row of
// F (bstride floats), copies of up to 2R of the thread's own rows (hstride
// floats each), then the row table of one strip.
//
// Pass 1 of thread t reads the rows [y0 − R, y1 + R) of F, pass 2 of thread
// u overwrites u's own rows: u may write a row that t reads only once t has
// finished pass 1. Thread t announces that by storing `epoch` into
// flags[8t] (release); u does the strips that no other thread reads first
// and, before each strip that another thread reads, waits for that thread's
// flag (acquire). Pass 1 takes as long on every thread, so in the normal
// course u finds the flag set long before it gets there and never waits;
// there is no barrier in the region.
void DiffuseTwoVertical(float* field, std::ptrdiff_t stride, int nx, int ny, const float* w, int r,
                        float* t, float* buffers, std::ptrdiff_t buffer_len, std::ptrdiff_t bstride,
                        const float* border_row, bool parallel, int max_threads,
                        std::uint64_t* flags, std::uint64_t epoch) {
  constexpr int kLanes = 16;
  const int nq = (nx + kLanes - 1) / kLanes;
  const std::ptrdiff_t hstride = static_cast<std::ptrdiff_t>(nq) * kLanes;
#pragma omp parallel num_threads(max_threads) if (parallel)
  {
    const int thread = omp_get_thread_num(), threads = omp_get_num_threads();
    const RowRange range(ny, thread, threads);
    const TransposedLayout layout(nx, ny, threads, r);
    float* tt = t + thread * layout.floats_per_thread();
    float* last_row = buffers + thread * buffer_len;
    // Rows read by thread u in pass 1.
    const auto read_lo = [&](int u) { return RowRange(ny, u, threads).y0 - r; };
    const auto read_hi = [&](int u) { return RowRange(ny, u, threads).y1 + r; };
    // This thread's rows that others read too: [y0, y0 + below) and
    // [y1 − above, y1). Pass 1 reads them from a copy taken first: once a
    // neighbour has read one of their lines, the line may have moved to the
    // neighbour's core, and reading it again here would move it back.
    const int n = range.y1 - range.y0;
    int below = 0, above = 0;
    for (int u = 0; u < threads; ++u) {
      if (u < thread) below = std::max(below, std::min(n, read_hi(u) - range.y0));
      if (u > thread) above = std::max(above, std::min(n, range.y1 - read_lo(u)));
    }
    if (below + above >= n) {
      below = n;
      above = 0;
    }
    float* edges = last_row + bstride;  // below rows, then above rows
    const auto copy_row = [&](int row, float* dst) {
      std::copy(field + row * stride, field + row * stride + nx, dst);
      std::fill(dst + nx, dst + hstride, border_row[0]);
    };
    for (int k = 0; k < below; ++k) copy_row(range.y0 + k, edges + k * hstride);
    for (int k = 0; k < above; ++k) copy_row(range.y1 - above + k, edges + (below + k) * hstride);
    // The last row is read through a padded copy (its vector loads past nx
    // would leave the caller's rows), taken before pass 1 like every read.
    const bool reads_last = range.y0 < range.y1 && ny - 1 < read_hi(thread);
    if (reads_last) copy_row(ny - 1, last_row);
    const float** rows = ::new (static_cast<void*>(edges + (below + above) * hstride))
        const float*[std::max(nx, ny) + 2 * r + kLanes];
    // Zeroed once: rows of a partial last block are don't-care but defined.
    alignas(64) float tile[kLanes * kLanes] = {};
    // (Rows past y1 + R − 1 are in the table of a partial last block but
    // never read; they point at the border row.)
    const auto src_row = [&](int row) -> const float* {
      if (row < 0 || row >= ny || row < range.y0 - r || row >= range.y1 + r) return border_row;
      if (row >= range.y0 && row < range.y0 + below) return edges + (row - range.y0) * hstride;
      if (row >= range.y1 - above && row < range.y1) {
        return edges + (below + row - (range.y1 - above)) * hstride;
      }
      if (row == ny - 1) return last_row;
      return field + row * stride;
    };
    if (range.y0 < range.y1) {
      const int halo_below = range.y0 - std::max(0, range.y0 - r);
      const int halo_above = std::min(ny, range.y1 + r) - range.y1;
      VerticalPassToT(nq, r, range.y0, range.y1, halo_below, halo_above, w, src_row, tt, layout,
                      tile, rows);
      // The border rows of each strip: T rows −R .. −1 and nx .. nx + R − 1
      // (pass 1 wrote don't-care values into rows nx .. 16·nq − 1).
      const __m512 border = _mm512_set1_ps(border_row[0]);
      for (int c = 0; c < (n + kLanes - 1) / kLanes; ++c) {
        for (int i = 0; i < r; ++i) {
          _mm512_store_ps(tt + layout.at(c, i - r, r), border);
          _mm512_store_ps(tt + layout.at(c, nx + i, r), border);
        }
      }
    }
    std::atomic_ref<std::uint64_t>(flags[8 * thread]).store(epoch, std::memory_order_release);
    // Pass 2: rows [a, b) of this band are shared if another thread reads them.
    const auto shared = [&](int a, int b) {
      for (int u = 0; u < threads; ++u) {
        if (u != thread && a < read_hi(u) && b > read_lo(u)) return true;
      }
      return false;
    };
    const auto before_strip = [&](int a, int b) {
      for (int u = 0; u < threads; ++u) {
        if (u == thread || a >= read_hi(u) || b <= read_lo(u)) continue;
        const std::atomic_ref<std::uint64_t> flag(flags[8 * u]);
        // Spin briefly, then yield: with more threads than cores the
        // neighbour may be descheduled.
        for (int spins = 0; flag.load(std::memory_order_acquire) != epoch; ++spins) {
          if (spins < 1000) {
            _mm_pause();
          } else {
            std::this_thread::yield();
          }
        }
      }
    };
    if (range.y0 < range.y1) {
      VerticalPassFromT(tt, layout, nx, range.y0, range.y1, w, r, field, stride,
                        tile, rows, shared, before_strip);
    }
  }
}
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
#pragma omp parallel num_threads(max_threads) if (parallel)
  {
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
        for (int j = j0; j < ny; ++j) VerticalRow(src + (j - j0), field + j * stride, nx, vec_end, w, r);
      }
    }
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace spot
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <cstdint>
#include <string>

#include "kernels/common/dispatch_internal.hpp"
#include "spot/belief.hpp"
#include "spot/error.hpp"

namespace spot {

HWY_EXPORT(DiffuseImpl);

namespace {
// Largest kernel radius the fixed-size row table in DiffuseImpl holds.
constexpr int kMaxRadius = 1024;

float* align_to_line(float* p) {
  const auto a = reinterpret_cast<std::uintptr_t>(p);
  return reinterpret_cast<float*>((a + kGridAlignment - 1) / kGridAlignment * kGridAlignment);
}

// Per-thread row buffer: a padded row with a vector of slack, or, for the
// AVX-512 paths, a tile of 16-float columns (unaligned views) or a padded
// copy of the field's last row, copies of up to 2R of the thread's own
// rows and the row table of one strip (aligned fields); rounded to whole
// cache lines so that every thread's buffer is aligned.
std::ptrdiff_t row_buffer_floats(int nx, int ny, int r) {
  const std::ptrdiff_t cols = (nx + 15) / 16 * 16;
  const std::ptrdiff_t tile = 16 * (cols + 2 * r + 16) + 16 * cols;
  constexpr std::ptrdiff_t kFloatsPerPointer = sizeof(const float*) / sizeof(float);
  const std::ptrdiff_t strips = std::max(padded_stride(nx), padded_stride(ny)) + 2 * r * cols +
                                kFloatsPerPointer * (std::max(nx, ny) + 2 * r + 16);
  return (std::max<std::ptrdiff_t>({nx + 2 * r + 32, tile, strips}) + 15) / 16 * 16;
}

// Scratch floats: one border row of the longer padded row length, then
// either the horizontal pass's ny rows or the threads' transposed parts of
// the field (TransposedLayout: strips of 16 columns, nx rounded up to 16
// plus 2R rows each, ceil(ceil(ny/p)/16) strips for each of p ≤ `threads`
// threads: at most ny + 16·threads columns in all); 16 floats of slack for
// alignment.
std::size_t scratch_floats(int nx, int ny, int threads, int r) {
  const std::ptrdiff_t sstride = padded_stride(nx), tstride = padded_stride(ny);
  const std::ptrdiff_t trows = (nx + 15) / 16 * 16 + 2 * static_cast<std::ptrdiff_t>(r);
  return static_cast<std::size_t>(
      std::max(sstride, tstride) +
      std::max(sstride * ny, trows * (ny + 16 * static_cast<std::ptrdiff_t>(threads))) + 16);
}

int kernel_radius(double sigma_cells, double truncation_sigmas) {
  return sigma_cells == 0.0 ? 0 : static_cast<int>(std::ceil(truncation_sigmas * sigma_cells));
}

void check_sigma(const char* where, double sigma_cells, double truncation_sigmas, float border) {
  detail::require_range(where, "sigma_cells", sigma_cells, 0.0, kMaxDiffusionSigmaCells);
  detail::require_range(where, "truncation_sigmas", truncation_sigmas, 1.0, 12.0);
  detail::require_finite(where, "border", border);
  if (kernel_radius(sigma_cells, truncation_sigmas) > kMaxRadius) {
    throw InvalidArgument(std::string(where) +
                          ".sigma_cells: kernel radius ceil(truncation_sigmas*sigma) exceeds 1024 cells");
  }
}
}  // namespace

std::vector<double> gaussian_taps(double sigma_cells, double truncation_sigmas) {
  check_sigma("gaussian_taps", sigma_cells, truncation_sigmas, 0.0f);
  const int r = kernel_radius(sigma_cells, truncation_sigmas);
  std::vector<double> w(2 * r + 1, 0.0);
  if (r == 0) {
    w[0] = 1.0;
    return w;
  }
  double sum = 0.0;
  for (int m = -r; m <= r; ++m) {
    w[m + r] = std::exp(-0.5 * (m * m) / (sigma_cells * sigma_cells));
    sum += w[m + r];
  }
  for (double& x : w) x /= sum;
  return w;
}

void diffuse_reference(ConstGridView in, GridView out, double sigma_cells, float border,
                       double truncation_sigmas) {
  check_sigma("diffuse_reference", sigma_cells, truncation_sigmas, border);
  if (in.nx() != out.nx() || in.ny() != out.ny()) {
    throw InvalidArgument("diffuse_reference.out: size differs from the input");
  }
  const int nx = in.nx(), ny = in.ny();
  const std::vector<double> w = gaussian_taps(sigma_cells, truncation_sigmas);
  const int r = static_cast<int>(w.size() / 2);
  auto at = [&](int i, int j) -> double {
    return (i < 0 || j < 0 || i >= nx || j >= ny) ? double(border) : double(in(i, j));
  };
  // Horizontal pass into a double buffer covering rows −r..ny+r−1, so the
  // vertical pass sees the (already horizontally filtered) constant border.
  std::vector<double> tmp(static_cast<std::size_t>(nx) * (ny + 2 * r));
  for (int j = -r; j < ny + r; ++j) {
    for (int i = 0; i < nx; ++i) {
      double acc = 0.0;
      for (int m = -r; m <= r; ++m) acc += w[m + r] * at(i + m, j);
      tmp[static_cast<std::size_t>(j + r) * nx + i] = acc;
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      double acc = 0.0;
      for (int m = -r; m <= r; ++m) acc += w[m + r] * tmp[static_cast<std::size_t>(j + m + r) * nx + i];
      out(i, j) = static_cast<float>(acc);
    }
  }
}

GaussianDiffusion::GaussianDiffusion(int max_nx, int max_ny, double max_sigma_cells,
                                     double truncation_sigmas) {
  check_sigma("GaussianDiffusion", max_sigma_cells, truncation_sigmas, 0.0f);
  const int r = kernel_radius(max_sigma_cells, truncation_sigmas);
  taps_.reserve(2 * r + 1);
  scratch_.reserve(scratch_floats(max_nx, max_ny, std::max(1, omp_get_max_threads()), r));
  row_pad_.reserve(static_cast<std::size_t>(omp_get_max_threads()) *
                       row_buffer_floats(max_nx, max_ny, r) +
                   16);
  flags_.assign(8 * static_cast<std::size_t>(std::max(1, omp_get_max_threads())), 0);
}

void GaussianDiffusion::apply(GridView field, double sigma_cells, float border,
                              double truncation_sigmas) {
  check_sigma("GaussianDiffusion.apply", sigma_cells, truncation_sigmas, border);
  const int nx = field.nx(), ny = field.ny();
  if (nx == 0 || ny == 0) return;
  const int r = kernel_radius(sigma_cells, truncation_sigmas);
  if (r == 0) return;  // σ = 0: the identity (B2)
  // Taps in double, then rounded to float once (cached for repeated σ).
  if (taps_.size() != static_cast<std::size_t>(2 * r + 1) || taps_sigma_ != sigma_cells ||
      taps_truncation_ != truncation_sigmas) {
    // Same arithmetic as gaussian_taps(), without its vector: the taps
    // change whenever the elapsed time does, and must not allocate.
    taps_.resize(2 * r + 1);
    double sum = 0.0;
    for (int m = -r; m <= r; ++m) sum += std::exp(-0.5 * (m * m) / (sigma_cells * sigma_cells));
    for (int m = -r; m <= r; ++m) {
      taps_[m + r] = static_cast<float>(std::exp(-0.5 * (m * m) / (sigma_cells * sigma_cells)) / sum);
    }
    taps_sigma_ = sigma_cells;
    taps_truncation_ = truncation_sigmas;
  }
  const std::ptrdiff_t sstride = padded_stride(nx);
  const int threads = std::max(1, omp_get_max_threads());
  const std::ptrdiff_t tstride = padded_stride(ny);
  const std::ptrdiff_t bstride = std::max(sstride, tstride);
  const std::ptrdiff_t pad_len = row_buffer_floats(nx, ny, r);
  // Grow-only buffers: after the first call on a grid no allocation happens.
  // 16 floats of slack so that the scratch rows can start on a 64-byte line:
  // the vertical pass then loads whole cache lines.
  const std::size_t scratch_need = scratch_floats(nx, ny, threads, r);
  if (scratch_.size() < scratch_need) scratch_.resize(scratch_need);
  if (row_pad_.size() < static_cast<std::size_t>(threads * pad_len + 16)) {
    row_pad_.resize(threads * pad_len + 16);
  }
  // One pass-1-done flag per thread, a cache line apart (DiffuseTwoVertical).
  if (flags_.size() < static_cast<std::size_t>(8 * threads)) flags_.resize(8 * threads, 0);
  float* border_row = align_to_line(scratch_.data());
  std::fill(border_row, border_row + bstride, border);
  float* scratch = border_row + bstride;
  detail::apply_target_from_env();
  HWY_DYNAMIC_DISPATCH(DiffuseImpl)(field.data(), field.stride(), nx, ny, taps_.data(), r, border,
                                    scratch, sstride, align_to_line(row_pad_.data()), pad_len,
                                    border_row, bstride, threads, flags_.data(), ++epoch_);
}

void predict_potential_belief(GridView potential_belief, const BeliefParams& params,
                              double elapsed_s, GaussianDiffusion& diffusion) {
  const double sigma = diffusion_sigma_cells(params, elapsed_s, potential_belief.resolution());
  diffusion.apply(potential_belief, sigma, params.prior, params.truncation_sigmas);
}

void clear_occupied(GridView potential_belief, ConstGridView occupancy, const BeliefParams& params) {
  params.validate();
  if (occupancy.nx() != potential_belief.nx() || occupancy.ny() != potential_belief.ny()) {
    throw InvalidArgument("clear_occupied.occupancy: size differs from potential_belief");
  }
  if (!params.zero_occupied) return;
  const float threshold = params.occupied_threshold;
  // Bandwidth-bound: both threads for a large grid (elementwise, so the
  // result does not depend on the thread count).
  const bool parallel = static_cast<long>(potential_belief.nx()) * potential_belief.ny() >= 16384;
#pragma omp parallel for schedule(static) if (parallel)
  for (int j = 0; j < potential_belief.ny(); ++j) {
    float* __restrict m = potential_belief.row(j);
    const float* __restrict o = occupancy.row(j);
    for (int i = 0; i < potential_belief.nx(); ++i) m[i] = o[i] >= threshold ? 0.0f : m[i];
  }
}

}  // namespace spot
#endif  // HWY_ONCE

// Per-target fragment of kernels/belief/diffusion_simd.cc (AVX3 targets only,
// included inside its HWY_NAMESPACE once per target; not a standalone header):
// the raw AVX-512 helpers of the transposed path — the 16×16 in-register
// transpose, the 1-D convolution along a tile of column vectors, the
// horizontal pass on 16-row tiles for unaligned views, and the two vertical
// passes of the aligned path that write and read the transposed
// intermediate. Same pairing and order of operations as the Highway row
// kernels in diffusion_simd.cc.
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
    r[k + 1] =
        _mm512_castpd_ps(_mm512_unpackhi_pd(_mm512_castps_pd(t[k]), _mm512_castps_pd(t[k + 2])));
    r[k + 2] = _mm512_castpd_ps(
        _mm512_unpacklo_pd(_mm512_castps_pd(t[k + 1]), _mm512_castps_pd(t[k + 3])));
    r[k + 3] = _mm512_castpd_ps(
        _mm512_unpackhi_pd(_mm512_castps_pd(t[k + 1]), _mm512_castps_pd(t[k + 3])));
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
    for (int k = 0; k < kBlock; ++k)
      acc[k] = _mm512_mul_ps(wc, _mm512_load_ps(x + kLanes * (r + k)));
    const auto tap_pair = [&](int m) {
      const __m512 wm = _mm512_set1_ps(w[m]);
#pragma GCC unroll 16
      for (int k = 0; k < kBlock; ++k) {
        acc[k] = _mm512_fmadd_ps(wm,
                                 _mm512_add_ps(_mm512_load_ps(x + kLanes * (k + m)),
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
      v[k] = width == kLanes
                 ? _mm512_loadu_ps(row)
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
    for (int k = 0; k < kLanes; ++k)
      _mm512_store_ps(scratch + (j0 + k) * sstride + q * kLanes, v[k]);
  }
}

// `rows` (≤ 16) output rows of the vertical pass, columns [col, col + 16)
// of the source rows, into dst[0 .. rows−1].
void VerticalRows16(const float* const* src, float* const* dst, int rows, int col,
                    const float* HWY_RESTRICT w, int r) {
  int k = 0;
  for (; k + 8 <= rows; k += 8)
    VerticalBlockAny<8>(src + k, dst + k, col + 16, col + 16, w, r, col);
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
                       const float* HWY_RESTRICT w, int r, float* field, std::ptrdiff_t stride,
                       float* HWY_RESTRICT tile, const float** rows, const Shared& shared,
                       const BeforeStrip& before_strip) {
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

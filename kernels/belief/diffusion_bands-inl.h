// Per-target fragment of kernels/belief/diffusion_simd.cc (AVX3 targets only,
// included inside its HWY_NAMESPACE once per target, after
// diffusion_avx512-inl.h; not a standalone header): the schedule of the
// aligned path, apart from its maths — which thread owns which rows
// (RowRange), the copies of shared rows, and the lock-free protocol by which
// a thread waits for its neighbours' pass 1 before overwriting rows they read.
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
  // No region at one thread (libgomp allocates a team for each one entered):
  // the body runs as is, its worksharing loops orphaned (serial).
  const auto team = [&]() {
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
      VerticalPassFromT(tt, layout, nx, range.y0, range.y1, w, r, field, stride, tile, rows, shared,
                        before_strip);
    }
  };
  if (spot::detail::team_region_needed(parallel ? max_threads : 1)) {
#pragma omp parallel num_threads(max_threads) if (parallel)
    team();
  } else {
    team();
  }
}

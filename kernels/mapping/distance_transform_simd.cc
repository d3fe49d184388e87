// Euclidean distance transforms (include/spot/distance_field.hpp,
// docs/model.md (D1), (D2)): the fast kernel — its Highway body and, in the
// HWY_ONCE part, the dispatch behind detail::distance_transform_fast (public
// entry distance_transform.cc, reference distance_transform_reference.cc).
//
// The maths (FH 2012, §2–3): the squared distance is separable,
// d²(i, j) = min_q h(i, q)² + (j − q)² with h(i, q) = |i − p| to the nearest
// occupied cell (p, q) of row q (phase 1), the lower envelope of parabolas
// (phase 2; the two axes may be taken in either order); distance =
// res·sqrt(d²).
// Schedule A (grids with ((nx − 1)² + (ny − 1)²)·2^(⌊log2 ny⌋ + 1) < 2³¹,
// e.g. up to 1000²): phase 1 along each row from the runs of its occupancy
// bit mask (int16 distances); phase 2 down the columns, one column per SIMD
// lane, the envelope in exact int32 arithmetic in lockstep across the lanes,
// writing the output rows directly. All loads and stores are contiguous. Each thread takes one
// contiguous range of columns for both phases (no barrier unless the output
// overlaps the input). Schedule B (larger grids): phase 1 down the columns
// (SIMD sweeps over column blocks), a barrier, then phase 2 along each row
// with the scalar int64 envelope (distance_transform_internal.hpp) and SIMD
// square roots. Per-thread scratch is cache-line aligned (false sharing
// between the two threads' scratch cost more than the whole transform).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/mapping/distance_transform_simd.cc"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "kernels/common/parallel.hpp"
#include "kernels/mapping/distance_transform_internal.hpp"

HWY_BEFORE_NAMESPACE();
namespace spot {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// VecArray, MaskArray: runtime-indexed sets of vectors on the scalable
// targets (ColumnEnvelopes).
#include "kernels/common/held-inl.h"

// ---------------------------------------------------------------------------
// Schedule B helpers.

// Phase 1 on columns [i0, i1): g(i, j) = cells to the nearest occupied cell
// of column i (kNoSite if none), and, when g_free is not null, the same
// towards the nearest free cell. Rows of g are `gs` int32 apart.
void ColumnSweeps(const float* HWY_RESTRICT occ, std::ptrdiff_t os, std::int32_t* HWY_RESTRICT g,
                  std::int32_t* HWY_RESTRICT g_free, std::ptrdiff_t gs, int i0, int i1, int ny) {
  const hn::ScalableTag<float> df;
  const hn::RebindToSigned<decltype(df)> di;
  const int N = static_cast<int>(hn::Lanes(df));
  const int iv = i0 + (i1 - i0) / N * N;
  const auto half = hn::Set(df, 0.5f);
  const auto one = hn::Set(di, 1);
  const auto none = hn::Set(di, detail::kNoSite);
  // Down: g(j) = occupied ? 0 : min(g(j − 1) + 1, kNoSite).
  for (int j = 0; j < ny; ++j) {
    const float* HWY_RESTRICT orow = occ + j * os;
    std::int32_t* HWY_RESTRICT grow = g + j * gs;
    std::int32_t* HWY_RESTRICT frow = g_free ? g_free + j * gs : nullptr;
    for (int i = i0; i < iv; i += N) {
      const auto occupied = hn::RebindMask(di, hn::Ge(hn::LoadU(df, orow + i), half));
      const auto prev = j > 0 ? hn::LoadU(di, grow - gs + i) : none;
      hn::StoreU(hn::IfThenZeroElse(occupied, hn::Min(hn::Add(prev, one), none)), di, grow + i);
      if (frow) {
        const auto prev_free = j > 0 ? hn::LoadU(di, frow - gs + i) : none;
        hn::StoreU(hn::IfThenElseZero(occupied, hn::Min(hn::Add(prev_free, one), none)), di,
                   frow + i);
      }
    }
    for (int i = iv; i < i1; ++i) {
      const bool occupied = orow[i] >= 0.5f;
      const std::int32_t prev = j > 0 ? grow[i - gs] : detail::kNoSite;
      grow[i] = occupied ? 0 : std::min(prev + 1, detail::kNoSite);
      if (frow) {
        const std::int32_t prev_free = j > 0 ? frow[i - gs] : detail::kNoSite;
        frow[i] = occupied ? std::min(prev_free + 1, detail::kNoSite) : 0;
      }
    }
  }
  // Up: g(j) = min(g(j), g(j + 1) + 1).
  for (int j = ny - 2; j >= 0; --j) {
    for (int pass = 0; pass < (g_free ? 2 : 1); ++pass) {
      std::int32_t* HWY_RESTRICT row = (pass == 0 ? g : g_free) + j * gs;
      const std::int32_t* HWY_RESTRICT below = row + gs;
      for (int i = i0; i < iv; i += N) {
        hn::StoreU(hn::Min(hn::LoadU(di, row + i), hn::Add(hn::LoadU(di, below + i), one)), di,
                   row + i);
      }
      for (int i = iv; i < i1; ++i) row[i] = std::min(row[i], below[i] + 1);
    }
  }
}

// out[x] = min(cap, res·sqrt(d2[x])) in place (d2 = +inf gives cap).
void FinishRow(float* HWY_RESTRICT row, int n, float res, float cap) {
  const hn::ScalableTag<float> d;
  const int N = static_cast<int>(hn::Lanes(d));
  const auto vres = hn::Set(d, res), vcap = hn::Set(d, cap);
  int x = 0;
  for (; x + N <= n; x += N) {
    hn::StoreU(hn::Min(vcap, hn::Mul(vres, hn::Sqrt(hn::LoadU(d, row + x)))), d, row + x);
  }
  for (; x < n; ++x) row[x] = std::min(cap, res * std::sqrt(row[x]));
}

// (D2): row[x] holds d²_occupied, d2_free[x] d²_free; occupied cells (d²_occ
// = 0) get −min(cap, res·(sqrt(d²_free) − 1)), free ones min(cap, res·sqrt(d²_occ)).
void FinishRowSigned(float* HWY_RESTRICT row, const float* HWY_RESTRICT d2_free, int n, float res,
                     float cap) {
  const hn::ScalableTag<float> d;
  const int N = static_cast<int>(hn::Lanes(d));
  const auto vres = hn::Set(d, res), vcap = hn::Set(d, cap), one = hn::Set(d, 1.0f);
  const auto zero = hn::Zero(d);
  int x = 0;
  for (; x + N <= n; x += N) {
    const auto d2 = hn::LoadU(d, row + x);
    const auto outside = hn::Min(vcap, hn::Mul(vres, hn::Sqrt(d2)));
    const auto inside =
        hn::Neg(hn::Min(vcap, hn::Mul(vres, hn::Sub(hn::Sqrt(hn::LoadU(d, d2_free + x)), one))));
    hn::StoreU(hn::IfThenElse(hn::Eq(d2, zero), inside, outside), d, row + x);
  }
  for (; x < n; ++x) {
    row[x] = row[x] == 0.0f ? -std::min(cap, res * (std::sqrt(d2_free[x]) - 1.0f))
                            : std::min(cap, res * std::sqrt(row[x]));
  }
}

// ---------------------------------------------------------------------------
// Schedule A (grids within the int32 bound below): phase 1 along the rows,
// phase 2 down the columns with one column per lane, so that every load and
// store of both phases is contiguous (no transposition).

// Phase 1 of schedule A for columns [c0, c1) of one row: h[i] = cells to
// the nearest occupied cell of the row (kNoSite16 if none; int16 halves the
// memory traffic of both phases) and, when h_free is
// not null, to the nearest free cell. The row's occupancy becomes a bit mask
// (SIMD compares, 64 cells per word, computed on demand so that the search
// for the nearest occupied / free cell outside [c0, c1) reads only as far as
// it has to); then the runs of occupied cells are visited: a free gap (l, r)
// between occupied cells l and r gets min(i − l, r − i), a run [a, b) gets 0
// in h and min(i − (a − 1), b − i) in h_free. If c1 == nx, entries
// [nx, padded) are set to kNoSite16. `bits` holds (nx + 63) / 64 + 1 words.
// Cost O((c1 − c0) / lanes + runs + the outward searches).
class RowBits {
 public:
  RowBits(const float* HWY_RESTRICT occ, int nx, std::uint64_t* HWY_RESTRICT bits)
      : occ_(occ), nx_(nx), bits_(bits) {}

  // First occupied (set) / free (clear) cell >= p, or nx.
  int next(int p, bool set) {
    while (p < nx_) {
      const int w = p / 64;
      std::uint64_t m = set ? word(w) : ~word(w);
      m &= ~std::uint64_t{0} << (p % 64);
      if (m != 0) return std::min(nx_, w * 64 + __builtin_ctzll(m));
      p = (w + 1) * 64;
    }
    return nx_;
  }
  // Last occupied (set) / free (clear) cell <= p, or −1.
  int prev(int p, bool set) {
    while (p >= 0) {
      const int w = p / 64;
      std::uint64_t m = set ? word(w) : ~word(w);
      m &= ~std::uint64_t{0} >> (63 - p % 64);
      if (m != 0) return w * 64 + 63 - __builtin_clzll(m);
      p = w * 64 - 1;
    }
    return -1;
  }

 private:
  // Bits of cells [64w, 64w + 64) ∩ [0, nx): 1 = occupied (past nx: free).
  std::uint64_t word(int w) {
    if (w < lo_ || w >= hi_) {
      if (lo_ >= hi_) {
        lo_ = hi_ = w;
      }
      while (w < lo_) {
        --lo_;
        bits_[lo_] = compute(lo_);
      }
      while (w >= hi_) {
        bits_[hi_] = compute(hi_);
        ++hi_;
      }
    }
    return bits_[w];
  }
  std::uint64_t compute(int w) const {
    const hn::ScalableTag<float> d;
    const int N = static_cast<int>(hn::Lanes(d));
    const auto half = hn::Set(d, 0.5f);
    const int i0 = w * 64, i1 = std::min(nx_, i0 + 64);
    std::uint64_t m = 0;
    int i = i0;
    for (; i + N <= i1; i += N) {
      std::uint8_t packed[8] = {};
      hn::StoreMaskBits(d, hn::Ge(hn::LoadU(d, occ_ + i), half), packed);
      std::uint64_t v = 0;
      for (int k = 0; k < (N + 7) / 8; ++k) v |= std::uint64_t{packed[k]} << (8 * k);
      m |= v << (i - i0);  // N divides 64, so N bits fit from i − i0
    }
    for (; i < i1; ++i) {
      if (occ_[i] >= 0.5f) m |= std::uint64_t{1} << (i - i0);
    }
    return m;
  }

  const float* HWY_RESTRICT occ_;
  int nx_;
  std::uint64_t* HWY_RESTRICT bits_;
  int lo_ = 0, hi_ = 0;  // words [lo_, hi_) are computed
};

void RowDistances(const float* HWY_RESTRICT occ, int nx, int c0, int c1, int padded,
                  std::int16_t* HWY_RESTRICT h, std::int16_t* HWY_RESTRICT h_free,
                  std::uint64_t* HWY_RESTRICT bits) {
  RowBits row(occ, nx, bits);
  constexpr std::int32_t kFar = detail::kNoSite16;
  // min(x − left, right − x, kNoSite16) on [lo, hi); a missing side is pushed
  // out by kNoSite16.
  const auto fill = [](std::int16_t* HWY_RESTRICT out, int lo, int hi, std::int32_t left,
                       std::int32_t right) {
    for (int x = lo; x < hi; ++x) {
      out[x] = static_cast<std::int16_t>(
          std::min(std::min(x - left, right - x), std::int32_t{detail::kNoSite16}));
    }
  };
  // The occupied cell before c0 (or none), and where a run that covers c0 starts.
  const int before = c0 > 0 ? row.prev(c0 - 1, true) : -1;
  std::int32_t last = before >= 0 ? before : -kFar;
  int p = c0;
  while (p < c1) {
    const int a = row.next(p, true);  // the next run of occupied cells starts at a
    const int gap_end = std::min(a, c1);
    fill(h, p, gap_end, last, a < nx ? a : nx + kFar);
    if (h_free) {
      for (int x = p; x < gap_end; ++x) h_free[x] = 0;
    }
    if (a >= c1) break;
    const int b = row.next(a, false);  // and ends before b
    const int run_end = std::min(b, c1);
    for (int x = a; x < run_end; ++x) h[x] = 0;
    if (h_free) {
      // The run's first cell: a, unless it started before c0.
      const int start = a > c0 ? a : row.prev(a, false) + 1;
      fill(h_free, a, run_end, start > 0 ? start - 1 : -kFar, b < nx ? b : nx + kFar);
    }
    last = b - 1;
    p = b;
  }
  if (c1 == nx) {
    for (int x = nx; x < padded; ++x) {
      h[x] = detail::kNoSite16;
      if (h_free) h_free[x] = detail::kNoSite16;
    }
  }
}

// Stores the first `count` lanes of v at p (all of them when count == N).
template <class D, class V>
HWY_INLINE void StoreFirst(D d, V v, int count, hn::TFromD<D>* HWY_RESTRICT p) {
  if (count == static_cast<int>(hn::Lanes(d))) {
    hn::StoreU(v, d, p);
  } else {
    HWY_ALIGN hn::TFromD<D> lanes[hn::MaxLanes(d)];
    hn::Store(v, d, lanes);
    for (int k = 0; k < count; ++k) p[k] = lanes[k];
  }
}
template <class D>
HWY_INLINE hn::Vec<D> LoadFirst(D d, int count, const hn::TFromD<D>* HWY_RESTRICT p) {
  if (count == static_cast<int>(hn::Lanes(d))) return hn::LoadU(d, p);
  HWY_ALIGN hn::TFromD<D> lanes[hn::MaxLanes(d)] = {};
  for (int k = 0; k < count; ++k) lanes[k] = p[k];
  return hn::Load(d, lanes);
}

// What the fill of ColumnEnvelopes writes for a block.
enum class FillMode {
  kDistance,  // min(cap, res·sqrt(d²))                          (D1)
  kSquared,   // d² as float: the first pass of (D2)
  kSigned,    // (D2) from d²_occupied already there and this pass's d²_free
  kFinish,    // min(cap, res·sqrt(d²_occupied already there)), this pass unused
};

// Phase 2 of schedule A for K blocks of N columns, block k = columns
// [c0 + k·N, c0 + k·N + cols[k]) (cols[k] <= N, 0 for none), one column per
// lane: d²(i, x) = min_q h(i, q)² + (x − q)² by the exact integer envelope of
// detail::envelope_row, run in lockstep across the lanes and the K blocks
// (whose dependency chains interleave). The stack is a linked list through
// the sites: pushing site q stores link[k][q·N + lane] = F(top) << shift |
// top, the entry below it and its F in one int32 (a contiguous store, as q is
// the same in every lane); a pop or a step of the fill reads one level down
// with one gather. Site index kNone = 2^shift − 1 (>= ny) marks "no entry",
// so an empty stack needs no counter. The fill runs from the last row up,
// moving to the entry below while it is at least as low at x, and writes the
// output rows directly (mode[k], see FillMode). If kTrackZero, any_zero[k]
// receives whether some site of block k has h = 0 (an occupied cell in the
// block). The caller ensures ((nx − 1)² + (ny − 1)²) << shift < 2³¹ with
// 2^shift > ny, which keeps F, the products and d² in int32; link arrays hold
// 2^shift·N entries.
// Two versions: the fixed-width targets keep the per-block state in arrays of
// vectors (registers once the loops over k unroll); the scalable targets
// (SVE), whose sizeless vectors cannot form arrays, the same algorithm with
// the state in VecArray / MaskArray stack buffers. A change to one is a
// change to both; the target tests check each against the reference.
#if !HWY_HAVE_SCALABLE
template <int K, bool kTrackZero>
void ColumnEnvelopes(const std::int16_t* HWY_RESTRICT h, std::ptrdiff_t hs, int c0, const int* cols,
                     int ny, int shift, std::int32_t* const* link, const FillMode* mode, float* out,
                     std::ptrdiff_t os, float res, float cap, bool* any_zero_out) {
  const hn::ScalableTag<std::int32_t> di;
  const hn::Rebind<float, decltype(di)> df;
  using V = hn::Vec<decltype(di)>;
  using M = hn::Mask<decltype(di)>;
  const int N = static_cast<int>(hn::Lanes(di));
  const V lane = hn::Iota(di, 0);
  const V vN = hn::Set(di, N);
  const V zero = hn::Zero(di);
  const hn::Rebind<std::int16_t, decltype(di)> d16;
  const V none = hn::Set(di, detail::kNoSite16);
  const V no_entry = hn::Set(di, (1 << shift) - 1);  // also the index mask
  M col_valid[K];
  // Stack: top (t, f_t) and second (s, f_s) in registers.
  V t[K], f_t[K], s[K], f_s[K];
  M any_zero[K];
  for (int k = 0; k < K; ++k) {
    col_valid[k] = hn::Lt(lane, hn::Set(di, cols[k]));
    t[k] = s[k] = no_entry;
    f_t[k] = f_s[k] = zero;
    any_zero[k] = hn::Lt(zero, zero);  // all false
  }
  for (int q = 0; q < ny; ++q) {
    const V vq = hn::Set(di, q);
    const std::int16_t* HWY_RESTRICT hrow = h + q * hs + c0;
    M valid[K];
    V fq[K];
    for (int k = 0; k < K; ++k) {
      // Columns past nx read the row's padding (kNoSite) or, for an empty
      // block, the block before it; col_valid drops them.
      const V hq = hn::PromoteTo(di, hn::LoadU(d16, hrow + (cols[k] > 0 ? k * N : 0)));
      valid[k] = hn::And(col_valid[k], hn::Lt(hq, none));
      if (kTrackZero) any_zero[k] = hn::Or(any_zero[k], hn::And(valid[k], hn::Eq(hq, zero)));
      const V h_safe = hn::IfThenElseZero(valid[k], hq);
      fq[k] = hn::Add(hn::Mul(h_safe, h_safe), hn::Set(di, q * q));
    }
    for (;;) {
      M pop[K];
      bool any = false;
      for (int k = 0; k < K; ++k) {
        const M active = hn::And(valid[k], hn::Lt(s[k], no_entry));
        // Pop the top t (second s) when (F(q) − F(t))·(t − s) <= (F(t) − F(s))·(q − t).
        const V lhs = hn::Mul(hn::Sub(fq[k], f_t[k]), hn::Sub(t[k], s[k]));
        const V rhs = hn::Mul(hn::Sub(f_t[k], f_s[k]), hn::Sub(vq, t[k]));
        pop[k] = hn::AndNot(hn::Gt(lhs, rhs), active);
        any |= !hn::AllFalse(di, pop[k]);
      }
      if (!any) break;
      for (int k = 0; k < K; ++k) {
        const V below = hn::GatherIndex(di, link[k], hn::Add(hn::Mul(s[k], vN), lane));
        t[k] = hn::IfThenElse(pop[k], s[k], t[k]);
        f_t[k] = hn::IfThenElse(pop[k], f_s[k], f_t[k]);
        s[k] = hn::IfThenElse(pop[k], hn::And(below, no_entry), s[k]);
        f_s[k] = hn::IfThenElse(pop[k], hn::ShiftRightSame(below, shift), f_s[k]);
      }
    }
    for (int k = 0; k < K; ++k) {
      hn::StoreU(hn::Or(hn::ShiftLeftSame(f_t[k], shift), t[k]), di, link[k] + q * N);
      s[k] = hn::IfThenElse(valid[k], t[k], s[k]);
      f_s[k] = hn::IfThenElse(valid[k], f_t[k], f_s[k]);
      t[k] = hn::IfThenElse(valid[k], vq, t[k]);
      f_t[k] = hn::IfThenElse(valid[k], fq[k], f_t[k]);
    }
  }
  const auto inf = hn::Set(df, std::numeric_limits<float>::infinity());
  const auto vres = hn::Set(df, res), vcap = hn::Set(df, cap), fone = hn::Set(df, 1.0f);
  const auto fzero = hn::Zero(df);
  hn::Mask<decltype(df)> has_site[K];
  for (int k = 0; k < K; ++k) has_site[k] = hn::RebindMask(df, hn::Lt(t[k], no_entry));
  // Fill: (t, f_t) is the current entry, (s, f_s) the one below it.
  for (int x = ny - 1; x >= 0; --x) {
    const V two_x = hn::Set(di, 2 * x);
    for (;;) {
      M step[K];
      bool any = false;
      for (int k = 0; k < K; ++k) {
        // Step down while the entry below is at least as low at x:
        // F(s) − 2x·s <= F(t) − 2x·t.
        step[k] = hn::AndNot(
            hn::Gt(hn::Sub(f_s[k], hn::Mul(two_x, s[k])), hn::Sub(f_t[k], hn::Mul(two_x, t[k]))),
            hn::Lt(s[k], no_entry));
        any |= !hn::AllFalse(di, step[k]);
      }
      if (!any) break;
      for (int k = 0; k < K; ++k) {
        const V below = hn::GatherIndex(di, link[k], hn::Add(hn::Mul(s[k], vN), lane));
        t[k] = hn::IfThenElse(step[k], s[k], t[k]);
        f_t[k] = hn::IfThenElse(step[k], f_s[k], f_t[k]);
        s[k] = hn::IfThenElse(step[k], hn::And(below, no_entry), s[k]);
        f_s[k] = hn::IfThenElse(step[k], hn::ShiftRightSame(below, shift), f_s[k]);
      }
    }
    float* HWY_RESTRICT orow = out + x * os + c0;
    for (int k = 0; k < K; ++k) {
      if (cols[k] <= 0) continue;
      // d² = F(t) − 2x·t + x².
      const V d2i = hn::Add(hn::Sub(f_t[k], hn::Mul(two_x, t[k])), hn::Set(di, x * x));
      const auto d2 = hn::IfThenElse(has_site[k], hn::ConvertTo(df, d2i), inf);
      float* HWY_RESTRICT dst = orow + k * N;
      if (mode[k] == FillMode::kSquared) {
        StoreFirst(df, d2, cols[k], dst);
      } else if (mode[k] == FillMode::kDistance) {
        StoreFirst(df, hn::Min(vcap, hn::Mul(vres, hn::Sqrt(d2))), cols[k], dst);
      } else {
        const auto d2_occupied = LoadFirst(df, cols[k], dst);
        const auto outside = hn::Min(vcap, hn::Mul(vres, hn::Sqrt(d2_occupied)));
        if (mode[k] == FillMode::kFinish) {
          StoreFirst(df, outside, cols[k], dst);
        } else {
          const auto inside = hn::Neg(hn::Min(vcap, hn::Mul(vres, hn::Sub(hn::Sqrt(d2), fone))));
          StoreFirst(df, hn::IfThenElse(hn::Eq(d2_occupied, fzero), inside, outside), cols[k], dst);
        }
      }
    }
  }
  if (kTrackZero) {
    for (int k = 0; k < K; ++k) any_zero_out[k] = !hn::AllFalse(di, any_zero[k]);
  }
}
#else   // HWY_HAVE_SCALABLE
template <int K, bool kTrackZero>
void ColumnEnvelopes(const std::int16_t* HWY_RESTRICT h, std::ptrdiff_t hs, int c0, const int* cols,
                     int ny, int shift, std::int32_t* const* link, const FillMode* mode, float* out,
                     std::ptrdiff_t os, float res, float cap, bool* any_zero_out) {
  const hn::ScalableTag<std::int32_t> di;
  const hn::Rebind<float, decltype(di)> df;
  using V = hn::Vec<decltype(di)>;
  using M = hn::Mask<decltype(di)>;
  const int N = static_cast<int>(hn::Lanes(di));
  const V lane = hn::Iota(di, 0);
  const V vN = hn::Set(di, N);
  const V zero = hn::Zero(di);
  const hn::Rebind<std::int16_t, decltype(di)> d16;
  const V none = hn::Set(di, detail::kNoSite16);
  const V no_entry = hn::Set(di, (1 << shift) - 1);  // also the index mask
  // Per block k, in VecArray / MaskArray (held-inl.h: stack buffers).
  using Vs = VecArray<std::int32_t, K>;
  using Ms = MaskArray<std::int32_t, K>;
  Ms col_valid;
  // Stack: top (t, f_t) and second (s, f_s).
  Vs t, f_t, s, f_s;
  Ms any_zero;
  for (int k = 0; k < K; ++k) {
    SetAt(di, col_valid, k, hn::Lt(lane, hn::Set(di, cols[k])));
    SetAt(di, t, k, no_entry);
    SetAt(di, s, k, no_entry);
    SetAt(di, f_t, k, zero);
    SetAt(di, f_s, k, zero);
    SetAt(di, any_zero, k, hn::Lt(zero, zero));  // all false
  }
  // One step down the stack of block k where `where` (a pop, or a step of
  // the fill): (t, f_t) = (s, f_s), (s, f_s) = the entry below s.
  const auto down = [&](int k, M where) {
    const V sk = GetAt(di, s, k), f_sk = GetAt(di, f_s, k);
    const V below = hn::GatherIndex(di, link[k], hn::Add(hn::Mul(sk, vN), lane));
    SetAt(di, t, k, hn::IfThenElse(where, sk, GetAt(di, t, k)));
    SetAt(di, f_t, k, hn::IfThenElse(where, f_sk, GetAt(di, f_t, k)));
    SetAt(di, s, k, hn::IfThenElse(where, hn::And(below, no_entry), sk));
    SetAt(di, f_s, k, hn::IfThenElse(where, hn::ShiftRightSame(below, shift), f_sk));
  };
  for (int q = 0; q < ny; ++q) {
    const V vq = hn::Set(di, q);
    const std::int16_t* HWY_RESTRICT hrow = h + q * hs + c0;
    Ms valid;
    Vs fq;
    for (int k = 0; k < K; ++k) {
      // Columns past nx read the row's padding (kNoSite) or, for an empty
      // block, the block before it; col_valid drops them.
      const V hq = hn::PromoteTo(di, hn::LoadU(d16, hrow + (cols[k] > 0 ? k * N : 0)));
      const M valid_k = hn::And(GetAt(di, col_valid, k), hn::Lt(hq, none));
      SetAt(di, valid, k, valid_k);
      if (kTrackZero) {
        SetAt(di, any_zero, k, hn::Or(GetAt(di, any_zero, k), hn::And(valid_k, hn::Eq(hq, zero))));
      }
      const V h_safe = hn::IfThenElseZero(valid_k, hq);
      SetAt(di, fq, k, hn::Add(hn::Mul(h_safe, h_safe), hn::Set(di, q * q)));
    }
    for (;;) {
      Ms pop;
      bool any = false;
      for (int k = 0; k < K; ++k) {
        const V tk = GetAt(di, t, k), sk = GetAt(di, s, k), f_tk = GetAt(di, f_t, k);
        const M active = hn::And(GetAt(di, valid, k), hn::Lt(sk, no_entry));
        // Pop the top t (second s) when (F(q) − F(t))·(t − s) <= (F(t) − F(s))·(q − t).
        const V lhs = hn::Mul(hn::Sub(GetAt(di, fq, k), f_tk), hn::Sub(tk, sk));
        const V rhs = hn::Mul(hn::Sub(f_tk, GetAt(di, f_s, k)), hn::Sub(vq, tk));
        const M pop_k = hn::AndNot(hn::Gt(lhs, rhs), active);
        SetAt(di, pop, k, pop_k);
        any |= !hn::AllFalse(di, pop_k);
      }
      if (!any) break;
      for (int k = 0; k < K; ++k) down(k, GetAt(di, pop, k));
    }
    for (int k = 0; k < K; ++k) {
      const V tk = GetAt(di, t, k), f_tk = GetAt(di, f_t, k);
      const M valid_k = GetAt(di, valid, k);
      hn::StoreU(hn::Or(hn::ShiftLeftSame(f_tk, shift), tk), di, link[k] + q * N);
      SetAt(di, s, k, hn::IfThenElse(valid_k, tk, GetAt(di, s, k)));
      SetAt(di, f_s, k, hn::IfThenElse(valid_k, f_tk, GetAt(di, f_s, k)));
      SetAt(di, t, k, hn::IfThenElse(valid_k, vq, tk));
      SetAt(di, f_t, k, hn::IfThenElse(valid_k, GetAt(di, fq, k), f_tk));
    }
  }
  const auto inf = hn::Set(df, std::numeric_limits<float>::infinity());
  const auto vres = hn::Set(df, res), vcap = hn::Set(df, cap), fone = hn::Set(df, 1.0f);
  const auto fzero = hn::Zero(df);
  MaskArray<float, K> has_site;
  for (int k = 0; k < K; ++k) {
    SetAt(df, has_site, k, hn::RebindMask(df, hn::Lt(GetAt(di, t, k), no_entry)));
  }
  // Fill: (t, f_t) is the current entry, (s, f_s) the one below it.
  for (int x = ny - 1; x >= 0; --x) {
    const V two_x = hn::Set(di, 2 * x);
    for (;;) {
      Ms step;
      bool any = false;
      for (int k = 0; k < K; ++k) {
        // Step down while the entry below is at least as low at x:
        // F(s) − 2x·s <= F(t) − 2x·t.
        const V sk = GetAt(di, s, k);
        const M step_k =
            hn::AndNot(hn::Gt(hn::Sub(GetAt(di, f_s, k), hn::Mul(two_x, sk)),
                              hn::Sub(GetAt(di, f_t, k), hn::Mul(two_x, GetAt(di, t, k)))),
                       hn::Lt(sk, no_entry));
        SetAt(di, step, k, step_k);
        any |= !hn::AllFalse(di, step_k);
      }
      if (!any) break;
      for (int k = 0; k < K; ++k) down(k, GetAt(di, step, k));
    }
    float* HWY_RESTRICT orow = out + x * os + c0;
    for (int k = 0; k < K; ++k) {
      if (cols[k] <= 0) continue;
      // d² = F(t) − 2x·t + x².
      const V d2i =
          hn::Add(hn::Sub(GetAt(di, f_t, k), hn::Mul(two_x, GetAt(di, t, k))), hn::Set(di, x * x));
      const auto d2 = hn::IfThenElse(GetAt(df, has_site, k), hn::ConvertTo(df, d2i), inf);
      float* HWY_RESTRICT dst = orow + k * N;
      if (mode[k] == FillMode::kSquared) {
        StoreFirst(df, d2, cols[k], dst);
      } else if (mode[k] == FillMode::kDistance) {
        StoreFirst(df, hn::Min(vcap, hn::Mul(vres, hn::Sqrt(d2))), cols[k], dst);
      } else {
        const auto d2_occupied = LoadFirst(df, cols[k], dst);
        const auto outside = hn::Min(vcap, hn::Mul(vres, hn::Sqrt(d2_occupied)));
        if (mode[k] == FillMode::kFinish) {
          StoreFirst(df, outside, cols[k], dst);
        } else {
          const auto inside = hn::Neg(hn::Min(vcap, hn::Mul(vres, hn::Sub(hn::Sqrt(d2), fone))));
          StoreFirst(df, hn::IfThenElse(hn::Eq(d2_occupied, fzero), inside, outside), cols[k], dst);
        }
      }
    }
  }
  if (kTrackZero) {
    for (int k = 0; k < K; ++k) any_zero_out[k] = !hn::AllFalse(di, GetAt(di, any_zero, k));
  }
}
#endif  // HWY_HAVE_SCALABLE

// The fast (D1) / (D2) over a whole grid. `columns` holds 2·gs·ny int32 (the
// second half for the free-cell distances when `signed_field`); per thread,
// `bits`, `envelope` and `scratch` hold the strides of
// detail::distance_transform_layout. lockstep_shift >= 0 selects schedule A
// with that packing shift (the caller checked its int32 bound); otherwise
// schedule B: vertical sweeps (ColumnSweeps), then the row-by-row int64
// envelope. in_place: the output overlaps the input.
void DistanceTransformImpl(const float* occ, std::ptrdiff_t os, float* out, std::ptrdiff_t ostride,
                           int nx, int ny, float res, float cap, bool signed_field,
                           std::int32_t* columns, std::ptrdiff_t gs, std::uint64_t* bits,
                           std::ptrdiff_t bits_stride, std::int32_t* envelope,
                           std::ptrdiff_t envelope_stride, float* scratch,
                           std::ptrdiff_t scratch_stride, int lockstep_shift, bool in_place,
                           int max_threads) {
  const hn::ScalableTag<float> d;
  const int N = static_cast<int>(hn::Lanes(d));
  const bool lockstep = lockstep_shift >= 0 && N <= detail::kMaxLanes;
  std::int32_t* g = columns;
  std::int32_t* g_free = signed_field ? columns + gs * ny : nullptr;
  // Schedule A keeps its row distances in int16 in the same buffer, rows a
  // multiple of 64 bytes apart (threads write disjoint column ranges).
  const std::ptrdiff_t hs = (gs + 31) / 32 * 32;
  std::int16_t* h = reinterpret_cast<std::int16_t*>(columns);
  std::int16_t* h_free = signed_field ? h + hs * ny : nullptr;
  // At most max_threads threads: the envelopes are sized for that many (a
  // plain region may get more than omp_get_max_threads() said under LLVM's
  // libomp; docs/testing.md, "ThreadSanitizer").
  // No region at one thread (libgomp allocates a team for each one entered):
  // the body runs as is, its worksharing loops orphaned (serial).
  const auto team = [&]() {
    const int thread = omp_get_thread_num();
    std::int32_t* env = envelope + thread * envelope_stride;
    if (lockstep) {
      // Each thread takes a contiguous range of blocks of N columns (an even
      // split; each column's result does not depend on the grouping) and
      // computes phase 1 and then phase 2 there. Phase 1's search for the
      // nearest occupied cell may read other threads' columns, so a barrier
      // separates the phases when the output overwrites the input.
      const int threads = omp_get_num_threads();
      const int blocks = (nx + N - 1) / N;
      const int b_begin = static_cast<int>(static_cast<std::int64_t>(blocks) * thread / threads);
      const int b_end =
          static_cast<int>(static_cast<std::int64_t>(blocks) * (thread + 1) / threads);
      const int c_begin = std::min(nx, b_begin * N), c_end = std::min(nx, b_end * N);
      for (int j = 0; j < ny && c_begin < c_end; ++j) {
        RowDistances(occ + j * os, nx, c_begin, c_end, static_cast<int>(hs), h + j * hs,
                     h_free ? h_free + j * hs : nullptr, bits + thread * bits_stride);
      }
      if (in_place) {
#pragma omp barrier
      }
      // Phase 2, two blocks at a time; an odd block left over at the end of
      // a thread's range runs alone (K = 1) instead of beside an empty
      // partner, which cost as much as a pair (at 400 columns one thread
      // has 13 blocks: 7 steps against the other's 6 before).
      constexpr int kGroup = detail::kBlocksPerStep;
      std::int32_t* links[kGroup];
      for (int k = 0; k < kGroup; ++k) links[k] = env + k * (envelope_stride / kGroup);
      const auto step = [&]<int K>(int b) {
        const int c0 = b * N;
        int cols[K];
        for (int k = 0; k < K; ++k) cols[k] = std::min(N, nx - c0 - k * N);
        FillMode mode[K];
        if (!signed_field) {
          std::fill_n(mode, K, FillMode::kDistance);
          ColumnEnvelopes<K, false>(h, hs, c0, cols, ny, lockstep_shift, links, mode, out, ostride,
                                    res, cap, nullptr);
          return;
        }
        // (D2): d²_occupied first; the free-cell pass then combines, or only
        // finishes the blocks that hold no occupied cell.
        std::fill_n(mode, K, FillMode::kSquared);
        bool occupied[K];
        ColumnEnvelopes<K, true>(h, hs, c0, cols, ny, lockstep_shift, links, mode, out, ostride,
                                 res, cap, occupied);
        for (int k = 0; k < K; ++k) mode[k] = occupied[k] ? FillMode::kSigned : FillMode::kFinish;
        ColumnEnvelopes<K, false>(h_free, hs, c0, cols, ny, lockstep_shift, links, mode, out,
                                  ostride, res, cap, nullptr);
      };
      int b = b_begin;
      for (; b + kGroup <= b_end; b += kGroup) step.template operator()<kGroup>(b);
      for (; b < b_end; ++b) step.template operator()<1>(b);
    } else {
      const int blocks = (nx + detail::kColumnBlock - 1) / detail::kColumnBlock;
      float* d2_free = scratch + thread * scratch_stride;
#pragma omp for schedule(static)
      for (int b = 0; b < blocks; ++b) {
        const int i0 = b * detail::kColumnBlock;
        const int i1 = std::min(nx, i0 + detail::kColumnBlock);
        ColumnSweeps(occ, os, g, g_free, gs, i0, i1, ny);
      }
#pragma omp for schedule(static)
      for (int j = 0; j < ny; ++j) {
        float* row = out + j * ostride;
        std::int32_t* v = env;
        std::int32_t* f = env + envelope_stride / 2;
        const detail::EnvelopeRow e = detail::envelope_row(g + j * gs, nx, v, f, row);
        if (signed_field && e.has_zero_site) {
          detail::envelope_row(g_free + j * gs, nx, v, f, d2_free);
          FinishRowSigned(row, d2_free, nx, res, cap);
        } else {
          FinishRow(row, nx, res, cap);
        }
      }
    }
  };
  if (spot::detail::team_region_needed(max_threads)) {
#pragma omp parallel num_threads(max_threads) if (max_threads > 1)
    team();
  } else {
    team();
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace spot
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <limits>
#include <sstream>
#include <utility>
#include <vector>

#include "kernels/common/dispatch_internal.hpp"
#include "spot/distance_field.hpp"
#include "spot/error.hpp"

namespace spot {

HWY_EXPORT(DistanceTransformImpl);

struct DistanceTransformAccess {
  static std::vector<std::int32_t>& columns(DistanceTransformWorkspace& w) {
    return w.column_distance_;
  }
  static std::vector<std::int32_t>& envelope(DistanceTransformWorkspace& w) { return w.envelope_; }
  static std::vector<float>& scratch(DistanceTransformWorkspace& w) { return w.scratch_; }
  static std::vector<std::uint64_t>& bits(DistanceTransformWorkspace& w) { return w.bits_; }
};

namespace {

// Grids this small run on one thread (an OpenMP region costs ~3 µs here).
constexpr std::int64_t kParallelMinCells = 16384;

// Whether the memory of the two views' cells overlaps.
bool overlaps(ConstGridView a, GridView b) {
  const auto span = [](const float* p, std::ptrdiff_t stride, int nx, int ny) {
    const auto begin = reinterpret_cast<std::uintptr_t>(p);
    const auto end = reinterpret_cast<std::uintptr_t>(p + (ny - 1) * stride + nx);
    return std::pair{begin, end};
  };
  const auto [a0, a1] = span(a.data(), a.stride(), a.nx(), a.ny());
  const auto [b0, b1] = span(b.data(), b.stride(), b.nx(), b.ny());
  return a0 < b1 && b0 < a1;
}

}  // namespace

void detail::distance_transform_fast(ConstGridView occupied, GridView distance,
                                     DistanceTransformWorkspace& workspace, bool signed_field) {
  detail::apply_target_from_env();
  const int nx = occupied.nx(), ny = occupied.ny();
  const bool parallel = occupied.geometry().cells() >= kParallelMinCells;
  const int threads = parallel ? std::max(1, omp_get_max_threads()) : 1;
  workspace.reserve(nx, ny, threads);
  const std::ptrdiff_t gs = padded_stride(nx);
  const detail::DistanceTransformLayout layout = detail::distance_transform_layout(nx, ny);
  HWY_DYNAMIC_DISPATCH(DistanceTransformImpl)
  (occupied.data(), occupied.stride(), distance.data(), distance.stride(), nx, ny,
   static_cast<float>(occupied.resolution()), static_cast<float>(kDistanceCap), signed_field,
   detail::align64(DistanceTransformAccess::columns(workspace).data()), gs,
   detail::align64(DistanceTransformAccess::bits(workspace).data()), layout.bits_stride,
   detail::align64(DistanceTransformAccess::envelope(workspace).data()), layout.envelope_stride,
   detail::align64(DistanceTransformAccess::scratch(workspace).data()), layout.scratch_stride,
   layout.lockstep_shift, overlaps(occupied, distance), threads);
}

}  // namespace spot
#endif  // HWY_ONCE

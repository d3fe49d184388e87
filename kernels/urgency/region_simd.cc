// Fast disk sums and contour gradients, the Highway body of DiskIntegrator
// (kernels/urgency/region.cc; include/spot/region.hpp, docs/model.md
// R1, R2). The maths, per centre c = (cx, cy), radius r, resolution res:
//   (R1) V(c) = Σ_b η_b · res · [P_j(q + h̄_b) − P_j(q − h̄_b)],  j = ⌊b/m⌋,
//        bands b of height δ = res/m (m = disk_bands_per_row), clamped edge
//        offsets t_b = clamp(y₀ + b·δ − cy, −r, r), η_b = t_(b+1) − t_b,
//        A_b = 2(H(t_(b+1)) − H(t_b)) the area of disk ∩ band, h̄_b =
//        A_b/(2 η_b res) the mean half chord in cells, q = (cx − x₀)/res,
//        P_j(u) = S_j[k] + (u − k)(S_j[k+1] − S_j[k]), k = ⌊u⌋, u clamped to
//        [0, nx]: row j's prefix sum with a fractional end cell;
//   (R2) ∇V(c) ≈ (2π r/N) · Σ_k U_bl(c + r e_k) · e_k.
// The schedule: per centre, bands in double-precision SIMD (edge t, h through
// a small stack buffer; Δφ of each band from a short series instead of two
// asin; prefix-sum pairs by 128-bit loads on AVX2/AVX-512, by gathers
// elsewhere), contour points in float SIMD (bilinear from a quad table of the
// 2×2 corners of every lattice cell built from a bordered copy of U: one
// 128-bit load per point and a transpose on AVX2/AVX-512, two 64-bit
// gathers elsewhere), OpenMP over centres. DiskKernelArgs::gathers selects the
// gathers on every target (the previous schedule, kept for comparison: the
// same values). Each centre is computed by one thread with the same instruction
// sequence whatever the thread count: results are bit-identical across
// thread counts.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/urgency/region_simd.cc"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

#include "hwy/contrib/math/math-inl.h"  // after highway.h

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "kernels/common/parallel.hpp"
#include "kernels/urgency/region_internal.hpp"

HWY_BEFORE_NAMESPACE();
namespace spot {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Bands per chunk of band edges held on the stack (multiple of any lane count).
constexpr int kBandChunk = 128;
// Below this many centres the disks run on one thread. The optimizer calls
// evaluate() once per cost evaluation (~150 times per solve) with ~20
// centres: a parallel region per call made each solve wait on the other core
// 150 times, which on a loaded machine is far slower than one thread
// (docs/performance.md, "History").
constexpr std::int64_t kParallelMinCentres = 64;
// Band angles Δφ = asin(w) use the Taylor series below this w (where 12
// terms are exact to ~2e-17 relative), Highway's full Asin above it; below
// kAsinShortMax 6 terms are (~4e-17).
constexpr double kAsinSeriesMax = 0.25;
constexpr double kAsinShortMax = 0.06;

// Taylor coefficients of asin: asin(w) = Σ_n c_n w^(2n+1), c_0 = 1,
// c_(n+1) = c_n (2n+1)² / ((2n+2)(2n+3)).
constexpr std::array<double, 12> AsinCoefficients() {
  std::array<double, 12> c{};
  c[0] = 1.0;
  for (int n = 0; n + 1 < 12; ++n) {
    c[n + 1] = c[n] * (2.0 * n + 1) * (2.0 * n + 1) / ((2.0 * n + 2) * (2.0 * n + 3));
  }
  return c;
}
constexpr std::array<double, 12> kAsinC = AsinCoefficients();

// asin(w) for 0 <= w <= kAsinSeriesMax (kTerms = 12) or kAsinShortMax
// (kTerms = 6): Σ_n c_n x^n · w with x = w², by Estrin's scheme (short
// dependency chains).
template <int kTerms, class D, class V>
HWY_INLINE V AsinSeries(D d, V w) {
  static_assert(kTerms == 6 || kTerms == 12, "6 or 12 terms");
  const V x = hn::Mul(w, w), x2 = hn::Mul(x, x), x4 = hn::Mul(x2, x2);
  auto pair = [&](int n) {  // c_n + c_(n+1) x
    return hn::MulAdd(hn::Set(d, kAsinC[n + 1]), x, hn::Set(d, kAsinC[n]));
  };
  const V q0 = hn::MulAdd(pair(2), x2, pair(0));  // c0 .. c3
  if constexpr (kTerms == 6) {
    return hn::Mul(hn::MulAdd(pair(4), x4, q0), w);
  } else {
    const V q1 = hn::MulAdd(pair(6), x2, pair(4));   // c4 .. c7
    const V q2 = hn::MulAdd(pair(10), x2, pair(8));  // c8 .. c11
    return hn::Mul(hn::MulAdd(hn::MulAdd(q2, x4, q1), x4, q0), w);
  }
}

// φ = atan2(t, h) ∈ [−π/2, π/2] for an edge at t with h = sqrt(r² − t²):
// asin(t/r) where that is well conditioned (|t| <= r/√2), else
// sign(t)·(π/2 − asin(h/r)) (asin(t/r) near ±1 would amplify the rounding of
// t/r by r/h).
template <class D, class V>
HWY_INLINE V EdgeAngle(D d, V t, V h, V r) {
  const V s = hn::Div(t, r), c = hn::Div(h, r);
  const V sign = hn::And(hn::SignBit(d), t);
  const V near_pole = hn::Sub(hn::Set(d, 1.57079632679489661923), hn::Asin(d, c));
  return hn::IfThenElse(hn::Le(hn::Abs(s), hn::Set(d, 0.70710678118654752)), hn::Asin(d, s),
                        hn::Or(near_pole, sign));
}

#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
#include "kernels/urgency/region_avx512-inl.h"
#endif
// x86 targets with 256- or 512-bit vectors read the tables by 128-bit loads
// and transposes (region_x86-inl.h); the others by hardware gathers.
#undef SPOT_REGION_X86_LOADS  // once per target
#if HWY_TARGET == HWY_AVX2 || HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
#define SPOT_REGION_X86_LOADS 1
#include "kernels/urgency/region_x86-inl.h"
#else
#define SPOT_REGION_X86_LOADS 0
#endif

// sqrt(x) for x >= 0, exactly 0 at x = 0. On AVX-512 from the rsqrt14 seed
// (relative error < 2^-14) and two Newton steps (~1 ulp): vsqrtpd on 512-bit
// vectors is several times slower on the machines we target.
template <class D, class V = hn::Vec<D>>
HWY_INLINE V SqrtNonNeg(D d, V x) {
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
  const V xs = hn::Max(x, hn::Set(d, 1e-300));
  V y = Rsqrt14Avx512(xs);
  const V half_x = hn::Mul(hn::Set(d, 0.5), xs), three_halves = hn::Set(d, 1.5);
  y = hn::Mul(y, hn::NegMulAdd(hn::Mul(half_x, y), y, three_halves));
  y = hn::Mul(y, hn::NegMulAdd(hn::Mul(half_x, y), y, three_halves));
  return hn::Mul(x, y);
#else
  (void)d;
  return hn::Sqrt(x);
#endif
}

// Integer value of a double holding an integer in [0, 2^52): its mantissa
// bits after adding 2^52 (cheaper than ConvertTo's overflow handling).
template <class D, class V = hn::Vec<D>>
HWY_INLINE hn::Vec<hn::RebindToSigned<D>> SmallIntToInt64(D d, V v) {
  const hn::RebindToSigned<D> di;
  const V two52 = hn::Set(d, 4503599627370496.0);
  return hn::Sub(hn::BitCast(di, hn::Add(v, two52)), hn::BitCast(di, two52));
}

// Held<D>, Hold(), Use(): broadcast values kept in a struct (scalars on the
// scalable targets, vectors elsewhere).
#include "kernels/common/held-inl.h"

// Geometry shared by the band computations of one centre (read by Use()).
template <class D>
struct BandContext {
  using H = Held<D>;
  H zero, r, r2, inv_r2, series_max, short_max, delta, inv_m, half, two_res, tiny,
      inv_two_res_delta, q, nx, stride;
  const double* prefix;
  bool series_exact;
  BandContext(D d, const detail::DiskKernelArgs& a, double cx, double delta_)
      : zero(Hold(d, 0.0)),
        r(Hold(d, a.radius)),
        r2(Hold(d, a.radius * a.radius)),
        inv_r2(Hold(d, 1.0 / (a.radius * a.radius))),
        series_max(Hold(d, kAsinSeriesMax)),
        short_max(Hold(d, kAsinShortMax)),
        delta(Hold(d, delta_)),
        inv_m(Hold(d, 1.0 / a.bands_per_row)),
        half(Hold(d, 0.5)),
        two_res(Hold(d, 2.0 * a.resolution)),
        tiny(Hold(d, 1e-300)),
        inv_two_res_delta(Hold(d, 1.0 / (2.0 * a.resolution * delta_))),
        q(Hold(d, (cx - a.origin_x) / a.resolution)),
        nx(Hold(d, static_cast<double>(a.nx))),
        stride(Hold(d, static_cast<double>(a.prefix_stride))),
        prefix(a.prefix),
        series_exact(a.series_exact) {}
};

// Pass 1 of a band vector: the chord's prefix-sum indices and fractions and
// the band weight η, for bands with edges t0 < t1 (clamped to [−r, r]),
// h = sqrt(r² − t²), indices `band`. Stored to the chunk buffers at `k`
// (the gathers run in pass 2, all indices known, so that many are in flight).
// kEnd: a band that may hold the disk's top or bottom (η = t1 − t0 <= δ);
// otherwise an interior band (η = δ). Since r >= 32 δ (disk_bands_per_row)
// every band has Δφ <= acos(1 − 1/32) = 0.2507, so the series holds (the
// full formula is kept for r < 32 δ, which only the cap on m allows).
struct ChordBuffers {
  double* eta;
  double* f_lo;
  double* f_hi;
  int64_t* i_lo;
  int64_t* i_hi;
};

template <bool kEnd, bool kOneBandPerRow, bool kClampX, class D, class V = hn::Vec<D>>
HWY_INLINE void BandChords(D d, const BandContext<D>& c, V t0, V t1, V h0, V h1, V band,
                           const ChordBuffers& out, int k) {
  const hn::RebindToSigned<D> di;
  // Area of disk ∩ band A = 2(H(t1) − H(t0)) = (t1 h1 − t0 h0) + r² Δφ,
  // Δφ = φ1 − φ0 with sin Δφ = (t1 h0 − t0 h1)/r², cos Δφ ∝ h0 h1 + t0 t1.
  const V w = hn::Mul(hn::MulSub(t1, h0, hn::Mul(t0, h1)), Use(d, c.inv_r2));
  const V w_pos = hn::Max(w, Use(d, c.zero));
  V dphi = hn::AllTrue(d, hn::Le(w, Use(d, c.short_max))) ? AsinSeries<6>(d, w_pos)
                                                          : AsinSeries<12>(d, w_pos);
  if (HWY_UNLIKELY(!c.series_exact)) {  // r < 32 δ: some bands need asin
    const auto series_ok = hn::And(hn::Le(w, Use(d, c.series_max)),
                                   hn::Gt(hn::MulAdd(h0, h1, hn::Mul(t0, t1)), Use(d, c.zero)));
    if (!hn::AllTrue(d, series_ok)) {
      const V full = hn::Sub(EdgeAngle(d, t1, h1, Use(d, c.r)), EdgeAngle(d, t0, h0, Use(d, c.r)));
      dphi = hn::IfThenElse(series_ok, dphi, full);
    }
  }
  const V area = hn::MulAdd(Use(d, c.r2), dphi, hn::MulSub(t1, h1, hn::Mul(t0, h0)));
  // η: the band's height inside [cy − r, cy + r]; h̄ = A/(2η), in cells.
  V eta, hbar;
  if (kEnd) {
    eta = hn::Sub(t1, t0);
    hbar = hn::Div(area, hn::Mul(Use(d, c.two_res), hn::Max(eta, Use(d, c.tiny))));
  } else {
    eta = Use(d, c.delta);
    hbar = hn::Mul(area, Use(d, c.inv_two_res_delta));
  }
  const V row =
      kOneBandPerRow ? band : hn::Floor(hn::Mul(hn::Add(band, Use(d, c.half)), Use(d, c.inv_m)));
  const V base = hn::Mul(row, Use(d, c.stride));
  // Chord ends in cells, clamped to the window (unless the disk is inside it
  // with a cell to spare); S_j[nx + 1] = S_j[nx], so k = nx needs no special
  // case.
  V u_lo = hn::Sub(Use(d, c.q), hbar), u_hi = hn::Add(Use(d, c.q), hbar);
  if (kClampX) {
    u_lo = hn::Min(hn::Max(u_lo, Use(d, c.zero)), Use(d, c.nx));
    u_hi = hn::Min(hn::Max(u_hi, Use(d, c.zero)), Use(d, c.nx));
  }
  const V k_lo = hn::Floor(u_lo), k_hi = hn::Floor(u_hi);
  hn::Store(eta, d, out.eta + k);
  hn::Store(hn::Sub(u_lo, k_lo), d, out.f_lo + k);
  hn::Store(hn::Sub(u_hi, k_hi), d, out.f_hi + k);
  hn::Store(SmallIntToInt64(d, hn::Add(base, k_lo)), di, out.i_lo + k);
  hn::Store(SmallIntToInt64(d, hn::Add(base, k_hi)), di, out.i_hi + k);
}

// (prefix[i[k]], prefix[i[k] + 1]) for the lanes k of one vector of indices
// in memory: by 128-bit loads where SPOT_REGION_X86_LOADS (unless kGathers),
// else by two gathers. The same values either way.
template <bool kGathers, class D, class V = hn::Vec<D>>
HWY_INLINE void LoadPrefixPairs(D d, const double* HWY_RESTRICT prefix,
                                const int64_t* HWY_RESTRICT i, V& s0, V& s1) {
#if SPOT_REGION_X86_LOADS
  if constexpr (!kGathers) {
    LoadPairsX86(prefix, i, s0, s1);
    return;
  }
#endif
  const hn::RebindToSigned<D> di;
  const auto idx = hn::Load(di, i);
  s0 = hn::GatherIndex(d, prefix, idx);
  s1 = hn::GatherIndex(d, prefix + 1, idx);
}

// Pass 2: acc += η·[P_j(q + h̄) − P_j(q − h̄)] for `count` bands of the buffers
// (count a multiple of the lane count; padding bands have η = 0 and valid
// indices, and add 0).
template <bool kGathers, class D, class V = hn::Vec<D>>
HWY_INLINE V GatherChords(D d, const double* HWY_RESTRICT prefix, const ChordBuffers& in, int count,
                          V acc) {
  const int lanes = static_cast<int>(hn::Lanes(d));
  for (int k = 0; k < count; k += lanes) {
    V s0_lo, s1_lo, s0_hi, s1_hi;
    LoadPrefixPairs<kGathers>(d, prefix, in.i_lo + k, s0_lo, s1_lo);
    LoadPrefixPairs<kGathers>(d, prefix, in.i_hi + k, s0_hi, s1_hi);
    const V p_lo = hn::MulAdd(hn::Load(d, in.f_lo + k), hn::Sub(s1_lo, s0_lo), s0_lo);
    const V p_hi = hn::MulAdd(hn::Load(d, in.f_hi + k), hn::Sub(s1_hi, s0_hi), s0_hi);
    acc = hn::MulAdd(hn::Load(d, in.eta + k), hn::Sub(p_hi, p_lo), acc);
  }
  return acc;
}

// The interior bands [b_begin, b_end) of one centre, in chunks: t and h at
// their edges on the stack (edges past the chunk's last repeat it, so the
// padding bands have valid zero-width chords), then pass 1 and pass 2.
template <bool kGathers, bool kOneBandPerRow, bool kClampX, class D, class V = hn::Vec<D>>
HWY_INLINE V InteriorBands(D d, const BandContext<D>& c, const ChordBuffers& buf, double t_base,
                           std::int64_t b_begin, std::int64_t b_end, V acc) {
  const int lanes = static_cast<int>(hn::Lanes(d));
  constexpr int kMaxLanes = HWY_MAX_BYTES / sizeof(double);
  const auto v_t_base = hn::Set(d, t_base);
  constexpr int kEdges = kBandChunk + 2 * kMaxLanes;
  HWY_ALIGN double et[kEdges];
  HWY_ALIGN double eh[kEdges];
  for (std::int64_t b0 = b_begin; b0 < b_end; b0 += kBandChunk) {
    const int bands = static_cast<int>(std::min<std::int64_t>(kBandChunk, b_end - b0));
    const int bands_vec = (bands + lanes - 1) / lanes * lanes;
    const auto v_bands = hn::Set(d, static_cast<double>(bands));
    const auto v_b0 = hn::Set(d, static_cast<double>(b0));
    for (int e = 0; e <= bands_vec; e += lanes) {
      const auto edge = hn::Min(hn::Iota(d, static_cast<double>(e)), v_bands);
      auto t = hn::MulAdd(hn::Add(v_b0, edge), Use(d, c.delta), v_t_base);
      t = hn::Min(hn::Max(t, hn::Neg(Use(d, c.r))), Use(d, c.r));
      hn::Store(t, d, et + e);
      // r² − t² as (r − t)(r + t): exactly 0 at the clamp (an FMA of r² − t·t
      // would leave sqrt(rounding error of r²) there), accurate near it.
      hn::Store(SqrtNonNeg(d, hn::Max(hn::Mul(hn::Sub(Use(d, c.r), t), hn::Add(Use(d, c.r), t)),
                                      Use(d, c.zero))),
                d, eh + e);
    }
    const auto v_b_last = hn::Set(d, static_cast<double>(b_end - 1));
    for (int k = 0; k < bands; k += lanes) {
      const auto band = hn::Min(hn::Add(hn::Iota(d, static_cast<double>(k)), v_b0), v_b_last);
      BandChords<false, kOneBandPerRow, kClampX>(d, c, hn::Load(d, et + k),
                                                 hn::LoadU(d, et + k + 1), hn::Load(d, eh + k),
                                                 hn::LoadU(d, eh + k + 1), band, buf, k);
    }
    if (bands < bands_vec) {  // padding adds exactly 0: η = +0 in the lanes past `bands`
      // (a vector blend: a scalar loop here becomes a call of memset, which
      // spills every vector register around it)
      const int last = bands_vec - lanes;
      const auto keep = hn::FirstN(d, static_cast<std::size_t>(bands - last));
      hn::Store(hn::IfThenElseZero(keep, hn::Load(d, buf.eta + last)), d, buf.eta + last);
    }
    acc = GatherChords<kGathers>(d, c.prefix, buf, bands_vec, acc);
  }
  return acc;
}

// (R1) for one centre whose disk meets the window. Bands are the grid rows
// split into m = a.bands_per_row sub-bands of height δ = res/m; band b lies
// in row ⌊b/m⌋. The first and last bands (which hold the disk's bottom and
// top unless the window cuts them) take the general path; the bands between
// them the branch-free interior path.
template <bool kGathers>
HWY_INLINE double DiskValueOne(const detail::DiskKernelArgs& a, double cx, double cy) {
  using D = hn::ScalableTag<double>;
  const D d;
  const int lanes = static_cast<int>(hn::Lanes(d));
  const double r = a.radius, res = a.resolution;
  const int m = a.bands_per_row;
  const double delta = res / m;
  const std::int64_t b_lo = std::max<std::int64_t>(
      0, static_cast<std::int64_t>(std::floor((cy - r - a.origin_y) / delta)));
  const std::int64_t b_hi = std::min<std::int64_t>(
      static_cast<std::int64_t>(a.ny) * m - 1,
      static_cast<std::int64_t>(std::ceil((cy + r - a.origin_y) / delta)) - 1);
  if (b_lo > b_hi) return 0.0;
  const BandContext<D> c(d, a, cx, delta);
  const double t_base = a.origin_y - cy;  // t of band edge e: (y₀ − cy) + e·δ
  auto edge_t = [&](std::int64_t e) {
    return std::clamp(std::fma(static_cast<double>(e), delta, t_base), -r, r);
  };

  // Chord buffers for one chunk of bands (indices by row·stride + cell).
  constexpr int kMaxLanes = HWY_MAX_BYTES / sizeof(double);
  constexpr int kBuf = kBandChunk + kMaxLanes;
  HWY_ALIGN double eta[kBuf], f_lo[kBuf], f_hi[kBuf];
  HWY_ALIGN int64_t i_lo[kBuf], i_hi[kBuf];
  const ChordBuffers buf{eta, f_lo, f_hi, i_lo, i_hi};
  auto acc = Use(d, c.zero);

  // End bands b_lo and b_hi (once if equal); unused lanes have t0 = t1 and add 0.
  HWY_ALIGN double end_t0[kMaxLanes], end_t1[kMaxLanes], end_band[kMaxLanes];
  const int ends = b_hi > b_lo ? 2 : 1;
  const std::int64_t end_bands[2] = {b_lo, b_hi};
  int filled = 0;
  for (int e0 = 0; e0 < ends; e0 += lanes) {
    for (int l = 0; l < lanes; ++l) {
      const int e = e0 + l;
      end_band[l] = static_cast<double>(e < ends ? end_bands[e] : b_lo);
      end_t0[l] = e < ends ? edge_t(end_bands[e]) : r;
      end_t1[l] = e < ends ? edge_t(end_bands[e] + 1) : r;
    }
    const auto t0 = hn::Load(d, end_t0), t1 = hn::Load(d, end_t1);
    const auto h0 = SqrtNonNeg(
        d, hn::Max(hn::Mul(hn::Sub(Use(d, c.r), t0), hn::Add(Use(d, c.r), t0)), Use(d, c.zero)));
    const auto h1 = SqrtNonNeg(
        d, hn::Max(hn::Mul(hn::Sub(Use(d, c.r), t1), hn::Add(Use(d, c.r), t1)), Use(d, c.zero)));
    BandChords<true, false, true>(d, c, t0, t1, h0, h1, hn::Load(d, end_band), buf, filled);
    filled += lanes;
  }
  acc = GatherChords<kGathers>(d, a.prefix, buf, filled, acc);

  // Interior bands b_lo + 1 .. b_hi − 1.
  const bool one_band_per_row = m == 1;
  const bool clamp_x = cx - r < a.origin_x + res || cx + r > a.origin_x + (a.nx - 1) * res;
  if (one_band_per_row && !clamp_x) {
    acc = InteriorBands<kGathers, true, false>(d, c, buf, t_base, b_lo + 1, b_hi, acc);
  } else if (one_band_per_row) {
    acc = InteriorBands<kGathers, true, true>(d, c, buf, t_base, b_lo + 1, b_hi, acc);
  } else {
    acc = InteriorBands<kGathers, false, true>(d, c, buf, t_base, b_lo + 1, b_hi, acc);
  }
  return hn::GetLane(hn::SumOfLanes(d, acc)) * res;
}

// The four lattice values around each point from the quad table (DiskKernelArgs::quads):
// for a point whose lower-left lattice value is stored cell s, the floats at
// 2s .. 2s + 3 are u00, u01, u10, u11 (cell, the one above, the one to the
// right, above that). Where SPOT_REGION_X86_LOADS (unless kGathers) one
// 128-bit load per point and a transpose; elsewhere, where 64-bit lanes
// exist, two 64-bit gathers per point (u00 u01 and u10 u11), split into even
// and odd floats. The same values either way.
template <bool kGathers, class DF, class VF = hn::Vec<DF>,
          class VI = hn::Vec<hn::RebindToSigned<DF>>>
HWY_INLINE void GatherCorners(DF df, const float* HWY_RESTRICT quads, VI cell, VF& u00, VF& u10,
                              VF& u01, VF& u11) {
  const auto offset = hn::ShiftLeft<1>(cell);  // in floats
#if HWY_TARGET == HWY_SCALAR
  u00 = hn::GatherIndex(df, quads, offset);
  u01 = hn::GatherIndex(df, quads + 1, offset);
  u10 = hn::GatherIndex(df, quads + 2, offset);
  u11 = hn::GatherIndex(df, quads + 3, offset);
#else
#if SPOT_REGION_X86_LOADS
  if constexpr (!kGathers) {
    const hn::RebindToSigned<DF> di;
    HWY_ALIGN int32_t o[hn::MaxLanes(di)];
    hn::Store(offset, di, o);
    LoadQuadsX86(quads, o, u00, u01, u10, u11);
    return;
  }
#endif
  const hn::RebindToSigned<DF> di;
  const hn::Half<decltype(di)> dh;
  const hn::Repartition<int64_t, DF> d64;
  const auto bytes = hn::ShiftLeft<2>(offset);
  const auto off_lo = hn::PromoteTo(d64, hn::LowerHalf(dh, bytes));
  const auto off_hi = hn::PromoteTo(d64, hn::UpperHalf(dh, bytes));
  const int64_t* left = reinterpret_cast<const int64_t*>(quads);
  const int64_t* right = reinterpret_cast<const int64_t*>(quads + 2);
  const VF a_lo = hn::BitCast(df, hn::GatherOffset(d64, left, off_lo));
  const VF a_hi = hn::BitCast(df, hn::GatherOffset(d64, left, off_hi));
  const VF b_lo = hn::BitCast(df, hn::GatherOffset(d64, right, off_lo));
  const VF b_hi = hn::BitCast(df, hn::GatherOffset(d64, right, off_hi));
  u00 = hn::ConcatEven(df, a_hi, a_lo);
  u01 = hn::ConcatOdd(df, a_hi, a_lo);
  u10 = hn::ConcatEven(df, b_hi, b_lo);
  u11 = hn::ConcatOdd(df, b_hi, b_lo);
#endif
}

// (R2) for one centre whose disk meets the window. `a.field` has a one-cell
// border replicating the edge cells, so the clamped lattice needs no index
// clamps: points are clamped to the window instead and masked to 0 outside.
// kClip: some contour points may be outside the window (clamp and mask);
// otherwise all are inside it with a cell to spare.
template <bool kGathers, bool kClip>
HWY_INLINE std::array<double, 2> ContourOne(const detail::DiskKernelArgs& a, double cx, double cy) {
  const hn::ScalableTag<float> df;
  using VF = hn::Vec<decltype(df)>;
  const hn::RebindToSigned<decltype(df)> di;
  const std::ptrdiff_t lanes = static_cast<std::ptrdiff_t>(hn::Lanes(df));
  // Lattice coordinates (cell centres at integers), split into the centre's
  // lattice cell (int) and a float offset, so float precision depends on
  // r/res only, not on the grid size.
  const double gx = (cx - a.origin_x) / a.resolution - 0.5;
  const double gy = (cy - a.origin_y) / a.resolution - 0.5;
  const double gx_floor = std::floor(gx), gy_floor = std::floor(gy);
  const int ic = static_cast<int>(gx_floor), jc = static_cast<int>(gy_floor);
  const auto v_fx = hn::Set(df, static_cast<float>(gx - gx_floor));
  const auto v_fy = hn::Set(df, static_cast<float>(gy - gy_floor));
  // The window is lattice [−0.5, n − 0.5] in each axis.
  const auto x_min = hn::Set(df, static_cast<float>(-0.5 - ic));
  const auto x_max = hn::Set(df, static_cast<float>(a.nx - 0.5 - ic));
  const auto y_min = hn::Set(df, static_cast<float>(-0.5 - jc));
  const auto y_max = hn::Set(df, static_cast<float>(a.ny - 0.5 - jc));
  // round(p − ½) by the 1.5·2²³ trick: ⌊p⌋, or p − 1 at integers (then the
  // weight is 1 and the bilinear value the same). |p| < 2²² here.
  const auto half = hn::Set(df, 0.5f);
  const auto magic = hn::Set(df, 12582912.0f);
  const auto magic_bits = hn::Set(di, 0x4B400000);
  // Flat index of stored cell (lattice n + 1, m + 1) = m_local·W + n_local + base.
  const auto v_base = hn::Set(di, static_cast<int32_t>((jc + 1) * a.field_stride + ic + 1));
  const auto v_stride = hn::Set(di, static_cast<int32_t>(a.field_stride));
  const float* HWY_RESTRICT quads = a.quads;

  auto acc_x = hn::Zero(df), acc_y = hn::Zero(df);
#if SPOT_REGION_X86_LOADS
  if constexpr (!kGathers && !kClip) {
    // Two passes per chunk of points: (1) offsets and weights to the stack,
    // (2) the quads by plain loads of the stored offsets (the compiler makes
    // lane extracts of offsets still in a register), bilinear, accumulate.
    // The same operations per point and per lane as the loop below.
    constexpr std::ptrdiff_t kChunk = 512;  // points, a multiple of any lane count
    HWY_ALIGN int32_t o_buf[kChunk];
    HWY_ALIGN float wx_buf[kChunk], wy_buf[kChunk];
    for (std::ptrdiff_t k0 = 0; k0 < a.contour_padded; k0 += kChunk) {
      const std::ptrdiff_t count = std::min(kChunk, a.contour_padded - k0);
      for (std::ptrdiff_t k = 0; k < count; k += lanes) {
        const auto px = hn::Add(v_fx, hn::LoadU(df, a.offset_x + k0 + k));
        const auto py = hn::Add(v_fy, hn::LoadU(df, a.offset_y + k0 + k));
        const auto rx = hn::Add(hn::Sub(px, half), magic);
        const auto ry = hn::Add(hn::Sub(py, half), magic);
        hn::Store(hn::Sub(px, hn::Sub(rx, magic)), df, wx_buf + k);
        hn::Store(hn::Sub(py, hn::Sub(ry, magic)), df, wy_buf + k);
        const auto nx_l = hn::Sub(hn::BitCast(di, rx), magic_bits);
        const auto ny_l = hn::Sub(hn::BitCast(di, ry), magic_bits);
        const auto idx = hn::Add(hn::Add(hn::Mul(ny_l, v_stride), nx_l), v_base);
        hn::Store(hn::ShiftLeft<1>(idx), di, o_buf + k);
      }
      for (std::ptrdiff_t k = 0; k < count; k += lanes) {
        VF u00, u10, u01, u11;
        LoadQuadsX86(quads, o_buf + k, u00, u01, u10, u11);
        const auto wx = hn::Load(df, wx_buf + k), wy = hn::Load(df, wy_buf + k);
        const auto lo = hn::MulAdd(wx, hn::Sub(u10, u00), u00);
        const auto hi = hn::MulAdd(wx, hn::Sub(u11, u01), u01);
        const auto u = hn::MulAdd(wy, hn::Sub(hi, lo), lo);
        acc_x = hn::MulAdd(u, hn::LoadU(df, a.weight_x + k0 + k), acc_x);
        acc_y = hn::MulAdd(u, hn::LoadU(df, a.weight_y + k0 + k), acc_y);
      }
    }
    return {static_cast<double>(hn::GetLane(hn::SumOfLanes(df, acc_x))) * a.contour_scale,
            static_cast<double>(hn::GetLane(hn::SumOfLanes(df, acc_y))) * a.contour_scale};
  }
#endif
  for (std::ptrdiff_t k = 0; k < a.contour_padded; k += lanes) {
    const auto px = hn::Add(v_fx, hn::LoadU(df, a.offset_x + k));
    const auto py = hn::Add(v_fy, hn::LoadU(df, a.offset_y + k));
    const auto cx_l = kClip ? hn::Min(hn::Max(px, x_min), x_max) : px;
    const auto cy_l = kClip ? hn::Min(hn::Max(py, y_min), y_max) : py;
    const auto rx = hn::Add(hn::Sub(cx_l, half), magic);
    const auto ry = hn::Add(hn::Sub(cy_l, half), magic);
    const auto wx = hn::Sub(cx_l, hn::Sub(rx, magic));
    const auto wy = hn::Sub(cy_l, hn::Sub(ry, magic));
    const auto nx_l = hn::Sub(hn::BitCast(di, rx), magic_bits);
    const auto ny_l = hn::Sub(hn::BitCast(di, ry), magic_bits);
    const auto idx = hn::Add(hn::Add(hn::Mul(ny_l, v_stride), nx_l), v_base);
    VF u00, u10, u01, u11;
    GatherCorners<kGathers>(df, quads, idx, u00, u10, u01, u11);
    const auto lo = hn::MulAdd(wx, hn::Sub(u10, u00), u00);
    const auto hi = hn::MulAdd(wx, hn::Sub(u11, u01), u01);
    auto u = hn::MulAdd(wy, hn::Sub(hi, lo), lo);
    if (kClip) u = hn::IfThenElseZero(hn::And(hn::Eq(px, cx_l), hn::Eq(py, cy_l)), u);
    acc_x = hn::MulAdd(u, hn::LoadU(df, a.weight_x + k), acc_x);
    acc_y = hn::MulAdd(u, hn::LoadU(df, a.weight_y + k), acc_y);
  }
  return {static_cast<double>(hn::GetLane(hn::SumOfLanes(df, acc_x))) * a.contour_scale,
          static_cast<double>(hn::GetLane(hn::SumOfLanes(df, acc_y))) * a.contour_scale};
}

template <bool kGathers>
void DiskEvaluateCentres(const detail::DiskKernelArgs& a, const std::array<double, 2>* centres,
                         std::int64_t n, double* values, std::array<double, 2>* gradients) {
  const auto one = [&](std::int64_t k) {
    const double cx = centres[k][0], cy = centres[k][1];
    const GridGeometry g{a.origin_x, a.origin_y, a.resolution, a.nx, a.ny};
    const bool miss = detail::disk_misses_window(g, cx, cy, a.radius);
    if (values != nullptr) values[k] = miss ? 0.0 : DiskValueOne<kGathers>(a, cx, cy);
    if (gradients != nullptr) {
      const double r = a.radius, res = a.resolution;
      const bool clip = cx - r < a.origin_x + res || cx + r > a.origin_x + (a.nx - 1) * res ||
                        cy - r < a.origin_y + res || cy + r > a.origin_y + (a.ny - 1) * res;
      gradients[k] = miss   ? std::array<double, 2>{0.0, 0.0}
                     : clip ? ContourOne<kGathers, true>(a, cx, cy)
                            : ContourOne<kGathers, false>(a, cx, cy);
    }
  };
  // Centres are independent: the same values serial or in a team. A region
  // that would run on one thread is not entered (libgomp allocates its team
  // for every such region: the planner's steady-state allocations).
  if (n >= kParallelMinCentres && spot::detail::team_worthwhile()) {
#pragma omp parallel for schedule(static)
    for (std::int64_t k = 0; k < n; ++k) one(k);
  } else {
    for (std::int64_t k = 0; k < n; ++k) one(k);
  }
}

void DiskEvaluateImpl(const detail::DiskKernelArgs& a, const std::array<double, 2>* centres,
                      std::int64_t n, double* values, std::array<double, 2>* gradients) {
  if (a.gathers) {
    DiskEvaluateCentres<true>(a, centres, n, values, gradients);
  } else {
    DiskEvaluateCentres<false>(a, centres, n, values, gradients);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace spot
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace spot {
HWY_EXPORT(DiskEvaluateImpl);

namespace detail {

void disk_evaluate_fast(const DiskKernelArgs& a, const std::array<double, 2>* centres,
                        std::int64_t n, double* values, std::array<double, 2>* gradients) {
  HWY_DYNAMIC_DISPATCH(DiskEvaluateImpl)(a, centres, n, values, gradients);
}

}  // namespace detail
}  // namespace spot
#endif  // HWY_ONCE

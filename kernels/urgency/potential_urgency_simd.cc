// The Highway body of the fast U_p kernel (public entry potential_urgency.cc;
// include/spot/urgency.hpp, docs/model.md U1–U3):
// fixed nodes shared by all cells, the trajectory sampled once per node, the
// Gaussian factor separated, exp(−(dx² + dy²)/2σt) = exp(−dx²/2σt)·exp(−dy²/2σt),
// into a per-node table along x and a per-row factor (so no exp per cell and
// node), 1/‖τ − p‖ by the hardware reciprocal square root plus a Newton step,
// SIMD across the cells of a row, OpenMP over rows. Per node only the rows and
// row spans inside its k·σ disk (U2) are visited, and lane chunks whose M_p
// is all <= skip_threshold are skipped.
//
// Schedule: one parallel region; (1) scan M_p rows (active chunks, bad
// values) and build the per-node x tables, (2) rows in tiles of 4: per row
// the node data for all nodes at once (SIMD over nodes), then node by node
// the row span, accumulating into a per-thread row buffer in node order (so
// the result does not depend on the thread count), then out = M_p·acc.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/urgency/potential_urgency_simd.cc"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"
#include "hwy/contrib/math/math-inl.h"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>

#include "kernels/common/parallel.hpp"
#include "kernels/urgency/potential_urgency_internal.hpp"

HWY_BEFORE_NAMESPACE();
namespace spot {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using Impl = PotentialUrgency::Impl;

// ≈ 2/sqrt(x) to float precision: the hardware estimate r refined by Newton
// steps y ← y·(3 − x·y²)/2 (the last one's factor 1/2 is folded into the node
// coefficient); the emulated targets take the exact quotient. A step maps a
// relative error e of the estimate to −(3/2)e² − (1/2)e³, always low. x86's
// estimates (rsqrtps: |e| <= 1.5·2⁻¹², AVX-512's rsqrt14: 2⁻¹⁴) need one step
// (|e| <= 2.1e-7, float rounding). Arm's frsqrte (NEON and SVE) is good to
// 8 bits: |e| <= 3.3e-3 (2^-8.25, every float of [1, 4) under qemu), so one
// step leaves up to 1.6e-5 low, a bias beyond the kernel's 1e-5 tolerance
// against the reference (tests/urgency/potential_urgency_test.cpp,
// MatchesReferenceOnEveryTarget: it measured 1.14e-5 of the peak on NEON);
// there a second step takes it to float rounding (1.3e-7 in float). NaN for
// x = 0 (masked by the caller).
#if HWY_ARCH_ARM || HWY_ARCH_PPC || HWY_ARCH_RVV
constexpr int kRsqrtNewtonSteps = 2;  // estimates of ~8 bits (or unknown)
#else
constexpr int kRsqrtNewtonSteps = 1;  // x86: 12 or 14 bits
#endif
template <class D, class V>
HWY_INLINE V TwiceReciprocalSqrt(D d, V x) {
#if HWY_TARGET == HWY_EMU128 || HWY_TARGET == HWY_SCALAR
  return hn::Div(hn::Set(d, 2.0f), hn::Sqrt(x));
#else
  const V three = hn::Set(d, 3.0f);
  V r = hn::ApproximateReciprocalSqrt(x);
  if constexpr (kRsqrtNewtonSteps == 2) {  // a full step: y·(3 − x·y²)/2
    r = hn::Mul(hn::Mul(hn::Set(d, 0.5f), r), hn::NegMulAdd(x, hn::Mul(r, r), three));
  }
  return hn::Mul(r, hn::NegMulAdd(x, hn::Mul(r, r), three));
#endif
}

// out[i] = exp(expo·(coord[i] − centre)²) for i in [lo, hi), lo and hi
// multiples of the lane count.
template <class D>
HWY_INLINE void GaussTable(D d, const float* coord, int lo, int hi, float centre, float expo,
                           float* out) {
  const auto vc = hn::Set(d, centre), ve = hn::Set(d, expo);
  for (int i = lo; i < hi; i += static_cast<int>(hn::Lanes(d))) {
    const auto dx = hn::Sub(hn::LoadU(d, coord + i), vc);
    hn::StoreU(hn::Exp(d, hn::Mul(ve, hn::Mul(dx, dx))), d, out + i);
  }
}

// Loads lanes [i, min(i + L, n)) of `src`, zero beyond n.
template <class D>
HWY_INLINE hn::Vec<D> LoadTail(D d, const float* src, int i, int n) {
  const int L = static_cast<int>(hn::Lanes(d));
  if (i + L <= n) return hn::LoadU(d, src + i);
  HWY_ALIGN float buf[hn::MaxLanes(d)] = {};
  for (int k = 0; i + k < n; ++k) buf[k] = src[i + k];
  return hn::LoadU(d, buf);
}

// Pre-pass of one row: active chunk flags and range, whether all chunks of
// the range are active, first bad value.
template <class D>
void ScanRow(D d, const float* mp, int nx, int chunks, float threshold, std::uint8_t* active,
             int& c_lo, int& c_hi, int& full, int& bad_i) {
  const int L = static_cast<int>(hn::Lanes(d));
  const auto zero = hn::Zero(d), thr = hn::Set(d, threshold);
  const auto inf = hn::Set(d, std::numeric_limits<float>::infinity());
  c_lo = chunks;
  c_hi = 0;
  bad_i = -1;
  int count = 0;
  for (int c = 0; c < chunks; ++c) {
    const int i = c * L;
    const auto v = LoadTail(d, mp, i, nx);
    // NaN fails v >= 0 as a negative value does.
    const auto bad = hn::Or(hn::Not(hn::Ge(v, zero)), hn::Eq(v, inf));
    if (!hn::AllFalse(d, bad) && bad_i < 0) {
      for (int k = i; k < std::min(i + L, nx); ++k) {
        if (!(mp[k] >= 0.0f) || std::isinf(mp[k])) {
          bad_i = k;
          break;
        }
      }
    }
    const bool on = !hn::AllFalse(d, hn::Gt(v, thr));
    active[c] = on ? 1 : 0;
    if (on) {
      c_lo = std::min(c_lo, c);
      c_hi = c + 1;
      ++count;
    }
  }
  full = count == c_hi - c_lo ? 1 : 0;
}

using RowNodes = UrgencyRowNodes;

template <class D>
void PrepareRow(D d, const Impl& w, int j, int nx, RowNodes& rn) {
  const hn::RebindToSigned<D> di;
  const int L = static_cast<int>(hn::Lanes(d));
  const auto yj = hn::Set(d, w.ys[j]);
  const auto zero = hn::Zero(d), nxf = hn::Set(d, static_cast<float>(nx));
  const auto inv_res = hn::Set(d, static_cast<float>(1.0 / w.resolution));
  const int nodes = static_cast<int>(w.nodes.size());
  for (int n = 0; n < nodes; n += L) {
    const auto dy = hn::Sub(yj, hn::LoadU(d, w.ty.data() + n));
    const auto dy2 = hn::Mul(dy, dy);
    const auto r2 = hn::LoadU(d, w.r2.data() + n);
    const auto g = hn::Mul(hn::LoadU(d, w.coef.data() + n),
                           hn::Exp(d, hn::Mul(hn::LoadU(d, w.expo.data() + n), dy2)));
    hn::StoreU(dy2, d, rn.dy2 + n);
    hn::StoreU(hn::Mul(g, hn::LoadU(d, w.vx.data() + n)), d, rn.gvx + n);
    hn::StoreU(hn::Mul(g, hn::Mul(dy, hn::LoadU(d, w.vy.data() + n))), d, rn.gay + n);
    hn::StoreU(hn::Mul(g, hn::LoadU(d, w.inv_t.data() + n)), d, rn.ginv_t + n);
    // Span with one cell of margin on each side; the lane mask decides.
    const auto inside = hn::Le(dy2, r2);
    const auto hw = hn::Mul(hn::Sqrt(hn::Max(hn::Sub(r2, dy2), zero)), inv_res);
    const auto centre = hn::LoadU(d, w.centre_i.data() + n);
    const auto lo = hn::Min(hn::Max(hn::Sub(hn::Sub(centre, hw), hn::Set(d, 1.0f)), zero), nxf);
    const auto hi = hn::Min(hn::Max(hn::Add(hn::Add(centre, hw), hn::Set(d, 2.0f)), zero), nxf);
    hn::StoreU(hn::ConvertTo(di, hn::IfThenElseZero(inside, lo)), di, rn.lo + n);
    hn::StoreU(hn::ConvertTo(di, hn::IfThenElseZero(inside, hi)), di, rn.hi + n);
  }
}

// Per-(row, node) terms of the inner loop, broadcast by AccumulateSpan
// (scalars: SVE vectors are sizeless and cannot be struct members).
struct SpanTerms {
  float tx, r2, dy2, gvx, gay, ginv_t;
};

// acc[i] += g·gx_n[i]·|J_vel|·t over the lane chunks [ca, cb) (skipping
// inactive ones if kCheck), U2 applied per lane. Returns the lanes evaluated.
template <bool kCheck, class D>
HWY_INLINE std::int64_t AccumulateSpan(D d, const SpanTerms& s, const float* HWY_RESTRICT xs,
                                       const float* HWY_RESTRICT gx, const std::uint8_t* active,
                                       int ca, int cb, float* HWY_RESTRICT acc) {
  const std::ptrdiff_t L = static_cast<std::ptrdiff_t>(hn::Lanes(d));
  // ‖τ − p‖² below which the first J_vel term is 0 (and 1/d is not formed).
  const auto tiny = hn::Set(d, 1e-12f);
  const auto tx = hn::Set(d, s.tx), r2 = hn::Set(d, s.r2), dy2 = hn::Set(d, s.dy2);
  const auto gvx = hn::Set(d, s.gvx), gay = hn::Set(d, s.gay), ginv_t = hn::Set(d, s.ginv_t);
  std::int64_t lanes = 0;
  for (std::ptrdiff_t c = ca; c < cb; ++c) {
    if (kCheck && !active[c]) continue;
    const std::ptrdiff_t i = c * L;
    const auto dx = hn::Sub(hn::LoadU(d, xs + i), tx);  // (p − τ)_x
    const auto d2 = hn::MulAdd(dx, dx, dy2);
    // g·|J_vel|·t = g·|(p − τ)·τ̇ + d²/t| / d
    const auto q = hn::MulAdd(d2, ginv_t, hn::MulAdd(dx, gvx, gay));
    const auto e = hn::Abs(hn::Mul(q, TwiceReciprocalSqrt(d, d2)));
    const auto keep = hn::And(hn::Ge(d2, tiny), hn::Le(d2, r2));
    const auto sum =
        hn::MulAdd(hn::IfThenElseZero(keep, e), hn::LoadU(d, gx + i), hn::LoadU(d, acc + i));
    hn::StoreU(sum, d, acc + i);
    lanes += L;
  }
  return lanes;
}

// One row: acc[i] = Σ_n w_n·N_n(p_i)·|J_vel|(p_i, t_n) over the nodes whose
// disk reaches the row, then out = M_p·acc (U1–U3).
template <class D>
void ComputeRow(D d, const Impl& w, int j, int nx, int chunks, const float* mp, float* out,
                float* acc, RowNodes& rn, std::int64_t& evals, std::int64_t& cells) {
  const int L = static_cast<int>(hn::Lanes(d));
  const std::uint8_t* active = w.chunk_active.data() + static_cast<std::size_t>(j) * chunks;
  const int c_lo = w.row_c_lo[j], c_hi = w.row_c_hi[j];
  const bool full = w.row_full[j] != 0;
  int touch_lo = chunks, touch_hi = 0;
  std::int64_t row_evals = 0;
  if (c_lo < c_hi) {
    PrepareRow(d, w, j, nx, rn);
    std::fill(acc + static_cast<std::ptrdiff_t>(c_lo) * L,
              acc + static_cast<std::ptrdiff_t>(c_hi) * L, 0.0f);
    const int nodes = static_cast<int>(w.nodes.size());
    const float* xs = w.xs.data();
    for (int n = 0; n < nodes; ++n) {
      const int ia = std::max(rn.lo[n], w.i_lo[n]), ib = std::min(rn.hi[n], w.i_hi[n]);
      if (ia >= ib) continue;
      const int ca = std::max(ia / L, c_lo), cb = std::min((ib + L - 1) / L, c_hi);
      if (ca >= cb) continue;
      touch_lo = std::min(touch_lo, ca);
      touch_hi = std::max(touch_hi, cb);
      const SpanTerms terms{w.tx[n], w.r2[n], rn.dy2[n], rn.gvx[n], rn.gay[n], rn.ginv_t[n]};
      const float* gx = w.gx.data() + static_cast<std::ptrdiff_t>(n) * w.sx;
      row_evals += full ? AccumulateSpan<false>(d, terms, xs, gx, active, ca, cb, acc)
                        : AccumulateSpan<true>(d, terms, xs, gx, active, ca, cb, acc);
    }
  }
  std::int64_t row_cells = 0;
  const auto thr = hn::Set(d, w.threshold);
  for (int c = 0; c < chunks; ++c) {
    const int i = c * L;
    auto u = hn::Zero(d);
    if (c >= touch_lo && c < touch_hi && active[c]) {
      const auto m = LoadTail(d, mp, i, nx);
      const auto on = hn::Gt(m, thr);
      u = hn::IfThenElseZero(on, hn::Mul(m, hn::LoadU(d, acc + i)));
      row_cells += static_cast<std::int64_t>(hn::CountTrue(d, on));
    }
    if (i + L <= nx) {
      hn::StoreU(u, d, out + i);
    } else {
      HWY_ALIGN float buf[hn::MaxLanes(d)];
      hn::Store(u, d, buf);
      for (int k = 0; i + k < nx; ++k) out[i + k] = buf[k];
    }
  }
  evals = row_evals;
  cells = row_cells;
}

// Returns the first row with a bad M_p value, or -1 (then `out` is untouched).
int PotentialUrgencyKernel(const float* mp_data, std::ptrdiff_t mp_stride, float* out_data,
                           std::ptrdiff_t out_stride, int nx, int ny, Impl* workspace) {
  const hn::ScalableTag<float> d;
  Impl& w = *workspace;
  const int L = static_cast<int>(hn::Lanes(d));
  const int chunks = (nx + L - 1) / L;
  const int nodes = static_cast<int>(w.nodes.size());
  w.chunk_active.resize(static_cast<std::size_t>(ny) * chunks);
  std::atomic<bool> any_bad{false};
  // The team is bounded by the per-thread buffers (acc, row_nodes) prepare()
  // sized, not left to the runtime: LLVM's libomp can give a plain parallel
  // region more threads than omp_get_max_threads() said (it carries over the
  // num_threads clause of an earlier region of this thread that did not fork;
  // tests/urgency/potential_urgency_team_test.cpp).
  // No region at one thread (libgomp allocates a team for each one entered):
  // the body runs as is, its static worksharing loops orphaned (serial). An
  // orphaned dynamic loop would still allocate (libgomp's work share, one per
  // loop): out of a team the row loop is a plain loop, in the same order.
  const auto team = [&](bool in_team) {
#pragma omp for schedule(static) nowait
    for (int j = 0; j < ny; ++j) {
      ScanRow(d, mp_data + static_cast<std::ptrdiff_t>(j) * mp_stride, nx, chunks, w.threshold,
              w.chunk_active.data() + static_cast<std::size_t>(j) * chunks, w.row_c_lo[j],
              w.row_c_hi[j], w.row_full[j], w.row_bad[j]);
      if (w.row_bad[j] >= 0) any_bad.store(true, std::memory_order_relaxed);
    }
#pragma omp for schedule(static)
    for (int n = 0; n < nodes; ++n) {
      const int xa = w.i_lo[n] / L * L, xb = (w.i_hi[n] + L - 1) / L * L;
      GaussTable(d, w.xs.data(), xa, xb, w.tx[n], w.expo[n],
                 w.gx.data() + static_cast<std::ptrdiff_t>(n) * w.sx);
    }
    // (implicit barrier: the tables and flags are complete)
    if (!any_bad.load(std::memory_order_relaxed)) {
      const int tid = omp_get_thread_num();
      float* acc = w.acc.data() + static_cast<std::ptrdiff_t>(tid) * w.sx;
      RowNodes& rn = w.row_nodes[static_cast<std::size_t>(tid)];
      const auto row = [&](int j) {
        ComputeRow(d, w, j, nx, chunks, mp_data + static_cast<std::ptrdiff_t>(j) * mp_stride,
                   out_data + static_cast<std::ptrdiff_t>(j) * out_stride, acc, rn, w.row_evals[j],
                   w.row_cells[j]);
      };
      if (in_team) {
#pragma omp for schedule(dynamic, 4)
        for (int j = 0; j < ny; ++j) row(j);
      } else {
        for (int j = 0; j < ny; ++j) row(j);
      }
    }
  };
  if (spot::detail::team_region_needed(w.threads)) {
#pragma omp parallel num_threads(w.threads)
    team(true);
  } else {
    team(false);
  }
  if (!any_bad.load()) return -1;
  for (int j = 0; j < ny; ++j) {
    if (w.row_bad[j] >= 0) return j;
  }
  return -1;
}

}  // namespace HWY_NAMESPACE
}  // namespace spot
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <numbers>

#include "kernels/common/dispatch_internal.hpp"
#include "spot/error.hpp"

namespace spot {
HWY_EXPORT(PotentialUrgencyKernel);

namespace {

// Node constants, disk ranges and buffer sizes (U2, U3), in the grid's local
// frame (origin at the grid centre) so that float32 keeps its precision.
void prepare(PotentialUrgency::Impl& w, const GridGeometry& g, const UrgencyParams& params) {
  const std::size_t nodes = w.nodes.size();
  const std::size_t padded = (nodes + 15) / 16 * 16;
  const double res = g.resolution;
  const double half_w = 0.5 * g.nx * res, half_h = 0.5 * g.ny * res;
  const double cx = g.origin_x + half_w, cy = g.origin_y + half_h;
  w.resolution = res;
  w.threshold = static_cast<float>(params.skip_threshold);
  w.sx = padded_stride(g.nx);
  w.xs.resize(static_cast<std::size_t>(w.sx));
  w.ys.resize(static_cast<std::size_t>(g.ny));
  for (std::ptrdiff_t i = 0; i < w.sx; ++i) w.xs[i] = static_cast<float>((i + 0.5) * res - half_w);
  for (int j = 0; j < g.ny; ++j) w.ys[j] = static_cast<float>((j + 0.5) * res - half_h);
  // The node count changes with the trajectory's speed from replan to
  // replan: reserve for the largest count once, so that a planner calling
  // this every cycle does not allocate whenever the count grows.
  constexpr std::size_t kMaxPadded = (kMaxUrgencyNodes + 15) / 16 * 16;
  for (auto* v : {&w.tx, &w.ty, &w.vx, &w.vy, &w.inv_t, &w.r2, &w.expo, &w.coef, &w.centre_i}) {
    v->reserve(kMaxPadded);
    v->assign(padded, 0.0f);
  }
  for (auto* v : {&w.i_lo, &w.i_hi}) {
    v->reserve(kMaxPadded);
    v->assign(padded, 0);
  }
  if (w.gx.capacity() < kMaxUrgencyNodes * static_cast<std::size_t>(w.sx)) {
    w.gx.reserve(kMaxUrgencyNodes * static_cast<std::size_t>(w.sx));  // pages touched lazily
  }
  w.gx.resize(nodes * static_cast<std::size_t>(w.sx));
  const double k2 = params.cutoff_sigmas * params.cutoff_sigmas;
  // Cell index range [lo, hi) whose centres lie within r of c (one cell of margin).
  const auto range = [res](double c, double r, double origin, int n, int& lo, int& hi) {
    const double a = (c - r - origin) / res - 0.5, b = (c + r - origin) / res - 0.5;
    lo = static_cast<int>(std::clamp(std::ceil(a) - 1, 0.0, 1.0 * n));
    hi = static_cast<int>(std::clamp(std::floor(b) + 2, 0.0, 1.0 * n));
    if (lo >= hi) lo = hi = 0;
  };
  for (std::size_t n = 0; n < padded; ++n) {
    if (n >= nodes) {
      w.r2[n] = -1.0f;  // padding: no disk
      continue;
    }
    const double t = w.nodes.t[n], s = params.sigma_v * t;
    w.tx[n] = static_cast<float>(w.samples.x[n] - cx);
    w.ty[n] = static_cast<float>(w.samples.y[n] - cy);
    w.vx[n] = static_cast<float>(w.samples.vx[n]);
    w.vy[n] = static_cast<float>(w.samples.vy[n]);
    w.inv_t[n] = static_cast<float>(1.0 / t);
    w.r2[n] = static_cast<float>(k2 * s);
    w.expo[n] = static_cast<float>(-0.5 / s);
    w.coef[n] = static_cast<float>(w.nodes.weight[n] / (4 * std::numbers::pi * s * t));
    // Clamped so that a trajectory far outside the grid stays finite in float.
    w.centre_i[n] =
        static_cast<float>(std::clamp((w.samples.x[n] - g.origin_x) / res - 0.5, -1e7, 1e7));
    const double radius = std::sqrt(k2 * s);
    range(w.samples.x[n], radius, g.origin_x, g.nx, w.i_lo[n], w.i_hi[n]);
  }
  const int threads = std::max(1, omp_get_max_threads());
  w.threads = threads;
  w.acc.resize(static_cast<std::size_t>(threads) * w.sx);
  w.row_nodes.resize(static_cast<std::size_t>(threads));
  for (auto* v : {&w.row_c_lo, &w.row_c_hi, &w.row_full, &w.row_bad}) {
    v->resize(static_cast<std::size_t>(g.ny));
  }
  for (auto* v : {&w.row_evals, &w.row_cells}) v->resize(static_cast<std::size_t>(g.ny));
}

}  // namespace

namespace urgency_detail {

int potential_urgency_fast(ConstGridView potential_belief, const UrgencyParams& params,
                           GridView out, PotentialUrgency::Impl& w) {
  const GridGeometry& g = potential_belief.geometry();
  prepare(w, g, params);
  detail::apply_target_from_env();
  return HWY_DYNAMIC_DISPATCH(PotentialUrgencyKernel)(
      potential_belief.data(), potential_belief.stride(), out.data(), out.stride(), g.nx, g.ny, &w);
}

}  // namespace urgency_detail

}  // namespace spot
#endif  // HWY_ONCE

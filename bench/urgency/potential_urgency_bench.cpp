// Benchmarks of the U_p map (docs/model.md U1–U3): the fixed-node double
// reference, the fast kernel and SUNDIALS per-cell adaptive quadrature.
//   BM_UrgencyPotential/{ref,simd}/{200,400,1000}, .../simd/N/threads:2,
//   BM_UrgencyPotential/sundials/{64,200}[/threads:2] (~40 µs per cell: 400²
//   and 1000² would take 6 s and 40 s per iteration, so they are left out),
//   BM_ExpThroughput/simd (probe; see also bench/machine/).
// Standard problem: window at 0.1 m, uniform M_p = 0.2, a 3 s straight
// trajectory at 2 m/s starting at the grid centre, default UrgencyParams.
// Counters: cells/s; cells*nodes/s = cells·nodes per second (the work of a
// plain loop over all cells and nodes); evals/s = integrand evaluations
// actually made; flop/s = 15 × evals/s (the header's cost estimate);
// exp_bound_fraction = (cells*nodes/s) / (vectorized exp/s of
// the probe, same binary, same thread count) — above 1 means faster than one
// exp per cell and node; skipped = share of cells·nodes not evaluated.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <chrono>
#include <vector>

#include "bench/common/bench_util.hpp"
#include "spot/trajectory.hpp"
#include "spot/urgency.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "bench/urgency/potential_urgency_bench.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"
#include "hwy/contrib/math/math-inl.h"

// ---------------------------------------------------------------- exp probe
HWY_BEFORE_NAMESPACE();
namespace spot_bench {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// `rounds` passes of y = exp(x) over an L1-resident array of n floats;
// returns a checksum so the work is not optimised away.
float ExpRounds(const float* x, float* y, int n, int rounds) {
  const hn::ScalableTag<float> d;
  const int L = static_cast<int>(hn::Lanes(d));
  auto sum = hn::Zero(d);
  for (int r = 0; r < rounds; ++r) {
    for (int i = 0; i + L <= n; i += L) {
      const auto v = hn::Exp(d, hn::LoadU(d, x + i));
      hn::StoreU(v, d, y + i);
      sum = hn::Add(sum, v);
    }
  }
  return hn::GetLane(hn::SumOfLanes(d, sum));
}

}  // namespace HWY_NAMESPACE
}  // namespace spot_bench
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace spot_bench {
HWY_EXPORT(ExpRounds);
}

namespace {

constexpr int kProbeSize = 2048;  // floats: 8 KiB in, 8 KiB out, in L1
constexpr int kProbeRounds = 100;

// Per-thread probe arrays, allocated outside the timed loops.
struct ProbeArrays {
  std::vector<std::vector<float>> x, y;
  explicit ProbeArrays(int threads) : x(threads), y(threads) {
    for (int t = 0; t < threads; ++t) {
      x[t].resize(kProbeSize);
      y[t].resize(kProbeSize);
      for (int i = 0; i < kProbeSize; ++i) x[t][i] = -12.0f * i / kProbeSize;
    }
  }
  // One probe round on every thread; returns the exps computed.
  std::int64_t run(int threads) {
#pragma omp parallel num_threads(threads)
    {
      const int t = omp_get_thread_num();
      benchmark::DoNotOptimize(HWY_DYNAMIC_DISPATCH(spot_bench::ExpRounds)(
          x[t].data(), y[t].data(), kProbeSize, kProbeRounds));
    }
    return static_cast<std::int64_t>(threads) * kProbeRounds * kProbeSize;
  }
};

// exps per second on `threads` threads, measured for `seconds`.
double exp_rate(int threads, double seconds) {
  ProbeArrays arrays(threads);
  arrays.run(threads);  // warm-up
  std::int64_t total = 0;
  const auto start = std::chrono::steady_clock::now();
  double elapsed = 0;
  while (elapsed < seconds) {
    total += arrays.run(threads);
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return static_cast<double>(total) / elapsed;
}

// Measured once per thread count, lazily (20 ms).
double cached_exp_rate(int threads) {
  static double rate[3] = {0, 0, 0};
  const int k = threads >= 2 ? 2 : 1;
  if (rate[k] == 0) rate[k] = exp_rate(k, 0.02);
  return rate[k];
}

void BM_ExpThroughput(benchmark::State& state, int threads) {
  ProbeArrays arrays(threads);
  std::int64_t total = 0;
  for (auto _ : state) total += arrays.run(threads);
  state.counters["exp/s"] =
      benchmark::Counter(static_cast<double>(total), benchmark::Counter::kIsRate);
}

struct Problem {
  spot::Grid mp;
  spot::UniformBSpline trajectory;
};

Problem standard_problem(int n) {
  spot::GridGeometry g;
  g.nx = n;
  g.ny = n;
  g.resolution = 0.1;
  g.origin_x = -0.05 * n;
  g.origin_y = -0.05 * n;
  Problem p{spot::Grid(g, 0.2f), {}};
  const int points = 20;
  const double ts = 3.0 / (points - 3);
  std::vector<Eigen::Vector3d> q;
  for (int k = 0; k < points; ++k) q.emplace_back(2.0 * (k - 1) * ts, 0.0, 1.5);
  p.trajectory = spot::UniformBSpline(q, ts);
  return p;
}

void set_counters(benchmark::State& state, int n, int threads,
                  const spot::PotentialUrgencyStats& st, int nodes) {
  const double iters = static_cast<double>(state.iterations());
  const double cells = static_cast<double>(n) * n;
  state.counters["cells/s"] = benchmark::Counter(cells * iters, benchmark::Counter::kIsRate);
  state.counters["cells*nodes/s"] =
      benchmark::Counter(cells * nodes * iters, benchmark::Counter::kIsRate);
  state.counters["nodes"] = nodes;
  if (st.cells > 0) {
    state.counters["evals/s"] = benchmark::Counter(
        static_cast<double>(st.cell_node_evaluations) * iters, benchmark::Counter::kIsRate);
    // ~15 flops per evaluation (include/spot/urgency.hpp, "Cost"): an estimate.
    state.counters["flop/s"] = benchmark::Counter(
        15.0 * static_cast<double>(st.cell_node_evaluations) * iters, benchmark::Counter::kIsRate);
    state.counters["skipped"] = st.skipped_fraction();
  }
  // cells·nodes/s over exp/s = time of one exp per cell and node / our time.
  state.counters["exp_bound_fraction"] = benchmark::Counter(
      cells * nodes * iters / cached_exp_rate(threads), benchmark::Counter::kIsRate);
}

void BM_UrgencyRef(benchmark::State& state, int n) {
  omp_set_num_threads(1);
  Problem p = standard_problem(n);
  spot::Grid out(p.mp.geometry());
  spot::UrgencyNodes nodes;
  spot::urgency_nodes(p.trajectory, {}, nodes);
  for (auto _ : state) {
    spot::potential_urgency_reference(p.mp.view(), p.trajectory, {}, out.view());
    benchmark::DoNotOptimize(out.data());
  }
  set_counters(state, n, 1, {}, static_cast<int>(nodes.size()));
}

void BM_UrgencySimd(benchmark::State& state, int n, int threads) {
  omp_set_num_threads(threads);
  Problem p = standard_problem(n);
  spot::Grid out(p.mp.geometry());
  spot::PotentialUrgency ws;
  spot::potential_urgency(p.mp.view(), p.trajectory, {}, out.view(), ws);  // warm-up
  for (auto _ : state) {
    spot::potential_urgency(p.mp.view(), p.trajectory, {}, out.view(), ws);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  set_counters(state, n, threads, ws.stats(), ws.stats().nodes);
}

void BM_UrgencySundials(benchmark::State& state, int n, int threads) {
  omp_set_num_threads(threads);
  Problem p = standard_problem(n);
  spot::Grid out(p.mp.geometry());
  for (auto _ : state) {
    spot::potential_urgency_adaptive(p.mp.view(), p.trajectory, {}, out.view());
    benchmark::DoNotOptimize(out.data());
  }
  const double cells = static_cast<double>(n) * n;
  state.counters["cells/s"] = benchmark::Counter(cells * static_cast<double>(state.iterations()),
                                                 benchmark::Counter::kIsRate);
}

const bool registered = [] {
  using spot::bench::name;
  benchmark::RegisterBenchmark("BM_ExpThroughput/simd", BM_ExpThroughput, 1)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark("BM_ExpThroughput/simd/threads:2", BM_ExpThroughput, 2)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  for (int n : {200, 400, 1000}) {
    benchmark::RegisterBenchmark(name("UrgencyPotential", "ref", n).c_str(), BM_UrgencyRef, n)
        ->Unit(benchmark::kMicrosecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(name("UrgencyPotential", "simd", n).c_str(), BM_UrgencySimd, n, 1)
        ->Unit(benchmark::kMicrosecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(name("UrgencyPotential", "simd", n, 2).c_str(), BM_UrgencySimd, n,
                                 2)
        ->Unit(benchmark::kMicrosecond)
        ->UseRealTime();
  }
  for (int n : {64, 200}) {
    benchmark::RegisterBenchmark(name("UrgencyPotential", "sundials", n).c_str(),
                                 BM_UrgencySundials, n, 1)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(name("UrgencyPotential", "sundials", n, 2).c_str(),
                                 BM_UrgencySundials, n, 2)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  return true;
}();

}  // namespace
#endif  // HWY_ONCE

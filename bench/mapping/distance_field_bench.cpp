// Benchmarks of the Euclidean distance transform (docs/model.md (D1), (D2))
// on an occupancy window with boxes and walls (~6% occupied):
//   BM_DistanceTransform/{ref,simd}/{200,400,1000}[/threads:2]
//   BM_SignedDistanceTransform/{ref,simd}/{200,400,1000}[/threads:2]
//   BM_DistanceQuery/simd/400 (one bilinear distance + gradient)
// No suffix = one thread (the references are serial). Counters: cells/s,
// bytes/s = cells/s × 8 (read the occupancy, write the distance: the
// compulsory traffic; queries/s for the query).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <random>

#include "bench/common/bench_util.hpp"
#include "spot/distance_field.hpp"

namespace {

spot::Grid make_map(int n) {
  spot::GridGeometry g;
  g.nx = n;
  g.ny = n;
  g.resolution = 0.1;
  spot::Grid grid(g, 0.0f);
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> pos(0, n - 1), size(2, 12);
  const int boxes = n * n / 2500;
  for (int b = 0; b < boxes; ++b) {
    const int i0 = pos(rng), j0 = pos(rng), w = size(rng), h = size(rng);
    for (int j = j0; j < std::min(n, j0 + h); ++j)
      for (int i = i0; i < std::min(n, i0 + w); ++i) grid(i, j) = 1.0f;
  }
  for (int k = 0; k < n; ++k) {  // two walls
    grid(k, n / 3) = 1.0f;
    grid(2 * n / 3, k) = 1.0f;
  }
  return grid;
}

void set_rate(benchmark::State& state, int n) {
  const double cells = static_cast<double>(n) * n * static_cast<double>(state.iterations());
  state.counters["cells/s"] = benchmark::Counter(cells, benchmark::Counter::kIsRate);
  state.counters["bytes/s"] = benchmark::Counter(8.0 * cells, benchmark::Counter::kIsRate);
}

void BM_Ref(benchmark::State& state, int n, bool signed_field) {
  const spot::Grid occ = make_map(n);
  spot::Grid out(occ.geometry());
  for (auto _ : state) {
    if (signed_field) {
      spot::signed_distance_transform_reference(occ.view(), out.view());
    } else {
      spot::distance_transform_reference(occ.view(), out.view());
    }
    benchmark::DoNotOptimize(out.data());
  }
  set_rate(state, n);
}

void BM_Simd(benchmark::State& state, int n, int threads, bool signed_field) {
  omp_set_num_threads(threads);
  const spot::Grid occ = make_map(n);
  spot::Grid out(occ.geometry());
  spot::DistanceTransformWorkspace ws(n, n);
  const auto run = [&] {
    if (signed_field) {
      spot::signed_distance_transform(occ.view(), out.view(), ws);
    } else {
      spot::distance_transform(occ.view(), out.view(), ws);
    }
  };
  run();  // warm-up: pages, threads
  for (auto _ : state) {
    run();
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  set_rate(state, n);
}

void BM_Query(benchmark::State& state, int n) {
  const spot::Grid occ = make_map(n);
  spot::DistanceField field(n, n);
  field.compute(occ.view());
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0.0, n * 0.1);
  double x = u(rng), y = u(rng), sum = 0.0;
  for (auto _ : state) {
    double gx, gy;
    sum += field.distance_gradient(x, y, &gx, &gy) + gx + gy;
    x = x + 0.37 > n * 0.1 ? 0.1 : x + 0.37;
    y = y + 0.23 > n * 0.1 ? 0.2 : y + 0.23;
  }
  benchmark::DoNotOptimize(sum);
  state.counters["queries/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

int register_all() {
  for (int n : {200, 400, 1000}) {
    for (const bool signed_field : {false, true}) {
      const char* kernel = signed_field ? "SignedDistanceTransform" : "DistanceTransform";
      benchmark::RegisterBenchmark(spot::bench::name(kernel, "ref", n).c_str(), BM_Ref, n,
                                   signed_field)
          ->Unit(benchmark::kMicrosecond)
          ->UseRealTime();
    }
    for (int threads : {1, 2}) {
      for (const bool signed_field : {false, true}) {
        const char* kernel = signed_field ? "SignedDistanceTransform" : "DistanceTransform";
        benchmark::RegisterBenchmark(
            spot::bench::name(kernel, "simd", n, threads == 1 ? 0 : threads).c_str(), BM_Simd, n,
            threads, signed_field)
            ->Unit(benchmark::kMicrosecond)
            ->UseRealTime();
      }
    }
  }
  benchmark::RegisterBenchmark(spot::bench::name("DistanceQuery", "simd", 400).c_str(), BM_Query,
                               400)
      ->Unit(benchmark::kNanosecond)
      ->UseRealTime();
  return 0;
}
const int registered = register_all();

}  // namespace

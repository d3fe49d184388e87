// Benchmarks of the recognized-obstacle raster M_r (docs/model.md (B4)),
// mirroring tests/belief/recognized_raster_test.cpp:
//   BM_RecognizedRaster/{ref,simd}/{200,400,1000}, .../simd/N/threads:2
// n×n cells at 0.1 m (obstacles placed at fractions of the window),
// two obstacles with P_o = 0.05·I aged 0.5 s and 2 s (σ ≈ 1.1 m and 4.5 m
// with the default σ_a = 10 m²/s²). Counter: cells/s (grid cells written).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <string>
#include <tuple>
#include <vector>

#include "bench/common/bench_util.hpp"
#include "spot/belief.hpp"
#include "spot/grid.hpp"

namespace {

struct Scene {
  spot::Grid grid;
  std::vector<spot::RecognizedObstacle> obstacles;
  spot::BeliefParams params;
};

Scene make_scene(int n) {
  spot::GridGeometry geo;
  geo.resolution = 0.1;
  geo.nx = n;
  geo.ny = n;
  Scene scene{spot::Grid(geo), {}, spot::BeliefParams{}};
  const double side = n * geo.resolution;
  for (const auto& [fx, fy, age] : {std::tuple{0.5, 0.5, 0.5}, std::tuple{0.4, 0.6, 2.0}}) {
    spot::RecognizedObstacle o;
    o.x = fx * side;
    o.y = fy * side;
    o.cov_xx = o.cov_yy = 0.05;
    o.age_s = age;
    scene.obstacles.push_back(o);
  }
  return scene;
}

template <bool kReference>
void BM_RecognizedRaster(benchmark::State& state, int n, int threads) {
  Scene scene = make_scene(n);
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  for (auto _ : state) {
    if constexpr (kReference) {
      spot::rasterize_recognized_reference(scene.grid.view(), scene.obstacles, scene.params);
    } else {
      spot::rasterize_recognized(scene.grid.view(), scene.obstacles, scene.params);
    }
    benchmark::DoNotOptimize(scene.grid.data());
    benchmark::ClobberMemory();
  }
  omp_set_num_threads(saved);
  state.counters["cells/s"] = benchmark::Counter(
      static_cast<double>(scene.grid.geometry().cells()) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
}

[[maybe_unused]] const bool registered = [] {
  for (const int n : {200, 400, 1000}) {
    benchmark::RegisterBenchmark(spot::bench::name("RecognizedRaster", "ref", n).c_str(),
                                 [n](benchmark::State& s) { BM_RecognizedRaster<true>(s, n, 1); })
        ->Unit(benchmark::kMicrosecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(spot::bench::name("RecognizedRaster", "simd", n).c_str(),
                                 [n](benchmark::State& s) { BM_RecognizedRaster<false>(s, n, 1); })
        ->Unit(benchmark::kMicrosecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(spot::bench::name("RecognizedRaster", "simd", n, 2).c_str(),
                                 [n](benchmark::State& s) { BM_RecognizedRaster<false>(s, n, 2); })
        ->Unit(benchmark::kMicrosecond)
        ->UseRealTime();
  }
  return true;
}();

}  // namespace

// Benchmarks of the disk sums and contour gradients (docs/model.md R1, R2),
// the J_v evaluation of the optimizer: 20 control points, r_s = 6 m, a
// 400×400 U field at 0.1 m.
//   BM_DiskContour/ref/20                  disk_value_reference + contour_gradient_reference
//   BM_DiskContour/simd/20/threads:{1,2}   DiskIntegrator::evaluate, values + gradients
//   BM_DiskContour/simd_v1/20/threads:{1,2} the same on the previous schedule (hardware
//                                          gathers, detail::disk_evaluate_gathers; the
//                                          same values): the ratio to simd is the gain
//   BM_DiskValue/simd/20/threads:{1,2}     the same, values only
//   BM_DiskGradient/simd/20/threads:{1,2}  the same, gradients only
//   BM_DiskSetField/simd/{200,400,1000}/threads:{1,2} DiskIntegrator::set_field
//                                          (once per replan; no reference exists)
// Counters: centres/s, cells/s.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <array>
#include <cmath>
#include <random>
#include <span>
#include <vector>

#include "bench/common/bench_util.hpp"
#include "spot/region.hpp"

namespace {

using Centre = std::array<double, 2>;

// A smooth non-negative field like U_p: a few Gaussian bumps on a ramp, with
// a little cell noise, over [−20, 20]² m.
spot::Grid make_field(int n) {
  spot::GridGeometry g;
  g.nx = n;
  g.ny = n;
  g.resolution = 0.1;
  g.origin_x = -0.05 * n;
  g.origin_y = -0.05 * n;
  spot::Grid grid(g);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> noise(0.0, 0.05);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double x = g.cell_centre_x(i), y = g.cell_centre_y(j);
      const double v = 0.2 + 0.01 * x + std::exp(-((x - 3) * (x - 3) + (y - 1) * (y - 1)) / 8.0) +
                       0.5 * std::exp(-((x + 4) * (x + 4) + (y + 5) * (y + 5)) / 18.0);
      grid(i, j) = static_cast<float>(std::max(0.0, v) + noise(rng));
    }
  }
  return grid;
}

// Control points of a 7.6 m curved trajectory from the window's centre.
std::vector<Centre> make_centres(int count) {
  std::vector<Centre> c(count);
  for (int k = 0; k < count; ++k) {
    const double s = 0.4 * k;
    c[k] = {s * std::cos(0.05 * s) + 0.013, 1.5 * std::sin(0.3 * s) + 0.027};
  }
  return c;
}

void BM_DiskContourRef(benchmark::State& state, int count) {
  const spot::Grid field = make_field(400);
  const std::vector<Centre> centres = make_centres(count);
  const spot::DiskParams params;
  for (auto _ : state) {
    double sum = 0.0;
    for (const Centre& c : centres) {
      sum += spot::disk_value_reference(field.cview(), c[0], c[1], params.radius);
      const auto g = spot::contour_gradient_reference(field.cview(), c[0], c[1], params);
      sum += g[0] + g[1];
    }
    benchmark::DoNotOptimize(sum);
  }
  state.counters["centres/s"] = benchmark::Counter(static_cast<double>(count) * state.iterations(),
                                                   benchmark::Counter::kIsRate);
}

// What one evaluate() computes.
enum class Outputs { kBoth, kValues, kGradients };

// gathers: detail::disk_evaluate_gathers instead of evaluate().
void BM_DiskSimd(benchmark::State& state, int count, int threads, Outputs outputs, bool gathers) {
  omp_set_num_threads(threads);
  const spot::Grid field = make_field(400);
  const std::vector<Centre> centres = make_centres(count);
  std::vector<double> values(count);
  std::vector<Centre> gradients(count);
  spot::DiskIntegrator integrator;
  integrator.set_field(field.cview(), spot::DiskParams{});
  const std::span<double> v = outputs == Outputs::kGradients ? std::span<double>{} : values;
  const std::span<Centre> g = outputs == Outputs::kValues ? std::span<Centre>{} : gradients;
  const auto run = [&] {
    if (gathers) {
      spot::detail::disk_evaluate_gathers(integrator, centres, v, g);
    } else {
      integrator.evaluate(centres, v, g);
    }
  };
  run();  // warm-up: threads, caches
  for (auto _ : state) {
    run();
    benchmark::DoNotOptimize(values.data());
    benchmark::DoNotOptimize(gradients.data());
    benchmark::ClobberMemory();
  }
  state.counters["centres/s"] = benchmark::Counter(static_cast<double>(count) * state.iterations(),
                                                   benchmark::Counter::kIsRate);
}

void BM_DiskSetField(benchmark::State& state, int n, int threads) {
  omp_set_num_threads(threads);
  const spot::Grid field = make_field(n);
  spot::DiskIntegrator integrator;
  integrator.set_field(field.cview(), spot::DiskParams{});  // warm-up: buffers
  for (auto _ : state) {
    integrator.set_field(field.cview(), spot::DiskParams{});
    benchmark::ClobberMemory();
  }
  state.counters["cells/s"] = benchmark::Counter(static_cast<double>(n) * n * state.iterations(),
                                                 benchmark::Counter::kIsRate);
}

int register_all() {
  benchmark::RegisterBenchmark(spot::bench::name("DiskContour", "ref", 20).c_str(),
                               BM_DiskContourRef, 20)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  const struct {
    const char* kernel;
    Outputs outputs;
  } kinds[] = {{"DiskContour", Outputs::kBoth},
               {"DiskValue", Outputs::kValues},
               {"DiskGradient", Outputs::kGradients}};
  for (const auto& kind : kinds) {
    for (int threads : {1, 2}) {
      benchmark::RegisterBenchmark(spot::bench::name(kind.kernel, "simd", 20, threads).c_str(),
                                   BM_DiskSimd, 20, threads, kind.outputs, false)
          ->Unit(benchmark::kMicrosecond)
          ->UseRealTime();
    }
  }
  for (int threads : {1, 2}) {
    benchmark::RegisterBenchmark(spot::bench::name("DiskContour", "simd_v1", 20, threads).c_str(),
                                 BM_DiskSimd, 20, threads, Outputs::kBoth, true)
        ->Unit(benchmark::kMicrosecond)
        ->UseRealTime();
  }
  for (int n : {200, 400, 1000}) {
    for (int threads : {1, 2}) {
      benchmark::RegisterBenchmark(spot::bench::name("DiskSetField", "simd", n, threads).c_str(),
                                   BM_DiskSetField, n, threads)
          ->Unit(benchmark::kMicrosecond)
          ->UseRealTime();
    }
  }
  return 0;
}
const int registered = register_all();

}  // namespace

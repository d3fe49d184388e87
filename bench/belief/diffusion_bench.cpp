// Benchmarks of the belief predict (Gaussian diffusion, docs/model.md B2):
// the double-precision reference, the fast kernel and OpenCV's GaussianBlur
// (same σ, float32, same kernel size, same thread count) side by side.
//   BM_Diffuse/{ref,simd,opencv}/{200,400,1000}/threads:{1,2}
// σ = 4.47 cells (σ_v·Δt = 0.2 m² at 0.1 m), R = ceil(4σ) = 18 taps a side.
// Counters: cells/s; flop/s = cells/s × 2·(3R + 1), the flops of the
// symmetric-tap separable formulation (per pass and cell: one multiply, then
// R adds and R FMAs), charged to every impl alike, so it is an equivalent
// rate for ref and opencv; bytes/s = cells/s × 8 (read F, write F: the
// compulsory traffic of one in-place pass over the grid); median_us = the
// median wall time of one call over the iterations (the reported time is
// the mean, which the shared machine's occasional stalls pull up).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "bench/common/bench_util.hpp"
#include "spot/belief.hpp"

#ifdef SPOT_HAVE_OPENCV
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#endif

namespace {

constexpr double kSigmaCells = 4.4721359549995796;  // √0.2 m / 0.1 m
constexpr float kPrior = 0.2f;

spot::Grid make_field(int n) {
  spot::GridGeometry g;
  g.nx = n;
  g.ny = n;
  g.resolution = 0.1;
  spot::Grid grid(g, kPrior);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) grid(i, j) = u(rng) < 0.3f ? 0.0f : kPrior;
  return grid;
}

constexpr int kRadius = 18;  // ceil(4 · kSigmaCells)
constexpr double kFlopsPerCell = 2.0 * (3 * kRadius + 1);
constexpr double kBytesPerCell = 8.0;

// Wall time of each iteration, kept in a buffer sized before the loop.
class CallTimes {
 public:
  explicit CallTimes(const benchmark::State& state) {
    times_.reserve(static_cast<std::size_t>(
        std::min<benchmark::IterationCount>(state.max_iterations, 1 << 22)));
  }
  void start() { t0_ = std::chrono::steady_clock::now(); }
  void stop() {
    if (times_.size() < times_.capacity()) {
      times_.push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count());
    }
  }
  void report(benchmark::State& state) {
    if (times_.empty()) return;
    state.counters["median_us"] = 1e6 * spot::bench::quantile(times_, times_.size(), 0.5);
  }

 private:
  std::vector<double> times_;
  std::chrono::steady_clock::time_point t0_;
};

void set_rate(benchmark::State& state, int n) {
  const double cells = static_cast<double>(n) * n * static_cast<double>(state.iterations());
  state.counters["cells/s"] = benchmark::Counter(cells, benchmark::Counter::kIsRate);
  state.counters["flop/s"] = benchmark::Counter(cells * kFlopsPerCell, benchmark::Counter::kIsRate);
  state.counters["bytes/s"] =
      benchmark::Counter(cells * kBytesPerCell, benchmark::Counter::kIsRate);
}

void BM_DiffuseRef(benchmark::State& state, int n, int threads) {
  omp_set_num_threads(threads);
  const spot::Grid in = make_field(n);
  spot::Grid out(in.geometry());
  for (auto _ : state) {
    spot::diffuse_reference(in.view(), out.view(), kSigmaCells, kPrior);
    benchmark::DoNotOptimize(out.data());
  }
  set_rate(state, n);
}

void BM_DiffuseSimd(benchmark::State& state, int n, int threads) {
  omp_set_num_threads(threads);
  spot::Grid field = make_field(n);
  const spot::Grid original = field;
  spot::GaussianDiffusion diffusion(n, n, kSigmaCells);
  diffusion.apply(field.view(), kSigmaCells, kPrior);  // warm-up: buffers, threads
  CallTimes times(state);
  for (auto _ : state) {
    times.start();
    diffusion.apply(field.view(), kSigmaCells, kPrior);
    benchmark::DoNotOptimize(field.data());
    benchmark::ClobberMemory();
    times.stop();
  }
  set_rate(state, n);
  times.report(state);
}

#ifdef SPOT_HAVE_OPENCV
// OpenCV's border constant is 0: the same problem as ours after subtracting
// P_prior (not charged to OpenCV here).
void BM_DiffuseOpenCV(benchmark::State& state, int n, int threads) {
  cv::setNumThreads(threads);
  const spot::Grid in = make_field(n);
  cv::Mat src(n, n, CV_32F), dst(n, n, CV_32F);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) src.at<float>(j, i) = in(i, j) - kPrior;
  const int ksize = 2 * static_cast<int>(std::ceil(4.0 * kSigmaCells)) + 1;
  CallTimes times(state);
  for (auto _ : state) {
    times.start();
    cv::GaussianBlur(src, dst, cv::Size(ksize, ksize), kSigmaCells, kSigmaCells,
                     cv::BORDER_CONSTANT);
    benchmark::DoNotOptimize(dst.data);
    times.stop();
  }
  set_rate(state, n);
  times.report(state);
  // Leave OpenCV sequential: its TBB worker pool (the default, -1) otherwise
  // keeps spinning on this 2-core machine and steals the cores from the next
  // benchmark's OpenMP threads (BM_Diffuse/simd/*/threads:2 measured ~14 ms
  // instead of ~0.12 ms after an OpenCV run in the same process).
  cv::setNumThreads(0);
}
#endif

int register_all() {
  for (int n : {200, 400, 1000}) {
    for (int threads : {1, 2}) {
      benchmark::RegisterBenchmark(spot::bench::name("Diffuse", "ref", n, threads).c_str(),
                                   BM_DiffuseRef, n, threads)
          ->Unit(benchmark::kMicrosecond)
          ->UseRealTime();
      benchmark::RegisterBenchmark(spot::bench::name("Diffuse", "simd", n, threads).c_str(),
                                   BM_DiffuseSimd, n, threads)
          ->Unit(benchmark::kMicrosecond)
          ->UseRealTime();
#ifdef SPOT_HAVE_OPENCV
      benchmark::RegisterBenchmark(spot::bench::name("Diffuse", "opencv", n, threads).c_str(),
                                   BM_DiffuseOpenCV, n, threads)
          ->Unit(benchmark::kMicrosecond)
          ->UseRealTime();
#endif
    }
  }
  return 0;
}
const int registered = register_all();

}  // namespace

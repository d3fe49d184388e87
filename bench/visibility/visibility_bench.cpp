// Benchmarks of the visibility kernels (docs/model.md V1, V3), mirroring
// tests/visibility/visibility_test.cpp:
//   BM_VisibilityClear/{ref,simd}/{200,400,1000}[/threads:N] — belief
//     clearing on an n×n grid at 0.1 m, camera in the middle, HFOV 87°, range
//     0.2–6 m, 128 azimuth bins, a third of them occluded at 1–6 m. The ref
//     (a per-cell test against the returns) is serial; BM_VisibilityClear/simd/400
//     without a suffix runs 2 threads (SPEC 6.2), reported as counter
//     omp_threads. Counter: cells/s (grid cells per second; only the cells in
//     range are touched, so it grows with n at a fixed cost).
//   BM_DepthToReturns/{ref,simd}/160x90 — a 160×90 depth frame of a wall with
//     obstacles into 128 bins. Counter: pixels/s.
//   BM_DepthMedian/{ref,simd}/160x90 and /640x480 — the depth filter's 5×5
//     median (M0) of that frame with 3 % depth noise (5 % holes). The
//     640×480 frame runs on the team (2 threads). Counter: pixels/s.
//   BM_DepthNoiseTest/{ref,simd}/160x90 — the filter's per-frame noise test
//     of the same frame (what every frame pays in `automatic`).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cmath>
#include <limits>
#include <random>
#include <tuple>
#include <vector>

#include "bench/common/bench_util.hpp"
#include "spot/depth_filter.hpp"
#include "spot/visibility.hpp"

namespace {

constexpr int kBins = 128;
constexpr float kPrior = 0.2f;

std::vector<float> occluded_returns() {
  std::vector<float> r(kBins, std::numeric_limits<float>::infinity());
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(1.0f, 6.0f);
  for (int b = 0; b < kBins; ++b)
    if (b % 3 == 0) r[b] = u(rng);
  return r;
}

spot::GridGeometry window(int n) {
  spot::GridGeometry g;
  g.nx = n;
  g.ny = n;
  g.resolution = 0.1;
  g.origin_x = -0.05 * n;
  g.origin_y = -0.05 * n;
  return g;
}

template <bool kReference>
void BM_VisibilityClear(benchmark::State& state, int n, int threads) {
  if (threads > 0) omp_set_num_threads(threads);
  spot::Grid belief(window(n), kPrior);
  const std::vector<float> ranges = occluded_returns();
  const spot::FovParams fov;  // 87°, 0.2–6 m
  const spot::CameraPose2D camera{0.013, -0.021, 0.7};
  for (auto _ : state) {
    if constexpr (kReference) {
      spot::clear_visible_reference(belief.view(), camera, fov, ranges);
    } else {
      spot::clear_visible(belief.view(), camera, fov, ranges);
    }
    benchmark::DoNotOptimize(belief.data());
    benchmark::ClobberMemory();
  }
  state.counters["cells/s"] = benchmark::Counter(static_cast<double>(n) * n * state.iterations(),
                                                 benchmark::Counter::kIsRate);
  state.counters["omp_threads"] = threads;
}

std::vector<float> depth_frame(const spot::DepthIntrinsics& k) {
  std::vector<float> img(static_cast<std::size_t>(k.width) * k.height);
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int v = 0; v < k.height; ++v)
    for (int x = 0; x < k.width; ++x) {
      float z = 4.0f + 0.01f * x;                // slanted wall
      if (x > 40 && x < 60 && v > 20) z = 1.5f;  // a pillar
      if (u(rng) < 0.05f) z = 0.0f;              // holes
      img[static_cast<std::size_t>(v) * k.width + x] = z;
    }
  return img;
}

template <bool kReference>
void BM_DepthToReturns(benchmark::State& state) {
  spot::DepthIntrinsics k;
  k.width = 160;
  k.height = 90;
  k.fx = k.fy = 84.0;  // ≈ 87° horizontal
  k.cx = 80.0;
  k.cy = 45.0;
  const std::vector<float> img = depth_frame(k);
  const spot::CameraPose3D pose{0.0, 0.0, 1.2, 0.3};
  const spot::FovParams fov;
  std::vector<float> ranges(kBins);
  for (auto _ : state) {
    if constexpr (kReference) {
      spot::depth_to_azimuth_returns_reference(img.data(), k.width, k, pose, 0.3, 2.0, fov, ranges);
    } else {
      spot::depth_to_azimuth_returns(img.data(), k.width, k, pose, 0.3, 2.0, fov, ranges);
    }
    benchmark::DoNotOptimize(ranges.data());
    benchmark::ClobberMemory();
  }
  state.counters["pixels/s"] = benchmark::Counter(
      static_cast<double>(k.width) * k.height * state.iterations(), benchmark::Counter::kIsRate);
}

// The frame of BM_DepthToReturns scaled to w×h, with relative noise σ = 3 %.
std::vector<float> noisy_depth_frame(int w, int h) {
  spot::DepthIntrinsics k;
  k.width = w;
  k.height = h;
  std::vector<float> img = depth_frame(k);
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0.0f, 1.0f);
  for (float& z : img) z *= 1.0f + 0.03f * n(rng);
  return img;
}

template <bool kReference>
void BM_DepthMedian(benchmark::State& state, int w, int h) {
  const std::vector<float> img = noisy_depth_frame(w, h);
  std::vector<float> out(img.size());
  for (auto _ : state) {
    if constexpr (kReference) {
      spot::depth_median_reference(img.data(), w, w, h, 2, out.data(), w);
    } else {
      spot::depth_median(img.data(), w, w, h, 2, out.data(), w);
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.counters["pixels/s"] = benchmark::Counter(static_cast<double>(w) * h * state.iterations(),
                                                  benchmark::Counter::kIsRate);
}

template <bool kReference>
void BM_DepthNoiseTest(benchmark::State& state) {
  const std::vector<float> img = noisy_depth_frame(160, 90);
  for (auto _ : state) {
    const spot::DepthNoiseEstimate e =
        kReference ? spot::depth_noise_test_reference(img.data(), 160, 160, 90)
                   : spot::depth_noise_test(img.data(), 160, 160, 90);
    benchmark::DoNotOptimize(e.above);
  }
  state.counters["pixels/s"] =
      benchmark::Counter(160.0 * 90 * state.iterations(), benchmark::Counter::kIsRate);
}

int register_all() {
  for (int n : {200, 400, 1000}) {
    benchmark::RegisterBenchmark(spot::bench::name("VisibilityClear", "ref", n).c_str(),
                                 BM_VisibilityClear<true>, n, 1)
        ->Unit(benchmark::kMicrosecond)
        ->UseRealTime();
    // Without a suffix: 2 threads, the SPEC 6.2 setting (kept for its name).
    if (n == 400) {
      benchmark::RegisterBenchmark(spot::bench::name("VisibilityClear", "simd", n).c_str(),
                                   BM_VisibilityClear<false>, n, 2)
          ->Unit(benchmark::kMicrosecond)
          ->UseRealTime();
    }
    for (int threads : {1, 2}) {
      benchmark::RegisterBenchmark(spot::bench::name("VisibilityClear", "simd", n, threads).c_str(),
                                   BM_VisibilityClear<false>, n, threads)
          ->Unit(benchmark::kMicrosecond)
          ->UseRealTime();
    }
  }
  benchmark::RegisterBenchmark(spot::bench::name("DepthToReturns", "ref", "160x90").c_str(),
                               BM_DepthToReturns<true>)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark(spot::bench::name("DepthToReturns", "simd", "160x90").c_str(),
                               BM_DepthToReturns<false>)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  for (const auto& [w, h, label] :
       {std::tuple{160, 90, "160x90"}, std::tuple{640, 480, "640x480"}}) {
    benchmark::RegisterBenchmark(spot::bench::name("DepthMedian", "ref", label).c_str(),
                                 BM_DepthMedian<true>, w, h)
        ->Unit(benchmark::kMicrosecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(spot::bench::name("DepthMedian", "simd", label).c_str(),
                                 BM_DepthMedian<false>, w, h)
        ->Unit(benchmark::kMicrosecond)
        ->UseRealTime();
  }
  benchmark::RegisterBenchmark(spot::bench::name("DepthNoiseTest", "ref", "160x90").c_str(),
                               BM_DepthNoiseTest<true>)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark(spot::bench::name("DepthNoiseTest", "simd", "160x90").c_str(),
                               BM_DepthNoiseTest<false>)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  return 0;
}
const int registered = register_all();

}  // namespace

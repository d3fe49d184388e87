// Benchmarks of the occupancy map (docs/model.md (M1)–(M3)):
//   BM_OccupancyUpdate/{ref,simd}/160x90 — one depth frame (walls and a
//     pedestrian-sized excluded patch, some no-return pixels) into a 400²
//     window at 0.1 m, camera range 6 m
//   BM_Inflate/{ref,simd}/{200,400,1000}[/threads:2] — inflation by the UAV
//     radius (0.25 m) of an n² map with walls seen from 60 poses; no suffix =
//     one thread (the ref is serial)
// Counters: pixels/s, cells/s; bytes/s = cells/s × 8 for the inflation (read
// the map, write the inflated map: the compulsory traffic).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "bench/common/bench_util.hpp"
#include "spot/occupancy.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;

spot::DepthIntrinsics intrinsics() {
  spot::DepthIntrinsics in;
  in.width = 160;
  in.height = 90;
  in.fx = 80.0 / std::tan(0.5 * 87.0 * kPi / 180.0);
  in.fy = in.fx;
  in.cx = 80.0;
  in.cy = 45.0;
  return in;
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

// A corridor-like frame: per column a wall at 2–7 m (some beyond the range),
// lower rows on the floor (out of the band), 3% no-return pixels.
std::vector<float> make_frame(const spot::DepthIntrinsics& in) {
  std::vector<float> depth(static_cast<std::size_t>(in.width) * in.height);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int uu = 0; uu < in.width; ++uu) {
    const double wall = 2.0 + 5.0 * (0.5 + 0.5 * std::sin(uu * 0.07));
    for (int v = 0; v < in.height; ++v) {
      const double t = (v + 0.5 - in.cy) / in.fy;
      double z = wall;
      if (t > 0.0 && 1.2 / t < z) z = 1.2 / t;  // the floor
      depth[static_cast<std::size_t>(v) * in.width + uu] =
          u(rng) < 0.03 ? 0.0f : static_cast<float>(z);
    }
  }
  return depth;
}

void BM_Update(benchmark::State& state, bool reference) {
  const spot::DepthIntrinsics in = intrinsics();
  const std::vector<float> depth = make_frame(in);
  std::vector<std::uint8_t> mask(depth.size(), 0);
  for (int v = 20; v < 80; ++v)
    for (int uu = 60; uu < 75; ++uu) mask[static_cast<std::size_t>(v) * in.width + uu] = 1;
  spot::OccupancyMap map(window(400));
  spot::CameraPose3D pose;
  pose.z = 1.2;
  double yaw = 0.0;
  for (auto _ : state) {
    pose.yaw = yaw;
    yaw += 0.01;
    if (reference) {
      map.integrate_depth_reference(depth.data(), in.width, in, pose, mask.data());
    } else {
      map.integrate_depth(depth.data(), in.width, in, pose, mask.data());
    }
    benchmark::ClobberMemory();
  }
  state.counters["pixels/s"] = benchmark::Counter(
      static_cast<double>(in.width) * in.height * state.iterations(), benchmark::Counter::kIsRate);
}

// A map with walls seen from several poses (occupied after three frames each).
spot::OccupancyMap make_map(int n) {
  const spot::DepthIntrinsics in = intrinsics();
  spot::OccupancyMap map(window(n));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<float> depth(static_cast<std::size_t>(in.width) * in.height);
  for (int p = 0; p < 60; ++p) {
    spot::CameraPose3D pose;
    pose.x = (u(rng) - 0.5) * 0.1 * n;
    pose.y = (u(rng) - 0.5) * 0.1 * n;
    pose.z = 1.2;
    pose.yaw = 2 * kPi * u(rng);
    for (int uu = 0; uu < in.width; ++uu) {
      const float z = static_cast<float>(1.0 + 4.0 * u(rng));
      for (int v = 0; v < in.height; ++v) depth[static_cast<std::size_t>(v) * in.width + uu] = z;
    }
    for (int k = 0; k < 3; ++k) map.integrate_depth(depth.data(), in.width, in, pose);
  }
  return map;
}

void BM_InflateRun(benchmark::State& state, int n, int threads, bool reference) {
  omp_set_num_threads(threads);
  spot::OccupancyMap map = make_map(n);
  spot::Grid out(map.geometry());
  map.inflate(out.view());
  for (auto _ : state) {
    if (reference) {
      map.inflate_reference(out.view());
    } else {
      map.inflate(out.view());
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  const double cells = static_cast<double>(n) * n * static_cast<double>(state.iterations());
  state.counters["cells/s"] = benchmark::Counter(cells, benchmark::Counter::kIsRate);
  state.counters["bytes/s"] = benchmark::Counter(8.0 * cells, benchmark::Counter::kIsRate);
}

int register_all() {
  benchmark::RegisterBenchmark(spot::bench::name("OccupancyUpdate", "ref", "160x90").c_str(),
                               BM_Update, true)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark(spot::bench::name("OccupancyUpdate", "simd", "160x90").c_str(),
                               BM_Update, false)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  for (int n : {200, 400, 1000}) {
    benchmark::RegisterBenchmark(spot::bench::name("Inflate", "ref", n).c_str(), BM_InflateRun, n,
                                 1, true)
        ->Unit(benchmark::kMicrosecond)
        ->UseRealTime();
    for (int threads : {1, 2}) {
      benchmark::RegisterBenchmark(
          spot::bench::name("Inflate", "simd", n, threads == 1 ? 0 : threads).c_str(),
          BM_InflateRun, n, threads, false)
          ->Unit(benchmark::kMicrosecond)
          ->UseRealTime();
    }
  }
  return 0;
}
const int registered = register_all();

}  // namespace

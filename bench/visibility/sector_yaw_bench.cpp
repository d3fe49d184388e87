// Benchmarks of the camera-yaw sector search (docs/model.md Y1–Y5) and the
// occlusion scene it casts rays against, on the standard problem: a 400×400
// window at 0.1 m, camera in the middle, range 6 m, HFOV 87°, 1° bins, some
// walls, 2 tracked obstacles.
//   BM_SectorYaw/{ref,simd}/400        per-cell line of sight vs the fast kernel
//   BM_OcclusionRays/simd/400          the 360-ray fan alone (Embree, 16-ray packets)
//   BM_OccupancyScene/{build,check}/400  scene rebuild after a map edit; unchanged-map check
// Counters: rays/s, cells/s (cells of the 6 m disk), boxes.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "bench/common/bench_util.hpp"
#include "spot/camera_yaw.hpp"

namespace {

constexpr int kSize = 400;
constexpr float kThreshold = 0.5f;

struct Problem {
  spot::Grid occupancy, urgency;
  std::vector<spot::ObstacleUrgency> obstacles;
  spot::CameraPose2D camera;
  spot::SectorYawParams params;
};

void wall(spot::Grid& occupancy, int i0, int j0, int i1, int j1) {
  for (int j = j0; j < j1; ++j)
    for (int i = i0; i < i1; ++i) occupancy(i, j) = 1.0f;
}

Problem make_problem() {
  spot::GridGeometry g;
  g.nx = g.ny = kSize;
  g.resolution = 0.1;
  Problem p{spot::Grid(g, 0.0f), spot::Grid(g, 0.0f), {}, {}, {}};
  // Walls: a corridor side, a pillar, an L, a long wall at the edge of range,
  // and scattered clutter far away.
  wall(p.occupancy, 150, 215, 260, 218);
  wall(p.occupancy, 225, 185, 229, 189);
  wall(p.occupancy, 160, 160, 190, 163);
  wall(p.occupancy, 160, 160, 163, 185);
  wall(p.occupancy, 250, 140, 253, 260);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> cell(0, kSize - 6);
  for (int k = 0; k < 60; ++k) {
    const int i = cell(rng), j = cell(rng);
    wall(p.occupancy, i, j, i + 1 + k % 5, j + 1 + k % 3);
  }
  // U_p: a smooth bumpy field times an M_p-like mask, 0 in walls.
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int j = 0; j < kSize; ++j) {
    for (int i = 0; i < kSize; ++i) {
      const double x = 0.1 * i, y = 0.1 * j;
      const float bump = static_cast<float>(1.0 + std::sin(0.7 * x) * std::cos(0.5 * y));
      p.urgency(i, j) = p.occupancy(i, j) >= kThreshold ? 0.0f : bump * (0.5f + 0.5f * u(rng));
    }
  }
  p.camera.x = 20.03;
  p.camera.y = 19.98;
  p.obstacles = {{22.5, 21.0, 3.0}, {17.0, 18.0, 1.5}};
  p.params.fov.hfov_deg = 87.0;
  p.params.fov.range_min = 0.2;
  p.params.fov.range_max = 6.0;
  p.params.bin_deg = 1.0;
  return p;
}

void set_counters(benchmark::State& state, const Problem& p) {
  const double rays = p.params.bin_count() + static_cast<double>(p.obstacles.size());
  const double r = p.params.sensing_range() / p.urgency.geometry().resolution;
  state.counters["rays/s"] =
      benchmark::Counter(rays * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["cells/s"] = benchmark::Counter(std::numbers::pi * r * r * state.iterations(),
                                                 benchmark::Counter::kIsRate);
}

void BM_SectorYawRef(benchmark::State& state, int threads) {
  omp_set_num_threads(threads);
  const Problem p = make_problem();
  spot::SectorYawResult result;
  for (auto _ : state) {
    spot::sector_yaw_reference(p.occupancy.cview(), kThreshold, p.urgency.cview(), p.obstacles,
                               p.camera, p.params, result);
    benchmark::DoNotOptimize(result.best_yaw);
  }
  set_counters(state, p);
}

void BM_SectorYawSimd(benchmark::State& state, int threads) {
  omp_set_num_threads(threads);
  const Problem p = make_problem();
  spot::OcclusionScene scene;
  scene.update(p.occupancy.cview(), kThreshold);
  spot::SectorYawResult result;
  spot::sector_yaw(scene, p.urgency.cview(), p.obstacles, p.camera, p.params, result);  // warm-up
  for (auto _ : state) {
    spot::sector_yaw(scene, p.urgency.cview(), p.obstacles, p.camera, p.params, result);
    benchmark::DoNotOptimize(result.best_yaw);
  }
  set_counters(state, p);
  state.counters["boxes"] = static_cast<double>(scene.boxes().size());
}

void BM_OcclusionRays(benchmark::State& state) {
  const Problem p = make_problem();
  spot::OcclusionScene scene;
  scene.update(p.occupancy.cview(), kThreshold);
  const int K = p.params.bin_count();
  std::vector<double> dx(K), dy(K), dist(K);
  for (int k = 0; k < K; ++k) {
    dx[k] = std::cos(2.0 * std::numbers::pi * (k + 0.5) / K);
    dy[k] = std::sin(2.0 * std::numbers::pi * (k + 0.5) / K);
  }
  for (auto _ : state) {
    scene.cast_rays(p.camera.x, p.camera.y, dx, dy, 6.0, dist);
    benchmark::DoNotOptimize(dist.data());
  }
  state.counters["rays/s"] =
      benchmark::Counter(static_cast<double>(K) * state.iterations(), benchmark::Counter::kIsRate);
}

// Each iteration edits one cell, so every update rebuilds the scene.
void BM_OccupancySceneBuild(benchmark::State& state) {
  Problem p = make_problem();
  spot::OcclusionScene scene;
  scene.update(p.occupancy.cview(), kThreshold);
  bool toggle = false;
  for (auto _ : state) {
    toggle = !toggle;
    p.occupancy(5, 5) = toggle ? 1.0f : 0.0f;
    benchmark::DoNotOptimize(scene.update(p.occupancy.cview(), kThreshold));
  }
  state.counters["boxes"] = static_cast<double>(scene.boxes().size());
  state.counters["cells/s"] = benchmark::Counter(
      static_cast<double>(kSize) * kSize * state.iterations(), benchmark::Counter::kIsRate);
}

void BM_OccupancySceneCheck(benchmark::State& state) {
  const Problem p = make_problem();
  spot::OcclusionScene scene;
  scene.update(p.occupancy.cview(), kThreshold);
  for (auto _ : state) benchmark::DoNotOptimize(scene.update(p.occupancy.cview(), kThreshold));
  state.counters["cells/s"] = benchmark::Counter(
      static_cast<double>(kSize) * kSize * state.iterations(), benchmark::Counter::kIsRate);
}

int register_all() {
  using spot::bench::name;
  benchmark::RegisterBenchmark(name("SectorYaw", "ref", kSize).c_str(), BM_SectorYawRef, 1)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark(name("SectorYaw", "simd", kSize).c_str(), BM_SectorYawSimd, 1)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark(name("SectorYaw", "simd", kSize, 2).c_str(), BM_SectorYawSimd, 2)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark(name("OcclusionRays", "simd", kSize).c_str(), BM_OcclusionRays)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark(name("OccupancyScene", "build", kSize).c_str(),
                               BM_OccupancySceneBuild)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark(name("OccupancyScene", "check", kSize).c_str(),
                               BM_OccupancySceneCheck)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  return 0;
}
const int registered = register_all();

}  // namespace

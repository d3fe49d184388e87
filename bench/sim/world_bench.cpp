// Benchmarks of the simulator world (tools/sim/world.hpp), mirroring
// tests/sim/world_test.cpp, on a street-like world (two building rows with
// gaps, parked vehicles, trees, three pedestrians):
//   BM_SimRender/embree/160x90 — one 160×90 depth frame (HFOV 87°, range
//     0.2–6 m) by Embree in 16-ray packets, single threaded; the camera
//     cycles through 8 poses along the street.
//   BM_SimRender/analytic/160x90 — the same frames by the analytic ray caster
//     tools::BoxWorld (the peer: one ray at a time against every object).
//   BM_SimMoveDynamic/embree/3 — set_dynamic_positions for 3 pedestrians
//     (instance transforms + top-scene recommit), once per simulation step.
// Counters: rays/s (render), moves/s.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "bench/common/bench_util.hpp"
#include "tools/common/box_world.hpp"
#include "tools/sim/world.hpp"

namespace {

struct StreetWorld {
  spot::sim::Scenario scenario;
  spot::tools::BoxWorld analytic;

  void box(double x0, double y0, double z0, double x1, double y1, double z1) {
    spot::sim::StaticBox b;
    b.min = {x0, y0, z0};
    b.max = {x1, y1, z1};
    scenario.boxes.push_back(b);
    analytic.boxes.push_back({x0, y0, x1, y1, z0, z1});
  }
  void tree(double x, double y, double r) {
    spot::sim::StaticCylinder c;
    c.center = {x, y};
    c.radius = r;
    c.height = 4.0;
    scenario.cylinders.push_back(c);
    analytic.statics.push_back({x, y, r, 0.0, 4.0});
  }
  void pedestrian(double x, double y) {
    spot::sim::DynamicSpec d;
    d.path = {{x, y}, {x, -y}};
    scenario.dynamics.push_back(d);
    analytic.dynamics.push_back({x, y, d.radius, 0.0, d.height});
  }
};

StreetWorld street() {
  StreetWorld w;
  for (int k = 0; k < 8; ++k) {  // building fronts with alleys between them
    const double x0 = 5.0 * k, x1 = x0 + 4.0;
    w.box(x0, 5.0, 0.0, x1, 12.0, 10.0);
    w.box(x0, -12.0, 0.0, x1, -5.0, 8.0);
  }
  for (int k = 0; k < 6; ++k) {  // parked vehicles
    w.box(3.0 + 6.0 * k, 3.0, 0.0, 7.5 + 6.0 * k, 4.8, 1.5);
    w.box(5.0 + 6.5 * k, -4.8, 0.0, 9.0 + 6.5 * k, -3.0, 1.6);
  }
  for (int k = 0; k < 10; ++k) w.tree(2.0 + 4.0 * k, k % 2 ? 4.6 : -4.6, 0.3);
  w.pedestrian(8.0, 2.0);
  w.pedestrian(14.0, -1.0);
  w.pedestrian(20.0, 2.5);
  return w;
}

std::vector<spot::CameraPose3D> poses() {
  std::vector<spot::CameraPose3D> p;
  for (int k = 0; k < 8; ++k) p.push_back({3.0 + 3.0 * k, 0.5 * std::sin(k), 1.2, -0.6 + 0.2 * k});
  return p;
}

void BM_SimRenderEmbree(benchmark::State& state) {
  const StreetWorld w = street();
  const spot::sim::SimWorld world(w.scenario);
  const spot::DepthIntrinsics in = spot::tools::intrinsics_for_hfov(87.0, 160, 90);
  const std::vector<spot::CameraPose3D> cams = poses();
  spot::sim::DepthRender out;
  std::size_t k = 0;
  for (auto _ : state) {
    world.render(cams[k++ % cams.size()], in, 0.2, 6.0, out);
    benchmark::DoNotOptimize(out.depth.data());
    benchmark::ClobberMemory();
  }
  state.counters["rays/s"] = benchmark::Counter(
      static_cast<double>(in.width) * in.height * state.iterations(), benchmark::Counter::kIsRate);
}

void BM_SimRenderAnalytic(benchmark::State& state) {
  const StreetWorld w = street();
  const spot::DepthIntrinsics in = spot::tools::intrinsics_for_hfov(87.0, 160, 90);
  const std::vector<spot::CameraPose3D> cams = poses();
  spot::tools::DepthFrameBuffers out;
  std::size_t k = 0;
  for (auto _ : state) {
    w.analytic.render(cams[k++ % cams.size()], in, 6.0, out);
    benchmark::DoNotOptimize(out.depth.data());
    benchmark::ClobberMemory();
  }
  state.counters["rays/s"] = benchmark::Counter(
      static_cast<double>(in.width) * in.height * state.iterations(), benchmark::Counter::kIsRate);
}

void BM_SimMoveDynamic(benchmark::State& state) {
  const StreetWorld w = street();
  spot::sim::SimWorld world(w.scenario);
  std::vector<Eigen::Vector2d> positions(w.scenario.dynamics.size());
  double t = 0.0;
  for (auto _ : state) {
    t += 0.01;
    for (std::size_t i = 0; i < positions.size(); ++i)
      positions[i] = w.scenario.dynamics[i].path[0] + Eigen::Vector2d(0.0, -1.2 * std::sin(t + i));
    world.set_dynamic_positions(positions);
    benchmark::ClobberMemory();
  }
  state.counters["moves/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

int register_all() {
  benchmark::RegisterBenchmark(spot::bench::name("SimRender", "embree", "160x90").c_str(),
                               BM_SimRenderEmbree)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark(spot::bench::name("SimRender", "analytic", "160x90").c_str(),
                               BM_SimRenderAnalytic)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark(spot::bench::name("SimMoveDynamic", "embree", 3).c_str(),
                               BM_SimMoveDynamic)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  return 0;
}
const int registered = register_all();

}  // namespace

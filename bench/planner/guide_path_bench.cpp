// Benchmarks of the guide path (docs/model.md P1–P4), mirroring
// tests/planner/guide_path_test.cpp:
//   BM_GuidePath/astar/400 — A* + shortcutting on a 400×400 grid at 0.1 m
//     (40 m window) with a maze of walls (three long 0.4 m thick walls with
//     gaps at alternating ends, plus short stubs); start and goal 35 m apart.
//     Counters: expansions/s, expansions (per plan), path_m (shortcut length).
//   BM_GuidePathReuse/astar/400 — plan_reusing() on the same map when the
//     previous path is still valid (the steady-state replan). Counter: plans/s.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "bench/common/bench_util.hpp"
#include "spot/guide_path.hpp"

namespace {

void fill_box(spot::Grid& g, double x0, double y0, double x1, double y1) {
  const spot::GridGeometry& geo = g.geometry();
  for (int j = geo.cell_y(y0); j < geo.cell_y(y1); ++j)
    for (int i = geo.cell_x(x0); i < geo.cell_x(x1); ++i)
      if (geo.contains(i, j)) g(i, j) = 1.0f;
}

spot::Grid maze(int n) {
  spot::GridGeometry geo;
  geo.nx = geo.ny = n;
  geo.resolution = 0.1;
  spot::Grid g(geo, 0.0f);
  // Long walls at x = 10, 20, 30 m; 3 m gaps alternately at the top and bottom.
  fill_box(g, 10.0, 0.0, 10.4, 37.0);
  fill_box(g, 20.0, 3.0, 20.4, 40.0);
  fill_box(g, 30.0, 0.0, 30.4, 37.0);
  // Stubs that make the corridors less trivial.
  fill_box(g, 4.0, 14.0, 10.0, 14.4);
  fill_box(g, 14.0, 24.0, 20.0, 24.4);
  fill_box(g, 20.4, 12.0, 26.0, 12.4);
  fill_box(g, 33.0, 20.0, 40.0, 20.4);
  return g;
}

constexpr spot::PathPoint kStart{2.55, 20.05}, kGoal{37.55, 20.05};  // 35 m apart

double length(const std::vector<spot::PathPoint>& p) {
  double s = 0.0;
  for (std::size_t k = 1; k < p.size(); ++k) {
    s += std::hypot(p[k][0] - p[k - 1][0], p[k][1] - p[k - 1][1]);
  }
  return s;
}

void BM_GuidePath(benchmark::State& state, int n) {
  const spot::Grid g = maze(n);
  spot::GuidePlanner planner;
  planner.reserve(n, n);
  std::vector<spot::PathPoint> path;
  path.reserve(256);
  planner.plan(g.cview(), kStart, kGoal, path);  // warm-up: buffers grown
  long expansions = 0;
  for (auto _ : state) {
    const auto status = planner.plan(g.cview(), kStart, kGoal, path);
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(path.data());
    expansions += planner.last_info().expansions;
  }
  if (!spot::has_path(planner.plan(g.cview(), kStart, kGoal, path))) {
    state.SkipWithError("no path");
  }
  state.counters["expansions/s"] =
      benchmark::Counter(static_cast<double>(expansions), benchmark::Counter::kIsRate);
  state.counters["expansions"] = planner.last_info().expansions;
  state.counters["path_m"] = length(path);
}

void BM_GuidePathReuse(benchmark::State& state, int n) {
  const spot::Grid g = maze(n);
  spot::GuidePlanner planner;
  planner.reserve(n, n);
  std::vector<spot::PathPoint> path;
  path.reserve(256);
  planner.plan(g.cview(), kStart, kGoal, path);
  const spot::PathPoint moved = spot::local_goal(path, 0.5);
  for (auto _ : state) {
    const auto status = planner.plan_reusing(g.cview(), moved, kGoal, path);
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(path.data());
  }
  if (!planner.last_info().reused) state.SkipWithError("path was not reused");
  state.counters["plans/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

int register_all() {
  constexpr int n = 400;
  benchmark::RegisterBenchmark(spot::bench::name("GuidePath", "astar", n).c_str(), BM_GuidePath, n)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark(spot::bench::name("GuidePathReuse", "astar", n).c_str(),
                               BM_GuidePathReuse, n)
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  return 0;
}
const int registered = register_all();

}  // namespace

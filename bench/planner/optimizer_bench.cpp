// Benchmarks of the sensing-augmented B-spline optimizer (docs/model.md
// O1–O7), mirroring tests/planner/optimizer_test.cpp:
//   BM_Optimize/spot/20      — one TrajectoryOptimizer::optimize solve of 20
//     control points with λ_v = 0.25 (J_v on a U_p disk field) on a canned
//     scene: a 400×400 window at 0.1 m (40 m) with a corridor 5 m wide and a
//     box that the initial trajectory grazes (distance field of
//     spot/distance_field.hpp), 2 tracked obstacles (RecognizedObstacle)
//     crossing the path, U_p from spot::potential_urgency on the initial
//     trajectory (M_p = prior beyond the part of the corridor already seen)
//     and DiskIntegrator::set_field (r_s = 6 m).
//     J_v is evaluated on the DiskLattice (R3) at the planner's default
//     spacing, reset before every solve.
//   BM_Optimize/spot_exact/20 — the same with (R1)/(R2) at every evaluation
//     (OptimizerParams::urgency_lattice = 0).
//   BM_Optimize/spot_star/20 — the same solve with λ_v = 0 (SPOT*, EGO-style).
//   BM_Optimize/spot_visible/20 — J_v on the visible region (R4) of the same
//     U_p through the scene's occupancy, on its VisibleLattice (R5) at the
//     default spacing, reset before every solve, λ_v = 2 and urgency_lateral
//     (the setting of docs/results/vantage.md).
//   .../threads:2            — the same with 2 OpenMP threads (without the
//     suffix: 1 thread, set with omp_set_num_threads). DiskIntegrator::evaluate
//     runs serially for fewer than 64 centres, so the two should be equal.
// Every iteration restarts from the same initial control points (a copy from
// a saved array: no allocation, no PauseTiming). The time budget is lifted
// (1 s) so that each solve does the same work however loaded the machine is;
// the planner's default budget is 4 ms.
// Counters: iterations and evaluations per solve, the final cost terms
// (unweighted J_v, J_c, J_s, J_d and the weighted total J).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "bench/common/bench_util.hpp"
#include "spot/belief.hpp"
#include "spot/distance_field.hpp"
#include "spot/optimizer.hpp"
#include "spot/region.hpp"
#include "spot/trajectory.hpp"
#include "spot/urgency.hpp"
#include "spot/visible_region.hpp"

namespace {

constexpr int kPoints = 20;
constexpr double kHeight = 1.2;

void fill_box(spot::Grid& g, double x0, double y0, double x1, double y1) {
  const spot::GridGeometry& geo = g.geometry();
  for (int j = geo.cell_y(y0); j < geo.cell_y(y1); ++j)
    for (int i = geo.cell_x(x0); i < geo.cell_x(x1); ++i)
      if (geo.contains(i, j)) g(i, j) = 1.0f;
}

struct Scene {
  spot::GridGeometry geo;
  spot::Grid occupancy, belief, urgency;
  spot::DistanceField distance{400, 400};
  spot::DiskIntegrator disks;
  spot::VisibleRegion visible;
  std::vector<spot::RecognizedObstacle> obstacles;
  std::array<Eigen::Vector3d, kPoints> initial;
  spot::OptimizationContext ctx;

  Scene() {
    geo.nx = geo.ny = 400;
    geo.resolution = 0.1;
    occupancy = spot::Grid(geo, 0.0f);
    fill_box(occupancy, 10.0, 22.5, 34.0, 23.0);  // corridor walls, 5 m apart
    fill_box(occupancy, 10.0, 17.0, 34.0, 17.5);
    fill_box(occupancy, 18.0, 19.3, 19.0, 19.8);  // a box the initial trajectory grazes
    fill_box(occupancy, 24.0, 21.0, 25.0, 22.5);  // a pillar on the left wall
    distance.compute(occupancy.view(), true);

    // M_p: prior except the corridor up to x = 19 m (seen) and the walls.
    const spot::BeliefParams bp;
    belief = spot::Grid(geo, bp.prior);
    for (int j = geo.cell_y(17.0); j < geo.cell_y(23.0); ++j)
      for (int i = 0; i < geo.cell_x(19.0); ++i) belief(i, j) = 0.0f;
    spot::clear_occupied(belief.view(), occupancy.view(), bp);

    // Initial trajectory: the fit of a straight guide path at 2 m/s.
    const spot::OptimizerParams op;
    const std::array<std::array<double, 2>, 2> guide = {{{15.0, 20.0}, {21.8, 20.3}}};
    spot::fit_control_points(guide, {15.0, 20.0, kHeight}, {2.0, 0, 0}, {0, 0, 0}, op.knot_span(),
                             initial);
    urgency = spot::Grid(geo, 0.0f);
    spot::PotentialUrgency workspace;
    const spot::UniformBSpline trajectory({initial.begin(), initial.end()}, op.knot_span());
    spot::potential_urgency(belief.view(), trajectory, spot::UrgencyParams{}, urgency.view(),
                            workspace);
    disks.set_field(urgency.view(), spot::DiskParams{});
    visible.set_field(urgency.view(), occupancy.view(), spot::VisibleRegionParams{});

    spot::RecognizedObstacle a;  // walking across the corridor ahead
    a.x = 19.5;
    a.y = 21.8;
    a.vy = -0.6;
    a.cov_xx = a.cov_yy = 0.01;
    spot::RecognizedObstacle b = a;  // coming towards the UAV
    b.x = 23.0;
    b.y = 19.5;
    b.vx = -0.8;
    b.vy = 0.3;
    obstacles = {a, b};

    ctx.knot_span = op.knot_span();
    ctx.distance = &distance;
    ctx.urgency = &disks;
    ctx.obstacles = obstacles;
  }
};

// lattice: the (R3) spacing, 0 = exact disk sums at every evaluation. The
// lattice is reset inside the timed loop, so every solve pays for the nodes
// it computes (as the first solve of a replan does in the planner).
void BM_Optimize(benchmark::State& state, double lambda_v, double lattice, bool visible,
                 int threads) {
  omp_set_num_threads(threads);
  const Scene scene;
  spot::OptimizerParams params;
  params.lambda_v = lambda_v;
  if (visible) {
    params.observation_region = spot::ObservationRegion::visible;
    params.urgency_lateral = true;
  }
  params.time_budget_s = 1.0;  // never binding: the same work on a loaded machine
  spot::TrajectoryOptimizer optimizer(params, kPoints);
  spot::DiskLattice disk_lattice;
  spot::VisibleLattice visible_lattice;
  spot::OptimizationContext ctx = scene.ctx;
  if (lattice > 0.0) ctx.urgency_lattice = &disk_lattice;
  if (visible) ctx.visible = &visible_lattice;
  std::array<Eigen::Vector3d, kPoints> q = scene.initial;
  const auto reset = [&] {
    if (visible) {
      visible_lattice.reset(scene.visible, params.visible_lattice);
    } else if (lattice > 0.0) {
      disk_lattice.reset(scene.disks, lattice);
    }
  };
  reset();
  spot::OptimizerReport report = optimizer.optimize(q, ctx);  // warm-up
  long iterations = 0, evaluations = 0, nodes = 0;
  for (auto _ : state) {
    std::copy(scene.initial.begin(), scene.initial.end(), q.begin());
    reset();
    report = optimizer.optimize(q, ctx);
    nodes += visible ? visible_lattice.nodes_computed() : disk_lattice.nodes_computed();
    benchmark::DoNotOptimize(q.data());
    benchmark::ClobberMemory();
    iterations += report.iterations;
    evaluations += report.evaluations;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["iterations"] = static_cast<double>(iterations) / n;
  state.counters["evaluations"] = static_cast<double>(evaluations) / n;
  state.counters["lattice_nodes"] = static_cast<double>(nodes) / n;
  state.counters["J_v"] = report.final.urgency;
  state.counters["J_c"] = report.final.collision;
  state.counters["J_s"] = report.final.smoothness;
  state.counters["J_d"] = report.final.feasibility;
  state.counters["J"] = report.final.total;
}

int register_all() {
  for (const int threads : {1, 2}) {
    for (const char* variant : {"spot", "spot_exact", "spot_star", "spot_visible"}) {
      const std::string v = variant;
      const bool visible = v == "spot_visible";
      const double lambda_v = v == "spot_star" ? 0.0 : visible ? 2.0 : 0.25;
      const double lattice = v == "spot" ? spot::OptimizerParams{}.urgency_lattice : 0.0;
      benchmark::RegisterBenchmark(
          spot::bench::name("Optimize", variant, kPoints, threads == 1 ? 0 : threads).c_str(),
          BM_Optimize, lambda_v, lattice, visible, threads)
          ->Unit(benchmark::kMicrosecond)
          ->UseRealTime();
    }
  }
  return 0;
}
const int registered = register_all();

}  // namespace

// kernels/planner/solve_pool.hpp — runs the replan's solves (docs/model.md
// O5: optimize, time reallocation, safety check), two at once on the
// planner's two threads. Internal to the planner (not installed).
//
// A solve that fails the check on the static map is optimized again with a
// heavier collision weight (the rebound, O5) before it is reported.
//
// Independent solves — the first and the warm-started one (O9), the two
// dodge sides (O8) — run in two slots. Each slot has its own optimizer and
// (R5) visible lattice; the slots share one (R3) disk lattice, whose nodes
// either solve may compute first (a node's value depends only on its
// position), so the results are those of running the solves one by one.
#pragma once

#include <array>
#include <exception>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "kernels/planner/safety.hpp"
#include "kernels/planner/stage_clock.hpp"
#include "spot/planner.hpp"

namespace spot::planner {

struct SolveSlot {
  TrajectoryOptimizer optimizer;
  VisibleLattice visible;          // (R5) when J_v's region is the visible one
  std::vector<Eigen::Vector3d> q;  // the seed in, the solution out (first n)
  UniformBSpline spline;           // the solution
  double knot_span = 0.0;          // s, after time reallocation
  OptimizerReport report;
  int rounds = 0;                     // time reallocations (the rebound's too)
  int rebounds = 0;                   // (O5) rebound rounds run (kept or not)
  std::vector<Eigen::Vector3d> held;  // a rebound's starting point, restored when it is not safer
  Safety safety{0.0, 0.0, -1.0};
  std::exception_ptr error;
};

// What every solve of one replan shares.
struct SolveProblem {
  int n = 0;                                // control points
  OptimizationContext context;              // distance, urgency, obstacles
  Eigen::Vector3d p, v, a;                  // start state (O6)
  double knot_span = 0.0;                   // ts0, s
  const DistanceField* distance = nullptr;  // for the safety check
  Budget budget;                            // replan_budget from step()'s entry
};

class SolvePool {
 public:
  // Optimizers for up to kMaxControlPoints; every slot starts as `hover`.
  SolvePool(const PlannerParams& params, std::span<const Eigen::Vector3d> hover);

  SolveSlot& slot(int k) { return slots_[static_cast<std::size_t>(k)]; }
  const SolveSlot& slot(int k) const { return slots_[static_cast<std::size_t>(k)]; }

  // (R3) Re-binds the slots' shared lattice to `disks` at `spacing` m.
  void reset_lattices(const DiskIntegrator& disks, double spacing);
  // Lattice nodes computed since their resets: the shared (R3) lattice's
  // and both slots' (R5) lattices'.
  long lattice_nodes() const;
  // (R5) Re-binds both slots' visible lattices to `region` at `spacing` m.
  void reset_visible(const VisibleRegion& region, double spacing);

  // Solves slots [0, count) (count 1 or 2) from their q[0, n), the two at
  // once when the planner has two threads. An exception in a slot is
  // rethrown after both finished.
  void run(int count, const SolveProblem& problem);

 private:
  void run_one(SolveSlot& slot, const SolveProblem& problem) const;
  void optimize_feasible(SolveSlot& slot, const SolveProblem& problem,
                         OptimizationContext& ctx) const;
  void rebound(SolveSlot& slot, const SolveProblem& problem, OptimizationContext& ctx) const;
  PlannerParams params_;
  std::vector<OptimizerParams> rebound_params_;  // round k: λ_c · factor^(k+1)
  SafetyParams safety_;
  std::array<SolveSlot, 2> slots_;
  DiskLattice lattice_;  // (R3), shared by the slots
};

}  // namespace spot::planner

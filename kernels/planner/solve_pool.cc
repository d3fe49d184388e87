// The replan's solves (kernels/planner/solve_pool.hpp, docs/model.md O5).
#include "kernels/planner/solve_pool.hpp"

#include <omp.h>

#include <algorithm>

#include "kernels/planner/acceptance.hpp"
#include "kernels/planner/seeds.hpp"

namespace spot::planner {

SolvePool::SolvePool(const PlannerParams& params, std::span<const Eigen::Vector3d> hover)
    : params_(params), safety_(safety_params(params)) {
  OptimizerParams heavier = params.optimizer;
  for (int k = 0; k < params.max_rebound_rounds; ++k) {
    heavier.lambda_c *= params.rebound_weight_factor;
    rebound_params_.push_back(heavier);
  }
  for (SolveSlot& slot : slots_) {
    slot.optimizer = TrajectoryOptimizer(params.optimizer, kMaxControlPoints);
    slot.q.assign(hover.begin(), hover.end());
    slot.held.assign(hover.begin(), hover.end());
    slot.spline.set_control_points(slot.q, params.optimizer.knot_span());
  }
}

void SolvePool::reset_lattices(const DiskIntegrator& disks, double spacing) {
  lattice_.reset(disks, spacing);
}

long SolvePool::lattice_nodes() const {
  long n = lattice_.nodes_computed();
  for (const SolveSlot& slot : slots_) n += slot.visible.nodes_computed();
  return n;
}

void SolvePool::reset_visible(const VisibleRegion& region, double spacing) {
  for (SolveSlot& slot : slots_) slot.visible.reset(region, spacing);
}

// (O5) Rebound rounds while the slot's solution fails the check on the
// static map: optimize_feasible again from it with the heavier λ_c of the
// round (the heavier λ_c stretches the control polygon, so the time
// reallocation runs again); a round that is not safer is undone and ends
// the rebound.
void SolvePool::rebound(SolveSlot& slot, const SolveProblem& problem,
                        OptimizationContext& ctx) const {
  std::span<Eigen::Vector3d> qs(slot.q.data(), problem.n);
  for (const OptimizerParams& heavier : rebound_params_) {
    if (slot.safety.ok() || slot.safety.static_clearance >= 0.0) return;
    std::copy(qs.begin(), qs.end(), slot.held.begin());
    const OptimizerReport report = slot.report;
    const Safety safety = slot.safety;
    const double knot_span = ctx.knot_span;
    slot.optimizer.set_params(heavier);
    optimize_feasible(slot, problem, ctx);
    slot.optimizer.set_params(params_.optimizer);
    ++slot.rebounds;
    slot.spline.set_control_points(qs, ctx.knot_span);
    slot.safety = check_safety(slot.spline, 0.0, *problem.distance, ctx.obstacles, safety_);
    if (!take_rebound(safety.failure, slot.safety.failure)) {
      std::copy(slot.held.begin(), slot.held.begin() + problem.n, qs.begin());
      slot.report = report;
      slot.safety = safety;
      ctx.knot_span = knot_span;
      slot.spline.set_control_points(qs, ctx.knot_span);
      return;
    }
    slot.knot_span = ctx.knot_span;
  }
}

// (O5) The slot's optimizer from its q[0, n) at ctx.knot_span, then time
// reallocation (ctx.knot_span grows) while the control polygon exceeds the
// limits by more than feasibility_tolerance; counts the rounds in the slot.
void SolvePool::optimize_feasible(SolveSlot& slot, const SolveProblem& problem,
                                  OptimizationContext& ctx) const {
  std::span<Eigen::Vector3d> qs(slot.q.data(), problem.n);
  ctx.time_budget_s = problem.budget.left();
  slot.report = slot.optimizer.optimize(qs, ctx);
  for (int round = 0; round < params_.max_reallocation_rounds; ++round) {
    const double ratio = feasibility_ratio(qs, ctx.knot_span, params_.optimizer);
    if (ratio <= params_.feasibility_tolerance) break;
    ctx.knot_span *= ratio;
    start_control_points(problem.p, problem.v, problem.a, ctx.knot_span, qs.data());
    ctx.time_budget_s = problem.budget.left();
    const int cap = params_.reallocation_max_iterations;
    const OptimizerParams full = slot.optimizer.params();  // the solve's (or the rebound's)
    if (cap > 0 && cap < full.max_iterations) {
      OptimizerParams round = full;
      round.max_iterations = cap;
      slot.optimizer.set_params(round);
      slot.report = slot.optimizer.optimize(qs, ctx);
      slot.optimizer.set_params(full);
    } else {
      slot.report = slot.optimizer.optimize(qs, ctx);
    }
    ++slot.rounds;
  }
}

// One solve from the slot's control points q[0, n): optimize_feasible, the
// safety check, then the rebound. Thread-safe for different slots: it
// writes only the slot.
void SolvePool::run_one(SolveSlot& slot, const SolveProblem& problem) const {
  OptimizationContext ctx = problem.context;
  ctx.urgency_lattice = ctx.urgency != nullptr && lattice_.bound() ? &lattice_ : nullptr;
  ctx.visible = slot.visible.bound() ? &slot.visible : nullptr;
  ctx.knot_span = problem.knot_span;
  std::span<Eigen::Vector3d> qs(slot.q.data(), problem.n);
  slot.rounds = 0;
  optimize_feasible(slot, problem, ctx);
  slot.knot_span = ctx.knot_span;
  slot.spline.set_control_points(qs, ctx.knot_span);
  slot.safety = check_safety(slot.spline, 0.0, *problem.distance, ctx.obstacles, safety_);
  slot.rebounds = 0;
  rebound(slot, problem, ctx);
}

void SolvePool::run(int count, const SolveProblem& problem) {
  const auto one = [&](int k) {
    SolveSlot& s = slots_[static_cast<std::size_t>(k)];
    s.error = nullptr;
    try {
      run_one(s, problem);
    } catch (...) {
      s.error = std::current_exception();
    }
  };
  if (count == 2 && omp_get_max_threads() > 1) {
#pragma omp parallel num_threads(2)
    {
      // The team may have one thread (e.g. when step() is called inside the
      // caller's own parallel region): then it runs both.
      if (omp_get_num_threads() == 1) {
        one(0);
        one(1);
      } else {
        one(omp_get_thread_num());
      }
    }
  } else {
    for (int k = 0; k < count; ++k) one(k);
  }
  for (int k = 0; k < count; ++k) {
    if (slots_[static_cast<std::size_t>(k)].error) {
      std::rethrow_exception(slots_[static_cast<std::size_t>(k)].error);
    }
  }
}

}  // namespace spot::planner

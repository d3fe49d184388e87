// The planner's pure decisions (kernels/planner/acceptance.hpp).
#include "kernels/planner/acceptance.hpp"

#include <limits>

namespace spot::planner {

AcceptanceParams acceptance_params(const PlannerParams& p) {
  AcceptanceParams a;
  a.min_safe_horizon = p.min_safe_horizon;
  a.previous_progress_min = p.previous_progress_min;
  return a;
}

namespace {

// Whether keeping the previous trajectory still gets the UAV somewhere (not
// just holding at its end).
bool previous_moving(const PreviousSummary& prev, const AcceptanceParams& p) {
  return prev.safe && prev.remaining_progress > p.previous_progress_min;
}

// (O10) The candidate is safe for min_safe_horizon (longer than it takes to
// stop) but not over the whole checked span: when the alternative is to
// stand still, fly its safe prefix and replan. A planner that only accepts
// fully checked trajectories deadlocks where the way ahead is unknown but
// passes a tight spot (the occupancy is optimistic there; the next views
// decide).
bool partial_ok(const CandidateSummary& c, const AcceptanceParams& p) {
  return c.have && c.failure_time >= p.min_safe_horizon;
}

}  // namespace

bool needs_braking(const Alternatives& a, const AcceptanceParams& p) {
  return !(a.candidate.have && a.candidate.passed) && !previous_moving(a.previous, p) &&
         !partial_ok(a.candidate, p) && !a.previous.safe;
}

PlanStatus decide(const Alternatives& a, const AcceptanceParams& p) {
  const CandidateSummary& c = a.candidate;
  if (c.have && c.passed) return PlanStatus::replanned;
  if (previous_moving(a.previous, p)) return PlanStatus::kept_previous;
  if (partial_ok(c, p)) return PlanStatus::replanned_partial;
  if (a.previous.safe) return PlanStatus::kept_previous;
  // Neither is safe. Braking is the answer to a wall, not always to a moving
  // obstacle (standing still in front of an oncoming pedestrian is a
  // collision too): take the candidate instead when it is clear of the map
  // and keeps more distance from the predicted obstacles.
  if (c.have && c.static_clearance >= 0.0 && a.obstacles &&
      c.dynamic_clearance > a.braking_dynamic_clearance) {
    return PlanStatus::evasive;
  }
  return PlanStatus::braking;
}

bool previous_point_usable(double previous_distance, double uav_distance) {
  return previous_distance > 0.0 || !(uav_distance > 0.0);
}

bool take_warm(const SolveOutcome& cold, const SolveOutcome& warm) {
  return (warm.safe && !cold.safe) || (warm.safe == cold.safe && warm.cost < cold.cost);
}

bool take_rebound(double first_failure, double rebound_failure) {
  if (first_failure < 0.0) return false;
  return rebound_failure < 0.0 || rebound_failure > first_failure;
}

int choose_dodge(std::span<const SolveOutcome> sides, double first_clearance) {
  int best = -1;
  bool best_safe = false;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int k = 0; k < static_cast<int>(sides.size()); ++k) {
    const SolveOutcome& s = sides[k];
    if ((s.safe && (!best_safe || s.cost < best_cost)) ||
        (!s.safe && !best_safe && s.dynamic_clearance > first_clearance &&
         s.static_clearance >= 0.0 && s.cost < best_cost)) {
      best = k;
      best_safe = s.safe;
      best_cost = s.cost;
    }
  }
  return best;
}

}  // namespace spot::planner

// kernels/planner/acceptance.hpp — the planner's decisions as pure functions:
// which trajectory to fly after a replan (the five-way choice of PlanStatus),
// which of the cold and warm solves to take (O9), whether a rebound's
// result replaces its start (O5) and which dodge side (O8).
// No flight, no map: the tables in tests/planner/acceptance_test.cpp pin
// them. Internal to the planner (not installed).
#pragma once

#include <span>

#include "spot/planner.hpp"

namespace spot::planner {

// What the replan produced (have = false: no guide path, no solve).
struct CandidateSummary {
  bool have = false;
  bool passed = false;             // the whole checked span is safe
  double failure_time = -1.0;      // s, local time of the first failure (−1: passed)
  double static_clearance = 0.0;   // m, < 0: hits the inflated map
  double dynamic_clearance = 0.0;  // m, < 0: hits a predicted obstacle
};

// The trajectory being flown, checked from now.
struct PreviousSummary {
  bool safe = false;                // exists, not over, and passes the check from now
  double remaining_progress = 0.0;  // m, from the UAV to the trajectory's end (horizontal)
};

struct AcceptanceParams {
  double min_safe_horizon = 1.0;       // PlannerParams::min_safe_horizon, s (O10)
  double previous_progress_min = 0.3;  // PlannerParams::previous_progress_min, m
};
AcceptanceParams acceptance_params(const PlannerParams& params);

struct Alternatives {
  CandidateSummary candidate;
  PreviousSummary previous;
  bool obstacles = false;  // dynamic obstacles are tracked
  // The braking trajectory's dynamic clearance (m); only read when
  // needs_braking() (the planner computes it only then).
  double braking_dynamic_clearance = 0.0;
};

// In order: the candidate passed → replanned; the previous one is safe and
// still makes progress → kept_previous; the candidate is safe for
// min_safe_horizon (O10) → replanned_partial; the previous one is safe →
// kept_previous; neither: evasive when the candidate is clear of the map,
// obstacles are tracked and it keeps more distance from them than braking,
// else braking.
PlanStatus decide(const Alternatives& alternatives, const AcceptanceParams& params);

// Whether decide() reaches the last choice (evasive or braking), i.e. reads
// braking_dynamic_clearance.
bool needs_braking(const Alternatives& alternatives, const AcceptanceParams& params);

// Whether the previous trajectory's point at `now` may be started from
// (start_snap_distance) or the trajectory kept: not when that point is inside
// the inflated map (signed distance previous_distance <= 0, m) while the UAV
// is outside it (uav_distance > 0, m). The map grows over a trajectory as
// walls are seen, and the check's margin min(safety_margin, d(start) − 0.02)
// (docs/model.md O5) goes negative there, so the check alone would pass it;
// the measured state is used instead. NaN distances count as inside.
bool previous_point_usable(double previous_distance, double uav_distance);

// One solve's outcome, for the choices between solves.
struct SolveOutcome {
  bool safe = false;
  double cost = 0.0;               // J at the solution
  double static_clearance = 0.0;   // m
  double dynamic_clearance = 0.0;  // m
};

// (O9) Take the warm-started solve when it is safe and the cold one is not,
// or when both are equally safe and it costs less.
bool take_warm(const SolveOutcome& cold, const SolveOutcome& warm);

// (O5) Keep a rebound's result (failure times in s from the solution's
// start, −1: passed the check): when it passes and the first did not, or
// both fail and it fails later.
bool take_rebound(double first_failure, double rebound_failure);

// (O8) The dodge side to adopt (−1: none): the safe one with the lower
// cost; with none safe, the cheaper of those clear of the map that keep more
// distance from the obstacles than the first candidate (first_clearance).
int choose_dodge(std::span<const SolveOutcome> sides, double first_clearance);

}  // namespace spot::planner

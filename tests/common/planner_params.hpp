// The planner parameters of the closed-loop planner tests: the defaults on a
// smaller window (24 m: faster, the same behaviour in the tests' worlds),
// with neither wall-time budget binding and the thread count not adapted to
// the machine's load, so that a result depends on the inputs alone (never on
// the clock or on what else runs).
#pragma once

#include "spot/planner.hpp"

namespace spot::test {

inline PlannerParams deterministic_planner_params() {
  PlannerParams p;
  p.window_size = 24.0;
  p.optimizer.time_budget_s = 10.0;
  p.replan_budget = 100.0;
  p.adapt_threads_to_load = false;  // two threads means two, whatever the machine's load
  return p;
}

}  // namespace spot::test

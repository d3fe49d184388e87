// Drives spot::Planner from a user's own loop, without the simulator: a UAV
// flies down an L-shaped corridor and around a blind corner with a steerable
// depth camera (see docs/planner.md). Build: the `spot_planner_example`
// target; run: build/release/tools/spot_planner_example [--ego].
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <vector>

#include "spot/planner.hpp"
#include "tools/common/flight.hpp"

int main(int argc, char** argv) {
  const bool ego = argc > 1 && std::strcmp(argv[1], "--ego") == 0;
  // The world: corridor 3 m wide along +x, then left around the corner at
  // (6, 1.5); walls 3 m tall.
  spot::tools::BoxWorld world;
  world.boxes = {
      {-4, -2.0, 9.5, -1.5}, {-4, 1.5, 6.0, 2.0}, {9.0, -2.0, 9.5, 16}, {5.5, 1.5, 6.0, 16}};
  spot::PlannerParams params;  // paper Table I defaults: SPOT
  if (ego) {                   // the EGO-Planner-style baseline: no urgency, camera along the path
    params.optimizer.lambda_v = 0.0;
    params.camera_policy = spot::CameraPolicy::trajectory_ahead;
  }
  params.optimizer.time_budget_s = 0.05;  // generous: this example checks behaviour, not speed
  params.replan_budget = 0.5;
  spot::tools::FlightConfig cfg;
  cfg.start = {0, 0, 1.2};
  cfg.goal = {7.5, 12, 1.2};
  cfg.duration = 25;
  const spot::tools::FlightResult r = spot::tools::fly(world, params, cfg);
  std::vector<double> times = r.cycle_times;
  std::sort(times.begin(), times.end());
  const double median = times.empty() ? 0.0 : times[times.size() / 2];
  std::printf(
      "%s: %s after %.1f s, min clearance %.2f m, %d replans (%d kept previous, %d braking),\n"
      "      planner cycle median %.2f ms, max %.2f ms\n",
      ego ? "EGO " : "SPOT",
      r.reached_goal ? "reached the goal" : (r.collided ? "COLLIDED" : "timed out"),
      r.samples.back().time, r.min_clearance, r.replans, r.kept_previous, r.braking, median * 1e3,
      times.empty() ? 0.0 : times.back() * 1e3);
  return r.reached_goal ? 0 : 1;
}

// kernels/planner/stage_clock.hpp — the wall clock the planner's stages are
// timed (StageTimes) and budgeted (replan_budget) with. Internal.
#pragma once

#include <chrono>

namespace spot::planner {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Wall time left of `budget` seconds from `start` (<= 0: spent).
struct Budget {
  Clock::time_point start{};
  double seconds = 0.0;
  double left() const { return seconds - seconds_since(start); }
};

}  // namespace spot::planner

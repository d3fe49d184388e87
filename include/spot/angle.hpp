// spot/angle.hpp — the angle wrap the planner uses (header-only).
#pragma once

#include <cmath>

namespace spot {

// `a` wrapped to [−π, π): fmod(a + π, 2π) − π (the two additions round, so
// the result can differ from std::remainder(a, 2π) in the last bit, and π
// maps to −π where std::remainder keeps π).
inline double wrap_angle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a < 0) a += 2.0 * M_PI;
  return a - M_PI;
}

}  // namespace spot

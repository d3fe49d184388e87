// spot/angle.hpp — the one angle wrap of the library and its tools
// (header-only): the planner, the camera policy, the simulator and AASA.
#pragma once

#include <cmath>

namespace spot {

// `a` wrapped to [−π, π]: std::remainder(a, 2π), which is exact (IEEE
// remainder: no rounding), so an angle already in [−π, π] is returned
// unchanged and ±π stays ±π. (Until 2026-12 the planner used
// fmod(a + π, 2π) − π, whose two additions round — 0.1 became
// 0.10000000000000009 — while the simulator used std::remainder; one exact
// wrap replaced both.) Precondition: a finite (NaN in, NaN out).
inline double wrap_angle(double a) { return std::remainder(a, 2.0 * M_PI); }

}  // namespace spot

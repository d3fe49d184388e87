// Deterministic random numbers for the simulator: splitmix64 (Steele, Lea,
// Flood 2014), the same sequence on every platform and standard library
// (std:: distributions are implementation-defined). Used for the scenarios'
// jitter (scenario.cc) and the detection noise (trial.cc).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace spot::sim {

// splitmix64's output function (a bijective 64-bit mix).
inline std::uint64_t splitmix64_mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() { return splitmix64_mix(state_ += 0x9e3779b97f4a7c15ULL); }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1), top 53 bits
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal() {  // N(0, 1), Box–Muller
    const double u1 = std::max(uniform(), 1e-300), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::uint64_t state_;
};

}  // namespace spot::sim

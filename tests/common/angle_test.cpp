// spot::wrap_angle (include/spot/angle.hpp): exact, in [−π, π], a − 2πk.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "spot/angle.hpp"

namespace spot {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(WrapAngle, AnglesInRangeAreReturnedUnchanged) {
  // The fmod(a + π, 2π) − π form it replaced turned 0.1 into
  // 0.10000000000000009 and π into −π.
  for (double a : {0.0, 0.1, -0.1, 1.0, -2.5, 3.0, kPi, -kPi, 1e-300, -1e-300}) {
    EXPECT_EQ(wrap_angle(a), a) << a;
  }
}

TEST(WrapAngle, ResultIsInRangeAndDiffersByWholeTurns) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  for (int k = 0; k < 10000; ++k) {
    const double a = u(rng);
    const double w = wrap_angle(a);
    ASSERT_LE(std::abs(w), kPi) << a;
    const double turns = (a - w) / (2.0 * kPi);
    ASSERT_NEAR(turns, std::round(turns), 1e-12) << a;
    ASSERT_EQ(wrap_angle(w), w) << a;  // idempotent
  }
  EXPECT_NEAR(wrap_angle(2.0 * kPi + 0.25), 0.25, 1e-15);
  EXPECT_NEAR(wrap_angle(-2.0 * kPi - 0.25), -0.25, 1e-15);
  EXPECT_NEAR(std::abs(wrap_angle(3.0 * kPi)), kPi, 1e-15);
}

TEST(WrapAngle, NanStaysNan) { EXPECT_TRUE(std::isnan(wrap_angle(std::nan("")))); }

}  // namespace
}  // namespace spot

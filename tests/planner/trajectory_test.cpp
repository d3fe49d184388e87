// Tests for the uniform cubic B-spline (T1) and its xy sampling.
#include "spot/trajectory.hpp"

#include <gtest/gtest.h>

#include "tests/common/targets.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "spot/error.hpp"

namespace spot {
namespace {

std::vector<Eigen::Vector3d> random_points(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::vector<Eigen::Vector3d> q(n);
  for (auto& p : q) p = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return q;
}

void expect_near(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol,
                 const std::string& what) {
  EXPECT_LE((a - b).norm(), tol) << what << ": " << a.transpose() << " vs " << b.transpose();
}

// Expects `fn` to throw InvalidArgument whose message contains `field`.
using test::expect_throws_naming;

TEST(UniformBSpline, CollinearEquallySpacedPointsMoveLinearly) {
  const Eigen::Vector3d start(1.0, -2.0, 0.5), step(0.2, 0.1, -0.05);
  const double ts = 0.25;
  std::vector<Eigen::Vector3d> q;
  for (int k = 0; k < 9; ++k) q.push_back(start + k * step);
  const UniformBSpline s(q, ts);
  EXPECT_DOUBLE_EQ(s.duration(), 6 * ts);
  const Eigen::Vector3d v = step / ts;
  for (double t = 0.0; t <= s.duration(); t += 0.0371) {
    // p(t) = Q_1 + t·v: the spline starts at the mean (Q0 + 4Q1 + Q2)/6 = Q1.
    expect_near(s.position(t), start + step + t * v, 1e-12, "position");
    expect_near(s.velocity(t), v, 1e-12, "velocity");
    expect_near(s.acceleration(t), Eigen::Vector3d::Zero(), 1e-11, "acceleration");
    expect_near(s.jerk(t), Eigen::Vector3d::Zero(), 1e-9, "jerk");
  }
}

TEST(UniformBSpline, DurationIsSegmentsTimesKnotSpan) {
  for (int n : {4, 5, 20}) {
    const UniformBSpline s(random_points(n, 1u), 0.3);
    EXPECT_DOUBLE_EQ(s.duration(), (n - 3) * 0.3) << n;
    EXPECT_EQ(s.size(), n);
    EXPECT_DOUBLE_EQ(s.knot_span(), 0.3);
  }
}

TEST(UniformBSpline, KnownValuesAtKnots) {
  // At knot k the spline is (Q_k + 4 Q_{k+1} + Q_{k+2}) / 6, its velocity
  // (Q_{k+2} − Q_k) / (2 ts), its acceleration (Q_k − 2 Q_{k+1} + Q_{k+2}) / ts².
  const auto q = random_points(8, 2u);
  const double ts = 0.4;
  const UniformBSpline s(q, ts);
  for (int k = 0; k <= 5; ++k) {
    const double t = k * ts;
    expect_near(s.position(t), (q[k] + 4 * q[k + 1] + q[k + 2]) / 6, 1e-12, "position");
    expect_near(s.velocity(t), (q[k + 2] - q[k]) / (2 * ts), 1e-12, "velocity");
    expect_near(s.acceleration(t), (q[k] - 2 * q[k + 1] + q[k + 2]) / (ts * ts), 1e-11,
                "acceleration");
  }
}

TEST(UniformBSpline, C2ContinuousAcrossKnots) {
  const auto q = random_points(10, 3u);
  const double ts = 0.5;
  const UniformBSpline s(q, ts);
  const double e = 1e-9;
  for (int k = 1; k < s.size() - 3; ++k) {
    const double t = k * ts;
    expect_near(s.position(t - e), s.position(t + e), 1e-7, "position");
    expect_near(s.velocity(t - e), s.velocity(t + e), 1e-7, "velocity");
    expect_near(s.acceleration(t - e), s.acceleration(t + e), 1e-6, "acceleration");
    // The jerk is piecewise constant and does jump in general.
  }
}

TEST(UniformBSpline, DerivativesMatchCentralDifferences) {
  const auto q = random_points(12, 4u);
  const double ts = 0.35;
  const UniformBSpline s(q, ts);
  const double h = 1e-5;
  std::mt19937 rng(5u);
  std::uniform_real_distribution<double> ut(h, s.duration() - h);
  for (int n = 0; n < 200; ++n) {
    double t = ut(rng);
    // Keep the stencil inside one segment for the jerk (piecewise constant).
    const double u = t / ts - std::floor(t / ts);
    if (u < 1e-3 || u > 1 - 1e-3) continue;
    // Returns a Vector3d, not an Eigen expression over destroyed temporaries.
    const auto fd = [&](auto f) -> Eigen::Vector3d { return (f(t + h) - f(t - h)) / (2 * h); };
    expect_near(s.velocity(t), fd([&](double x) { return s.position(x); }),
                1e-8 * (1 + s.velocity(t).norm()), "velocity vs FD(position)");
    expect_near(s.acceleration(t), fd([&](double x) { return s.velocity(x); }),
                1e-7 * (1 + s.acceleration(t).norm()), "acceleration vs FD(velocity)");
    expect_near(s.jerk(t), fd([&](double x) { return s.acceleration(x); }),
                1e-6 * (1 + s.jerk(t).norm()), "jerk vs FD(acceleration)");
  }
}

TEST(UniformBSpline, ClampsOutsideTheDuration) {
  const auto q = random_points(7, 6u);
  const UniformBSpline s(q, 0.2);
  const double T = s.duration();
  for (double t : {-1.0, -1e-12, -std::numeric_limits<double>::infinity()}) {
    expect_near(s.position(t), s.position(0.0), 0.0, "position before 0");
    expect_near(s.velocity(t), s.velocity(0.0), 0.0, "velocity before 0");
  }
  for (double t : {T + 1e-12, T + 5.0, std::numeric_limits<double>::infinity()}) {
    expect_near(s.position(t), s.position(T), 0.0, "position after T");
    expect_near(s.acceleration(t), s.acceleration(T), 0.0, "acceleration after T");
  }
  // The end point is the last segment at u = 1.
  expect_near(s.position(T), (q[4] + 4 * q[5] + q[6]) / 6, 1e-12, "end point");
}

TEST(UniformBSpline, BadInputThrowsNamingTheField) {
  const auto q = random_points(4, 7u);
  expect_throws_naming([&] { UniformBSpline(random_points(3, 1u), 0.1); }, "control_points");
  expect_throws_naming([&] { UniformBSpline(q, 0.0); }, "knot_span");
  expect_throws_naming([&] { UniformBSpline(q, -0.1); }, "knot_span");
  expect_throws_naming([&] { UniformBSpline(q, std::nan("")); }, "knot_span");
  expect_throws_naming([&] { UniformBSpline(q, std::numeric_limits<double>::infinity()); },
                       "knot_span");
  auto bad = q;
  bad[2].y() = std::nan("");
  expect_throws_naming([&] { UniformBSpline(bad, 0.1); }, "control_points[2]");
  bad[2].y() = std::numeric_limits<double>::infinity();
  expect_throws_naming([&] { UniformBSpline(bad, 0.1); }, "control_points[2]");

  // set_control_points: same rules, and a failed call leaves the spline intact.
  UniformBSpline s(q, 0.1);
  expect_throws_naming([&] { s.set_control_points(bad, 0.1); }, "control_points[2]");
  EXPECT_EQ(s.size(), 4);
  EXPECT_TRUE(s.control_points()[2].allFinite());

  // Evaluating an empty spline or at a NaN time throws instead of reading
  // out of bounds.
  const UniformBSpline empty;
  EXPECT_THROW(empty.position(0.0), InvalidArgument);
  expect_throws_naming([&] { s.position(std::nan("")); }, "t");
  expect_throws_naming([&] { s.velocity(std::nan("")); }, "t");
}

TEST(UniformBSpline, SetControlPointsReplaces) {
  UniformBSpline s(random_points(5, 8u), 0.1);
  const auto q = random_points(9, 9u);
  s.set_control_points(q, 0.3);
  EXPECT_EQ(s.size(), 9);
  EXPECT_DOUBLE_EQ(s.duration(), 6 * 0.3);
  expect_near(s.position(0.0), (q[0] + 4 * q[1] + q[2]) / 6, 1e-12, "start");
}

TEST(SampleXy, MatchesPositionAndVelocity) {
  const UniformBSpline s(random_points(11, 10u), 0.25);
  std::vector<double> times = {0.7, 0.0, s.duration(), 1.3, -0.5, s.duration() + 1, 0.25};
  TrajectorySamples out;
  sample_xy(s, times, out);
  ASSERT_EQ(out.size(), times.size());
  for (std::size_t k = 0; k < times.size(); ++k) {
    const Eigen::Vector3d p = s.position(times[k]), v = s.velocity(times[k]);
    EXPECT_EQ(out.t[k], times[k]);
    EXPECT_EQ(out.x[k], p.x());
    EXPECT_EQ(out.y[k], p.y());
    EXPECT_EQ(out.vx[k], v.x());
    EXPECT_EQ(out.vy[k], v.y());
  }
  // Fewer times shrink the output.
  sample_xy(s, std::span<const double>(times).first(2), out);
  EXPECT_EQ(out.size(), 2u);
  sample_xy(s, {}, out);
  EXPECT_EQ(out.size(), 0u);
}

TEST(SampleXy, BadInputThrows) {
  const UniformBSpline s(random_points(4, 11u), 0.25);
  TrajectorySamples out;
  std::vector<double> times = {0.1, std::nan("")};
  expect_throws_naming([&] { sample_xy(s, times, out); }, "times[1]");
  times[1] = std::numeric_limits<double>::infinity();
  expect_throws_naming([&] { sample_xy(s, times, out); }, "times[1]");
  EXPECT_THROW(sample_xy(UniformBSpline(), std::vector<double>{0.0}, out), InvalidArgument);
}

}  // namespace
}  // namespace spot

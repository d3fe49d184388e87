// Tests of U_r (include/spot/recognized_urgency.hpp): the SUNDIALS value
// against the long-double Gauss–Kronrod reference on named scenes and random
// ones, properties (non-negative, translation invariant, linear in λ_r),
// validation messages, determinism, reuse of the solver memory and no heap
// allocation after warm-up.
#include "spot/recognized_urgency.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "common/allocation_counter.hpp"
#include "spot/error.hpp"

// Counting malloc/calloc/realloc (SUNDIALS is C and allocates with malloc,
// which the operator new counter above does not see). glibc only; under
// AddressSanitizer or ThreadSanitizer, which own malloc, only operator new
// is counted.
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && !defined(SPOT_TEST_THREAD_SANITIZER)
#define SPOT_TEST_COUNT_MALLOC 1
namespace {
bool g_count_malloc = false;
long g_mallocs = 0;
}  // namespace
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) {
  if (g_count_malloc) ++g_mallocs;
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  if (g_count_malloc) ++g_mallocs;
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  if (g_count_malloc) ++g_mallocs;
  return __libc_realloc(p, n);
}
}
#endif

namespace spot {
namespace {

// Accuracy the tests hold the SUNDIALS value to (the kernel's documented
// tolerance): relative 1e-4 of the reference plus 1e-12 absolute.
constexpr double kRelTol = 1e-4;
constexpr double kAbsTol = 1e-12;

// Straight flight from (x0, y0) at (vx, vy): equally spaced collinear
// control points give τ(t) = (x0 + vx t, y0 + vy t) exactly (T1).
UniformBSpline straight(double vx, double vy, double x0 = 0, double y0 = 0, double knot_span = 0.25,
                        int points = 15) {
  std::vector<Eigen::Vector3d> q;
  for (int i = 0; i < points; ++i) {
    q.emplace_back(x0 + (i - 1) * vx * knot_span, y0 + (i - 1) * vy * knot_span, 1.5);
  }
  return UniformBSpline(q, knot_span);
}

// A curved 20-point trajectory (3.4 s) with jerk jumps at every knot.
UniformBSpline curved(unsigned seed, double speed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<Eigen::Vector3d> q;
  double x = 0, y = 0, heading = 2 * u(rng);
  for (int i = 0; i < 20; ++i) {
    q.emplace_back(x, y, 1.5);
    heading += 0.6 * u(rng);
    x += speed * 0.2 * std::cos(heading);
    y += speed * 0.2 * std::sin(heading);
  }
  return UniformBSpline(q, 0.2);
}

RecognizedObstacle obstacle(double x, double y, double vx, double vy, double cov, double age) {
  RecognizedObstacle o;
  o.x = x;
  o.y = y;
  o.vx = vx;
  o.vy = vy;
  o.cov_xx = cov;
  o.cov_yy = cov;
  o.cov_xy = 0;
  o.age_s = age;
  return o;
}

// UAV along +x at 2 m/s, pedestrian crossing at 1.2 m/s; they meet at
// (3, 0) at t = 1.5 s. P_o = 0.01 I, just observed.
RecognizedObstacle crossing_pedestrian() { return obstacle(3.0, -1.8, 0.0, 1.2, 0.01, 0.0); }

void expect_matches_reference(RecognizedUrgency& urgency, const UniformBSpline& trajectory,
                              const RecognizedObstacle& o,
                              const RecognizedUrgencyParams& params = {}) {
  const double ref = recognized_urgency_reference(trajectory, o, params);
  const double value = urgency.evaluate(trajectory, o, params);
  ASSERT_TRUE(std::isfinite(value));
  EXPECT_GE(value, 0.0);
  EXPECT_GE(ref, 0.0);
  EXPECT_NEAR(value, ref, kRelTol * ref + kAbsTol) << "relative error " << (value - ref) / ref;
  EXPECT_EQ(urgency.last_stats().fallbacks, 0);
}

TEST(RecognizedUrgency, CrossingPedestrianMatchesReference) {
  RecognizedUrgency urgency;
  const UniformBSpline trajectory = straight(2.0, 0.0);
  const RecognizedObstacle o = crossing_pedestrian();
  const double ref = recognized_urgency_reference(trajectory, o);
  EXPECT_GT(ref, 1.0);  // a real threat: U_r of order λ_r
  expect_matches_reference(urgency, trajectory, o);
  EXPECT_GT(urgency.last_stats().steps, 0);
  EXPECT_GT(urgency.last_stats().rhs_evaluations, urgency.last_stats().steps);
}

TEST(RecognizedUrgency, FarObstacleIsTinyButNonNegative) {
  RecognizedUrgency urgency;
  const UniformBSpline trajectory = straight(2.0, 0.0);
  const RecognizedObstacle o = obstacle(60.0, 60.0, 0.0, 0.0, 0.01, 0.0);
  const double ref = recognized_urgency_reference(trajectory, o);
  const double value = urgency.evaluate(trajectory, o);
  EXPECT_TRUE(std::isfinite(value));
  EXPECT_GE(value, 0.0);
  EXPECT_LT(ref, 1e-20);
  EXPECT_NEAR(value, ref, kAbsTol);
}

TEST(RecognizedUrgency, JustObservedHeadOn) {
  RecognizedUrgency urgency;
  expect_matches_reference(urgency, straight(2.0, 0.0), obstacle(6.0, 0.5, -1.0, 0.0, 0.01, 0.0));
}

TEST(RecognizedUrgency, LongUnseen) {
  RecognizedUrgency urgency;
  const RecognizedObstacle o = obstacle(4.0, 2.0, 0.0, -0.5, 0.04, 5.0);
  expect_matches_reference(urgency, straight(2.0, 0.0), o);
  // Not seen for 5 s, the obstacle is smeared over ~ √(½σ_a)·5 s = 11 m.
  EXPECT_LT(recognized_urgency_reference(straight(2.0, 0.0), o), 0.1);
}

TEST(RecognizedUrgency, StationaryObstacleOnThePath) {
  RecognizedUrgency urgency;
  expect_matches_reference(urgency, straight(2.0, 0.0), obstacle(4.0, 0.0, 0.0, 0.0, 0.04, 0.5));
}

TEST(RecognizedUrgency, HoveringUav) {
  RecognizedUrgency urgency;
  const UniformBSpline hover = straight(0.0, 0.0, 1.0, 2.0);
  expect_matches_reference(urgency, hover, obstacle(3.0, 3.0, -0.5, -0.2, 0.01, 0.0));
  // An obstacle walking straight through the hovering UAV (exact crossing).
  expect_matches_reference(urgency, hover, obstacle(2.5, 2.0, -1.0, 0.0, 0.01, 0.0));
  // Nothing moves at all: ė ≡ 0, so J_acc = −4‖e‖/s³.
  expect_matches_reference(urgency, hover, obstacle(1.5, 2.0, 0.0, 0.0, 0.01, 0.0));
}

TEST(RecognizedUrgency, ObstacleAtTheUavWithNoRelativeMotion) {
  // e ≡ 0 and ė ≡ 0: the |J_acc| limit (2/s²)‖ė‖ is 0, so U_r = 0 up to the
  // rounding of τ̇ (the basis weights of T1 sum to 1 only up to rounding).
  RecognizedUrgency urgency;
  const UniformBSpline hover = straight(0.0, 0.0, 1.0, 2.0);
  const RecognizedObstacle o = obstacle(1.0, 2.0, 0.0, 0.0, 0.01, 0.0);
  const double value = urgency.evaluate(hover, o);
  EXPECT_GE(value, 0.0);
  EXPECT_LE(value, kAbsTol);
  EXPECT_LE(recognized_urgency_reference(hover, o), kAbsTol);
}

TEST(RecognizedUrgency, NearMissesAndCrossingsAtManyDistances) {
  RecognizedUrgency urgency;
  const UniformBSpline trajectory = straight(2.0, 0.0);
  for (double miss : {0.0, 1e-6, 1e-3, 1e-2, 0.05, 0.2, 0.5, 1.0, 3.0}) {
    SCOPED_TRACE("miss distance " + std::to_string(miss));
    expect_matches_reference(urgency, trajectory, obstacle(3.0, -1.8 + miss, 0.0, 1.2, 0.01, 0.0));
  }
}

TEST(RecognizedUrgency, AnisotropicAndSingularCovariance) {
  RecognizedUrgency urgency;
  RecognizedObstacle o = crossing_pedestrian();
  o.cov_xx = 0.09;
  o.cov_yy = 0.01;
  o.cov_xy = 0.02;
  expect_matches_reference(urgency, straight(2.0, 0.0), o);
  o.cov_xx = o.cov_yy = o.cov_xy = 0.0;  // a Dirac now, Σ(t) = ½σ_a s² I
  expect_matches_reference(urgency, straight(2.0, 0.0), o);
}

TEST(RecognizedUrgency, RandomCurvedScenesMatchReference) {
  RecognizedUrgency urgency;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int scene = 0; scene < 24; ++scene) {
    SCOPED_TRACE("scene " + std::to_string(scene));
    const UniformBSpline trajectory = curved(100 + scene, 0.5 + 3.5 * u(rng));
    // Aim the obstacle at the trajectory point at t_meet, off by `miss`.
    const double t_meet = 0.2 + 2.8 * u(rng);
    const Eigen::Vector3d meet = trajectory.position(t_meet);
    const double speed = 3 * u(rng), heading = 6.283 * u(rng);
    const double miss = scene % 3 == 0 ? 0.0 : std::pow(10.0, -3 + 3.5 * u(rng));
    RecognizedObstacle o;
    o.vx = speed * std::cos(heading);
    o.vy = speed * std::sin(heading);
    o.x = meet.x() - o.vx * t_meet - miss * std::sin(heading);
    o.y = meet.y() - o.vy * t_meet + miss * std::cos(heading);
    const double cov = std::pow(10.0, -4 + 3 * u(rng));
    o.cov_xx = cov * (0.5 + u(rng));
    o.cov_yy = cov * (0.5 + u(rng));
    o.cov_xy = 0.4 * std::sqrt(o.cov_xx * o.cov_yy) * (u(rng) - 0.5);
    o.age_s = scene % 2 == 0 ? 0.0 : 5 * u(rng);
    expect_matches_reference(urgency, trajectory, o);
  }
}

TEST(RecognizedUrgency, ExtremeSpeedFallsBackToTheReference) {
  // v_rel = 2e4 m/s makes the step limit (U7) ~10 µs: beyond the step budget,
  // so the value comes from the reference quadrature.
  RecognizedUrgency urgency;
  const UniformBSpline trajectory = straight(2.0, 0.0);
  const RecognizedObstacle o = obstacle(-3e4, 0.3, 2e4, 0.0, 0.01, 0.0);
  const double value = urgency.evaluate(trajectory, o);
  EXPECT_EQ(urgency.last_stats().fallbacks, 1);
  EXPECT_EQ(value, recognized_urgency_reference(trajectory, o));
  EXPECT_GE(value, 0.0);
}

TEST(RecognizedUrgency, DiscountAndShortHorizon) {
  RecognizedUrgency urgency;
  const UniformBSpline trajectory = straight(2.0, 0.0);
  RecognizedUrgencyParams params;
  params.discount_time = 1.0;
  expect_matches_reference(urgency, trajectory, crossing_pedestrian(), params);
  EXPECT_LT(urgency.evaluate(trajectory, crossing_pedestrian(), params),
            urgency.evaluate(trajectory, crossing_pedestrian()));
  params = {};
  params.horizon_s = 1.0;
  expect_matches_reference(urgency, trajectory, crossing_pedestrian(), params);
  // The horizon is capped by the trajectory's duration (here 1.5 s).
  const UniformBSpline short_trajectory = straight(2.0, 0.0, 0.0, 0.0, 0.25, 9);
  params.horizon_s = 3.0;
  RecognizedUrgencyParams capped;
  capped.horizon_s = 1.5;
  EXPECT_EQ(urgency.evaluate(short_trajectory, crossing_pedestrian(), params),
            urgency.evaluate(short_trajectory, crossing_pedestrian(), capped));
}

TEST(RecognizedUrgency, InvariantUnderTranslation) {
  RecognizedUrgency urgency;
  const UniformBSpline trajectory = curved(7, 2.5);
  RecognizedObstacle o = obstacle(2.0, 0.6, 0.3, -0.4, 0.02, 0.3);
  const double base = urgency.evaluate(trajectory, o);
  const double base_ref = recognized_urgency_reference(trajectory, o);
  std::vector<Eigen::Vector3d> moved = trajectory.control_points();
  for (auto& q : moved) q += Eigen::Vector3d(100.0, -50.0, 3.0);
  const UniformBSpline moved_trajectory(moved, trajectory.knot_span());
  o.x += 100.0;
  o.y -= 50.0;
  EXPECT_NEAR(urgency.evaluate(moved_trajectory, o), base, 1e-6 * base);
  EXPECT_NEAR(recognized_urgency_reference(moved_trajectory, o), base_ref, 1e-9 * base_ref);
}

TEST(RecognizedUrgency, LinearInLambda) {
  RecognizedUrgency urgency;
  const UniformBSpline trajectory = straight(2.0, 0.0);
  RecognizedUrgencyParams params;
  const double u6 = urgency.evaluate(trajectory, crossing_pedestrian(), params);
  const double r6 = recognized_urgency_reference(trajectory, crossing_pedestrian(), params);
  params.lambda_r = 15.0;
  EXPECT_NEAR(urgency.evaluate(trajectory, crossing_pedestrian(), params), 2.5 * u6, 1e-9 * u6);
  EXPECT_NEAR(recognized_urgency_reference(trajectory, crossing_pedestrian(), params), 2.5 * r6,
              1e-12 * r6);
  params.lambda_r = 0.0;
  EXPECT_EQ(urgency.evaluate(trajectory, crossing_pedestrian(), params), 0.0);
}

TEST(RecognizedUrgency, CloserAndFresherObstaclesAreMoreUrgent) {
  RecognizedUrgency urgency;
  const UniformBSpline trajectory = straight(2.0, 0.0);
  const double on_path = urgency.evaluate(trajectory, obstacle(4.0, 0.0, 0.0, 0.0, 0.01, 0.0));
  const double aside = urgency.evaluate(trajectory, obstacle(4.0, 3.0, 0.0, 0.0, 0.01, 0.0));
  const double stale = urgency.evaluate(trajectory, obstacle(4.0, 0.0, 0.0, 0.0, 0.01, 4.0));
  EXPECT_GT(on_path, 2 * aside);
  EXPECT_GT(on_path, stale);
}

TEST(RecognizedUrgency, BatchEqualsSingleEvaluations) {
  RecognizedUrgency urgency;
  const UniformBSpline trajectory = curved(3, 2.0);
  const std::vector<RecognizedObstacle> obstacles = {crossing_pedestrian(),
                                                     obstacle(2.0, 1.0, 0.0, -0.5, 0.02, 1.0),
                                                     obstacle(40.0, 0.0, 0.0, 0.0, 0.01, 0.0)};
  std::vector<double> out(obstacles.size(), -1.0);
  urgency.evaluate(trajectory, obstacles, {}, out);
  const long steps = urgency.last_stats().steps;
  long single_steps = 0;
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    EXPECT_EQ(out[k], urgency.evaluate(trajectory, obstacles[k]));
    single_steps += urgency.last_stats().steps;
  }
  EXPECT_EQ(steps, single_steps);  // stats sum over the batch
  urgency.evaluate(trajectory, std::span<const RecognizedObstacle>{}, {}, std::span<double>{});
  EXPECT_EQ(urgency.last_stats().steps, 0);
}

TEST(RecognizedUrgency, DeterministicAndReuseDoesNotChangeResults) {
  const UniformBSpline trajectory = curved(5, 3.0);
  const RecognizedObstacle o = obstacle(2.5, 0.2, 0.4, 0.1, 0.01, 0.0);
  RecognizedUrgency reused;
  const void* memory = reused.solver_memory();
  ASSERT_NE(memory, nullptr);
  const double first = reused.evaluate(trajectory, o);
  // Other work in between: different trajectories, obstacles and parameters.
  RecognizedUrgencyParams other;
  other.rtol = 1e-8;
  other.lambda_r = 2.0;
  reused.evaluate(straight(2.0, 0.0), crossing_pedestrian(), other);
  reused.evaluate(curved(9, 1.0), obstacle(1.0, 1.0, 1.0, 1.0, 0.1, 2.0));
  EXPECT_EQ(reused.evaluate(trajectory, o), first);
  EXPECT_EQ(reused.solver_memory(), memory);
  RecognizedUrgency fresh;
  EXPECT_EQ(fresh.evaluate(trajectory, o), first);
  // Moving keeps the solver memory.
  RecognizedUrgency moved = std::move(reused);
  EXPECT_EQ(moved.solver_memory(), memory);
  EXPECT_EQ(moved.evaluate(trajectory, o), first);
}

TEST(RecognizedUrgency, NoHeapAllocationAfterWarmUp) {
  RecognizedUrgency urgency;
  const UniformBSpline trajectory = curved(5, 3.0);
  const std::vector<RecognizedObstacle> obstacles = {
      crossing_pedestrian(), obstacle(2.0, 1.0, 0.0, -0.5, 0.02, 1.0),
      obstacle(2.5, 0.2, 0.4, 0.1, 0.01, 0.0), obstacle(40.0, 0.0, 0.0, 0.0, 0.01, 0.0)};
  std::vector<double> out(obstacles.size());
  urgency.evaluate(trajectory, obstacles, {}, out);  // warm-up
  const long before = test::allocation_count();
#ifdef SPOT_TEST_COUNT_MALLOC
  g_mallocs = 0;
  g_count_malloc = true;
#endif
  for (int repeat = 0; repeat < 3; ++repeat) {
    urgency.evaluate(trajectory, obstacles, {}, out);
    for (const RecognizedObstacle& o : obstacles) out[0] = urgency.evaluate(trajectory, o);
  }
#ifdef SPOT_TEST_COUNT_MALLOC
  g_count_malloc = false;
  EXPECT_EQ(g_mallocs, 0) << "malloc/calloc/realloc calls after warm-up";
#endif
  EXPECT_EQ(test::allocation_count(), before) << "operator new calls after warm-up";
}

// --- bad inputs ------------------------------------------------------------

template <typename F>
void expect_invalid(F&& f, const std::string& field) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected one naming " << field;
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos)
        << "message '" << e.what() << "' does not name " << field;
  }
}

// Checks both the SUNDIALS and the reference entry point.
template <typename Mutate>
void expect_bad_obstacle(Mutate&& mutate, const std::string& field) {
  RecognizedUrgency urgency;
  RecognizedObstacle o = crossing_pedestrian();
  mutate(o);
  const UniformBSpline trajectory = straight(2.0, 0.0);
  expect_invalid([&] { urgency.evaluate(trajectory, o); }, field);
  expect_invalid([&] { recognized_urgency_reference(trajectory, o); }, field);
}

TEST(RecognizedUrgencyValidation, BadObstacleNamesTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  expect_bad_obstacle([&](RecognizedObstacle& o) { o.x = nan; }, "obstacles[0].x");
  expect_bad_obstacle([&](RecognizedObstacle& o) { o.y = inf; }, "obstacles[0].y");
  expect_bad_obstacle([&](RecognizedObstacle& o) { o.vx = nan; }, "obstacles[0].vx");
  expect_bad_obstacle([&](RecognizedObstacle& o) { o.vy = -inf; }, "obstacles[0].vy");
  expect_bad_obstacle([&](RecognizedObstacle& o) { o.age_s = -0.1; }, "obstacles[0].age_s");
  expect_bad_obstacle([&](RecognizedObstacle& o) { o.age_s = nan; }, "obstacles[0].age_s");
  expect_bad_obstacle([&](RecognizedObstacle& o) { o.cov_xx = -1e-3; }, "obstacles[0].cov_xx");
  expect_bad_obstacle([&](RecognizedObstacle& o) { o.cov_yy = nan; }, "obstacles[0].cov_yy");
  expect_bad_obstacle([&](RecognizedObstacle& o) { o.cov_xy = 0.02; }, "obstacles[0].cov_xy");
}

TEST(RecognizedUrgencyValidation, BatchNamesTheObstacleAndLeavesOutUntouched) {
  RecognizedUrgency urgency;
  std::vector<RecognizedObstacle> obstacles(4, crossing_pedestrian());
  obstacles[2].vx = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> out(4, -1.0);
  expect_invalid([&] { urgency.evaluate(straight(2.0, 0.0), obstacles, {}, out); },
                 "obstacles[2].vx");
  for (double v : out) EXPECT_EQ(v, -1.0);
  obstacles[2] = crossing_pedestrian();
  std::vector<double> short_out(3);
  expect_invalid([&] { urgency.evaluate(straight(2.0, 0.0), obstacles, {}, short_out); }, "out");
}

TEST(RecognizedUrgencyValidation, BadTrajectoryAndHorizon) {
  RecognizedUrgency urgency;
  const RecognizedObstacle o = crossing_pedestrian();
  const UniformBSpline empty;
  expect_invalid([&] { urgency.evaluate(empty, o); }, "trajectory");
  expect_invalid([&] { recognized_urgency_reference(empty, o); }, "trajectory");
  // Duration 1·0.05 s <= t_min.
  const UniformBSpline too_short = straight(2.0, 0.0, 0.0, 0.0, 0.05, 4);
  expect_invalid([&] { urgency.evaluate(too_short, o); }, "trajectory.duration");
  expect_invalid([&] { recognized_urgency_reference(too_short, o); }, "trajectory.duration");
  RecognizedUrgencyParams params;
  params.horizon_s = 0.1;  // T = t_min
  expect_invalid([&] { urgency.evaluate(straight(2.0, 0.0), o, params); },
                 "RecognizedUrgencyParams.horizon_s");
  expect_invalid([&] { recognized_urgency_reference(straight(2.0, 0.0), o, params); },
                 "RecognizedUrgencyParams.horizon_s");
}

TEST(RecognizedUrgencyValidation, BadParamsNameTheField) {
  const auto bad = [](auto mutate, const std::string& field) {
    RecognizedUrgencyParams params;
    mutate(params);
    expect_invalid([&] { params.validate(); }, "RecognizedUrgencyParams." + field);
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  bad([](RecognizedUrgencyParams& p) { p.sigma_a = 0; }, "sigma_a");
  bad([](RecognizedUrgencyParams& p) { p.lambda_r = -1; }, "lambda_r");
  bad([&](RecognizedUrgencyParams& p) { p.lambda_r = nan; }, "lambda_r");
  bad([](RecognizedUrgencyParams& p) { p.discount_time = -1; }, "discount_time");
  bad([](RecognizedUrgencyParams& p) { p.t_min = 0; }, "t_min");
  bad([](RecognizedUrgencyParams& p) { p.horizon_s = 0.05; }, "horizon_s");
  bad([&](RecognizedUrgencyParams& p) { p.horizon_s = nan; }, "horizon_s");
  bad([](RecognizedUrgencyParams& p) { p.rtol = 0; }, "rtol");
  bad([](RecognizedUrgencyParams& p) { p.rtol = 0.1; }, "rtol");
  bad([](RecognizedUrgencyParams& p) { p.atol = 0; }, "atol");
  bad([](RecognizedUrgencyParams& p) { p.peak_fraction = 0; }, "peak_fraction");
  bad([](RecognizedUrgencyParams& p) { p.peak_fraction = 5; }, "peak_fraction");
  bad([](RecognizedUrgencyParams& p) { p.max_step = -1; }, "max_step");
  EXPECT_NO_THROW(RecognizedUrgencyParams{}.validate());
}

}  // namespace
}  // namespace spot

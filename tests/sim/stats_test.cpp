// Statistics of tools/sim/stats.hpp against values computed independently:
// Wilson intervals, exact sign / McNemar p-values and Newcombe's paired
// interval from formulas in Python/SciPy (quoted where used), the published
// Newcombe example of Fagerland et al.; the bootstraps by their properties
// (determinism, NaN handling, degenerate samples, width ≈ 2·1.96·sd/√n).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "spot/error.hpp"
#include "tools/sim/rng.hpp"
#include "tools/sim/stats.hpp"

namespace spot::sim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Reference Wilson limits: Python, the textbook formula
// (p + z²/2n ± z√(p(1−p)/n + z²/4n²))/(1 + z²/n) with
// z = scipy.stats.norm.ppf(0.975) = 1.959963984540054.
TEST(WilsonInterval, MatchesIndependentValues) {
  struct Case {
    int s, n;
    double lo, hi;
  };
  const Case cases[] = {
      {8, 10, 0.49016247153664183, 0.94331784854562473},
      {0, 10, 0.0, 0.2775327998628892},
      {10, 10, 0.72246720013711074, 1.0},
      // Quoted (not re-checked against the paper) as Newcombe (1998, Stat. Med.
      // 17:857) Table I: 81/263 → 0.2553 to 0.3662.
      {81, 263, 0.25528851987827422, 0.36620957698280004},
      {15, 148, 0.062386399530736297, 0.16048724172330803},
      {1, 29, 0.0061132142927626532, 0.17175521879320288},
  };
  for (const Case& c : cases) {
    const Interval w = wilson_interval(c.s, c.n);
    EXPECT_NEAR(w.lo, c.lo, 1e-12) << c.s << "/" << c.n;
    EXPECT_NEAR(w.hi, c.hi, 1e-12) << c.s << "/" << c.n;
  }
  // The rounded published values.
  const Interval w = wilson_interval(81, 263);
  EXPECT_NEAR(w.lo, 0.2553, 5e-5);
  EXPECT_NEAR(w.hi, 0.3662, 5e-5);
}

TEST(WilsonInterval, EdgesAndErrors) {
  EXPECT_EQ(wilson_interval(0, 10).lo, 0.0);
  EXPECT_EQ(wilson_interval(10, 10).hi, 1.0);
  const Interval none = wilson_interval(0, 0);
  EXPECT_TRUE(std::isnan(none.lo));
  EXPECT_TRUE(std::isnan(none.hi));
  // A wider interval for a larger z (z = 2.5758293035489004 = norm.ppf(0.995)).
  const Interval w95 = wilson_interval(8, 10), w99 = wilson_interval(8, 10, 2.5758293035489004);
  EXPECT_LT(w99.lo, w95.lo);
  EXPECT_GT(w99.hi, w95.hi);
  EXPECT_THROW(wilson_interval(11, 10), InvalidArgument);
  EXPECT_THROW(wilson_interval(-1, 10), InvalidArgument);
  EXPECT_THROW(wilson_interval(1, 10, 0.0), InvalidArgument);
}

// Reference p-values: scipy.stats.binomtest(k, n).pvalue (two-sided, p = 1/2).
TEST(SignTest, MatchesBinomTest) {
  EXPECT_NEAR(sign_test_p(9, 1), 0.021484375, 1e-14);  // one-sided would be 0.0107
  EXPECT_NEAR(sign_test_p(3, 9), 0.14599609375, 1e-14);
  EXPECT_NEAR(sign_test_p(5, 0), 0.0625, 1e-14);
  EXPECT_NEAR(sign_test_p(0, 30), 1.862645149230957e-09, 1e-20);
  EXPECT_NEAR(sign_test_p(80, 120), 0.0056851559967503063, 1e-13);
  EXPECT_NEAR(sign_test_p(400, 600) / 2.728464156065976e-10, 1.0, 1e-9);
}

TEST(SignTest, SymmetricTiesAndErrors) {
  EXPECT_EQ(sign_test_p(0, 0), 1.0);
  EXPECT_EQ(sign_test_p(10, 10), 1.0);
  EXPECT_EQ(sign_test_p(0, 1), 1.0);
  EXPECT_EQ(sign_test_p(1, 9), sign_test_p(9, 1));
  EXPECT_EQ(sign_test_p(80, 120), sign_test_p(120, 80));
  EXPECT_THROW(sign_test_p(-1, 3), InvalidArgument);
}

TEST(McNemarExact, IsTheSignTestOnDiscordantPairs) {
  // scipy.stats.binomtest(1, 10).pvalue
  EXPECT_NEAR(mcnemar_exact_p(1, 9), 0.021484375, 1e-14);
  EXPECT_EQ(mcnemar_exact_p(9, 1), mcnemar_exact_p(1, 9));
  EXPECT_EQ(mcnemar_exact_p(0, 0), 1.0);
}

std::vector<std::uint8_t> column(int ones, int zeros) {
  std::vector<std::uint8_t> v(static_cast<std::size_t>(ones), 1);
  v.insert(v.end(), static_cast<std::size_t>(zeros), 0);
  return v;
}

// Builds matched outcomes with the given 2×2 cells (A then B per unit).
void table(int both, int only_a, int only_b, int neither, std::vector<std::uint8_t>& a,
           std::vector<std::uint8_t>& b) {
  a.clear();
  b.clear();
  const auto add = [&](int count, std::uint8_t sa, std::uint8_t sb) {
    for (int i = 0; i < count; ++i) {
      a.push_back(sa);
      b.push_back(sb);
    }
  };
  // Interleave so the counting does not depend on order.
  add(only_b, 0, 1);
  add(both, 1, 1);
  add(neither, 0, 0);
  add(only_a, 1, 0);
}

TEST(PairedSuccess, CountsAndPublishedNewcombeExample) {
  // The worked example of Fagerland, Lydersen & Laake (2017, ch. 8; Cavo et
  // al. 2012) as printed by the tests of R contingencytables::
  // Newcombe_square_and_add_CI_paired_2x2: estimate −0.0621, 95 % CI −0.1186
  // to −0.0046. The counts [[59, 6], [16, 80]] are not in that printout; they
  // give the estimate −10/161 and both printed limits (with the unadjusted φ
  // the limits would be −0.1174 and −0.0059). Full-precision limits from an
  // independent Python implementation of the formula in stats.hpp.
  std::vector<std::uint8_t> a, b;
  table(59, 6, 16, 80, a, b);
  const PairedSuccess r = paired_success(a, b);
  EXPECT_EQ(r.pairs, 161);
  EXPECT_EQ(r.both, 59);
  EXPECT_EQ(r.only_a, 6);
  EXPECT_EQ(r.only_b, 16);
  EXPECT_EQ(r.neither, 80);
  EXPECT_NEAR(r.difference, -0.062111801242236031, 1e-15);
  EXPECT_NEAR(r.ci.lo, -0.1186, 5e-5);
  EXPECT_NEAR(r.ci.hi, -0.0046, 5e-5);
  EXPECT_NEAR(r.ci.lo, -0.11862119563870992, 1e-12);
  EXPECT_NEAR(r.ci.hi, -0.004625113933050061, 1e-12);
  // scipy.stats.binomtest(6, 22).pvalue
  EXPECT_NEAR(r.mcnemar_p, 0.052478790283203125, 1e-13);
}

TEST(PairedSuccess, MoreTablesAndSymmetry) {
  // Independent Python implementation of the formula in stats.hpp:
  // (both, only_a, only_b, neither) → (difference, lo, hi).
  struct Case {
    int both, only_a, only_b, neither;
    double d, lo, hi;
  };
  const Case cases[] = {
      {36, 12, 2, 0, 0.2, 0.056929584003238692, 0.34042760297494068},      // φ < 0
      {2, 1, 0, 3, 1.0 / 6.0, -0.22197062586532473, 0.48492957148175747},  // A > n/2
      {3, 4, 1, 2, 0.3, -0.11773179727686722, 0.60113876605376704},        // 0 ≤ A ≤ n/2
      {0, 0, 0, 4, 0.0, -0.4898908364545973, 0.4898908364545973},          // margin 0 → φ = 0
  };
  for (const Case& c : cases) {
    std::vector<std::uint8_t> a, b;
    table(c.both, c.only_a, c.only_b, c.neither, a, b);
    const PairedSuccess r = paired_success(a, b);
    EXPECT_NEAR(r.difference, c.d, 1e-15) << c.both << "," << c.only_a;
    EXPECT_NEAR(r.ci.lo, c.lo, 1e-12) << c.both << "," << c.only_a;
    EXPECT_NEAR(r.ci.hi, c.hi, 1e-12) << c.both << "," << c.only_a;
    // Swapping A and B mirrors the interval.
    const PairedSuccess s = paired_success(b, a);
    EXPECT_NEAR(s.ci.lo, -c.hi, 1e-12);
    EXPECT_NEAR(s.ci.hi, -c.lo, 1e-12);
    EXPECT_EQ(s.only_a, r.only_b);
  }
  // Any nonzero byte is a success.
  const std::vector<std::uint8_t> a = {2, 0, 255}, b = {1, 1, 0};
  const PairedSuccess r = paired_success(a, b);
  EXPECT_EQ(r.both, 1);
  EXPECT_EQ(r.only_a, 1);
  EXPECT_EQ(r.only_b, 1);
  EXPECT_EQ(r.neither, 0);
}

TEST(PairedSuccess, EmptyAndMismatched) {
  const PairedSuccess r = paired_success({}, {});
  EXPECT_EQ(r.pairs, 0);
  EXPECT_TRUE(std::isnan(r.difference));
  EXPECT_TRUE(std::isnan(r.ci.lo));
  EXPECT_TRUE(std::isnan(r.mcnemar_p));
  const std::vector<std::uint8_t> a = column(2, 1), b = column(1, 1);
  EXPECT_THROW(paired_success(a, b), InvalidArgument);
}

std::vector<double> normal_sample(int n, double mean, double sd, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(mean + sd * rng.normal());
  return v;
}

double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double sd_of(const std::vector<double>& v) {
  const double m = mean_of(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

TEST(BootstrapMean, DeterministicForASeedAndContainsTheMean) {
  const std::vector<double> v = normal_sample(40, 3.0, 2.0, 7);
  const Interval a = bootstrap_mean_interval(v, 5), b = bootstrap_mean_interval(v, 5);
  EXPECT_EQ(a.lo, b.lo);
  EXPECT_EQ(a.hi, b.hi);
  const Interval c = bootstrap_mean_interval(v, 6);
  EXPECT_TRUE(c.lo != a.lo || c.hi != a.hi);
  EXPECT_LT(a.lo, mean_of(v));
  EXPECT_GT(a.hi, mean_of(v));
}

TEST(BootstrapMean, WidthMatchesNormalTheoryAndShrinksWithN) {
  // For a normal sample, the 95 % interval of the mean is ≈ ±1.96·sd/√n.
  for (int n : {50, 200, 800}) {
    const std::vector<double> v = normal_sample(n, -1.0, 3.0, 100 + n);
    const Interval ci = bootstrap_mean_interval(v);
    const double half = 1.959963984540054 * sd_of(v) / std::sqrt(n);
    EXPECT_NEAR((ci.hi - ci.lo) / (2.0 * half), 1.0, 0.15) << n;
    // Each side ≈ 1.96·sd/√n (a 90 % lower limit would be 1.645·sd/√n).
    EXPECT_NEAR((mean_of(v) - ci.lo) / half, 1.0, 0.12) << n;
    EXPECT_NEAR((ci.hi - mean_of(v)) / half, 1.0, 0.12) << n;
  }
  const Interval small = bootstrap_mean_interval(normal_sample(20, 0.0, 1.0, 3));
  const Interval large = bootstrap_mean_interval(normal_sample(320, 0.0, 1.0, 3));
  EXPECT_LT(large.hi - large.lo, 0.5 * (small.hi - small.lo));
  // A lower level gives a narrower interval.
  const std::vector<double> v = normal_sample(100, 0.0, 1.0, 11);
  const Interval i95 = bootstrap_mean_interval(v), i50 = bootstrap_mean_interval(v, 1, 2000, 0.5);
  EXPECT_LT(i50.hi - i50.lo, 0.5 * (i95.hi - i95.lo));
}

// The quantile rule of stats.hpp, replayed step by step: resample i draws
// index ⌊u·n⌋ from Rng(seed).uniform(); the limits are the 50th and 1950th
// smallest of the 2000 resample means (R = 99, level 0.9: the 5th and 95th).
Interval replay_bootstrap(const std::vector<double>& v, std::uint64_t seed, int resamples,
                          int lo_rank, int hi_rank) {
  Rng rng(seed);
  std::vector<double> means;
  for (int r = 0; r < resamples; ++r) {
    double sum = 0.0;
    for (std::size_t i = 0; i < v.size(); ++i)
      sum += v[static_cast<std::size_t>(rng.uniform() * static_cast<double>(v.size()))];
    means.push_back(sum / static_cast<double>(v.size()));
  }
  std::sort(means.begin(), means.end());
  return {means[static_cast<std::size_t>(lo_rank - 1)],
          means[static_cast<std::size_t>(hi_rank - 1)]};
}

TEST(BootstrapMean, NearestRankOnSortedResampleMeans) {
  const std::vector<double> v = normal_sample(15, 0.0, 1.0, 21);
  const Interval got = bootstrap_mean_interval(v, 3);
  const Interval want = replay_bootstrap(v, 3, 2000, 50, 1950);
  EXPECT_EQ(got.lo, want.lo);
  EXPECT_EQ(got.hi, want.hi);
  const Interval got90 = bootstrap_mean_interval(v, 4, 99, 0.9);
  const Interval want90 = replay_bootstrap(v, 4, 99, 5, 95);  // ⌈0.05·99⌉, ⌈0.95·99⌉
  EXPECT_EQ(got90.lo, want90.lo);
  EXPECT_EQ(got90.hi, want90.hi);
}

TEST(BootstrapMean, DegenerateSamplesAndNaN) {
  const Interval empty = bootstrap_mean_interval({});
  EXPECT_TRUE(std::isnan(empty.lo));
  EXPECT_TRUE(std::isnan(empty.hi));
  const std::vector<double> only_nan = {kNaN, kNaN};
  EXPECT_TRUE(std::isnan(bootstrap_mean_interval(only_nan).lo));
  const std::vector<double> one = {kNaN, 4.25, kNaN};
  const Interval single = bootstrap_mean_interval(one);
  EXPECT_EQ(single.lo, 4.25);
  EXPECT_EQ(single.hi, 4.25);
  const std::vector<double> constant(25, 2.5);
  const Interval c = bootstrap_mean_interval(constant);
  EXPECT_EQ(c.lo, 2.5);
  EXPECT_EQ(c.hi, 2.5);
  // NaN values are ignored: the same interval as without them.
  std::vector<double> v = normal_sample(30, 1.0, 1.0, 9);
  const Interval clean = bootstrap_mean_interval(v);
  v.insert(v.begin() + 10, kNaN);
  v.push_back(kNaN);
  const Interval with_nan = bootstrap_mean_interval(v);
  EXPECT_EQ(with_nan.lo, clean.lo);
  EXPECT_EQ(with_nan.hi, clean.hi);
  EXPECT_THROW(bootstrap_mean_interval(v, 1, 0), InvalidArgument);
  EXPECT_THROW(bootstrap_mean_interval(v, 1, 100, 1.0), InvalidArgument);
}

TEST(PairedDifference, CountsMeanAndSignTest) {
  // Differences 1, 2, 0.5, 3, 1, 1, 2, 4, 0.25, −1, 0 (tie); one unit dropped
  // for a NaN on each side.
  const std::vector<double> a = {2, 5, 1.5, 4, 3, 1, 2, 6, 0.25, 0, 7, kNaN, 1};
  const std::vector<double> b = {1, 3, 1.0, 1, 2, 0, 0, 2, 0.00, 1, 7, 3, kNaN};
  const PairedDifference r = paired_difference(a, b);
  EXPECT_EQ(r.pairs, 11);
  EXPECT_EQ(r.plus, 9);
  EXPECT_EQ(r.minus, 1);
  EXPECT_EQ(r.ties, 1);
  EXPECT_DOUBLE_EQ(r.mean, 13.75 / 11.0);
  EXPECT_NEAR(r.sign_p, 0.021484375, 1e-14);  // scipy.stats.binomtest(9, 10).pvalue
  EXPECT_LT(r.ci.lo, r.mean);
  EXPECT_GT(r.ci.hi, r.mean);
  EXPECT_GT(r.ci.lo, 0.0);  // 9 of 10 signed differences are > 0
  // The interval is that of the differences themselves.
  const std::vector<double> d = {1, 2, 0.5, 3, 1, 1, 2, 4, 0.25, -1, 0};
  const Interval ci = bootstrap_mean_interval(d, 1);
  EXPECT_EQ(r.ci.lo, ci.lo);
  EXPECT_EQ(r.ci.hi, ci.hi);
  // A against B mirrors B against A.
  const PairedDifference s = paired_difference(b, a);
  EXPECT_EQ(s.plus, 1);
  EXPECT_EQ(s.minus, 9);
  EXPECT_DOUBLE_EQ(s.mean, -r.mean);
  EXPECT_EQ(s.sign_p, r.sign_p);
}

TEST(PairedDifference, EmptyAndMismatched) {
  const std::vector<double> a = {kNaN, 1.0}, b = {2.0, kNaN};
  const PairedDifference r = paired_difference(a, b);
  EXPECT_EQ(r.pairs, 0);
  EXPECT_TRUE(std::isnan(r.mean));
  EXPECT_TRUE(std::isnan(r.ci.lo));
  EXPECT_TRUE(std::isnan(r.sign_p));
  const std::vector<double> c = {1.0};
  EXPECT_THROW(paired_difference(a, c), InvalidArgument);
}

TEST(PooledRatio, RatioOfSumsWithUnitBootstrap) {
  // Σnum/Σden = 6/8 = 0.75, not the mean of the ratios (0.5 + 1 + 0.75)/3.
  const std::vector<double> num = {1, 2, 3, kNaN, 1};
  const std::vector<double> den = {2, 2, 4, 1, kNaN};
  const Ratio r = pooled_ratio(num, den);
  EXPECT_EQ(r.units, 3);
  EXPECT_DOUBLE_EQ(r.value, 0.75);
  // Every resample's ratio lies between the smallest and largest unit ratio.
  EXPECT_GE(r.ci.lo, 0.5);
  EXPECT_LE(r.ci.hi, 1.0);
  EXPECT_LT(r.ci.lo, 0.75);
  EXPECT_GT(r.ci.hi, 0.75);
  const Ratio again = pooled_ratio(num, den);
  EXPECT_EQ(again.ci.lo, r.ci.lo);
  EXPECT_EQ(again.ci.hi, r.ci.hi);

  // Many units with a common ratio 0.4 and heavy-tailed denominators: the
  // interval is tight around 0.4 and narrows with more units.
  const auto make = [](int n, std::vector<double>& nu, std::vector<double>& de) {
    Rng rng(42);
    nu.clear();
    de.clear();
    for (int i = 0; i < n; ++i) {
      const double t = rng.uniform(0.5, 10.0);
      de.push_back(t);
      nu.push_back(t * std::clamp(0.4 + 0.2 * rng.normal(), 0.0, 1.0));
    }
  };
  std::vector<double> nu, de;
  make(30, nu, de);
  const Ratio small = pooled_ratio(nu, de);
  make(480, nu, de);
  const Ratio large = pooled_ratio(nu, de);
  EXPECT_LT(large.ci.lo, large.value);
  EXPECT_GT(large.ci.hi, large.value);
  EXPECT_NEAR(large.value, 0.4, 0.03);
  EXPECT_LT(large.ci.hi - large.ci.lo, 0.5 * (small.ci.hi - small.ci.lo));
}

TEST(PooledRatio, DegenerateAndErrors) {
  const std::vector<double> zeros = {0.0, 0.0}, ones = {1.0, 2.0};
  const Ratio none = pooled_ratio(ones, zeros);
  EXPECT_TRUE(std::isnan(none.value));
  EXPECT_TRUE(std::isnan(none.ci.lo));
  EXPECT_EQ(none.units, 2);
  const Ratio empty = pooled_ratio({}, {});
  EXPECT_TRUE(std::isnan(empty.value));
  EXPECT_EQ(empty.units, 0);
  // One unit with den 0 among others: resamples of only that unit are left out.
  const std::vector<double> num = {0.0, 1.0}, den = {0.0, 2.0};
  const Ratio r = pooled_ratio(num, den);
  EXPECT_DOUBLE_EQ(r.value, 0.5);
  EXPECT_EQ(r.ci.lo, 0.5);
  EXPECT_EQ(r.ci.hi, 0.5);
  // A unit with den 0 but num > 0: resamples of only that unit (Σden = 0,
  // a quarter of them) are left out, not counted as +inf. The others give
  // 2/2 = 1 (half) or 2/4 = 0.5 (a quarter).
  const std::vector<double> num2 = {1.0, 1.0}, den2 = {0.0, 2.0};
  const Ratio r2 = pooled_ratio(num2, den2);
  EXPECT_DOUBLE_EQ(r2.value, 1.0);
  EXPECT_EQ(r2.ci.lo, 0.5);
  EXPECT_EQ(r2.ci.hi, 1.0);
  const std::vector<double> three = {1.0, 2.0, 3.0};
  EXPECT_THROW(pooled_ratio(three, ones), InvalidArgument);
  EXPECT_THROW(pooled_ratio(ones, ones, 1, 0), InvalidArgument);
}

}  // namespace
}  // namespace spot::sim

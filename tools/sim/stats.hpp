// Statistics that tell whether two methods' results differ (issue #13):
// interval estimates of a proportion, a mean and a ratio, and paired
// comparisons of method A against method B over matched units (same
// world/scenario and seed). Reporting code: deterministic for a seed on any
// platform (the bootstrap draws from splitmix64, tools/sim/rng.hpp, with no
// std:: distributions).
//
// NaN means "undefined": an interval of no data is {NaN, NaN}, a mean of no
// values is NaN. Counts that are negative or out of range, and spans of
// different lengths, throw spot::InvalidArgument.
//
// Bootstrap (Efron & Tibshirani 1993, "An Introduction to the Bootstrap",
// ch. 13, percentile interval): `resamples` resamples of the units, each of
// the same size as the data, drawn with replacement (index = ⌊u·n⌋ with
// u = Rng::uniform() from Rng(seed)); the statistic of each resample is
// sorted, and the interval at level L is [q((1 − L)/2), q((1 + L)/2)] with
// q(p) the nearest-rank percentile (nearest_rank_percentile,
// tools/sim/trial_log.hpp: the smallest value with at least p·R values at or
// below it; for R = 2000, L = 0.95: the 50th and 1950th smallest).
#pragma once

#include <cstdint>
#include <limits>
#include <span>

namespace spot::sim {

struct Interval {
  double lo = std::numeric_limits<double>::quiet_NaN();
  double hi = std::numeric_limits<double>::quiet_NaN();
};

// Wilson (1927) score interval for a binomial proportion p̂ = s/n:
//   (p̂ + z²/2n ± z·√(p̂(1 − p̂)/n + z²/4n²)) / (1 + z²/n),
// z = 1.959963984540054 (Φ⁻¹(0.975)) for 95 %. Clamped to [0, 1], exactly 0
// for s = 0 and 1 for s = n. n = 0 → {NaN, NaN}. Throws unless 0 ≤ s ≤ n
// and z > 0.
Interval wilson_interval(int successes, int n, double z = 1.959963984540054);

// Percentile bootstrap interval (see above) of the mean of `values`. NaN
// values are dropped first; none left → {NaN, NaN}; one value v → {v, v}.
// Throws unless resamples ≥ 1 and 0 < level < 1.
Interval bootstrap_mean_interval(std::span<const double> values, std::uint64_t seed = 1,
                                 int resamples = 2000, double level = 0.95);

// Exact two-sided sign test. Under H0 the number of '+' among the
// n = plus + minus non-tied pairs is Binomial(n, 1/2), and
//   p = min(1, 2·P(X ≤ min(plus, minus))).
// n = 0 → 1. Throws on a negative count.
double sign_test_p(int plus, int minus);

// Exact (conditional) McNemar (1947) test for paired binary outcomes: the
// sign test on the discordant pairs, b (A yes, B no) and c (A no, B yes).
// b + c = 0 → 1.
double mcnemar_exact_p(int b, int c);

// Paired comparison of a continuous metric: the per-unit differences
// d_i = a_i − b_i over the units where neither is NaN (`pairs` of them),
// their mean, its bootstrap 95 % interval (bootstrap_mean_interval with
// `seed`, 2000 resamples), the counts of d_i > 0, d_i < 0 and d_i = 0, and
// sign_test_p(plus, minus) (ties dropped). No pairs → mean, ci and sign_p
// NaN. Throws unless a and b have the same length.
struct PairedDifference {
  int pairs = 0;
  double mean = std::numeric_limits<double>::quiet_NaN();
  Interval ci;
  int plus = 0, minus = 0, ties = 0;
  double sign_p = std::numeric_limits<double>::quiet_NaN();
};
PairedDifference paired_difference(std::span<const double> a, std::span<const double> b,
                                   std::uint64_t seed = 1);

// Paired comparison of success (nonzero = success) over matched units:
// both = A and B succeeded, only_a = A succeeded and B failed (McNemar's b),
// only_b = A failed and B succeeded (c), neither. The difference of the
// success ratios is (only_a − only_b)/pairs; its 95 % interval is Newcombe's
// (1998, Stat. Med. 17:2635–2650) method 10, the square-and-add of the two
// marginal Wilson intervals [l1, u1] (A: p1 = (both + only_a)/n) and
// [l2, u2] (B: p2 = (both + only_b)/n) with the correlation estimate φ:
//   lo = D − √((p1 − l1)² − 2φ(p1 − l1)(u2 − p2) + (u2 − p2)²)
//   hi = D + √((u1 − p1)² − 2φ(u1 − p1)(p2 − l2) + (p2 − l2)²)
// where, with A = both·neither − only_a·only_b and M the product of the four
// margins, φ = (A − n/2)/√M if A > n/2, 0 if 0 ≤ A ≤ n/2, A/√M if A < 0, and
// 0 when M = 0 (the form of Fagerland, Lydersen & Laake, "Statistical
// Analysis of Contingency Tables", 2017, ch. 8, as in R contingencytables::
// Newcombe_square_and_add_CI_paired_2x2; it reproduces their published
// example, the plain φ = A/√M does not). mcnemar_p = mcnemar_exact_p(only_a,
// only_b). No pairs → difference, ci and mcnemar_p NaN. Throws unless a and
// b have the same length.
struct PairedSuccess {
  int pairs = 0, both = 0, only_a = 0, only_b = 0, neither = 0;
  double difference = std::numeric_limits<double>::quiet_NaN();
  Interval ci;
  double mcnemar_p = std::numeric_limits<double>::quiet_NaN();
};
PairedSuccess paired_success(std::span<const std::uint8_t> a, std::span<const std::uint8_t> b);

// Pooled ratio Σnum_i / Σden_i over units (e.g. camera efficiency: time
// detected within d_f over time within d_f, summed over trials), with a
// percentile bootstrap interval (see above) resampling units, i.e. pairs
// (num_i, den_i). Units where either is NaN are dropped (`units` counts the
// rest). Σden = 0 (or no units) → value and ci NaN; resamples whose Σden is 0
// are left out of the quantiles (none left → ci NaN). Throws unless num and
// den have the same length, resamples ≥ 1 and 0 < level < 1.
struct Ratio {
  double value = std::numeric_limits<double>::quiet_NaN();
  Interval ci;
  int units = 0;
};
Ratio pooled_ratio(std::span<const double> num, std::span<const double> den, std::uint64_t seed = 1,
                   int resamples = 2000, double level = 0.95);

}  // namespace spot::sim

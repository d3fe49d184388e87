// Interval estimates and paired comparisons (tools/sim/stats.hpp).
#include "tools/sim/stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "spot/error.hpp"
#include "tools/sim/rng.hpp"
#include "tools/sim/trial_log.hpp"

namespace spot::sim {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void check_bootstrap(const char* where, int resamples, double level) {
  if (resamples < 1)
    throw InvalidArgument(std::string(where) + ": resamples must be >= 1 (got " +
                          std::to_string(resamples) + ")");
  if (!(level > 0.0 && level < 1.0))
    throw InvalidArgument(std::string(where) + ": level must be in (0, 1) (got " +
                          std::to_string(level) + ")");
}

void check_sizes(const char* where, std::size_t a, std::size_t b) {
  if (a != b)
    throw InvalidArgument(std::string(where) + ": spans differ in length (" + std::to_string(a) +
                          " and " + std::to_string(b) + ")");
}

// Uniform index in [0, n): ⌊u·n⌋, u in [0, 1) from the top 53 bits.
std::size_t draw_index(Rng& rng, std::size_t n) {
  return std::min(static_cast<std::size_t>(rng.uniform() * static_cast<double>(n)), n - 1);
}

Interval percentile_interval(std::vector<double> stats, double level) {
  if (stats.empty()) return {};
  return {nearest_rank_percentile(stats, (1.0 - level) / 2.0),
          nearest_rank_percentile(stats, (1.0 + level) / 2.0)};
}

}  // namespace

Interval wilson_interval(int successes, int n, double z) {
  if (n < 0 || successes < 0 || successes > n)
    throw InvalidArgument("wilson_interval: need 0 <= successes <= n (got " +
                          std::to_string(successes) + " of " + std::to_string(n) + ")");
  if (!(z > 0.0) || !std::isfinite(z))
    throw InvalidArgument("wilson_interval: z must be finite and > 0");
  if (n == 0) return {};
  const double nn = n, p = successes / nn, z2 = z * z;
  const double denom = 1.0 + z2 / nn;
  const double centre = (p + z2 / (2.0 * nn)) / denom;
  const double half = z * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn)) / denom;
  return {successes == 0 ? 0.0 : std::max(0.0, centre - half),
          successes == n ? 1.0 : std::min(1.0, centre + half)};
}

Interval bootstrap_mean_interval(std::span<const double> values, std::uint64_t seed, int resamples,
                                 double level) {
  check_bootstrap("bootstrap_mean_interval", resamples, level);
  std::vector<double> v;
  v.reserve(values.size());
  for (double x : values)
    if (!std::isnan(x)) v.push_back(x);
  if (v.empty()) return {};
  if (v.size() == 1) return {v[0], v[0]};
  const std::size_t n = v.size();
  Rng rng(seed);
  std::vector<double> means(static_cast<std::size_t>(resamples));
  for (double& m : means) {
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) sum += v[draw_index(rng, n)];
    m = sum / static_cast<double>(n);
  }
  return percentile_interval(std::move(means), level);
}

double sign_test_p(int plus, int minus) {
  if (plus < 0 || minus < 0)
    throw InvalidArgument("sign_test_p: counts must be >= 0 (got " + std::to_string(plus) + ", " +
                          std::to_string(minus) + ")");
  const int n = plus + minus, k = std::min(plus, minus);
  if (n == 0 || 2 * k >= n) return 1.0;  // 2·P(X ≤ k) ≥ 1 when k ≥ n/2
  // P(X ≤ k) = Σ_{i ≤ k} C(n, i) 2⁻ⁿ, each term in logs (no overflow for large n).
  const double log_norm = std::lgamma(n + 1.0) - n * std::log(2.0);
  double tail = 0.0;
  for (int i = 0; i <= k; ++i)
    tail += std::exp(log_norm - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0));
  return std::min(1.0, 2.0 * tail);
}

double mcnemar_exact_p(int b, int c) { return sign_test_p(b, c); }

PairedDifference paired_difference(std::span<const double> a, std::span<const double> b,
                                   std::uint64_t seed) {
  check_sizes("paired_difference", a.size(), b.size());
  std::vector<double> d;
  d.reserve(a.size());
  PairedDifference r;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i]) || std::isnan(b[i])) continue;
    const double di = a[i] - b[i];
    d.push_back(di);
    if (di > 0.0)
      ++r.plus;
    else if (di < 0.0)
      ++r.minus;
    else
      ++r.ties;
  }
  r.pairs = static_cast<int>(d.size());
  if (d.empty()) return r;
  double sum = 0.0;
  for (double x : d) sum += x;
  r.mean = sum / static_cast<double>(d.size());
  r.ci = bootstrap_mean_interval(d, seed);
  r.sign_p = sign_test_p(r.plus, r.minus);
  return r;
}

PairedSuccess paired_success(std::span<const std::uint8_t> a, std::span<const std::uint8_t> b) {
  check_sizes("paired_success", a.size(), b.size());
  PairedSuccess r;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const bool sa = a[i] != 0, sb = b[i] != 0;
    if (sa && sb)
      ++r.both;
    else if (sa)
      ++r.only_a;
    else if (sb)
      ++r.only_b;
    else
      ++r.neither;
  }
  r.pairs = static_cast<int>(a.size());
  if (r.pairs == 0) return r;
  const double n = r.pairs;
  const int s1 = r.both + r.only_a, s2 = r.both + r.only_b;
  const double p1 = s1 / n, p2 = s2 / n;
  r.difference = (r.only_a - r.only_b) / n;
  const Interval w1 = wilson_interval(s1, r.pairs), w2 = wilson_interval(s2, r.pairs);
  // Margins: A yes, A no, B yes, B no.
  const double margins =
      static_cast<double>(s1) * (r.pairs - s1) * static_cast<double>(s2) * (r.pairs - s2);
  double phi = 0.0;
  if (margins > 0.0) {
    const double cross =
        static_cast<double>(r.both) * r.neither - static_cast<double>(r.only_a) * r.only_b;
    if (cross > n / 2.0)
      phi = (cross - n / 2.0) / std::sqrt(margins);
    else if (cross < 0.0)
      phi = cross / std::sqrt(margins);
  }
  const double dl1 = p1 - w1.lo, du1 = w1.hi - p1, dl2 = p2 - w2.lo, du2 = w2.hi - p2;
  r.ci = {r.difference - std::sqrt(std::max(0.0, dl1 * dl1 - 2.0 * phi * dl1 * du2 + du2 * du2)),
          r.difference + std::sqrt(std::max(0.0, du1 * du1 - 2.0 * phi * du1 * dl2 + dl2 * dl2))};
  r.mcnemar_p = mcnemar_exact_p(r.only_a, r.only_b);
  return r;
}

Ratio pooled_ratio(std::span<const double> num, std::span<const double> den, std::uint64_t seed,
                   int resamples, double level) {
  check_sizes("pooled_ratio", num.size(), den.size());
  check_bootstrap("pooled_ratio", resamples, level);
  std::vector<double> nu, de;
  nu.reserve(num.size());
  de.reserve(den.size());
  for (std::size_t i = 0; i < num.size(); ++i) {
    if (std::isnan(num[i]) || std::isnan(den[i])) continue;
    nu.push_back(num[i]);
    de.push_back(den[i]);
  }
  Ratio r;
  r.units = static_cast<int>(nu.size());
  double sn = 0.0, sd = 0.0;
  for (std::size_t i = 0; i < nu.size(); ++i) {
    sn += nu[i];
    sd += de[i];
  }
  if (nu.empty() || sd == 0.0) return r;
  r.value = sn / sd;
  const std::size_t n = nu.size();
  Rng rng(seed);
  std::vector<double> ratios;
  ratios.reserve(static_cast<std::size_t>(resamples));
  for (int k = 0; k < resamples; ++k) {
    double bn = 0.0, bd = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = draw_index(rng, n);
      bn += nu[j];
      bd += de[j];
    }
    if (bd != 0.0) ratios.push_back(bn / bd);
  }
  r.ci = percentile_interval(std::move(ratios), level);
  return r;
}

}  // namespace spot::sim

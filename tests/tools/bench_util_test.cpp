// Tests for the spot_bench helpers (bench/common/bench_util.hpp): the
// benchmark names SPEC 7 fixes, and the nearest-rank quantile behind the
// median_us and p99_us counters.
#include <gtest/gtest.h>

#include <vector>

#include "bench/common/bench_util.hpp"

namespace spot::bench {
namespace {

TEST(BenchName, FollowsSpec7) {
  EXPECT_EQ(name("Diffuse", "simd", 400, 2), "BM_Diffuse/simd/400/threads:2");
  EXPECT_EQ(name("Diffuse", "ref", 400), "BM_Diffuse/ref/400");
  EXPECT_EQ(name("Scenario", "spot", "street"), "BM_Scenario/spot/street");
}

TEST(BenchQuantile, NearestRankOfTheFirstCountEntries) {
  std::vector<double> v{5, 1, 4, 2, 3};
  EXPECT_EQ(quantile(v, 5, 0.5), 3);  // odd count: the middle one
  v = {5, 1, 4, 2, 3};
  EXPECT_EQ(quantile(v, 5, 0.99), 5);  // ceil(4.95) = 5th smallest
  v = {4, 1, 3, 2};
  EXPECT_EQ(quantile(v, 4, 0.5), 2);  // even count: the lower median
  // Only the first `count` entries count (the rest of a preallocated buffer).
  v = {9, 7, 8, 100, 100, 100};
  EXPECT_EQ(quantile(v, 3, 0.5), 8);
  EXPECT_EQ(quantile(v, 3, 0.99), 9);
  // 100 entries 1..100: p99 is the 99th smallest.
  v.clear();
  for (int i = 100; i >= 1; --i) v.push_back(i);
  EXPECT_EQ(quantile(v, 100, 0.99), 99);
  EXPECT_EQ(quantile(v, 100, 0.5), 50);
  // count larger than the vector is clamped; none gives 0.
  v = {2, 1};
  EXPECT_EQ(quantile(v, 10, 0.5), 1);
  EXPECT_EQ(quantile(v, 0, 0.5), 0);
}

}  // namespace
}  // namespace spot::bench

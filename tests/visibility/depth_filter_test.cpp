// The depth filter (include/spot/depth_filter.hpp, docs/model.md M0): the
// fast noise test and median against their definitions on every SIMD target,
// what the median does to noise, edges and non-returns, the test's verdicts,
// the planner-facing DepthFilter, thread-count independence and validation.
#include "spot/depth_filter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "spot/occupancy.hpp"
#include "spot/visibility.hpp"
#include "tests/common/allocation_counter.hpp"
#include "tests/common/targets.hpp"

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

// A w×h frame (row stride `stride`) of a slanted plane in [1, 7] m with
// relative Gaussian noise σ, and a fraction `bad` of pixels replaced by 0,
// NaN, ±inf or a negative value (in turn).
std::vector<float> frame(int w, int h, int stride, double sigma, double bad, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const float kBad[5] = {0.0f, kNaN, kInf, -kInf, -1.0f};
  std::vector<float> img(static_cast<std::size_t>(stride) * h, 123.0f);  // padding: never read
  int k = 0;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const double z = 1.0 + 6.0 * (0.6 * u / std::max(1, w - 1) + 0.4 * v / std::max(1, h - 1));
      float value = static_cast<float>(z * (1.0 + sigma * noise(rng)));
      if (u01(rng) < bad) value = kBad[k++ % 5];
      img[static_cast<std::size_t>(v) * stride + u] = value;
    }
  }
  return img;
}

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The relative spread of (out/z_true − 1) over the interior of a plane
// frame (noise-free copy `clean`).
double relative_rms(const std::vector<float>& out, const std::vector<float>& clean, int w, int h,
                    int border) {
  double s = 0.0;
  int n = 0;
  for (int v = border; v < h - border; ++v) {
    for (int u = border; u < w - border; ++u) {
      const double e = out[v * w + u] / clean[v * w + u] - 1.0;
      s += e * e;
      ++n;
    }
  }
  return std::sqrt(s / n);
}

TEST(DepthFilter, MedianEqualsTheReferenceOnEveryTargetRadiusAndShape) {
  struct Shape {
    int w, h, stride;
  };
  const Shape shapes[] = {{1, 1, 1},   {2, 3, 5},      {7, 7, 7},   {17, 5, 19},
                          {33, 9, 40}, {160, 90, 160}, {61, 37, 64}};
  for (const Shape& s : shapes) {
    for (const double bad : {0.0, 0.02, 0.3}) {
      const std::vector<float> img = frame(s.w, s.h, s.stride, 0.03, bad, 7u + s.w);
      for (int r = 1; r <= 3; ++r) {
        SCOPED_TRACE(testing::Message() << s.w << "x" << s.h << " bad " << bad << " r " << r);
        const int os = s.w + 3;
        std::vector<float> ref(static_cast<std::size_t>(os) * s.h, -7.0f);
        spot::depth_median_reference(img.data(), s.stride, s.w, s.h, r, ref.data(), os);
        spot::test::for_each_target([&](const std::string&) {
          std::vector<float> out(ref.size(), -7.0f);
          spot::depth_median(img.data(), s.stride, s.w, s.h, r, out.data(), os);
          int differ = 0;
          for (std::size_t i = 0; i < out.size(); ++i) differ += !same_bits(out[i], ref[i]);
          EXPECT_EQ(differ, 0);
        });
      }
    }
  }
}

TEST(DepthFilter, NoiseCountsEqualTheReferenceOnEveryTarget) {
  for (const double sigma : {0.0, 0.002, 0.01, 0.03}) {
    for (const double bad : {0.0, 0.1}) {
      const std::vector<float> img = frame(157, 31, 160, sigma, bad, 3u);
      const spot::DepthNoiseEstimate ref =
          spot::depth_noise_test_reference(img.data(), 160, 157, 31);
      spot::test::for_each_target([&](const std::string&) {
        const spot::DepthNoiseEstimate e = spot::depth_noise_test(img.data(), 160, 157, 31);
        EXPECT_EQ(e.samples, ref.samples);
        EXPECT_EQ(e.above, ref.above);
        EXPECT_EQ(e.noisy, ref.noisy);
      });
    }
  }
}

// The verdict: a clean frame and one at σ = 0.1 % are not noisy, σ = 1 %
// and 3 % are (threshold 0.3 %), with or without 10 % non-returns.
TEST(DepthFilter, NoiseTestTellsNoisyFramesFromCleanOnes) {
  for (const double bad : {0.0, 0.1}) {
    const auto noisy = [bad](double sigma) {
      const std::vector<float> img = frame(160, 90, 160, sigma, bad, 11u);
      return spot::depth_noise_test(img.data(), 160, 160, 90).noisy;
    };
    EXPECT_FALSE(noisy(0.0));
    EXPECT_FALSE(noisy(0.001));
    EXPECT_TRUE(noisy(0.01));
    EXPECT_TRUE(noisy(0.03));
  }
  // Too few samples: never noisy.
  const std::vector<float> tiny = frame(8, 2, 8, 0.05, 0.0, 1u);
  EXPECT_FALSE(spot::depth_noise_test(tiny.data(), 8, 8, 2).noisy);
}

// σ falls by more than 3× for 5×5 (~4× expected: √(π/2)/√25) and by more
// than 2× for 3×3 on a noisy plane.
TEST(DepthFilter, MedianReducesNoiseOnAPlane) {
  const int w = 160, h = 90;
  const std::vector<float> clean = frame(w, h, w, 0.0, 0.0, 5u);
  const std::vector<float> noisy = frame(w, h, w, 0.03, 0.0, 5u);
  const double before = relative_rms(noisy, clean, w, h, 3);
  EXPECT_NEAR(before, 0.03, 0.002);
  std::vector<float> out(noisy.size());
  spot::depth_median(noisy.data(), w, w, h, 2, out.data(), w);
  EXPECT_LT(relative_rms(out, clean, w, h, 3), before / 3.0);
  spot::depth_median(noisy.data(), w, w, h, 1, out.data(), w);
  EXPECT_LT(relative_rms(out, clean, w, h, 3), before / 2.0);
}

// A straight depth step (a wall edge) and every non-return come out as they
// went in.
TEST(DepthFilter, MedianKeepsStepEdgesAndNonReturns) {
  const int w = 40, h = 20;
  std::vector<float> img(w * h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) img[v * w + u] = u < 17 ? 2.0f : 5.5f;
  std::vector<float> out(img.size());
  for (int r = 1; r <= 3; ++r) {
    spot::depth_median(img.data(), w, w, h, r, out.data(), w);
    EXPECT_EQ(out, img) << "r " << r;
  }
  const float kBad[] = {0.0f, kNaN, kInf, -kInf, -2.0f};
  for (int k = 0; k < 5; ++k) img[(3 + 2 * k) * w + 5 + 6 * k] = kBad[k];
  spot::depth_median(img.data(), w, w, h, 2, out.data(), w);
  for (int k = 0; k < 5; ++k) {
    EXPECT_TRUE(same_bits(out[(3 + 2 * k) * w + 5 + 6 * k], kBad[k])) << k;
  }
  // A non-return next to a pixel never enters its median: the neighbours of
  // the NaN keep their plateau value.
  EXPECT_EQ(out[5 * w + 10], 2.0f);
  EXPECT_EQ(out[5 * w + 12], 2.0f);
}

TEST(DepthFilter, ModesAndNoAllocationPerFrame) {
  const int w = 160, h = 90;
  const std::vector<float> clean = frame(w, h, w, 0.0, 0.0, 9u);
  const std::vector<float> noisy = frame(w, h, w, 0.03, 0.0, 9u);
  int stride = 0;

  spot::DepthFilterParams p;
  p.mode = spot::DepthFilterMode::off;
  spot::DepthFilter off(p);
  EXPECT_EQ(off.apply(noisy.data(), w, w, h, &stride), noisy.data());
  EXPECT_FALSE(off.filtered());

  spot::DepthFilter automatic;  // the default mode
  EXPECT_EQ(automatic.apply(clean.data(), w, w, h, &stride), clean.data());
  EXPECT_FALSE(automatic.filtered());
  EXPECT_EQ(stride, w);
  const float* f = automatic.apply(noisy.data(), w, w, h, &stride);
  ASSERT_NE(f, noisy.data());
  EXPECT_TRUE(automatic.filtered());
  EXPECT_TRUE(automatic.estimate().noisy);
  std::vector<float> expected(noisy.size());
  spot::depth_median_reference(noisy.data(), w, w, h, 2, expected.data(), w);
  EXPECT_TRUE(std::equal(expected.begin(), expected.end(), f));

  const long before = spot::test::allocation_count();
  for (int i = 0; i < 5; ++i) automatic.apply(noisy.data(), w, w, h, &stride);
  EXPECT_EQ(spot::test::allocation_count(), before);

  p.mode = spot::DepthFilterMode::always;
  spot::DepthFilter always(p);
  EXPECT_NE(always.apply(clean.data(), w, w, h, &stride), clean.data());
  EXPECT_TRUE(always.filtered());
}

// A frame large enough to run on the team: the same bits on 1 and 2 threads.
TEST(DepthFilter, MedianIsIndependentOfTheThreadCount) {
  const int w = 640, h = 480;
  const std::vector<float> img = frame(w, h, w, 0.03, 0.01, 13u);
  std::vector<float> one(img.size()), two(img.size());
  spot::test::with_threads(1, [&] { spot::depth_median(img.data(), w, w, h, 2, one.data(), w); });
  spot::test::with_threads(2, [&] { spot::depth_median(img.data(), w, w, h, 2, two.data(), w); });
  int differ = 0;
  for (std::size_t i = 0; i < one.size(); ++i) differ += !same_bits(one[i], two[i]);
  EXPECT_EQ(differ, 0);
}

// Why the filter exists (M0): a wall 4 m ahead, seen in 30 frames with depth
// noise σ = 3 % of z. Unfiltered, the nearest of a cell's many noisy returns
// marks cells in front of the wall occupied (the wall grows toward the
// camera); through the filter they stay free. Cells more than 0.15 m in
// front of the wall's face, occupied after the 30 frames:
TEST(DepthFilter, KeepsANoisyWallThinInTheOccupancyMap) {
  spot::DepthIntrinsics k;
  k.width = 160;
  k.height = 90;
  k.fx = k.fy = 84.0;
  k.cx = 80.0;
  k.cy = 45.0;
  const spot::CameraPose3D pose{0.0, 0.0, 1.2, 0.0};
  spot::GridGeometry g;
  g.origin_x = -1.0;
  g.origin_y = -5.0;
  g.nx = g.ny = 100;
  const double wall = 4.0;
  const auto front_cells = [&](bool filter) {
    spot::OccupancyMap map(g);
    spot::DepthFilter f;
    std::mt19937 rng(21);
    std::normal_distribution<double> n(0.0, 1.0);
    std::vector<float> img(static_cast<std::size_t>(k.width) * k.height);
    for (int frame = 0; frame < 30; ++frame) {
      for (float& z : img) z = static_cast<float>(wall * (1.0 + 0.03 * n(rng)));  // z-depth
      int stride = k.width;
      const float* d =
          filter ? f.apply(img.data(), k.width, k.width, k.height, &stride) : img.data();
      EXPECT_EQ(f.filtered(), filter);
      map.integrate_depth(d, stride, k, pose);
    }
    int count = 0;
    for (int j = 0; j < g.ny; ++j) {
      for (int i = 0; i < g.nx; ++i) {
        const double x = g.origin_x + (i + 0.5) * g.resolution;
        if (x < wall - 0.15 && map.is_occupied(i, j)) ++count;
      }
    }
    return count;
  };
  const int raw = front_cells(false), filtered = front_cells(true);
  EXPECT_GT(raw, 40);  // 88 here: about a cell row in front of the 76 wall cells
  EXPECT_EQ(filtered, 0) << "raw " << raw;
}

TEST(DepthFilter, BadInputNamesTheField) {
  using spot::test::expect_throws_naming;
  std::vector<float> img(16, 1.0f), out(16);
  expect_throws_naming([&] { spot::depth_median(nullptr, 4, 4, 4, 2, out.data(), 4); }, "depth");
  expect_throws_naming([&] { spot::depth_median(img.data(), 3, 4, 4, 2, out.data(), 4); },
                       "row_stride");
  expect_throws_naming([&] { spot::depth_median(img.data(), 4, 0, 4, 2, out.data(), 4); }, "width");
  expect_throws_naming([&] { spot::depth_median(img.data(), 4, 4, 0, 2, out.data(), 4); },
                       "height");
  expect_throws_naming([&] { spot::depth_median(img.data(), 4, 4, 4, 4, out.data(), 4); },
                       "radius");
  expect_throws_naming([&] { spot::depth_median(img.data(), 4, 4, 4, 2, nullptr, 4); }, "out");
  expect_throws_naming([&] { spot::depth_median(img.data(), 4, 4, 4, 2, out.data(), 3); },
                       "out_stride");
  spot::DepthFilterParams p;
  p.noise_threshold = 0.0;
  expect_throws_naming([&] { spot::DepthFilter f(p); }, "DepthFilterParams.noise_threshold");
  p = {};
  p.noise_threshold = std::numeric_limits<double>::quiet_NaN();
  expect_throws_naming([&] { p.validate(); }, "DepthFilterParams.noise_threshold");
  p = {};
  p.radius = 0;
  expect_throws_naming([&] { p.validate(); }, "DepthFilterParams.radius");
  p = {};
  p.min_sample_share = 0.0;
  expect_throws_naming([&] { p.validate(); }, "DepthFilterParams.min_sample_share");
  p = {};
  p.mode = static_cast<spot::DepthFilterMode>(7);
  expect_throws_naming([&] { p.validate(); }, "DepthFilterParams.mode");
  expect_throws_naming([&] { spot::depth_noise_test(img.data(), 2, 4, 4); }, "row_stride");
}

}  // namespace

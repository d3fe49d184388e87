// Tests of the recognized-obstacle raster M_r (docs/model.md (B4)): every
// SIMD target against the double-precision reference, mass, symmetry and
// second-moment properties, the covariance floor, validation messages, and
// bit-identical results for 1 and 2 threads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "spot/belief.hpp"
#include "spot/error.hpp"
#include "spot/grid.hpp"
#include "tests/common/targets.hpp"
#include "tests/common/test_geometry.hpp"

namespace spot {
namespace {

using test::for_each_target;
using test::with_threads;

RecognizedObstacle obstacle(double x, double y, double cxx, double cxy, double cyy,
                            double age = 0.0) {
  RecognizedObstacle o;
  o.x = x;
  o.y = y;
  o.cov_xx = cxx;
  o.cov_xy = cxy;
  o.cov_yy = cyy;
  o.age_s = age;
  return o;
}

// Random obstacles around (and partly beyond) the grid: rotated anisotropic
// covariances with standard deviations from ~0.3 cell to ~20 cells, some with
// P_o = 0, random ages.
std::vector<RecognizedObstacle> random_obstacles(std::mt19937& rng, const GridGeometry& g,
                                                 int count) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<RecognizedObstacle> out;
  const double res = g.resolution;
  for (int k = 0; k < count; ++k) {
    const double margin = 6.0 * res + 0.3 * (g.width() + g.height());
    const double x = g.origin_x - margin + unit(rng) * (g.width() + 2 * margin);
    const double y = g.origin_y - margin + unit(rng) * (g.height() + 2 * margin);
    const double s1 = res * std::pow(10.0, -0.5 + 1.8 * unit(rng));
    const double s2 = res * std::pow(10.0, -0.5 + 1.8 * unit(rng));
    const double angle = std::numbers::pi * unit(rng);
    const double c = std::cos(angle), s = std::sin(angle);
    const double l1 = s1 * s1, l2 = s2 * s2;
    RecognizedObstacle o =
        obstacle(x, y, c * c * l1 + s * s * l2, c * s * (l1 - l2), s * s * l1 + c * c * l2, 0.0);
    if (unit(rng) < 0.2) o.cov_xx = o.cov_xy = o.cov_yy = 0.0;
    if (unit(rng) < 0.5) o.age_s = 0.2 * unit(rng);
    out.push_back(o);
  }
  return out;
}

BeliefParams small_growth_params() {
  BeliefParams p;
  p.sigma_a = 0.05;  // ½σ_a t² stays below a few cells² for ages <= 0.2 s
  return p;
}

float max_value(const Grid& g) {
  float m = 0.0f;
  for (int j = 0; j < g.ny(); ++j)
    for (int i = 0; i < g.nx(); ++i) m = std::max(m, g(i, j));
  return m;
}

double sum_value(const Grid& g) {
  double s = 0.0;
  for (int j = 0; j < g.ny(); ++j)
    for (int i = 0; i < g.nx(); ++i) s += g(i, j);
  return s;
}

// The stated tolerance: |fast − ref| <= 1e-5·peak + 1e-7 per cell.
void expect_close(const Grid& fast, const Grid& ref) {
  ASSERT_EQ(fast.nx(), ref.nx());
  ASSERT_EQ(fast.ny(), ref.ny());
  const double peak = max_value(ref);
  const double tol = 1e-5 * peak + 1e-7;
  int bad = 0;
  for (int j = 0; j < ref.ny(); ++j) {
    for (int i = 0; i < ref.nx(); ++i) {
      const double err = std::abs(double(fast(i, j)) - double(ref(i, j)));
      if (!(err <= tol) && ++bad <= 5) {
        ADD_FAILURE() << "cell (" << i << ", " << j << "): fast " << fast(i, j) << " ref "
                      << ref(i, j) << " err " << err << " tol " << tol;
      }
    }
  }
  EXPECT_EQ(bad, 0);
}

// Runs the reference and every target on the same input and compares.
void check_all_targets(const GridGeometry& geo, const std::vector<RecognizedObstacle>& obs,
                       const BeliefParams& params) {
  Grid ref(geo, 3.0f);
  rasterize_recognized_reference(ref.view(), obs, params);
  for_each_target([&](const std::string&) {
    Grid fast(geo, -1.0f);
    rasterize_recognized(fast.view(), obs, params);
    expect_close(fast, ref);
  });
}

TEST(RecognizedRaster, MatchesReferenceOnEveryTargetRandom) {
  const int sizes[][2] = {{0, 0},   {1, 1},  {17, 3}, {15, 15}, {33, 1},
                          {16, 16}, {31, 2}, {32, 5}, {1, 40},  {97, 61}};
  std::mt19937 rng(12345);
  for (const auto& s : sizes) {
    for (int trial = 0; trial < 4; ++trial) {
      SCOPED_TRACE("grid " + std::to_string(s[0]) + "x" + std::to_string(s[1]) + " trial " +
                   std::to_string(trial));
      const GridGeometry geo =
          test::geometry().with_cells(s[0], s[1]).with_resolution(0.1).with_origin(-1.0, -0.5);
      check_all_targets(geo, random_obstacles(rng, geo, 1 + trial * 2), small_growth_params());
    }
  }
}

TEST(RecognizedRaster, MatchesReferenceFarFromOrigin) {
  std::mt19937 rng(7);
  for (const double origin : {1000.0, -20000.0, 1e6}) {
    SCOPED_TRACE("origin " + std::to_string(origin));
    const GridGeometry geo =
        test::geometry().with_cells(83, 47).with_resolution(0.1).with_origin(origin, -origin / 2);
    check_all_targets(geo, random_obstacles(rng, geo, 6), small_growth_params());
  }
}

TEST(RecognizedRaster, MatchesReferenceWithAgeAndDefaultParams) {
  const GridGeometry geo =
      test::geometry().with_cells(400, 400).with_resolution(0.1).with_origin(1000.0, 1000.0);
  const std::vector<RecognizedObstacle> obs = {obstacle(1020.0, 1020.0, 0.05, 0.0, 0.05, 0.5),
                                               obstacle(1015.0, 1025.0, 0.05, 0.0, 0.05, 2.0),
                                               obstacle(1030.3, 1002.1, 0.8, -0.7, 0.7, 0.0)};
  check_all_targets(geo, obs, BeliefParams{});
}

TEST(RecognizedRaster, ZeroObstaclesGivesAllZeros) {
  const GridGeometry geo =
      test::geometry().with_cells(19, 7).with_resolution(0.1).with_origin(0.0, 0.0);
  Grid ref(geo, 5.0f);
  rasterize_recognized_reference(ref.view(), {}, BeliefParams{});
  EXPECT_EQ(max_value(ref), 0.0f);
  EXPECT_EQ(sum_value(ref), 0.0);
  for_each_target([&](const std::string&) {
    Grid fast(geo, 5.0f);
    rasterize_recognized(fast.view(), {}, BeliefParams{});
    for (int j = 0; j < geo.ny; ++j)
      for (int i = 0; i < geo.nx; ++i) ASSERT_EQ(fast(i, j), 0.0f);
  });
}

TEST(RecognizedRaster, EmptyGridIsANoOp) {
  const std::vector<RecognizedObstacle> obs = {obstacle(0, 0, 1, 0, 1)};
  for (const auto& geo :
       {test::geometry().with_cells(0, 0).with_resolution(0.1).with_origin(0, 0),
        test::geometry().with_cells(5, 0).with_resolution(0.1).with_origin(0, 0),
        test::geometry().with_cells(0, 5).with_resolution(0.1).with_origin(0, 0)}) {
    Grid g(geo);
    EXPECT_NO_THROW(rasterize_recognized_reference(g.view(), obs, BeliefParams{}));
    EXPECT_NO_THROW(rasterize_recognized(g.view(), obs, BeliefParams{}));
  }
}

TEST(RecognizedRaster, OverlappingObstaclesAdd) {
  const GridGeometry geo =
      test::geometry().with_cells(45, 38).with_resolution(0.1).with_origin(0.0, 0.0);
  const RecognizedObstacle a = obstacle(2.2, 1.9, 0.2, 0.05, 0.1);
  const RecognizedObstacle b = obstacle(2.3, 1.8, 0.05, -0.02, 0.3);
  check_all_targets(geo, {a, b, a}, BeliefParams{});
  // The raster of {a, b} is the raster of a plus the raster of b.
  Grid ab(geo), ra(geo), rb(geo);
  rasterize_recognized_reference(ab.view(), std::vector<RecognizedObstacle>{a, b}, BeliefParams{});
  rasterize_recognized_reference(ra.view(), std::vector<RecognizedObstacle>{a}, BeliefParams{});
  rasterize_recognized_reference(rb.view(), std::vector<RecognizedObstacle>{b}, BeliefParams{});
  for (int j = 0; j < geo.ny; ++j)
    for (int i = 0; i < geo.nx; ++i) EXPECT_NEAR(ab(i, j), ra(i, j) + rb(i, j), 1e-6 * ab(i, j));
}

TEST(RecognizedRaster, ObstaclesPartlyAndFullyOutside) {
  const GridGeometry geo =
      test::geometry().with_cells(40, 30).with_resolution(0.1).with_origin(0.0, 0.0);
  const std::vector<RecognizedObstacle> outside = {
      obstacle(-3.0, 1.5, 0.1, 0.0, 0.1), obstacle(10.0, 1.0, 0.2, 0.1, 0.2),
      obstacle(2.0, -5.0, 0.1, 0.0, 0.3), obstacle(2.0, 9.0, 0.3, 0.0, 0.1)};
  Grid ref(geo, 1.0f);
  rasterize_recognized_reference(ref.view(), outside, BeliefParams{});
  EXPECT_EQ(max_value(ref), 0.0f);
  check_all_targets(geo, outside, BeliefParams{});

  const std::vector<RecognizedObstacle> partly = {obstacle(-0.3, 1.5, 0.1, 0.0, 0.1),
                                                  obstacle(4.2, 3.1, 0.2, 0.1, 0.2),
                                                  obstacle(2.0, -0.5, 0.1, 0.0, 0.3)};
  rasterize_recognized_reference(ref.view(), partly, BeliefParams{});
  EXPECT_GT(max_value(ref), 0.1f);
  check_all_targets(geo, partly, BeliefParams{});
}

TEST(RecognizedRaster, MoreObstaclesThanOneChunk) {
  std::mt19937 rng(99);
  const GridGeometry geo =
      test::geometry().with_cells(70, 50).with_resolution(0.1).with_origin(5.0, 5.0);
  check_all_targets(geo, random_obstacles(rng, geo, 75), small_growth_params());
}

// A view over caller memory with a stride that is not a multiple of the
// vector length and an unaligned start: the floats between rows stay as they
// were.
TEST(RecognizedRaster, UnalignedViewLeavesGapsAlone) {
  const GridGeometry geo =
      test::geometry().with_cells(21, 9).with_resolution(0.1).with_origin(0.0, 0.0);
  const std::ptrdiff_t stride = 23;
  const std::vector<RecognizedObstacle> obs = {obstacle(1.0, 0.4, 0.3, 0.1, 0.2),
                                               obstacle(2.05, 0.9, 0.01, 0.0, 0.01)};
  Grid ref(geo);
  rasterize_recognized_reference(ref.view(), obs, BeliefParams{});
  for_each_target([&](const std::string&) {
    std::vector<float> buffer(1 + stride * geo.ny + 8, 42.0f);
    GridView view(buffer.data() + 1, stride, geo);
    rasterize_recognized(view, obs, BeliefParams{});
    Grid fast(geo);
    for (int j = 0; j < geo.ny; ++j)
      for (int i = 0; i < geo.nx; ++i) fast(i, j) = view(i, j);
    expect_close(fast, ref);
    EXPECT_EQ(buffer[0], 42.0f);
    for (int j = 0; j < geo.ny; ++j)
      for (std::ptrdiff_t i = geo.nx; i < stride; ++i) EXPECT_EQ(view.row(j)[i], 42.0f);
    for (std::size_t k = 1 + stride * geo.ny; k < buffer.size(); ++k) EXPECT_EQ(buffer[k], 42.0f);
  });
}

// Cells that lie exactly on the 4σ circle (exact binary coordinates): the
// fast path must make the reference's decision (a wrong one is an error of
// e^{-8} ≈ 3.4e-4 of the peak, far above the tolerance).
TEST(RecognizedRaster, CellsOnTheCutMatchTheReference) {
  for (const double origin : {0.0, 1000.0}) {
    const GridGeometry geo =
        test::geometry().with_cells(41, 41).with_resolution(0.125).with_origin(origin, origin);
    // Mean at the centre of cell (20, 20); Σ = 0.25 I: cells (20 ± 16, 20)
    // and (20, 20 ± 16) are at Mahalanobis distance exactly 4.
    const std::vector<RecognizedObstacle> obs = {
        obstacle(origin + 20.5 * 0.125, origin + 20.5 * 0.125, 0.25, 0.0, 0.25)};
    Grid ref(geo);
    rasterize_recognized_reference(ref.view(), obs, BeliefParams{});
    const double on_cut = 1.0 / (2.0 * std::numbers::pi * 0.25) * std::exp(-8.0);
    EXPECT_NEAR(ref(36, 20), on_cut, 1e-6 * on_cut);
    EXPECT_NEAR(ref(20, 4), on_cut, 1e-6 * on_cut);
    EXPECT_EQ(ref(37, 20), 0.0f);
    EXPECT_EQ(ref(20, 3), 0.0f);
    for_each_target([&](const std::string&) {
      Grid fast(geo);
      rasterize_recognized(fast.view(), obs, BeliefParams{});
      expect_close(fast, ref);
      EXPECT_GT(fast(36, 20), 0.0f);
      EXPECT_GT(fast(4, 20), 0.0f);
      EXPECT_EQ(fast(37, 20), 0.0f);
    });
  }
  // Σ = s·I with s = (n·res)²/16: cells (c ± n, c) and (c, c ± n) are within
  // a few double ulps of the cut, while float arithmetic is off by ~1e-7
  // relative and would fall on either side at random.
  int cases = 0;
  for (const double origin : {0.0, 1000.0, -333.3}) {
    for (const double res : {0.1, 0.07}) {
      for (const int n : {5, 7, 11, 13, 17, 19}) {
        const int c = 24;
        const GridGeometry geo = test::geometry()
                                     .with_cells(2 * c + 1, 2 * c + 1)
                                     .with_resolution(res)
                                     .with_origin(origin, origin);
        const double s = (n * res) * (n * res) / 16.0;
        const std::vector<RecognizedObstacle> obs = {
            obstacle(geo.cell_centre_x(c), geo.cell_centre_y(c), s, 0.0, s)};
        Grid ref(geo);
        rasterize_recognized_reference(ref.view(), obs, BeliefParams{});
        for_each_target([&](const std::string&) {
          Grid fast(geo);
          rasterize_recognized(fast.view(), obs, BeliefParams{});
          expect_close(fast, ref);
          for (const auto& [i, j] : {std::pair{c + n, c}, std::pair{c - n, c}, std::pair{c, c + n},
                                     std::pair{c, c - n}}) {
            EXPECT_EQ(fast(i, j) > 0.0f, ref(i, j) > 0.0f) << i << ", " << j;
          }
        });
        ++cases;
      }
    }
  }
  EXPECT_EQ(cases, 36);
}

// Nonzero exactly where the Mahalanobis distance is within the cut.
TEST(RecognizedRaster, ZeroBeyondTheCut) {
  const GridGeometry geo =
      test::geometry().with_cells(120, 110).with_resolution(0.1).with_origin(0.0, 0.0);
  const double sxx = 0.5, sxy = 0.3, syy = 0.4;
  const double det = sxx * syy - sxy * sxy;
  BeliefParams params;
  params.truncation_sigmas = 4.5;
  const std::vector<RecognizedObstacle> obs = {obstacle(6.02, 5.47, sxx, sxy, syy)};
  Grid ref(geo);
  rasterize_recognized_reference(ref.view(), obs, params);
  int inside = 0;
  for_each_target([&](const std::string&) {
    Grid fast(geo);
    rasterize_recognized(fast.view(), obs, params);
    inside = 0;
    for (int j = 0; j < geo.ny; ++j) {
      for (int i = 0; i < geo.nx; ++i) {
        const double dx = geo.cell_centre_x(i) - 6.02, dy = geo.cell_centre_y(j) - 5.47;
        const double q = (syy * dx * dx - 2 * sxy * dx * dy + sxx * dy * dy) / det;
        if (std::abs(q - 4.5 * 4.5) < 1e-9) continue;
        const bool expect_inside = q < 4.5 * 4.5;
        inside += expect_inside;
        EXPECT_EQ(ref(i, j) > 0.0f, expect_inside) << i << ", " << j;
        EXPECT_EQ(fast(i, j) > 0.0f, expect_inside) << i << ", " << j;
      }
    }
  });
  EXPECT_GT(inside, 1000);
}

// Σ M_r·res² ≈ 1 for a Gaussian well inside the grid (the 4σ cut loses
// e^{-8} ≈ 3.4e-4 of the mass; the midpoint sum is exact to ~1e-12 for σ >= 3
// cells).
TEST(RecognizedRaster, MassIsOne) {
  const double res = 0.1;
  const GridGeometry geo =
      test::geometry().with_cells(90, 80).with_resolution(res).with_origin(0.0, 0.0);
  struct Case {
    double cxx, cxy, cyy;
  };
  const Case cases[] = {{0.09, 0.0, 0.09}, {0.25, 0.0, 0.25}, {0.3, 0.2, 0.25}, {0.5, -0.2, 0.12}};
  for (const Case& c : cases) {
    const std::vector<RecognizedObstacle> obs = {obstacle(4.53, 3.98, c.cxx, c.cxy, c.cyy)};
    Grid ref(geo);
    rasterize_recognized_reference(ref.view(), obs, BeliefParams{});
    EXPECT_NEAR(sum_value(ref) * res * res, 1.0, 1e-3);
    for_each_target([&](const std::string&) {
      Grid fast(geo);
      rasterize_recognized(fast.view(), obs, BeliefParams{});
      EXPECT_NEAR(sum_value(fast) * res * res, 1.0, 1e-3);
    });
  }
}

// A Gaussian centred on the grid centre with diagonal covariance gives a
// raster symmetric under x and y flips; with exact binary coordinates the
// symmetry is exact.
TEST(RecognizedRaster, FlipSymmetric) {
  for (const double res : {0.125, 0.1}) {
    const GridGeometry geo =
        test::geometry().with_cells(41, 40).with_resolution(res).with_origin(0.0, 0.0);
    const std::vector<RecognizedObstacle> obs = {obstacle(
        geo.width() / 2, geo.height() / 2, 0.3 * res * res * 100, 0.0, 0.5 * res * res * 100)};
    auto check = [&](const Grid& g) {
      const double tol = res == 0.125 ? 0.0 : 1e-6 * max_value(g);
      EXPECT_GT(max_value(g), 0.0f);
      for (int j = 0; j < geo.ny; ++j) {
        for (int i = 0; i < geo.nx; ++i) {
          ASSERT_NEAR(g(i, j), g(geo.nx - 1 - i, j), tol) << i << ", " << j;
          ASSERT_NEAR(g(i, j), g(i, geo.ny - 1 - j), tol) << i << ", " << j;
        }
      }
    };
    Grid ref(geo);
    rasterize_recognized_reference(ref.view(), obs, BeliefParams{});
    check(ref);
    for_each_target([&](const std::string&) {
      Grid fast(geo);
      rasterize_recognized(fast.view(), obs, BeliefParams{});
      check(fast);
    });
  }
}

// The raster's second moment is Σ_o = P_o + ½σ_a t_o² I within 2%, so the
// spread grows with the age t_o.
TEST(RecognizedRaster, AgeGrowsTheSpread) {
  const double res = 0.1;
  const GridGeometry geo =
      test::geometry().with_cells(200, 200).with_resolution(res).with_origin(-10.0, -10.0);
  BeliefParams params;
  params.sigma_a = 2.0;
  double previous_trace = 0.0;
  for (const double age : {0.0, 1.0, 2.0}) {
    SCOPED_TRACE("age " + std::to_string(age));
    const std::vector<RecognizedObstacle> obs = {obstacle(0.13, -0.21, 0.3, 0.1, 0.2, age)};
    const double growth = 0.5 * params.sigma_a * age * age;
    const double sxx = 0.3 + growth, sxy = 0.1, syy = 0.2 + growth;
    auto moments = [&](const Grid& g) {
      double m0 = 0, mx = 0, my = 0;
      for (int j = 0; j < geo.ny; ++j)
        for (int i = 0; i < geo.nx; ++i) {
          m0 += g(i, j);
          mx += g(i, j) * geo.cell_centre_x(i);
          my += g(i, j) * geo.cell_centre_y(j);
        }
      mx /= m0;
      my /= m0;
      double cxx = 0, cxy = 0, cyy = 0;
      for (int j = 0; j < geo.ny; ++j)
        for (int i = 0; i < geo.nx; ++i) {
          const double dx = geo.cell_centre_x(i) - mx, dy = geo.cell_centre_y(j) - my;
          cxx += g(i, j) * dx * dx;
          cxy += g(i, j) * dx * dy;
          cyy += g(i, j) * dy * dy;
        }
      EXPECT_NEAR(mx, 0.13, 1e-3);
      EXPECT_NEAR(my, -0.21, 1e-3);
      const double scale = std::sqrt(sxx * syy);
      EXPECT_NEAR(cxx / m0, sxx, 0.02 * sxx);
      EXPECT_NEAR(cyy / m0, syy, 0.02 * syy);
      EXPECT_NEAR(cxy / m0, sxy, 0.02 * scale);
      return (cxx + cyy) / m0;
    };
    Grid ref(geo);
    rasterize_recognized_reference(ref.view(), obs, params);
    const double trace = moments(ref);
    EXPECT_GT(trace, previous_trace + 0.5 * std::max(age, 0.1));
    previous_trace = trace;
    for_each_target([&](const std::string&) {
      Grid fast(geo);
      rasterize_recognized(fast.view(), obs, params);
      moments(fast);
    });
  }
}

// P_o = 0 and t_o = 0 (a Dirac), or a rank-1 P_o: the eigenvalue floor
// (res/2)² gives a finite raster of mass ~1.
TEST(RecognizedRaster, SingularCovarianceIsRegularised) {
  const double res = 0.1;
  const GridGeometry geo =
      test::geometry().with_cells(50, 50).with_resolution(res).with_origin(0.0, 0.0);
  BeliefParams no_growth;
  no_growth.sigma_a = 0.0;
  const std::vector<std::vector<RecognizedObstacle>> cases = {
      {obstacle(2.5, 2.5, 0.0, 0.0, 0.0)},
      {obstacle(2.44, 2.51, 0.0, 0.0, 0.0, 3.0)},  // aged, but σ_a = 0
      {obstacle(2.5, 2.5, 0.5, 0.5, 0.5)},         // rank 1, along the diagonal
      {obstacle(2.5, 2.5, 0.4, 0.0, 0.0)},         // rank 1, along x
      {obstacle(2.5, 2.5, 1e-30, 0.0, 1e-30)}};
  for (const auto& obs : cases) {
    Grid ref(geo);
    rasterize_recognized_reference(ref.view(), obs, no_growth);
    const double peak = max_value(ref);
    EXPECT_TRUE(std::isfinite(peak));
    EXPECT_GT(peak, 0.0);
    // The floored Gaussian has det Σ >= (res/2)⁴: peak <= 1/(2π·(res/2)²).
    EXPECT_LE(peak, 1.0 / (2 * std::numbers::pi * 0.25 * res * res) * (1 + 1e-6));
    EXPECT_NEAR(sum_value(ref) * res * res, 1.0, 0.05);
    for_each_target([&](const std::string&) {
      Grid fast(geo);
      rasterize_recognized(fast.view(), obs, no_growth);
      for (int j = 0; j < geo.ny; ++j)
        for (int i = 0; i < geo.nx; ++i) ASSERT_TRUE(std::isfinite(fast(i, j)));
      expect_close(fast, ref);
    });
  }
}

// Extreme but valid inputs: huge covariance, huge age, tiny cells.
TEST(RecognizedRaster, ExtremeValidInputsStayFinite) {
  const std::vector<RecognizedObstacle> obs = {obstacle(0.0, 0.0, 1e12, 1e12 * 0.999999, 1e12, 1e6),
                                               obstacle(1e9, -1e9, 0, 0, 0),
                                               obstacle(0.0, 0.0, 1e12, 0.0, 0.0)};
  BeliefParams params;
  params.sigma_a = 1e6;
  for (const auto& geo :
       {test::geometry().with_cells(30, 30).with_resolution(1e-6).with_origin(-1.0, -1.0),
        test::geometry().with_cells(30, 30).with_resolution(1e6).with_origin(-1e7, -1e7),
        test::geometry().with_cells(30, 30).with_resolution(0.1).with_origin(-1e300, 1e300)}) {
    Grid ref(geo), fast(geo);
    rasterize_recognized_reference(ref.view(), obs, params);
    rasterize_recognized(fast.view(), obs, params);
    for (int j = 0; j < geo.ny; ++j)
      for (int i = 0; i < geo.nx; ++i) {
        ASSERT_TRUE(std::isfinite(ref(i, j)));
        ASSERT_TRUE(std::isfinite(fast(i, j)));
      }
    expect_close(fast, ref);
  }
}

template <typename F>
void expect_invalid(F&& f, const std::string& fragment) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected one naming " << fragment;
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos)
        << "message '" << e.what() << "' does not name " << fragment;
  }
}

TEST(RecognizedRaster, ValidationNamesTheField) {
  const double nan = std::nan("");
  const double inf = INFINITY;
  std::vector<std::pair<std::string, RecognizedObstacle>> cases;
  auto add = [&](const std::string& field, auto spoil) {
    RecognizedObstacle o = obstacle(1.0, 1.0, 0.1, 0.0, 0.1, 0.5);
    spoil(o);
    cases.emplace_back("obstacles[3]." + field, o);
  };
  add("x", [&](RecognizedObstacle& o) { o.x = nan; });
  add("y", [&](RecognizedObstacle& o) { o.y = inf; });
  add("vx", [&](RecognizedObstacle& o) { o.vx = nan; });
  add("vy", [&](RecognizedObstacle& o) { o.vy = -inf; });
  add("cov_xx", [&](RecognizedObstacle& o) { o.cov_xx = -0.1; });
  add("cov_xx", [&](RecognizedObstacle& o) { o.cov_xx = nan; });
  add("cov_yy", [&](RecognizedObstacle& o) { o.cov_yy = -1e-9; });
  add("cov_xy", [&](RecognizedObstacle& o) { o.cov_xy = nan; });
  add("cov_xy", [&](RecognizedObstacle& o) { o.cov_xy = 0.2; });  // det < 0
  add("cov_xy", [&](RecognizedObstacle& o) {
    o.cov_xx = o.cov_yy = 0.0;
    o.cov_xy = 1e-6;
  });
  add("age_s", [&](RecognizedObstacle& o) { o.age_s = -0.1; });
  add("age_s", [&](RecognizedObstacle& o) { o.age_s = inf; });
  add("radius", [&](RecognizedObstacle& o) { o.radius = -1.0; });
  add("radius", [&](RecognizedObstacle& o) { o.radius = nan; });
  const GridGeometry geo =
      test::geometry().with_cells(8, 8).with_resolution(0.1).with_origin(0.0, 0.0);
  for (const auto& [fragment, bad] : cases) {
    SCOPED_TRACE(fragment);
    std::vector<RecognizedObstacle> obs(4, obstacle(0.5, 0.5, 0.1, 0.0, 0.1));
    obs[3] = bad;
    Grid g(geo, 7.0f);
    expect_invalid([&] { validate_obstacles(obs); }, fragment);
    expect_invalid([&] { rasterize_recognized_reference(g.view(), obs, BeliefParams{}); },
                   fragment);
    expect_invalid([&] { rasterize_recognized(g.view(), obs, BeliefParams{}); }, fragment);
    EXPECT_EQ(g(0, 0), 7.0f);  // nothing written before validation fails
  }
  // A covariance that is PSD up to rounding is accepted.
  EXPECT_NO_THROW(
      validate_obstacles(std::vector<RecognizedObstacle>{obstacle(0, 0, 1.0, 1.0 + 1e-12, 1.0)}));

  std::vector<RecognizedObstacle> ok = {obstacle(0.5, 0.5, 0.1, 0.0, 0.1)};
  Grid g(geo);
  BeliefParams bad_params;
  bad_params.truncation_sigmas = 3.0;
  expect_invalid([&] { rasterize_recognized(g.view(), ok, bad_params); },
                 "BeliefParams.truncation_sigmas");
  expect_invalid([&] { rasterize_recognized_reference(g.view(), ok, bad_params); },
                 "BeliefParams.truncation_sigmas");
  bad_params = BeliefParams{};
  bad_params.sigma_a = -1.0;
  expect_invalid([&] { rasterize_recognized(g.view(), ok, bad_params); }, "BeliefParams.sigma_a");
  GridView bad_view(g.data(), g.stride(),
                    test::geometry().with_cells(8, 8).with_resolution(-0.1).with_origin(0.0, 0.0));
  expect_invalid([&] { rasterize_recognized(bad_view, ok, BeliefParams{}); }, "resolution");
  GridView null_view(nullptr, 16, geo);
  expect_invalid([&] { rasterize_recognized(null_view, ok, BeliefParams{}); }, "recognized_belief");
  GridView short_stride(g.data(), 4, geo);
  expect_invalid([&] { rasterize_recognized(short_stride, ok, BeliefParams{}); },
                 "recognized_belief.stride");
}

TEST(RecognizedRaster, OneAndTwoThreadsBitIdentical) {
  std::mt19937 rng(4242);
  const GridGeometry geo =
      test::geometry().with_cells(301, 203).with_resolution(0.1).with_origin(1000.0, 2000.0);
  const auto obs = random_obstacles(rng, geo, 40);
  const BeliefParams params = small_growth_params();
  for_each_target([&](const std::string&) {
    Grid one(geo), two(geo);
    with_threads(1, [&] { rasterize_recognized(one.view(), obs, params); });
    with_threads(2, [&] { rasterize_recognized(two.view(), obs, params); });
    EXPECT_GT(max_value(one), 0.0f);
    for (int j = 0; j < geo.ny; ++j)
      ASSERT_EQ(std::memcmp(one.row(j), two.row(j), sizeof(float) * geo.nx), 0) << "row " << j;
  });
}

}  // namespace
}  // namespace spot

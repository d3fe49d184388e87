// Tests for the visibility kernels (docs/model.md V1–V3): the fast span walk
// against the per-cell reference (exact equality) on random and adversarial
// poses, both against an independent atan2 oracle, occluders in every octant,
// FoV edges, the r_min hole, thread-count independence, the depth-image
// conversion against analytic walls and against its reference, and input
// validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "kernels/visibility/point_visibility.hpp"
#include "spot/error.hpp"
#include "spot/visibility.hpp"
#include "tests/common/targets.hpp"
#include "tests/common/test_geometry.hpp"

namespace spot {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kInf = std::numeric_limits<float>::infinity();

// A grid of distinct values in (0, 1) so that "unchanged" is observable.
Grid patterned(const GridGeometry& g, unsigned seed) {
  Grid grid(g);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.1f, 0.9f);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) grid(i, j) = u(rng);
  return grid;
}

// Number of cells where a and b differ (bitwise on the value).
long differing_cells(const Grid& a, const Grid& b) {
  long n = 0;
  for (int j = 0; j < a.ny(); ++j)
    for (int i = 0; i < a.nx(); ++i) n += a(i, j) != b(i, j);
  return n;
}

long count_value(const Grid& g, float v) {
  long n = 0;
  for (int j = 0; j < g.ny(); ++j)
    for (int i = 0; i < g.nx(); ++i) n += g(i, j) == v;
  return n;
}

Grid mask_ref(const GridGeometry& g, const CameraPose2D& c, const FovParams& f,
              const std::vector<float>& r) {
  Grid m(g, 0.0f);
  mark_visible_reference(m.view(), c, f, r);
  return m;
}

Grid mask_fast(const GridGeometry& g, const CameraPose2D& c, const FovParams& f,
               const std::vector<float>& r) {
  Grid m(g, 0.0f);
  mark_visible(m.view(), c, f, r);
  return m;
}

// Independent oracle for V2 by atan2: 1 visible, 0 not, −1 within 1e-9 of a
// decision boundary (range, FoV edge, bin edge, return distance).
int oracle(const GridGeometry& g, int i, int j, const CameraPose2D& c, const FovParams& f,
           const std::vector<float>& ranges) {
  constexpr double eps = 1e-9;
  const double dx = g.cell_centre_x(i) - c.x, dy = g.cell_centre_y(j) - c.y;
  const double r = std::hypot(dx, dy);
  if (std::abs(r - f.range_min) < eps || std::abs(r - f.range_max) < eps) return -1;
  if (r < f.range_min || r > f.range_max) return 0;
  const double hfov = f.hfov_deg * kPi / 180.0;
  const double rel = std::remainder(std::atan2(dy, dx) - c.yaw, 2.0 * kPi);
  if (std::abs(std::abs(rel) - 0.5 * hfov) < eps) return -1;
  if (std::abs(rel) > 0.5 * hfov) return 0;
  const int n = static_cast<int>(ranges.size());
  const double x = (rel + 0.5 * hfov) / (hfov / n);
  if (std::abs(x - std::round(x)) * (hfov / n) < eps) return -1;
  const int b = std::min(n - 1, static_cast<int>(std::floor(x)));
  const double range = ranges[b];
  if (std::abs(r - range) < eps) return -1;
  return r < range ? 1 : 0;
}

// Cells where the mask disagrees with the oracle (boundary cells skipped).
long oracle_mismatches(const Grid& mask, const CameraPose2D& c, const FovParams& f,
                       const std::vector<float>& ranges) {
  long bad = 0;
  for (int j = 0; j < mask.ny(); ++j)
    for (int i = 0; i < mask.nx(); ++i) {
      const int o = oracle(mask.geometry(), i, j, c, f, ranges);
      if (o >= 0 && (mask(i, j) == 1.0f) != (o == 1)) ++bad;
    }
  return bad;
}

struct Case {
  GridGeometry g;
  CameraPose2D camera;
  FovParams fov;
  std::vector<float> ranges;
};

Case random_case(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  static const int sizes[][2] = {{0, 0}, {1, 1},   {17, 5},  {1, 33},   {33, 1},
                                 {0, 7}, {15, 17}, {64, 48}, {121, 97}, {200, 150}};
  Case c;
  const auto& s = sizes[rng() % (sizeof sizes / sizeof sizes[0])];
  const double res = std::array<double, 4>{0.1, 0.05, 0.37, 0.013}[rng() % 4];
  c.g = test::geometry()
            .with_cells(s[0], s[1])
            .with_resolution(res)
            .with_origin(-5.0 + 10.0 * u(rng), -5.0 + 10.0 * u(rng));
  c.fov.hfov_deg = u(rng) < 0.2 ? 179.9 : 1.0 + 178.0 * u(rng);
  c.fov.range_min = u(rng) < 0.3 ? 0.0 : 0.5 * u(rng) * s[0] * res;
  c.fov.range_max = c.fov.range_min + 0.01 + u(rng) * 0.8 * std::max(s[0], s[1]) * res;
  // Camera anywhere around the grid; sometimes exactly on a cell centre.
  c.camera.x = c.g.origin_x + (-0.3 + 1.6 * u(rng)) * c.g.width();
  c.camera.y = c.g.origin_y + (-0.3 + 1.6 * u(rng)) * c.g.height();
  if (u(rng) < 0.3 && s[0] > 0 && s[1] > 0) {
    c.camera.x = c.g.cell_centre_x(static_cast<int>(rng() % s[0]));
    c.camera.y = c.g.cell_centre_y(static_cast<int>(rng() % s[1]));
  }
  const double special[] = {0.0, kPi, -kPi, kPi / 2, -kPi / 2, kPi / 4, 3 * kPi / 4};
  c.camera.yaw = u(rng) < 0.3 ? special[rng() % 7] : -4.0 * kPi + 8.0 * kPi * u(rng);
  const int n = 1 + static_cast<int>(rng() % 200);
  c.ranges.resize(n);
  for (float& r : c.ranges) {
    const double p = u(rng);
    r = p < 0.4 ? kInf : p < 0.45 ? 0.0f : static_cast<float>(u(rng) * c.fov.range_max * 1.2);
  }
  return c;
}

// The core property: the fast kernels equal the reference exactly, and both
// match the oracle away from decision boundaries.
TEST(Visibility, FastEqualsReferenceOnRandomCases) {
  std::mt19937 rng(7);
  std::vector<Case> cases;
  for (int k = 0; k < 400; ++k) cases.push_back(random_case(rng));
  long visible_total = 0;
  spot::test::for_each_target([&](const std::string&) {
    for (std::size_t k = 0; k < cases.size(); ++k) {
      const Case& c = cases[k];
      SCOPED_TRACE("case " + std::to_string(k));
      const Grid ref = mask_ref(c.g, c.camera, c.fov, c.ranges);
      const Grid fast = mask_fast(c.g, c.camera, c.fov, c.ranges);
      ASSERT_EQ(differing_cells(ref, fast), 0);
      visible_total += count_value(ref, 1.0f);

      Grid belief_ref = patterned(c.g, static_cast<unsigned>(k));
      Grid belief_fast = belief_ref;
      const Grid before = belief_ref;
      clear_visible_reference(belief_ref.view(), c.camera, c.fov, c.ranges);
      clear_visible(belief_fast.view(), c.camera, c.fov, c.ranges);
      ASSERT_EQ(differing_cells(belief_ref, belief_fast), 0);
      // Cleared exactly the marked cells; the others are unchanged.
      for (int j = 0; j < c.g.ny; ++j)
        for (int i = 0; i < c.g.nx; ++i)
          ASSERT_EQ(belief_fast(i, j), ref(i, j) == 1.0f ? 0.0f : before(i, j));
    }
  });
  EXPECT_GT(visible_total, 10000);  // the cases are not trivially empty
}

// The centre of cell i as the kernel computes it, origin + (i + ½)·res,
// rounded as there: without FMA contraction (visibility.cc), which GCC would
// otherwise apply here where the target has FMA (aarch64: a fused
// multiply-add rounds once and moves a centre on a FoV boundary across it).
// Not inlined, so that the caller's contraction cannot reach it.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC push_options
#pragma GCC optimize("fp-contract=off")
#endif
[[gnu::noinline]] double cell_centre_unfused(double origin, int i, double resolution) {
#if defined(__clang__)
#pragma clang fp contract(off)
#endif
  return origin + (i + 0.5) * resolution;
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC pop_options
#endif

// The one FoV test at points (kernels/visibility/point_visibility.hpp, the
// planner's tracker uses it): at a cell centre it answers what mark_visible
// marks there, exactly, boundaries included.
TEST(Visibility, PointVisibilityEqualsMarkVisibleAtCellCentres) {
  std::mt19937 rng(13);
  long visible_total = 0;
  for (int k = 0; k < 300; ++k) {
    const Case c = random_case(rng);
    SCOPED_TRACE("case " + std::to_string(k));
    const Grid ref = mask_ref(c.g, c.camera, c.fov, c.ranges);
    const visibility_internal::PointVisibility fov(c.camera, c.fov, c.ranges);
    for (int j = 0; j < c.g.ny; ++j)
      for (int i = 0; i < c.g.nx; ++i) {
        // The centre as the kernel computes it (origin + (i + ½)·res).
        const double x = cell_centre_unfused(c.g.origin_x, i, c.g.resolution);
        const double y = cell_centre_unfused(c.g.origin_y, j, c.g.resolution);
        ASSERT_EQ(fov.visible(x, y), ref(i, j) == 1.0f) << "cell " << i << ", " << j;
        visible_total += ref(i, j) == 1.0f;
      }
  }
  EXPECT_GT(visible_total, 5000);  // the cases are not trivially empty
}

TEST(Visibility, ReferenceMatchesAtan2OracleAwayFromBoundaries) {
  std::mt19937 rng(11);
  for (int k = 0; k < 200; ++k) {
    const Case c = random_case(rng);
    SCOPED_TRACE("case " + std::to_string(k));
    EXPECT_EQ(
        oracle_mismatches(mask_ref(c.g, c.camera, c.fov, c.ranges), c.camera, c.fov, c.ranges), 0);
  }
}

TEST(Visibility, SpansAreTheMarkedCells) {
  std::mt19937 rng(3);
  std::vector<VisibleSpan> spans;
  for (int k = 0; k < 200; ++k) {
    const Case c = random_case(rng);
    visible_spans(c.g, c.camera, c.fov, c.ranges, spans);
    Grid from_spans(c.g, 0.0f);
    int last_row = -1, last_end = -1;
    for (const VisibleSpan& s : spans) {
      ASSERT_LT(s.begin, s.end);
      ASSERT_TRUE(s.row > last_row ||
                  (s.row == last_row && s.begin > last_end));  // maximal, sorted
      for (int i = s.begin; i < s.end; ++i) from_spans(i, s.row) = 1.0f;
      last_row = s.row;
      last_end = s.end;
    }
    ASSERT_EQ(differing_cells(from_spans, mask_ref(c.g, c.camera, c.fov, c.ranges)), 0)
        << "case " << k;
  }
}

// Camera exactly at a cell centre, yaw at the special angles: bin edges run
// exactly through rows/columns/diagonals of cell centres.
TEST(Visibility, EdgesThroughCellCentres) {
  // Exact binary fractions: cell (20, 20) is centred exactly on the camera.
  const GridGeometry g =
      test::geometry().with_cells(41, 41).with_resolution(0.125).with_origin(-2.5625, -2.5625);
  for (double yaw : {0.0, kPi / 2, kPi, -kPi, -kPi / 2, kPi / 4, -3 * kPi / 4}) {
    for (int n : {1, 2, 4, 8, 9, 90}) {
      for (double hfov : {90.0, 60.0, 87.0, 45.0}) {
        FovParams f;
        f.hfov_deg = hfov;
        f.range_min = 0.0;
        f.range_max = 1.8;
        std::vector<float> r(n, kInf);
        for (int b = 0; b < n; b += 3) r[b] = 1.0f;
        const CameraPose2D c{0.0, 0.0, yaw};
        const Grid ref = mask_ref(g, c, f, r);
        ASSERT_EQ(differing_cells(ref, mask_fast(g, c, f, r)), 0) << yaw << " " << n << " " << hfov;
        EXPECT_EQ(ref(20, 20), 0.0f);  // the camera's own cell is never visible
        EXPECT_EQ(oracle_mismatches(ref, c, f, r), 0);
      }
    }
  }
}

// Narrow bins: just above the SIMD guess's limit (1e-4 rad) and below it
// (the scalar row walk), with many bins and occluders.
TEST(Visibility, NarrowBinsAtAndBelowTheSimdGuessLimit) {
  const GridGeometry g =
      test::geometry().with_cells(301, 301).with_resolution(0.01).with_origin(-1.505, -1.505);
  std::mt19937 rng(13);
  for (double hfov : {11.8, 11.4, 5.0, 0.5}) {  // 2048 bins: 1.006e-4, 9.7e-5, ... rad
    FovParams f;
    f.hfov_deg = hfov;
    f.range_min = 0.1;
    f.range_max = 1.4;
    std::vector<float> r(kMaxAzimuthBins);
    for (float& x : r) x = rng() % 2 ? kInf : static_cast<float>(0.1 + (rng() % 1000) * 0.0013);
    for (double yaw : {0.0, 1.0, -2.5}) {
      const CameraPose2D c{0.001, -0.002, yaw};
      spot::test::for_each_target([&](const std::string&) {
        const Grid ref = mask_ref(g, c, f, r);
        ASSERT_EQ(differing_cells(ref, mask_fast(g, c, f, r)), 0) << hfov << " " << yaw;
        EXPECT_GT(count_value(ref, 1.0f), 20);
      });
    }
  }
}

// A cell exactly on an inner bin edge belongs to the bin on its
// counter-clockwise side: yaw 0 and a power-of-two bin count put edge
// a_{n/2} exactly on +x. 2 bins of 45° (the SIMD bin guess) and 2048 bins
// of 5°/2048 (below the guess's limit: the scalar row walk), on every target
// and in the reference, each checked against the rule itself.
TEST(Visibility, CellOnBinEdgeBelongsToCounterClockwiseBin) {
  const GridGeometry g = test::geometry().with_cells(41, 41).with_resolution(0.125).with_origin(
      -2.5625, -2.5625);  // cell (20, 20) at 0
  for (const auto& bins : {std::pair{90.0, 2}, std::pair{5.0, 2048}}) {
    // Plain copies, not structured bindings: clang 14 (the tsan preset)
    // cannot capture a structured binding in a lambda.
    const double hfov = bins.first;
    const int n = bins.second;
    SCOPED_TRACE(std::to_string(n) + " bins");
    FovParams f;
    f.hfov_deg = hfov;
    f.range_min = 0.0;
    f.range_max = 1.8;
    const CameraPose2D c{0.0, 0.0, 0.0};
    std::vector<float> upper_blocked(n, kInf), lower_blocked(n, kInf);
    for (int b = n / 2; b < n; ++b) upper_blocked[b] = 0.0f;
    for (int b = 0; b < n / 2; ++b) lower_blocked[b] = 0.0f;
    const auto check = [&](const Grid& a, const Grid& b) {
      for (int i = 21; i <= 34; ++i) {  // the +x axis through the camera, up to r_max
        EXPECT_EQ(a(i, 20), 0.0f) << i;
        EXPECT_EQ(b(i, 20), 1.0f) << i;
      }
      if (n == 2) {
        EXPECT_EQ(a(30, 21), 0.0f);  // just above the axis: bin 1
        EXPECT_EQ(a(30, 19), 1.0f);  // just below: bin 0
      }
    };
    check(mask_ref(g, c, f, upper_blocked), mask_ref(g, c, f, lower_blocked));
    spot::test::for_each_target([&](const std::string&) {
      check(mask_fast(g, c, f, upper_blocked), mask_fast(g, c, f, lower_blocked));
    });
  }
}

// The FoV wedge is closed on its clockwise edge and open on its
// counter-clockwise one (cross(e_0, d) >= 0 > cross(e_n, d)): yaw = ±hfov/2
// puts e_0, resp. e_n, exactly on +x (a power-of-two bin count keeps
// a_n = a_0 + n·hfov/n exact). Every target and the reference.
TEST(Visibility, CellOnFovEdgeIsInsideOnlyOnTheClockwiseEdge) {
  const GridGeometry g = test::geometry().with_cells(41, 41).with_resolution(0.125).with_origin(
      -2.5625, -2.5625);  // cell (20, 20) at 0
  for (const auto& [hfov_deg, n] : {std::pair{90.0, 4}, std::pair{60.0, 1}, std::pair{5.0, 2048}}) {
    SCOPED_TRACE(std::to_string(hfov_deg) + " deg, " + std::to_string(n) + " bins");
    FovParams f;
    f.hfov_deg = hfov_deg;
    f.range_min = 0.0;
    f.range_max = 1.8;
    const double hfov = f.hfov_deg * kPi / 180.0;  // as the kernel computes it
    const std::vector<float> r(n, kInf);
    const CameraPose2D clockwise_edge{0.0, 0.0, 0.5 * hfov},
        counter_clockwise_edge{0.0, 0.0, -0.5 * hfov};
    const auto check = [&](const Grid& inside, const Grid& outside) {
      for (int i = 21; i <= 34; ++i) {  // the +x axis through the camera, up to r_max
        EXPECT_EQ(inside(i, 20), 1.0f) << i;
        EXPECT_EQ(outside(i, 20), 0.0f) << i;
      }
    };
    check(mask_ref(g, clockwise_edge, f, r), mask_ref(g, counter_clockwise_edge, f, r));
    spot::test::for_each_target([&](const std::string&) {
      check(mask_fast(g, clockwise_edge, f, r), mask_fast(g, counter_clockwise_edge, f, r));
    });
  }
}

// Nearest cell to a world point.
std::pair<int, int> cell_at(const GridGeometry& g, double x, double y) {
  return {g.cell_x(x), g.cell_y(y)};
}

// An occluder at 2 m in each of the 8 octant directions (and half-way between):
// cells in front of it are cleared, cells behind it stay, cells beside it (same
// distance, other bins) are cleared.
TEST(Visibility, OccludersInEveryOctant) {
  const GridGeometry g =
      test::geometry().with_cells(121, 121).with_resolution(0.1).with_origin(-6.05, -6.05);
  FovParams f;
  f.hfov_deg = 87.0;
  f.range_min = 0.2;
  f.range_max = 5.0;
  const int n = 87;  // 1° bins
  for (int k = 0; k < 16; ++k) {
    const double theta = k * kPi / 8.0;
    SCOPED_TRACE("bearing " + std::to_string(k * 22.5) + " deg");
    const CameraPose2D c{0.0, 0.0, theta};
    std::vector<float> r(n, kInf);
    for (int b = 43 - 5; b <= 43 + 5; ++b) r[b] = 2.0f;  // ±5° around the axis
    spot::test::for_each_target([&](const std::string&) {
      Grid belief(g, 0.2f);
      clear_visible(belief.view(), c, f, r);
      Grid belief_ref(g, 0.2f);
      clear_visible_reference(belief_ref.view(), c, f, r);
      ASSERT_EQ(differing_cells(belief, belief_ref), 0);
      const auto at = [&](double dist, double off_deg) {
        const double a = theta + off_deg * kPi / 180.0;
        const auto [i, j] = cell_at(g, dist * std::cos(a), dist * std::sin(a));
        return belief(i, j);
      };
      EXPECT_EQ(at(1.0, 0.0), 0.0f);  // in front of the occluder
      EXPECT_EQ(at(1.9, 2.0), 0.0f);
      EXPECT_EQ(at(2.3, 0.0), 0.2f);  // behind it
      EXPECT_EQ(at(4.0, -3.0), 0.2f);
      EXPECT_EQ(at(3.0, 20.0), 0.0f);  // beside it, same range: free bins
      EXPECT_EQ(at(3.0, -20.0), 0.0f);
      EXPECT_EQ(at(1.0, 180.0), 0.2f);  // behind the camera
      EXPECT_EQ(oracle_mismatches(mask_fast(g, c, f, r), c, f, r), 0);
    });
  }
}

// Cells just inside the FoV edges and r_max are visible, just outside are not;
// the r_min hole stays.
TEST(Visibility, FovEdgesAndRangeLimits) {
  const GridGeometry g =
      test::geometry().with_cells(401, 401).with_resolution(0.02).with_origin(-4.01, -4.01);
  FovParams f;
  f.hfov_deg = 60.0;
  f.range_min = 0.5;
  f.range_max = 3.0;
  for (double yaw : {0.3, -2.0, kPi}) {
    const CameraPose2D c{0.0, 0.0, yaw};
    const std::vector<float> r(64, kInf);
    const Grid m = mask_fast(g, c, f, r);
    ASSERT_EQ(differing_cells(m, mask_ref(g, c, f, r)), 0);
    const auto at = [&](double dist, double off_deg) {
      const double a = yaw + off_deg * kPi / 180.0;
      const auto [i, j] = cell_at(g, dist * std::cos(a), dist * std::sin(a));
      return m(i, j);
    };
    EXPECT_EQ(at(2.0, 29.0), 1.0f);
    EXPECT_EQ(at(2.0, -29.0), 1.0f);
    EXPECT_EQ(at(2.0, 31.5), 0.0f);
    EXPECT_EQ(at(2.0, -31.5), 0.0f);
    EXPECT_EQ(at(2.95, 0.0), 1.0f);
    EXPECT_EQ(at(3.05, 0.0), 0.0f);
    EXPECT_EQ(at(0.55, 10.0), 1.0f);
    EXPECT_EQ(at(0.45, 10.0), 0.0f);  // inside the r_min hole
    EXPECT_EQ(at(0.2, 0.0), 0.0f);
    EXPECT_EQ(oracle_mismatches(m, c, f, r), 0);
    // Every cell whose centre is nearer than r_min is unmarked.
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        if (std::hypot(g.cell_centre_x(i), g.cell_centre_y(j)) < 0.5) {
          ASSERT_EQ(m(i, j), 0.0f);
        }
  }
}

TEST(Visibility, DegenerateGridsAndCameraOutside) {
  FovParams f;
  const std::vector<float> r(100, kInf);
  for (const auto& [nx, ny] : std::vector<std::pair<int, int>>{{0, 0}, {0, 3}, {4, 0}}) {
    Grid m(test::geometry().with_cells(nx, ny), 0.0f);
    mark_visible(m.view(), {}, f, r);
    clear_visible(m.view(), {}, f, r);
    std::vector<VisibleSpan> spans{{1, 2, 3}};
    visible_spans(m.geometry(), {}, f, r, spans);
    EXPECT_TRUE(spans.empty());
  }
  // 1×1 grid: cell centre at (0.05, 0.05); camera 1 m away looking at it.
  const GridGeometry one = test::geometry().with_cells(1, 1);
  const CameraPose2D looking{-0.95, 0.05, 0.0}, away{-0.95, 0.05, kPi};
  EXPECT_EQ(mask_fast(one, looking, f, r)(0, 0), 1.0f);
  EXPECT_EQ(mask_fast(one, away, f, r)(0, 0), 0.0f);
  // Camera far outside the grid, facing it and facing away.
  const GridGeometry g = test::geometry().with_cells(50, 50);
  const CameraPose2D outside{-3.0, 2.5, 0.0}, far{-30.0, 2.5, 0.0};
  const Grid m = mask_fast(g, outside, f, r);
  EXPECT_GT(count_value(m, 1.0f), 100);
  EXPECT_EQ(differing_cells(m, mask_ref(g, outside, f, r)), 0);
  EXPECT_EQ(count_value(mask_fast(g, far, f, r), 1.0f), 0);
}

// The fast kernel goes parallel above ~65k sector cells; results are
// bit-identical for 1 and 2 threads, on a small and a large sector.
TEST(Visibility, ThreadCountDoesNotChangeResults) {
  std::mt19937 rng(5);
  const GridGeometry small =
      test::geometry().with_cells(400, 400).with_resolution(0.1).with_origin(-20.0, -20.0);
  const GridGeometry large =
      test::geometry().with_cells(1000, 1000).with_resolution(0.012).with_origin(-6.0, -6.0);
  for (const GridGeometry& g : {small, large}) {
    for (int k = 0; k < 3; ++k) {
      FovParams f;
      const CameraPose2D c{0.3 * k, -0.1 * k, 1.1 * k - 1.0};
      std::vector<float> r(128);
      for (float& x : r) x = rng() % 3 == 0 ? static_cast<float>(1.0 + rng() % 50 * 0.1) : kInf;
      Grid one(g, 0.2f), two(g, 0.2f);
      spot::test::with_threads(1, [&] { clear_visible(one.view(), c, f, r); });
      spot::test::with_threads(2, [&] { clear_visible(two.view(), c, f, r); });
      ASSERT_EQ(differing_cells(one, two), 0);
      Grid ref(g, 0.2f);
      clear_visible_reference(ref.view(), c, f, r);
      ASSERT_EQ(differing_cells(one, ref), 0);
      EXPECT_GT(count_value(one, 0.0f), 1000);
    }
  }
}

// Unaligned views (a sub-window of a larger grid) and huge/odd yaw values.
TEST(Visibility, SubViewAndLargeYaw) {
  Grid big(test::geometry().with_cells(70, 40), 0.5f);
  const GridGeometry sub =
      test::geometry().with_cells(37, 23).with_resolution(0.1).with_origin(0.3, 0.2);
  FovParams f;
  f.range_min = 0.0;
  const std::vector<float> r(33, kInf);
  for (double yaw : {1e6, -12345.678, 7 * kPi}) {
    const CameraPose2D c{2.0, 1.5, yaw};
    Grid a = big, b = big;
    mark_visible(GridView(&a(3, 2), a.stride(), sub), c, f, r);
    mark_visible_reference(GridView(&b(3, 2), b.stride(), sub), c, f, r);
    ASSERT_EQ(differing_cells(a, b), 0);
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 70; ++i)
        if (i < 3 || i >= 40 || j < 2 || j >= 25) {
          ASSERT_EQ(a(i, j), 0.5f);  // outside the view: untouched
        }
  }
}

using test::expect_throws_naming;

TEST(Visibility, BadInputsThrowNamingTheField) {
  Grid m(test::geometry().with_cells(10, 10), 0.0f);
  const std::vector<float> r(10, kInf);
  const CameraPose2D c;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto with_fov = [&](double hfov, double rmin, double rmax) {
    FovParams f;
    f.hfov_deg = hfov;
    f.range_min = rmin;
    f.range_max = rmax;
    return f;
  };
  expect_throws_naming([&] { mark_visible(m.view(), c, with_fov(0.0, 0.2, 6), r); },
                       "FovParams.hfov_deg");
  expect_throws_naming([&] { mark_visible(m.view(), c, with_fov(180.0, 0.2, 6), r); },
                       "FovParams.hfov_deg");
  expect_throws_naming([&] { mark_visible(m.view(), c, with_fov(nan, 0.2, 6), r); },
                       "FovParams.hfov_deg");
  expect_throws_naming([&] { mark_visible(m.view(), c, with_fov(87, -0.1, 6), r); },
                       "FovParams.range_min");
  expect_throws_naming([&] { mark_visible(m.view(), c, with_fov(87, 2.0, 2.0), r); },
                       "FovParams.range_max");
  expect_throws_naming([&] { mark_visible(m.view(), c, with_fov(87, 0.2, nan), r); },
                       "FovParams.range_max");
  expect_throws_naming(
      [&] {
        clear_visible(m.view(), {nan, 0, 0}, FovParams{}, r);
      },
      "CameraPose2D.x");
  expect_throws_naming(
      [&] {
        clear_visible(m.view(), {0, 0, nan}, FovParams{}, r);
      },
      "CameraPose2D.yaw");
  expect_throws_naming([&] { clear_visible(m.view(), c, FovParams{}, {}); },
                       "clear_visible.ranges");
  std::vector<float> bad = r;
  bad[3] = std::numeric_limits<float>::quiet_NaN();
  expect_throws_naming([&] { clear_visible(m.view(), c, FovParams{}, bad); }, "ranges[3]");
  expect_throws_naming([&] { clear_visible_reference(m.view(), c, FovParams{}, bad); },
                       "ranges[3]");
  bad[3] = -1.0f;
  expect_throws_naming([&] { mark_visible(m.view(), c, FovParams{}, bad); }, "ranges[3]");
  expect_throws_naming([&] { mark_visible_reference(m.view(), c, FovParams{}, bad); }, "ranges[3]");
  const std::vector<float> too_many(kMaxAzimuthBins + 1, kInf);
  expect_throws_naming([&] { mark_visible(m.view(), c, FovParams{}, too_many); },
                       "mark_visible.ranges");
  GridView null_view(nullptr, 16, m.geometry());
  expect_throws_naming([&] { clear_visible(null_view, c, FovParams{}, r); }, "potential_belief");
  GridView narrow(m.data(), 5, m.geometry());
  expect_throws_naming([&] { mark_visible(narrow, c, FovParams{}, r); }, "mask.stride");
  std::vector<VisibleSpan> spans;
  expect_throws_naming([&] { visible_spans(m.geometry(), c, FovParams{}, bad, spans); },
                       "ranges[3]");
  // Infinity and zero are valid returns.
  std::vector<float> ok(10, 0.0f);
  ok[0] = kInf;
  EXPECT_NO_THROW(mark_visible(m.view(), c, FovParams{}, ok));
}

// ---------------------------------------------------------------- depth (V1)

DepthIntrinsics intrinsics_160x90() {
  DepthIntrinsics k;
  k.width = 160;
  k.height = 90;
  k.fx = 80.0;
  k.fy = 80.0;
  k.cx = 80.0;
  k.cy = 45.0;
  return k;
}

// Depth image of a vertical wall whose normal makes angle alpha with the
// optical axis, at perpendicular distance D from the camera: z = D/(sin α·x_n + cos α).
std::vector<float> wall_image(const DepthIntrinsics& k, double distance, double alpha) {
  std::vector<float> img(static_cast<std::size_t>(k.width) * k.height);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const double xn = (u + 0.5 - k.cx) / k.fx;
      img[v * k.width + u] =
          static_cast<float>(distance / (std::sin(alpha) * xn + std::cos(alpha)));
    }
  return img;
}

// Expected returns of the wall: for each bin, the minimum over the columns
// whose ray azimuth ψ (tan ψ = −x_n, counter-clockwise) falls in the bin of the
// horizontal distance to the plane along ψ, D / cos(ψ_c − α) with ψ_c = −ψ the
// camera-frame angle.
std::vector<float> wall_returns(const DepthIntrinsics& k, const FovParams& f, int bins,
                                double distance, double alpha) {
  std::vector<float> out(bins, kInf);
  const double hfov = f.hfov_deg * kPi / 180.0;
  for (int u = 0; u < k.width; ++u) {
    const double psi = -std::atan((u + 0.5 - k.cx) / k.fx);
    const int b = static_cast<int>(std::floor((psi + hfov / 2) / (hfov / bins)));
    if (b < 0 || b >= bins) continue;
    out[b] = std::min(out[b], static_cast<float>(distance / std::cos(-psi - alpha)));
  }
  return out;
}

TEST(DepthToReturns, WallAtKnownDistance) {
  const DepthIntrinsics k = intrinsics_160x90();
  FovParams f;
  f.hfov_deg = 60.0;
  const int bins = 60;
  const CameraPose3D pose{1.0, 2.0, 1.0, 0.7};
  for (double alpha : {0.0, 0.3, -0.5}) {
    const std::vector<float> img = wall_image(k, 3.0, alpha);
    const std::vector<float> expected = wall_returns(k, f, bins, 3.0, alpha);
    spot::test::for_each_target([&](const std::string&) {
      std::vector<float> fast(bins), ref(bins);
      depth_to_azimuth_returns(img.data(), k.width, k, pose, 0.2, 2.0, f, fast);
      depth_to_azimuth_returns_reference(img.data(), k.width, k, pose, 0.2, 2.0, f, ref);
      for (int b = 0; b < bins; ++b) {
        ASSERT_TRUE(std::isfinite(expected[b])) << b;  // every 1° bin holds a column
        EXPECT_NEAR(fast[b], expected[b], 1e-4) << b;
        EXPECT_NEAR(ref[b], expected[b], 1e-4) << b;
      }
    });
  }
}

// Points above the band (ceiling), below it (floor), outside the FoV wedge and
// invalid depths (0, negative, NaN, ±inf: no return) do not count.
TEST(DepthToReturns, IgnoresPointsOutsideBandWedgeAndInvalid) {
  const DepthIntrinsics k = intrinsics_160x90();
  FovParams f;
  f.hfov_deg = 60.0;
  const int bins = 60;
  const CameraPose3D pose{0.0, 0.0, 1.0, 0.0};
  const std::vector<float> wall = wall_image(k, 3.0, 0.0);
  std::vector<float> img = wall;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int u = 0; u < k.width; ++u) {
    for (int v = 0; v < 20; ++v) img[v * k.width + u] = 1.0f;   // height >= 1.32 > 1.3
    for (int v = 80; v < 90; ++v) img[v * k.width + u] = 2.0f;  // height <= 0.12 < 0.2
  }
  for (int v = 20; v < 80; ++v) {
    for (int u = 0; u < 20; ++u) img[v * k.width + u] = 0.5f;     // azimuth > 30°: outside
    for (int u = 140; u < 160; ++u) img[v * k.width + u] = 0.5f;  // azimuth < −30°
  }
  // Columns 75..84 (centre bins): invalid everywhere except one valid row.
  const float invalid[] = {0.0f, -1.0f, nan, kInf, -kInf};
  for (int v = 0; v < 90; ++v)
    for (int u = 75; u < 85; ++u)
      img[v * k.width + u] = v == 50 ? wall[v * k.width + u] : invalid[v % 5];
  std::vector<float> clean(bins), clean_ref(bins), dirty(bins), ref(bins);
  depth_to_azimuth_returns(wall.data(), k.width, k, pose, 0.2, 1.3, f, clean);
  depth_to_azimuth_returns_reference(wall.data(), k.width, k, pose, 0.2, 1.3, f, clean_ref);
  spot::test::for_each_target([&](const std::string&) {
    depth_to_azimuth_returns(img.data(), k.width, k, pose, 0.2, 1.3, f, dirty);
    depth_to_azimuth_returns_reference(img.data(), k.width, k, pose, 0.2, 1.3, f, ref);
    for (int b = 0; b < bins; ++b) {
      EXPECT_EQ(dirty[b], clean[b]) << b;
      EXPECT_EQ(ref[b], clean_ref[b]) << b;
    }
  });
  // Widening the band lets the ceiling points in: they are nearer than the wall.
  depth_to_azimuth_returns(img.data(), k.width, k, pose, 0.2, 2.0, f, dirty);
  EXPECT_LT(dirty[40], 1.1f);  // ψ ∈ [10°, 11°): columns 65, 66
  EXPECT_GT(clean[40], 3.0f);
  // A bin that only sees invalid depths stays +inf.
  for (int v = 0; v < 90; ++v)
    for (int u = 75; u < 85; ++u) img[v * k.width + u] = invalid[v % 5];
  depth_to_azimuth_returns(img.data(), k.width, k, pose, 0.2, 1.3, f, dirty);
  EXPECT_EQ(dirty[30], kInf);
  EXPECT_EQ(dirty[29], kInf);
}

// Fast vs reference on random images, odd sizes, padded rows, several chunks.
TEST(DepthToReturns, FastMatchesReference) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int dims[][2] = {{1, 1}, {17, 3}, {15, 16}, {160, 90}, {1031, 5}, {33, 300}, {2100, 2}};
  long finite_bins = 0;
  for (const auto& dim : dims) {
    for (int rep = 0; rep < 3; ++rep) {
      DepthIntrinsics k;
      k.width = dim[0];
      k.height = dim[1];
      k.fx = 0.4 * k.width + 1.0 + 10.0 * u(rng);
      k.fy = k.fx * (0.8 + 0.4 * u(rng));
      k.cx = k.width * (0.3 + 0.4 * u(rng));
      k.cy = k.height * (0.3 + 0.4 * u(rng));
      const int stride = k.width + static_cast<int>(rng() % 5);
      std::vector<float> img(static_cast<std::size_t>(stride) * k.height);
      for (float& z : img) {
        const double p = u(rng);
        z = p < 0.05   ? 0.0f
            : p < 0.08 ? std::numeric_limits<float>::quiet_NaN()
            : p < 0.09 ? kInf
            : p < 0.10 ? -kInf
                       : static_cast<float>(0.1 + 8.0 * u(rng));
      }
      FovParams f;
      f.hfov_deg = 20.0 + 150.0 * u(rng);
      const int bins = 1 + static_cast<int>(rng() % 150);
      const CameraPose3D pose{u(rng), u(rng), 0.5 + u(rng), -kPi + 2 * kPi * u(rng)};
      const double z_min = 0.3 * u(rng), z_max = z_min + 2.0 * u(rng);
      std::vector<float> ref(bins);
      depth_to_azimuth_returns_reference(img.data(), stride, k, pose, z_min, z_max, f, ref);
      spot::test::for_each_target([&](const std::string&) {
        std::vector<float> fast(bins, -5.0f);
        depth_to_azimuth_returns(img.data(), stride, k, pose, z_min, z_max, f, fast);
        for (int b = 0; b < bins; ++b) {
          if (std::isinf(ref[b])) {
            EXPECT_EQ(fast[b], ref[b]) << b;
          } else {
            EXPECT_NEAR(fast[b], ref[b], 4e-7 * ref[b]) << b;
          }
        }
      });
      for (float r : ref) finite_bins += std::isfinite(r);
    }
  }
  EXPECT_GT(finite_bins, 300);
}

// Depth frame → returns → belief clearing: a wall 3 m ahead clears what is in
// front of it and keeps what is behind it.
TEST(DepthToReturns, PipelineClearsInFrontOfWall) {
  const DepthIntrinsics k = intrinsics_160x90();
  FovParams f;
  const CameraPose3D pose{0.0, 0.0, 1.0, 0.4};
  const std::vector<float> img = wall_image(k, 3.0, 0.0);
  std::vector<float> returns(96);
  depth_to_azimuth_returns(img.data(), k.width, k, pose, 0.2, 2.0, f, returns);
  const GridGeometry g =
      test::geometry().with_cells(121, 121).with_resolution(0.1).with_origin(-6.05, -6.05);
  Grid belief(g, 0.2f);
  clear_visible(belief.view(), {pose.x, pose.y, pose.yaw}, f, returns);
  const auto at = [&](double d, double off) {
    const auto [i, j] = cell_at(g, d * std::cos(pose.yaw + off), d * std::sin(pose.yaw + off));
    return belief(i, j);
  };
  EXPECT_EQ(at(2.0, 0.0), 0.0f);
  EXPECT_EQ(at(2.8, 0.2), 0.0f);
  EXPECT_EQ(at(3.3, 0.0), 0.2f);
  EXPECT_EQ(at(5.0, -0.3), 0.2f);
}

TEST(DepthToReturns, BadInputsThrowNamingTheField) {
  const DepthIntrinsics good = intrinsics_160x90();
  const std::vector<float> img(160 * 90, 1.0f);
  std::vector<float> out(32);
  const CameraPose3D pose;
  const FovParams f;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto call = [&](const DepthIntrinsics& k) {
    return [&, k] { depth_to_azimuth_returns(img.data(), 160, k, pose, 0.0, 2.0, f, out); };
  };
  DepthIntrinsics k = good;
  k.width = 0;
  expect_throws_naming(call(k), "DepthIntrinsics.width");
  k = good;
  k.height = -1;
  expect_throws_naming(call(k), "DepthIntrinsics.height");
  k = good;
  k.fx = 0.0;
  expect_throws_naming(call(k), "DepthIntrinsics.fx");
  k = good;
  k.fy = nan;
  expect_throws_naming(call(k), "DepthIntrinsics.fy");
  k = good;
  k.cx = nan;
  expect_throws_naming(call(k), "DepthIntrinsics.cx");
  k = good;
  k.cy = std::numeric_limits<double>::infinity();
  expect_throws_naming(call(k), "DepthIntrinsics.cy");
  expect_throws_naming([&] { depth_to_azimuth_returns(nullptr, 160, good, pose, 0, 2, f, out); },
                       "depth_to_azimuth_returns.depth");
  expect_throws_naming([&] { depth_to_azimuth_returns(img.data(), 159, good, pose, 0, 2, f, out); },
                       "depth_to_azimuth_returns.row_stride");
  expect_throws_naming([&] { depth_to_azimuth_returns(img.data(), 160, good, pose, 2, 1, f, out); },
                       "depth_to_azimuth_returns.z_max");
  expect_throws_naming(
      [&] { depth_to_azimuth_returns(img.data(), 160, good, pose, nan, 1, f, out); },
      "depth_to_azimuth_returns.z_min");
  expect_throws_naming(
      [&] {
        depth_to_azimuth_returns(img.data(), 160, good, {0, 0, nan, 0}, 0, 2, f, out);
      },
      "CameraPose3D.z");
  std::vector<float> none;
  expect_throws_naming(
      [&] { depth_to_azimuth_returns(img.data(), 160, good, pose, 0, 2, f, none); },
      "depth_to_azimuth_returns.ranges");
  expect_throws_naming(
      [&] { depth_to_azimuth_returns_reference(img.data(), 160, good, pose, 0, 2, f, none); },
      "depth_to_azimuth_returns_reference.ranges");
  FovParams bad_fov;
  bad_fov.hfov_deg = 200.0;
  expect_throws_naming(
      [&] { depth_to_azimuth_returns(img.data(), 160, good, pose, 0, 2, bad_fov, out); },
      "FovParams.hfov_deg");
}

}  // namespace
}  // namespace spot

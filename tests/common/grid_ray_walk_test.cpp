// Tests for the one grid ray walk (kernels/common/grid_ray_walk.hpp): its tie
// rule (a diagonal step at an exact cell corner), axis-aligned rays, zero
// length and zero direction, starts on boundaries, rays entering and leaving
// the grid, random rays, and the occupancy map's traverse_ray on top of it.
#include "kernels/common/grid_ray_walk.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "tests/common/test_geometry.hpp"
#include "kernels/mapping/ray_traversal.hpp"

namespace spot {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Step {
  int i, j;
  double t_in, t_out;
  bool operator==(const Step&) const = default;
};

// 4 × 4 cells of 1 m from (0, 0): every boundary parameter below is exact.
const test::Geometry kUnit = test::geometry().with_cells(4, 4).with_resolution(1.0);

std::vector<Step> walk(const GridGeometry& g, double x0, double y0, double dx, double dy,
                       double t_max = kInf) {
  std::vector<Step> out;
  const detail::RayClip clip = detail::clip_ray_to_grid(g, x0, y0, dx, dy, t_max);
  if (!clip.hit) return out;
  detail::walk_grid_ray(g, x0, y0, dx, dy, clip, [&](int i, int j, double a, double b) {
    out.push_back({i, j, a, b});
    return out.size() > 64;  // a runaway walk fails the expectations below
  });
  return out;
}

std::vector<std::array<int, 2>> cells_of(const std::vector<Step>& steps) {
  std::vector<std::array<int, 2>> c;
  for (const Step& s : steps) c.push_back({s.i, s.j});
  return c;
}

TEST(GridRayWalk, ExactCornerTieDiagonalStepsBothAxes) {
  const auto s = walk(kUnit, 0.5, 0.5, 1.0, 1.0);
  const std::vector<Step> want{
      {0, 0, 0.0, 0.5}, {1, 1, 0.5, 1.5}, {2, 2, 1.5, 2.5}, {3, 3, 2.5, 3.5}};
  EXPECT_EQ(s, want);
}

TEST(GridRayWalk, ExactCornerTiesInEveryQuadrantStepDiagonally) {
  EXPECT_EQ(cells_of(walk(kUnit, 3.5, 3.5, -1.0, -1.0)),
            (std::vector<std::array<int, 2>>{{3, 3}, {2, 2}, {1, 1}, {0, 0}}));
  EXPECT_EQ(cells_of(walk(kUnit, 3.5, 0.5, -1.0, 1.0)),
            (std::vector<std::array<int, 2>>{{3, 0}, {2, 1}, {1, 2}, {0, 3}}));
  EXPECT_EQ(cells_of(walk(kUnit, 0.5, 3.5, 2.0, -2.0)),
            (std::vector<std::array<int, 2>>{{0, 3}, {1, 2}, {2, 1}, {3, 0}}));
  // A slope of 1/2 from a corner-aligned start: a tie at every second x
  // boundary ((2, 1) at t = 2, (4, 2) off the grid), plain steps between.
  const auto s = walk(kUnit, 0.0, 0.0, 1.0, 0.5);
  EXPECT_EQ(cells_of(s), (std::vector<std::array<int, 2>>{{0, 0}, {1, 0}, {2, 1}, {3, 1}}));
  EXPECT_EQ(s[2].t_in, 2.0);
}

TEST(GridRayWalk, AxisAlignedRaysHaveNoTies) {
  for (const auto& [x0, y0, dx, dy] : std::vector<std::array<double, 4>>{{0.5, 1.5, 1.0, 0.0},
                                                                         {3.5, 1.5, -1.0, 0.0},
                                                                         {2.5, 0.5, 0.0, 1.0},
                                                                         {2.5, 3.5, 0.0, -2.0}}) {
    const auto a = walk(kUnit, x0, y0, dx, dy);
    ASSERT_EQ(a.size(), 4u);
    for (std::size_t m = 0; m < a.size(); ++m) {
      // Moves along one axis only, one cell a step, t_out − t_in = res/|d|.
      EXPECT_EQ(dx == 0.0 ? a[m].i : a[m].j, dx == 0.0 ? int(x0) : int(y0));
      EXPECT_DOUBLE_EQ(a[m].t_out - a[m].t_in,
                       m == 0 ? 0.5 / std::abs(dx + dy) : 1.0 / std::abs(dx + dy));
    }
  }
  const auto s = walk(kUnit, 3.5, 1.5, -1.0, 0.0);
  EXPECT_EQ(cells_of(s), (std::vector<std::array<int, 2>>{{3, 1}, {2, 1}, {1, 1}, {0, 1}}));
  EXPECT_EQ(s.back().t_out, 3.5);
  // Along a cell boundary (y = 2 exactly): the cells above it (floor).
  EXPECT_EQ(cells_of(walk(kUnit, 0.5, 2.0, 1.0, 0.0)),
            (std::vector<std::array<int, 2>>{{0, 2}, {1, 2}, {2, 2}, {3, 2}}));
}

TEST(GridRayWalk, ZeroDirectionVisitsTheStartCellOnly) {
  const auto s = walk(kUnit, 1.25, 2.75, 0.0, 0.0);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0], (Step{1, 2, 0.0, kInf}));
}

TEST(GridRayWalk, StartOnABoundaryBelongsToTheCellAbove) {
  // Going +x from x = 1 (the boundary of cells 0 and 1): cell 1 first.
  EXPECT_EQ(walk(kUnit, 1.0, 0.5, 1.0, 0.0).front(), (Step{1, 0, 0.0, 1.0}));
  // Going −x from x = 1: cell 1 too (floor), left at once (t_out = 0), then 0.
  const auto back = walk(kUnit, 1.0, 0.5, -1.0, 0.0);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].i, 1);
  EXPECT_EQ(back[0].t_out, 0.0);
  EXPECT_EQ(back[1], (Step{0, 0, 0.0, 1.0}));
  // Starting exactly on a corner with a diagonal direction: the start cell is
  // the one above and right of the corner, then a tie at every corner.
  EXPECT_EQ(cells_of(walk(kUnit, 1.0, 1.0, 1.0, 1.0)),
            (std::vector<std::array<int, 2>>{{1, 1}, {2, 2}, {3, 3}}));
}

TEST(GridRayWalk, EntersFromOutsideAndClipsToTMax) {
  const auto s = walk(kUnit, -2.0, 0.5, 1.0, 0.0);
  ASSERT_FALSE(s.empty());
  EXPECT_EQ(s.front(), (Step{0, 0, 2.0, 3.0}));
  const detail::RayClip c = detail::clip_ray_to_grid(kUnit, -2.0, 0.5, 1.0, 0.0, 2.5);
  EXPECT_TRUE(c.hit);
  EXPECT_EQ(c.t0, 2.0);
  EXPECT_EQ(c.t1, 2.5);
  // Misses: parallel outside the rectangle, pointing away, or t_max short.
  EXPECT_FALSE(detail::clip_ray_to_grid(kUnit, -1.0, 5.0, 1.0, 0.0, kInf).hit);
  EXPECT_FALSE(detail::clip_ray_to_grid(kUnit, -1.0, 0.5, -1.0, 0.0, kInf).hit);
  EXPECT_FALSE(detail::clip_ray_to_grid(kUnit, -2.0, 0.5, 1.0, 0.0, 1.5).hit);
  // A zero-length ray inside hits at t0 = t1 = 0.
  const detail::RayClip z = detail::clip_ray_to_grid(kUnit, 1.5, 1.5, 1.0, 0.0, 0.0);
  EXPECT_TRUE(z.hit);
  EXPECT_EQ(z.t1, 0.0);
  EXPECT_FALSE(detail::clip_ray_to_grid(test::geometry(), 0.0, 0.0, 1.0, 0.0, kInf).hit);
}

// On random rays, every visited cell meets the ray within [t_in, t_out],
// consecutive cells are neighbours (4-, or 8- at a tie) entered where the
// previous one was left, and the walk runs from where the ray enters the
// grid's rectangle to where it leaves it.
TEST(GridRayWalk, RandomRaysVisitExactlyTheCellsTheyCross) {
  const test::Geometry g =
      test::geometry().with_cells(37, 23).with_resolution(0.1).with_origin(-1.7, 0.3);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ux(g.origin_x - 1.0, g.origin_x + g.width() + 1.0);
  std::uniform_real_distribution<double> uy(g.origin_y - 1.0, g.origin_y + g.height() + 1.0);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  int walks = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const double x0 = ux(rng), y0 = uy(rng), a = angle(rng);
    const double dx = std::cos(a), dy = std::sin(a);
    const auto d = walk(g, x0, y0, dx, dy);
    const detail::RayClip clip = detail::clip_ray_to_grid(g, x0, y0, dx, dy, kInf);
    ASSERT_EQ(d.empty(), !clip.hit);
    if (d.empty()) continue;
    ++walks;
    EXPECT_EQ(d.front().t_in, clip.t0);
    EXPECT_NEAR(d.back().t_out, clip.t1, 1e-9);
    for (std::size_t m = 0; m < d.size(); ++m) {
      const Step& s = d[m];
      ASSERT_TRUE(g.contains(s.i, s.j));
      ASSERT_LE(s.t_in, s.t_out);
      const double tm = 0.5 * (s.t_in + s.t_out);
      const double px = x0 + tm * dx, py = y0 + tm * dy;
      EXPECT_NEAR(
          px,
          std::clamp(px, g.origin_x + s.i * g.resolution, g.origin_x + (s.i + 1) * g.resolution),
          1e-12);
      EXPECT_NEAR(
          py,
          std::clamp(py, g.origin_y + s.j * g.resolution, g.origin_y + (s.j + 1) * g.resolution),
          1e-12);
      if (m > 0) {
        EXPECT_EQ(s.t_in, d[m - 1].t_out);
        const int di = std::abs(s.i - d[m - 1].i), dj = std::abs(s.j - d[m - 1].j);
        EXPECT_TRUE((di + dj == 1) || (di == 1 && dj == 1));
      }
    }
  }
  EXPECT_GT(walks, 500);
}

// traverse_ray is the walk with mapping's rules plus its stop at `length`:
// the cells up to the first whose exit reaches the length.
TEST(GridRayWalk, TraverseRayStopsAtTheFirstCellReachingTheLength) {
  std::vector<std::int32_t> cells(16);
  std::vector<double> exit(16);
  double t_enter = 0.0;
  int n =
      detail::traverse_ray(kUnit, 4, 0.5, 0.5, 1.0, 1.0, 1.5, cells.data(), exit.data(), &t_enter);
  EXPECT_EQ(t_enter, 0.0);
  ASSERT_EQ(n, 2);  // (0, 0), then (1, 1) whose exit 1.5 reaches the length
  EXPECT_EQ(cells[0], 0);
  EXPECT_EQ(cells[1], 1 * 4 + 1);
  EXPECT_EQ(exit[1], 1.5);
  // Zero length: nothing; a miss: nothing and t_enter = +∞.
  EXPECT_EQ(
      detail::traverse_ray(kUnit, 4, 0.5, 0.5, 1.0, 0.0, 0.0, cells.data(), exit.data(), &t_enter),
      0);
  EXPECT_EQ(t_enter, 0.0);
  EXPECT_EQ(
      detail::traverse_ray(kUnit, 4, -1.0, 5.0, 1.0, 0.0, 9.0, cells.data(), exit.data(), &t_enter),
      0);
  EXPECT_EQ(t_enter, kInf);
  // From outside: starts at the entry parameter.
  n = detail::traverse_ray(kUnit, 4, -2.0, 2.5, 1.0, 0.0, 9.0, cells.data(), exit.data(), &t_enter);
  EXPECT_EQ(t_enter, 2.0);
  ASSERT_EQ(n, 4);
  EXPECT_EQ(cells[0], 2 * 4 + 0);
  EXPECT_EQ(exit[3], 6.0);
}

}  // namespace
}  // namespace spot

// Tests for the guide path (P1–P4): A* optimality against a Dijkstra
// reference, shortcutting, endpoint adjustments, local goal, path validity,
// reuse, determinism and allocation-free replanning.
#include "spot/guide_path.hpp"

#include <gtest/gtest.h>

#include "tests/common/targets.hpp"
#include "tests/common/test_geometry.hpp"

#include <cmath>
#include <limits>
#include <queue>
#include <random>
#include <string>
#include <vector>

#include "common/allocation_counter.hpp"
#include "spot/error.hpp"

namespace spot {
namespace {

constexpr double kSqrt2 = 1.41421356237309505;

PathPoint centre(const Grid& grid, int i, int j) {
  return {grid.geometry().cell_centre_x(i), grid.geometry().cell_centre_y(j)};
}

double path_length(const std::vector<PathPoint>& p) {
  double s = 0.0;
  for (std::size_t k = 1; k < p.size(); ++k)
    s += std::hypot(p[k][0] - p[k - 1][0], p[k][1] - p[k - 1][1]);
  return s;
}

int cell_i(const Grid& g, const PathPoint& p) { return g.geometry().cell_x(p[0]); }
int cell_j(const Grid& g, const PathPoint& p) { return g.geometry().cell_y(p[1]); }

// Octile-cost Dijkstra, 8-connected without corner cutting (or 4-connected),
// double precision: the definition A* must match. Returns cost in cells, or
// +inf when unreachable.
double dijkstra_cost(const Grid& grid, int si, int sj, int gi, int gj, bool diagonal) {
  const int nx = grid.nx(), ny = grid.ny();
  auto blocked = [&](int i, int j) {
    return i < 0 || j < 0 || i >= nx || j >= ny || !(grid(i, j) < 0.5f);
  };
  std::vector<double> dist(static_cast<std::size_t>(nx) * ny,
                           std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> pq;
  dist[sj * nx + si] = 0.0;
  pq.push({0.0, sj * nx + si});
  while (!pq.empty()) {
    const auto [d, n] = pq.top();
    pq.pop();
    if (d > dist[n]) continue;
    const int i = n % nx, j = n / nx;
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        if (di == 0 && dj == 0) continue;
        const bool diag = di != 0 && dj != 0;
        if (diag && !diagonal) continue;
        if (blocked(i + di, j + dj)) continue;
        if (diag && (blocked(i + di, j) || blocked(i, j + dj))) continue;
        const double nd = d + (diag ? kSqrt2 : 1.0);
        const int m = (j + dj) * nx + (i + di);
        if (nd < dist[m]) {
          dist[m] = nd;
          pq.push({nd, m});
        }
      }
    }
  }
  return dist[gj * nx + gi];
}

// Checks that consecutive raw-path points are grid neighbours on free cells and
// diagonals do not cut corners.
void expect_valid_raw_path(const Grid& grid, const std::vector<PathPoint>& path, bool diagonal) {
  for (std::size_t k = 0; k < path.size(); ++k) {
    const int i = cell_i(grid, path[k]), j = cell_j(grid, path[k]);
    ASSERT_TRUE(grid.geometry().contains(i, j));
    EXPECT_LT(grid(i, j), 0.5f) << "blocked cell " << i << "," << j;
    if (k == 0) continue;
    const int pi = cell_i(grid, path[k - 1]), pj = cell_j(grid, path[k - 1]);
    const int di = i - pi, dj = j - pj;
    ASSERT_LE(std::abs(di), 1);
    ASSERT_LE(std::abs(dj), 1);
    ASSERT_FALSE(di == 0 && dj == 0);
    if (di != 0 && dj != 0) {
      EXPECT_TRUE(diagonal);
      EXPECT_LT(grid(pi + di, pj), 0.5f) << "corner cut at " << pi << "," << pj;
      EXPECT_LT(grid(pi, pj + dj), 0.5f) << "corner cut at " << pi << "," << pj;
    }
  }
}

using test::expect_throws_naming;

TEST(GuidePath, StraightLineInFreeSpaceHasEuclideanLength) {
  const Grid grid(test::geometry().with_cells(120, 90).with_origin(-3.0, 2.0), 0.0f);
  GuidePlanner planner;
  std::vector<PathPoint> path;
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> ui(0, 119), uj(0, 89);
  for (int trial = 0; trial < 40; ++trial) {
    const int si = ui(rng), sj = uj(rng), gi = ui(rng), gj = uj(rng);
    const PathPoint s = centre(grid, si, sj), g = centre(grid, gi, gj);
    ASSERT_EQ(planner.plan(grid.cview(), s, g, path), GuidePathStatus::ok);
    ASSERT_FALSE(path.empty());
    EXPECT_NEAR(path.front()[0], s[0], 1e-12);
    EXPECT_NEAR(path.back()[1], g[1], 1e-12);
    EXPECT_LE(path.size(), 2u);
    EXPECT_NEAR(path_length(path), std::hypot(g[0] - s[0], g[1] - s[1]), 1e-9);
    // Before shortcutting the cost is the octile distance.
    const int ax = std::abs(gi - si), ay = std::abs(gj - sj);
    const double octile = (std::max(ax, ay) - std::min(ax, ay) + kSqrt2 * std::min(ax, ay)) * 0.1;
    EXPECT_NEAR(planner.last_info().raw_cost, octile, 1e-9);
  }
}

TEST(GuidePath, StartEqualsGoalGivesOnePoint) {
  const Grid grid(test::geometry().with_cells(10, 10), 0.0f);
  GuidePlanner planner;
  std::vector<PathPoint> path;
  EXPECT_EQ(planner.plan(grid.cview(), {0.33, 0.41}, {0.36, 0.44}, path), GuidePathStatus::ok);
  ASSERT_EQ(path.size(), 1u);
  EXPECT_NEAR(path[0][0], 0.35, 1e-12);
  EXPECT_NEAR(path[0][1], 0.45, 1e-12);
  EXPECT_EQ(planner.last_info().raw_cost, 0.0);
}

TEST(GuidePath, GoesAroundAWall) {
  Grid grid(test::geometry().with_cells(60, 40), 0.0f);
  for (int j = 0; j < 32; ++j) grid(30, j) = 1.0f;  // wall with a gap at the top
  GuidePathParams raw_params;
  raw_params.shortcut = false;
  GuidePlanner raw(raw_params), planner;
  std::vector<PathPoint> raw_path, path;
  const PathPoint s = centre(grid, 10, 5), g = centre(grid, 50, 5);
  ASSERT_EQ(raw.plan(grid.cview(), s, g, raw_path), GuidePathStatus::ok);
  ASSERT_EQ(planner.plan(grid.cview(), s, g, path), GuidePathStatus::ok);
  expect_valid_raw_path(grid, raw_path, true);
  EXPECT_TRUE(path_still_valid(path, grid.cview()));
  EXPECT_TRUE(path_still_valid(raw_path, grid.cview()));
  // The path must pass above the wall, through the gap.
  double max_y = -1.0;
  for (const auto& p : path) max_y = std::max(max_y, p[1]);
  EXPECT_GE(max_y, 3.2);
  // Shortcutting only shortens, and the wall forces a detour.
  EXPECT_LE(path_length(path), raw.last_info().raw_cost + 1e-9);
  EXPECT_GT(path_length(path), 4.0 + 1.0);
  EXPECT_NEAR(raw.last_info().raw_cost, path_length(raw_path), 1e-9);
  EXPECT_NEAR(dijkstra_cost(grid, 10, 5, 50, 5, true) * 0.1, raw.last_info().raw_cost, 1e-6);
  EXPECT_GE(path.size(), 3u);
  EXPECT_LT(path.size(), raw_path.size());
}

TEST(GuidePath, OctileOptimalOnRandomMapsMatchesDijkstra) {
  std::mt19937 rng(11);
  int reachable = 0, unreachable = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const int nx = 5 + static_cast<int>(rng() % 36), ny = 1 + static_cast<int>(rng() % 30);
    Grid grid(test::geometry().with_cells(nx, ny).with_resolution(0.2), 0.0f);
    std::bernoulli_distribution wall(0.1 + 0.3 * (trial % 4) / 3.0);
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        grid(i, j) = wall(rng) ? 0.5f + 0.5f * (rng() % 2) : 0.49f * (rng() % 2);
    const int si = static_cast<int>(rng() % nx), sj = static_cast<int>(rng() % ny);
    const int gi = static_cast<int>(rng() % nx), gj = static_cast<int>(rng() % ny);
    grid(si, sj) = 0.0f;
    grid(gi, gj) = 0.0f;
    for (const bool diagonal : {true, false}) {
      SCOPED_TRACE("trial " + std::to_string(trial) + (diagonal ? " 8-conn" : " 4-conn"));
      GuidePathParams params;
      params.allow_diagonal = diagonal;
      params.shortcut = false;
      GuidePlanner planner(params);
      std::vector<PathPoint> path;
      const auto status =
          planner.plan(grid.cview(), centre(grid, si, sj), centre(grid, gi, gj), path);
      const double ref = dijkstra_cost(grid, si, sj, gi, gj, diagonal);
      if (std::isinf(ref)) {
        ++unreachable;
        EXPECT_EQ(status, GuidePathStatus::no_path);
        EXPECT_TRUE(path.empty());
      } else {
        ++reachable;
        ASSERT_EQ(status, GuidePathStatus::ok);
        EXPECT_NEAR(planner.last_info().raw_cost, ref * 0.2, 1e-5 * (1.0 + ref));
        expect_valid_raw_path(grid, path, diagonal);
        // The shortcut path from the same search stays valid and no longer.
        GuidePathParams sp = params;
        sp.shortcut = true;
        GuidePlanner shortcut(sp);
        std::vector<PathPoint> short_path;
        ASSERT_EQ(
            shortcut.plan(grid.cview(), centre(grid, si, sj), centre(grid, gi, gj), short_path),
            GuidePathStatus::ok);
        EXPECT_TRUE(path_still_valid(short_path, grid.cview()));
        EXPECT_LE(path_length(short_path), path_length(path) + 1e-9);
      }
    }
  }
  EXPECT_GT(reachable, 50);
  EXPECT_GT(unreachable, 5);
}

TEST(GuidePath, NoPathWhenGoalIsWalledOff) {
  Grid grid(test::geometry().with_cells(50, 30), 0.0f);
  for (int j = 0; j < 30; ++j) grid(25, j) = 1.0f;
  GuidePlanner planner;
  std::vector<PathPoint> path = {{1.0, 1.0}};
  EXPECT_EQ(planner.plan(grid.cview(), centre(grid, 5, 5), centre(grid, 45, 5), path),
            GuidePathStatus::no_path);
  EXPECT_TRUE(path.empty());
  EXPECT_FALSE(has_path(GuidePathStatus::no_path));
  // The whole left part was explored.
  EXPECT_EQ(planner.last_info().expansions, 25 * 30);
}

TEST(GuidePath, DiagonalGapIsNotPassable) {
  // Two blocked cells touching at a corner: no corner cutting between them.
  Grid grid(test::geometry().with_cells(2, 2), 0.0f);
  grid(1, 0) = 1.0f;
  grid(0, 1) = 1.0f;
  GuidePlanner planner;
  std::vector<PathPoint> path;
  EXPECT_EQ(planner.plan(grid.cview(), centre(grid, 0, 0), centre(grid, 1, 1), path),
            GuidePathStatus::no_path);
  const std::vector<PathPoint> cut = {centre(grid, 0, 0), centre(grid, 1, 1)};
  EXPECT_FALSE(path_still_valid(cut, grid.cview()));
}

TEST(GuidePath, NanAndThresholdCellsAreBlocked) {
  Grid grid(test::geometry().with_cells(20, 3), 0.0f);
  for (int j = 0; j < 3; ++j)
    grid(10, j) = (j == 1) ? std::numeric_limits<float>::quiet_NaN() : 0.5f;
  GuidePlanner planner;
  std::vector<PathPoint> path;
  EXPECT_EQ(planner.plan(grid.cview(), centre(grid, 2, 1), centre(grid, 18, 1), path),
            GuidePathStatus::no_path);
  grid(10, 1) = 0.4999f;  // just below the threshold: free (unknown = free)
  EXPECT_EQ(planner.plan(grid.cview(), centre(grid, 2, 1), centre(grid, 18, 1), path),
            GuidePathStatus::ok);
}

TEST(GuidePath, BlockedStartSnapsToNearestFreeCell) {
  Grid grid(test::geometry().with_cells(60, 60), 0.0f);
  for (int j = 20; j < 40; ++j)
    for (int i = 20; i < 30; ++i) grid(i, j) = 1.0f;
  GuidePlanner planner;
  std::vector<PathPoint> path;
  // Start in cell (21, 30): nearest free cell is (19, 30), 2 cells away.
  const auto status = planner.plan(grid.cview(), centre(grid, 21, 30), centre(grid, 5, 50), path);
  ASSERT_EQ(status, GuidePathStatus::start_blocked);
  EXPECT_TRUE(has_path(status));
  EXPECT_TRUE(planner.last_info().start_moved);
  EXPECT_EQ(cell_i(grid, path.front()), 19);
  EXPECT_EQ(cell_j(grid, path.front()), 30);
  EXPECT_TRUE(path_still_valid(path, grid.cview()));
  // Deeper than the snap radius: no free cell, no path.
  GuidePathParams params;
  params.snap_radius_cells = 3;
  GuidePlanner near(params);
  EXPECT_EQ(near.plan(grid.cview(), centre(grid, 25, 30), centre(grid, 5, 50), path),
            GuidePathStatus::no_path);
  EXPECT_TRUE(path.empty());
}

TEST(GuidePath, BlockedGoalSnapsToNearestFreeCell) {
  Grid grid(test::geometry().with_cells(60, 60), 0.0f);
  for (int j = 20; j < 40; ++j)
    for (int i = 20; i < 30; ++i) grid(i, j) = 1.0f;
  GuidePlanner planner;
  std::vector<PathPoint> path;
  const auto status = planner.plan(grid.cview(), centre(grid, 5, 5), centre(grid, 28, 22), path);
  ASSERT_EQ(status, GuidePathStatus::goal_blocked);
  EXPECT_TRUE(planner.last_info().goal_moved);
  // Nearest free cell to (28, 22): (30, 22), 2 cells away ((28, 19) is 3).
  EXPECT_EQ(cell_i(grid, path.back()), 30);
  EXPECT_EQ(cell_j(grid, path.back()), 22);
  EXPECT_TRUE(path_still_valid(path, grid.cview()));
}

TEST(GuidePath, GoalOutsideWindowIsClampedToTheBoundary) {
  const Grid grid(test::geometry().with_cells(100, 80).with_origin(-5.0, -4.0), 0.0f);
  GuidePlanner planner;
  std::vector<PathPoint> path;
  // Straight along +x: the goal cell is the last column, same row.
  const PathPoint s = centre(grid, 50, 40);
  auto status = planner.plan(grid.cview(), s, {100.0, s[1]}, path);
  ASSERT_EQ(status, GuidePathStatus::goal_outside_window);
  EXPECT_TRUE(has_path(status));
  EXPECT_TRUE(planner.last_info().goal_clamped);
  EXPECT_EQ(cell_i(grid, path.back()), 99);
  EXPECT_EQ(cell_j(grid, path.back()), 40);
  // Oblique: the clamped goal lies on the boundary, on the start–goal line.
  const PathPoint g{-30.0, -20.0};
  status = planner.plan(grid.cview(), s, g, path);
  ASSERT_EQ(status, GuidePathStatus::goal_outside_window);
  const PathPoint e = path.back();
  const int ei = cell_i(grid, e), ej = cell_j(grid, e);
  EXPECT_TRUE(ei == 0 || ej == 0) << ei << "," << ej;
  const double ux = g[0] - s[0], uy = g[1] - s[1];
  const double cross = ((e[0] - s[0]) * uy - (e[1] - s[1]) * ux) / std::hypot(ux, uy);
  EXPECT_LE(std::abs(cross), 0.1);  // within a cell of the line
  EXPECT_GT((e[0] - s[0]) * ux + (e[1] - s[1]) * uy, 0.0);
}

TEST(GuidePath, GoalOutsideWindowBehindAWallSnaps) {
  Grid grid(test::geometry().with_cells(60, 60), 0.0f);
  for (int j = 25; j < 35; ++j)
    for (int i = 57; i < 60; ++i) grid(i, j) = 1.0f;
  GuidePlanner planner;
  std::vector<PathPoint> path;
  const auto status = planner.plan(grid.cview(), centre(grid, 10, 30), {20.0, 3.05}, path);
  ASSERT_EQ(status, GuidePathStatus::goal_outside_window);
  EXPECT_TRUE(planner.last_info().goal_moved);
  EXPECT_TRUE(path_still_valid(path, grid.cview()));
  EXPECT_EQ(cell_i(grid, path.back()), 56);
  EXPECT_EQ(cell_j(grid, path.back()), 30);
}

TEST(GuidePath, StartOutsideWindow) {
  const Grid grid(test::geometry().with_cells(20, 20), 0.0f);
  GuidePlanner planner;
  std::vector<PathPoint> path;
  EXPECT_EQ(planner.plan(grid.cview(), {-0.01, 1.0}, {1.0, 1.0}, path),
            GuidePathStatus::start_outside_window);
  EXPECT_EQ(planner.plan(grid.cview(), {1.0, 2.0}, {1.0, 1.0}, path),
            GuidePathStatus::start_outside_window);  // y = 2.0 is the upper edge: outside
  EXPECT_TRUE(path.empty());
}

TEST(GuidePath, ExpansionLimitLeavesPartialPath) {
  Grid grid(test::geometry().with_cells(200, 200), 0.0f);
  for (int j = 0; j < 190; ++j) grid(100, j) = 1.0f;
  GuidePathParams params;
  params.max_expansions = 500;
  GuidePlanner planner(params);
  std::vector<PathPoint> path;
  const auto status = planner.plan(grid.cview(), centre(grid, 20, 20), centre(grid, 180, 20), path);
  EXPECT_EQ(status, GuidePathStatus::expansion_limit);
  EXPECT_FALSE(has_path(status));
  EXPECT_EQ(planner.last_info().expansions, 500);
  ASSERT_FALSE(path.empty());
  EXPECT_EQ(cell_i(grid, path.front()), 20);
  EXPECT_TRUE(path_still_valid(path, grid.cview()));
  // The partial path heads toward the goal.
  EXPECT_GT(path.back()[0], path.front()[0]);
}

TEST(GuidePath, FourConnectedPathIsManhattan) {
  const Grid grid(test::geometry().with_cells(30, 30), 0.0f);
  GuidePathParams params;
  params.allow_diagonal = false;
  params.shortcut = false;
  GuidePlanner planner(params);
  std::vector<PathPoint> path;
  ASSERT_EQ(planner.plan(grid.cview(), centre(grid, 2, 3), centre(grid, 20, 27), path),
            GuidePathStatus::ok);
  EXPECT_NEAR(planner.last_info().raw_cost, (18 + 24) * 0.1, 1e-9);
  expect_valid_raw_path(grid, path, false);
}

TEST(GuidePath, DeterministicAcrossPlannersAndRepeats) {
  Grid grid(test::geometry().with_cells(150, 150), 0.0f);
  std::mt19937 rng(5);
  for (int k = 0; k < 3000; ++k)
    grid(static_cast<int>(rng() % 150), static_cast<int>(rng() % 150)) = 1.0f;
  const PathPoint s = centre(grid, 3, 3), g = centre(grid, 146, 140);
  grid(3, 3) = 0.0f;
  grid(146, 140) = 0.0f;
  GuidePlanner a, b;
  std::vector<PathPoint> pa, pb, pc;
  ASSERT_EQ(a.plan(grid.cview(), s, g, pa), GuidePathStatus::ok);
  ASSERT_EQ(b.plan(grid.cview(), s, g, pb), GuidePathStatus::ok);
  // Run another search in between so the stamps of `a` are not fresh.
  std::vector<PathPoint> other;
  a.plan(grid.cview(), g, s, other);
  ASSERT_EQ(a.plan(grid.cview(), s, g, pc), GuidePathStatus::ok);
  ASSERT_EQ(pa.size(), pb.size());
  ASSERT_EQ(pa.size(), pc.size());
  for (std::size_t k = 0; k < pa.size(); ++k) {
    EXPECT_EQ(pa[k], pb[k]);
    EXPECT_EQ(pa[k], pc[k]);
  }
  EXPECT_EQ(a.last_info().expansions, b.last_info().expansions);
}

TEST(GuidePath, SecondPlanOfSameSizeDoesNotAllocate) {
  Grid grid(test::geometry().with_cells(200, 200), 0.0f);
  for (int j = 0; j < 150; ++j) grid(100, j) = 1.0f;
  GuidePlanner planner;
  planner.reserve(200, 200);
  std::vector<PathPoint> path;
  path.reserve(64);
  ASSERT_EQ(planner.plan(grid.cview(), centre(grid, 10, 10), centre(grid, 190, 10), path),
            GuidePathStatus::ok);
  for (int rep = 0; rep < 3; ++rep) {
    const long before = test::allocation_count();
    const auto status =
        planner.plan(grid.cview(), centre(grid, 12 + rep, 10), centre(grid, 190, 12), path);
    const long after = test::allocation_count();
    EXPECT_EQ(status, GuidePathStatus::ok);
    EXPECT_EQ(after - before, 0) << "plan allocated";
  }
  // Reuse does not allocate either.
  const long before = test::allocation_count();
  planner.plan_reusing(grid.cview(), centre(grid, 14, 11), centre(grid, 190, 12), path);
  EXPECT_EQ(test::allocation_count() - before, 0);
}

TEST(GuidePath, PlanReusingKeepsValidPathAndReplansWhenBlocked) {
  Grid grid(test::geometry().with_cells(100, 60), 0.0f);
  for (int j = 0; j < 45; ++j) grid(50, j) = 1.0f;
  GuidePlanner planner;
  std::vector<PathPoint> path;
  const PathPoint goal = centre(grid, 90, 10);
  ASSERT_EQ(planner.plan(grid.cview(), centre(grid, 10, 10), goal, path), GuidePathStatus::ok);
  const std::vector<PathPoint> first = path;
  // The UAV moved a little along the path: the path is kept, re-anchored.
  const PathPoint moved = local_goal(first, 0.8);
  ASSERT_EQ(planner.plan_reusing(grid.cview(), moved, goal, path), GuidePathStatus::ok);
  EXPECT_TRUE(planner.last_info().reused);
  EXPECT_EQ(planner.last_info().expansions, 0);
  EXPECT_TRUE(path_still_valid(path, grid.cview()));
  EXPECT_EQ(cell_i(grid, path.front()), grid.geometry().cell_x(moved[0]));
  EXPECT_EQ(path.back(), first.back());
  // A different goal: replanned.
  std::vector<PathPoint> copy = path;
  ASSERT_EQ(planner.plan_reusing(grid.cview(), moved, centre(grid, 90, 20), copy),
            GuidePathStatus::ok);
  EXPECT_FALSE(planner.last_info().reused);
  // An obstacle appears on the path: replanned around it.
  Grid blocked = grid;
  const PathPoint mid = local_goal(path, 3.0);
  for (int dj = -3; dj <= 3; ++dj)
    for (int di = -3; di <= 3; ++di)
      blocked(grid.geometry().cell_x(mid[0]) + di, grid.geometry().cell_y(mid[1]) + dj) = 1.0f;
  EXPECT_FALSE(path_still_valid(path, blocked.cview()));
  ASSERT_EQ(planner.plan_reusing(blocked.cview(), moved, goal, path), GuidePathStatus::ok);
  EXPECT_FALSE(planner.last_info().reused);
  EXPECT_GT(planner.last_info().expansions, 0);
  EXPECT_TRUE(path_still_valid(path, blocked.cview()));
  // Far from the path: replanned.
  ASSERT_EQ(planner.plan_reusing(grid.cview(), centre(grid, 10, 55), goal, path),
            GuidePathStatus::ok);
  EXPECT_FALSE(planner.last_info().reused);
}

// Regression (closed loop, corner flight): a stair-stepped path whose first
// vertex the UAV has passed sideways. The closest point of the polyline is
// then the clamped first vertex behind the UAV; reusing from there made the
// path start by turning back, and every replan prepended one more step of
// that backward trail until the UAV stalled.
TEST(GuidePath, PlanReusingNeverStartsByTurningBack) {
  Grid grid(test::geometry().with_cells(100, 60), 0.0f);
  GuidePlanner planner;
  const PathPoint goal = centre(grid, 90, 40);
  std::vector<PathPoint> path = {centre(grid, 20, 10), centre(grid, 19, 11), centre(grid, 45, 14),
                                 goal};
  const double before = path_length(path);
  // Past the first vertex, a little beside the second segment.
  const PathPoint uav{path[0][0] + 0.2, path[0][1] - 0.1};
  for (int cycle = 0; cycle < 5; ++cycle) {
    const PathPoint at{uav[0] + 0.1 * cycle, uav[1]};
    ASSERT_EQ(planner.plan_reusing(grid.cview(), at, goal, path), GuidePathStatus::ok);
    ASSERT_TRUE(planner.last_info().reused);
    ASSERT_GE(path.size(), 2u);
    // The first step goes toward the goal, not back.
    const double sx = path[1][0] - path[0][0], sy = path[1][1] - path[0][1];
    EXPECT_GT(sx * (goal[0] - path[0][0]) + sy * (goal[1] - path[0][1]), 0.0) << "cycle " << cycle;
    // No trail accumulates: the path only gets shorter as the UAV advances.
    EXPECT_LE(path.size(), 4u);
    EXPECT_LT(path_length(path), before);
  }
}

// Regression (closed loop, a generated corner world with the visible lateral
// J_v): the UAV cut inside a corner of more than 90°, so the re-anchored path
// [UAV, corner, goal] started by turning back to the corner. The incoming
// segment is gone once the path starts at the UAV, and every reuse kept it:
// the UAV hovered between the corner and the turn for 30 s (a timeout).
TEST(GuidePath, PlanReusingDropsAPassedSharpCorner) {
  Grid grid(test::geometry().with_cells(100, 60), 0.0f);
  GuidePlanner planner;
  const PathPoint goal = centre(grid, 30, 50), corner = centre(grid, 60, 10);
  // Inside the corner, past it along the second leg and 0.44 m beside that
  // leg (farther than progress_segment's slack of 2 cells, within 1 m).
  const PathPoint uav = centre(grid, 53, 12);
  std::vector<PathPoint> path = {uav, corner, goal};
  ASSERT_EQ(planner.plan_reusing(grid.cview(), uav, goal, path), GuidePathStatus::ok);
  EXPECT_TRUE(planner.last_info().reused);
  ASSERT_EQ(path.size(), 2u);  // the corner is dropped: straight on to the goal
  EXPECT_EQ(path.back(), goal);
  // The shortcut blocked: A* plans afresh instead of flying back.
  for (int j = 20; j < 45; ++j) grid(45, j) = 1.0f;
  for (int i = 35; i < 56; ++i) grid(i, 30) = 1.0f;
  path = {uav, corner, goal};
  ASSERT_EQ(planner.plan_reusing(grid.cview(), uav, goal, path), GuidePathStatus::ok);
  EXPECT_FALSE(planner.last_info().reused);
  EXPECT_TRUE(path_still_valid(path, grid.cview()));
  // A corner still ahead, the UAV on the first leg farther than
  // reuse_max_deviation (1 m) from the second, is kept (closer, it is cut
  // when the shortcut is free, as above).
  grid = Grid(test::geometry().with_cells(100, 60), 0.0f);
  const PathPoint before = centre(grid, 44, 10);  // 1.28 m from the second leg
  path = {centre(grid, 40, 10), corner, goal};
  ASSERT_EQ(planner.plan_reusing(grid.cview(), before, goal, path), GuidePathStatus::ok);
  EXPECT_TRUE(planner.last_info().reused);
  ASSERT_EQ(path.size(), 3u);
  EXPECT_EQ(path[1], corner);
}

TEST(GuidePath, LocalGoalAtArcLength) {
  const std::vector<PathPoint> path = {{0.0, 0.0}, {3.0, 0.0}, {3.0, 4.0}, {3.0, 4.0}, {6.0, 8.0}};
  auto p = local_goal(path, 0.0);
  EXPECT_EQ(p, (PathPoint{0.0, 0.0}));
  p = local_goal(path, 2.0);
  EXPECT_NEAR(p[0], 2.0, 1e-12);
  EXPECT_NEAR(p[1], 0.0, 1e-12);
  p = local_goal(path, 5.5);
  EXPECT_NEAR(p[0], 3.0, 1e-12);
  EXPECT_NEAR(p[1], 2.5, 1e-12);
  p = local_goal(path, 7.5);  // 7 along the first two legs, 0.5 into the last
  EXPECT_NEAR(p[0], 3.3, 1e-12);
  EXPECT_NEAR(p[1], 4.4, 1e-12);
  p = local_goal(path, 100.0);
  EXPECT_EQ(p, (PathPoint{6.0, 8.0}));
  const std::vector<PathPoint> one = {{1.0, 2.0}};
  EXPECT_EQ(local_goal(one, 7.5), (PathPoint{1.0, 2.0}));
  expect_throws_naming([] { local_goal(std::vector<PathPoint>{}, 1.0); }, "local_goal.path");
  expect_throws_naming([&] { local_goal(path, -1.0); }, "local_goal.horizon");
  expect_throws_naming([&] { local_goal(path, std::nan("")); }, "local_goal.horizon");
  const std::vector<PathPoint> bad = {{0.0, 0.0}, {std::nan(""), 1.0}};
  expect_throws_naming([&] { local_goal(bad, 1.0); }, "local_goal.path[1]");
}

TEST(GuidePath, PathStillValidChecks) {
  Grid grid(test::geometry().with_cells(40, 40), 0.0f);
  grid(20, 20) = 1.0f;
  const auto v = grid.cview();
  EXPECT_FALSE(path_still_valid(std::vector<PathPoint>{}, v));
  EXPECT_TRUE(path_still_valid(std::vector<PathPoint>{centre(grid, 1, 1)}, v));
  EXPECT_FALSE(path_still_valid(std::vector<PathPoint>{centre(grid, 20, 20)}, v));
  // Through the blocked cell, and just past it.
  EXPECT_FALSE(
      path_still_valid(std::vector<PathPoint>{centre(grid, 10, 20), centre(grid, 30, 20)}, v));
  EXPECT_TRUE(
      path_still_valid(std::vector<PathPoint>{centre(grid, 10, 21), centre(grid, 30, 21)}, v));
  // Across the blocked cell's anti-diagonal.
  EXPECT_FALSE(path_still_valid(std::vector<PathPoint>{{1.9, 2.2}, {2.2, 1.9}}, v));
  // Grazing only its corner (2.0, 2.0): a corner crossing needs both side
  // cells free, so this is blocked; shifted by 1 cm it is free.
  EXPECT_FALSE(path_still_valid(std::vector<PathPoint>{{1.85, 2.15}, {2.15, 1.85}}, v));
  EXPECT_TRUE(path_still_valid(std::vector<PathPoint>{{1.84, 2.14}, {2.14, 1.84}}, v));
  // A thin wedge that touches the blocked cell's interior.
  EXPECT_FALSE(path_still_valid(std::vector<PathPoint>{{1.0, 1.0}, {3.0, 3.01}}, v));
  // Leaving the window.
  EXPECT_FALSE(path_still_valid(std::vector<PathPoint>{centre(grid, 1, 1), {5.0, 1.0}}, v));
  expect_throws_naming(
      [&] {
        path_still_valid(std::vector<PathPoint>{{0.1, INFINITY}}, v);
      },
      "path_still_valid.path[0]");
  expect_throws_naming(
      [&] {
        path_still_valid(std::vector<PathPoint>{{0.1, 0.1}}, v, std::nanf(""));
      },
      "blocked_threshold");
}

TEST(GuidePath, BadInputsThrowNamingTheField) {
  GuidePathParams p;
  p.horizon = -1.0;
  expect_throws_naming([&] { GuidePlanner x(p); }, "GuidePathParams.horizon");
  p = {};
  p.max_expansions = 0;
  expect_throws_naming([&] { p.validate(); }, "GuidePathParams.max_expansions");
  p = {};
  p.snap_radius_cells = -2;
  expect_throws_naming([&] { p.validate(); }, "GuidePathParams.snap_radius_cells");
  p = {};
  p.blocked_threshold = std::numeric_limits<float>::infinity();
  expect_throws_naming([&] { p.validate(); }, "GuidePathParams.blocked_threshold");
  p = {};
  p.reuse_max_deviation = std::nan("");
  expect_throws_naming([&] { p.validate(); }, "GuidePathParams.reuse_max_deviation");

  GuidePlanner planner;
  std::vector<PathPoint> path;
  const Grid empty;
  expect_throws_naming([&] { planner.plan(empty.cview(), {0, 0}, {1, 1}, path); }, "inflated");
  const Grid grid(test::geometry().with_cells(10, 10), 0.0f);
  expect_throws_naming(
      [&] {
        planner.plan(grid.cview(), {std::nan(""), 0}, {1, 1}, path);
      },
      "GuidePlanner.plan.start");
  expect_throws_naming(
      [&] {
        planner.plan(grid.cview(), {0, 0}, {1, INFINITY}, path);
      },
      "GuidePlanner.plan.goal");
  const ConstGridView narrow(grid.data(), 5, grid.geometry());
  expect_throws_naming([&] { planner.plan(narrow, {0, 0}, {1, 1}, path); }, "stride");
  expect_throws_naming([&] { planner.reserve(-1, 3); }, "nx");
}

TEST(GuidePath, StatusNames) {
  EXPECT_STREQ(to_string(GuidePathStatus::ok), "ok");
  EXPECT_STREQ(to_string(GuidePathStatus::start_blocked), "start_blocked");
  EXPECT_STREQ(to_string(GuidePathStatus::goal_blocked), "goal_blocked");
  EXPECT_STREQ(to_string(GuidePathStatus::goal_outside_window), "goal_outside_window");
  EXPECT_STREQ(to_string(GuidePathStatus::start_outside_window), "start_outside_window");
  EXPECT_STREQ(to_string(GuidePathStatus::no_path), "no_path");
  EXPECT_STREQ(to_string(GuidePathStatus::expansion_limit), "expansion_limit");
}

}  // namespace
}  // namespace spot

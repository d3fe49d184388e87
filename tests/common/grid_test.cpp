// Tests for the owning grid, views, world↔cell transforms and window shifts.
#include "spot/grid.hpp"

#include <gtest/gtest.h>

#include <limits>

#include <cstdint>
#include <iostream>
#include <string>

#include "spot/dispatch.hpp"
#include "spot/error.hpp"
#include "tests/common/test_geometry.hpp"

namespace spot {
namespace {

// The window most tests here use; a test names what it changes.
const test::Geometry kWindow = test::geometry().with_resolution(0.5).with_origin(-2.0, 1.0);

TEST(Grid, RowsArePaddedAndAligned) {
  Grid grid(kWindow.with_cells(17, 3), 1.5f);
  EXPECT_EQ(grid.stride(), 32);
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(grid.row(j)) % kGridAlignment, 0u);
    for (int i = 0; i < 17; ++i) EXPECT_EQ(grid(i, j), 1.5f);
  }
}

TEST(Grid, WorldCellTransforms) {
  const GridGeometry g = kWindow.with_cells(10, 10);
  EXPECT_DOUBLE_EQ(g.cell_centre_x(0), -1.75);
  EXPECT_DOUBLE_EQ(g.cell_centre_y(3), 2.75);
  EXPECT_EQ(g.cell_x(-1.75), 0);
  EXPECT_EQ(g.cell_x(-2.01), -1);
  EXPECT_EQ(g.cell_y(2.99), 3);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(g.cell_x(g.cell_centre_x(i)), i);
}

// Far points saturate at ±2^30 instead of overflowing int (undefined
// behaviour; the planner_step fuzzer found it with a start at −5e300 m).
TEST(Grid, FarPointsSaturateOutsideEveryGrid) {
  const GridGeometry g = kWindow.with_cells(10, 10);
  EXPECT_EQ(g.cell_x(-5e300), -(1 << 30));
  EXPECT_EQ(g.cell_x(5e300), 1 << 30);
  EXPECT_EQ(g.cell_y(-3.7e248), -(1 << 30));
  EXPECT_EQ(g.cell_y(std::numeric_limits<double>::infinity()), 1 << 30);
  EXPECT_EQ(g.cell_x(std::numeric_limits<double>::quiet_NaN()), -(1 << 30));
  EXPECT_FALSE(g.contains(g.cell_x(1e300), 0));
  // Inside the saturation bound the floor is exact.
  EXPECT_EQ(g.cell_x(g.origin_x + 1e8 * g.resolution + 0.5 * g.resolution), 100000000);
}

TEST(Grid, ValidateNamesTheField) {
  GridGeometry g = kWindow.with_cells(4, 4);
  g.resolution = 0.0;
  try {
    g.validate();
    FAIL() << "zero resolution accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("resolution"), std::string::npos) << e.what();
  }
  g = kWindow.with_cells(kMaxGridSide + 1, 4);
  EXPECT_THROW(g.validate(), InvalidArgument);
  g = kWindow.with_cells(4, 4);
  g.origin_x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(g.validate(), InvalidArgument);
  EXPECT_THROW(Grid(kWindow.with_cells(-1, 3)), InvalidArgument);
}

// Shifting must equal reading the old grid at (i + di, j + dj), with the
// default wherever that is outside, for shifts in every direction.
TEST(Grid, ShiftMovesContentAndFillsEnteringCells) {
  const int nx = 7, ny = 5;
  for (int di = -8; di <= 8; ++di) {
    for (int dj = -6; dj <= 6; ++dj) {
      Grid grid(kWindow.with_cells(nx, ny));
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) grid(i, j) = static_cast<float>(100 * j + i);
      const Grid old = grid;
      const float* before = grid.data();
      grid.shift({di, dj}, -1.0f);
      EXPECT_EQ(grid.data(), before) << "shift reallocated";
      EXPECT_DOUBLE_EQ(grid.geometry().origin_x, old.geometry().origin_x + di * 0.5);
      EXPECT_DOUBLE_EQ(grid.geometry().origin_y, old.geometry().origin_y + dj * 0.5);
      for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nx; ++i) {
          const bool inside = old.geometry().contains(i + di, j + dj);
          const float want = inside ? old(i + di, j + dj) : -1.0f;
          ASSERT_EQ(grid(i, j), want) << "di=" << di << " dj=" << dj << " i=" << i << " j=" << j;
        }
      }
    }
  }
}

TEST(Grid, ShiftKeepsWorldContent) {
  // A cell's value stays attached to the same world point after a shift.
  Grid grid(kWindow.with_cells(20, 20), 0.0f);
  grid(12, 9) = 7.0f;
  const double x = grid.geometry().cell_centre_x(12), y = grid.geometry().cell_centre_y(9);
  grid.shift(window_shift_to_centre(grid.geometry(), x, y), 0.0f);
  const GridGeometry& g = grid.geometry();
  EXPECT_EQ(g.cell_x(x), 10);
  EXPECT_EQ(g.cell_y(y), 10);
  EXPECT_EQ(grid(g.cell_x(x), g.cell_y(y)), 7.0f);
}

TEST(Grid, WindowShiftHysteresis) {
  const GridGeometry g = kWindow.with_cells(20, 20);
  const double cx = g.cell_centre_x(10), cy = g.cell_centre_y(10);
  EXPECT_TRUE(window_shift_to_centre(g, cx, cy).none());
  EXPECT_TRUE(window_shift_to_centre(g, cx + 1.0, cy, 2).none());  // 2 cells
  const WindowShift s = window_shift_to_centre(g, cx + 1.5, cy - 2.0, 2);
  EXPECT_EQ(s.di, 3);
  EXPECT_EQ(s.dj, -4);
}

TEST(Grid, EmptyGridIsFine) {
  Grid grid(kWindow.with_cells(0, 0));
  grid.shift({3, -2}, 1.0f);
  grid.fill(2.0f);
  EXPECT_TRUE(grid.view().empty());
}

TEST(Dispatch, TargetsCanBePinnedAndNamed) {
  const auto targets = available_targets();
  ASSERT_FALSE(targets.empty());
  std::string names;
  for (const auto& t : targets) names += " " + t;
  std::cout << "SIMD targets of this build and CPU:" << names << "\n";  // tools/test-aarch64.sh
  for (const auto& t : targets) {
    set_target(t);
    EXPECT_EQ(current_target(), t);
  }
  set_target("best");
  EXPECT_EQ(current_target(), targets.front());
  EXPECT_THROW(set_target("avx9000"), InvalidArgument);
  EXPECT_EQ(current_target(), targets.front());
}

}  // namespace
}  // namespace spot

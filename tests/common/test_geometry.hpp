// The tests' one way to write a GridGeometry, with named parts so that no
// argument order can be confused:
//   test::geometry().with_cells(40, 30).with_resolution(0.05).with_origin(-1.0, 2.0)
// Each with_* returns a changed copy, so a file can name its usual window
// once and vary it:
//   const test::Geometry kWindow = test::geometry().with_origin(-20.0, -20.0);
//   ... kWindow.with_cells(400, 400) ...
// A test::Geometry is a GridGeometry (it adds no fields), so it goes wherever
// one is expected. Unset parts keep GridGeometry's defaults: 0 × 0 cells of
// 0.1 m, origin (0, 0).
#pragma once

#include "spot/grid.hpp"

namespace spot::test {

struct Geometry : GridGeometry {
  // nx cells along x (row length), ny along y (rows).
  constexpr Geometry with_cells(int cells_x, int cells_y) const {
    Geometry g = *this;
    g.nx = cells_x;
    g.ny = cells_y;
    return g;
  }
  // Side of a cell, m.
  constexpr Geometry with_resolution(double metres) const {
    Geometry g = *this;
    g.resolution = metres;
    return g;
  }
  // World (x, y) of the lower-left corner of cell (0, 0), m.
  constexpr Geometry with_origin(double x, double y) const {
    Geometry g = *this;
    g.origin_x = x;
    g.origin_y = y;
    return g;
  }
};

constexpr Geometry geometry() { return Geometry{}; }

}  // namespace spot::test

// Tests of the occlusion-aware observation region (include/spot/visible_region.hpp,
// docs/model.md R4, R5): the SIMD kernel against the scalar reference on
// every target, what a wall hides, the disk sum it reduces to in the open,
// the B-spline lattice's exact gradient, and validation.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "common/targets.hpp"
#include "common/test_geometry.hpp"
#include "spot/error.hpp"
#include "spot/grid.hpp"
#include "spot/region.hpp"
#include "spot/visible_region.hpp"

namespace spot {
namespace {

const test::Geometry kWindow = test::geometry().with_origin(-10.0, -10.0).with_resolution(0.1);

void fill_box(Grid& g, double x0, double y0, double x1, double y1, float value) {
  const GridGeometry& geo = g.geometry();
  for (int j = 0; j < geo.ny; ++j) {
    for (int i = 0; i < geo.nx; ++i) {
      const double x = geo.origin_x + (i + 0.5) * geo.resolution;
      const double y = geo.origin_y + (j + 0.5) * geo.resolution;
      if (x >= x0 && x < x1 && y >= y0 && y < y1) g(i, j) = value;
    }
  }
}

// A smooth positive field with a rough part, and a few random boxes.
struct Scene {
  Grid urgency, occupied;
  explicit Scene(const GridGeometry& g, unsigned seed) : urgency(g, 0.0f), occupied(g, 0.0f) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int j = 0; j < g.ny; ++j) {
      for (int i = 0; i < g.nx; ++i) {
        urgency(i, j) =
            static_cast<float>(0.5 + 0.4 * std::sin(0.07 * i + 0.05 * j) + 0.1 * unit(rng));
      }
    }
    const double w = g.nx * g.resolution, h = g.ny * g.resolution;
    for (int b = 0; b < 12; ++b) {
      const double x = g.origin_x + unit(rng) * w, y = g.origin_y + unit(rng) * h;
      fill_box(occupied, x, y, x + 0.1 + 2.0 * unit(rng), y + 0.1 + 2.0 * unit(rng), 1.0f);
    }
  }
};

TEST(VisibleRegion, MatchesReferenceOnEveryTarget) {
  const GridGeometry g = kWindow.with_cells(200, 160);
  const Scene scene(g, 7u);
  std::mt19937 rng(11u);
  std::uniform_real_distribution<double> px(-11.0, 11.0), py(-11.0, 7.0);
  std::vector<std::array<double, 2>> points;
  for (int k = 0; k < 60; ++k) points.push_back({px(rng), py(rng)});
  points.push_back({-10.0, -10.0});  // the window's corner
  points.push_back({-30.0, 0.0});    // far outside: 0
  for (const VisibleRegionParams params :
       {VisibleRegionParams{}, VisibleRegionParams{3.0, 64, 0.1, 0.25},
        VisibleRegionParams{6.0, 16, 0.3, 0.05}, VisibleRegionParams{5.0, 48, 0.0, 0.0}}) {
    std::vector<double> ref;
    for (const auto& p : points) {
      ref.push_back(
          visible_value_reference(scene.urgency.view(), scene.occupied.view(), p[0], p[1], params));
    }
    // The bound of the float summation: the open disk's sum of max U.
    const double bound = std::numbers::pi * params.range * params.range * 1.0;
    test::for_each_target([&](const std::string&) {
      VisibleRegion region;
      region.set_field(scene.urgency.view(), scene.occupied.view(), params);
      std::vector<double> fast(points.size());
      region.evaluate(points, fast);
      for (std::size_t k = 0; k < points.size(); ++k) {
        EXPECT_NEAR(fast[k], ref[k], 1e-5 * bound)
            << "point " << k << " (" << points[k][0] << ", " << points[k][1] << ")";
      }
      EXPECT_EQ(fast.back(), 0.0);
    });
  }
}

TEST(VisibleRegion, ResultsDoNotDependOnTheThreadCount) {
  const GridGeometry g = kWindow.with_cells(200, 200);
  const Scene scene(g, 3u);
  VisibleRegion region;
  region.set_field(scene.urgency.view(), scene.occupied.view(), {});
  std::vector<std::array<double, 2>> points;
  for (int k = 0; k < 200; ++k) points.push_back({-9.0 + 0.09 * k, 5.0 * std::sin(0.1 * k)});
  std::vector<double> one(points.size()), two(points.size());
  test::with_threads(1, [&] { region.evaluate(points, one); });
  test::with_threads(2, [&] { region.evaluate(points, two); });
  EXPECT_EQ(one, two);
}

// In the open, (R4) is the midpoint rule of the disk sum: exact for a
// constant field when r_s/Δρ is an integer.
TEST(VisibleRegion, InTheOpenItIsTheDiskSum) {
  const GridGeometry g = kWindow.with_cells(200, 200);
  const Grid constant(g, 0.25f), nothing(g, 0.0f);
  VisibleRegion region;
  region.set_field(constant.view(), nothing.view(), {});
  EXPECT_NEAR(region.value(0.03, -0.02), 0.25 * std::numbers::pi * 36.0, 1e-4 * 0.25 * 36.0);
  // A varying field: against the exact disk integral of the cells, within
  // the midpoint rule's discretisation (a few cells along the circle).
  const Scene scene(g, 5u);
  region.set_field(scene.urgency.view(), nothing.view(), {});
  const double disk = disk_value_reference(scene.urgency.view(), 0.4, 0.7, 6.0);
  EXPECT_NEAR(region.value(0.4, 0.7), disk, 0.01 * disk);
}

// A wall between the point and the urgency hides it; a gap in the wall lets
// some through; a point beside the gap sees more than one behind the wall's
// end.
TEST(VisibleRegion, AWallHidesWhatIsBehindIt) {
  const GridGeometry g = kWindow.with_cells(200, 200);
  Grid urgency(g, 0.0f), wall(g, 0.0f), open(g, 0.0f);
  fill_box(urgency, 2.0, -3.0, 5.0, 3.0, 1.0f);  // 3 m × 6 m of urgency
  fill_box(wall, 1.0, -5.0, 1.2, 5.0, 1.0f);     // a wall in front of it
  VisibleRegion region;
  region.set_field(urgency.view(), open.view(), {});
  const double seen = region.value(-1.0, 0.0);
  EXPECT_GT(seen, 0.8 * 18.0);  // most of the 18 m² is within 6 m
  region.set_field(urgency.view(), wall.view(), {});
  EXPECT_EQ(region.value(-1.0, 0.0), 0.0);
  fill_box(wall, 1.0, -0.5, 1.2, 0.5, 0.0f);  // a 1 m gap
  region.set_field(urgency.view(), wall.view(), {});
  const double through_gap = region.value(-1.0, 0.0);
  EXPECT_GT(through_gap, 0.05 * seen);
  EXPECT_LT(through_gap, 0.6 * seen);
  // Closer to the gap the camera sees a wider cone behind it.
  EXPECT_GT(region.value(0.5, 0.0), through_gap);
}

TEST(VisibleLattice, GradientIsTheDerivativeOfTheValue) {
  const GridGeometry g = kWindow.with_cells(200, 200);
  const Scene scene(g, 9u);
  VisibleRegion region;
  region.set_field(scene.urgency.view(), scene.occupied.view(), {});
  VisibleLattice lattice;
  lattice.reset(region, 0.4);
  std::mt19937 rng(2u);
  std::uniform_real_distribution<double> coord(-9.5, 9.5);
  constexpr double kStep = 1e-5;
  for (int k = 0; k < 40; ++k) {
    const double x = coord(rng), y = coord(rng);
    double gx = 0.0, gy = 0.0;
    lattice.query(x, y, &gx, &gy);
    const double fdx = (lattice.query(x + kStep, y, nullptr, nullptr) -
                        lattice.query(x - kStep, y, nullptr, nullptr)) /
                       (2 * kStep);
    const double fdy = (lattice.query(x, y + kStep, nullptr, nullptr) -
                        lattice.query(x, y - kStep, nullptr, nullptr)) /
                       (2 * kStep);
    const double scale = std::max(1.0, std::hypot(gx, gy));
    EXPECT_NEAR(gx, fdx, 1e-5 * scale) << "at (" << x << ", " << y << ")";
    EXPECT_NEAR(gy, fdy, 1e-5 * scale) << "at (" << x << ", " << y << ")";
  }
}

// At a node, the B-spline is (V(n−1) + 4 V(n) + V(n+1))/6 along each axis;
// nodes are computed once per reset.
TEST(VisibleLattice, NodesAreTheRegionsValuesComputedOnce) {
  const GridGeometry g = kWindow.with_cells(200, 200);
  const Scene scene(g, 4u);
  VisibleRegion region;
  region.set_field(scene.urgency.view(), scene.occupied.view(), {});
  VisibleLattice lattice;
  const double h = 0.5;
  lattice.reset(region, h);
  const int k = 20, l = 14;  // node (k, l) at origin + (k, l)·h
  const double x = g.origin_x + k * h, y = g.origin_y + l * h;
  const double w[3] = {1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0};
  double expected = 0.0;
  for (int b = -1; b <= 1; ++b) {
    for (int a = -1; a <= 1; ++a) {
      expected += w[a + 1] * w[b + 1] * region.value(x + a * h, y + b * h);
    }
  }
  EXPECT_NEAR(lattice.query(x, y, nullptr, nullptr), expected, 1e-9 * std::abs(expected) + 1e-12);
  const long after_first = lattice.nodes_computed();
  EXPECT_EQ(after_first, 16);                         // the 4 × 4 nodes of one lattice cell
  lattice.query(x + 0.1, y + 0.1, nullptr, nullptr);  // same cell
  EXPECT_EQ(lattice.nodes_computed(), after_first);
  lattice.reset(region, h);
  EXPECT_EQ(lattice.nodes_computed(), 0);
}

TEST(VisibleLattice, OutsideTheWindowTheGradientAlongTheClampedAxisIsZero) {
  const GridGeometry g = kWindow.with_cells(100, 100);
  const Scene scene(g, 6u);
  VisibleRegion region;
  region.set_field(scene.urgency.view(), scene.occupied.view(), {});
  VisibleLattice lattice;
  lattice.reset(region, 0.4);
  double gx = 1.0, gy = 1.0;
  const double inside_edge = lattice.query(-10.0, -5.0, nullptr, nullptr);
  EXPECT_EQ(lattice.query(-14.0, -5.0, &gx, &gy), inside_edge);
  EXPECT_EQ(gx, 0.0);
  EXPECT_TRUE(std::isfinite(gy));
}

TEST(VisibleRegion, BadInputIsRejectedNamingTheField) {
  const GridGeometry g = kWindow.with_cells(50, 50);
  const Grid u(g, 0.0f), occ(g, 0.0f), other(kWindow.with_cells(50, 40), 0.0f);
  VisibleRegion region;
  test::expect_throws_naming(
      [&] {
        region.set_field(u.view(), occ.view(), {6.0, 24, 0.2, 0.0});
      },
      "VisibleRegionParams.rays");
  test::expect_throws_naming(
      [&] {
        region.set_field(u.view(), occ.view(), {-1.0, 64, 0.2, 0.0});
      },
      "VisibleRegionParams.range");
  test::expect_throws_naming(
      [&] {
        region.set_field(u.view(), occ.view(), {6.0, 64, 0.2, 7.0});
      },
      "VisibleRegionParams.step");
  test::expect_throws_naming(
      [&] {
        region.set_field(u.view(), occ.view(), {6.0, 64, -0.2, 0.0});
      },
      "VisibleRegionParams.cell");
  test::expect_throws_naming([&] { region.set_field(u.view(), other.view(), {}); }, "geometry");
  test::expect_throws_naming([&] { region.value(0.0, 0.0); }, "set_field");
  region.set_field(u.view(), occ.view(), {});
  test::expect_throws_naming([&] { region.value(NAN, 0.0); }, "points[0]");
  Grid bad(g, 0.0f);
  bad(25, 25) = NAN;
  test::expect_throws_naming([&] { region.set_field(bad.view(), occ.view(), {}); },
                             "cell (25, 25)");
  // A failed set_field leaves no field behind.
  test::expect_throws_naming([&] { region.value(0.0, 0.0); }, "set_field");
  VisibleLattice lattice;
  test::expect_throws_naming([&] { lattice.reset(region, 0.4); }, "no field");
  region.set_field(u.view(), occ.view(), {});
  test::expect_throws_naming([&] { lattice.query(0.0, 0.0, nullptr, nullptr); }, "reset");
  test::expect_throws_naming([&] { lattice.reset(region, 0.01); }, "spacing");
}

}  // namespace
}  // namespace spot

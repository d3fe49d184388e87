// Tests of the Euclidean distance transforms and the distance field
// (docs/model.md (D1)–(D3)): the reference against a brute force over the
// occupied cells, every SIMD target against the reference, exact radial
// distances, degenerate maps, in-place and unaligned views, 1 vs 2 threads,
// bilinear exactness and gradients against finite differences, validation
// messages, and no allocation once the workspace is warm.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "spot/distance_field.hpp"
#include "spot/error.hpp"
#include "spot/grid.hpp"
#include "tests/common/allocation_counter.hpp"
#include "tests/common/targets.hpp"
#include "tests/common/test_geometry.hpp"

namespace spot {
namespace {

using test::for_each_target;
using test::with_threads;

// Occupied (1) with probability `density`; a few cells hold other values on
// either side of the 0.5 threshold (and NaN: free).
Grid random_map(int nx, int ny, double density, std::uint32_t seed, double res = 0.1) {
  Grid grid(test::geometry().with_cells(nx, ny).with_resolution(res));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const double a = u(rng);
      float value = a < density ? 1.0f : 0.0f;
      const double b = u(rng);
      if (b < 0.02) value = value > 0.5f ? 0.5f : 0.4999f;
      if (b > 0.995 && value == 0.0f) value = std::numeric_limits<float>::quiet_NaN();
      grid(i, j) = value;
    }
  }
  return grid;
}

bool occupied_cell(float v) { return v >= 0.5f; }

// Test-only brute force of (D1) / (D2): every cell against every occupied
// (resp. free) cell, squared distances in integers.
Grid brute_force(const Grid& occ, bool signed_field) {
  const int nx = occ.nx(), ny = occ.ny();
  const double res = occ.geometry().resolution;
  std::vector<std::pair<int, int>> occupied, free_cells;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      (occupied_cell(occ(i, j)) ? occupied : free_cells).emplace_back(i, j);
    }
  }
  const auto nearest = [](const std::vector<std::pair<int, int>>& set, int i, int j) {
    std::int64_t best = std::numeric_limits<std::int64_t>::max();
    for (const auto& [p, q] : set) {
      const std::int64_t di = i - p, dj = j - q;
      best = std::min(best, di * di + dj * dj);
    }
    return best == std::numeric_limits<std::int64_t>::max()
               ? std::numeric_limits<double>::infinity()
               : static_cast<double>(best);
  };
  Grid out(occ.geometry());
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      double value;
      if (signed_field && occupied_cell(occ(i, j))) {
        value = -std::min(kDistanceCap, res * (std::sqrt(nearest(free_cells, i, j)) - 1.0));
      } else {
        value = std::min(kDistanceCap, res * std::sqrt(nearest(occupied, i, j)));
      }
      out(i, j) = static_cast<float>(value);
    }
  }
  return out;
}

Grid reference(const Grid& occ, bool signed_field) {
  Grid out(occ.geometry());
  if (signed_field) {
    signed_distance_transform_reference(occ.view(), out.view());
  } else {
    distance_transform_reference(occ.view(), out.view());
  }
  return out;
}

Grid fast(const Grid& occ, bool signed_field, DistanceTransformWorkspace& ws) {
  Grid out(occ.geometry(), -7.0f);
  if (signed_field) {
    signed_distance_transform(occ.view(), out.view(), ws);
  } else {
    distance_transform(occ.view(), out.view(), ws);
  }
  return out;
}

void expect_equal(const Grid& a, const Grid& b) {
  ASSERT_EQ(a.nx(), b.nx());
  ASSERT_EQ(a.ny(), b.ny());
  for (int j = 0; j < a.ny(); ++j) {
    for (int i = 0; i < a.nx(); ++i) ASSERT_EQ(a(i, j), b(i, j)) << "cell " << i << "," << j;
  }
}

// The fast kernels' stated tolerance: float rounding of res·sqrt(d²).
void expect_close(const Grid& fast_out, const Grid& ref) {
  const double res = ref.geometry().resolution;
  for (int j = 0; j < ref.ny(); ++j) {
    for (int i = 0; i < ref.nx(); ++i) {
      const double r = ref(i, j), f = fast_out(i, j);
      ASSERT_TRUE(std::isfinite(f)) << "cell " << i << "," << j;
      ASSERT_LE(std::abs(f - r), 3e-7 * (std::abs(r) + res)) << "cell " << i << "," << j;
    }
  }
}

struct Size {
  int nx, ny;
};
const Size kSizes[] = {{0, 0},  {0, 7},  {7, 0},  {1, 1},  {1, 9},   {9, 1},   {17, 5},
                       {5, 17}, {15, 3}, {16, 4}, {17, 6}, {33, 31}, {64, 64}, {100, 37}};
const double kDensities[] = {0.0, 0.002, 0.05, 0.3, 0.9, 1.0};

TEST(DistanceTransformReference, MatchesBruteForceOnRandomMaps) {
  std::uint32_t seed = 1;
  for (const Size s : kSizes) {
    for (const double density : kDensities) {
      for (const bool signed_field : {false, true}) {
        SCOPED_TRACE(std::to_string(s.nx) + "x" + std::to_string(s.ny) + " density " +
                     std::to_string(density) + (signed_field ? " signed" : ""));
        const Grid occ = random_map(s.nx, s.ny, density, seed++);
        expect_equal(reference(occ, signed_field), brute_force(occ, signed_field));
      }
    }
  }
}

TEST(DistanceTransform, EveryTargetMatchesReference) {
  DistanceTransformWorkspace ws;
  for_each_target([&](const std::string&) {
    std::uint32_t seed = 100;
    for (const Size s : kSizes) {
      for (const double density : kDensities) {
        for (const bool signed_field : {false, true}) {
          SCOPED_TRACE(std::to_string(s.nx) + "x" + std::to_string(s.ny) + " density " +
                       std::to_string(density) + (signed_field ? " signed" : ""));
          const Grid occ = random_map(s.nx, s.ny, density, seed++);
          expect_close(fast(occ, signed_field, ws), reference(occ, signed_field));
        }
      }
    }
    // A larger grid that takes the parallel path, odd sizes.
    const Grid occ = random_map(257, 203, 0.01, 7);
    expect_close(fast(occ, false, ws), reference(occ, false));
    expect_close(fast(occ, true, ws), reference(occ, true));
    // Wide enough that the lockstep envelope's packed int32 does not fit
    // ((1299² + 12²)·2¹¹ >= 2³¹): the row-by-row int64 envelope.
    const Grid wide = random_map(1300, 13, 0.003, 8);
    expect_close(fast(wide, false, ws), reference(wide, false));
    expect_close(fast(wide, true, ws), reference(wide, true));
  });
}

TEST(DistanceTransform, SquaredCellDistancesAreExact) {
  // Far from the cap, res = 1: the fast result is sqrt of an exact integer.
  const Grid occ = random_map(300, 250, 0.001, 9, 1.0);
  DistanceTransformWorkspace ws;
  const Grid f = fast(occ, false, ws);
  const Grid b = brute_force(occ, false);
  for (int j = 0; j < occ.ny(); ++j) {
    for (int i = 0; i < occ.nx(); ++i) {
      const double d2 = static_cast<double>(f(i, j)) * f(i, j);
      ASSERT_EQ(std::llround(d2), std::llround(static_cast<double>(b(i, j)) * b(i, j)));
    }
  }
}

TEST(DistanceTransform, SingleObstacleGivesRadialDistance) {
  const double res = 0.25;
  Grid occ(test::geometry().with_cells(41, 29).with_resolution(res), 0.0f);
  occ(13, 20) = 1.0f;
  DistanceTransformWorkspace ws;
  for_each_target([&](const std::string&) {
    for (const bool signed_field : {false, true}) {
      const Grid f = fast(occ, signed_field, ws);
      const Grid r = reference(occ, signed_field);
      for (int j = 0; j < occ.ny(); ++j) {
        for (int i = 0; i < occ.nx(); ++i) {
          const double exact = res * std::hypot(i - 13.0, j - 20.0);
          ASSERT_NEAR(r(i, j), exact, 1e-6 * (exact + 1));
          ASSERT_NEAR(f(i, j), exact, 1e-6 * (exact + 1));
        }
      }
      EXPECT_EQ(f(13, 20), 0.0f);  // the single occupied cell is a boundary cell: 0 either way
    }
  });
}

TEST(DistanceTransform, AllOccupiedAndNoneOccupied) {
  DistanceTransformWorkspace ws;
  for_each_target([&](const std::string&) {
    for (const Size s : {Size{1, 1}, Size{17, 5}, Size{200, 150}}) {
      const Grid full(test::geometry().with_cells(s.nx, s.ny), 1.0f);
      const Grid none(test::geometry().with_cells(s.nx, s.ny), 0.0f);
      const Grid f_full = fast(full, false, ws), f_none = fast(none, false, ws);
      const Grid s_full = fast(full, true, ws), s_none = fast(none, true, ws);
      for (int j = 0; j < s.ny; ++j) {
        for (int i = 0; i < s.nx; ++i) {
          ASSERT_EQ(f_full(i, j), 0.0f);
          ASSERT_EQ(f_none(i, j), static_cast<float>(kDistanceCap));
          ASSERT_EQ(s_full(i, j), -static_cast<float>(kDistanceCap));
          ASSERT_EQ(s_none(i, j), static_cast<float>(kDistanceCap));
        }
      }
      expect_equal(reference(full, true), s_full);
      expect_equal(reference(none, false), f_none);
    }
  });
}

TEST(DistanceTransform, SignedFieldInsideAThickWall) {
  // A wall 7 cells thick (i = 10..16): inside values 0, −res, −2res, −3res, …
  const double res = 0.1;
  Grid occ(test::geometry().with_cells(30, 12).with_resolution(res), 0.0f);
  for (int j = 0; j < 12; ++j)
    for (int i = 10; i <= 16; ++i) occ(i, j) = 1.0f;
  DistanceTransformWorkspace ws;
  const Grid s = fast(occ, true, ws);
  for (int j = 0; j < 12; ++j) {
    EXPECT_NEAR(s(9, j), res, 1e-7);
    EXPECT_NEAR(s(10, j), 0.0, 1e-7);
    EXPECT_NEAR(s(11, j), -res, 1e-7);
    EXPECT_NEAR(s(13, j), -3 * res, 1e-7);
    EXPECT_NEAR(s(16, j), 0.0, 1e-7);
    EXPECT_NEAR(s(20, j), 4 * res, 1e-6);
  }
}

TEST(DistanceTransform, InPlaceAndUnalignedViews) {
  const Grid occ = random_map(37, 23, 0.05, 11);
  const Grid want = reference(occ, true);
  DistanceTransformWorkspace ws;
  for_each_target([&](const std::string&) {
    for (const bool signed_field : {false, true}) {
      const Grid ref = reference(occ, signed_field);
      // Tight rows (stride == nx), data starting one float past an aligned address.
      std::vector<float> in(1 + 37 * 23), out(1 + 37 * 23, -1.0f);
      for (int j = 0; j < 23; ++j)
        for (int i = 0; i < 37; ++i) in[1 + j * 37 + i] = occ(i, j);
      const ConstGridView vin(in.data() + 1, 37, occ.geometry());
      const GridView vout(out.data() + 1, 37, occ.geometry());
      if (signed_field) {
        signed_distance_transform(vin, vout, ws);
      } else {
        distance_transform(vin, vout, ws);
      }
      EXPECT_EQ(out[0], -1.0f);  // nothing written before the view
      Grid copy(occ.geometry());
      for (int j = 0; j < 23; ++j)
        for (int i = 0; i < 37; ++i) copy(i, j) = vout(i, j);
      expect_close(copy, ref);
      // In place: distance aliases occupied.
      Grid inplace = occ;
      if (signed_field) {
        signed_distance_transform(inplace.view(), inplace.view(), ws);
        Grid r = occ;
        signed_distance_transform_reference(r.view(), r.view());
        expect_equal(r, want);
      } else {
        distance_transform(inplace.view(), inplace.view(), ws);
      }
      expect_close(inplace, ref);
    }
  });
}

TEST(DistanceTransform, OneAndTwoThreadsBitIdentical) {
  const Grid occ = random_map(401, 333, 0.01, 21);
  DistanceTransformWorkspace ws;
  for (const bool signed_field : {false, true}) {
    Grid one, two, in_place = occ;
    with_threads(1, [&] { one = fast(occ, signed_field, ws); });
    with_threads(2, [&] {
      two = fast(occ, signed_field, ws);
      // In place on two threads: phase 1 reads other threads' columns.
      if (signed_field) {
        signed_distance_transform(in_place.view(), in_place.view(), ws);
      } else {
        distance_transform(in_place.view(), in_place.view(), ws);
      }
    });
    expect_equal(one, two);
    expect_equal(one, in_place);
  }
  // Schedule B (too wide for the lockstep envelope) on 1 and 2 threads.
  const Grid wide = random_map(1400, 20, 0.002, 22);
  Grid one, two;
  with_threads(1, [&] { one = fast(wide, true, ws); });
  with_threads(2, [&] { two = fast(wide, true, ws); });
  expect_equal(one, two);
}

// Dense and structured maps on every schedule: square grids (schedule A,
// serial and parallel), a wide and a tall grid that take schedule B (the
// column sweeps and the int64 row envelope), on every target and 1 and 2
// threads. Solid blocks touching each border, a checkerboard, stripes, a
// single free cell in a full map and a single occupied cell: the signed
// field's free-cell sweeps (down and up) matter only where occupied runs are
// long, which sparse random maps never have.
std::vector<std::pair<std::string, Grid>> structured_maps(int nx, int ny) {
  std::vector<std::pair<std::string, Grid>> maps;
  const auto make = [&](const std::string& name, auto occupied) {
    Grid g(test::geometry().with_cells(nx, ny));
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) g(i, j) = occupied(i, j) ? 1.0f : 0.0f;
    }
    maps.emplace_back(name, std::move(g));
  };
  const int bx = std::max(1, nx / 3), by = std::max(1, ny / 3);
  make("block at the bottom border", [&](int i, int j) { return j < by && i >= bx && i < 2 * bx; });
  make("block at the top border",
       [&](int i, int j) { return j >= ny - by && i >= bx && i < 2 * bx; });
  make("block at the left border", [&](int i, int j) { return i < bx && j >= by && j < 2 * by; });
  make("block at the right border",
       [&](int i, int j) { return i >= nx - bx && j >= by && j < 2 * by; });
  make("checkerboard", [](int i, int j) { return (i + j) % 2 == 0; });
  make("horizontal stripes", [](int, int j) { return j % 4 < 2; });
  make("vertical stripes", [](int i, int) { return i % 5 < 3; });
  make("single free cell", [&](int i, int j) { return !(i == nx / 2 && j == ny / 2); });
  make("single free corner", [&](int i, int j) { return !(i == nx - 1 && j == 0); });
  make("single occupied cell", [&](int i, int j) { return i == nx / 3 && j == ny - 1; });
  return maps;
}

TEST(DistanceTransform, StructuredMapsOnEverySchedule) {
  // 64²: schedule A on one thread (< 16384 cells); 160×130: A split over
  // the threads; 1300×13 and 13×1300: schedule B ((1299² + 12²)·2^k >= 2³¹),
  // split over the threads.
  const Size sizes[] = {{64, 64}, {160, 130}, {1300, 13}, {13, 1300}};
  DistanceTransformWorkspace ws;
  for (const Size s : sizes) {
    for (const auto& map : structured_maps(s.nx, s.ny)) {
      // Named members, not structured bindings: clang 14 (the tsan preset)
      // cannot capture a structured binding in a lambda.
      const std::string& name = map.first;
      const Grid& occ = map.second;
      const Grid ref_unsigned = reference(occ, false), ref_signed = reference(occ, true);
      for_each_target([&](const std::string&) {
        for (const int threads : {1, 2}) {
          SCOPED_TRACE(std::to_string(s.nx) + "x" + std::to_string(s.ny) + " " + name + ", " +
                       std::to_string(threads) + " threads");
          with_threads(threads, [&] {
            expect_close(fast(occ, false, ws), ref_unsigned);
            expect_close(fast(occ, true, ws), ref_signed);
          });
        }
      });
    }
  }
}

// The workspace grows to the largest grid and thread count it has seen: one
// workspace across sizes (both schedules), thread counts and both fields
// gives the bits of a fresh workspace per call.
TEST(DistanceTransform, ReusedWorkspaceMatchesAFreshOne) {
  struct Call {
    Size size;
    int threads;
    bool signed_field;
  };
  const Call calls[] = {{{20, 17}, 1, true},    {{300, 200}, 2, true}, {{1300, 13}, 2, true},
                        {{64, 64}, 1, false},   {{13, 1300}, 1, true}, {{300, 200}, 1, false},
                        {{1400, 20}, 2, false}, {{20, 17}, 2, true}};
  DistanceTransformWorkspace reused;
  std::uint32_t seed = 60;
  for (const Call& c : calls) {
    SCOPED_TRACE(std::to_string(c.size.nx) + "x" + std::to_string(c.size.ny) + ", " +
                 std::to_string(c.threads) + " threads" + (c.signed_field ? ", signed" : ""));
    const Grid occ = random_map(c.size.nx, c.size.ny, 0.2, ++seed);
    with_threads(c.threads, [&] {
      DistanceTransformWorkspace fresh;
      expect_equal(fast(occ, c.signed_field, reused), fast(occ, c.signed_field, fresh));
    });
  }
}

TEST(DistanceTransform, NoAllocationOnceWarm) {
  const Grid occ = random_map(400, 400, 0.01, 5);
  Grid out(occ.geometry());
  DistanceTransformWorkspace ws(400, 400);
  distance_transform(occ.view(), out.view(), ws);
  signed_distance_transform(occ.view(), out.view(), ws);
  const long before = test::allocation_count();
  distance_transform(occ.view(), out.view(), ws);
  signed_distance_transform(occ.view(), out.view(), ws);
  EXPECT_EQ(test::allocation_count(), before);

  DistanceField field(400, 400);
  field.compute(occ.view());
  const long before_field = test::allocation_count();
  field.compute(occ.view(), true);
  field.compute(occ.view(), false);
  EXPECT_EQ(test::allocation_count(), before_field);
}

TEST(DistanceTransform, BadInputsThrowNamingTheArgument) {
  DistanceTransformWorkspace ws;
  Grid a(test::geometry().with_cells(10, 8)), b(test::geometry().with_cells(10, 9)),
      c(test::geometry().with_cells(11, 8)),
      d(test::geometry().with_cells(10, 8).with_resolution(0.2));
  const auto message = [](auto&& fn) {
    try {
      fn();
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  EXPECT_NE(message([&] {
              distance_transform(a.view(), b.view(), ws);
            }).find("distance_transform.distance: ny must equal"),
            std::string::npos);
  EXPECT_NE(message([&] {
              distance_transform_reference(a.view(), c.view());
            }).find("distance_transform_reference.distance: nx must equal"),
            std::string::npos);
  EXPECT_NE(message([&] {
              signed_distance_transform(a.view(), d.view(), ws);
            }).find("signed_distance_transform.distance: resolution"),
            std::string::npos);
  const GridView null_view(nullptr, 10, a.geometry());
  EXPECT_NE(message([&] {
              distance_transform(null_view, a.view(), ws);
            }).find("distance_transform.occupied: data must not be null"),
            std::string::npos);
  const GridView short_stride(a.data(), 5, a.geometry());
  EXPECT_NE(message([&] {
              distance_transform(a.view(), short_stride, ws);
            }).find("distance_transform.distance: stride"),
            std::string::npos);
  GridGeometry bad = a.geometry();
  bad.resolution = -1.0;
  const GridView bad_view(a.data(), a.stride(), bad);
  EXPECT_NE(
      message([&] { distance_transform(bad_view, bad_view, ws); }).find("GridGeometry.resolution"),
      std::string::npos);

  DistanceField field;
  double gx, gy;
  EXPECT_NE(message([&] { (void)field.distance(0.0, 0.0); }).find("DistanceField.field"),
            std::string::npos);
  field.compute(a.view());
  EXPECT_NE(message([&] { (void)field.distance(std::nan(""), 0.0); }).find("DistanceField.x"),
            std::string::npos);
  EXPECT_NE(message([&] {
              (void)field.distance_gradient(0.0, INFINITY, &gx, &gy);
            }).find("DistanceField.y"),
            std::string::npos);
  EXPECT_NE(message([&] {
              (void)field.distance_gradient(0.0, 0.0, nullptr, &gy);
            }).find("DistanceField.gradient"),
            std::string::npos);
}

TEST(DistanceField, BilinearIsExactOnALinearField) {
  // A wall along the column i = 0: d = res·i exactly, linear in x. The
  // interpolant reproduces x − x_0 and its gradient (1, 0) between the cell
  // centres, and clamps beyond them.
  const double res = 0.1, ox = -3.0, oy = 2.0;
  Grid occ(test::geometry().with_cells(50, 20).with_resolution(res).with_origin(ox, oy), 0.0f);
  for (int j = 0; j < 20; ++j) occ(0, j) = 1.0f;
  DistanceField field;
  field.compute(occ.view(), false);
  std::mt19937 rng(3);
  const double x0 = ox + 0.5 * res, x_last = ox + 49.5 * res;
  const double y0 = oy + 0.5 * res, y_last = oy + 19.5 * res;
  std::uniform_real_distribution<double> ux(x0, x_last), uy(y0, y_last);
  for (int k = 0; k < 1000; ++k) {
    const double x = ux(rng), y = uy(rng);
    double gx, gy;
    const double d = field.distance_gradient(x, y, &gx, &gy);
    ASSERT_NEAR(d, x - x0, 1e-6);
    ASSERT_NEAR(field.distance(x, y), d, 0.0);
    ASSERT_NEAR(gx, 1.0, 1e-5);
    ASSERT_NEAR(gy, 0.0, 1e-9);
  }
  double gx, gy;
  // Beyond the centre rectangle: the border cells' values, zero gradient along x.
  EXPECT_NEAR(field.distance_gradient(x_last + 5.0, 2.7, &gx, &gy), 49 * res, 1e-6);
  EXPECT_EQ(gx, 0.0);
  EXPECT_NEAR(field.distance_gradient(ox - 100.0, 2.7, &gx, &gy), 0.0, 1e-9);
  EXPECT_EQ(gx, 0.0);
  EXPECT_NEAR(field.distance_gradient(ox + 1.05, y_last + 3.0, &gx, &gy), 1.0, 1e-6);
  EXPECT_NEAR(gx, 1.0, 1e-5);
  EXPECT_EQ(gy, 0.0);
  // At a cell centre the interpolant is the cell value.
  EXPECT_NEAR(field.distance(ox + 7.5 * res, oy + 3.5 * res), 7 * res, 1e-6);
}

TEST(DistanceField, GradientMatchesFiniteDifferences) {
  const double res = 0.1;
  Grid occ = random_map(60, 45, 0.03, 17, res);
  for (const bool signed_field : {false, true}) {
    DistanceField field;
    field.compute(occ.view(), signed_field);
    EXPECT_EQ(field.is_signed(), signed_field);
    std::mt19937 rng(8);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int checked = 0;
    for (int k = 0; k < 2000; ++k) {
      // A point inside the centre rectangle, at least 1e-3 cells from the
      // interpolant's kinks (the lines through cell centres).
      const double cu = 1e-3 + u(rng) * (58.0 - 2e-3), cv = 1e-3 + u(rng) * (43.0 - 2e-3);
      const double fu = cu - std::floor(cu), fv = cv - std::floor(cv);
      if (fu < 1e-3 || fu > 1 - 1e-3 || fv < 1e-3 || fv > 1 - 1e-3) continue;
      const double x = (cu + 0.5) * res, y = (cv + 0.5) * res;
      double gx, gy;
      field.distance_gradient(x, y, &gx, &gy);
      const double h = 1e-5 * res;
      const double fdx = (field.distance(x + h, y) - field.distance(x - h, y)) / (2 * h);
      const double fdy = (field.distance(x, y + h) - field.distance(x, y - h)) / (2 * h);
      ASSERT_NEAR(gx, fdx, 1e-6 * (1 + std::abs(fdx)));
      ASSERT_NEAR(gy, fdy, 1e-6 * (1 + std::abs(fdy)));
      ++checked;
    }
    EXPECT_GT(checked, 1900);
  }
}

TEST(DistanceField, SignedFieldPointsOutOfObstacles) {
  // Inside a solid block the signed field's gradient points towards the
  // nearest free space (the cost h(d_safe − d) pushes control points out).
  const double res = 0.1;
  Grid occ(test::geometry().with_cells(40, 40).with_resolution(res), 0.0f);
  for (int j = 10; j < 30; ++j)
    for (int i = 10; i < 30; ++i) occ(i, j) = 1.0f;
  DistanceField field;
  field.compute(occ.view(), true);
  double gx, gy;
  const double d = field.distance_gradient(1.23, 2.01, &gx, &gy);  // inside, near the left side
  EXPECT_LT(d, 0.0);
  EXPECT_LT(gx, -0.5);
  EXPECT_GT(field.distance(0.5, 2.0), 0.0);
}

TEST(DistanceField, OneCellWideGrid) {
  Grid occ(test::geometry().with_cells(1, 6).with_resolution(0.5), 0.0f);
  occ(0, 0) = 1.0f;
  DistanceField field;
  field.compute(occ.view(), false);
  double gx, gy;
  const double d = field.distance_gradient(0.3, 1.5, &gx, &gy);  // between centres 0.75 and 1.25
  EXPECT_NEAR(d, 1.25, 1e-9);  // v = 1.5/0.5 − 0.5 = 2.5: halfway between 1.0 and 1.5
  EXPECT_EQ(gx, 0.0);
  EXPECT_NEAR(gy, 1.0, 1e-9);
}

}  // namespace
}  // namespace spot

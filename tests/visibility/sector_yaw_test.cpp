// Tests of the occlusion-aware sector urgency and camera yaw
// (include/spot/camera_yaw.hpp, docs/model.md Y1–Y5): the fast kernel against
// its references on every SIMD target, the occlusion scene, and the
// properties of θ*.
//
// Tolerances: B_k of the fast kernel is bit-identical to
// sector_yaw_from_radii_reference given the same ρ_k, and to
// sector_yaw_reference when nothing occludes; Embree's ρ_k (float) agrees
// with the double grid march within 1e-4 m; window sums agree with direct
// sums within 1e-12 of Σ|B_k|.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "spot/camera_yaw.hpp"
#include "spot/error.hpp"
#include "tests/common/allocation_counter.hpp"
#include "tests/common/targets.hpp"
#include "tests/common/test_geometry.hpp"

namespace spot {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr float kOccupied = 1.0f;
constexpr float kThreshold = 0.5f;

double angle_diff(double a, double b) { return std::abs(std::remainder(a - b, 2.0 * kPi)); }

// Occupies the cells whose centres lie in [x0, x1] × [y0, y1].
void add_wall(Grid& occupancy, double x0, double y0, double x1, double y1) {
  const GridGeometry& g = occupancy.geometry();
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      const double x = g.cell_centre_x(i), y = g.cell_centre_y(j);
      if (x >= x0 && x <= x1 && y >= y0 && y <= y1) occupancy(i, j) = kOccupied;
    }
  }
}

// Sets U_p = value on the cells whose centres lie within `radius` of (x, y).
void add_blob(Grid& urgency, double x, double y, double radius, float value) {
  const GridGeometry& g = urgency.geometry();
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      if (std::hypot(g.cell_centre_x(i) - x, g.cell_centre_y(j) - y) <= radius) {
        urgency(i, j) = value;
      }
    }
  }
}

struct Scene {
  Grid occupancy, urgency;
  std::vector<ObstacleUrgency> obstacles;
  CameraPose2D camera;
};

// n × n cells at 0.1 m centred on the origin, random U_p in [0, 1), a few
// random walls, a few obstacles, the camera near the centre.
Scene random_scene(unsigned seed, int n, int walls) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double half = 0.05 * n;
  const test::Geometry g = test::geometry().with_cells(n, n).with_origin(-half, -half);
  Scene s{Grid(g, 0.0f), Grid(g, 0.0f), {}, {}};
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) s.urgency(i, j) = static_cast<float>(u(rng));
  for (int w = 0; w < walls; ++w) {
    const double cx = (u(rng) - 0.5) * 1.6 * half, cy = (u(rng) - 0.5) * 1.6 * half;
    const bool horizontal = u(rng) < 0.5;
    const double len = 0.5 + 3.0 * u(rng), thick = 0.1 + 0.3 * u(rng);
    if (horizontal) {
      add_wall(s.occupancy, cx - len / 2, cy - thick / 2, cx + len / 2, cy + thick / 2);
    } else {
      add_wall(s.occupancy, cx - thick / 2, cy - len / 2, cx + thick / 2, cy + len / 2);
    }
  }
  for (int o = 0; o < 3; ++o) {
    s.obstacles.push_back({(u(rng) - 0.5) * 10.0, (u(rng) - 0.5) * 10.0, 5.0 * u(rng)});
  }
  // A camera in free space, not on a cell centre.
  do {
    s.camera.x = (u(rng) - 0.5) * 2.0 + 0.013;
    s.camera.y = (u(rng) - 0.5) * 2.0 - 0.007;
  } while (s.occupancy(s.occupancy.geometry().cell_x(s.camera.x),
                       s.occupancy.geometry().cell_y(s.camera.y)) >= kThreshold);
  return s;
}

SectorYawParams default_params() {
  SectorYawParams p;
  p.fov.hfov_deg = 87.0;
  p.fov.range_min = 0.2;
  p.fov.range_max = 6.0;
  return p;
}

void expect_bins_identical(const SectorYawResult& a, const SectorYawResult& b) {
  ASSERT_EQ(a.bins.size(), b.bins.size());
  for (std::size_t k = 0; k < a.bins.size(); ++k) ASSERT_EQ(a.bins[k], b.bins[k]) << "bin " << k;
  for (std::size_t k = 0; k < a.curve.size(); ++k) ASSERT_EQ(a.curve[k], b.curve[k]) << "m " << k;
  EXPECT_EQ(a.best_yaw, b.best_yaw);
  EXPECT_EQ(a.best_value, b.best_value);
  EXPECT_EQ(a.best_window, b.best_window);
}

// ---------------------------------------------------------------- parameters

TEST(SectorYawParams, DerivedQuantities) {
  SectorYawParams p = default_params();
  EXPECT_EQ(p.bin_count(), 360);
  EXPECT_EQ(p.window_bins(), 87);
  EXPECT_DOUBLE_EQ(p.sensing_range(), 6.0);
  p.range = 4.0;
  EXPECT_DOUBLE_EQ(p.sensing_range(), 4.0);
  p.bin_deg = 0.7;  // 514.3 → 515 bins of 0.699°
  EXPECT_EQ(p.bin_count(), 515);
  EXPECT_LE(p.bin_width(), 0.7 * kPi / 180.0);
  EXPECT_EQ(p.window_bins(), static_cast<int>(std::round(87.0 / (360.0 / 515))));
  p.bin_deg = 0.5;
  EXPECT_EQ(p.bin_count(), 720);
}

TEST(SectorYawParams, BadValuesThrowNamingTheField) {
  auto expect_throw = [](SectorYawParams p, const std::string& field) {
    try {
      p.validate();
      ADD_FAILURE() << "no throw for " << field;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double v : {0.0, 0.009, 1.5, nan}) {
    SectorYawParams p = default_params();
    p.bin_deg = v;
    expect_throw(p, "SectorYawParams.bin_deg");
  }
  for (double v : {0.0, 180.0, -3.0, nan}) {
    SectorYawParams p = default_params();
    p.fov.hfov_deg = v;
    expect_throw(p, "SectorYawParams.fov.hfov_deg");
  }
  for (double v : {-1.0, 0.1, nan, std::numeric_limits<double>::infinity()}) {
    SectorYawParams p = default_params();
    p.range = v;
    expect_throw(p, "SectorYawParams.range");
  }
  {
    SectorYawParams p = default_params();
    p.fov.range_min = -0.1;
    expect_throw(p, "SectorYawParams.fov.range_min");
    p = default_params();
    p.fov.range_max = 0.1;
    expect_throw(p, "SectorYawParams.fov.range_max");
  }
  EXPECT_NO_THROW(default_params().validate());
}

TEST(SectorYaw, BadInputsThrowNamingTheField) {
  Scene s = random_scene(3, 40, 1);
  OcclusionScene scene;
  scene.update(s.occupancy.cview(), kThreshold);
  SectorYawResult r;
  const SectorYawParams p = default_params();
  auto expect_field = [](auto&& call, const std::string& field) {
    try {
      call();
      ADD_FAILURE() << "no throw for " << field;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CameraPose2D bad_camera = s.camera;
  bad_camera.x = nan;
  expect_field([&] { sector_yaw(scene, s.urgency.cview(), s.obstacles, bad_camera, p, r); },
               "CameraPose2D.x");
  bad_camera = s.camera;
  bad_camera.y = std::numeric_limits<double>::infinity();
  expect_field(
      [&] {
        sector_yaw_reference(s.occupancy.cview(), kThreshold, s.urgency.cview(), s.obstacles,
                             bad_camera, p, r);
      },
      "CameraPose2D.y");
  std::vector<ObstacleUrgency> bad = s.obstacles;
  bad[1].value = -1.0;
  expect_field([&] { sector_yaw(scene, s.urgency.cview(), bad, s.camera, p, r); },
               "ObstacleUrgency.value");
  bad[1].value = 1.0;
  bad[2].x = nan;
  expect_field([&] { sector_yaw(scene, s.urgency.cview(), bad, s.camera, p, r); },
               "ObstacleUrgency.x");
  SectorYawParams bad_params = p;
  bad_params.bin_deg = 3.0;
  expect_field([&] { sector_yaw(scene, s.urgency.cview(), s.obstacles, s.camera, bad_params, r); },
               "SectorYawParams.bin_deg");
  const ConstGridView narrow(s.urgency.data(), s.urgency.nx() - 1, s.urgency.geometry());
  expect_field([&] { sector_yaw(scene, narrow, s.obstacles, s.camera, p, r); }, "urgency");
  expect_field(
      [&] {
        sector_yaw_fan_reference(s.occupancy.cview(), std::numeric_limits<float>::quiet_NaN(),
                                 s.urgency.cview(), s.obstacles, s.camera, p, r);
      },
      "occupied_threshold");
  expect_field([&] { scene.update(s.occupancy.cview(), std::numeric_limits<float>::infinity()); },
               "occupied_threshold");
  const std::vector<double> radii(10, 1.0);
  expect_field(
      [&] {
        sector_yaw_from_radii_reference(s.urgency.cview(), s.obstacles, s.camera, p, radii, r);
      },
      "visible_radius");
  Grid nan_field = s.urgency;
  nan_field(30, 20) = std::numeric_limits<float>::quiet_NaN();  // 1 m from the camera
  CameraPose2D centre;
  centre.x = 0.03;
  centre.y = 0.02;
  const OcclusionScene open_scene;
  expect_field([&] { sector_yaw(open_scene, nan_field.cview(), {}, centre, p, r); }, "urgency");
}

// ---------------------------------------------------------- θ* properties

// With nothing occluding, a single hot cell at azimuth φ puts θ* within half
// a bin of φ, for φ all around the circle including the wrap at ±π.
TEST(SectorYaw, HotCellAttractsTheCamera) {
  Grid occupancy(test::geometry().with_cells(160, 160).with_origin(-8.0, -8.0), 0.0f);
  OcclusionScene scene;
  scene.update(occupancy.cview(), kThreshold);
  CameraPose2D camera;
  camera.x = 0.031;
  camera.y = -0.017;
  const SectorYawParams p = default_params();
  const double half_bin = 0.5 * p.bin_width() + 1e-12;
  std::vector<double> angles;
  for (double a = -180.0; a < 180.0; a += 7.3) angles.push_back(a);
  for (double a : {-180.0, -179.9, 179.95, 180.0, 0.0, 0.2, -0.2, 90.0, -90.0}) angles.push_back(a);
  Grid urgency(test::geometry().with_cells(160, 160).with_origin(-8.0, -8.0), 0.0f);
  SectorYawResult fast, ref;
  for (double deg : angles) {
    const double a = deg * kPi / 180.0;
    const int i = urgency.geometry().cell_x(camera.x + 3.0 * std::cos(a));
    const int j = urgency.geometry().cell_y(camera.y + 3.0 * std::sin(a));
    urgency.fill(0.0f);
    urgency(i, j) = 2.0f;
    const double phi = std::atan2(urgency.geometry().cell_centre_y(j) - camera.y,
                                  urgency.geometry().cell_centre_x(i) - camera.x);
    sector_yaw_reference(occupancy.cview(), kThreshold, urgency.cview(), {}, camera, p, ref);
    EXPECT_LE(angle_diff(ref.best_yaw, phi), half_bin) << "phi " << deg;
    spot::test::for_each_target([&](const std::string&) {
      sector_yaw(scene, urgency.cview(), {}, camera, p, fast);
      EXPECT_LE(angle_diff(fast.best_yaw, phi), half_bin) << "phi " << deg;
      EXPECT_NEAR(fast.best_value, 2.0 * 0.01, 1e-15);
      EXPECT_GT(fast.best_yaw, -kPi);
      EXPECT_LE(fast.best_yaw, kPi);
      expect_bins_identical(fast, ref);
    });
  }
}

// A wall between the camera and the strongest region hides it: θ* turns to
// a weaker, unoccluded region. All three definitions agree on that.
TEST(SectorYaw, WallHidesHotRegion) {
  Grid occupancy(test::geometry().with_cells(160, 160).with_origin(-8.0, -8.0), 0.0f);
  Grid urgency(test::geometry().with_cells(160, 160).with_origin(-8.0, -8.0), 0.0f);
  add_blob(urgency, 3.5, 0.0, 0.6, 5.0f);                                  // strong, at 0°
  add_blob(urgency, 3.5 * std::cos(2.1), 3.5 * std::sin(2.1), 0.6, 1.0f);  // weak, at 120°
  CameraPose2D camera;
  camera.x = 0.02;
  camera.y = 0.01;
  const SectorYawParams p = default_params();
  SectorYawResult r;
  OcclusionScene scene;
  scene.update(occupancy.cview(), kThreshold);
  sector_yaw(scene, urgency.cview(), {}, camera, p, r);
  EXPECT_LT(angle_diff(r.best_yaw, 0.0), 2.0 * p.bin_width());
  add_wall(occupancy, 1.95, -1.5, 2.25, 1.5);
  EXPECT_TRUE(scene.update(occupancy.cview(), kThreshold));
  spot::test::for_each_target([&](const std::string&) {
    sector_yaw(scene, urgency.cview(), {}, camera, p, r);
    EXPECT_LT(angle_diff(r.best_yaw, 2.1), 2.0 * p.bin_width());
    EXPECT_NEAR(r.best_value, r.curve[r.best_window], 1e-12);
  });
  sector_yaw_fan_reference(occupancy.cview(), kThreshold, urgency.cview(), {}, camera, p, r);
  EXPECT_LT(angle_diff(r.best_yaw, 2.1), 2.0 * p.bin_width());
  sector_yaw_reference(occupancy.cview(), kThreshold, urgency.cview(), {}, camera, p, r);
  EXPECT_LT(angle_diff(r.best_yaw, 2.1), 2.0 * p.bin_width());
}

// U_r^o counts only when the obstacle is in range and unoccluded.
TEST(SectorYaw, ObstaclesCountOnlyWhenVisible) {
  Grid occupancy(test::geometry().with_cells(100, 100).with_origin(-5.0, -5.0), 0.0f);
  const Grid urgency(test::geometry().with_cells(100, 100).with_origin(-5.0, -5.0), 0.0f);
  CameraPose2D camera;
  camera.x = 0.02;
  camera.y = 0.03;
  const std::vector<ObstacleUrgency> obstacles = {{3.0, 0.0, 10.0},
                                                  {0.0, 3.0, 1.0},
                                                  {0.0, -7.0, 100.0} /* out of range */,
                                                  {0.1, 0.05, 50.0} /* inside r_min */};
  const SectorYawParams p = default_params();
  OcclusionScene scene;
  SectorYawResult r;
  scene.update(occupancy.cview(), kThreshold);
  sector_yaw(scene, urgency.cview(), obstacles, camera, p, r);
  EXPECT_EQ(r.best_value, 10.0);
  EXPECT_LE(angle_diff(r.best_yaw, std::atan2(-0.03, 2.98)), 0.5 * p.bin_width() + 1e-12);
  double total = 0.0;
  for (double b : r.bins) total += b;
  EXPECT_EQ(total, 11.0);

  add_wall(occupancy, 1.5, -1.0, 1.8, 1.0);
  scene.update(occupancy.cview(), kThreshold);
  sector_yaw(scene, urgency.cview(), obstacles, camera, p, r);
  EXPECT_EQ(r.best_value, 1.0);
  EXPECT_LE(angle_diff(r.best_yaw, std::atan2(2.97, -0.02)), 0.5 * p.bin_width() + 1e-12);
  SectorYawResult ref;
  sector_yaw_reference(occupancy.cview(), kThreshold, urgency.cview(), obstacles, camera, p, ref);
  EXPECT_EQ(ref.best_value, 1.0);
  sector_yaw_fan_reference(occupancy.cview(), kThreshold, urgency.cview(), obstacles, camera, p,
                           ref);
  expect_bins_identical(r, ref);
}

// curve[m] is the direct sum of the W bins of window m; θ* is the centre of
// the best window.
TEST(SectorYaw, WindowSumsEqualDirectSums) {
  for (double bin_deg : {1.0, 0.7, 0.5}) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
      Scene s = random_scene(seed, 140, 4);
      SectorYawParams p = default_params();
      p.bin_deg = bin_deg;
      p.fov.hfov_deg = 40.0 + 30.0 * seed;
      OcclusionScene scene;
      scene.update(s.occupancy.cview(), kThreshold);
      SectorYawResult r;
      sector_yaw(scene, s.urgency.cview(), s.obstacles, s.camera, p, r);
      const int K = p.bin_count(), W = p.window_bins();
      ASSERT_EQ(static_cast<int>(r.curve.size()), K);
      ASSERT_EQ(r.window_bins, W);
      double scale = 0.0;
      for (double b : r.bins) scale += std::abs(b);
      double best = -1.0;
      for (int m = 0; m < K; ++m) {
        double direct = 0.0;
        for (int k = m; k < m + W; ++k) direct += r.bins[k % K];
        EXPECT_NEAR(r.curve[m], direct, 1e-12 * scale) << "m " << m;
        best = std::max(best, direct);
      }
      EXPECT_NEAR(r.best_value, best, 1e-12 * scale);
      EXPECT_GE(r.curve[r.best_window], best - 1e-12 * scale);
      // θ* is the middle of a run of tying windows that starts at best_window.
      EXPECT_LE(angle_diff(r.best_yaw, r.window_yaw(r.best_window)), 0.5 * p.bin_width() + 1e-12);
    }
  }
}

TEST(SectorYaw, AllZeroTiesToWindowZero) {
  const Grid urgency(test::geometry().with_cells(50, 50).with_origin(-2.5, -2.5), 0.0f);
  OcclusionScene scene;
  SectorYawResult r;
  sector_yaw(scene, urgency.cview(), {}, CameraPose2D{}, default_params(), r);
  EXPECT_EQ(r.best_value, 0.0);
  EXPECT_EQ(r.best_window, 0);
  EXPECT_DOUBLE_EQ(r.best_yaw, r.window_yaw(0));
  EXPECT_NEAR(r.window_yaw(0), 43.5 * kPi / 180.0, 1e-12);
}

// ----------------------------------------------- fast against the references

// Without occluders all three are the same range-limited sector sums: the
// bins are bit-identical, on grids of awkward sizes, cameras in and out.
TEST(SectorYaw, FastEqualsReferenceWithoutOccluders) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  spot::test::for_each_target([&](const std::string&) {
    for (int n : {0, 1, 15, 16, 17, 63, 131}) {
      for (int trial = 0; trial < 3; ++trial) {
        const double half = 0.05 * n;
        Grid urgency(test::geometry().with_cells(n, n + 2).with_origin(-half, -half), 0.0f);
        const Grid occupancy(test::geometry().with_cells(n, n + 2).with_origin(-half, -half), 0.0f);
        for (int j = 0; j < urgency.ny(); ++j)
          for (int i = 0; i < n; ++i) urgency(i, j) = static_cast<float>(u(rng));
        CameraPose2D camera;
        camera.x = (u(rng) - 0.5) * (2.0 * half + 4.0);
        camera.y = (u(rng) - 0.5) * (2.0 * half + 4.0);
        std::vector<ObstacleUrgency> obstacles = {{camera.x + 1.0, camera.y, 3.0},
                                                  {camera.x - 2.0, camera.y + 5.9, 1.0}};
        SectorYawParams p = default_params();
        p.bin_deg = trial == 2 ? 0.5 : 1.0;
        OcclusionScene scene;
        scene.update(occupancy.cview(), kThreshold);
        SectorYawResult fast, ref;
        sector_yaw(scene, urgency.cview(), obstacles, camera, p, fast);
        sector_yaw_reference(occupancy.cview(), kThreshold, urgency.cview(), obstacles, camera, p,
                             ref);
        SCOPED_TRACE("n " + std::to_string(n));
        expect_bins_identical(fast, ref);
        for (double rho : fast.visible_radius) ASSERT_EQ(rho, 6.0);
      }
    }
  });
}

// Cells exactly on bin edges (camera on a cell centre: axis and diagonal
// directions, and the camera's own cell with r_min = 0) get the same bin in
// the SIMD pass as in the reference, for fine and coarse bins.
TEST(SectorYaw, CellsOnBinEdgesBinLikeTheReference) {
  Grid urgency(test::geometry().with_cells(121, 121).with_origin(-6.05, -6.05), 0.0f);
  const Grid occupancy(test::geometry().with_cells(121, 121).with_origin(-6.05, -6.05), 0.0f);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.1f, 1.0f);
  for (int j = 0; j < 121; ++j)
    for (int i = 0; i < 121; ++i) urgency(i, j) = u(rng);
  OcclusionScene scene;
  scene.update(occupancy.cview(), kThreshold);
  for (double bin_deg : {1.0, 0.5, 0.25, 0.1, 0.01}) {
    for (const CameraPose2D& camera :
         {CameraPose2D{urgency.geometry().cell_centre_x(60), urgency.geometry().cell_centre_y(60)},
          CameraPose2D{0.0, 0.0} /* a centre */, CameraPose2D{-0.05, 0.05} /* a corner */}) {
      SectorYawParams p = default_params();
      p.bin_deg = bin_deg;
      p.fov.range_min = 0.0;
      SectorYawResult ref;
      sector_yaw_reference(occupancy.cview(), kThreshold, urgency.cview(), {}, camera, p, ref);
      spot::test::for_each_target([&](const std::string&) {
        SectorYawResult fast;
        sector_yaw(scene, urgency.cview(), {}, camera, p, fast);
        SCOPED_TRACE("bin_deg " + std::to_string(bin_deg));
        expect_bins_identical(fast, ref);
      });
    }
  }
}

// Given the same ρ_k, the fast binning is bit-identical to brute force.
TEST(SectorYaw, FastBinsEqualBruteForceForTheSameRadii) {
  for (unsigned seed = 10; seed < 22; ++seed) {
    Scene s = random_scene(seed, 150, 6);
    SectorYawParams p = default_params();
    p.bin_deg = seed % 3 == 0 ? 0.5 : (seed % 3 == 1 ? 1.0 : 0.37);
    p.fov.range_min = seed % 2 == 0 ? 0.0 : 0.35;
    OcclusionScene scene;
    scene.update(s.occupancy.cview(), kThreshold);
    SectorYawResult fast, ref;
    spot::test::for_each_target([&](const std::string&) {
      sector_yaw(scene, s.urgency.cview(), s.obstacles, s.camera, p, fast);
      std::vector<ObstacleUrgency> seen;
      for (std::size_t o = 0; o < s.obstacles.size(); ++o) {
        if (fast.obstacle_visible[o]) seen.push_back(s.obstacles[o]);
      }
      sector_yaw_from_radii_reference(s.urgency.cview(), seen, s.camera, p, fast.visible_radius,
                                      ref);
      expect_bins_identical(fast, ref);
    });
  }
}

// Embree's hit distances (float) match the double grid march.
TEST(SectorYaw, EmbreeRadiiMatchGridMarch) {
  int rays = 0, far_off = 0, occluded = 0;
  for (unsigned seed = 30; seed < 50; ++seed) {
    Scene s = random_scene(seed, 150, 8);
    const SectorYawParams p = default_params();
    OcclusionScene scene;
    scene.update(s.occupancy.cview(), kThreshold);
    SectorYawResult fast, fan;
    sector_yaw(scene, s.urgency.cview(), s.obstacles, s.camera, p, fast);
    sector_yaw_fan_reference(s.occupancy.cview(), kThreshold, s.urgency.cview(), s.obstacles,
                             s.camera, p, fan);
    for (int k = 0; k < p.bin_count(); ++k) {
      ++rays;
      if (fan.visible_radius[k] < 6.0) ++occluded;
      if (std::abs(fast.visible_radius[k] - fan.visible_radius[k]) > 1e-4) ++far_off;
    }
    for (std::size_t o = 0; o < s.obstacles.size(); ++o) {
      ++rays;
      if (std::abs(fast.scratch.obstacle_reach[o] - fan.scratch.obstacle_reach[o]) > 1e-4) {
        ++far_off;
      }
      EXPECT_EQ(fast.obstacle_visible[o], fan.obstacle_visible[o]);
    }
  }
  EXPECT_GT(occluded, rays / 20);  // the scenes do occlude
  EXPECT_EQ(far_off, 0) << far_off << " of " << rays << " rays";
}

// Against the per-cell line-of-sight definition the fan differs near
// occluder edges only: the fast θ* is worth ≥ 97 % of the best window under
// the per-cell visibility, and most scenes agree within a bin.
TEST(SectorYaw, FastCloseToPerCellLineOfSight) {
  int within_bin = 0, scenes = 0;
  for (unsigned seed = 60; seed < 72; ++seed) {
    Scene s = random_scene(seed, 130, 5);
    const SectorYawParams p = default_params();
    OcclusionScene scene;
    scene.update(s.occupancy.cview(), kThreshold);
    SectorYawResult fast, ref;
    sector_yaw(scene, s.urgency.cview(), s.obstacles, s.camera, p, fast);
    sector_yaw_reference(s.occupancy.cview(), kThreshold, s.urgency.cview(), s.obstacles, s.camera,
                         p, ref);
    ++scenes;
    if (angle_diff(fast.best_yaw, ref.best_yaw) <= p.bin_width() + 1e-12) ++within_bin;
    EXPECT_GE(ref.curve[fast.best_window], 0.97 * ref.best_value) << "seed " << seed;
    EXPECT_NEAR(fast.best_value, ref.best_value, 0.05 * ref.best_value) << "seed " << seed;
  }
  EXPECT_GE(within_bin, scenes * 3 / 4);
}

// ----------------------------------------------------------- occlusion scene

TEST(OcclusionScene, BoxesCoverExactlyTheOccupiedCells) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int nx : {1, 15, 16, 17, 63, 64, 65, 130}) {
    for (int ny : {1, 7, 40}) {
      Grid occ(test::geometry().with_cells(nx, ny).with_resolution(0.2).with_origin(1.5, -2.0),
               0.0f);
      for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nx; ++i) {
          const float v = u(rng);
          // Mixed runs, whole rows, values exactly at the threshold, NaN (free).
          occ(i, j) = (j % 5 == 3) ? 1.0f
                                   : (v < 0.05f ? std::numeric_limits<float>::quiet_NaN()
                                                : (v < 0.1f ? kThreshold : v));
        }
      }
      std::vector<OccupancyBox> first;
      spot::test::for_each_target([&](const std::string& target) {
        OcclusionScene scene;
        EXPECT_TRUE(scene.update(occ.cview(), kThreshold));
        std::vector<int> cover(static_cast<std::size_t>(nx) * ny, 0);
        for (const OccupancyBox& b : scene.boxes()) {
          ASSERT_LT(b.i0, b.i1);
          ASSERT_LT(b.j0, b.j1);
          for (int j = b.j0; j < b.j1; ++j)
            for (int i = b.i0; i < b.i1; ++i) ++cover[static_cast<std::size_t>(j) * nx + i];
        }
        for (int j = 0; j < ny; ++j) {
          for (int i = 0; i < nx; ++i) {
            const bool occupied = occ(i, j) >= kThreshold;
            ASSERT_EQ(scene.occupied(i, j), occupied) << target << " " << i << "," << j;
            ASSERT_EQ(cover[static_cast<std::size_t>(j) * nx + i], occupied ? 1 : 0);
          }
        }
        EXPECT_FALSE(scene.occupied(-1, 0));
        EXPECT_FALSE(scene.occupied(nx, 0));
        const std::vector<OccupancyBox> boxes(scene.boxes().begin(), scene.boxes().end());
        if (first.empty()) {
          first = boxes;
        } else {
          ASSERT_EQ(boxes.size(), first.size());
          for (std::size_t b = 0; b < boxes.size(); ++b) {
            EXPECT_EQ(boxes[b].i0, first[b].i0);
            EXPECT_EQ(boxes[b].j1, first[b].j1);
          }
        }
      });
    }
  }
}

TEST(OcclusionScene, RebuildsOnlyWhenTheMapChanges) {
  Grid occupancy(test::geometry().with_cells(120, 120).with_origin(-6.0, -6.0), 0.0f);
  Grid urgency(test::geometry().with_cells(120, 120).with_origin(-6.0, -6.0), 0.0f);
  add_blob(urgency, 3.0, 0.0, 0.5, 1.0f);
  CameraPose2D camera;
  camera.x = 0.01;
  const SectorYawParams p = default_params();
  OcclusionScene scene;
  EXPECT_TRUE(scene.update(occupancy.cview(), kThreshold));
  EXPECT_FALSE(scene.update(occupancy.cview(), kThreshold));
  EXPECT_EQ(scene.rebuild_count(), 1);
  SectorYawResult open, walled, again;
  sector_yaw(scene, urgency.cview(), {}, camera, p, open);

  add_wall(occupancy, 1.5, -1.0, 1.7, 1.0);
  EXPECT_TRUE(scene.update(occupancy.cview(), kThreshold));
  EXPECT_EQ(scene.rebuild_count(), 2);
  sector_yaw(scene, urgency.cview(), {}, camera, p, walled);
  EXPECT_LT(walled.best_value, 0.5 * open.best_value);
  EXPECT_EQ(scene.boxes().size(), 1u);

  // Version counter: an unchanged version skips the scan even if the grid
  // changed (the caller's contract); a new version rebuilds.
  EXPECT_FALSE(scene.update(occupancy.cview(), kThreshold, 1));  // scanned: no change
  EXPECT_FALSE(scene.update(occupancy.cview(), kThreshold, 1));  // not scanned
  EXPECT_EQ(scene.rebuild_count(), 2);
  occupancy.fill(0.0f);
  EXPECT_FALSE(scene.update(occupancy.cview(), kThreshold, 1));
  EXPECT_EQ(scene.boxes().size(), 1u);
  EXPECT_TRUE(scene.update(occupancy.cview(), kThreshold, 2));
  EXPECT_TRUE(scene.boxes().empty());
  sector_yaw(scene, urgency.cview(), {}, camera, p, again);
  expect_bins_identical(again, open);

  // A moved origin over an unchanged (here: empty) occupied set is free.
  const std::int64_t builds = scene.rebuild_count();
  GridGeometry moved = occupancy.geometry();
  moved.origin_x += 0.3;
  const ConstGridView moved_view(occupancy.data(), occupancy.stride(), moved);
  EXPECT_FALSE(scene.update(moved_view, kThreshold));
  EXPECT_EQ(scene.rebuild_count(), builds);
  EXPECT_EQ(scene.geometry().origin_x, moved.origin_x);
}

// The scene is relative to the grid origin: moving a map with a wall moves
// the wall with it.
TEST(OcclusionScene, SceneFollowsTheOrigin) {
  Grid occupancy(test::geometry().with_cells(80, 80).with_origin(100.0, 200.0), 0.0f);
  add_wall(occupancy, 103.0, 200.0, 103.3, 208.0);
  OcclusionScene scene;
  scene.update(occupancy.cview(), kThreshold);
  const std::vector<double> dx = {1.0, -1.0}, dy = {0.0, 0.0};
  std::vector<double> dist(2);
  scene.cast_rays(101.0, 204.0, dx, dy, 10.0, dist);
  EXPECT_NEAR(dist[0], 2.0, 1e-4);  // wall cells start at x = 103.0
  EXPECT_EQ(dist[1], 10.0);
  scene.cast_rays(103.1, 204.0, dx, dy, 10.0, dist);  // inside the wall
  EXPECT_EQ(dist[0], 0.0);
  EXPECT_EQ(dist[1], 0.0);
}

// ------------------------------------------------------------- degenerate

TEST(SectorYaw, EmptyGrids) {
  const Grid empty(test::geometry().with_cells(0, 0), 0.0f);
  const Grid no_rows(test::geometry().with_cells(30, 0), 0.0f);
  const std::vector<ObstacleUrgency> obstacles = {{1.0, 0.0, 2.0}};
  const SectorYawParams p = default_params();
  OcclusionScene scene;
  EXPECT_TRUE(scene.update(empty.cview(), kThreshold));
  EXPECT_TRUE(scene.boxes().empty());
  SectorYawResult r, ref;
  for (const Grid* g : {&empty, &no_rows}) {
    sector_yaw(scene, g->cview(), obstacles, CameraPose2D{}, p, r);
    EXPECT_EQ(r.best_value, 2.0);
    EXPECT_LE(angle_diff(r.best_yaw, 0.0), 0.5 * p.bin_width() + 1e-12);
    sector_yaw_reference(g->cview(), kThreshold, g->cview(), obstacles, CameraPose2D{}, p, ref);
    expect_bins_identical(r, ref);
  }
  sector_yaw(scene, empty.cview(), {}, CameraPose2D{}, p, r);
  EXPECT_EQ(r.best_value, 0.0);
}

TEST(SectorYaw, CameraOutsideTheGrid) {
  Grid occupancy(test::geometry().with_cells(80, 80), 0.0f);
  Grid urgency(test::geometry().with_cells(80, 80), 0.0f);
  add_blob(urgency, 2.0, 4.0, 0.4, 1.0f);  // at 0°, 4 m from the camera
  CameraPose2D camera;
  camera.x = -2.0;
  camera.y = 4.0;
  const SectorYawParams p = default_params();
  OcclusionScene scene;
  scene.update(occupancy.cview(), kThreshold);
  SectorYawResult r, ref;
  sector_yaw(scene, urgency.cview(), {}, camera, p, r);
  EXPECT_LT(angle_diff(r.best_yaw, 0.0), 2.0 * p.bin_width());
  sector_yaw_reference(occupancy.cview(), kThreshold, urgency.cview(), {}, camera, p, ref);
  expect_bins_identical(r, ref);
  add_blob(urgency, 2.5, 1.5, 0.4, 0.5f);   // at −29°, passes below the wall
  add_wall(occupancy, 0.0, 3.0, 0.3, 5.0);  // boundary columns hide ±23° around 0°
  scene.update(occupancy.cview(), kThreshold);
  sector_yaw(scene, urgency.cview(), {}, camera, p, r);
  EXPECT_LT(angle_diff(r.best_yaw, -29.0 * kPi / 180.0), 5.0 * kPi / 180.0);
  sector_yaw_fan_reference(occupancy.cview(), kThreshold, urgency.cview(), {}, camera, p, ref);
  for (int k = 0; k < p.bin_count(); ++k) {
    EXPECT_NEAR(r.visible_radius[k], ref.visible_radius[k], 1e-4);
  }
  sector_yaw_from_radii_reference(urgency.cview(), {}, camera, p, r.visible_radius, ref);
  expect_bins_identical(r, ref);

  camera.x = 1e7;  // far away: nothing in range
  sector_yaw(scene, urgency.cview(), {}, camera, p, r);
  EXPECT_EQ(r.best_value, 0.0);
  sector_yaw_reference(occupancy.cview(), kThreshold, urgency.cview(), {}, camera, p, ref);
  EXPECT_EQ(ref.best_value, 0.0);
}

TEST(SectorYaw, CameraInsideAWallSeesNothing) {
  Grid occupancy(test::geometry().with_cells(60, 60).with_origin(-3.0, -3.0), 0.0f);
  Grid urgency(test::geometry().with_cells(60, 60).with_origin(-3.0, -3.0), 0.0f);
  urgency.fill(1.0f);
  add_wall(occupancy, -0.5, -0.5, 0.5, 0.5);
  CameraPose2D camera;
  camera.x = 0.02;
  const std::vector<ObstacleUrgency> obstacles = {{2.0, 0.0, 1.0}};
  OcclusionScene scene;
  scene.update(occupancy.cview(), kThreshold);
  SectorYawResult r;
  sector_yaw(scene, urgency.cview(), obstacles, camera, default_params(), r);
  EXPECT_EQ(r.best_value, 0.0);
  sector_yaw_reference(occupancy.cview(), kThreshold, urgency.cview(), obstacles, camera,
                       default_params(), r);
  EXPECT_EQ(r.best_value, 0.0);
  sector_yaw_fan_reference(occupancy.cview(), kThreshold, urgency.cview(), obstacles, camera,
                           default_params(), r);
  EXPECT_EQ(r.best_value, 0.0);
}

// ------------------------------------------------------ threads, allocation

TEST(SectorYaw, BitIdenticalForOneAndTwoThreads) {
  Scene s = random_scene(99, 200, 6);
  OcclusionScene scene;
  scene.update(s.occupancy.cview(), kThreshold);
  SectorYawResult one, two;
  spot::test::with_threads(1, [&] {
    sector_yaw(scene, s.urgency.cview(), s.obstacles, s.camera, default_params(), one);
  });
  spot::test::with_threads(2, [&] {
    sector_yaw(scene, s.urgency.cview(), s.obstacles, s.camera, default_params(), two);
  });
  expect_bins_identical(one, two);
  for (std::size_t k = 0; k < one.visible_radius.size(); ++k) {
    EXPECT_EQ(one.visible_radius[k], two.visible_radius[k]);
  }
}

TEST(SectorYaw, NoAllocationInSteadyState) {
  Scene s = random_scene(4, 200, 6);
  OcclusionScene scene;
  scene.update(s.occupancy.cview(), kThreshold);
  SectorYawResult r;
  sector_yaw(scene, s.urgency.cview(), s.obstacles, s.camera, default_params(), r);
  const long before = spot::test::allocation_count();
  for (int it = 0; it < 5; ++it) {
    s.camera.x += 0.01;
    sector_yaw(scene, s.urgency.cview(), s.obstacles, s.camera, default_params(), r);
  }
  EXPECT_FALSE(scene.update(s.occupancy.cview(), kThreshold));
  EXPECT_EQ(spot::test::allocation_count(), before);
}

}  // namespace
}  // namespace spot

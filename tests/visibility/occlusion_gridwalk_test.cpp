// Tests of the grid-walk occlusion scene (kernels/visibility/occlusion_gridwalk.hpp),
// the backend of spot::OcclusionScene when built with SPOT_WITH_EMBREE=OFF:
// its rays against sector_yaw_fan_reference's reach march (bit-identical, on
// every SIMD target) and, in the Embree build, against the Embree scene:
// the same boxes and rebuilds, hit/miss agreement and distances within
// kRayTolerance except for rays passing an occupied cell's corner, and the
// same θ* of sector_yaw on the random worlds of sector_yaw_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "kernels/visibility/occlusion_gridwalk.hpp"
#include "spot/camera_yaw.hpp"
#include "tests/common/targets.hpp"

namespace spot {
namespace {

using visibility_detail::GridWalkOcclusion;

constexpr double kPi = std::numbers::pi;
constexpr float kOccupied = 1.0f;
constexpr float kThreshold = 0.5f;
// Embree's rays are float: distances agree with the double walk within this
// (the header's contract, and sector_yaw_test's EmbreeRadiiMatchGridMarch).
constexpr double kRayTolerance = 1e-4;
// A disagreement is allowed only where the nearer of the two hit points lies
// this close to a cell corner (the ray grazes the corner, float rounding).
constexpr double kCornerSlack = 1e-3;

Grid make_grid(int nx, int ny, double origin_x, double origin_y, double res = 0.1) {
  GridGeometry g;
  g.nx = nx;
  g.ny = ny;
  g.origin_x = origin_x;
  g.origin_y = origin_y;
  g.resolution = res;
  return Grid(g, 0.0f);
}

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

struct World {
  Grid occupancy, urgency;
  std::vector<ObstacleUrgency> obstacles;
  CameraPose2D camera;
};

// The random worlds of sector_yaw_test.cpp (random_scene): n × n cells at
// 0.1 m centred on the origin, random U_p, random walls, three obstacles, the
// camera in free space near the centre, off the cell centres.
World random_world(unsigned seed, int n, int walls) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double half = 0.05 * n;
  World s{make_grid(n, n, -half, -half), make_grid(n, n, -half, -half), {}, {}};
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

// ρ_k and h_o of the grid walk are those of sector_yaw_fan_reference, bit for
// bit, on every SIMD target (the scan is SIMD; the walk is scalar double).
TEST(GridWalkOcclusion, RaysEqualTheFanReferenceMarch) {
  int occluded = 0, rays = 0;
  for (unsigned seed = 30; seed < 42; ++seed) {
    World s = random_world(seed, 150, 8);
    const SectorYawParams p = default_params();
    SectorYawResult fan;
    sector_yaw_fan_reference(s.occupancy.cview(), kThreshold, s.urgency.cview(), s.obstacles,
                             s.camera, p, fan);
    const SectorYawScratch& f = fan.scratch;
    spot::test::for_each_target([&](const std::string&) {
      GridWalkOcclusion walk;
      walk.update(s.occupancy.cview(), kThreshold);
      std::vector<double> rho(f.ray_cos.size()), reach(s.obstacles.size());
      walk.cast_rays(s.camera.x, s.camera.y, f.ray_cos, f.ray_sin, p.sensing_range(), rho);
      walk.cast_rays(s.camera.x, s.camera.y,
                     std::span<const double>(f.obstacle_cos.data(), s.obstacles.size()),
                     std::span<const double>(f.obstacle_sin.data(), s.obstacles.size()),
                     p.sensing_range(), reach);
      for (std::size_t k = 0; k < rho.size(); ++k) {
        ASSERT_EQ(rho[k], fan.visible_radius[k]) << "seed " << seed << " bin " << k;
        ++rays;
        if (rho[k] < p.sensing_range()) ++occluded;
      }
      for (std::size_t o = 0; o < reach.size(); ++o) {
        ASSERT_EQ(reach[o], f.obstacle_reach[o]) << "seed " << seed << " obstacle " << o;
      }
    });
  }
  EXPECT_GT(occluded, rays / 20);  // the worlds do occlude
}

TEST(GridWalkOcclusion, CameraInAWallEmptySceneAndBadSpans) {
  Grid occ = make_grid(40, 30, -2.0, -1.5);
  add_wall(occ, -0.5, -0.5, 0.5, 0.5);
  GridWalkOcclusion walk;
  std::vector<double> dx{1.0, 0.0}, dy{0.0, 1.0}, d(2);
  walk.cast_rays(0.0, 0.0, dx, dy, 3.0, d);  // before the first update: nothing occludes
  EXPECT_EQ(d, (std::vector<double>{3.0, 3.0}));
  EXPECT_TRUE(walk.update(occ.cview(), kThreshold));
  walk.cast_rays(0.03, 0.02, dx, dy, 3.0, d);
  EXPECT_EQ(d, (std::vector<double>{0.0, 0.0}));
  walk.cast_rays(-1.55, 0.02, dx, dy, 3.0, d);  // the wall's left face at x = −0.5
  EXPECT_NEAR(d[0], 1.05, 1e-12);
  EXPECT_EQ(d[1], 3.0);
  walk.cast_rays(-5.0, 0.02, dx, dy, 3.0, d);  // from outside the grid: reaches x = −2 only
  EXPECT_EQ(d[0], 3.0);
  walk.cast_rays(-5.0, 0.02, dx, dy, 30.0, d);
  EXPECT_NEAR(d[0], 4.5, 1e-12);
  std::vector<double> short_d(1);
  spot::test::expect_throws_naming([&] { walk.cast_rays(0.0, 0.0, dx, dy, 1.0, short_d); },
                                   "distance");
  spot::test::expect_throws_naming([&] { walk.cast_rays(0.0, 0.0, dx, dy, -1.0, d); },
                                   "max_distance");
}

#if SPOT_WITH_EMBREE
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

// Whether (x, y) lies within kCornerSlack of a corner of g's cells.
bool near_cell_corner(const GridGeometry& g, double x, double y) {
  const double ex = std::remainder(x - g.origin_x, g.resolution);
  const double ey = std::remainder(y - g.origin_y, g.resolution);
  return std::hypot(ex, ey) < kCornerSlack;
}

TEST(GridWalkOcclusion, SameBoxesAndRebuildsAsTheEmbreeScene) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Grid occ = make_grid(130, 97, -3.1, 2.2, 0.05);
  OcclusionScene scene;
  GridWalkOcclusion walk;
  for (int round = 0; round < 6; ++round) {
    for (int c = 0; c < 40; ++c) {
      const int i = static_cast<int>(u(rng) * 130), j = static_cast<int>(u(rng) * 97);
      occ(i, j) = u(rng) < 0.7f ? kOccupied : 0.0f;
    }
    const std::uint64_t version = round / 2;  // each version updated twice: once a no-op
    EXPECT_EQ(scene.update(occ.cview(), kThreshold, version),
              walk.update(occ.cview(), kThreshold, version));
    ASSERT_EQ(scene.boxes().size(), walk.boxes().size());
    for (std::size_t b = 0; b < walk.boxes().size(); ++b) {
      const OccupancyBox &e = scene.boxes()[b], &w = walk.boxes()[b];
      ASSERT_TRUE(e.i0 == w.i0 && e.i1 == w.i1 && e.j0 == w.j0 && e.j1 == w.j1) << "box " << b;
    }
    EXPECT_EQ(scene.rebuild_count(), walk.rebuild_count());
    for (int j = -1; j <= 97; ++j)
      for (int i = -1; i <= 130; ++i) ASSERT_EQ(scene.occupied(i, j), walk.occupied(i, j));
  }
}

// Random rays from inside and outside the grid: hit/miss agree and distances
// agree within kRayTolerance, but where a ray grazes an occupied cell's corner.
TEST(GridWalkOcclusion, RaysAgreeWithTheEmbreeScene) {
  int rays = 0, hits = 0, corner_cases = 0;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (unsigned seed = 100; seed < 110; ++seed) {
    World s = random_world(seed, 160, 10);
    const GridGeometry& g = s.occupancy.geometry();
    OcclusionScene scene;
    GridWalkOcclusion walk;
    scene.update(s.occupancy.cview(), kThreshold);
    walk.update(s.occupancy.cview(), kThreshold);
    for (int origin = 0; origin < 40; ++origin) {
      // 30 % of the origins outside the grid, within 3 m of it.
      const double x = -11.0 + 22.0 * u(rng), y = -11.0 + 22.0 * u(rng);
      const double max_distance = 2.0 + 10.0 * u(rng);
      std::vector<double> dx(64), dy(64), de(64), dw(64);
      for (int k = 0; k < 64; ++k) {
        const double a = 2.0 * kPi * u(rng);
        dx[k] = std::cos(a);
        dy[k] = std::sin(a);
      }
      scene.cast_rays(x, y, dx, dy, max_distance, de);
      walk.cast_rays(x, y, dx, dy, max_distance, dw);
      for (int k = 0; k < 64; ++k) {
        ++rays;
        if (dw[k] < max_distance) ++hits;
        if (std::abs(de[k] - dw[k]) <= kRayTolerance) continue;
        const double t = std::min(de[k], dw[k]);
        EXPECT_TRUE(near_cell_corner(g, x + t * dx[k], y + t * dy[k]))
            << "seed " << seed << " from (" << x << ", " << y << ") dir (" << dx[k] << ", " << dy[k]
            << "): Embree " << de[k] << ", grid walk " << dw[k];
        ++corner_cases;
      }
    }
  }
  EXPECT_GT(hits, rays / 10);                // the worlds do occlude
  EXPECT_LE(corner_cases * 1000, rays * 2);  // corner grazing is rare (≤ 0.2 %)
}

// sector_yaw on the Embree scene and on the grid walk's radii (whose θ* is
// sector_yaw_fan_reference's: RaysEqualTheFanReferenceMarch above, and
// sector_yaw equals sector_yaw_from_radii_reference for the same radii): the
// same θ* within one bin and the same S* within 1e-6 relative, on the random
// worlds and on a wall hiding a hot region.
TEST(GridWalkOcclusion, SectorYawThetaStarLikeEmbree) {
  std::vector<World> worlds;
  for (unsigned seed = 60; seed < 80; ++seed) worlds.push_back(random_world(seed, 130, 6));
  // sector_yaw_test's WallHidesHotRegion: a wall hides the strong region at 0°.
  World wall{make_grid(160, 160, -8.0, -8.0), make_grid(160, 160, -8.0, -8.0), {}, {}};
  add_blob(wall.urgency, 3.5, 0.0, 0.6, 5.0f);
  add_blob(wall.urgency, 3.5 * std::cos(2.1), 3.5 * std::sin(2.1), 0.6, 1.0f);
  add_wall(wall.occupancy, 1.95, -1.5, 2.25, 1.5);
  wall.camera.x = 0.02;
  wall.camera.y = 0.01;
  worlds.push_back(std::move(wall));
  int same_window = 0;
  for (std::size_t w = 0; w < worlds.size(); ++w) {
    const World& s = worlds[w];
    SectorYawParams p = default_params();
    p.bin_deg = w % 2 == 0 ? 1.0 : 0.5;
    OcclusionScene scene;
    scene.update(s.occupancy.cview(), kThreshold);
    SectorYawResult fast, walk;
    sector_yaw(scene, s.urgency.cview(), s.obstacles, s.camera, p, fast);
    sector_yaw_fan_reference(s.occupancy.cview(), kThreshold, s.urgency.cview(), s.obstacles,
                             s.camera, p, walk);
    if (fast.best_window == walk.best_window) ++same_window;
    EXPECT_LE(std::abs(std::remainder(fast.best_yaw - walk.best_yaw, 2.0 * kPi)),
              p.bin_width() + 1e-12)
        << "world " << w;
    EXPECT_NEAR(fast.best_value, walk.best_value, 1e-6 * std::max(1.0, walk.best_value))
        << "world " << w;
  }
  EXPECT_GE(same_window * 10, static_cast<int>(worlds.size()) * 9);
}
#endif  // SPOT_WITH_EMBREE

}  // namespace
}  // namespace spot

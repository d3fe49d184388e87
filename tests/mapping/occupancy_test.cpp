// Tests of the occupancy map (docs/model.md (M1)–(M3)): a synthetic wall seen
// by the depth camera becomes occupied after three frames, the space in
// front of it free and the space behind it unknown; excluded (dynamic)
// pixels, out-of-band points and returns beyond max_range; window shifts;
// log-odds bounds; the fast integration equals the per-pixel reference
// exactly; inflation against its reference (every target) and against the
// distance transform; 1 vs 2 threads; validation; no allocation when warm.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "spot/distance_field.hpp"
#include "spot/error.hpp"
#include "spot/grid.hpp"
#include "spot/occupancy.hpp"
#include "tests/common/allocation_counter.hpp"
#include "tests/common/targets.hpp"
#include "tests/common/test_geometry.hpp"

namespace spot {
namespace {

using test::for_each_target;
using test::with_threads;

constexpr double kPi = 3.14159265358979323846;
constexpr float kInf = std::numeric_limits<float>::infinity();

double logit(double p) { return std::log(p / (1.0 - p)); }

// 160×90, HFOV 87°, square pixels.
DepthIntrinsics intrinsics() {
  DepthIntrinsics in;
  in.width = 160;
  in.height = 90;
  in.fx = 80.0 / std::tan(0.5 * 87.0 * kPi / 180.0);
  in.fy = in.fx;
  in.cx = 80.0;
  in.cy = 45.0;
  return in;
}

// A wall perpendicular to the optical axis at distance `d`: every pixel sees
// z-depth d.
std::vector<float> wall_image(const DepthIntrinsics& in, float d) {
  return std::vector<float>(static_cast<std::size_t>(in.width) * in.height, d);
}

// Camera at a cell centre of an 80×80 map at 0.1 m, looking along +x; the
// wall 3 m ahead lies on the centres of column i = 40.
constexpr double kCamX = 1.05, kCamY = 4.05, kCamZ = 1.2;
CameraPose3D camera() {
  CameraPose3D p;
  p.x = kCamX;
  p.y = kCamY;
  p.z = kCamZ;
  p.yaw = 0.0;
  return p;
}

TEST(OccupancyMap, WallBecomesOccupiedFreeInFrontUnknownBehind) {
  const DepthIntrinsics in = intrinsics();
  const std::vector<float> depth = wall_image(in, 3.0f);
  OccupancyMap map(test::geometry().with_cells(80, 80));
  const OccupancyParams p = map.params();
  for (int frame = 1; frame <= 3; ++frame) {
    map.integrate_depth(depth.data(), in.width, in, camera());
    // l_hit = logit(0.65) = 0.619 per frame; occupied above logit(0.8) = 1.386.
    EXPECT_EQ(map.is_occupied(40, 40), frame >= 3) << "frame " << frame;
    EXPECT_NEAR(map.log_odds()(40, 40), frame * logit(p.p_hit), 1e-5);
  }
  EXPECT_GT(map.occupancy_probability(40, 40), 0.8);
  // The wall over the field of view: |y − 4.05| <= 3·tan(43.5°) − margin.
  for (int j = 15; j <= 65; ++j) EXPECT_TRUE(map.is_occupied(40, j)) << j;
  // In front: free (observed, p < 0.5); behind: unknown.
  for (int i = 11; i < 40; ++i) {
    EXPECT_FALSE(map.is_unknown(i, 40)) << i;
    EXPECT_LT(map.occupancy_probability(i, 40), 0.5) << i;
    EXPECT_FALSE(map.is_occupied(i, 40));
  }
  for (int i = 41; i < 80; ++i) {
    EXPECT_TRUE(map.is_unknown(i, 40)) << i;
    EXPECT_EQ(map.occupancy_probability(i, 40), 0.5);
  }
  // Beside the camera (outside the field of view): unknown.
  EXPECT_TRUE(map.is_unknown(10, 75));
  EXPECT_TRUE(map.is_unknown(5, 40));
  // Outside the window.
  EXPECT_TRUE(map.is_unknown(-1, 40));
  EXPECT_FALSE(map.is_occupied(80, 40));
  EXPECT_EQ(map.occupancy_probability(40, 80), 0.5);
}

// Free space carved by a frame adds logit(p_miss) once per frame (M1) until
// the clamp at logit(p_min): the cells in front of the wall after 1, 2, 3
// frames (above the clamp), then many.
TEST(OccupancyMap, MissesAddLogitPMissPerFrame) {
  const DepthIntrinsics in = intrinsics();
  const std::vector<float> depth = wall_image(in, 3.0f);
  OccupancyMap map(test::geometry().with_cells(80, 80));
  const OccupancyParams p = map.params();
  ASSERT_GT(3 * logit(p.p_miss), logit(p.p_min));
  for (int frame = 1; frame <= 3; ++frame) {
    map.integrate_depth(depth.data(), in.width, in, camera());
    for (const int i : {15, 25, 35}) {
      EXPECT_NEAR(map.log_odds()(i, 40), frame * logit(p.p_miss), 1e-5)
          << "frame " << frame << ", cell " << i;
      EXPECT_NEAR(map.occupancy_probability(i, 40),
                  1.0 / (1.0 + std::exp(-frame * logit(p.p_miss))), 1e-5);
    }
  }
}

TEST(OccupancyMap, LogOddsStayClamped) {
  const DepthIntrinsics in = intrinsics();
  const std::vector<float> depth = wall_image(in, 3.0f);
  OccupancyMap map(test::geometry().with_cells(80, 80));
  const OccupancyParams p = map.params();
  for (int frame = 0; frame < 20; ++frame) {
    map.integrate_depth(depth.data(), in.width, in, camera());
  }
  EXPECT_FLOAT_EQ(map.log_odds()(40, 40), static_cast<float>(logit(p.p_max)));
  EXPECT_FLOAT_EQ(map.log_odds()(25, 40), static_cast<float>(logit(p.p_min)));
  EXPECT_NEAR(map.occupancy_probability(40, 40), p.p_max, 1e-6);
  EXPECT_NEAR(map.occupancy_probability(25, 40), p.p_min, 1e-6);
}

TEST(OccupancyMap, RandomFramesKeepLogOddsInBoundsAndMatchReference) {
  // Random scenes: depths in (0, 9) m with invalid values (0, negative, NaN,
  // +inf), random exclusion masks, cameras inside and outside the window and
  // at the edges of the height band.
  const DepthIntrinsics in = intrinsics();
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  OccupancyParams params;
  params.max_range = 5.0;
  OccupancyMap fast(test::geometry().with_cells(61, 47).with_resolution(0.1).with_origin(-2.0, 1.0),
                    params);
  OccupancyMap ref = fast;
  const double lo = logit(params.p_min), hi = logit(params.p_max);
  const int stride = in.width + 3;
  std::vector<float> depth(static_cast<std::size_t>(stride) * in.height);
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(in.width) * in.height);
  for (int frame = 0; frame < 40; ++frame) {
    for (float& z : depth) {
      const double a = u(rng);
      z = a < 0.03   ? 0.0f
          : a < 0.05 ? -1.0f
          : a < 0.07 ? std::numeric_limits<float>::quiet_NaN()
          : a < 0.15 ? kInf
                     : static_cast<float>(0.05 + 9.0 * u(rng));
    }
    for (auto& m : mask) m = u(rng) < 0.1 ? 1 : 0;
    CameraPose3D pose;
    pose.x = -4.0 + 10.0 * u(rng);  // partly outside [−2, 4.1]
    pose.y = -1.0 + 7.0 * u(rng);   // partly outside [1, 5.7]
    pose.z = 0.2 + 2.0 * u(rng);
    pose.yaw = -4.0 + 8.0 * u(rng);
    const std::uint8_t* m = frame % 3 == 0 ? nullptr : mask.data();
    fast.integrate_depth(depth.data(), stride, in, pose, m);
    ref.integrate_depth_reference(depth.data(), stride, in, pose, m);
    for (int j = 0; j < fast.ny(); ++j) {
      for (int i = 0; i < fast.nx(); ++i) {
        const float l = fast.log_odds()(i, j);
        ASSERT_EQ(l, ref.log_odds()(i, j)) << "frame " << frame << " cell " << i << "," << j;
        ASSERT_FALSE(std::isnan(l));
        if (!fast.is_unknown(i, j)) {
          ASSERT_GE(l, static_cast<float>(lo));
          ASSERT_LE(l, static_cast<float>(hi));
          ASSERT_GE(l, lo - 1e-6);
          ASSERT_LE(l, hi + 1e-6);
        }
      }
    }
  }
  int observed = 0;
  for (int j = 0; j < fast.ny(); ++j)
    for (int i = 0; i < fast.nx(); ++i) observed += !fast.is_unknown(i, j);
  EXPECT_GT(observed, fast.nx() * fast.ny() / 4);
}

TEST(OccupancyMap, ExcludedPixelsDoNotMarkHits) {
  const DepthIntrinsics in = intrinsics();
  const std::vector<float> depth = wall_image(in, 3.0f);
  // Everything excluded: nothing changes.
  {
    OccupancyMap map(test::geometry().with_cells(80, 80));
    const std::vector<std::uint8_t> all(static_cast<std::size_t>(in.width) * in.height, 1);
    for (int k = 0; k < 3; ++k) {
      map.integrate_depth(depth.data(), in.width, in, camera(), all.data());
    }
    for (int j = 0; j < 80; ++j)
      for (int i = 0; i < 80; ++i) ASSERT_TRUE(map.is_unknown(i, j));
  }
  // The central 20 columns (a pedestrian straight ahead) excluded: the wall
  // cell straight ahead gets no hit and the cells before it no miss, while
  // the rest of the wall is occupied.
  OccupancyMap map(test::geometry().with_cells(80, 80));
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(in.width) * in.height, 0);
  for (int v = 0; v < in.height; ++v)
    for (int u = 70; u < 90; ++u) mask[static_cast<std::size_t>(v) * in.width + u] = 1;
  for (int k = 0; k < 3; ++k) {
    map.integrate_depth(depth.data(), in.width, in, camera(), mask.data());
  }
  EXPECT_TRUE(map.is_unknown(40, 40));
  EXPECT_TRUE(map.is_unknown(35, 40));
  EXPECT_TRUE(map.is_occupied(40, 55));
  EXPECT_TRUE(map.is_occupied(40, 25));
}

TEST(OccupancyMap, PointsOutsideTheHeightBandAreIgnored) {
  const DepthIntrinsics in = intrinsics();
  // A band no pixel reaches: nothing changes.
  {
    OccupancyParams p;
    p.z_min = 5.0;
    p.z_max = 6.0;
    OccupancyMap map(test::geometry().with_cells(80, 80), p);
    const std::vector<float> depth = wall_image(in, 3.0f);
    map.integrate_depth(depth.data(), in.width, in, camera());
    for (int j = 0; j < 80; ++j)
      for (int i = 0; i < 80; ++i) ASSERT_TRUE(map.is_unknown(i, j));
  }
  // The bottom rows return at 2 m with heights below 0.3 m (the floor, a
  // kerb), the others see the wall at 3 m. The near returns must not be
  // hits: the cell 2 m ahead is carved free by the in-band rows.
  std::vector<float> depth = wall_image(in, 3.0f);
  int low_rows = 0;
  for (int v = 0; v < in.height; ++v) {
    const double t = (v + 0.5 - in.cy) / in.fy;
    if (kCamZ - t * 2.0 < 0.3) {
      ++low_rows;
      for (int u = 0; u < in.width; ++u) depth[static_cast<std::size_t>(v) * in.width + u] = 2.0f;
    }
  }
  ASSERT_GT(low_rows, 3);
  OccupancyMap map(test::geometry().with_cells(80, 80));
  for (int k = 0; k < 5; ++k) map.integrate_depth(depth.data(), in.width, in, camera());
  EXPECT_TRUE(map.is_occupied(40, 40));
  for (int j = 30; j <= 50; ++j) {
    EXPECT_FALSE(map.is_occupied(30, j)) << j;
    EXPECT_LT(map.occupancy_probability(30, j), 0.5) << j;
  }
}

TEST(OccupancyMap, ReturnsBeyondMaxRangeCarveWithoutHit) {
  const DepthIntrinsics in = intrinsics();
  OccupancyParams p;
  p.max_range = 2.0;
  OccupancyMap map(test::geometry().with_cells(80, 80), p);
  const std::vector<float> depth = wall_image(in, 3.0f);
  for (int k = 0; k < 3; ++k) map.integrate_depth(depth.data(), in.width, in, camera());
  // Straight ahead: free up to 2 m (x = 3.05, i = 30), unknown beyond.
  for (int i = 11; i <= 30; ++i) EXPECT_LT(map.occupancy_probability(i, 40), 0.5) << i;
  for (int i = 31; i < 80; ++i) EXPECT_TRUE(map.is_unknown(i, 40)) << i;
  for (int j = 0; j < 80; ++j)
    for (int i = 0; i < 80; ++i) ASSERT_FALSE(map.is_occupied(i, j));
}

// (M2) A pixel with no return — 0, negative, NaN, +inf or −inf (the rule of
// SensorFrame::depth) — changes no cell: a whole frame of them leaves an
// unknown map unknown and a seen wall as it was (a +inf that carved to
// max_range turned the wall free, which erased walls under a camera emitting
// invalid pixels: issue #17's depth_invalid fault). Mixed into a wall image,
// they leave the wall occupied. Every target, fast and reference alike.
TEST(OccupancyMap, NoReturnPixelsChangeNothing) {
  const DepthIntrinsics in = intrinsics();
  const float no_returns[] = {0.0f, -1.0f, std::numeric_limits<float>::quiet_NaN(), kInf, -kInf};
  for_each_target([&](const std::string&) {
    for (const float bad : no_returns) {
      SCOPED_TRACE("depth " + std::to_string(bad));
      const std::vector<float> invalid = wall_image(in, bad);
      for (const bool reference : {false, true}) {
        const auto integrate = [&](OccupancyMap& map, const std::vector<float>& depth) {
          if (reference) {
            map.integrate_depth_reference(depth.data(), in.width, in, camera());
          } else {
            map.integrate_depth(depth.data(), in.width, in, camera());
          }
        };
        OccupancyMap map(test::geometry().with_cells(80, 80));
        integrate(map, invalid);
        for (int j = 0; j < 80; ++j)
          for (int i = 0; i < 80; ++i) ASSERT_TRUE(map.is_unknown(i, j)) << i << "," << j;
        // The wall 3 m ahead (column 40), then frames of no return only.
        const std::vector<float> wall = wall_image(in, 3.0f);
        for (int k = 0; k < 3; ++k) integrate(map, wall);
        const OccupancyMap seen = map;
        for (int k = 0; k < 5; ++k) integrate(map, invalid);
        for (int j = 0; j < 80; ++j)
          for (int i = 0; i < 80; ++i)
            ASSERT_EQ(map.log_odds()(i, j), seen.log_odds()(i, j)) << i << "," << j;
        for (int j = 15; j <= 65; ++j) EXPECT_TRUE(map.is_occupied(40, j)) << j;
        // Every third pixel without a return, 10 frames: the wall stays, the
        // space behind it stays unknown.
        std::vector<float> holed = wall;
        for (std::size_t px = 0; px < holed.size(); px += 3) holed[px] = bad;
        for (int k = 0; k < 10; ++k) integrate(map, holed);
        for (int j = 15; j <= 65; ++j) EXPECT_TRUE(map.is_occupied(40, j)) << j;
        for (int i = 41; i < 80; ++i) EXPECT_TRUE(map.is_unknown(i, 40)) << i;
      }
    }
  });
}

TEST(OccupancyMap, WindowShiftKeepsWorldAnchoredContent) {
  const DepthIntrinsics in = intrinsics();
  const std::vector<float> depth = wall_image(in, 3.0f);
  OccupancyMap map(test::geometry().with_cells(80, 80));
  for (int k = 0; k < 3; ++k) map.integrate_depth(depth.data(), in.width, in, camera());
  const OccupancyMap before = map;
  const WindowShift s{7, -5};
  map.shift(s);
  EXPECT_DOUBLE_EQ(map.geometry().origin_x, 0.7);
  EXPECT_DOUBLE_EQ(map.geometry().origin_y, -0.5);
  for (int j = 0; j < 80; ++j) {
    for (int i = 0; i < 80; ++i) {
      const int oi = i + s.di, oj = j + s.dj;
      if (before.geometry().contains(oi, oj)) {
        ASSERT_EQ(map.log_odds()(i, j), before.log_odds()(oi, oj));
      } else {
        ASSERT_TRUE(map.is_unknown(i, j));
      }
    }
  }
  // The wall is still at world x = 4.05, now column 33; new frames agree.
  EXPECT_TRUE(map.is_occupied(33, 45));
  for (int k = 0; k < 2; ++k) map.integrate_depth(depth.data(), in.width, in, camera());
  EXPECT_TRUE(map.is_occupied(33, 45));
  EXPECT_TRUE(map.is_unknown(34, 45));
  // recentre puts the camera's cell in the centre.
  const WindowShift r = map.recentre(kCamX, kCamY);
  EXPECT_EQ(map.geometry().cell_x(kCamX), 40);
  EXPECT_EQ(map.geometry().cell_y(kCamY), 40);
  EXPECT_FALSE(r.none());
}

// A map with random content: occupied, free and unknown cells. Each pose
// looks at columns of returns (share `occupied_share`) at 0.3–3 m, invalid
// columns (no information) and columns of returns beyond max_range (free up
// to it), three frames per pose so that the returns become occupied.
OccupancyMap random_map(int nx, int ny, double occupied_share, std::uint32_t seed,
                        const OccupancyParams& params = {}) {
  OccupancyMap map(test::geometry().with_cells(nx, ny), params);
  const DepthIntrinsics in = intrinsics();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<float> depth(static_cast<std::size_t>(in.width) * in.height);
  for (int pose_index = 0; pose_index < 5; ++pose_index) {
    CameraPose3D pose;
    pose.x = u(rng) * nx * 0.1;
    pose.y = u(rng) * ny * 0.1;
    pose.z = 1.2;
    pose.yaw = 2 * kPi * u(rng);
    for (int uu = 0; uu < in.width; ++uu) {
      const double a = u(rng);
      const float z = a < occupied_share         ? static_cast<float>(0.3 + 2.7 * u(rng))
                      : a < occupied_share + 0.4 ? std::numeric_limits<float>::quiet_NaN()
                                                 : static_cast<float>(2.0 * params.max_range);
      for (int v = 0; v < in.height; ++v) depth[static_cast<std::size_t>(v) * in.width + uu] = z;
    }
    for (int k = 0; k < 3; ++k) map.integrate_depth(depth.data(), in.width, in, pose);
  }
  return map;
}

TEST(OccupancyInflate, EveryTargetMatchesReference) {
  // R = 0, 1, 2, 3, 5 (compile-time kernels), 8 (run-time R), and a radius
  // beyond the grid (R capped at the grid side).
  for (const double radius : {0.0, 0.1, 0.25, 0.3, 0.55, 0.8, 100.0}) {
    OccupancyParams p;
    p.inflation_radius = radius;
    for (const auto& size : {std::pair{1, 1}, std::pair{17, 5}, std::pair{15, 16},
                             std::pair{33, 40}, std::pair{150, 140}}) {
      // Plain copies, not structured bindings: clang 14 (the tsan preset)
      // cannot capture a structured binding in a lambda.
      const int nx = size.first, ny = size.second;
      SCOPED_TRACE("radius " + std::to_string(radius) + " size " + std::to_string(nx) + "x" +
                   std::to_string(ny));
      if (radius > 50.0 && nx * ny > 2000) continue;  // the reference is O(cells·R²)
      OccupancyMap map = random_map(nx, ny, 0.4, 3 + nx, p);
      Grid want(map.geometry(), -1.0f);
      map.inflate_reference(want.view());
      int occupied = 0;
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) occupied += map.is_occupied(i, j);
      if (nx * ny > 1000) {
        EXPECT_GT(occupied, 10);
      }
      for_each_target([&](const std::string&) {
        // Tight rows so that the tail of each row is stored lane by lane.
        std::vector<float> out(static_cast<std::size_t>(nx) * ny + 1, -1.0f);
        const GridView view(out.data(), nx, map.geometry());
        map.inflate(view);
        EXPECT_EQ(out.back(), -1.0f);
        for (int j = 0; j < ny; ++j)
          for (int i = 0; i < nx; ++i) ASSERT_EQ(view(i, j), want(i, j)) << i << "," << j;
        // A copy lays its scratch out again (it depends on the storage address).
        OccupancyMap copy = map;
        Grid copied(map.geometry(), -1.0f);
        copy.inflate(copied.view());
        for (int j = 0; j < ny; ++j)
          for (int i = 0; i < nx; ++i) ASSERT_EQ(copied(i, j), want(i, j)) << i << "," << j;
      });
    }
  }
}

TEST(OccupancyInflate, EqualsDistanceTransformThreshold) {
  // inflated = 1 exactly where the distance to the nearest occupied cell
  // centre is <= the radius (0.25 m at 0.1 m: squared cell distance <= 6).
  OccupancyMap map = random_map(120, 90, 0.4, 77);
  Grid occupied(map.geometry()), distance(map.geometry()), inflated(map.geometry());
  map.occupied_mask(occupied.view());
  distance_transform_reference(occupied.view(), distance.view());
  map.inflate(inflated.view());
  int ones = 0;
  for (int j = 0; j < 90; ++j) {
    for (int i = 0; i < 120; ++i) {
      const double d2 = std::pow(distance(i, j) / 0.1, 2);
      ASSERT_EQ(inflated(i, j), d2 <= 6.0 + 1e-3 ? 1.0f : 0.0f) << i << "," << j;
      ones += inflated(i, j) == 1.0f;
      // Unknown cells are free for planning.
      if (map.is_unknown(i, j)) {
        ASSERT_EQ(occupied(i, j), 0.0f);
      }
    }
  }
  EXPECT_GT(ones, 100);
}

TEST(OccupancyMap, MasksAndQueries) {
  OccupancyMap map = random_map(50, 40, 0.4, 5);
  Grid occupied(map.geometry()), unknown(map.geometry());
  map.occupied_mask(occupied.view());
  map.unknown_mask(unknown.view());
  int n_occ = 0, n_unknown = 0;
  for (int j = 0; j < 40; ++j) {
    for (int i = 0; i < 50; ++i) {
      const float l = map.log_odds()(i, j);
      ASSERT_EQ(unknown(i, j) == 1.0f, l == kUnknownLogOdds);
      ASSERT_EQ(occupied(i, j) == 1.0f, l > static_cast<float>(logit(0.8)));
      ASSERT_FALSE(occupied(i, j) == 1.0f && unknown(i, j) == 1.0f);
      n_occ += occupied(i, j) == 1.0f;
      n_unknown += unknown(i, j) == 1.0f;
      const double p = map.occupancy_probability(i, j);
      ASSERT_TRUE(p >= 0.12 - 1e-6 && p <= 0.9 + 1e-6);
    }
  }
  EXPECT_GT(n_occ, 0);
  EXPECT_GT(n_unknown, 0);
}

TEST(OccupancyMap, OneAndTwoThreadsBitIdentical) {
  const DepthIntrinsics in = intrinsics();
  std::vector<float> depth = wall_image(in, 3.0f);
  for (std::size_t k = 0; k < depth.size(); k += 7) depth[k] = 1.5f + 0.001f * (k % 1000);
  std::vector<float> inflated1, inflated2;
  std::vector<float> log1, log2;
  for (const int threads : {1, 2}) {
    with_threads(threads, [&] {
      OccupancyMap map(
          test::geometry().with_cells(400, 400).with_resolution(0.1).with_origin(-19.0, -16.0));
      for (int k = 0; k < 4; ++k) map.integrate_depth(depth.data(), in.width, in, camera());
      Grid out(map.geometry());
      map.inflate(out.view());
      auto& inf = threads == 1 ? inflated1 : inflated2;
      auto& lo = threads == 1 ? log1 : log2;
      for (int j = 0; j < 400; ++j) {
        for (int i = 0; i < 400; ++i) {
          inf.push_back(out(i, j));
          lo.push_back(map.log_odds()(i, j));
        }
      }
    });
  }
  EXPECT_EQ(inflated1, inflated2);
  EXPECT_EQ(log1, log2);
  EXPECT_GT(std::count(inflated1.begin(), inflated1.end(), 1.0f), 50);
}

TEST(OccupancyMap, NoAllocationOnceWarm) {
  const DepthIntrinsics in = intrinsics();
  const std::vector<float> depth = wall_image(in, 3.0f);
  OccupancyMap map(
      test::geometry().with_cells(400, 400).with_resolution(0.1).with_origin(-19.0, -16.0));
  Grid out(map.geometry());
  map.integrate_depth(depth.data(), in.width, in, camera());
  map.inflate(out.view());
  const long before = test::allocation_count();
  for (int k = 0; k < 3; ++k) {
    map.integrate_depth(depth.data(), in.width, in, camera());
    map.shift({1, 0});
    map.inflate(out.view());
  }
  EXPECT_EQ(test::allocation_count(), before);
}

std::string message_of(const OccupancyParams& p) {
  try {
    p.validate();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "no throw";
}

TEST(OccupancyParams, BadValuesThrowNamingTheField) {
  EXPECT_EQ(message_of(OccupancyParams{}), "no throw");
  const auto check = [](auto mutate, const char* field) {
    OccupancyParams p;
    mutate(p);
    EXPECT_NE(message_of(p).find(std::string("OccupancyParams.") + field), std::string::npos)
        << field << ": " << message_of(p);
  };
  check([](OccupancyParams& p) { p.p_hit = 0.5; }, "p_hit");
  check([](OccupancyParams& p) { p.p_hit = 1.0; }, "p_hit");
  check([](OccupancyParams& p) { p.p_miss = 0.5; }, "p_miss");
  check([](OccupancyParams& p) { p.p_miss = 0.0; }, "p_miss");
  check([](OccupancyParams& p) { p.p_min = std::nan(""); }, "p_min");
  check([](OccupancyParams& p) { p.p_min = 0.6; }, "p_min");
  check([](OccupancyParams& p) { p.p_max = 0.4; }, "p_max");
  check([](OccupancyParams& p) { p.p_max = 1.0; }, "p_max");
  check([](OccupancyParams& p) { p.p_occupied = 0.95; }, "p_occupied");
  check([](OccupancyParams& p) { p.p_occupied = 0.3; }, "p_occupied");
  check([](OccupancyParams& p) { p.z_min = INFINITY; }, "z_min");
  check([](OccupancyParams& p) { p.z_max = 0.1; }, "z_max");
  check([](OccupancyParams& p) { p.inflation_radius = -0.1; }, "inflation_radius");
  check([](OccupancyParams& p) { p.max_range = 0.0; }, "max_range");
  check([](OccupancyParams& p) { p.max_range = 1e7; }, "max_range");

  OccupancyParams bad;
  bad.p_hit = 2.0;
  EXPECT_THROW(OccupancyMap(test::geometry().with_cells(10, 10), bad), InvalidArgument);
  EXPECT_THROW(OccupancyMap(test::geometry().with_cells(10, 10).with_resolution(-0.1)),
               InvalidArgument);
}

TEST(OccupancyMap, BadInputsThrow) {
  const DepthIntrinsics in = intrinsics();
  const std::vector<float> depth = wall_image(in, 3.0f);
  OccupancyMap map(test::geometry().with_cells(20, 20));
  const auto message = [](auto&& fn) {
    try {
      fn();
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  EXPECT_NE(message([&] {
              map.integrate_depth(nullptr, in.width, in, camera());
            }).find("OccupancyMap::integrate_depth.depth"),
            std::string::npos);
  EXPECT_NE(message([&] {
              map.integrate_depth_reference(depth.data(), 10, in, camera());
            }).find("OccupancyMap::integrate_depth_reference.row_stride"),
            std::string::npos);
  DepthIntrinsics bad = in;
  bad.fx = 0.0;
  EXPECT_NE(message([&] {
              map.integrate_depth(depth.data(), in.width, bad, camera());
            }).find("DepthIntrinsics.fx"),
            std::string::npos);
  CameraPose3D pose = camera();
  pose.yaw = std::nan("");
  EXPECT_NE(message([&] {
              map.integrate_depth(depth.data(), in.width, in, pose);
            }).find("CameraPose3D.yaw"),
            std::string::npos);
  Grid wrong(test::geometry().with_cells(21, 20));
  EXPECT_NE(message([&] { map.inflate(wrong.view()); }).find("OccupancyMap::inflate.out: nx"),
            std::string::npos);
  EXPECT_NE(message([&] { map.unknown_mask(wrong.view()); }).find("unknown_mask.out"),
            std::string::npos);
  EXPECT_NE(message([&] { map.recentre(std::nan(""), 0.0); }).find("recentre.x"),
            std::string::npos);
  // An empty map accepts frames and does nothing.
  OccupancyMap empty(test::geometry().with_cells(0, 0));
  empty.integrate_depth(depth.data(), in.width, in, camera());
  Grid none(test::geometry().with_cells(0, 0));
  empty.inflate(none.view());
}

}  // namespace
}  // namespace spot

// Tests of the Embree simulator world (tools/sim/world.hpp): depth renders
// against the analytic ray caster tools::BoxWorld on the same world (static
// boxes and cylinders, dynamic cylinders moved between renders), range
// limits, hit centroids, and the analytic clearances including the swept
// (tunnelling) case. Scenario structs are built directly (no loader).
#include "tools/sim/world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <vector>

#include "spot/error.hpp"
#include "tools/common/box_world.hpp"

namespace spot::sim {
namespace {

// Tolerances: depth
// per pixel within 2 cm (a circumscribed 48-gon is < 1 mm off a 0.3 m
// circle); pixels on the silhouette of an object may land on either side in
// the two renderers, so up to 1 % of the pixels may disagree.
constexpr double kDepthTolerance = 0.02;     // m
constexpr double kMismatchShare = 0.01;      // of all pixels
constexpr double kCentroidTolerance = 0.02;  // m, Embree vs analytic centroid

// The same world as a Scenario (for SimWorld) and as a tools::BoxWorld.
struct TwinWorld {
  Scenario scenario;
  tools::BoxWorld analytic;

  void box(double x0, double y0, double z0, double x1, double y1, double z1) {
    StaticBox b;
    b.min = {x0, y0, z0};
    b.max = {x1, y1, z1};
    scenario.boxes.push_back(b);
    analytic.boxes.push_back({x0, y0, x1, y1, z0, z1});
  }
  void cylinder(double x, double y, double r, double h) {
    StaticCylinder c;
    c.center = {x, y};
    c.radius = r;
    c.height = h;
    scenario.cylinders.push_back(c);
    analytic.statics.push_back({x, y, r, 0.0, h});
  }
  void dynamic(double x, double y, double r = 0.3, double h = 1.8) {
    DynamicSpec d;
    d.radius = r;
    d.height = h;
    d.path = {{x, y}, {x + 1.0, y}};
    scenario.dynamics.push_back(d);
    analytic.dynamics.push_back({x, y, r, 0.0, h});
  }
  void move(SimWorld& world, const std::vector<Eigen::Vector2d>& positions) {
    world.set_dynamic_positions(positions);
    for (std::size_t i = 0; i < positions.size(); ++i) {
      analytic.dynamics[i].x = positions[i].x();
      analytic.dynamics[i].y = positions[i].y();
    }
  }
};

// A corridor world around the origin: walls, a low box (top visible from
// the camera height), a floating box, trees, three pedestrians. Cylinders are
// all taller than the camera (BoxWorld has no cylinder caps).
TwinWorld corridor() {
  TwinWorld w;
  w.box(-2.0, -3.0, 0.0, 14.0, -2.8, 3.0);  // right wall
  w.box(-2.0, 2.8, 0.0, 9.0, 3.0, 3.0);     // left wall, with a gap to an alley
  w.box(10.0, 2.8, 0.0, 14.0, 3.0, 3.0);
  w.box(14.0, -3.0, 0.0, 14.2, 3.0, 3.0);  // end wall
  w.box(3.0, -2.8, 0.0, 4.0, -1.8, 0.6);   // low crate
  w.box(6.0, 1.0, 1.5, 7.0, 2.0, 2.5);     // floating box
  w.cylinder(5.0, 0.5, 0.3, 3.0);
  w.cylinder(8.0, -1.5, 0.5, 2.5);
  w.cylinder(11.0, 1.5, 0.2, 4.0);
  w.dynamic(4.0, 0.0);
  w.dynamic(7.0, -1.0);
  w.dynamic(9.5, 4.0, 0.4, 1.5);  // in the alley
  return w;
}

DepthIntrinsics camera() { return tools::intrinsics_for_hfov(87.0, 160, 90); }

// |(1, x_c, y_c)| of pixel (u, v): Euclidean distance = z-depth · this.
double ray_norm(const DepthIntrinsics& in, int u, int v) {
  const double xc = (u + 0.5 - in.cx) / in.fx, yc = (v + 0.5 - in.cy) / in.fy;
  return std::sqrt(1.0 + xc * xc + yc * yc);
}

struct Comparison {
  int depth_mismatches = 0, mask_mismatches = 0, returns = 0;
};

Comparison compare(const DepthRender& sim, const tools::DepthFrameBuffers& ref) {
  Comparison c;
  for (std::size_t px = 0; px < sim.depth.size(); ++px) {
    const float a = sim.depth[px], b = ref.depth[px];
    if (a > 0.0f) ++c.returns;
    if ((a > 0.0f) != (b > 0.0f) || std::abs(a - b) > kDepthTolerance) ++c.depth_mismatches;
    if (sim.dynamic_mask[px] != ref.dynamic_mask[px]) ++c.mask_mismatches;
  }
  return c;
}

TEST(SimWorld, RenderMatchesAnalyticCasterAcrossPosesAndMovingObstacles) {
  TwinWorld w = corridor();
  SimWorld world(w.scenario);
  const DepthIntrinsics in = camera();
  const int pixels = in.width * in.height;
  struct Case {
    CameraPose3D pose;
    std::vector<Eigen::Vector2d> dynamics;
  };
  const std::vector<Case> cases = {
      {{0.0, 0.0, 1.2, 0.0}, {{4.0, 0.0}, {7.0, -1.0}, {9.5, 4.0}}},
      {{1.0, 0.5, 1.2, 0.3}, {{4.5, 0.6}, {6.5, -0.5}, {9.5, 3.5}}},
      {{2.0, -1.0, 1.2, -0.4}, {{5.0, -1.5}, {6.0, 0.0}, {9.5, 2.0}}},
      {{7.5, 0.0, 1.2, 1.5}, {{4.0, 0.0}, {8.5, 1.2}, {9.4, 4.5}}},  // looking into the alley
      {{12.0, 0.0, 1.2, 3.0}, {{10.0, 0.3}, {7.0, -1.0}, {9.0, 2.0}}},
      {{6.0, -2.0, 1.0, 2.2}, {{5.0, -0.5}, {4.5, 1.5}, {9.6, 3.8}}},
  };
  DepthRender sim;
  tools::DepthFrameBuffers ref;
  int dynamic_pixels = 0;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    SCOPED_TRACE(::testing::Message() << "case " << k);
    w.move(world, cases[k].dynamics);
    world.render(cases[k].pose, in, 0.0, 1000.0, sim);
    w.analytic.render(cases[k].pose, in, 1000.0, ref);
    ASSERT_EQ(sim.width, in.width);
    ASSERT_EQ(sim.height, in.height);
    ASSERT_EQ(sim.depth.size(), static_cast<std::size_t>(pixels));
    const Comparison c = compare(sim, ref);
    EXPECT_GT(c.returns, pixels / 2);  // the comparison is not vacuous
    EXPECT_LE(c.depth_mismatches, kMismatchShare * pixels);
    EXPECT_LE(c.mask_mismatches, kMismatchShare * pixels);
    for (std::size_t i = 0; i < cases[k].dynamics.size(); ++i) {
      SCOPED_TRACE(::testing::Message() << "dynamic " << i);
      const int a = sim.dynamic_hits[i], b = ref.dynamic_hits[i];
      dynamic_pixels += a;
      EXPECT_LE(std::abs(a - b), std::max(2, b / 50));
      if (a < 10 || b < 10) continue;
      const Eigen::Vector3d centroid = sim.hit_sum[i] / a;
      EXPECT_NEAR(centroid.x(), ref.hit_sum_x[i] / b, kCentroidTolerance);
      EXPECT_NEAR(centroid.y(), ref.hit_sum_y[i] / b, kCentroidTolerance);
      EXPECT_GE(centroid.z(), 0.0);
      EXPECT_LE(centroid.z(), w.scenario.dynamics[i].height);
    }
  }
  EXPECT_GT(dynamic_pixels, 500);  // the pedestrians were seen
}

TEST(SimWorld, HitCentroidLiesOnTheVisibleSideOfTheObstacle) {
  TwinWorld w;
  w.dynamic(3.0, 0.5);
  w.dynamic(2.0, -1.5);
  SimWorld world(w.scenario);
  DepthRender out;
  const CameraPose3D pose{0.0, 0.0, 1.2, 0.0};
  world.render(pose, camera(), 0.2, 6.0, out);
  for (std::size_t i = 0; i < 2; ++i) {
    SCOPED_TRACE(::testing::Message() << "dynamic " << i);
    ASSERT_GE(out.dynamic_hits[i], 3);
    const Eigen::Vector2d c = world.dynamic_positions()[i];
    const Eigen::Vector2d toward = (Eigen::Vector2d(pose.x, pose.y) - c).normalized();
    const Eigen::Vector2d surface = c + w.scenario.dynamics[i].radius * toward;
    const Eigen::Vector3d centroid = out.hit_sum[i] / out.dynamic_hits[i];
    EXPECT_LT((centroid.head<2>() - surface).norm(), 0.1);
  }
  int mask = 0;
  for (std::uint8_t m : out.dynamic_mask) mask += m;
  EXPECT_EQ(mask, out.dynamic_hits[0] + out.dynamic_hits[1]);
}

TEST(SimWorld, ReturnsOnlyWithinTheEuclideanRange) {
  TwinWorld w = corridor();
  SimWorld world(w.scenario);
  const DepthIntrinsics in = camera();
  const double lo = 0.5, hi = 6.0, margin = 1e-3;
  DepthRender all, limited;
  const std::vector<CameraPose3D> poses = {
      {0.0, 0.0, 1.2, 0.0}, {3.5, -1.3, 1.2, -1.0}, {9.0, 2.4, 1.2, 0.8}, {3.0, 2.5, 1.2, 1.3}};
  int beyond = 0, below = 0;
  for (const CameraPose3D& pose : poses) {
    world.render(pose, in, 0.0, 1000.0, all);
    world.render(pose, in, lo, hi, limited);
    for (int v = 0; v < in.height; ++v) {
      for (int u = 0; u < in.width; ++u) {
        const std::size_t px = static_cast<std::size_t>(v) * in.width + u;
        const double n = ray_norm(in, u, v);
        const double t = all.depth[px] * n, t_limited = limited.depth[px] * n;
        if (limited.depth[px] > 0.0f) {
          EXPECT_GE(t_limited, lo - 1e-4);
          EXPECT_LE(t_limited, hi + 1e-4);
        }
        if (all.depth[px] > 0.0f && t > lo + margin && t < hi - margin) {
          EXPECT_NEAR(limited.depth[px], all.depth[px], 1e-5);
          EXPECT_EQ(limited.dynamic_mask[px], all.dynamic_mask[px]);
        } else if (all.depth[px] == 0.0f || t > hi + margin || t < lo - margin) {
          EXPECT_EQ(limited.depth[px], 0.0f);
          EXPECT_EQ(limited.dynamic_mask[px], 0);
          beyond += t > hi + margin;
          below += all.depth[px] > 0.0f && t < lo - margin;
        }
      }
    }
  }
  EXPECT_GT(beyond, 1000);  // the limit cut something
  EXPECT_GT(below, 0);
}

TEST(SimWorld, SurfaceNearerThanRangeMinIsNotSeenThrough) {
  // A 0.2 m thick wall 0.1 m in front of the camera: every ray meets it
  // before 0.2 m (the corner ray at 0.15 m); its back face (≥ 0.3 m) and the
  // box behind it must not show up.
  TwinWorld w;
  w.box(0.1, -2.0, 0.0, 0.3, 2.0, 3.0);
  w.box(2.0, -2.0, 0.0, 2.5, 2.0, 3.0);
  SimWorld world(w.scenario);
  DepthRender out;
  world.render({0.0, 0.0, 1.2, 0.0}, camera(), 0.2, 6.0, out);
  EXPECT_EQ(std::count(out.depth.begin(), out.depth.end(), 0.0f),
            static_cast<std::ptrdiff_t>(out.depth.size()));
  world.render({-1.0, 0.0, 1.2, 0.0}, camera(), 0.2, 6.0, out);  // stepped back: the wall at 1.1 m
  const std::size_t centre = static_cast<std::size_t>(45) * 160 + 80;
  EXPECT_NEAR(out.depth[centre], 1.1, 1e-4);
}

TEST(SimWorld, MovingObstaclesChangeTheRender) {
  TwinWorld w = corridor();
  SimWorld world(w.scenario);
  const DepthIntrinsics in = camera();
  const CameraPose3D pose{0.0, 0.0, 1.2, 0.0};
  const std::vector<Eigen::Vector2d> here = {{3.0, 0.0}, {7.0, -1.0}, {9.5, 4.0}};
  const std::vector<Eigen::Vector2d> moved = {{3.0, 1.5}, {7.0, -1.0}, {9.5, 4.0}};
  const std::vector<Eigen::Vector2d> gone = {{-50.0, 0.0}, {-50.0, 5.0}, {-50.0, 10.0}};
  DepthRender first, second, third, again;
  w.move(world, here);
  world.render(pose, in, 0.2, 6.0, first);
  const float* storage = first.depth.data();
  w.move(world, moved);
  world.render(pose, in, 0.2, 6.0, second);
  ASSERT_GT(first.dynamic_hits[0], 100);
  EXPECT_NE(first.depth, second.depth);
  EXPECT_NE(first.dynamic_mask, second.dynamic_mask);
  EXPECT_GT(second.dynamic_hits[0], 100);
  EXPECT_GT((second.hit_sum[0] / second.dynamic_hits[0]).y(), 0.9);  // followed it to y = 1.5
  w.move(world, gone);
  world.render(pose, in, 0.2, 6.0, third);
  for (int h : third.dynamic_hits) EXPECT_EQ(h, 0);
  EXPECT_EQ(std::count(third.dynamic_mask.begin(), third.dynamic_mask.end(), 1), 0);
  w.move(world, here);
  world.render(pose, in, 0.2, 6.0, again);
  EXPECT_EQ(first.depth, again.depth);
  EXPECT_EQ(first.dynamic_hits, again.dynamic_hits);
  // Reused buffer: no reallocation for the same size.
  world.render(pose, in, 0.2, 6.0, first);
  EXPECT_EQ(first.depth.data(), storage);
  EXPECT_EQ(first.depth, again.depth);
}

TEST(SimWorld, CylinderTopCapIsRendered) {
  // A short stump below the camera, looked at downwards from above: the cap
  // at z = 0.5 returns depth, and a circumscribed prism is never smaller than
  // the cylinder.
  Scenario s;
  StaticCylinder c;
  c.center = {2.0, 0.0};
  c.radius = 0.5;
  c.height = 0.5;
  s.cylinders.push_back(c);
  SimWorld world(s);
  const DepthIntrinsics in = camera();
  DepthRender out;
  world.render({0.0, 0.0, 1.2, 0.0}, in, 0.2, 6.0, out);
  int cap = 0;
  for (int v = 0; v < in.height; ++v) {
    for (int u = 0; u < in.width; ++u) {
      const float d = out.depth[static_cast<std::size_t>(v) * in.width + u];
      if (d == 0.0f) continue;
      const double yc = (v + 0.5 - in.cy) / in.fy;  // down
      const double z = 1.2 - d * yc;
      if (std::abs(z - 0.5) < 1e-4) ++cap;
      EXPECT_LE(z, 0.5 + 1e-4);
    }
  }
  EXPECT_GT(cap, 20);
}

TEST(SimWorld, ClearanceAnalyticValues) {
  Scenario s;
  StaticBox b;
  b.min = {0.0, 0.0, 0.0};
  b.max = {2.0, 1.0, 3.0};
  s.boxes.push_back(b);
  StaticBox low;  // lower than the flight height: still an obstacle
  low.min = {10.0, 0.0, 0.0};
  low.max = {11.0, 1.0, 0.3};
  s.boxes.push_back(low);
  StaticCylinder c;
  c.center = {5.0, 5.0};
  c.radius = 0.5;
  c.height = 2.0;
  s.cylinders.push_back(c);
  DynamicSpec d;
  d.radius = 0.3;
  d.path = {{-5.0, -5.0}, {-4.0, -5.0}};
  s.dynamics.push_back(d);
  SimWorld world(s);
  const double r = 0.25;
  EXPECT_NEAR(world.static_clearance({3.0, 0.5}, r), 0.75, 1e-12);                // beside an edge
  EXPECT_NEAR(world.static_clearance({1.0, -0.4}, r), 0.15, 1e-12);               // below an edge
  EXPECT_NEAR(world.static_clearance({3.0, 2.0}, r), std::sqrt(2.0) - r, 1e-12);  // off a corner
  EXPECT_NEAR(world.static_clearance({1.9, 0.5}, r), -0.1 - r, 1e-12);            // inside
  EXPECT_NEAR(world.static_clearance({2.1, 0.5}, r), -0.15, 1e-12);               // overlapping
  EXPECT_NEAR(world.static_clearance({6.0, 5.0}, r), 0.25, 1e-12);                // circle
  EXPECT_NEAR(world.static_clearance({5.0, 5.6}, r), -0.15, 1e-12);
  EXPECT_NEAR(world.static_clearance({10.5, 1.5}, r), 0.25, 1e-12);                // low box
  EXPECT_NEAR(world.dynamic_clearance(0, {-5.0, -4.0}, r), 1.0 - 0.3 - r, 1e-12);  // first waypoint
  const std::vector<Eigen::Vector2d> moved = {{0.0, 3.0}};
  world.set_dynamic_positions(moved);
  EXPECT_NEAR(world.dynamic_clearance(0, {0.0, 4.0}, r), 0.45, 1e-12);
  EXPECT_THROW(world.dynamic_clearance(1, {0.0, 0.0}, r), InvalidArgument);
}

TEST(SimWorld, SweptClearanceCatchesTunnellingThroughAThinWall) {
  Scenario s;
  StaticBox wall;
  wall.min = {4.0, -2.0, 0.0};
  wall.max = {4.05, 2.0, 3.0};
  s.boxes.push_back(wall);
  SimWorld world(s);
  const double r = 0.25;
  const Eigen::Vector2d a(3.0, 0.0), b(5.0, 0.0);
  EXPECT_GT(world.static_clearance(a, r), 0.5);
  EXPECT_GT(world.static_clearance(b, r), 0.5);
  EXPECT_NEAR(world.swept_clearance(a, b, r), -0.025 - r, 1e-12);  // deepest at the wall's middle
  // Passing the wall's end: clear by 0.1 m beyond r at the closest point.
  EXPECT_NEAR(world.swept_clearance({3.0, 2.35}, {5.0, 2.35}, r), 0.1, 1e-12);
  // A degenerate segment is the point clearance.
  EXPECT_DOUBLE_EQ(world.swept_clearance(a, a, r), world.static_clearance(a, r));
}

TEST(SimWorld, SweptClearanceIsTheMinimumOfPointClearancesAlongTheSegment) {
  TwinWorld w = corridor();
  SimWorld world(w.scenario);
  const std::vector<Eigen::Vector2d> positions = {{4.0, 0.0}, {7.0, -1.0}, {9.5, 4.0}};
  world.set_dynamic_positions(positions);
  const double r = 0.25;
  const auto point_clearance = [&](const Eigen::Vector2d& p) {
    double c = world.static_clearance(p, r);
    for (std::size_t i = 0; i < positions.size(); ++i)
      c = std::min(c, world.dynamic_clearance(i, p, r));
    return c;
  };
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> segments = {
      {{0.0, 0.0}, {2.0, 0.5}},    // clear
      {{2.5, -1.0}, {4.5, -2.5}},  // into the crate
      {{3.2, -2.0}, {3.8, -2.5}},  // inside the crate throughout
      {{5.5, 2.0}, {8.0, 2.5}},    // across the floating box (counts by footprint)
      {{8.5, 2.0}, {10.5, 3.5}},   // past the alley corner
      {{4.5, 0.8}, {5.5, 0.2}},    // through a tree
      {{6.0, -2.0}, {8.0, 0.0}},   // through a pedestrian
  };
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-1.0, 13.0), uy(-2.7, 2.7), step(-1.5, 1.5);
  for (int k = 0; k < 5; ++k) {
    const Eigen::Vector2d p(ux(rng), uy(rng));
    segments.push_back({p, p + Eigen::Vector2d(step(rng), step(rng))});
  }
  constexpr int kSamples = 2'000'000;
  for (std::size_t k = 0; k < segments.size(); ++k) {
    SCOPED_TRACE(::testing::Message() << "segment " << k);
    const auto& [p0, p1] = segments[k];
    double sampled = std::numeric_limits<double>::infinity();
    for (int j = 0; j <= kSamples; ++j) {
      const double t = static_cast<double>(j) / kSamples;
      sampled = std::min(sampled, point_clearance(p0 + t * (p1 - p0)));
    }
    const double swept = world.swept_clearance(p0, p1, r);
    EXPECT_LE(swept, sampled + 1e-12);
    EXPECT_NEAR(swept, sampled, 1e-6);
  }
}

TEST(SimWorld, RejectsBadInput) {
  TwinWorld w = corridor();
  EXPECT_THROW(SimWorld(w.scenario, 2), InvalidArgument);
  SimWorld world(w.scenario);
  const std::vector<Eigen::Vector2d> two = {{0.0, 0.0}, {1.0, 0.0}};
  EXPECT_THROW(world.set_dynamic_positions(two), InvalidArgument);
  const std::vector<Eigen::Vector2d> bad = {{0.0, 0.0}, {1.0, 0.0}, {std::nan(""), 0.0}};
  EXPECT_THROW(world.set_dynamic_positions(bad), InvalidArgument);
  DepthRender out;
  EXPECT_THROW(world.render({0.0, 0.0, 1.2, 0.0}, camera(), 6.0, 0.2, out), InvalidArgument);
  DepthIntrinsics broken = camera();
  broken.fx = 0.0;
  EXPECT_THROW(world.render({0.0, 0.0, 1.2, 0.0}, broken, 0.2, 6.0, out), InvalidArgument);
  Scenario inverted;
  StaticBox b;
  b.min = {1.0, 0.0, 0.0};
  b.max = {0.0, 1.0, 1.0};
  inverted.boxes.push_back(b);
  EXPECT_THROW(SimWorld{inverted}, InvalidArgument);
}

}  // namespace
}  // namespace spot::sim

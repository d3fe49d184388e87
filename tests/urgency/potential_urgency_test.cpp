// Tests for U_p (include/spot/urgency.hpp, docs/model.md U1–U3): the fast
// kernel against the SUNDIALS adaptive quadrature (the accuracy acceptance,
// rel. L1 ≤ 1e-3) and against the fixed-node double reference on every SIMD
// target (rel. L1 ≤ 1e-5), properties, bad inputs, threads, allocations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "spot/error.hpp"
#include "spot/grid.hpp"
#include "spot/trajectory.hpp"
#include "spot/urgency.hpp"
#include "tests/common/allocation_counter.hpp"
#include "tests/common/targets.hpp"
#include "tests/common/test_geometry.hpp"

namespace spot {
namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

constexpr float kPrior = 0.2f;

// ---------------------------------------------------------------- scenes
// 20 control points over 3 s (ts = 3/17), the trajectory starting at `start`.
constexpr int kPoints = 20;
constexpr double kSpan = 3.0 / (kPoints - 3);

// Straight line at constant velocity v: collinear, equally spaced points, so
// τ(t) = start + v·t exactly.
UniformBSpline line(Eigen::Vector2d start, Eigen::Vector2d v) {
  std::vector<Eigen::Vector3d> q;
  for (int k = 0; k < kPoints; ++k) {
    const Eigen::Vector2d p = start + (k - 1) * kSpan * v;
    q.emplace_back(p.x(), p.y(), 1.5);
  }
  return UniformBSpline(q, kSpan);
}

// 2 m/s along +x, then a 90° left turn onto +y halfway.
UniformBSpline turn(Eigen::Vector2d start) {
  std::vector<Eigen::Vector3d> q;
  Eigen::Vector2d p = start - Eigen::Vector2d(2.0 * kSpan, 0.0);
  for (int k = 0; k < kPoints; ++k) {
    q.emplace_back(p.x(), p.y(), 1.5);
    p += (k < kPoints / 2 ? Eigen::Vector2d(2.0, 0.0) : Eigen::Vector2d(0.0, 2.0)) * kSpan;
  }
  return UniformBSpline(q, kSpan);
}

struct Scene {
  std::string name;
  UniformBSpline trajectory;
};

// The standard scenes around world point c: straight 2 m/s, 90° turn, hover
// (all control points equal), slow drift 0.05 m/s.
std::vector<Scene> scenes(Eigen::Vector2d c) {
  return {{"line 2 m/s", line(c, Eigen::Vector2d(1.6, 1.2))},
          {"turn 90 deg", turn(c - Eigen::Vector2d(1.5, 1.2))},
          {"hover", line(c, Eigen::Vector2d(0.0, 0.0))},
          {"drift 0.05 m/s", line(c, Eigen::Vector2d(0.05, 0.0))}};
}

// The window most tests here use; a test names what it changes.
const test::Geometry kWindow = test::geometry().with_origin(-3.0, 2.0);

Eigen::Vector2d centre_of(const GridGeometry& g) {
  // Slightly off the cell centres, so no sample sits exactly on one.
  return {g.origin_x + 0.5 * g.width() + 0.013, g.origin_y + 0.5 * g.height() + 0.031};
}

// Random square blocks of 0 and P_prior.
Grid patchy(const GridGeometry& g, int block, unsigned seed) {
  Grid m(g, 0.0f);
  std::mt19937 rng(seed);
  std::bernoulli_distribution on(0.5);
  for (int bj = 0; bj < g.ny; bj += block) {
    for (int bi = 0; bi < g.nx; bi += block) {
      const float v = on(rng) ? kPrior : 0.0f;
      for (int j = bj; j < std::min(g.ny, bj + block); ++j)
        for (int i = bi; i < std::min(g.nx, bi + block); ++i) m(i, j) = v;
    }
  }
  return m;
}

// ---------------------------------------------------------------- metrics
double l1(const Grid& a) {
  double s = 0;
  for (int j = 0; j < a.ny(); ++j)
    for (int i = 0; i < a.nx(); ++i) s += std::abs(static_cast<double>(a(i, j)));
  return s;
}

double relative_l1(const Grid& a, const Grid& ref) {
  double e = 0;
  for (int j = 0; j < a.ny(); ++j)
    for (int i = 0; i < a.nx(); ++i) e += std::abs(static_cast<double>(a(i, j)) - ref(i, j));
  const double n = l1(ref);
  return n > 0 ? e / n : e;
}

double max_abs(const Grid& a) {
  double m = 0;
  for (int j = 0; j < a.ny(); ++j)
    for (int i = 0; i < a.nx(); ++i) m = std::max(m, std::abs(static_cast<double>(a(i, j))));
  return m;
}

double max_abs_diff(const Grid& a, const Grid& b) {
  double m = 0;
  for (int j = 0; j < a.ny(); ++j)
    for (int i = 0; i < a.nx(); ++i)
      m = std::max(m, std::abs(static_cast<double>(a(i, j)) - b(i, j)));
  return m;
}

bool identical(const Grid& a, const Grid& b) {
  for (int j = 0; j < a.ny(); ++j)
    for (int i = 0; i < a.nx(); ++i)
      if (a(i, j) != b(i, j)) return false;
  return true;
}

Grid fast(const Grid& mp, const UniformBSpline& tr, const UrgencyParams& p = {}) {
  Grid out(mp.geometry(), -1.0f);
  PotentialUrgency ws;
  potential_urgency(mp.view(), tr, p, out.view(), ws);
  return out;
}

Grid reference(const Grid& mp, const UniformBSpline& tr, const UrgencyParams& p = {}) {
  Grid out(mp.geometry(), -1.0f);
  potential_urgency_reference(mp.view(), tr, p, out.view());
  return out;
}

Grid adaptive(const Grid& mp, const UniformBSpline& tr, const UrgencyParams& p = {}) {
  Grid out(mp.geometry(), -1.0f);
  potential_urgency_adaptive(mp.view(), tr, p, out.view());
  return out;
}

using test::expect_throws_naming;

// ---------------------------------------------------------------- params and nodes
TEST(UrgencyParams, ValidateNamesTheField) {
  const auto bad = [](auto mutate, const char* field) {
    UrgencyParams p;
    mutate(p);
    expect_throws_naming([&] { p.validate(); }, field);
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  bad([](UrgencyParams& p) { p.sigma_v = 0; }, "sigma_v");
  bad([&](UrgencyParams& p) { p.sigma_v = nan; }, "sigma_v");
  bad([](UrgencyParams& p) { p.t_min = 0; }, "t_min");
  bad([](UrgencyParams& p) { p.horizon_s = 0.05; }, "horizon_s");
  bad([&](UrgencyParams& p) { p.horizon_s = nan; }, "horizon_s");
  bad([](UrgencyParams& p) { p.discount_time = -1; }, "discount_time");
  bad([](UrgencyParams& p) { p.nodes = -4; }, "nodes");
  bad([](UrgencyParams& p) { p.nodes = kMaxUrgencyNodes + 1; }, "nodes");
  bad([](UrgencyParams& p) { p.cutoff_sigmas = 2; }, "cutoff_sigmas");
  bad([&](UrgencyParams& p) { p.skip_threshold = nan; }, "skip_threshold");
  EXPECT_NO_THROW(UrgencyParams{}.validate());
}

TEST(UrgencyNodes, GaussLegendreOnGradedSubIntervals) {
  const UniformBSpline tr = line({0, 0}, {2, 0});
  UrgencyParams p;
  UrgencyNodes nodes;
  urgency_nodes(tr, p, nodes);
  ASSERT_GT(nodes.size(), 0u);
  EXPECT_EQ(nodes.size() % kUrgencyGaussOrder, 0u);
  EXPECT_DOUBLE_EQ(nodes.t_begin, 0.1);
  EXPECT_DOUBLE_EQ(nodes.t_end, 3.0);
  double wsum = 0, q = 0;
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    EXPECT_GT(nodes.t[n], 0.1);
    EXPECT_LT(nodes.t[n], 3.0);
    if (n > 0) {
      EXPECT_GT(nodes.t[n], nodes.t[n - 1]);
    }
    wsum += nodes.weight[n];
    q += nodes.weight[n] / (nodes.t[n] * nodes.t[n]);
  }
  EXPECT_NEAR(wsum, 2.9, 1e-12);
  EXPECT_NEAR(q, 1 / 0.1 - 1 / 3.0, 1e-5);  // ∫ t⁻² dt: the graded rule is accurate near t_min

  // Explicit counts round up to a multiple of the order.
  p.nodes = 13;
  urgency_nodes(tr, p, nodes);
  EXPECT_EQ(nodes.size(), 16u);

  // The discount is folded into the weights: Σ w = ∫ exp(−t/t_d) dt.
  p.nodes = 0;
  p.discount_time = 1.5;
  urgency_nodes(tr, p, nodes);
  wsum = 0;
  for (double w : nodes.weight) wsum += w;
  EXPECT_NEAR(wsum, 1.5 * (std::exp(-0.1 / 1.5) - std::exp(-3.0 / 1.5)), 1e-12);

  // T = min(horizon_s, duration).
  p = UrgencyParams{};
  p.horizon_s = 1.0;
  urgency_nodes(tr, p, nodes);
  EXPECT_DOUBLE_EQ(nodes.t_end, 1.0);
  EXPECT_LT(nodes.t.back(), 1.0);
}

TEST(UrgencyNodes, FasterTrajectoriesGetMoreNodes) {
  UrgencyNodes slow, quick, hover;
  urgency_nodes(line({0, 0}, {0.5, 0}), {}, slow);
  urgency_nodes(line({0, 0}, {4.0, 0}), {}, quick);
  urgency_nodes(line({0, 0}, {0.0, 0}), {}, hover);
  EXPECT_LT(slow.size(), quick.size());
  EXPECT_LE(hover.size(), slow.size());
}

// ---------------------------------------------------------------- accuracy
// The acceptance: fast map vs SUNDIALS adaptive, relative L1 ≤ 1e-3, on the
// standard scenes with uniform and patchy M_p, at two resolutions.
TEST(PotentialUrgency, MatchesAdaptiveQuadratureWithin1e3) {
  struct Case {
    int n;
    double res;
  };
  const std::vector<Case> grids = kSanitized ? std::vector<Case>{{24, 0.5}, {32, 0.1}}
                                             : std::vector<Case>{{48, 0.25}, {64, 0.1}};
  for (const Case& c : grids) {
    const GridGeometry g = kWindow.with_cells(c.n, c.n).with_resolution(c.res);
    const Grid uniform(g, kPrior);
    const Grid blocks = patchy(g, 4, 7u);
    for (const Scene& s : scenes(centre_of(g))) {
      SCOPED_TRACE(s.name + " on " + std::to_string(c.n) + "² at " + std::to_string(c.res) + " m");
      for (const Grid* mp : {&uniform, &blocks}) {
        const Grid ref = adaptive(*mp, s.trajectory);
        PotentialUrgency ws;
        Grid out(g);
        potential_urgency(mp->view(), s.trajectory, {}, out.view(), ws);
        const double err = relative_l1(out, ref);
        const char* kind = mp == &uniform ? "uniform" : "patchy";
        std::printf("  %-15s %2d² at %.2f m, %-7s M_p: %3d nodes, rel. L1 %.2e\n", s.name.c_str(),
                    c.n, c.res, kind, ws.stats().nodes, err);
        EXPECT_LE(err, 1e-3) << kind << " M_p, " << ws.stats().nodes << " nodes";
        EXPECT_GT(l1(ref), 0.0);
      }
    }
  }
}

// The adaptive integral against the closed form for a hovering UAV at q:
// with v = 0, |J| = d/t² and u = d²/(2σt), ∫ N·|J| dt = 2σ/(π d³) ∫ u e^{−u} du.
TEST(PotentialUrgency, AdaptiveMatchesClosedFormWhenHovering) {
  const UniformBSpline tr = line({1.0, -2.0}, {0.0, 0.0});
  const UrgencyParams p;
  for (double dist : {0.05, 0.3, 1.0, 2.5, 6.0}) {
    const double s = p.sigma_v;
    const double u0 = dist * dist / (2 * s * 3.0), u1 = dist * dist / (2 * s * 0.1);
    const auto prim = [](double u) { return -(u + 1) * std::exp(-u); };
    const double exact = 2 * s / (std::numbers::pi * dist * dist * dist) * (prim(u1) - prim(u0));
    const double got =
        potential_urgency_integral_adaptive(1.0 + dist * 0.6, -2.0 + dist * 0.8, tr, p);
    EXPECT_NEAR(got, exact, 1e-7 * exact + 1e-14) << "d = " << dist;
  }
}

// Fast vs the double reference on every SIMD target, 200×200 (the same
// nodes and cut): rel. L1 ≤ 1e-5 and max-abs ≤ 1e-5 of the peak.
TEST(PotentialUrgency, MatchesReferenceOnEveryTarget) {
  const int n = kSanitized ? 64 : 200;
  const GridGeometry g = kWindow.with_cells(n, n).with_resolution(0.1);
  const Grid uniform(g, kPrior);
  const Grid blocks = patchy(g, 7, 3u);
  const auto sc = scenes(centre_of(g));
  for (const Scene* s : {&sc[0], &sc[1], &sc[2]}) {
    for (const Grid* mp : {&uniform, &blocks}) {
      const Grid ref = reference(*mp, s->trajectory);
      test::for_each_target([&](const std::string&) {
        SCOPED_TRACE(s->name);
        const Grid out = fast(*mp, s->trajectory);
        EXPECT_LE(relative_l1(out, ref), 1e-5);
        EXPECT_LE(max_abs_diff(out, ref), 1e-5 * max_abs(ref));
      });
    }
  }
}

// Odd sizes around the lane counts (4, 8, 16), views with unpadded strides.
TEST(PotentialUrgency, OddSizesMatchReference) {
  const std::vector<std::pair<int, int>> sizes = {{1, 1},  {3, 2},  {15, 5}, {16, 3},
                                                  {17, 4}, {33, 7}, {31, 9}, {7, 40}};
  for (const auto& size : sizes) {
    // Plain copies, not structured bindings: clang 14 (the tsan preset)
    // cannot capture a structured binding in a lambda.
    const int nx = size.first, ny = size.second;
    const GridGeometry g = kWindow.with_cells(nx, ny).with_resolution(0.2).with_origin(
        -0.5 * nx * 0.2, -0.5 * ny * 0.2);
    // M_p in caller memory with stride nx (no padding), random values.
    std::vector<float> mp(static_cast<std::size_t>(nx) * ny), out(mp.size(), -1.0f);
    std::mt19937 rng(nx * 100 + ny);
    std::uniform_real_distribution<float> u(0.0f, 0.3f);
    for (float& v : mp) v = u(rng) < 0.05f ? 0.0f : u(rng);
    const ConstGridView mpv(mp.data(), nx, g);
    const UniformBSpline tr = turn({-0.3, -0.2});
    Grid ref(g);
    potential_urgency_reference(mpv, tr, {}, ref.view());
    test::for_each_target([&](const std::string&) {
      SCOPED_TRACE(std::to_string(nx) + "x" + std::to_string(ny));
      PotentialUrgency ws;
      potential_urgency(mpv, tr, {}, GridView(out.data(), nx, g), ws);
      double e = 0, m = 0, rl1 = 0;
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          e += std::abs(out[j * nx + i] - ref(i, j));
          rl1 += ref(i, j);
          m = std::max(m, static_cast<double>(ref(i, j)));
        }
      EXPECT_LE(e, 1e-5 * rl1 + 1e-12);
      EXPECT_GT(m, 0.0);
    });
  }
}

// An explicit node count and a discount go through the same nodes in both.
TEST(PotentialUrgency, ExplicitNodesMatchReference) {
  const GridGeometry g = kWindow.with_cells(50, 46).with_resolution(0.1);
  const Grid mp = patchy(g, 5, 8u);
  const UniformBSpline tr = turn(centre_of(g) - Eigen::Vector2d(1.0, 1.0));
  for (int nodes : {4, 16, 100}) {
    UrgencyParams p;
    p.nodes = nodes;
    p.discount_time = 2.0;
    p.cutoff_sigmas = 4.0;
    SCOPED_TRACE(nodes);
    PotentialUrgency ws;
    Grid out(g);
    potential_urgency(mp.view(), tr, p, out.view(), ws);
    EXPECT_EQ(ws.stats().nodes, (nodes + 3) / 4 * 4);
    EXPECT_LE(relative_l1(out, reference(mp, tr, p)), 1e-5);
  }
}

// Hovering exactly over a cell centre: ‖τ − p‖ = 0 there at every node, where
// J_vel = 0; the map stays finite and the kernels agree.
TEST(PotentialUrgency, HoverOverCellCentreIsFinite) {
  const GridGeometry g = kWindow.with_cells(31, 31).with_resolution(0.1).with_origin(0.0, 0.0);
  const Grid mp(g, kPrior);
  const UniformBSpline tr = line({g.cell_centre_x(15), g.cell_centre_y(15)}, {0, 0});
  const Grid out = fast(mp, tr), ref = reference(mp, tr);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) ASSERT_TRUE(std::isfinite(out(i, j)));
  EXPECT_LE(relative_l1(out, ref), 1e-5);
  EXPECT_LT(out(15, 15), 1e-3f * out(16, 15));  // |J| = d/t² vanishes at the centre
  EXPECT_GT(out(16, 15), 0.0f);
}

// ---------------------------------------------------------------- properties
TEST(PotentialUrgency, ZeroBeliefGivesZeroMap) {
  const GridGeometry g = kWindow.with_cells(37, 21).with_resolution(0.1);
  const Grid zero(g, 0.0f);
  const UniformBSpline tr = line(centre_of(g), {2, 0});
  for (const Grid& out : {fast(zero, tr), reference(zero, tr), adaptive(zero, tr)}) {
    EXPECT_EQ(max_abs(out), 0.0);
  }
  PotentialUrgency ws;
  Grid out(g);
  potential_urgency(zero.view(), tr, {}, out.view(), ws);
  EXPECT_EQ(ws.stats().cell_node_evaluations, 0);
  EXPECT_EQ(ws.stats().cells_evaluated, 0);
}

TEST(PotentialUrgency, OutputPositiveOnlyWhereBeliefPositive) {
  const GridGeometry g = kWindow.with_cells(90, 70).with_resolution(0.1);
  const Grid mp = patchy(g, 5, 11u);
  const Grid out = fast(mp, turn(centre_of(g) - Eigen::Vector2d(1.5, 1.2)));
  int positive = 0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      EXPECT_GE(out(i, j), 0.0f);
      if (out(i, j) > 0) {
        ++positive;
        EXPECT_GT(mp(i, j), 0.0f) << i << "," << j;
      }
    }
  EXPECT_GT(positive, 100);
  // U_p is linear in M_p: doubling M_p doubles the map (exactly, in float).
  Grid mp2 = mp;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) mp2(i, j) = 2 * mp(i, j);
  const Grid out2 = fast(mp2, turn(centre_of(g) - Eigen::Vector2d(1.5, 1.2)));
  EXPECT_LE(relative_l1(out2, out) - 1.0, 1e-6);
  EXPECT_GE(relative_l1(out2, out) - 1.0, -1e-6);
}

TEST(PotentialUrgency, SkipThresholdZeroesLowBelief) {
  const GridGeometry g = kWindow.with_cells(40, 40).with_resolution(0.1);
  Grid mp(g, kPrior);
  for (int i = 0; i < 40; ++i) mp(i, 20) = 1e-4f;
  UrgencyParams p;
  p.skip_threshold = 1e-3;
  const UniformBSpline tr = line(centre_of(g), {0, 0.5});
  const Grid out = fast(mp, tr, p), ref = reference(mp, tr, p);
  for (int i = 0; i < 40; ++i) {
    EXPECT_EQ(out(i, 20), 0.0f);
    EXPECT_EQ(ref(i, 20), 0.0f);
  }
  EXPECT_GT(out(20, 21), 0.0f);
}

TEST(PotentialUrgency, TranslationInvariant) {
  const GridGeometry g = kWindow.with_cells(77, 53).with_resolution(0.1).with_origin(-3.0, 2.0);
  GridGeometry moved = g;
  const Eigen::Vector2d shift(123.4, -56.7);
  moved.origin_x += shift.x();
  moved.origin_y += shift.y();
  const Grid mp = patchy(g, 6, 5u);
  Grid mp_moved(moved);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) mp_moved(i, j) = mp(i, j);
  const Eigen::Vector2d c = centre_of(g);
  const Grid a = fast(mp, turn(c));
  const Grid b = fast(mp_moved, turn(c + shift));
  EXPECT_LE(relative_l1(b, a), 1e-6);
  EXPECT_LE(max_abs_diff(a, b), 1e-6 * max_abs(a));
  EXPECT_GT(l1(a), 0.0);
}

TEST(PotentialUrgency, OneAndTwoThreadsBitIdentical) {
  const GridGeometry g = kWindow.with_cells(150, 131).with_resolution(0.1);
  const Grid mp = patchy(g, 9, 2u);
  const UniformBSpline tr = turn(centre_of(g) - Eigen::Vector2d(1.5, 1.2));
  Grid one(g), two(g);
  test::with_threads(1, [&] { one = fast(mp, tr); });
  test::with_threads(2, [&] { two = fast(mp, tr); });
  EXPECT_TRUE(identical(one, two));
  EXPECT_GT(l1(one), 0.0);
}

TEST(PotentialUrgency, InPlaceEqualsOutOfPlace) {
  const GridGeometry g = kWindow.with_cells(45, 38).with_resolution(0.1);
  Grid mp = patchy(g, 3, 9u);
  const UniformBSpline tr = line(centre_of(g), {1.0, 1.0});
  const Grid expected = fast(mp, tr), expected_ref = reference(mp, tr);
  Grid in_place = mp;
  PotentialUrgency ws;
  potential_urgency(in_place.view(), tr, {}, in_place.view(), ws);
  EXPECT_TRUE(identical(in_place, expected));
  Grid in_place_ref = mp;
  potential_urgency_reference(in_place_ref.view(), tr, {}, in_place_ref.view());
  EXPECT_TRUE(identical(in_place_ref, expected_ref));
}

TEST(PotentialUrgency, DiscountLowersUrgencyAndMatchesReference) {
  const GridGeometry g = kWindow.with_cells(60, 60).with_resolution(0.1);
  const Grid mp(g, kPrior);
  const UniformBSpline tr = line(centre_of(g), {2, 0});
  UrgencyParams p;
  p.discount_time = 1.0;
  const Grid plain = fast(mp, tr), discounted = fast(mp, tr, p);
  EXPECT_LT(l1(discounted), 0.9 * l1(plain));
  EXPECT_LE(relative_l1(discounted, reference(mp, tr, p)), 1e-5);
  // A shorter horizon integrates less.
  p = UrgencyParams{};
  p.horizon_s = 1.0;
  EXPECT_LT(l1(fast(mp, tr, p)), l1(plain));
}

// The workspace keeps state between calls (the node table, the trajectory
// samples, per-row buffers that grow): one workspace fed a sequence of
// trajectories (node counts 24 ↔ 68), grids that grow and shrink, explicit
// node counts and a discount gives the bits of a fresh workspace per call.
TEST(PotentialUrgency, ReusedWorkspaceMatchesAFreshOne) {
  struct Call {
    int n;            // grid side
    int scene;        // index into scenes()
    int nodes;        // UrgencyParams::nodes (0: automatic)
    double discount;  // UrgencyParams::discount_time
  };
  const Call calls[] = {{40, 2, 0, 0.0},  {90, 0, 0, 0.0}, {40, 1, 0, 0.0}, {90, 2, 0, 0.0},
                        {23, 0, 11, 0.0}, {90, 1, 0, 1.5}, {40, 3, 0, 0.0}, {40, 0, 0, 0.0}};
  struct Case {
    std::string name;
    Grid mp, ref;
    UniformBSpline trajectory;
    UrgencyParams params;
  };
  std::vector<Case> cases;
  unsigned seed = 50;
  for (const Call& c : calls) {
    const GridGeometry g = kWindow.with_cells(c.n, c.n).with_resolution(0.1);
    const Scene s = scenes(centre_of(g))[static_cast<std::size_t>(c.scene)];
    UrgencyParams p;
    p.nodes = c.nodes;
    p.discount_time = c.discount;
    Grid mp = patchy(g, 5, ++seed);
    Grid ref = reference(mp, s.trajectory, p);
    cases.push_back({std::to_string(c.n) + "² " + s.name + " nodes " + std::to_string(c.nodes) +
                         " discount " + std::to_string(c.discount),
                     std::move(mp), std::move(ref), s.trajectory, p});
  }
  test::for_each_target([&](const std::string&) {
    for (const int threads : {1, 2}) {
      test::with_threads(threads, [&] {
        PotentialUrgency reused;
        for (const Case& c : cases) {
          SCOPED_TRACE(c.name + ", " + std::to_string(threads) + " threads");
          Grid out(c.mp.geometry(), -1.0f);
          potential_urgency(c.mp.view(), c.trajectory, c.params, out.view(), reused);
          EXPECT_TRUE(identical(out, fast(c.mp, c.trajectory, c.params)));
          EXPECT_LE(relative_l1(out, c.ref), 1e-5);
        }
      });
    }
  });
}

TEST(PotentialUrgency, RepeatedCallsDoNotAllocate) {
  const GridGeometry g = kWindow.with_cells(120, 100).with_resolution(0.1);
  const Grid mp = patchy(g, 8, 4u);
  const UniformBSpline tr = turn(centre_of(g));
  Grid out(g);
  PotentialUrgency ws;
  potential_urgency(mp.view(), tr, {}, out.view(), ws);
  const long before = test::allocation_count();
  for (int k = 0; k < 3; ++k) potential_urgency(mp.view(), tr, {}, out.view(), ws);
  EXPECT_EQ(test::allocation_count() - before, 0);
}

TEST(PotentialUrgency, StatsCountTheWork) {
  const GridGeometry g = kWindow.with_cells(400, 400).with_resolution(0.1);
  const Grid mp(g, kPrior);
  Grid out(g);
  PotentialUrgency ws;
  potential_urgency(mp.view(), line(centre_of(g), {2, 0}), {}, out.view(), ws);
  const PotentialUrgencyStats& st = ws.stats();
  EXPECT_EQ(st.cells, 160000);
  EXPECT_EQ(st.nodes, static_cast<int>(ws.nodes().size()));
  EXPECT_GT(st.cells_evaluated, 0);
  EXPECT_LT(st.cells_evaluated, st.cells);
  EXPECT_GT(st.skipped_fraction(), 0.5);
  EXPECT_LT(st.skipped_fraction(), 1.0);
  // Cells never reached are exactly 0, the others positive.
  std::int64_t positive = 0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) positive += out(i, j) > 0;
  EXPECT_LE(positive, st.cells_evaluated);
  EXPECT_GE(positive, st.cells_evaluated * 9 / 10);
}

// ---------------------------------------------------------------- bad inputs
TEST(PotentialUrgency, BadInputsThrowNamingTheField) {
  const GridGeometry g = kWindow.with_cells(20, 20).with_resolution(0.1);
  const Grid mp(g, kPrior);
  const UniformBSpline tr = line(centre_of(g), {1, 0});
  PotentialUrgency ws;
  const auto all = [&](ConstGridView m, const UniformBSpline& t, const UrgencyParams& p, GridView o,
                       const std::string& field) {
    expect_throws_naming([&] { potential_urgency(m, t, p, o, ws); }, field);
    expect_throws_naming([&] { potential_urgency_reference(m, t, p, o); }, field);
    expect_throws_naming([&] { potential_urgency_adaptive(m, t, p, o); }, field);
  };
  Grid out(g);
  UrgencyParams p;
  p.sigma_v = -1;
  all(mp.view(), tr, p, out.view(), "sigma_v");
  // T = min(horizon_s, duration) <= t_min.
  p = UrgencyParams{};
  p.t_min = 3.5;
  p.horizon_s = 4.0;
  all(mp.view(), tr, p, out.view(), "t_min");
  all(mp.view(), UniformBSpline(), {}, out.view(), "trajectory");
  // Empty and mismatched grids.
  const Grid empty(kWindow.with_cells(0, 0).with_resolution(0.1));
  Grid empty_out(kWindow.with_cells(0, 0).with_resolution(0.1));
  all(empty.view(), tr, {}, empty_out.view(), "potential_belief");
  Grid other(kWindow.with_cells(21, 20).with_resolution(0.1));
  all(mp.view(), tr, {}, other.view(), "out");
  // Negative, NaN and infinite M_p name the cell; `out` stays untouched.
  for (float v :
       {-0.1f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    Grid bad = mp;
    bad(17, 5) = v;
    Grid o(g, 7.0f);
    all(bad.view(), tr, {}, o.view(), "potential_belief(17, 5)");
    EXPECT_EQ(o(0, 0), 7.0f);
    EXPECT_EQ(o(10, 10), 7.0f);
  }
  // NaN control points are rejected when the trajectory is built.
  std::vector<Eigen::Vector3d> q(6, Eigen::Vector3d::Zero());
  q[3].x() = std::numeric_limits<double>::quiet_NaN();
  expect_throws_naming([&] { UniformBSpline(q, 0.2); }, "control_points[3]");
  // The adaptive options.
  AdaptiveQuadratureOptions o;
  o.rtol = 0;
  expect_throws_naming([&] { potential_urgency_adaptive(mp.view(), tr, {}, out.view(), o); },
                       "rtol");
  expect_throws_naming([&] { potential_urgency_integral_adaptive(std::nan(""), 0, tr, {}); }, "x");
}

// Not a check: prints the error against the adaptive reference for a range
// of node counts (how kGradingStep in potential_urgency.cc was chosen).
TEST(PotentialUrgency, DISABLED_NodeConvergenceTable) {
  for (double res : {0.25, 0.1}) {
    const int n = res > 0.2 ? 48 : 64;
    const GridGeometry g = kWindow.with_cells(n, n).with_resolution(res);
    const Grid mp(g, kPrior);
    auto cases = scenes(centre_of(g));
    cases.push_back({"line 5 m/s", line(centre_of(g) - Eigen::Vector2d(4.0, 3.0), {4.0, 3.0})});
    for (const Scene& s : cases) {
      const Grid ref = adaptive(mp, s.trajectory);
      UrgencyNodes automatic;
      urgency_nodes(s.trajectory, {}, automatic);
      std::printf("%-16s res %.2f auto %3zu nodes:", s.name.c_str(), res, automatic.size());
      for (int nodes : {16, 24, 32, 40, 48, 56, 64, 80, 96, 128}) {
        UrgencyParams p;
        p.nodes = nodes;
        std::printf("  %d:%.2e", nodes, relative_l1(fast(mp, s.trajectory, p), ref));
      }
      std::printf("  auto:%.2e\n", relative_l1(fast(mp, s.trajectory), ref));
    }
  }
}

}  // namespace
}  // namespace spot

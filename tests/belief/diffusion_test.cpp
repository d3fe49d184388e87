// Tests for the Gaussian diffusion of the potential belief (docs/model.md B1,
// B2): the fast kernel on every SIMD target against the double-precision
// reference, the reference against a brute-force 2-D convolution, and the
// model's properties (constant field, mass, semigroup, flips, σ → 0, threads,
// no allocation after warm-up).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "spot/belief.hpp"
#include "spot/error.hpp"
#include "tests/common/allocation_counter.hpp"
#include "tests/common/targets.hpp"

namespace spot {
namespace {

// Tolerance of the fast kernel against the reference (include/spot/belief.hpp).
constexpr double kTolerance = 1e-5;

Grid random_grid(int nx, int ny, unsigned seed, float lo = 0.0f, float hi = 1.0f) {
  GridGeometry g;
  g.nx = nx;
  g.ny = ny;
  g.resolution = 0.1;
  Grid grid(g);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(lo, hi);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) grid(i, j) = u(rng);
  return grid;
}

double max_abs_diff(const Grid& a, const Grid& b) {
  double m = 0.0;
  for (int j = 0; j < a.ny(); ++j)
    for (int i = 0; i < a.nx(); ++i) m = std::max(m, std::abs(double(a(i, j)) - b(i, j)));
  return m;
}

Grid reference(const Grid& in, double sigma, float border, double trunc = 4.0) {
  Grid out(in.geometry());
  diffuse_reference(in.view(), out.view(), sigma, border, trunc);
  return out;
}

Grid fast(const Grid& in, double sigma, float border, double trunc = 4.0) {
  Grid out = in;
  GaussianDiffusion diffusion;
  diffusion.apply(out.view(), sigma, border, trunc);
  return out;
}

TEST(GaussianTaps, NormalisedSymmetricTruncated) {
  const std::vector<double> w = gaussian_taps(4.47, 4.0);
  ASSERT_EQ(w.size(), 2u * 18 + 1);  // R = ceil(4 · 4.47) = 18
  double sum = 0.0;
  for (std::size_t m = 0; m < w.size(); ++m) {
    sum += w[m];
    EXPECT_DOUBLE_EQ(w[m], w[w.size() - 1 - m]);
  }
  EXPECT_NEAR(sum, 1.0, 1e-15);
  EXPECT_EQ(gaussian_taps(0.0, 4.0), std::vector<double>{1.0});
}

// The reference is the exact truncated 2-D convolution with constant border.
TEST(DiffuseReference, EqualsBruteForce2DConvolution) {
  const Grid in = random_grid(13, 9, 1);
  const double sigma = 1.3;
  const float border = 0.2f;
  const Grid out = reference(in, sigma, border);
  const std::vector<double> w = gaussian_taps(sigma, 4.0);
  const int r = static_cast<int>(w.size() / 2);
  for (int j = 0; j < 9; ++j) {
    for (int i = 0; i < 13; ++i) {
      double acc = 0.0;
      for (int b = -r; b <= r; ++b)
        for (int a = -r; a <= r; ++a) {
          const bool inside = in.geometry().contains(i + a, j + b);
          acc += w[a + r] * w[b + r] * (inside ? in(i + a, j + b) : border);
        }
      ASSERT_NEAR(out(i, j), acc, 1e-7) << i << "," << j;
    }
  }
}

TEST(Diffuse, MatchesReferenceOnEveryTargetAndSize) {
  const int sizes[][2] = {{0, 0},   {0, 5},   {1, 1},  {1, 7},   {7, 1},    {15, 3},
                          {16, 16}, {17, 17}, {33, 5}, {255, 4}, {257, 19}, {300, 41}};
  const double sigmas[] = {0.0, 0.3, 1.0, 4.47, 9.5};
  test::for_each_target([&](const std::string&) {
    unsigned seed = 7;
    for (const auto& s : sizes) {
      for (double sigma : sigmas) {
        const Grid in = random_grid(s[0], s[1], ++seed);
        const double err = max_abs_diff(fast(in, sigma, 0.2f), reference(in, sigma, 0.2f));
        ASSERT_LE(err, kTolerance) << s[0] << "x" << s[1] << " sigma " << sigma;
      }
    }
  });
}

TEST(Diffuse, WorksOnUnpaddedCallerViews) {
  // A caller's view with stride == nx (no padding): the kernel must not write
  // past each row's nx cells.
  const int nx = 37, ny = 23;
  std::vector<float> buffer(static_cast<std::size_t>(nx) * ny + 5, -7.0f);
  GridGeometry g;
  g.nx = nx;
  g.ny = ny;
  GridView view(buffer.data(), nx, g);
  const Grid in = random_grid(nx, ny, 3);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) view(i, j) = in(i, j);
  // σ = 2.5 (a radius only the generic tap loop handles) and 4.47 (R = 18,
  // the unrolled one).
  for (const double sigma : {2.5, 4.47}) {
    const Grid ref = reference(in, sigma, 0.2f);
    test::for_each_target([&](const std::string&) {
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) view(i, j) = in(i, j);
      GaussianDiffusion diffusion;
      diffusion.apply(view, sigma, 0.2f);
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) ASSERT_NEAR(view(i, j), ref(i, j), kTolerance) << sigma;
      for (int k = nx * ny; k < nx * ny + 5; ++k) ASSERT_EQ(buffer[k], -7.0f);
    });
  }
}

TEST(Diffuse, WorksOnAlignedSubWindowViews) {
  // A window of a larger grid (aligned rows, stride of the parent, width not
  // a multiple of 16): the cells of the parent outside the window, which the
  // kernel may read as row padding, must not be written.
  const int nx = 37, ny = 23;
  test::for_each_target([&](const std::string&) {
    Grid parent = random_grid(64, 30, 11);
    const Grid before = parent;
    GridGeometry g;
    g.nx = nx;
    g.ny = ny;
    GridView view(parent.data(), parent.stride(), g);
    Grid in(g);
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) in(i, j) = view(i, j);
    GaussianDiffusion diffusion;
    diffusion.apply(view, 4.47, 0.2f);
    const Grid ref = reference(in, 4.47, 0.2f);
    for (int j = 0; j < parent.ny(); ++j) {
      for (int i = 0; i < parent.nx(); ++i) {
        if (i < nx && j < ny) {
          ASSERT_NEAR(parent(i, j), ref(i, j), kTolerance) << i << "," << j;
        } else {
          ASSERT_EQ(parent(i, j), before(i, j)) << i << "," << j;
        }
      }
    }
  });
}

TEST(Diffuse, ConstantPriorFieldStaysConstant) {
  test::for_each_target([&](const std::string&) {
    Grid field(random_grid(123, 77, 1).geometry(), 0.2f);
    GaussianDiffusion diffusion;
    for (int step = 0; step < 5; ++step) diffusion.apply(field.view(), 4.47, 0.2f);
    for (int j = 0; j < field.ny(); ++j)
      for (int i = 0; i < field.nx(); ++i) ASSERT_NEAR(field(i, j), 0.2f, 1e-6);
  });
}

TEST(Diffuse, ConservesMassAwayFromTheBorder) {
  test::for_each_target([&](const std::string&) {
    GridGeometry g;
    g.nx = 120;
    g.ny = 100;
    Grid field(g, 0.0f);
    for (int j = 45; j < 55; ++j)
      for (int i = 55; i < 65; ++i) field(i, j) = 1.0f;  // 100 cells of mass 1
    GaussianDiffusion diffusion;
    diffusion.apply(field.view(), 4.47, 0.0f);
    double mass = 0.0;
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) mass += field(i, j);
    EXPECT_NEAR(mass, 100.0, 100.0 * 1e-5);
  });
}

// Semigroup: diffusing by Δt₁ then Δt₂ equals diffusing by Δt₁ + Δt₂ (B1),
// up to the truncation of the kernels. It holds away from the border: near
// it, the constant extension of the intermediate field is P_prior, not the
// diffused outside. Compared on cells farther than R₁ + R₂ from the border.
TEST(Diffuse, SemigroupInTime) {
  BeliefParams params;
  const Grid in = random_grid(200, 170, 11);
  const double res = 0.1;
  const double s1 = diffusion_sigma_cells(params, 0.1, res);
  const double s2 = diffusion_sigma_cells(params, 0.2, res);
  const double s12 = diffusion_sigma_cells(params, 0.3, res);
  ASSERT_NEAR(s12 * s12, s1 * s1 + s2 * s2, 1e-9);
  for (double trunc : {4.0, 6.0}) {
    const Grid two = fast(fast(in, s1, 0.2f, trunc), s2, 0.2f, trunc);
    const Grid one = fast(in, s12, 0.2f, trunc);
    const int margin = static_cast<int>(std::ceil(trunc * s1) + std::ceil(trunc * s2));
    double err = 0.0;
    for (int j = margin; j < in.ny() - margin; ++j)
      for (int i = margin; i < in.nx() - margin; ++i)
        err = std::max(err, std::abs(double(two(i, j)) - one(i, j)));
    // A 4σ cut drops e^{-8} ≈ 3e-4 of each kernel's mass (renormalised), a 6σ
    // cut e^{-18}; sampled Gaussians compose exactly only in the continuum.
    EXPECT_LE(err, trunc == 4.0 ? 1e-4 : 1e-5) << "cut at " << trunc << " sigma";
  }
}

TEST(Diffuse, CommutesWithGridFlips) {
  test::for_each_target([&](const std::string&) {
    const Grid in = random_grid(61, 45, 5);
    Grid flipped_x(in.geometry()), flipped_y(in.geometry());
    for (int j = 0; j < 45; ++j)
      for (int i = 0; i < 61; ++i) {
        flipped_x(60 - i, j) = in(i, j);
        flipped_y(i, 44 - j) = in(i, j);
      }
    const Grid a = fast(in, 3.3, 0.2f), bx = fast(flipped_x, 3.3, 0.2f),
               by = fast(flipped_y, 3.3, 0.2f);
    for (int j = 0; j < 45; ++j)
      for (int i = 0; i < 61; ++i) {
        ASSERT_NEAR(bx(60 - i, j), a(i, j), 1e-6);
        ASSERT_NEAR(by(i, 44 - j), a(i, j), 1e-6);
      }
  });
}

TEST(Diffuse, SigmaToZeroIsTheIdentity) {
  const Grid in = random_grid(40, 30, 9);
  EXPECT_EQ(max_abs_diff(fast(in, 0.0, 0.2f), in), 0.0);
  EXPECT_LE(max_abs_diff(fast(in, 1e-4, 0.2f), in), 1e-7);
  EXPECT_LE(max_abs_diff(fast(in, 0.05, 0.2f), in), 1e-6);
  EXPECT_LE(max_abs_diff(reference(in, 1e-4, 0.2f), in), 1e-7);
}

TEST(Diffuse, BitIdenticalForOneAndTwoThreads) {
  const Grid in = random_grid(400, 300, 21);
  Grid one, two;
  test::with_threads(1, [&] { one = fast(in, 4.47, 0.2f); });
  test::with_threads(2, [&] { two = fast(in, 4.47, 0.2f); });
  for (int j = 0; j < 300; ++j)
    for (int i = 0; i < 400; ++i) ASSERT_EQ(one(i, j), two(i, j)) << i << "," << j;
}

// The rows are split between the threads (each reads R rows of its
// neighbours' parts, which they overwrite only once it is done with them):
// teams of 1, 2 and 3 threads, a call from
// inside a caller's parallel region (a team of one while two threads are
// available) and parts shorter than the kernel radius (20 rows over three
// threads, R = 18: the halo reaches past the neighbour into the border)
// all give the same bits, which match the reference.
TEST(Diffuse, BitIdenticalForAnyTeamAndRowSplit) {
  for (const auto& [nx, ny] : {std::pair{400, 300}, std::pair{1000, 20}, std::pair{300, 61}}) {
    const Grid in = random_grid(nx, ny, 23);
    Grid one, two, three, nested;
    test::with_threads(1, [&] { one = fast(in, 4.47, 0.2f); });
    test::with_threads(2, [&] { two = fast(in, 4.47, 0.2f); });
    test::with_threads(3, [&] { three = fast(in, 4.47, 0.2f); });
    test::with_threads(2, [&] {
#pragma omp parallel num_threads(2)
      {
#pragma omp single
        nested = fast(in, 4.47, 0.2f);
      }
    });
    EXPECT_LE(max_abs_diff(one, reference(in, 4.47, 0.2f)), kTolerance) << nx << "x" << ny;
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        ASSERT_EQ(one(i, j), two(i, j)) << nx << "x" << ny << " at " << i << "," << j;
        ASSERT_EQ(one(i, j), three(i, j)) << nx << "x" << ny << " at " << i << "," << j;
        ASSERT_EQ(one(i, j), nested(i, j)) << nx << "x" << ny << " at " << i << "," << j;
      }
    }
  }
}

// More threads than cores: threads are descheduled mid-call, so a thread
// reaches the rows its neighbours read while they are still reading them and
// must wait for them. Repeated calls, each bit-identical to one thread.
TEST(Diffuse, OversubscribedTeamsWaitForTheirNeighbours) {
  for (const auto& [nx, ny] : {std::pair{300, 61}, std::pair{1000, 20}, std::pair{200, 160}}) {
    const Grid in = random_grid(nx, ny, 31);
    Grid expected;
    test::with_threads(1, [&] { expected = fast(in, 4.47, 0.2f); });
    for (int threads : {4, 5, 7}) {
      GaussianDiffusion diffusion;
      for (int call = 0; call < 20; ++call) {
        Grid out = in;
        test::with_threads(threads, [&] { diffusion.apply(out.view(), 4.47, 0.2f); });
        for (int j = 0; j < ny; ++j) {
          for (int i = 0; i < nx; ++i) {
            ASSERT_EQ(out(i, j), expected(i, j))
                << nx << "x" << ny << ", " << threads << " threads, call " << call << " at " << i
                << "," << j;
          }
        }
      }
    }
  }
}

// One object serves calls with different team sizes (its buffers are sized
// for the largest team it may see).
TEST(Diffuse, OneObjectAcrossTeamSizes) {
  const Grid in = random_grid(400, 200, 29);
  Grid expected;
  test::with_threads(1, [&] { expected = fast(in, 4.47, 0.2f); });
  GaussianDiffusion diffusion(400, 200, 4.47);
  for (int threads : {2, 3, 1, 2}) {
    Grid out = in;
    test::with_threads(threads, [&] { diffusion.apply(out.view(), 4.47, 0.2f); });
    for (int j = 0; j < 200; ++j)
      for (int i = 0; i < 400; ++i)
        ASSERT_EQ(out(i, j), expected(i, j)) << threads << ": " << i << "," << j;
  }
}

// The object keeps state between calls (the taps of the last σ, buffers
// that grow): one object fed a sequence of σ, truncations and grid sizes
// gives the bits of a fresh object per call, and the reference within the
// tolerance. The sequence holds σ of equal radius (elapsed 0.100 s, then
// 0.095 s: σ = 4.47 and 4.36 cells, R = 18 both), σ and truncation changed
// together at equal radius (the taps depend on σ and R only), a grid that
// grows and shrinks again, and σ = 0 between.
TEST(Diffuse, ReusedObjectMatchesAFreshOne) {
  BeliefParams params;
  const double res = 0.1;
  const double s100 = diffusion_sigma_cells(params, 0.100, res);
  const double s095 = diffusion_sigma_cells(params, 0.095, res);
  ASSERT_EQ(gaussian_taps(s100, 4.0).size(), gaussian_taps(s095, 4.0).size());
  ASSERT_NE(s100, s095);
  // truncation 4.0 at σ = 4.5 and 4.5 at σ = 4.0: R = 18 both.
  ASSERT_EQ(gaussian_taps(4.5, 4.0).size(), gaussian_taps(4.0, 4.5).size());
  struct Call {
    int nx, ny;
    double sigma, truncation;
  };
  const Call calls[] = {{120, 90, s100, 4.0}, {120, 90, s095, 4.0}, {120, 90, s100, 4.0},
                        {120, 90, 4.5, 4.0},  {120, 90, 4.0, 4.5},  {300, 170, s095, 4.0},
                        {40, 33, s100, 4.0},  {40, 33, 0.0, 4.0},   {40, 33, s095, 4.0},
                        {333, 201, 9.5, 4.0}, {120, 90, s100, 4.0}};
  // A step edge and a spike on random values: any change of the taps shows.
  std::vector<Grid> inputs, references;
  unsigned seed = 40;
  for (const Call& c : calls) {
    Grid in = random_grid(c.nx, c.ny, ++seed);
    for (int j = 0; j < c.ny; ++j)
      for (int i = 0; i < c.nx / 2; ++i) in(i, j) = 0.0f;
    in(c.nx / 4, c.ny / 2) = 1.0f;
    references.push_back(reference(in, c.sigma, 0.2f, c.truncation));
    inputs.push_back(std::move(in));
  }
  test::for_each_target([&](const std::string&) {
    for (const int threads : {1, 2}) {
      test::with_threads(threads, [&] {
        GaussianDiffusion reused;
        for (std::size_t k = 0; k < std::size(calls); ++k) {
          const Call& c = calls[k];
          SCOPED_TRACE(std::to_string(c.nx) + "x" + std::to_string(c.ny) + " sigma " +
                       std::to_string(c.sigma) + " truncation " + std::to_string(c.truncation) +
                       ", " + std::to_string(threads) + " threads");
          Grid out = inputs[k];
          reused.apply(out.view(), c.sigma, 0.2f, c.truncation);
          const Grid expected = fast(inputs[k], c.sigma, 0.2f, c.truncation);
          for (int j = 0; j < c.ny; ++j)
            for (int i = 0; i < c.nx; ++i) ASSERT_EQ(out(i, j), expected(i, j)) << i << "," << j;
          ASSERT_LE(max_abs_diff(out, references[k]), kTolerance);
        }
      });
    }
  });
}

TEST(Diffuse, StructuredFieldsOnEveryShapeAndSplit) {
  const std::pair<int, int> shapes[] = {{17, 40}, {47, 33}, {15, 300}, {500, 9}};
  const auto make = [](int nx, int ny, auto value) {
    Grid g = random_grid(nx, ny, 1);
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) g(i, j) = value(i, j) ? 1.0f : 0.0f;
    return g;
  };
  for (const auto& shape : shapes) {
    // Plain copies, not structured bindings: clang 14 (the tsan preset)
    // cannot capture a structured binding in a lambda.
    const int nx = shape.first, ny = shape.second;
    const int bx = std::max(1, nx / 3), by = std::max(1, ny / 3);
    const std::pair<const char*, Grid> fields[] = {
        {"block at the bottom",
         make(nx, ny, [&](int i, int j) { return j < by && i >= bx && i < 2 * bx; })},
        {"block at the top",
         make(nx, ny, [&](int i, int j) { return j >= ny - by && i >= bx && i < 2 * bx; })},
        {"block at the left",
         make(nx, ny, [&](int i, int j) { return i < bx && j >= by && j < 2 * by; })},
        {"block at the right",
         make(nx, ny, [&](int i, int j) { return i >= nx - bx && j >= by && j < 2 * by; })},
        {"checkerboard", make(nx, ny, [](int i, int j) { return (i + j) % 2 == 0; })},
        {"single hot cell", make(nx, ny, [&](int i, int j) { return i == nx - 1 && j == ny / 2; })},
        {"single cold cell", make(nx, ny, [&](int i, int j) { return !(i == 0 && j == ny - 1); })},
    };
    for (const auto& field : fields) {
      const char* const name = field.first;
      const Grid& in = field.second;
      const Grid ref = reference(in, 4.47, 0.2f);
      test::for_each_target([&](const std::string&) {
        for (const int threads : {1, 2, 3}) {
          SCOPED_TRACE(std::to_string(nx) + "x" + std::to_string(ny) + " " + name + ", " +
                       std::to_string(threads) + " threads");
          Grid out;
          test::with_threads(threads, [&] { out = fast(in, 4.47, 0.2f); });
          ASSERT_LE(max_abs_diff(out, ref), kTolerance);
        }
      });
    }
  }
}

TEST(Diffuse, NoAllocationAfterTheFirstCall) {
  Grid field = random_grid(400, 400, 2);
  GaussianDiffusion diffusion;
  diffusion.apply(field.view(), 4.47, 0.2f);
  const long before = test::allocation_count();
  for (int k = 0; k < 3; ++k) diffusion.apply(field.view(), 4.47, 0.2f);
  EXPECT_EQ(test::allocation_count() - before, 0);
}

TEST(Diffuse, PredictUsesSigmaVTimesDt) {
  BeliefParams params;  // σ_v = 2, Δt = 0.1 → σ = √0.2 m = 4.47 cells at 0.1 m
  EXPECT_NEAR(diffusion_sigma_cells(params, params.dt, 0.1), std::sqrt(0.2) / 0.1, 1e-12);
  Grid a = random_grid(50, 40, 4), b = a;
  GaussianDiffusion diffusion;
  predict_potential_belief(a.view(), params, 0.1, diffusion);
  diffusion.apply(b.view(), std::sqrt(0.2) / 0.1, params.prior);
  EXPECT_EQ(max_abs_diff(a, b), 0.0);
}

TEST(Diffuse, BadInputsNameTheField) {
  Grid field = random_grid(10, 10, 1);
  GaussianDiffusion diffusion;
  auto message = [&](auto&& fn) {
    try {
      fn();
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EXPECT_NE(message([&] { diffusion.apply(field.view(), -1.0, 0.2f); }).find("sigma_cells"),
            std::string::npos);
  EXPECT_NE(message([&] { diffusion.apply(field.view(), NAN, 0.2f); }).find("sigma_cells"),
            std::string::npos);
  EXPECT_NE(message([&] { diffusion.apply(field.view(), 1.0, NAN); }).find("border"),
            std::string::npos);
  EXPECT_NE(message([&] { diffusion.apply(field.view(), 1e9, 0.2f); }).find("sigma_cells"),
            std::string::npos);
  Grid other = random_grid(11, 10, 1);
  EXPECT_NE(message([&] { diffuse_reference(field.view(), other.view(), 1.0, 0.2f); }).find("out"),
            std::string::npos);
  BeliefParams params;
  params.sigma_v = -2.0;
  EXPECT_NE(message([&] {
              predict_potential_belief(field.view(), params, 0.1, diffusion);
            }).find("BeliefParams.sigma_v"),
            std::string::npos);
  params = BeliefParams{};
  EXPECT_NE(message([&] {
              predict_potential_belief(field.view(), params, -0.1, diffusion);
            }).find("elapsed_s"),
            std::string::npos);
}

TEST(ClearOccupied, ZeroesOccupiedCellsOnly) {
  Grid mp = random_grid(20, 10, 1, 0.1f, 0.9f);
  Grid occ(mp.geometry(), 0.0f);
  occ(3, 4) = 0.9f;
  occ(5, 5) = 0.49f;
  occ(7, 2) = 0.5f;  // exactly occupied_threshold: occupied (B3: occupancy >= threshold)
  occ(8, 2) = std::nextafter(0.5f, 0.0f);
  const Grid before = mp;
  BeliefParams params;
  ASSERT_EQ(params.occupied_threshold, 0.5);
  clear_occupied(mp.view(), occ.view(), params);
  EXPECT_EQ(mp(3, 4), 0.0f);
  EXPECT_EQ(mp(5, 5), before(5, 5));
  EXPECT_EQ(mp(7, 2), 0.0f);
  EXPECT_EQ(mp(8, 2), before(8, 2));
  params.zero_occupied = false;
  Grid mp2 = before;
  clear_occupied(mp2.view(), occ.view(), params);
  EXPECT_EQ(mp2(3, 4), before(3, 4));
}

}  // namespace
}  // namespace spot

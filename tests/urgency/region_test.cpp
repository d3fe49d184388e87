// Tests for the disk sums (R1) and contour gradients (R2) of spot/region.hpp:
// every SIMD target against the scalar references, analytic values for
// constant, linear and Gaussian fields, gradients against central finite
// differences of the disk value, disks leaving the window, continuity across
// cell boundaries, degenerate and bad inputs, thread-count independence, no
// allocation in steady state.
#include "spot/region.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <thread>
#include <string>
#include <vector>

#include "kernels/urgency/region_internal.hpp"
#include "spot/error.hpp"
#include "tests/common/allocation_counter.hpp"
#include "tests/common/targets.hpp"
#include "tests/common/test_geometry.hpp"

namespace spot {
namespace {

constexpr double kPi = std::numbers::pi;
using Centre = std::array<double, 2>;
using Field = std::function<double(double, double)>;

// The window most tests here use; a test names what it changes.
const test::Geometry kWindow = test::geometry().with_origin(-20.0, -20.0);

// Cell values f(cell centre).
Grid sample(const GridGeometry& g, const Field& f) {
  Grid grid(g);
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      grid(i, j) = static_cast<float>(f(g.cell_centre_x(i), g.cell_centre_y(j)));
    }
  }
  return grid;
}

Field gaussian(double mx, double my, double sigma, double amplitude = 1.0) {
  return [=](double x, double y) {
    const double dx = x - mx, dy = y - my;
    return amplitude * std::exp(-(dx * dx + dy * dy) / (2.0 * sigma * sigma));
  };
}

// Independent scalar oracle of (R1): bands of height res/m, each replaced by
// the rectangle [cx ± A/(2η)] × η of its area A inside the disk (η its height
// inside the disk's y-range), row integrals of the piecewise-constant field.
double band_rule_oracle(ConstGridView u, double cx, double cy, double r) {
  const GridGeometry& g = u.geometry();
  DiskParams p;
  p.radius = r;
  const int m = disk_bands_per_row(p, g.resolution);
  auto big_h = [r](double t) {  // ∫_0^t sqrt(r² − s²) ds
    const double h = std::sqrt(std::max((r - t) * (r + t), 0.0));
    return 0.5 * (t * h + r * r * std::atan2(t, h));
  };
  const double res = g.resolution, delta = res / m, q = (cx - g.origin_x) / res;
  double sum = 0.0;
  for (long b = 0; b < static_cast<long>(g.ny) * m; ++b) {
    const double t0 = std::clamp((g.origin_y - cy) + b * delta, -r, r);
    const double t1 = std::clamp((g.origin_y - cy) + (b + 1) * delta, -r, r);
    const double eta = t1 - t0;
    if (!(eta > 0.0)) continue;
    const double hbar = 2.0 * (big_h(t1) - big_h(t0)) / (2.0 * eta * res);
    const int j = static_cast<int>(b / m);
    double row = 0.0;
    for (int i = 0; i < g.nx; ++i) {
      const double lo = std::max(q - hbar, static_cast<double>(i));
      const double hi = std::min(q + hbar, static_cast<double>(i + 1));
      if (hi > lo) row += (hi - lo) * u(i, j);
    }
    sum += eta * res * row;
  }
  return sum;
}

// Σ over the bands of |disk ∩ band Δ its rectangle|: (R1) differs from the
// exact integral of the piecewise-constant field by at most max|U| times this.
double band_rule_mismatch_area(const GridGeometry& g, double cy, double r) {
  DiskParams p;
  p.radius = r;
  const int m = disk_bands_per_row(p, g.resolution);
  const double delta = g.resolution / m;
  double sum = 0.0;
  for (long b = 0; b < static_cast<long>(g.ny) * m; ++b) {
    const double t0 = std::clamp((g.origin_y - cy) + b * delta, -r, r);
    const double t1 = std::clamp((g.origin_y - cy) + (b + 1) * delta, -r, r);
    if (!(t1 > t0)) continue;
    const double area =
        2.0 * (detail::circle_antiderivative(t1, r) - detail::circle_antiderivative(t0, r));
    const double hbar = area / (2.0 * (t1 - t0));
    const double common = detail::rect_disk_overlap(-hbar, hbar, t0, t1, r);
    sum += 2.0 * (area - common);
  }
  return sum;
}

// ∬_disk f for a continuous f, by composite Simpson in ρ × trapezoid in θ.
double disk_integral_continuous(const Field& f, double cx, double cy, double r) {
  const int n_rho = 400, n_theta = 360;
  double sum = 0.0;
  for (int a = 0; a <= n_rho; ++a) {
    const double rho = r * a / n_rho;
    const double w = (a == 0 || a == n_rho) ? 1.0 : (a % 2 ? 4.0 : 2.0);
    double ring = 0.0;
    for (int b = 0; b < n_theta; ++b) {
      const double th = 2.0 * kPi * b / n_theta;
      ring += f(cx + rho * std::cos(th), cy + rho * std::sin(th));
    }
    sum += w * rho * ring * (2.0 * kPi / n_theta);
  }
  return sum * (r / n_rho) / 3.0;
}

// ∮ f n ds for a continuous f (trapezoid, exponentially accurate): the exact
// gradient of ∬_disk f by the divergence theorem.
Centre contour_continuous(const Field& f, double cx, double cy, double r) {
  const int n = 4096;
  double gx = 0.0, gy = 0.0;
  for (int k = 0; k < n; ++k) {
    const double th = 2.0 * kPi * k / n;
    const double v = f(cx + r * std::cos(th), cy + r * std::sin(th));
    gx += v * std::cos(th);
    gy += v * std::sin(th);
  }
  return {gx * 2.0 * kPi * r / n, gy * 2.0 * kPi * r / n};
}

double contour_abs(const Field& f, double cx, double cy, double r) {
  const int n = 4096;
  double s = 0.0;
  for (int k = 0; k < n; ++k) {
    const double th = 2.0 * kPi * k / n;
    s += std::abs(f(cx + r * std::cos(th), cy + r * std::sin(th)));
  }
  return s * 2.0 * kPi * r / n;
}

double norm(const Centre& v) { return std::hypot(v[0], v[1]); }
Centre diff(const Centre& a, const Centre& b) { return {a[0] - b[0], a[1] - b[1]}; }

// Σ|U|·res² over the cells of the disk's bounding box (a scale for value
// tolerances that also works for fields of either sign).
double abs_mass(ConstGridView u, double cx, double cy, double r) {
  const GridGeometry& g = u.geometry();
  double sum = 0.0;
  for (int j = 0; j < g.ny; ++j) {
    if (std::abs(g.cell_centre_y(j) - cy) > r + g.resolution) continue;
    for (int i = 0; i < g.nx; ++i) {
      if (std::abs(g.cell_centre_x(i) - cx) > r + g.resolution) continue;
      sum += std::abs(u(i, j));
    }
  }
  return sum * g.resolution * g.resolution;
}

double max_abs(ConstGridView u) {
  double m = 0.0;
  for (int j = 0; j < u.ny(); ++j)
    for (int i = 0; i < u.nx(); ++i) m = std::max(m, std::abs(static_cast<double>(u(i, j))));
  return m;
}

// A smooth positive field with structure at several scales.
Field smooth_field() {
  return [](double x, double y) {
    return 0.3 + 0.02 * x - 0.01 * y + std::exp(-((x - 1) * (x - 1) + (y + 2) * (y + 2)) / 8.0) +
           0.5 * std::sin(0.7 * x) * std::cos(0.4 * y) + 0.6;
  };
}

// A rough field: uniform noise in [-1, 2] per cell.
Grid noise_grid(const GridGeometry& g, unsigned seed) {
  Grid grid(g);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> d(-1.0f, 2.0f);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) grid(i, j) = d(rng);
  return grid;
}

Centre central_difference(const DiskIntegrator& integ, double cx, double cy, double h) {
  return {(integ.disk_value(cx + h, cy) - integ.disk_value(cx - h, cy)) / (2 * h),
          (integ.disk_value(cx, cy + h) - integ.disk_value(cx, cy - h)) / (2 * h)};
}

template <typename F>
void expect_throw_naming(F&& f, const std::string& name) {
  try {
    f();
    ADD_FAILURE() << "no InvalidArgument thrown; expected one naming " << name;
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
  }
}

// --------------------------------------------------------------------------
// Parameters and bad inputs

TEST(DiskParams, DefaultsAndValidation) {
  const DiskParams p;
  EXPECT_EQ(p.radius, 6.0);
  EXPECT_EQ(p.contour_points, 0);
  EXPECT_NO_THROW(p.validate());
  for (double r : {0.0, -1.0, std::nan(""), static_cast<double>(INFINITY), 2e6}) {
    DiskParams q;
    q.radius = r;
    expect_throw_naming([&] { q.validate(); }, "DiskParams.radius");
  }
  for (int n : {-1, 1, 3, kMaxContourPoints + 1}) {
    DiskParams q;
    q.contour_points = n;
    expect_throw_naming([&] { q.validate(); }, "DiskParams.contour_points");
  }
  DiskParams q;
  q.contour_points = 4;
  EXPECT_NO_THROW(q.validate());
}

TEST(DiskParams, ContourPointCount) {
  DiskParams p;
  EXPECT_EQ(disk_contour_points(p, 0.1), 377);  // ceil(2π·60)
  p.radius = 0.01;
  EXPECT_EQ(disk_contour_points(p, 0.1), 16);  // the minimum
  p.contour_points = 100;
  EXPECT_EQ(disk_contour_points(p, 0.1), 100);
  expect_throw_naming([&] { disk_contour_points(p, 0.0); }, "resolution");
}

TEST(DiskIntegrator, BadInputsThrow) {
  DiskIntegrator integ;
  EXPECT_FALSE(integ.has_field());
  expect_throw_naming([&] { integ.disk_value(0, 0); }, "set_field");
  expect_throw_naming([&] { integ.contour_gradient(0, 0); }, "set_field");
  expect_throw_naming([&] { integ.set_params(DiskParams{}); }, "set_field");

  Grid empty(kWindow.with_cells(0, 5));
  expect_throw_naming([&] { integ.set_field(empty.cview()); }, "empty");
  Grid bad(kWindow.with_cells(8, 8), 1.0f);
  bad(3, 5) = std::nanf("");
  expect_throw_naming([&] { integ.set_field(bad.cview()); }, "finite");
  bad(3, 5) = INFINITY;
  expect_throw_naming([&] { integ.set_field(bad.cview()); }, "finite");
  EXPECT_FALSE(integ.has_field());
  Grid fine(kWindow.with_cells(8, 8).with_resolution(1e-5), 1.0f);
  expect_throw_naming([&] { integ.set_field(fine.cview()); }, "DiskParams.radius");
  DiskParams bad_params;
  bad_params.radius = -2;
  Grid ok(kWindow.with_cells(8, 8), 1.0f);
  expect_throw_naming([&] { integ.set_field(ok.cview(), bad_params); }, "DiskParams.radius");

  integ.set_field(ok.cview());
  EXPECT_TRUE(integ.has_field());
  const double nan = std::nan("");
  expect_throw_naming([&] { integ.disk_value(nan, 0); }, "cx");
  expect_throw_naming([&] { integ.disk_value(0, INFINITY); }, "cy");
  expect_throw_naming([&] { integ.contour_gradient(0, nan); }, "cy");
  std::vector<Centre> centres{{0, 0}, {nan, 1}};
  std::vector<double> values(2);
  std::vector<Centre> grads(2);
  expect_throw_naming([&] { integ.evaluate(centres, values, grads); }, "centres[1]");
  centres[1] = {1, 1};
  std::vector<double> short_values(1);
  expect_throw_naming([&] { integ.evaluate(centres, short_values, grads); }, "values");
  std::vector<Centre> long_grads(3);
  expect_throw_naming([&] { integ.evaluate(centres, values, long_grads); }, "gradients");
  expect_throw_naming([&] { integ.set_params(bad_params); }, "DiskParams.radius");

  expect_throw_naming([&] { disk_value_reference(ok.cview(), nan, 0, 1); }, "cx");
  expect_throw_naming([&] { disk_value_reference(ok.cview(), 0, 0, 0); }, "radius");
  expect_throw_naming([&] { disk_value_reference(empty.cview(), 0, 0, 1); }, "empty");
  expect_throw_naming([&] { contour_gradient_reference(ok.cview(), 0, nan, DiskParams{}); }, "cy");
  expect_throw_naming([&] { contour_gradient_reference(ok.cview(), 0, 0, bad_params); },
                      "DiskParams.radius");
}

TEST(DiskIntegrator, EmptyAndPartialOutputs) {
  const GridGeometry g = kWindow.with_cells(64, 48).with_resolution(0.1).with_origin(-3.2, -2.4);
  const Grid field = sample(g, smooth_field());
  DiskParams p;
  p.radius = 1.1;
  DiskIntegrator integ;
  integ.set_field(field.cview(), p);
  std::vector<Centre> none;
  EXPECT_NO_THROW(integ.evaluate(none, {}, {}));
  const std::vector<Centre> centres{{0.13, -0.4}, {1.0, 0.7}, {-2.9, 2.2}};
  std::vector<double> both_v(3), only_v(3);
  std::vector<Centre> both_g(3), only_g(3);
  integ.evaluate(centres, both_v, both_g);
  integ.evaluate(centres, only_v, {});
  integ.evaluate(centres, {}, only_g);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(both_v[k], only_v[k]);
    EXPECT_EQ(both_g[k], only_g[k]);
    EXPECT_EQ(both_v[k], integ.disk_value(centres[k][0], centres[k][1]));
    EXPECT_EQ(both_g[k], integ.contour_gradient(centres[k][0], centres[k][1]));
  }
}

// --------------------------------------------------------------------------
// Analytic values

// Constant field: (R1) is π r² U to rounding for any disk inside the window
// (the band areas are exact), including radii below one cell and centres on
// cell corners; (R2) is 0.
TEST(DiskRegion, ConstantFieldIsExact) {
  const GridGeometry g =
      kWindow.with_cells(300, 300).with_resolution(0.1).with_origin(-15.0, -15.0);
  const Grid field(g, 0.75f);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-3.0, 3.0);
  spot::test::for_each_target([&](const std::string&) {
    for (double r : {0.013, 0.05, 0.1, 0.27, 1.0, 3.3, 6.0}) {
      DiskParams p;
      p.radius = r;
      DiskIntegrator integ;
      integ.set_field(field.cview(), p);
      std::vector<Centre> centres{{0.0, 0.0}, {0.05, 0.05}, {0.1, -0.3}, {0.05, 0.0}};
      for (int k = 0; k < 12; ++k) centres.push_back({pos(rng), pos(rng)});
      for (const Centre& c : centres) {
        SCOPED_TRACE("r = " + std::to_string(r) + " c = " + std::to_string(c[0]) + ", " +
                     std::to_string(c[1]));
        const double exact = kPi * r * r * 0.75;
        EXPECT_NEAR(integ.disk_value(c[0], c[1]), exact, 1e-12 * exact + 1e-15);
        EXPECT_NEAR(disk_value_reference(field.cview(), c[0], c[1], r), exact, 1e-12 * exact);
        const Centre gr = integ.contour_gradient(c[0], c[1]);
        EXPECT_LE(norm(gr), 1e-5 * 2 * kPi * r * 0.75);
      }
    }
  });
}

// Linear field U = a + b·x + c·y: ∬_disk U = π r²(a + b cx + c cy) and
// ∇ = π r² (b, c). The bilinear field reproduces a linear field exactly and
// the trapezoidal rule integrates cos² exactly, so (R2) is exact up to float
// rounding (measured <= 6.8e-6 relative at r = 0.37 m, tolerance 3e-5);
// (R1) integrates the cell-sampled (piecewise-constant) field: measured
// relative error <= 1.8e-5 at r = 0.37 m, 1.3e-6 at 2 m; tolerance 4e-5.
TEST(DiskRegion, LinearFieldAnalytic) {
  const GridGeometry g = kWindow.with_cells(400, 400);
  const double a = 3.0, b = 0.05, c = -0.07;
  const Grid field = sample(g, [&](double x, double y) { return a + b * x + c * y; });
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> pos(-12.0, 12.0);
  spot::test::for_each_target([&](const std::string&) {
    for (double r : {0.37, 2.0, 6.0}) {
      DiskParams p;
      p.radius = r;
      DiskIntegrator integ;
      integ.set_field(field.cview(), p);
      double worst_v = 0.0, worst_g = 0.0;
      for (int k = 0; k < 30; ++k) {
        const double cx = pos(rng), cy = pos(rng);
        const double v_exact = kPi * r * r * (a + b * cx + c * cy);
        const Centre g_exact{kPi * r * r * b, kPi * r * r * c};
        worst_v = std::max(worst_v, std::abs(integ.disk_value(cx, cy) - v_exact) / v_exact);
        worst_g = std::max(worst_g, norm(diff(integ.contour_gradient(cx, cy), g_exact)) /
                                        (kPi * r * r * std::hypot(b, c)));
        const Centre g_ref = contour_gradient_reference(field.cview(), cx, cy, p);
        // The cells hold the field rounded to float: ~1e-7 of the contour scale.
        EXPECT_LE(norm(diff(g_ref, g_exact)), 1e-7 * 2 * kPi * r * (a + 1.0));
      }
      EXPECT_LE(worst_v, 4e-5) << "r = " << r;
      EXPECT_LE(worst_g, 3e-5) << "r = " << r;
    }
  });
}

// Gaussian field U = exp(−‖x − μ‖²/(2σ²)), σ = 2 m, r_s = 6 m, 0.1 m grid,
// against dense quadrature of the continuous field (value: polar Simpson;
// gradient: the divergence theorem's ∮ U n ds with 4096 points). Measured
// relative errors: value <= 1.6e-4, gradient <= 7.1e-4 (cell sampling and
// bilinear interpolation, O(res²/σ²)). Tolerances 1e-3 and 1.5e-3.
TEST(DiskRegion, GaussianFieldAnalytic) {
  const GridGeometry g = kWindow.with_cells(400, 400);
  const Field f = gaussian(0.3, -0.7, 2.0);
  const Grid field = sample(g, f);
  DiskIntegrator integ;
  integ.set_field(field.cview(), DiskParams{});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-8.0, 8.0);
  std::vector<Centre> centres;
  std::vector<double> v_exact;
  std::vector<Centre> g_exact;
  for (int k = 0; k < 10; ++k) {
    centres.push_back({pos(rng), pos(rng)});
    v_exact.push_back(disk_integral_continuous(f, centres[k][0], centres[k][1], 6.0));
    g_exact.push_back(contour_continuous(f, centres[k][0], centres[k][1], 6.0));
  }
  spot::test::for_each_target([&](const std::string&) {
    for (int k = 0; k < 10; ++k) {
      const auto [cx, cy] = centres[k];
      EXPECT_NEAR(integ.disk_value(cx, cy), v_exact[k], 1e-3 * v_exact[k]);
      EXPECT_LE(norm(diff(integ.contour_gradient(cx, cy), g_exact[k])), 1.5e-3 * norm(g_exact[k]));
    }
  });
}

// (R2) against central differences of (R1), step 0.05 m, on smooth fields.
// The two differ by discretisation only (R1 integrates the piecewise-constant
// field, R2 samples the bilinear one). Measured: on the Gaussian (σ = 2 m,
// r_s = 6 m, 0.1 m grid) |FD − R2| <= 7.1e-4·|∇|; on the multi-scale field
// (mean level ~1.5, small |∇| at places) |FD − R2| <= 7e-5·∮|U|ds.
// Tolerance: 1.5e-3·|∇| + 1e-4·∮|U|ds.
TEST(DiskRegion, GradientMatchesFiniteDifferences) {
  const GridGeometry g = kWindow.with_cells(400, 400);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> pos(-8.0, 8.0);
  for (const Field& f : {gaussian(0.3, -0.7, 2.0), smooth_field()}) {
    const Grid field = sample(g, f);
    DiskIntegrator integ;
    integ.set_field(field.cview(), DiskParams{});
    std::vector<Centre> centres;
    std::vector<double> tol;
    for (int k = 0; k < 12; ++k) {
      const double cx = pos(rng), cy = pos(rng);
      centres.push_back({cx, cy});
      tol.push_back(1.5e-3 * norm(contour_continuous(f, cx, cy, 6.0)) +
                    1e-4 * contour_abs(f, cx, cy, 6.0));
    }
    spot::test::for_each_target([&](const std::string&) {
      for (int k = 0; k < 12; ++k) {
        const auto [cx, cy] = centres[k];
        const Centre fd = central_difference(integ, cx, cy, 0.05);
        EXPECT_LE(norm(diff(fd, integ.contour_gradient(cx, cy))), tol[k])
            << "centre " << cx << ", " << cy;
      }
    });
  }
}

// --------------------------------------------------------------------------
// Fast path against the references on every target

struct Case {
  int nx, ny;
  double res, ox, oy, radius;
};

TEST(DiskRegion, MatchesReferencesOnEveryTarget) {
  const std::vector<Case> cases{
      {1, 1, 0.1, 0.0, 0.0, 0.04},     {1, 1, 0.1, 0.0, 0.0, 0.3},
      {15, 17, 0.1, -0.7, -0.9, 0.45}, {16, 16, 0.25, 1.0, 2.0, 1.3},
      {17, 15, 0.1, 0.0, 0.0, 0.8},    {33, 31, 0.2, -3.3, -3.1, 6.0},
      {120, 90, 0.1, -6.0, -4.5, 6.0}, {401, 399, 0.1, -20.05, -19.95, 6.0}};
  for (const Case& cs : cases) {
    const GridGeometry g =
        kWindow.with_cells(cs.nx, cs.ny).with_resolution(cs.res).with_origin(cs.ox, cs.oy);
    SCOPED_TRACE(std::to_string(cs.nx) + "x" + std::to_string(cs.ny) + " r " +
                 std::to_string(cs.radius));
    for (int kind = 0; kind < 2; ++kind) {
      const Grid field = kind == 0 ? sample(g, smooth_field()) : noise_grid(g, 21 + cs.nx);
      DiskParams p;
      p.radius = cs.radius;
      DiskIntegrator integ;
      integ.set_field(field.cview(), p);
      const double umax = max_abs(field.cview());
      // Centres over the window and a radius beyond it, so that disks leave it.
      std::mt19937 rng(cs.nx * 31 + cs.ny);
      std::uniform_real_distribution<double> px(cs.ox - cs.radius, cs.ox + g.width() + cs.radius);
      std::uniform_real_distribution<double> py(cs.oy - cs.radius, cs.oy + g.height() + cs.radius);
      std::vector<Centre> centres;
      for (int k = 0; k < 17; ++k) centres.push_back({px(rng), py(rng)});
      std::vector<double> band(centres.size()), exact(centres.size()), mass(centres.size());
      std::vector<double> mismatch(centres.size());
      std::vector<Centre> gref(centres.size());
      for (std::size_t k = 0; k < centres.size(); ++k) {
        const auto [cx, cy] = centres[k];
        band[k] = band_rule_oracle(field.cview(), cx, cy, cs.radius);
        exact[k] = disk_value_reference(field.cview(), cx, cy, cs.radius);
        mass[k] = abs_mass(field.cview(), cx, cy, cs.radius);
        mismatch[k] = band_rule_mismatch_area(g, cy, cs.radius);
        gref[k] = contour_gradient_reference(field.cview(), cx, cy, p);
      }
      spot::test::for_each_target([&](const std::string&) {
        std::vector<double> values(centres.size());
        std::vector<Centre> grads(centres.size());
        integ.evaluate(centres, values, grads);
        for (std::size_t k = 0; k < centres.size(); ++k) {
          SCOPED_TRACE("centre " + std::to_string(k));
          // Same algorithm in double: rounding only.
          EXPECT_NEAR(values[k], band[k], 1e-12 * mass[k] + 1e-300);
          // Band rectangles vs exact disk ∩ cell areas: at most max|U| times
          // the rectangles' mismatch area (rough fields); on smooth fields
          // much less for disks inside the window (measured <= 2.7e-5 of the
          // mass on 400², r = 6 m).
          EXPECT_LE(std::abs(values[k] - exact[k]),
                    umax * mismatch[k] * (1 + 1e-9) + 1e-12 * mass[k]);
          const bool inside = centres[k][0] - cs.radius >= cs.ox &&
                              centres[k][1] - cs.radius >= cs.oy &&
                              centres[k][0] + cs.radius <= cs.ox + g.width() &&
                              centres[k][1] + cs.radius <= cs.oy + g.height();
          if (kind == 0 && inside) {  // the window's edge is a jump to 0
            EXPECT_NEAR(values[k], exact[k], 1e-3 * mass[k] + 1e-300);
          }
          // Float32 contour against double: ~1e-7 of the contour scale.
          EXPECT_LE(norm(diff(grads[k], gref[k])), 2e-6 * 2 * kPi * cs.radius * umax + 1e-300);
        }
      });
    }
  }
}

// evaluate() reads the tables by 128-bit loads on AVX2/AVX-512 and by gathers
// elsewhere; detail::disk_evaluate_gathers by gathers everywhere. The values
// read are the same, so the results must be equal bit for bit on every
// target: disks inside the window, across its edges (clipped contour, clamped
// chords) and beyond it, with one and with several bands per row.
TEST(DiskRegion, LoadsMatchGathersBitForBit) {
  const std::vector<Case> cases{{1, 1, 0.1, 0.0, 0.0, 0.3},
                                {17, 15, 0.1, 0.0, 0.0, 0.8},
                                {33, 31, 0.2, -3.3, -3.1, 6.0},
                                {401, 399, 0.1, -20.05, -19.95, 6.0},
                                {400, 400, 0.1, -20.0, -20.0, 2.5}};
  for (const Case& cs : cases) {
    const GridGeometry g =
        kWindow.with_cells(cs.nx, cs.ny).with_resolution(cs.res).with_origin(cs.ox, cs.oy);
    SCOPED_TRACE(std::to_string(cs.nx) + "x" + std::to_string(cs.ny) + " r " +
                 std::to_string(cs.radius));
    const Grid field = noise_grid(g, 5 + cs.nx);
    DiskParams p;
    p.radius = cs.radius;
    DiskIntegrator integ;
    integ.set_field(field.cview(), p);
    std::mt19937 rng(cs.nx * 7 + cs.ny);
    std::uniform_real_distribution<double> px(cs.ox - cs.radius, cs.ox + g.width() + cs.radius);
    std::uniform_real_distribution<double> py(cs.oy - cs.radius, cs.oy + g.height() + cs.radius);
    std::vector<Centre> centres;
    for (int k = 0; k < 41; ++k) centres.push_back({px(rng), py(rng)});
    spot::test::for_each_target([&](const std::string&) {
      std::vector<double> v_loads(centres.size()), v_gathers(centres.size());
      std::vector<Centre> g_loads(centres.size()), g_gathers(centres.size());
      integ.evaluate(centres, v_loads, g_loads);
      detail::disk_evaluate_gathers(integ, centres, v_gathers, g_gathers);
      for (std::size_t k = 0; k < centres.size(); ++k) {
        SCOPED_TRACE("centre " + std::to_string(k));
        EXPECT_EQ(v_loads[k], v_gathers[k]);
        EXPECT_EQ(g_loads[k], g_gathers[k]);
      }
    });
  }
}

// Disks that leave the window: U = 0 outside, so a disk beyond the window has
// value and gradient exactly 0, a disk holding the whole window has the
// window's total as value and 0 gradient (all contour points are outside),
// and a disk across an edge matches the exact reference and central
// differences (the field jumps to 0 at the edge, which the contour resolves
// to one point spacing; measured FD error <= 4.8e-3 of |∇|, tolerance 1e-2).
TEST(DiskRegion, DisksLeavingTheWindow) {
  const GridGeometry g = kWindow.with_cells(160, 120).with_resolution(0.1).with_origin(-8.0, -6.0);
  const Grid field = sample(g, smooth_field());
  DiskIntegrator integ;
  integ.set_field(field.cview(), DiskParams{});
  double total = 0.0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) total += field(i, j) * 0.01;
  spot::test::for_each_target([&](const std::string&) {
    for (const Centre& c : std::vector<Centre>{{-14.1, 0.0},
                                               {14.1, 0.0},
                                               {0.0, -12.1},
                                               {0.0, 12.1},
                                               {-14.0, -12.0},
                                               {1e30, -1e30},
                                               {-1e300, 3.0}}) {
      EXPECT_EQ(integ.disk_value(c[0], c[1]), 0.0);
      EXPECT_EQ(integ.contour_gradient(c[0], c[1]), (Centre{0.0, 0.0}));
    }
    // A disk larger than the 16 m × 12 m window (r = 20 m) holds all of it.
    DiskIntegrator big;
    DiskParams p;
    p.radius = 20.0;
    big.set_field(field.cview(), p);
    EXPECT_NEAR(big.disk_value(0.3, -0.2), total, 1e-12 * total);
    EXPECT_EQ(big.contour_gradient(0.3, -0.2), (Centre{0.0, 0.0}));

    double worst_fd = 0.0;
    for (const Centre& c : std::vector<Centre>{{-7.0, 0.3},
                                               {7.5, -1.0},
                                               {0.2, -5.5},
                                               {-1.0, 4.0},
                                               {-7.5, -5.5},
                                               {7.9, 5.9},
                                               {-12.0, 0.1}}) {
      const double v = integ.disk_value(c[0], c[1]);
      const double ex = disk_value_reference(field.cview(), c[0], c[1], 6.0);
      EXPECT_NEAR(v, ex, 2e-3 * ex) << c[0] << ", " << c[1];
      const Centre fd = central_difference(integ, c[0], c[1], 0.05);
      const Centre gr = integ.contour_gradient(c[0], c[1]);
      worst_fd = std::max(worst_fd, norm(diff(fd, gr)) / norm(fd));
    }
    EXPECT_LE(worst_fd, 1e-2);
  });
}

// --------------------------------------------------------------------------
// Continuity, small disks, degenerate geometry

// (R1) is continuous in the centre: across a cell boundary in x or y (and on
// it) the value changes by at most its Lipschitz bound 4 r·max|U|·|Δc|
// (|∂V/∂cx| = |Σ_bands η (U(chord end) − U(other end))| <= 2·max|U|·Σ η, Σ η = 2r).
TEST(DiskRegion, ContinuousAcrossCellBoundaries) {
  const GridGeometry g =
      kWindow.with_cells(200, 200).with_resolution(0.1).with_origin(-10.0, -10.0);
  const Grid field = noise_grid(g, 3);
  const double umax = max_abs(field.cview());
  for (double r : {0.04, 0.3, 6.0}) {
    DiskParams p;
    p.radius = r;
    DiskIntegrator integ;
    integ.set_field(field.cview(), p);
    spot::test::for_each_target([&](const std::string&) {
      for (const double b : {0.0, 0.1, -2.3, 1.05}) {  // cell edges and a cell centre
        for (const double step : {1e-6, 1e-9}) {
          const double lip = 4.0 * r * umax * 2.0 * step * 1.01 + 1e-13 * kPi * r * r * umax;
          const double x_lo = integ.disk_value(b - step, 0.37),
                       x_hi = integ.disk_value(b + step, 0.37);
          EXPECT_LE(std::abs(x_hi - x_lo), lip) << "x edge " << b << " r " << r;
          const double y_lo = integ.disk_value(-0.41, b - step),
                       y_hi = integ.disk_value(-0.41, b + step);
          EXPECT_LE(std::abs(y_hi - y_lo), lip) << "y edge " << b << " r " << r;
          // On the boundary itself: between the two sides.
          const double on = integ.disk_value(b, 0.37);
          EXPECT_LE(std::abs(on - x_lo), lip);
        }
      }
    });
  }
}

// A disk smaller than a cell that crosses no vertical cell boundary sees only
// its own cells: (R1) is then exact (band areas are exact), also when it
// straddles a row boundary.
TEST(DiskRegion, RadiusSmallerThanACell) {
  const GridGeometry g = kWindow.with_cells(20, 20).with_resolution(0.1).with_origin(0.0, 0.0);
  const Grid field = noise_grid(g, 9);
  DiskParams p;
  p.radius = 0.03;
  DiskIntegrator integ;
  integ.set_field(field.cview(), p);
  EXPECT_EQ(integ.contour_points(), 16);
  spot::test::for_each_target([&](const std::string&) {
    for (const Centre& c :
         std::vector<Centre>{{0.55, 0.55}, {0.54, 0.6}, {0.56, 0.71}, {1.04, 1.2}, {1.05, 1.27}}) {
      const double ex = disk_value_reference(field.cview(), c[0], c[1], 0.03);
      EXPECT_NEAR(integ.disk_value(c[0], c[1]), ex, 1e-12 * std::abs(ex) + 1e-16);
      const Centre gr = integ.contour_gradient(c[0], c[1]);
      const Centre gref = contour_gradient_reference(field.cview(), c[0], c[1], p);
      EXPECT_LE(norm(diff(gr, gref)), 1e-6 * 2 * kPi * 0.03 * 2.0);
    }
    // Inside one cell: π r² U(cell).
    EXPECT_NEAR(integ.disk_value(0.55, 0.55), kPi * 0.03 * 0.03 * field(5, 5), 1e-15);
  });
}

TEST(DiskRegion, ExplicitContourPoints) {
  const GridGeometry g = kWindow.with_cells(100, 100).with_resolution(0.1).with_origin(-5.0, -5.0);
  const Grid field = sample(g, smooth_field());
  DiskParams p;
  p.radius = 2.0;
  p.contour_points = 64;
  DiskIntegrator integ;
  integ.set_field(field.cview(), p);
  EXPECT_EQ(integ.contour_points(), 64);
  const Centre gr = integ.contour_gradient(0.3, 0.2);
  const Centre gref = contour_gradient_reference(field.cview(), 0.3, 0.2, p);
  EXPECT_LE(norm(diff(gr, gref)), 2e-6 * 2 * kPi * 2.0 * max_abs(field.cview()));
  // Fewer points than the default: a different (coarser) sum.
  DiskParams q = p;
  q.contour_points = 0;
  const Centre g_default = contour_gradient_reference(field.cview(), 0.3, 0.2, q);
  EXPECT_GT(norm(diff(gref, g_default)), 0.0);
}

// Reuse: set_field with another grid, and set_params, give what a fresh
// integrator gives.
TEST(DiskIntegrator, ReuseMatchesFresh) {
  const Grid big = sample(
      kWindow.with_cells(300, 280).with_resolution(0.1).with_origin(-15.0, -14.0), smooth_field());
  const Grid small =
      noise_grid(kWindow.with_cells(50, 70).with_resolution(0.2).with_origin(-5.0, -7.0), 4);
  DiskParams p1, p2;
  p2.radius = 2.5;
  DiskIntegrator reused;
  reused.set_field(big.cview(), p1);
  reused.set_field(small.cview(), p1);
  reused.set_params(p2);
  DiskIntegrator fresh;
  fresh.set_field(small.cview(), p2);
  EXPECT_EQ(reused.params().radius, 2.5);
  for (const Centre& c : std::vector<Centre>{{0.0, 0.0}, {-4.0, 6.0}, {3.1, -2.2}}) {
    EXPECT_EQ(reused.disk_value(c[0], c[1]), fresh.disk_value(c[0], c[1]));
    EXPECT_EQ(reused.contour_gradient(c[0], c[1]), fresh.contour_gradient(c[0], c[1]));
  }
}

// Results do not depend on the thread count (each centre is one thread's).
TEST(DiskIntegrator, ThreadCountIndependent) {
  const Grid field = sample(kWindow.with_cells(400, 400), smooth_field());
  DiskIntegrator integ;
  integ.set_field(field.cview(), DiskParams{});
  std::vector<Centre> centres;
  for (int k = 0; k < 37; ++k) centres.push_back({-9.0 + 0.5 * k, 3.0 * std::sin(0.3 * k)});
  spot::test::for_each_target([&](const std::string&) {
    std::vector<double> v1(37), v2(37);
    std::vector<Centre> g1(37), g2(37);
    spot::test::with_threads(1, [&] { integ.evaluate(centres, v1, g1); });
    spot::test::with_threads(2, [&] { integ.evaluate(centres, v2, g2); });
    for (int k = 0; k < 37; ++k) {
      EXPECT_EQ(v1[k], v2[k]);
      EXPECT_EQ(g1[k], g2[k]);
    }
    // set_field is thread-count independent too.
    DiskIntegrator other;
    spot::test::with_threads(1, [&] { other.set_field(field.cview(), DiskParams{}); });
    std::vector<double> v3(37);
    other.evaluate(centres, v3, {});
    EXPECT_EQ(v1, v3);
  });
}

// Steady state allocates nothing: set_field on a grid no larger than before,
// set_params with no more contour points, and evaluate.
TEST(DiskIntegrator, NoAllocationsInSteadyState) {
  const Grid big = sample(kWindow.with_cells(400, 400), smooth_field());
  const Grid small = sample(
      kWindow.with_cells(300, 200).with_resolution(0.1).with_origin(-15.0, -10.0), smooth_field());
  std::vector<Centre> centres;
  for (int k = 0; k < 20; ++k) centres.push_back({-3.0 + 0.4 * k, 0.5 * std::sin(0.3 * k)});
  std::vector<double> values(20);
  std::vector<Centre> grads(20);
  DiskIntegrator integ;
  integ.set_field(big.cview());
  spot::test::with_threads(2, [&] { integ.evaluate(centres, values, grads); });  // thread pool
  DiskParams smaller;
  smaller.radius = 4.0;
  const long before = spot::test::allocation_count();
  spot::test::with_threads(2, [&] {
    integ.set_field(big.cview());
    integ.evaluate(centres, values, grads);
    integ.set_field(small.cview());
    integ.set_params(smaller);
    integ.evaluate(centres, values, grads);
    integ.disk_value(0.0, 0.0);
    integ.contour_gradient(0.0, 0.0);
  });
  EXPECT_EQ(spot::test::allocation_count(), before);
}

// ---------------------------------------------------------------- (R3) lattice

// A field on the 400² window, its integrator and a lattice of spacing h.
struct LatticeScene {
  GridGeometry g = kWindow.with_cells(400, 400);
  Grid field;
  DiskIntegrator integ;
  DiskLattice lattice;
  LatticeScene(const Field& f, double h) : field(sample(g, f)) {
    integ.set_field(field.cview());
    lattice.reset(integ, h);
  }
};

// At the nodes the lattice is the integrator: same value, same gradient.
TEST(DiskLattice, ExactAtNodes) {
  LatticeScene scene(smooth_field(), 0.2);
  const GridGeometry& g = scene.g;
  const DiskIntegrator& integ = scene.integ;
  DiskLattice& lattice = scene.lattice;
  for (const auto& [k, l] :
       {std::pair{40, 60}, std::pair{100, 100}, std::pair{0, 0}, std::pair{199, 3}}) {
    const double x = g.origin_x + 0.2 * k, y = g.origin_y + 0.2 * l;
    double gx = 0.0, gy = 0.0;
    const double f = lattice.query(x, y, &gx, &gy);
    const auto grad = integ.contour_gradient(x, y);
    EXPECT_NEAR(f, integ.disk_value(x, y), 1e-9 * std::max(1.0, std::abs(f))) << k << " " << l;
    EXPECT_NEAR(gx, grad[0], 1e-9 * std::max(1.0, norm(grad))) << k << " " << l;
    EXPECT_NEAR(gy, grad[1], 1e-9 * std::max(1.0, norm(grad))) << k << " " << l;
  }
}

// query()'s gradient is the derivative of query()'s value (what a line search
// needs), checked by central differences at random points, and the surface
// is C¹ across the lattice lines (values and gradients agree on both sides).
TEST(DiskLattice, GradientIsTheDerivativeOfTheValueAndContinuous) {
  LatticeScene scene(smooth_field(), 0.3);
  const GridGeometry& g = scene.g;
  DiskLattice& lattice = scene.lattice;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-12.0, 12.0);
  const double step = 1e-5;
  for (int k = 0; k < 50; ++k) {
    const double x = pos(rng), y = pos(rng);
    double gx = 0.0, gy = 0.0, unused = 0.0;
    lattice.query(x, y, &gx, &gy);
    const double fdx = (lattice.query(x + step, y, &unused, &unused) -
                        lattice.query(x - step, y, &unused, &unused)) /
                       (2 * step);
    const double fdy = (lattice.query(x, y + step, &unused, &unused) -
                        lattice.query(x, y - step, &unused, &unused)) /
                       (2 * step);
    const double scale = std::max(1.0, std::hypot(gx, gy));
    EXPECT_NEAR(gx, fdx, 1e-5 * scale) << x << " " << y;
    EXPECT_NEAR(gy, fdy, 1e-5 * scale) << x << " " << y;
  }
  // Across the vertical lattice line through node column 70 and the
  // horizontal one through node row 33.
  for (int k = 0; k < 20; ++k) {
    const double line_x = g.origin_x + 0.3 * 70, y = -5.0 + 0.37 * k;
    double ga[2], gb[2];
    const double fa = lattice.query(line_x - 1e-9, y, &ga[0], &ga[1]);
    const double fb = lattice.query(line_x + 1e-9, y, &gb[0], &gb[1]);
    EXPECT_NEAR(fa, fb, 1e-6 * std::max(1.0, std::abs(fa)));
    EXPECT_NEAR(ga[0], gb[0], 1e-5 * std::max(1.0, std::abs(ga[0])));
    EXPECT_NEAR(ga[1], gb[1], 1e-5 * std::max(1.0, std::abs(ga[1])));
    const double line_y = g.origin_y + 0.3 * 33, x = -5.0 + 0.37 * k;
    const double fc = lattice.query(x, line_y - 1e-9, &ga[0], &ga[1]);
    const double fd = lattice.query(x, line_y + 1e-9, &gb[0], &gb[1]);
    EXPECT_NEAR(fc, fd, 1e-6 * std::max(1.0, std::abs(fc)));
    EXPECT_NEAR(ga[1], gb[1], 1e-5 * std::max(1.0, std::abs(ga[1])));
  }
}

// Between the nodes the surrogate stays close to the exact sums: on the
// Gaussian of σ = 2 m (r_s = 6 m, 0.1 m cells) at the planner's default
// spacing of 0.2 m. Measured: value within 2.2e-5 of the exact one relative
// to max|U^disk|, gradient within 3.2e-3 of max|∇U^disk| (most of it the
// 7e-4 by which (R2) is not the derivative of (R1)); bounds about 2× that.
TEST(DiskLattice, CloseToTheExactSumsBetweenNodes) {
  LatticeScene scene(gaussian(0.3, -0.7, 2.0), 0.2);
  const DiskIntegrator& integ = scene.integ;
  DiskLattice& lattice = scene.lattice;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> pos(-9.0, 9.0);
  const double peak = integ.disk_value(0.3, -0.7);
  double max_grad = 0.0;
  for (int k = 0; k < 200; ++k)
    max_grad = std::max(max_grad, norm(integ.contour_gradient(pos(rng), pos(rng))));
  double worst_value = 0.0, worst_grad = 0.0;
  for (int k = 0; k < 300; ++k) {
    const double x = pos(rng), y = pos(rng);
    double gx = 0.0, gy = 0.0;
    const double f = lattice.query(x, y, &gx, &gy);
    worst_value = std::max(worst_value, std::abs(f - integ.disk_value(x, y)) / peak);
    worst_grad =
        std::max(worst_grad, norm(diff({gx, gy}, integ.contour_gradient(x, y))) / max_grad);
  }
  EXPECT_LE(worst_value, 5e-5);
  EXPECT_LE(worst_grad, 6e-3);
  EXPECT_GT(lattice.nodes_computed(), 300);  // lazily: only the cells visited
  EXPECT_LT(lattice.nodes_computed(), 4 * 300 + 1);
}

// Beyond the window the lattice answers with the integrator itself.
TEST(DiskLattice, OutsideTheWindowIsExact) {
  const GridGeometry g = kWindow.with_cells(200, 200);
  const Grid field = sample(g, smooth_field());
  DiskIntegrator integ;
  integ.set_field(field.cview());
  DiskLattice lattice;
  lattice.reset(integ, 0.25);
  for (const Centre c : {Centre{-23.0, -5.0}, Centre{0.5, -3.1}, Centre{-10.0, 2.0}}) {
    double gx = 0.0, gy = 0.0;
    const double f = lattice.query(c[0], c[1], &gx, &gy);
    const auto grad = integ.contour_gradient(c[0], c[1]);
    EXPECT_DOUBLE_EQ(f, integ.disk_value(c[0], c[1]));
    EXPECT_DOUBLE_EQ(gx, grad[0]);
    EXPECT_DOUBLE_EQ(gy, grad[1]);
  }
  EXPECT_EQ(lattice.nodes_computed(), 0);
}

// reset() forgets the nodes: after a new field, queries see the new field.
TEST(DiskLattice, ResetForgetsNodesAndAllocatesOnce) {
  const GridGeometry g = kWindow.with_cells(400, 400);
  const Grid a = sample(g, gaussian(0.0, 0.0, 2.0));
  const Grid b = sample(g, gaussian(3.0, 1.0, 1.0, 2.0));
  DiskIntegrator integ;
  integ.set_field(a.cview());
  DiskLattice lattice;
  lattice.reset(integ, 0.2);
  double gx = 0.0, gy = 0.0;
  const double fa = lattice.query(0.31, -0.17, &gx, &gy);
  EXPECT_EQ(lattice.nodes_computed(), 4);
  lattice.query(0.33, -0.15, &gx, &gy);  // same lattice cell: no new node
  EXPECT_EQ(lattice.nodes_computed(), 4);
  const long before = spot::test::allocation_count();
  integ.set_field(b.cview());
  lattice.reset(integ, 0.2);
  EXPECT_EQ(lattice.nodes_computed(), 0);
  const double fb = lattice.query(0.31, -0.17, &gx, &gy);
  EXPECT_EQ(spot::test::allocation_count(), before);
  EXPECT_NEAR(fb, integ.disk_value(0.31, -0.17), 1e-4 * std::abs(fb));
  EXPECT_GT(std::abs(fb - fa), 0.1 * std::abs(fa));
}

// Two threads querying one lattice at once (the planner's two solves share
// one) get bit for bit what a lattice queried on one thread gives, and the
// lattice counts each distinct node once, as the one-thread lattice does.
TEST(DiskLattice, SharedBetweenTwoThreadsIsTheOneThreadLattice) {
  LatticeScene shared(smooth_field(), 0.2), alone(smooth_field(), 0.2);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> pos(-6.0, 6.0);
  // Both threads walk the same points (so that they race for the same
  // nodes), the second in reverse order.
  std::vector<std::array<double, 2>> points(4000);
  for (auto& p : points) p = {pos(rng), pos(rng)};
  std::array<std::vector<std::array<double, 3>>, 2> got;
  const auto walk = [&](int t) {
    auto& out = got[static_cast<std::size_t>(t)];
    out.resize(points.size());
    for (std::size_t n = 0; n < points.size(); ++n) {
      const std::size_t i = t == 0 ? n : points.size() - 1 - n;
      double gx = 0.0, gy = 0.0;
      const double f = shared.lattice.query(points[i][0], points[i][1], &gx, &gy);
      out[i] = {f, gx, gy};
    }
  };
  std::thread other(walk, 1);
  walk(0);
  other.join();
  for (std::size_t i = 0; i < points.size(); ++i) {
    double gx = 0.0, gy = 0.0;
    const double f = alone.lattice.query(points[i][0], points[i][1], &gx, &gy);
    const std::array<double, 3> want{f, gx, gy};
    ASSERT_EQ(got[0][i], want) << i;
    ASSERT_EQ(got[1][i], want) << i;
  }
  EXPECT_GT(alone.lattice.nodes_computed(), 100);
  EXPECT_EQ(shared.lattice.nodes_computed(), alone.lattice.nodes_computed());
}

TEST(DiskLattice, BadInputsThrow) {
  DiskIntegrator integ;
  DiskLattice lattice;
  double gx = 0.0, gy = 0.0;
  EXPECT_THROW(lattice.reset(integ, 0.2), InvalidArgument);          // no field
  EXPECT_THROW(lattice.query(0.0, 0.0, &gx, &gy), InvalidArgument);  // not reset
  const Grid field = sample(kWindow.with_cells(100, 100), smooth_field());
  integ.set_field(field.cview());
  for (const double h : {0.0, 0.01, -1.0, 7.0, std::nan("")}) {
    try {
      lattice.reset(integ, h);
      ADD_FAILURE() << "spacing " << h << " accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("spacing"), std::string::npos) << e.what();
    }
  }
  lattice.reset(integ, 0.2);
  EXPECT_THROW(lattice.query(std::nan(""), 0.0, &gx, &gy), InvalidArgument);
  EXPECT_THROW(lattice.query(0.0, INFINITY, &gx, &gy), InvalidArgument);
}

}  // namespace
}  // namespace spot

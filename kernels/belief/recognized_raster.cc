// The recognized-obstacle layer M_r (docs/model.md (B4)): input validation,
// the per-obstacle Gaussian set-up shared by both kernels, and the public
// entry of the fast raster (its Highway body recognized_raster_simd.cc; the
// double-precision reference recognized_raster_reference.cc).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "kernels/belief/recognized_raster_internal.hpp"
#include "kernels/common/dispatch_internal.hpp"
#include "spot/error.hpp"

namespace spot {
namespace recognized_raster {

[[gnu::noinline]] Gaussian make_gaussian(const RecognizedObstacle& obstacle,
                                         const BeliefParams& params, const GridGeometry& geometry) {
  // Σ_o = P_o + ½σ_a t_o² I (B4), then its eigenvalues floored at (res/2)²:
  // a Dirac (P_o = 0, t_o = 0) or a rank-1 Σ cannot be rasterised.
  const double growth = 0.5 * params.sigma_a * obstacle.age_s * obstacle.age_s;
  const double a = obstacle.cov_xx + growth;
  const double b = obstacle.cov_xy;
  const double c = obstacle.cov_yy + growth;
  const double floor = 0.25 * geometry.resolution * geometry.resolution;
  const double mean = 0.5 * (a + c);
  const double radius = std::hypot(0.5 * (a - c), b);
  const double l1 = std::max(mean + radius, floor);
  const double l2 = std::max(mean - radius, floor);
  Gaussian g;
  g.x = obstacle.x;
  g.y = obstacle.y;
  if (mean - radius >= floor) {
    g.sxx = a;
    g.sxy = b;
    g.syy = c;
  } else if (radius == 0.0) {
    g.sxx = g.syy = l1;
  } else {
    // Same eigenvectors, floored eigenvalues: cos 2θ = (a−c)/2r, sin 2θ = b/r.
    const double m = 0.5 * (l1 + l2);
    const double r = 0.5 * (l1 - l2);
    g.sxx = m + r * (0.5 * (a - c) / radius);
    g.syy = m - r * (0.5 * (a - c) / radius);
    g.sxy = r * (b / radius);
  }
  // Rounding must not push a diagonal entry below the smallest eigenvalue.
  g.sxx = std::max(g.sxx, l2);
  g.syy = std::max(g.syy, l2);
  const double det = l1 * l2;
  g.inv_syy = 1.0 / g.syy;
  g.slope = g.sxy / g.syy;
  g.inv_cond_var = g.syy / det;
  g.norm = 1.0 / (2.0 * std::numbers::pi * std::sqrt(det));
  g.k2 = params.truncation_sigmas * params.truncation_sigmas;
  // Rows within k·sqrt(Σyy) of the mean (the ellipse's bounding box), plus
  // one row each side for rounding.
  const double half_height = params.truncation_sigmas * std::sqrt(g.syy);
  const double res = geometry.resolution;
  const double lo = (g.y - half_height - geometry.origin_y) / res - 0.5;
  const double hi = (g.y + half_height - geometry.origin_y) / res - 0.5;
  const int last = geometry.ny - 1;
  if (geometry.ny > 0 && hi + 1.0 >= 0.0 && lo - 1.0 <= last) {
    g.row_lo = clamp_index(std::floor(lo) - 1.0, 0, last);
    g.row_hi = clamp_index(std::ceil(hi) + 1.0, 0, last);
  }
  return g;
}

[[gnu::noinline]] RowTerms row_terms(const Gaussian& g, const GridGeometry& geometry, int j) {
  const double dy = geometry.cell_centre_y(j) - g.y;
  return {dy * dy * g.inv_syy, g.x + g.slope * dy};
}

[[gnu::noinline]] double mahalanobis_sq(const Gaussian& g, const RowTerms& row,
                                        const GridGeometry& geometry, int i) {
  const double dx = geometry.cell_centre_x(i) - row.x_centre;
  return dx * dx * g.inv_cond_var + row.dy_term;
}

}  // namespace recognized_raster

namespace {

namespace rr = recognized_raster;

// Bounds that keep Σ_o and its determinant far from overflow.
constexpr double kMaxPosition = 1e9;     // m
constexpr double kMaxCovariance = 1e12;  // m²
constexpr double kMaxAge = 1e6;          // s
constexpr double kMinResolution = 1e-6;  // m
constexpr double kMaxResolution = 1e6;   // m

}  // namespace

namespace recognized_raster {

void validate_raster_inputs(GridView grid, std::span<const RecognizedObstacle> obstacles,
                            const BeliefParams& params) {
  params.validate();
  grid.geometry().validate();
  detail::require_range("rasterize_recognized", "recognized_belief.resolution", grid.resolution(),
                        kMinResolution, kMaxResolution);
  if (!grid.empty()) {
    if (grid.data() == nullptr) {
      throw InvalidArgument("rasterize_recognized.recognized_belief: data must not be null");
    }
    if (grid.stride() < grid.nx()) {
      std::ostringstream os;
      os << "rasterize_recognized.recognized_belief.stride: must be >= nx = " << grid.nx()
         << " (got " << grid.stride() << ")";
      throw InvalidArgument(os.str());
    }
  }
  validate_obstacles(obstacles);
}

}  // namespace recognized_raster

void validate_obstacles(std::span<const RecognizedObstacle> obstacles) {
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    const RecognizedObstacle& o = obstacles[k];
    const std::string owner = "obstacles[" + std::to_string(k) + "]";
    const char* name = owner.c_str();
    detail::require_range(name, "x", o.x, -kMaxPosition, kMaxPosition);
    detail::require_range(name, "y", o.y, -kMaxPosition, kMaxPosition);
    detail::require_finite(name, "vx", o.vx);
    detail::require_finite(name, "vy", o.vy);
    detail::require_range(name, "cov_xx", o.cov_xx, 0.0, kMaxCovariance);
    detail::require_range(name, "cov_yy", o.cov_yy, 0.0, kMaxCovariance);
    detail::require_finite(name, "cov_xy", o.cov_xy);
    // Positive semidefinite: cov_xy² <= cov_xx·cov_yy, with a relative slack
    // of 1e-9·max(cov_xx, cov_yy)² for rounding in the tracker.
    const double det = o.cov_xx * o.cov_yy - o.cov_xy * o.cov_xy;
    const double scale = std::max(o.cov_xx, o.cov_yy);
    if (det < -1e-9 * scale * scale) {
      std::ostringstream os;
      os << owner << ".cov_xy: must satisfy cov_xy² <= cov_xx·cov_yy (positive semidefinite "
         << "covariance; cov_xx = " << o.cov_xx << ", cov_yy = " << o.cov_yy << ") (got "
         << o.cov_xy << ")";
      throw InvalidArgument(os.str());
    }
    detail::require_range(name, "age_s", o.age_s, 0.0, kMaxAge);
    detail::require_non_negative(name, "radius", o.radius);
  }
}

void rasterize_recognized(GridView recognized_belief, std::span<const RecognizedObstacle> obstacles,
                          const BeliefParams& params) {
  rr::validate_raster_inputs(recognized_belief, obstacles, params);
  detail::apply_target_from_env();
  if (recognized_belief.empty()) return;
  const GridGeometry& geometry = recognized_belief.geometry();
  std::array<rr::Gaussian, rr::kChunk> chunk;
  std::size_t first = 0;
  do {
    const std::size_t count = std::min(rr::kChunk, obstacles.size() - first);
    for (std::size_t k = 0; k < count; ++k) {
      chunk[k] = rr::make_gaussian(obstacles[first + k], params, geometry);
    }
    rr::rasterize_recognized_fast(recognized_belief.data(), recognized_belief.stride(), geometry,
                                  chunk.data(), count, first == 0);
    first += count;
  } while (first < obstacles.size());
}

}  // namespace spot

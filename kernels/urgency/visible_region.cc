// The occlusion-aware observation region (include/spot/visible_region.hpp,
// docs/model.md R4, R5): validation, the ray tables shared by the reference
// and the fast path, the public entry of VisibleRegion (the Highway body is
// in visible_region_simd.cc) and the lazily filled B-spline lattice.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include "kernels/common/dispatch_internal.hpp"
#include "kernels/urgency/visible_region_internal.hpp"
#include "spot/error.hpp"
#include "spot/visible_region.hpp"

namespace spot {

void VisibleRegionParams::validate() const {
  constexpr const char* o = "VisibleRegionParams";
  detail::require_positive(o, "range", range);
  if (rays < 16 || rays > kMaxVisibleRays || rays % 16 != 0) {
    throw InvalidArgument(std::string(o) + ".rays: must be a multiple of 16 in [16, " +
                          std::to_string(kMaxVisibleRays) + "] (got " + std::to_string(rays) +
                          ")");
  }
  if (step != 0.0) {
    detail::require_positive(o, "step", step);
    if (step > range) {
      throw InvalidArgument(std::string(o) + ".step: must be 0 or in (0, range = " +
                            std::to_string(range) + "] m (got " + std::to_string(step) + ")");
    }
  }
}

namespace detail {

void visible_tables(const char* where, const GridGeometry& g, const VisibleRegionParams& params,
                    std::vector<std::int32_t>& du, std::vector<float>& weight, double* step_m) {
  params.validate();
  g.validate();
  const double step = params.step > 0.0 ? params.step : g.resolution;
  const double m_real = std::floor(params.range / step + 1e-9);
  if (m_real > kMaxVisibleSamples) {
    throw InvalidArgument(std::string(where) + ": range/step must be <= " +
                          std::to_string(kMaxVisibleSamples) + " samples per ray (got " +
                          std::to_string(m_real) + ")");
  }
  const double range_cells = std::ceil(params.range / g.resolution);
  if (std::max(g.nx, g.ny) + 2.0 * range_cells + 4.0 > kVisibleMaxCells) {
    throw InvalidArgument(std::string(where) +
                          ": the window's side plus twice the range must be at most " +
                          std::to_string(kVisibleMaxCells) + " cells (got " +
                          std::to_string(std::max(g.nx, g.ny)) + " + 2 x " +
                          std::to_string(range_cells) + ")");
  }
  const int k_rays = params.rays, m = std::max(1, static_cast<int>(m_real));
  du.resize(static_cast<std::size_t>(4 * k_rays));
  const double d_theta = 2.0 * std::numbers::pi / k_rays;
  const double cells = step / g.resolution * kVisibleFixedOne;
  for (int k = 0; k < k_rays; ++k) {
    const double theta = (k + 0.5) * d_theta;
    const auto sx = static_cast<std::int32_t>(std::lround(std::cos(theta) * cells));
    const auto sy = static_cast<std::int32_t>(std::lround(std::sin(theta) * cells));
    du[k] = sx;
    du[k_rays + k] = sy;
    du[2 * k_rays + k] = sx >> 1;  // the first sample sits half a step out
    du[3 * k_rays + k] = sy >> 1;
  }
  weight.resize(static_cast<std::size_t>(m));
  for (int i = 0; i < m; ++i) weight[i] = static_cast<float>((i + 0.5) * step * step * d_theta);
  *step_m = step;
}

bool visible_start(const GridGeometry& g, double x, double y, double range, std::int32_t* u,
                   std::int32_t* v) {
  const double fu = (x - g.origin_x) / g.resolution, fv = (y - g.origin_y) / g.resolution;
  const double margin = range / g.resolution + 1.0;
  if (!(fu > -margin && fu < g.nx + margin && fv > -margin && fv < g.ny + margin)) return false;
  *u = static_cast<std::int32_t>(std::lround(fu * kVisibleFixedOne));
  *v = static_cast<std::int32_t>(std::lround(fv * kVisibleFixedOne));
  return true;
}

}  // namespace detail

void VisibleRegion::set_field(ConstGridView urgency, ConstGridView occupied,
                              const VisibleRegionParams& params) {
  constexpr const char* where = "VisibleRegion::set_field";
  const GridGeometry& g = urgency.geometry();
  if (urgency.empty() || urgency.data() == nullptr || occupied.empty() ||
      occupied.data() == nullptr) {
    throw InvalidArgument(std::string(where) + ": urgency and occupied must not be empty");
  }
  const GridGeometry& go = occupied.geometry();
  if (go.nx != g.nx || go.ny != g.ny || go.origin_x != g.origin_x || go.origin_y != g.origin_y ||
      go.resolution != g.resolution) {
    throw InvalidArgument(std::string(where) +
                          ": occupied must have urgency's geometry (origin, resolution, size)");
  }
  if (urgency.stride() < g.nx || occupied.stride() < g.nx) {
    throw InvalidArgument(std::string(where) + ": strides must be >= nx");
  }
  has_field_ = false;
  detail::visible_tables(where, g, params, du_, weight_, &step_);
  geometry_ = g;
  params_ = params;
  samples_ = static_cast<int>(weight_.size());
  urgency_ = urgency.data();
  urgency_stride_ = urgency.stride();
  occupied_ = occupied.data();
  occupied_stride_ = occupied.stride();
  has_field_ = true;
}

void VisibleRegion::require_field(const char* where) const {
  if (!has_field_) throw InvalidArgument(std::string(where) + ": set_field() has not been called");
}

double VisibleRegion::value(double x, double y) const {
  const std::array<double, 2> p{x, y};
  double v = 0.0;
  evaluate({&p, 1}, {&v, 1});
  return v;
}

void VisibleRegion::evaluate(std::span<const std::array<double, 2>> points,
                             std::span<double> values) const {
  require_field("VisibleRegion::evaluate");
  if (values.size() != points.size()) {
    throw InvalidArgument("VisibleRegion::evaluate: values.size() must equal points.size() (" +
                          std::to_string(points.size()) + ", got " +
                          std::to_string(values.size()) + ")");
  }
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (!std::isfinite(points[k][0]) || !std::isfinite(points[k][1])) {
      throw InvalidArgument("VisibleRegion::evaluate: points[" + std::to_string(k) +
                            "] must be finite (got " + std::to_string(points[k][0]) + ", " +
                            std::to_string(points[k][1]) + ")");
    }
  }
  if (points.empty()) return;
  detail::VisibleKernelArgs a;
  a.urgency = urgency_;
  a.urgency_stride = urgency_stride_;
  a.occupied = occupied_;
  a.occupied_stride = occupied_stride_;
  a.geometry = geometry_;
  a.range = params_.range;
  a.rays = params_.rays;
  a.samples = samples_;
  a.du = du_.data();
  a.weight = weight_.data();
  detail::apply_target_from_env();
  detail::visible_evaluate_fast(a, points.data(), static_cast<std::int64_t>(points.size()),
                                values.data());
  // The cells are not scanned in set_field (O(K) there): a non-finite U on
  // a ray shows up here, before it can reach the optimizer.
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (!std::isfinite(values[k])) {
      throw InvalidArgument("VisibleRegion::evaluate: the urgency field holds a non-finite cell "
                            "in sight of points[" +
                            std::to_string(k) + "]");
    }
  }
}

// (R5) -----------------------------------------------------------------------

void VisibleLattice::reset(const VisibleRegion& region, double spacing) {
  if (!region.has_field()) {
    throw InvalidArgument("VisibleLattice::reset: the region has no field (call set_field first)");
  }
  const GridGeometry& g = region.geometry();
  const double r = region.params().range;
  if (!std::isfinite(spacing) || spacing < g.resolution || spacing > r) {
    throw InvalidArgument("VisibleLattice::reset.spacing: must be finite in [resolution, range] = [" +
                          std::to_string(g.resolution) + ", " + std::to_string(r) + "] m (got " +
                          std::to_string(spacing) + ")");
  }
  region_ = &region;
  h_ = spacing;
  ox_ = g.origin_x;
  oy_ = g.origin_y;
  lx_ = static_cast<int>(std::ceil(g.nx * g.resolution / h_ - 1e-9)) + 1;
  ly_ = static_cast<int>(std::ceil(g.ny * g.resolution / h_ - 1e-9)) + 1;
  const std::size_t count = static_cast<std::size_t>(lx_ + 2) * static_cast<std::size_t>(ly_ + 2);
  if (nodes_.size() < count) nodes_.resize(count);
  if (++generation_ == 0) {  // wrapped: invalidate every node explicitly
    for (Node& n : nodes_) n.generation = 0;
    generation_ = 1;
  }
  computed_ = 0;
}

double VisibleLattice::node(int k, int l) const {
  Node& n = nodes_[static_cast<std::size_t>(l + 1) * static_cast<std::size_t>(lx_ + 2) +
                   static_cast<std::size_t>(k + 1)];
  if (n.generation != generation_) {
    n.v = region_->value(ox_ + k * h_, oy_ + l * h_);
    n.generation = generation_;
    ++computed_;
  }
  return n.v;
}

namespace {

// Uniform cubic B-spline basis B_0..B_3 at t ∈ [0, 1] and its derivative.
void bspline_basis(double t, double b[4], double db[4]) {
  const double t2 = t * t, t3 = t2 * t, u = 1.0 - t;
  b[0] = u * u * u / 6.0;
  b[1] = (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0;
  b[2] = (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0;
  b[3] = t3 / 6.0;
  db[0] = -0.5 * u * u;
  db[1] = 1.5 * t2 - 2.0 * t;
  db[2] = -1.5 * t2 + t + 0.5;
  db[3] = 0.5 * t2;
}

}  // namespace

double VisibleLattice::query(double x, double y, double* gx, double* gy) const {
  if (region_ == nullptr) throw InvalidArgument("VisibleLattice::query: call reset first");
  detail::require_finite("VisibleLattice::query", "x", x);
  detail::require_finite("VisibleLattice::query", "y", y);
  const GridGeometry& g = region_->geometry();
  const double u_max = g.nx * g.resolution / h_, v_max = g.ny * g.resolution / h_;
  const double u_raw = (x - ox_) / h_, v_raw = (y - oy_) / h_;
  const double u = std::clamp(u_raw, 0.0, u_max), v = std::clamp(v_raw, 0.0, v_max);
  // Nodes i − 1 … i + 2 exist for i <= L − 2 (then t <= 1, as u <= L − 1).
  const int i = std::min(static_cast<int>(u), lx_ - 2), j = std::min(static_cast<int>(v), ly_ - 2);
  double bu[4], dbu[4], bv[4], dbv[4];
  bspline_basis(u - i, bu, dbu);
  bspline_basis(v - j, bv, dbv);
  double f = 0.0, fu = 0.0, fv = 0.0;
  for (int b = 0; b < 4; ++b) {
    double row = 0.0, row_u = 0.0;
    for (int a = 0; a < 4; ++a) {
      const double n = node(i - 1 + a, j - 1 + b);
      row += n * bu[a];
      row_u += n * dbu[a];
    }
    f += row * bv[b];
    fu += row_u * bv[b];
    fv += row * dbv[b];
  }
  if (gx != nullptr && gy != nullptr) {
    *gx = u_raw == u ? fu / h_ : 0.0;
    *gy = v_raw == v ? fv / h_ : 0.0;
  }
  return f;
}

}  // namespace spot

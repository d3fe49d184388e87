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
#include "kernels/common/parallel.hpp"
#include "kernels/urgency/visible_region_internal.hpp"
#include "spot/error.hpp"
#include "spot/visible_region.hpp"

namespace spot {

void VisibleRegionParams::validate() const {
  constexpr const char* o = "VisibleRegionParams";
  detail::require_positive(o, "range", range);
  if (rays < 16 || rays > kMaxVisibleRays || rays % 16 != 0) {
    throw InvalidArgument(std::string(o) + ".rays: must be a multiple of 16 in [16, " +
                          std::to_string(kMaxVisibleRays) + "] (got " + std::to_string(rays) + ")");
  }
  if (cell != 0.0) detail::require_range(o, "cell", cell, 0.0, range);
  if (step != 0.0) {
    detail::require_positive(o, "step", step);
    if (step > range) {
      throw InvalidArgument(std::string(o) + ".step: must be 0 or in (0, range = " +
                            std::to_string(range) + "] m (got " + std::to_string(step) + ")");
    }
  }
}

int visible_block_cells(const VisibleRegionParams& params, double resolution) {
  if (!(params.cell > 0.0) || !(resolution > 0.0)) return 1;
  return std::max(1, static_cast<int>(std::lround(std::min(params.cell / resolution, 65536.0))));
}

namespace detail {

GridGeometry visible_blocks_geometry(const GridGeometry& g, int c) {
  GridGeometry b = g;
  b.resolution = g.resolution * c;
  b.nx = (g.nx + c - 1) / c;
  b.ny = (g.ny + c - 1) / c;
  return b;
}

void require_visible_grids(const char* where, ConstGridView urgency, ConstGridView occupied) {
  if (urgency.empty() || urgency.data() == nullptr || occupied.empty() ||
      occupied.data() == nullptr) {
    throw InvalidArgument(std::string(where) + ": urgency and occupied must not be empty");
  }
  const GridGeometry& g = urgency.geometry();
  const GridGeometry& go = occupied.geometry();
  if (go.nx != g.nx || go.ny != g.ny || go.origin_x != g.origin_x || go.origin_y != g.origin_y ||
      go.resolution != g.resolution) {
    throw InvalidArgument(std::string(where) +
                          ": occupied must have urgency's geometry (origin, resolution, size)");
  }
  if (urgency.stride() < g.nx || occupied.stride() < g.nx) {
    throw InvalidArgument(std::string(where) + ": strides must be >= nx");
  }
  g.validate();
}

void visible_tables(const char* where, const GridGeometry& g, const VisibleRegionParams& params,
                    std::vector<std::int32_t>& du, std::vector<float>& weight, double* step_m) {
  params.validate();
  g.validate();
  const double step = params.step > 0.0 ? params.step : g.resolution;
  const double m_real = std::floor(params.range / step + 1e-9);
  if (m_real > kMaxVisibleSamples) {
    throw InvalidArgument(std::string(where) +
                          ": range/step must be <= " + std::to_string(kMaxVisibleSamples) +
                          " samples per ray (got " + std::to_string(m_real) + ")");
  }
  const double range_cells = std::ceil(params.range / g.resolution);
  if (std::max(g.nx, g.ny) + 2.0 * range_cells + 4.0 > kVisibleMaxCells) {
    throw InvalidArgument(
        std::string(where) + ": the window's side plus twice the range must be at most " +
        std::to_string(kVisibleMaxCells) + " cells (got " + std::to_string(std::max(g.nx, g.ny)) +
        " + 2 x " + std::to_string(range_cells) + ")");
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

namespace {

// Block row jb of (R4): Ū = the mean of max(U, 0) over the block's cells, or
// kVisibleWall when one of them is occupied. Returns false at a non-finite
// urgency cell (its index into *bad_i, *bad_j).
bool block_row(ConstGridView u, ConstGridView occ, int c, int jb, int nbx, float* out, int* bad_i,
               int* bad_j) {
  const int nx = u.nx(), ny = u.ny();
  const int j0 = jb * c, j1 = std::min(ny, j0 + c);
  for (int ib = 0; ib < nbx; ++ib) {
    const int i0 = ib * c, i1 = std::min(nx, i0 + c);
    float sum = 0.0f;
    bool wall = false;
    for (int j = j0; j < j1; ++j) {
      const float* ur = u.row(j);
      const float* orow = occ.row(j);
      for (int i = i0; i < i1; ++i) {
        const float v = ur[i];
        if (!std::isfinite(v)) {
          *bad_i = i;
          *bad_j = j;
          return false;
        }
        sum += std::max(v, 0.0f);
        wall = wall || orow[i] >= 0.5f;
      }
    }
    out[ib] = wall ? detail::kVisibleWall : sum / static_cast<float>((i1 - i0) * (j1 - j0));
  }
  return true;
}

}  // namespace

void VisibleRegion::set_field(ConstGridView urgency, ConstGridView occupied,
                              const VisibleRegionParams& params) {
  constexpr const char* where = "VisibleRegion::set_field";
  detail::require_visible_grids(where, urgency, occupied);
  params.validate();
  const GridGeometry& g = urgency.geometry();
  const int c = visible_block_cells(params, g.resolution);
  const GridGeometry b = detail::visible_blocks_geometry(g, c);
  has_field_ = false;
  detail::visible_tables(where, b, params, du_, weight_, &step_);
  const std::size_t count = static_cast<std::size_t>(b.nx) * static_cast<std::size_t>(b.ny);
  if (blocks_.size() < count) blocks_.resize(count);
  float* out = blocks_.data();
  // Block rows are independent: the same values serial or in a team. No
  // region at one thread (libgomp allocates a team for each one entered).
  int bad = -1, bad_i = 0, bad_j = 0;
  if (g.cells() >= 65536 && detail::team_worthwhile()) {
#pragma omp parallel for schedule(static)
    for (int jb = 0; jb < b.ny; ++jb) {
      int bi = 0, bj = 0;
      if (!block_row(urgency, occupied, c, jb, b.nx, out + static_cast<std::size_t>(jb) * b.nx, &bi,
                     &bj)) {
#pragma omp critical(spot_visible_bad_cell)
        if (bad < 0 || jb < bad) {
          bad = jb;
          bad_i = bi;
          bad_j = bj;
        }
      }
    }
  } else {
    for (int jb = 0; jb < b.ny && bad < 0; ++jb) {
      if (!block_row(urgency, occupied, c, jb, b.nx, out + static_cast<std::size_t>(jb) * b.nx,
                     &bad_i, &bad_j)) {
        bad = jb;
      }
    }
  }
  if (bad >= 0) {
    throw InvalidArgument(std::string(where) + ": urgency must be finite (cell (" +
                          std::to_string(bad_i) + ", " + std::to_string(bad_j) +
                          ") is NaN or Inf)");
  }
  geometry_ = g;
  blocks_geometry_ = b;
  params_ = params;
  samples_ = static_cast<int>(weight_.size());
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
                          std::to_string(points.size()) + ", got " + std::to_string(values.size()) +
                          ")");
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
  a.blocks = blocks_.data();
  a.geometry = blocks_geometry_;
  a.range = params_.range;
  a.rays = params_.rays;
  a.samples = samples_;
  a.du = du_.data();
  a.weight = weight_.data();
  detail::apply_target_from_env();
  detail::visible_evaluate_fast(a, points.data(), static_cast<std::int64_t>(points.size()),
                                values.data());
}

// (R5) -----------------------------------------------------------------------

void VisibleLattice::reset(const VisibleRegion& region, double spacing) {
  if (!region.has_field()) {
    throw InvalidArgument("VisibleLattice::reset: the region has no field (call set_field first)");
  }
  const GridGeometry& g = region.geometry();
  const double r = region.params().range;
  if (!std::isfinite(spacing) || spacing < g.resolution || spacing > r) {
    throw InvalidArgument(
        "VisibleLattice::reset.spacing: must be finite in [resolution, range] = [" +
        std::to_string(g.resolution) + ", " + std::to_string(r) + "] m (got " +
        std::to_string(spacing) + ")");
  }
  region_ = &region;
  h_ = spacing;
  inv_h_ = 1.0 / spacing;
  ox_ = g.origin_x;
  oy_ = g.origin_y;
  u_max_ = g.nx * g.resolution / h_;
  v_max_ = g.ny * g.resolution / h_;
  lx_ = static_cast<int>(std::ceil(g.nx * g.resolution / h_ - 1e-9)) + 1;
  ly_ = static_cast<int>(std::ceil(g.ny * g.resolution / h_ - 1e-9)) + 1;
  const std::size_t nodes = static_cast<std::size_t>(lx_ + 2) * static_cast<std::size_t>(ly_ + 2);
  const std::size_t cells = static_cast<std::size_t>(lx_) * static_cast<std::size_t>(ly_);
  if (values_.size() < nodes) {
    values_.resize(nodes);
    node_gen_.resize(nodes, 0);
  }
  if (cell_gen_.size() < cells) cell_gen_.resize(cells, 0);
  if (++generation_ == 0) {  // wrapped: invalidate everything explicitly
    std::fill(node_gen_.begin(), node_gen_.end(), 0u);
    std::fill(cell_gen_.begin(), cell_gen_.end(), 0u);
    generation_ = 1;
  }
  computed_ = 0;
}

std::size_t VisibleLattice::cell_nodes(int i, int j) const {
  const std::size_t row = static_cast<std::size_t>(lx_ + 2);
  const std::size_t first = static_cast<std::size_t>(j) * row + static_cast<std::size_t>(i);
  std::uint32_t& cell = cell_gen_[static_cast<std::size_t>(j) * lx_ + static_cast<std::size_t>(i)];
  if (cell != generation_) {
    for (int b = 0; b < 4; ++b) {
      for (int a = 0; a < 4; ++a) {
        const std::size_t n = first + static_cast<std::size_t>(b) * row + a;
        if (node_gen_[n] != generation_) {
          // Node (i − 1 + a, j − 1 + b).
          values_[n] = region_->value(ox_ + (i - 1 + a) * h_, oy_ + (j - 1 + b) * h_);
          node_gen_[n] = generation_;
          ++computed_;
        }
      }
    }
    cell = generation_;
  }
  return first;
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
  if (!std::isfinite(x) || !std::isfinite(y)) [[unlikely]] {
    detail::require_finite("VisibleLattice::query", "x", x);
    detail::require_finite("VisibleLattice::query", "y", y);
  }
  const double u_raw = (x - ox_) * inv_h_, v_raw = (y - oy_) * inv_h_;
  const double u = std::clamp(u_raw, 0.0, u_max_), v = std::clamp(v_raw, 0.0, v_max_);
  // Nodes i − 1 … i + 2 exist for i <= L − 2 (then t <= 1, as u <= L − 1).
  const int i = std::min(static_cast<int>(u), lx_ - 2), j = std::min(static_cast<int>(v), ly_ - 2);
  double bu[4], dbu[4], bv[4], dbv[4];
  bspline_basis(u - i, bu, dbu);
  bspline_basis(v - j, bv, dbv);
  const double* n = values_.data() + cell_nodes(i, j);
  const std::size_t row = static_cast<std::size_t>(lx_ + 2);
  double f = 0.0, fu = 0.0, fv = 0.0;
  for (int b = 0; b < 4; ++b, n += row) {
    const double r = n[0] * bu[0] + n[1] * bu[1] + n[2] * bu[2] + n[3] * bu[3];
    const double r_u = n[0] * dbu[0] + n[1] * dbu[1] + n[2] * dbu[2] + n[3] * dbu[3];
    f += r * bv[b];
    fu += r_u * bv[b];
    fv += r * dbv[b];
  }
  if (gx != nullptr && gy != nullptr) {
    *gx = u_raw == u ? fu * inv_h_ : 0.0;
    *gy = v_raw == v ? fv * inv_h_ : 0.0;
  }
  return f;
}

}  // namespace spot

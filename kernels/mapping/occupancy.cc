// The occupancy map (include/spot/occupancy.hpp, docs/model.md (M1)–(M3)):
// the parameters and the validation, the constructor (log-odds levels, the
// inflation disk), window shifts, the end of a frame (M1), the queries and
// masks, and the inflation's row buffers. The integration of depth frames
// (M2) and the inflation (M3): fast in occupancy_simd.cc, references in
// occupancy_reference.cc; what they share in occupancy_internal.hpp.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "kernels/common/parallel.hpp"
#include "kernels/mapping/occupancy_internal.hpp"
#include "spot/error.hpp"
#include "spot/occupancy.hpp"

namespace spot {

namespace {

using occupancy_detail::inflation_r2;
using occupancy_detail::kParallelMinCells;
using occupancy_detail::validate_output;

using detail::fail;

double logit(double p) { return std::log(p / (1.0 - p)); }

}  // namespace

namespace occupancy_detail {

// R² of (M3) in cells², and R = floor(sqrt(R²)) capped at the grid's larger
// side (offsets beyond it cannot reach an occupied cell). R² is capped at
// (2·kMaxGridSide)², which already covers every offset within a grid.
std::int64_t inflation_r2(const OccupancyParams& p, double res) {
  const double r = p.inflation_radius / res;
  const double cap = 4.0 * kMaxGridSide * kMaxGridSide;
  return static_cast<std::int64_t>(std::floor(std::min(r * r * (1.0 + 1e-9), cap)));
}

void validate_frame(const char* function, const float* depth, int row_stride,
                    const DepthIntrinsics& intrinsics, const CameraPose3D& pose) {
  intrinsics.validate();
  if (depth == nullptr) fail(function, "depth", "must not be null", 0.0);
  if (row_stride < intrinsics.width) {
    fail(function, "row_stride", "must be >= intrinsics.width", row_stride);
  }
  detail::require_finite("CameraPose3D", "x", pose.x);
  detail::require_finite("CameraPose3D", "y", pose.y);
  detail::require_finite("CameraPose3D", "z", pose.z);
  detail::require_finite("CameraPose3D", "yaw", pose.yaw);
}

void validate_output(const char* function, GridView out, const GridGeometry& g) {
  if (out.nx() != g.nx) fail(function, "out", "nx must equal the map's nx", out.nx());
  if (out.ny() != g.ny) fail(function, "out", "ny must equal the map's ny", out.ny());
  if (out.empty()) return;
  if (out.data() == nullptr) fail(function, "out", "data must not be null", 0.0);
  if (out.stride() < out.nx()) fail(function, "out", "stride must be >= nx", out.stride());
}

}  // namespace occupancy_detail

namespace {

int inflation_cells(std::int64_t r2, const GridGeometry& g) {
  auto r = static_cast<std::int64_t>(std::floor(std::sqrt(static_cast<double>(r2))));
  while (r * r > r2) --r;
  while ((r + 1) * (r + 1) <= r2) ++r;
  return static_cast<int>(std::min<std::int64_t>(r, std::max(g.nx, g.ny)));
}

}  // namespace

void OccupancyParams::validate() const {
  constexpr double kP = 1e-6;
  if (!(std::isfinite(p_hit) && p_hit > 0.5 && p_hit <= 1.0 - kP)) {
    fail("OccupancyParams", "p_hit", "must be finite and in (0.5, 0.999999]", p_hit);
  }
  if (!(std::isfinite(p_miss) && p_miss >= kP && p_miss < 0.5)) {
    fail("OccupancyParams", "p_miss", "must be finite and in [1e-06, 0.5)", p_miss);
  }
  if (!(std::isfinite(p_min) && p_min >= kP && p_min < 0.5)) {
    fail("OccupancyParams", "p_min", "must be finite and in [1e-06, 0.5)", p_min);
  }
  if (!(std::isfinite(p_max) && p_max > 0.5 && p_max <= 1.0 - kP)) {
    fail("OccupancyParams", "p_max", "must be finite and in (0.5, 0.999999]", p_max);
  }
  if (!(std::isfinite(p_occupied) && p_occupied >= 0.5 && p_occupied < p_max)) {
    fail("OccupancyParams", "p_occupied", "must be finite and in [0.5, p_max)", p_occupied);
  }
  detail::require_finite("OccupancyParams", "z_min", z_min);
  if (!(std::isfinite(z_max) && z_max >= z_min)) {
    fail("OccupancyParams", "z_max", "must be finite and >= z_min", z_max);
  }
  detail::require_range("OccupancyParams", "inflation_radius", inflation_radius, 0.0, 100.0);
  if (!(std::isfinite(max_range) && max_range > 0.0 && max_range <= kMaxCameraRange)) {
    fail("OccupancyParams", "max_range", "must be finite and in (0, 1e+06]", max_range);
  }
}

OccupancyMap::OccupancyMap(const GridGeometry& geometry, const OccupancyParams& params)
    : params_(params) {
  geometry.validate();
  params.validate();
  l_hit_ = static_cast<float>(logit(params.p_hit));
  l_miss_ = static_cast<float>(logit(params.p_miss));
  l_min_ = static_cast<float>(logit(params.p_min));
  l_max_ = static_cast<float>(logit(params.p_max));
  l_occupied_ = static_cast<float>(logit(params.p_occupied));
  log_odds_.reshape(geometry, kUnknownLogOdds);
  // Frame states use the log-odds grid's layout (cell j·stride + i).
  const auto cells = static_cast<std::size_t>(log_odds_.stride()) * geometry.ny;
  state_.assign(cells, kUntouched);
  touched_.reserve(static_cast<std::size_t>(geometry.cells()));
  const auto ray_capacity = static_cast<std::size_t>(geometry.nx) + geometry.ny + 1;
  ray_cells_.resize(ray_capacity);
  ray_exit_.resize(ray_capacity);
  // Inflation scratch: margins of R (rounded up to 16) on both sides, set to
  // R + 1 once; the sweeps only write the interior.
  const std::int64_t r2 = inflation_r2(params, geometry.resolution);
  inflation_cells_ = inflation_cells(r2, geometry);
  const int r = inflation_cells_;
  inflation_width_.resize(2 * static_cast<std::size_t>(r) + 1);
  for (int di = -r; di <= r; ++di) {
    const std::int64_t rest = r2 - static_cast<std::int64_t>(di) * di;
    auto w = static_cast<std::int64_t>(std::floor(std::sqrt(static_cast<double>(rest))));
    while (w * w > rest) --w;
    while ((w + 1) * (w + 1) <= rest) ++w;
    inflation_width_[di + r] = static_cast<float>(std::min<std::int64_t>(w, r));
  }
  reserve_inflation_rows(omp_get_max_threads());
}

void OccupancyMap::shift(WindowShift s) { log_odds_.shift(s, kUnknownLogOdds); }

WindowShift OccupancyMap::recentre(double x, double y, int hysteresis_cells) {
  detail::require_finite("OccupancyMap::recentre", "x", x);
  detail::require_finite("OccupancyMap::recentre", "y", y);
  const WindowShift s = window_shift_to_centre(geometry(), x, y, hysteresis_cells);
  shift(s);
  return s;
}

void OccupancyMap::begin_frame() { touched_.clear(); }

// (M1): l ← clamp((unknown ? 0 : l) + (hit ? l_hit : l_miss), l_min, l_max),
// once per touched cell; the cell's state goes back to untouched.
void OccupancyMap::end_frame() {
  float* const cells = log_odds_.data();
  for (const std::int32_t c : touched_) {
    float& l = cells[c];
    const float base = l == kUnknownLogOdds ? 0.0f : l;
    const float step = state_[c] == kHit ? l_hit_ : l_miss_;
    l = std::clamp(base + step, l_min_, l_max_);
    state_[c] = kUntouched;
  }
  touched_.clear();
}

bool OccupancyMap::is_unknown(int i, int j) const {
  return !geometry().contains(i, j) || log_odds_(i, j) == kUnknownLogOdds;
}

bool OccupancyMap::is_occupied(int i, int j) const {
  return geometry().contains(i, j) && log_odds_(i, j) > l_occupied_;
}

double OccupancyMap::occupancy_probability(int i, int j) const {
  if (is_unknown(i, j)) return 0.5;
  return 1.0 / (1.0 + std::exp(-static_cast<double>(log_odds_(i, j))));
}

void OccupancyMap::occupied_mask(GridView out) const {
  validate_output("OccupancyMap::occupied_mask", out, geometry());
  // Row by row with restrict pointers, so that the compiler vectorises it
  // (cell by cell through is_occupied it was much slower: docs/performance.md,
  // "History").
  const float threshold = l_occupied_;
  // Bandwidth-bound: both threads' memory bandwidth for a large grid.
  const auto row = [&](int j) {
    const float* __restrict l = log_odds_.row(j);
    float* __restrict o = out.row(j);
    for (int i = 0; i < out.nx(); ++i) o[i] = l[i] > threshold ? 1.0f : 0.0f;
  };
  // No region at one thread (libgomp allocates a team for each one entered).
  if (geometry().cells() >= kParallelMinCells && detail::team_worthwhile()) {
#pragma omp parallel for schedule(static)
    for (int j = 0; j < out.ny(); ++j) row(j);
  } else {
    for (int j = 0; j < out.ny(); ++j) row(j);
  }
}

void OccupancyMap::unknown_mask(GridView out) const {
  validate_output("OccupancyMap::unknown_mask", out, geometry());
  for (int j = 0; j < out.ny(); ++j) {
    for (int i = 0; i < out.nx(); ++i) out(i, j) = is_unknown(i, j) ? 1.0f : 0.0f;
  }
}

// Per thread: the row buffer (margins, interior) and a zero row.
std::ptrdiff_t OccupancyMap::inflation_row_stride() const {
  return 2 * padded_stride(inflation_cells_) + 2 * padded_stride(nx());
}

// One row buffer per thread, each starting on a cache line (16 floats of
// slack): margins and interior set to R + 1 (the margins keep that value,
// the kernel writes the interior only), then a row of zeros. Also the
// per-thread row pointers. The layout depends on where the vector's storage
// starts, so a copied map lays it out again.
void OccupancyMap::reserve_inflation_rows(int threads) {
  const std::ptrdiff_t rs = inflation_row_stride();
  const auto need = static_cast<std::size_t>(rs) * threads + 16;
  const bool grow = inflation_rows_.size() < need;
  if (grow) inflation_rows_.resize(need);
  float* base = aligned_rows();
  if (grow || base != inflation_rows_base_) {
    std::fill(inflation_rows_.begin(), inflation_rows_.end(),
              static_cast<float>(inflation_cells_ + 1));
    const auto capacity =
        rs > 0 ? static_cast<std::ptrdiff_t>((inflation_rows_.size() - 16) / rs) : 0;
    const std::ptrdiff_t columns = padded_stride(nx());
    for (std::ptrdiff_t t = 0; t < capacity; ++t) {
      std::fill_n(base + t * rs + rs - columns, columns, 0.0f);
    }
    inflation_rows_base_ = base;
  }
  const auto pointers = static_cast<std::size_t>(2 * inflation_cells_ + 1) * threads;
  if (inflation_row_pointers_.size() < pointers) inflation_row_pointers_.resize(pointers);
}

float* OccupancyMap::aligned_rows() {
  const auto a = reinterpret_cast<std::uintptr_t>(inflation_rows_.data());
  return inflation_rows_.data() + ((64 - a % 64) % 64) / sizeof(float);
}

}  // namespace spot

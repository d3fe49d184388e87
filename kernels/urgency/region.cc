// Disk sums and contour gradients (include/spot/region.hpp, docs/model.md R1,
// R2): the public entry of DiskIntegrator — validation, the per-field tables
// (row prefix sums, the bordered copy of U, the contour table) and the call
// into the Highway body (region_simd.cc); the definitions are in
// region_reference.cc.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <string>

#include "kernels/common/dispatch_internal.hpp"
#include "kernels/common/parallel.hpp"
#include "kernels/urgency/region_internal.hpp"
#include "spot/error.hpp"
#include "spot/region.hpp"

namespace spot {

namespace {

// Prefix sums of kRows consecutive rows starting at j, interleaved so that
// the additions of different rows overlap (one row alone is a dependency
// chain): S_j[0] = 0, S_j[i + 1] = S_j[i] + U(i, j), S_j[nx + 1] = S_j[nx].
// Also copies the rows into the quad table (detail::DiskKernelArgs::quads):
// row j is stored row jj = j + 1 of the bordered copy (cell i at stored
// column i + 1, edge cells replicated left and right), that is the upper
// rows of row pair j and the lower rows of row pair j + 1 (field_stride
// cells per stored row, 2·field_stride floats per row pair).
template <int kRows>
void PrefixRows(ConstGridView u, int j, double* prefix, std::ptrdiff_t prefix_stride, float* quads,
                std::ptrdiff_t field_stride) {
  const int nx = u.nx();
  const float* src[kRows];
  double* dst[kRows];
  float* lower[kRows];  // stored column ii of the row at lower[r][2·ii]
  float* upper[kRows];
  double sum[kRows];
  for (int r = 0; r < kRows; ++r) {
    src[r] = u.row(j + r);
    dst[r] = prefix + static_cast<std::ptrdiff_t>(j + r) * prefix_stride;
    lower[r] = quads + 2 * static_cast<std::ptrdiff_t>(j + r + 1) * field_stride;
    upper[r] = quads + 2 * static_cast<std::ptrdiff_t>(j + r) * field_stride + 1;
    sum[r] = 0.0;
    dst[r][0] = 0.0;
  }
  for (int i = 0; i < nx; ++i) {
    for (int r = 0; r < kRows; ++r) {
      const float v = src[r][i];
      lower[r][2 * (i + 1)] = v;
      upper[r][2 * (i + 1)] = v;
      sum[r] += static_cast<double>(v);
      dst[r][i + 1] = sum[r];
    }
  }
  for (int r = 0; r < kRows; ++r) {
    dst[r][nx + 1] = sum[r];
    lower[r][0] = upper[r][0] = src[r][0];
    lower[r][2 * (nx + 1)] = upper[r][2 * (nx + 1)] = src[r][nx - 1];
  }
}

}  // namespace

void DiskIntegrator::set_field(ConstGridView urgency, const DiskParams& params) {
  params.validate();
  const GridGeometry& g = urgency.geometry();
  g.validate();
  if (urgency.empty() || urgency.data() == nullptr) {
    throw InvalidArgument("DiskIntegrator::set_field: urgency grid must not be empty (got " +
                          std::to_string(g.nx) + " x " + std::to_string(g.ny) + ")");
  }
  if (urgency.stride() < g.nx) {
    throw InvalidArgument("DiskIntegrator::set_field: urgency stride must be >= nx (got " +
                          std::to_string(urgency.stride()) + ")");
  }
  detail::require_range("DiskParams", "radius (cells of the grid)", params.radius / g.resolution,
                        0.0, kMaxDiskRadiusCells);
  has_field_ = false;
  geometry_ = g;
  prefix_stride_ = (g.nx + 2 + 7) / 8 * 8;
  field_stride_ = g.nx + 2;
  prefix_.resize(static_cast<std::size_t>(prefix_stride_) * g.ny);
  quads_.resize(static_cast<std::size_t>(2 * field_stride_) * (g.ny + 1));

  constexpr int kInterleave = 4;
  const int groups = (g.ny + kInterleave - 1) / kInterleave;
  double* prefix = prefix_.data();
  float* quads = quads_.data();
  const std::ptrdiff_t ps = prefix_stride_, fs = field_stride_;
  const auto rows = [&](int group) {
    const int j = group * kInterleave;
    if (j + kInterleave <= g.ny) {
      PrefixRows<kInterleave>(urgency, j, prefix, ps, quads, fs);
    } else {
      for (int jj = j; jj < g.ny; ++jj) PrefixRows<1>(urgency, jj, prefix, ps, quads, fs);
    }
  };
  // Groups are independent. No region at one thread (libgomp allocates a
  // team for each one entered).
  if (g.cells() >= 65536 && detail::team_worthwhile()) {
#pragma omp parallel for schedule(static)
    for (int group = 0; group < groups; ++group) rows(group);
  } else {
    for (int group = 0; group < groups; ++group) rows(group);
  }
  // Border rows replicate the first and last rows (corners included): the
  // lower rows of row pair 0 and the upper rows of row pair ny.
  float* last = quads + 2 * g.ny * fs;
  for (std::ptrdiff_t ii = 0; ii < fs; ++ii) {
    quads[2 * ii] = quads[2 * ii + 1];
    last[2 * ii + 1] = last[2 * ii];
  }
  // A non-finite cell makes its row's total non-finite (sums of floats in
  // double cannot overflow).
  for (int j = 0; j < g.ny; ++j) {
    const double total = prefix_[static_cast<std::size_t>(j) * ps + g.nx];
    if (!std::isfinite(total)) {
      throw InvalidArgument("DiskIntegrator::set_field: urgency must be finite (row " +
                            std::to_string(j) + " holds a NaN or Inf)");
    }
  }
  params_ = params;
  build_tables();
  has_field_ = true;
}

void DiskIntegrator::set_params(const DiskParams& params) {
  require_field("DiskIntegrator::set_params");
  params.validate();
  detail::require_range("DiskParams", "radius (cells of the grid)",
                        params.radius / geometry_.resolution, 0.0, kMaxDiskRadiusCells);
  params_ = params;
  build_tables();
}

void DiskIntegrator::build_tables() {
  bands_per_row_ = disk_bands_per_row(params_, geometry_.resolution);
  const int n = disk_contour_points(params_, geometry_.resolution);
  const std::ptrdiff_t padded =
      (n + detail::kContourPad - 1) / detail::kContourPad * detail::kContourPad;
  contour_n_ = n;
  contour_padded_ = padded;
  contour_table_.assign(static_cast<std::size_t>(4 * padded), 0.0f);
  float* off_x = contour_table_.data();
  float* off_y = off_x + padded;
  float* w_x = off_y + padded;
  float* w_y = w_x + padded;
  const double r_cells = params_.radius / geometry_.resolution;
  for (int k = 0; k < n; ++k) {
    const double theta = 2.0 * std::numbers::pi * k / n;
    const double c = std::cos(theta), s = std::sin(theta);
    off_x[k] = static_cast<float>(r_cells * c);
    off_y[k] = static_cast<float>(r_cells * s);
    w_x[k] = static_cast<float>(c);
    w_y[k] = static_cast<float>(s);
  }
}

void DiskIntegrator::require_field(const char* where) const {
  if (!has_field_) throw InvalidArgument(std::string(where) + ": set_field() has not been called");
}

double DiskIntegrator::disk_value(double cx, double cy) const {
  detail::require_finite("DiskIntegrator::disk_value", "cx", cx);
  detail::require_finite("DiskIntegrator::disk_value", "cy", cy);
  double value = 0.0;
  const std::array<double, 2> c{cx, cy};
  evaluate({&c, 1}, {&value, 1}, {});
  return value;
}

std::array<double, 2> DiskIntegrator::contour_gradient(double cx, double cy) const {
  detail::require_finite("DiskIntegrator::contour_gradient", "cx", cx);
  detail::require_finite("DiskIntegrator::contour_gradient", "cy", cy);
  std::array<double, 2> gradient{0.0, 0.0};
  const std::array<double, 2> c{cx, cy};
  evaluate({&c, 1}, {}, {&gradient, 1});
  return gradient;
}

void DiskIntegrator::evaluate(std::span<const std::array<double, 2>> centres,
                              std::span<double> values,
                              std::span<std::array<double, 2>> gradients) const {
  evaluate_on(false, centres, values, gradients);
}

void detail::disk_evaluate_gathers(const DiskIntegrator& integrator,
                                   std::span<const std::array<double, 2>> centres,
                                   std::span<double> values,
                                   std::span<std::array<double, 2>> gradients) {
  integrator.evaluate_on(true, centres, values, gradients);
}

void DiskIntegrator::evaluate_on(bool gathers, std::span<const std::array<double, 2>> centres,
                                 std::span<double> values,
                                 std::span<std::array<double, 2>> gradients) const {
  require_field("DiskIntegrator::evaluate");
  const std::size_t n = centres.size();
  if (!values.empty() && values.size() != n) {
    throw InvalidArgument("DiskIntegrator::evaluate: values.size() must be 0 or " +
                          std::to_string(n) + " (got " + std::to_string(values.size()) + ")");
  }
  if (!gradients.empty() && gradients.size() != n) {
    throw InvalidArgument("DiskIntegrator::evaluate: gradients.size() must be 0 or " +
                          std::to_string(n) + " (got " + std::to_string(gradients.size()) + ")");
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(centres[k][0]) || !std::isfinite(centres[k][1])) {
      throw InvalidArgument("DiskIntegrator::evaluate: centres[" + std::to_string(k) +
                            "] must be finite (got " + std::to_string(centres[k][0]) + ", " +
                            std::to_string(centres[k][1]) + ")");
    }
  }
  if (n == 0 || (values.empty() && gradients.empty())) return;

  detail::DiskKernelArgs a;
  a.prefix = prefix_.data();
  a.prefix_stride = prefix_stride_;
  a.quads = quads_.data();
  a.field_stride = field_stride_;
  a.nx = geometry_.nx;
  a.ny = geometry_.ny;
  a.origin_x = geometry_.origin_x;
  a.origin_y = geometry_.origin_y;
  a.resolution = geometry_.resolution;
  a.radius = params_.radius;
  a.offset_x = contour_table_.data();
  a.offset_y = a.offset_x + contour_padded_;
  a.weight_x = a.offset_y + contour_padded_;
  a.weight_y = a.weight_x + contour_padded_;
  a.contour_padded = contour_padded_;
  a.bands_per_row = bands_per_row_;
  a.series_exact = params_.radius * bands_per_row_ >= 32.0 * geometry_.resolution;
  a.contour_scale = 2.0 * std::numbers::pi * params_.radius / contour_n_;
  a.gathers = gathers;

  detail::apply_target_from_env();
  detail::disk_evaluate_fast(a, centres.data(), static_cast<std::int64_t>(n),
                             values.empty() ? nullptr : values.data(),
                             gradients.empty() ? nullptr : gradients.data());
}

}  // namespace spot

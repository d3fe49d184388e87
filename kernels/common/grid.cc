// Owning grid, window shifts and geometry validation (include/spot/grid.hpp).
#include "spot/grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>

#include "spot/error.hpp"

namespace spot {

void GridGeometry::validate() const {
  detail::require_positive("GridGeometry", "resolution", resolution);
  detail::require_finite("GridGeometry", "origin_x", origin_x);
  detail::require_finite("GridGeometry", "origin_y", origin_y);
  detail::require_range("GridGeometry", "nx", nx, 0, kMaxGridSide);
  detail::require_range("GridGeometry", "ny", ny, 0, kMaxGridSide);
}

namespace {
// floor(c) as an int, saturated at ±2^30 (NaN: −2^30): far outside any grid
// (kMaxGridSide), and far from int's limits so callers may add offsets.
int saturated_cell(double c) {
  constexpr double kFar = 1 << 30;
  if (!(c > -kFar)) return -(1 << 30);
  if (c >= kFar) return 1 << 30;
  return static_cast<int>(std::floor(c));
}
}  // namespace

int GridGeometry::cell_x(double x) const { return saturated_cell((x - origin_x) / resolution); }
int GridGeometry::cell_y(double y) const { return saturated_cell((y - origin_y) / resolution); }

WindowShift window_shift_to_centre(const GridGeometry& g, double x, double y,
                                   int hysteresis_cells) {
  WindowShift s;
  const int ci = g.cell_x(x), cj = g.cell_y(y);
  const int di = ci - g.nx / 2, dj = cj - g.ny / 2;
  if (std::abs(di) > hysteresis_cells) s.di = di;
  if (std::abs(dj) > hysteresis_cells) s.dj = dj;
  return s;
}

void Grid::AlignedFree::operator()(float* p) const { std::free(p); }

Grid::Grid(const GridGeometry& geometry, float value) { reshape(geometry, value); }

Grid::Grid(const Grid& other) { *this = other; }

Grid& Grid::operator=(const Grid& other) {
  if (this == &other) return *this;
  reshape(other.geometry_, 0.0f);
  if (other.data_ && capacity_ > 0) {
    std::memcpy(data_.get(), other.data_.get(),
                sizeof(float) * static_cast<std::size_t>(stride_) * geometry_.ny);
  }
  return *this;
}

void Grid::reshape(const GridGeometry& geometry, float value) {
  geometry.validate();
  const std::ptrdiff_t stride = padded_stride(geometry.nx);
  const std::size_t need = static_cast<std::size_t>(stride) * geometry.ny;
  if (need > capacity_) {
    const std::size_t bytes = std::max<std::size_t>(need * sizeof(float), kGridAlignment);
    void* p = std::aligned_alloc(kGridAlignment,
                                 (bytes + kGridAlignment - 1) / kGridAlignment * kGridAlignment);
    if (p == nullptr) throw std::bad_alloc();
    data_.reset(static_cast<float*>(p));
    capacity_ = need;
  }
  stride_ = stride;
  geometry_ = geometry;
  if (capacity_ > 0) std::fill_n(data_.get(), capacity_, 0.0f);
  fill(value);
}

void Grid::fill(float value) {
  for (int j = 0; j < geometry_.ny; ++j) std::fill_n(row(j), geometry_.nx, value);
}

void Grid::shift(WindowShift s, float entering_value) {
  const int nx = geometry_.nx, ny = geometry_.ny;
  geometry_.origin_x += s.di * geometry_.resolution;
  geometry_.origin_y += s.dj * geometry_.resolution;
  if (s.none() || nx == 0 || ny == 0) return;
  if (std::abs(s.di) >= nx || std::abs(s.dj) >= ny) {
    fill(entering_value);
    return;
  }
  // Source columns [i0 + di, i1 + di) land on [i0, i1).
  const int i0 = std::max(0, -s.di), i1 = std::min(nx, nx - s.di);
  const std::size_t kept = static_cast<std::size_t>(i1 - i0);
  auto move_row = [&](int j) {
    float* dst = row(j);
    const float* src = row(j + s.dj);
    std::memmove(dst + i0, src + i0 + s.di, kept * sizeof(float));
    std::fill(dst, dst + i0, entering_value);
    std::fill(dst + i1, dst + nx, entering_value);
  };
  // Walk rows so that a source row is read before it is overwritten.
  if (s.dj >= 0) {
    for (int j = 0; j + s.dj < ny; ++j) move_row(j);
    for (int j = ny - s.dj; j < ny; ++j) std::fill_n(row(j), nx, entering_value);
  } else {
    for (int j = ny - 1; j + s.dj >= 0; --j) move_row(j);
    for (int j = 0; j < -s.dj; ++j) std::fill_n(row(j), nx, entering_value);
  }
}

}  // namespace spot

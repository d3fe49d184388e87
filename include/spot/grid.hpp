// spot/grid.hpp — 2-D float32 grids over the horizontal plane.
//
// Layout (SPEC 2): nx × ny cells of side `resolution`; cell (i, j) has its
// centre at origin + ((i + 0.5)·res, (j + 0.5)·res); row-major (i fastest),
// each row padded to a 64-byte multiple, rows 64-byte aligned. Grid owns its
// storage; GridView / ConstGridView are non-owning views over caller memory
// (the kernels take views, so they never copy what the caller already has).
// Fields are densities: a region value is Σ value·res².
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "spot/export.hpp"

namespace spot SPOT_API {

// Largest side a grid may have (cells). 8192² floats is 256 MiB.
inline constexpr int kMaxGridSide = 8192;
// Row alignment and padding in bytes.
inline constexpr std::size_t kGridAlignment = 64;

// Row stride (in floats) for a grid of width nx: nx rounded up to 16 floats.
constexpr std::ptrdiff_t padded_stride(int nx) {
  return (static_cast<std::ptrdiff_t>(nx) + 15) / 16 * 16;
}

struct GridGeometry {
  double origin_x = 0.0;    // m, world x of the lower-left corner of cell (0, 0)
  double origin_y = 0.0;    // m, world y of that corner
  double resolution = 0.1;  // m, side of a cell
  int nx = 0;               // cells along x (row length)
  int ny = 0;               // cells along y (number of rows)

  // Throws spot::InvalidArgument naming the field: resolution finite > 0,
  // origin finite, 0 <= nx, ny <= kMaxGridSide.
  void validate() const;

  std::int64_t cells() const { return static_cast<std::int64_t>(nx) * ny; }
  bool contains(int i, int j) const { return i >= 0 && j >= 0 && i < nx && j < ny; }
  double cell_centre_x(int i) const { return origin_x + (i + 0.5) * resolution; }
  double cell_centre_y(int j) const { return origin_y + (j + 0.5) * resolution; }
  // Cell holding world point (x, y) (floor); may be outside the grid. A
  // point farther than 2^30 cells away (or NaN) gives ∓2^30 (NaN: −2^30):
  // outside any grid, never an integer overflow.
  int cell_x(double x) const;
  int cell_y(double y) const;
  double width() const { return nx * resolution; }
  double height() const { return ny * resolution; }
};

// Non-owning view: `data` points at cell (0, 0), rows `stride` floats apart.
template <typename T>
class BasicGridView {
 public:
  BasicGridView() = default;
  BasicGridView(T* data, std::ptrdiff_t stride, const GridGeometry& geometry)
      : data_(data), stride_(stride), geometry_(geometry) {}
  // A mutable view converts to a const one.
  template <typename U>
  BasicGridView(const BasicGridView<U>& other)  // NOLINT(google-explicit-constructor)
      : data_(other.data()), stride_(other.stride()), geometry_(other.geometry()) {}

  T* data() const { return data_; }
  std::ptrdiff_t stride() const { return stride_; }
  const GridGeometry& geometry() const { return geometry_; }
  int nx() const { return geometry_.nx; }
  int ny() const { return geometry_.ny; }
  double resolution() const { return geometry_.resolution; }
  T* row(int j) const { return data_ + static_cast<std::ptrdiff_t>(j) * stride_; }
  T& operator()(int i, int j) const { return row(j)[i]; }
  bool empty() const { return geometry_.nx == 0 || geometry_.ny == 0; }

 private:
  T* data_ = nullptr;
  std::ptrdiff_t stride_ = 0;
  GridGeometry geometry_{};
};

using GridView = BasicGridView<float>;
using ConstGridView = BasicGridView<const float>;

// Whole-cell shift that moves the window so that it follows a point.
struct WindowShift {
  int di = 0;  // new cell (i, j) holds old cell (i + di, j + dj)
  int dj = 0;
  bool none() const { return di == 0 && dj == 0; }
};

// The shift that puts world point (x, y) in the window's centre cell, or no
// shift while the point stays within `hysteresis_cells` of the centre.
WindowShift window_shift_to_centre(const GridGeometry& geometry, double x, double y,
                                   int hysteresis_cells = 0);

// Owning grid: 64-byte aligned rows of padded_stride(nx) floats. Padding
// floats exist and are kept at 0 but carry no meaning.
class Grid {
 public:
  Grid() = default;
  // Validates `geometry` (throws spot::InvalidArgument) and fills with `value`.
  explicit Grid(const GridGeometry& geometry, float value = 0.0f);

  Grid(const Grid& other);
  Grid& operator=(const Grid& other);
  Grid(Grid&&) noexcept = default;
  Grid& operator=(Grid&&) noexcept = default;

  GridView view() { return {data_.get(), stride_, geometry_}; }
  ConstGridView view() const { return {data_.get(), stride_, geometry_}; }
  ConstGridView cview() const { return view(); }
  const GridGeometry& geometry() const { return geometry_; }
  std::ptrdiff_t stride() const { return stride_; }
  float* data() { return data_.get(); }
  const float* data() const { return data_.get(); }
  float* row(int j) { return data_.get() + static_cast<std::ptrdiff_t>(j) * stride_; }
  const float* row(int j) const { return data_.get() + static_cast<std::ptrdiff_t>(j) * stride_; }
  float& operator()(int i, int j) { return row(j)[i]; }
  float operator()(int i, int j) const { return row(j)[i]; }
  int nx() const { return geometry_.nx; }
  int ny() const { return geometry_.ny; }

  void fill(float value);

  // Moves the window by whole cells, in place and without allocating: the new
  // cell (i, j) holds the old cell (i + di, j + dj), the origin moves by
  // (di, dj)·res, and cells that enter the window take `entering_value` (the
  // layer's default: P_prior for M_p, 0 for M_r). See docs/model.md (G1).
  void shift(WindowShift shift, float entering_value);

  // Keeps the same storage when the new geometry fits in the capacity;
  // contents are then `value` everywhere.
  void reshape(const GridGeometry& geometry, float value = 0.0f);

 private:
  struct AlignedFree {
    void operator()(float* p) const;
  };
  std::unique_ptr<float[], AlignedFree> data_;
  std::ptrdiff_t stride_ = 0;
  std::size_t capacity_ = 0;  // floats allocated
  GridGeometry geometry_{};
};

}  // namespace SPOT_API

// Euclidean distance transforms, the definition
// (include/spot/distance_field.hpp, docs/model.md (D1), (D2)): the
// Felzenszwalb–Huttenlocher 1-D transform in double, phase 1 down the columns
// and phase 2 along the rows, then res·sqrt(d²) (signed: (D2)). Plain C++.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "kernels/mapping/distance_transform_internal.hpp"
#include "spot/distance_field.hpp"

namespace spot {

namespace {

constexpr double kInfD = std::numeric_limits<double>::infinity();

// FH 1-D transform in double: d[x] = min_q f[q] + (x − q)², over finite f[q]
// (+inf everywhere when none is finite). v, z: n and n + 1 entries.
void transform_1d(const double* f, int n, double* d, int* v, double* z) {
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (!std::isfinite(f[q])) continue;
    if (k < 0) {
      k = 0;
      v[0] = q;
      z[0] = -kInfD;
      z[1] = kInfD;
      continue;
    }
    double s;
    for (;;) {
      const int p = v[k];
      s = ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * q - 2.0 * p);
      if (s <= z[k]) {
        --k;  // z[0] = −∞, so k stays >= 0
        continue;
      }
      break;
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInfD;
  }
  if (k < 0) {
    std::fill(d, d + n, kInfD);
    return;
  }
  k = 0;
  for (int x = 0; x < n; ++x) {
    while (z[k + 1] < x) ++k;
    const double dx = x - v[k];
    d[x] = dx * dx + f[v[k]];
  }
}

// Squared distances (cells²) to the nearest cell with occupied == target
// (+inf if none), reference phases 1 and 2 in double. Row-major nx × ny.
std::vector<double> squared_distances_reference(ConstGridView occupied, bool target) {
  const int nx = occupied.nx(), ny = occupied.ny();
  const auto cells = static_cast<std::size_t>(nx) * ny;
  std::vector<double> g(cells), d2(cells);
  std::vector<double> col(ny), col_out(ny), f(nx), row_out(nx), z(std::max(nx, ny) + 1);
  std::vector<int> v(std::max(nx, ny));
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      col[j] = ((occupied(i, j) >= kOccupiedThreshold) == target) ? 0.0 : kInfD;
    }
    transform_1d(col.data(), ny, col_out.data(), v.data(), z.data());
    for (int j = 0; j < ny; ++j) g[static_cast<std::size_t>(j) * nx + i] = col_out[j];
  }
  for (int j = 0; j < ny; ++j) {
    const double* grow = g.data() + static_cast<std::size_t>(j) * nx;
    transform_1d(grow, nx, d2.data() + static_cast<std::size_t>(j) * nx, v.data(), z.data());
  }
  return d2;
}

void reference_impl(const char* function, ConstGridView occupied, GridView distance,
                    bool signed_field) {
  detail::validate_distance_pair(function, occupied, distance);
  if (occupied.empty()) return;
  const int nx = occupied.nx(), ny = occupied.ny();
  const double res = occupied.resolution();
  const std::vector<double> d2_occ = squared_distances_reference(occupied, true);
  std::vector<double> d2_free;
  if (signed_field) d2_free = squared_distances_reference(occupied, false);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const std::size_t c = static_cast<std::size_t>(j) * nx + i;
      double value;
      if (signed_field && d2_occ[c] == 0.0) {
        value = -std::min(kDistanceCap, res * (std::sqrt(d2_free[c]) - 1.0));
      } else {
        value = std::min(kDistanceCap, res * std::sqrt(d2_occ[c]));
      }
      distance(i, j) = static_cast<float>(value);
    }
  }
}

}  // namespace

void distance_transform_reference(ConstGridView occupied, GridView distance) {
  reference_impl("distance_transform_reference", occupied, distance, false);
}

void signed_distance_transform_reference(ConstGridView occupied, GridView distance) {
  reference_impl("signed_distance_transform_reference", occupied, distance, true);
}

}  // namespace spot

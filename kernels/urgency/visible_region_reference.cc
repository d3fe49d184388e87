// (R4) in plain scalar code (include/spot/visible_region.hpp): the
// definition VisibleRegion is tested against. The blocks in double, the
// positions in int64 fixed point from the shared tables, sums in double.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "kernels/urgency/visible_region_internal.hpp"
#include "spot/error.hpp"
#include "spot/visible_region.hpp"

namespace spot {

double visible_value_reference(ConstGridView urgency, ConstGridView occupied, double x, double y,
                               const VisibleRegionParams& params) {
  constexpr const char* where = "visible_value_reference";
  detail::require_visible_grids(where, urgency, occupied);
  detail::require_finite(where, "x", x);
  detail::require_finite(where, "y", y);
  params.validate();
  const GridGeometry& g = urgency.geometry();
  const int c = visible_block_cells(params, g.resolution);
  const GridGeometry b = detail::visible_blocks_geometry(g, c);
  std::vector<std::int32_t> du;
  std::vector<float> weight;
  double step = 0.0;
  detail::visible_tables(where, b, params, du, weight, &step);

  // The blocks: mean of max(U, 0), NaN marks a wall.
  std::vector<double> blocks(static_cast<std::size_t>(b.nx) * b.ny);
  for (int jb = 0; jb < b.ny; ++jb) {
    for (int ib = 0; ib < b.nx; ++ib) {
      double sum = 0.0;
      int cells = 0;
      bool wall = false;
      for (int j = jb * c; j < std::min(g.ny, (jb + 1) * c); ++j) {
        for (int i = ib * c; i < std::min(g.nx, (ib + 1) * c); ++i) {
          if (!std::isfinite(urgency(i, j))) {
            throw InvalidArgument(std::string(where) + ": urgency must be finite (cell (" +
                                  std::to_string(i) + ", " + std::to_string(j) + "))");
          }
          sum += std::max(0.0, static_cast<double>(urgency(i, j)));
          ++cells;
          wall = wall || occupied(i, j) >= 0.5f;
        }
      }
      blocks[static_cast<std::size_t>(jb) * b.nx + ib] = wall ? NAN : sum / cells;
    }
  }

  std::int32_t u0 = 0, v0 = 0;
  if (!detail::visible_start(b, x, y, params.range, &u0, &v0)) return 0.0;
  const int k_rays = params.rays, m_samples = static_cast<int>(weight.size());
  const double d_theta = 2.0 * std::numbers::pi / k_rays;
  double total = 0.0;
  for (int k = 0; k < k_rays; ++k) {
    std::int64_t u = std::int64_t{u0} + du[2 * k_rays + k];
    std::int64_t v = std::int64_t{v0} + du[3 * k_rays + k];
    for (int m = 0; m < m_samples; ++m) {
      const std::int64_t i = u >> detail::kVisibleFixedBits, j = v >> detail::kVisibleFixedBits;
      if (i < 0 || i >= b.nx || j < 0 || j >= b.ny) break;  // left the window
      const double value = blocks[static_cast<std::size_t>(j) * b.nx + static_cast<std::size_t>(i)];
      if (std::isnan(value)) break;  // a wall hides the rest of the ray
      total += value * (m + 0.5) * step * step * d_theta;
      u += du[k];
      v += du[k_rays + k];
    }
  }
  return total;
}

}  // namespace spot

// (R4) in plain scalar code (include/spot/visible_region.hpp): the
// definition VisibleRegion is tested against. Positions in int64 fixed
// point from the shared tables, sums in double.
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
  if (urgency.empty() || occupied.empty()) {
    throw InvalidArgument(std::string(where) + ": urgency and occupied must not be empty");
  }
  const GridGeometry& g = urgency.geometry();
  const GridGeometry& go = occupied.geometry();
  if (go.nx != g.nx || go.ny != g.ny || go.origin_x != g.origin_x || go.origin_y != g.origin_y ||
      go.resolution != g.resolution) {
    throw InvalidArgument(std::string(where) + ": occupied must have urgency's geometry");
  }
  detail::require_finite(where, "x", x);
  detail::require_finite(where, "y", y);
  std::vector<std::int32_t> du;
  std::vector<float> weight;
  double step = 0.0;
  detail::visible_tables(where, g, params, du, weight, &step);
  std::int32_t u0 = 0, v0 = 0;
  if (!detail::visible_start(g, x, y, params.range, &u0, &v0)) return 0.0;
  const int k_rays = params.rays, m_samples = static_cast<int>(weight.size());
  const double d_theta = 2.0 * std::numbers::pi / k_rays;
  double total = 0.0;
  for (int k = 0; k < k_rays; ++k) {
    std::int64_t u = std::int64_t{u0} + du[2 * k_rays + k];
    std::int64_t v = std::int64_t{v0} + du[3 * k_rays + k];
    for (int m = 0; m < m_samples; ++m) {
      const std::int64_t i = u >> detail::kVisibleFixedBits, j = v >> detail::kVisibleFixedBits;
      if (i < 0 || i >= g.nx || j < 0 || j >= g.ny) break;  // left the window
      const int ii = static_cast<int>(i), jj = static_cast<int>(j);
      if (occupied(ii, jj) >= 0.5f) break;  // a wall hides the rest of the ray
      total += static_cast<double>(urgency(ii, jj)) * (m + 0.5) * step * step * d_theta;
      u += du[k];
      v += du[k_rays + k];
    }
  }
  return total;
}

}  // namespace spot

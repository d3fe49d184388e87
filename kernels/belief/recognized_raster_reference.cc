// The recognized-obstacle layer M_r (docs/model.md (B4)), the definition:
// per cell in double, the sum over obstacles of the truncated Gaussians (the
// same Gaussian set-up and cut as the fast raster, recognized_raster.cc).
// Plain C++.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

#include "kernels/belief/recognized_raster_internal.hpp"
#include "spot/belief.hpp"

namespace spot {

namespace rr = recognized_raster;

void rasterize_recognized_reference(GridView recognized_belief,
                                    std::span<const RecognizedObstacle> obstacles,
                                    const BeliefParams& params) {
  rr::validate_raster_inputs(recognized_belief, obstacles, params);
  const GridGeometry& geometry = recognized_belief.geometry();
  std::vector<rr::Gaussian> gaussians;
  gaussians.reserve(obstacles.size());
  for (const RecognizedObstacle& o : obstacles) {
    gaussians.push_back(rr::make_gaussian(o, params, geometry));
  }
  std::vector<double> sum(static_cast<std::size_t>(geometry.nx));
  for (int j = 0; j < geometry.ny; ++j) {
    std::fill(sum.begin(), sum.end(), 0.0);
    for (const rr::Gaussian& g : gaussians) {
      const rr::RowTerms row = rr::row_terms(g, geometry, j);
      if (!(row.dy_term <= g.k2)) continue;  // every cell of the row is beyond the cut
      for (int i = 0; i < geometry.nx; ++i) {
        const double q = rr::mahalanobis_sq(g, row, geometry, i);
        if (q <= g.k2) sum[static_cast<std::size_t>(i)] += g.norm * std::exp(-0.5 * q);
      }
    }
    float* out = recognized_belief.row(j);
    for (int i = 0; i < geometry.nx; ++i)
      out[i] = static_cast<float>(sum[static_cast<std::size_t>(i)]);
  }
}

}  // namespace spot

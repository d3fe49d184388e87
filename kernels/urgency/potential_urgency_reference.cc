// U_p of potential obstacles, the definition (include/spot/urgency.hpp,
// docs/model.md U1–U3): the scalar double-precision reference of the
// discretisation — the same nodes (U3) and cut (U2) as the fast kernel
// (potential_urgency_simd.cc), exp per cell and node. Plain C++.
#include <algorithm>
#include <cstddef>
#include <vector>

#include "kernels/urgency/potential_urgency_internal.hpp"
#include "spot/urgency.hpp"

namespace spot {

void potential_urgency_reference(ConstGridView potential_belief, const UniformBSpline& trajectory,
                                 const UrgencyParams& params, GridView out) {
  urgency_detail::check_inputs(potential_belief, trajectory, params, out);
  urgency_detail::check_belief_values(potential_belief);
  UrgencyNodes nodes;
  urgency_nodes(trajectory, params, nodes);
  TrajectorySamples tau;
  sample_xy(trajectory, nodes.t, tau);
  const GridGeometry& g = potential_belief.geometry();
  const double k2 = params.cutoff_sigmas * params.cutoff_sigmas;
  for (int j = 0; j < g.ny; ++j) {
    const float* mp = potential_belief.row(j);
    // A separate row buffer keeps in-place calls (out == potential_belief) exact.
    std::vector<float> row(static_cast<std::size_t>(g.nx));
    for (int i = 0; i < g.nx; ++i) {
      if (!(mp[i] > params.skip_threshold)) continue;
      const double px = g.cell_centre_x(i), py = g.cell_centre_y(j);
      double sum = 0.0;
      for (std::size_t n = 0; n < nodes.size(); ++n) {
        const double dx = tau.x[n] - px, dy = tau.y[n] - py;
        if (dx * dx + dy * dy > k2 * params.sigma_v * nodes.t[n]) continue;  // U2
        sum +=
            nodes.weight[n] * urgency_detail::integrand(params.sigma_v, nodes.t[n], px, py,
                                                        tau.x[n], tau.y[n], tau.vx[n], tau.vy[n]);
      }
      row[static_cast<std::size_t>(i)] = static_cast<float>(mp[i] * sum);
    }
    std::copy(row.begin(), row.end(), out.row(j));
  }
}

}  // namespace spot

// BeliefParams validation and the diffusion σ of a prediction step
// (include/spot/belief.hpp, docs/model.md B1).
#include <cmath>

#include "spot/belief.hpp"
#include "spot/error.hpp"

namespace spot {

void BeliefParams::validate() const {
  detail::require_range("BeliefParams", "sigma_v", sigma_v, 0.0, 1e6);
  detail::require_range("BeliefParams", "sigma_a", sigma_a, 0.0, 1e6);
  detail::require_positive("BeliefParams", "dt", dt);
  detail::require_range("BeliefParams", "prior", prior, 0.0, 1.0);
  detail::require_range("BeliefParams", "truncation_sigmas", truncation_sigmas, 4.0, 12.0);
  detail::require_range("BeliefParams", "occupied_threshold", occupied_threshold, 0.0, 1.0);
}

double diffusion_sigma_cells(const BeliefParams& params, double elapsed_s, double resolution) {
  params.validate();
  detail::require_non_negative("predict_potential_belief", "elapsed_s", elapsed_s);
  detail::require_positive("predict_potential_belief", "resolution", resolution);
  return std::sqrt(params.sigma_v * elapsed_s) / resolution;
}

}  // namespace spot

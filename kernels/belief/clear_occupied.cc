// (B3) of docs/model.md: M_p = 0 where the occupancy map says occupied
// (include/spot/belief.hpp, clear_occupied). Elementwise, plain C++.
#include "spot/belief.hpp"
#include "spot/error.hpp"

namespace spot {

void clear_occupied(GridView potential_belief, ConstGridView occupancy,
                    const BeliefParams& params) {
  params.validate();
  if (occupancy.nx() != potential_belief.nx() || occupancy.ny() != potential_belief.ny()) {
    throw InvalidArgument("clear_occupied.occupancy: size differs from potential_belief");
  }
  if (!params.zero_occupied) return;
  const float threshold = params.occupied_threshold;
  // Bandwidth-bound: both threads for a large grid (elementwise, so the
  // result does not depend on the thread count).
  const bool parallel = static_cast<long>(potential_belief.nx()) * potential_belief.ny() >= 16384;
#pragma omp parallel for schedule(static) if (parallel)
  for (int j = 0; j < potential_belief.ny(); ++j) {
    float* __restrict m = potential_belief.row(j);
    const float* __restrict o = occupancy.row(j);
    for (int i = 0; i < potential_belief.nx(); ++i) m[i] = o[i] >= threshold ? 0.0f : m[i];
  }
}

}  // namespace spot

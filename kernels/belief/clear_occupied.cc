// (B3) of docs/model.md: M_p = 0 where the occupancy map says occupied
// (include/spot/belief.hpp, clear_occupied). Elementwise, plain C++.
#include "kernels/common/parallel.hpp"
#include "spot/belief.hpp"
#include "spot/error.hpp"

namespace spot {

namespace {
constexpr long kParallelMinCells = 16384;  // cells from which both threads share the grid
}  // namespace

void clear_occupied(GridView potential_belief, ConstGridView occupancy,
                    const BeliefParams& params) {
  params.validate();
  if (occupancy.nx() != potential_belief.nx() || occupancy.ny() != potential_belief.ny()) {
    throw InvalidArgument("clear_occupied.occupancy: size differs from potential_belief");
  }
  if (!params.zero_occupied) return;
  const float threshold = params.occupied_threshold;
  const auto row = [&](int j) {
    float* __restrict m = potential_belief.row(j);
    const float* __restrict o = occupancy.row(j);
    for (int i = 0; i < potential_belief.nx(); ++i) m[i] = o[i] >= threshold ? 0.0f : m[i];
  };
  // Bandwidth-bound: both threads for a large grid (elementwise, so the
  // result does not depend on the thread count). No region when it would run
  // on one thread: libgomp allocates a team for every region entered, an
  // if(false) one too (kernels/common/parallel.hpp).
  if (static_cast<long>(potential_belief.nx()) * potential_belief.ny() >= kParallelMinCells &&
      detail::team_worthwhile()) {
#pragma omp parallel for schedule(static)
    for (int j = 0; j < potential_belief.ny(); ++j) row(j);
  } else {
    for (int j = 0; j < potential_belief.ny(); ++j) row(j);
  }
}

}  // namespace spot

// When a kernel's OpenMP region is worth entering. libgomp allocates a team
// for every `#pragma omp parallel` it enters, also one that runs on a single
// thread (an if() clause that is false, omp_get_max_threads() == 1, a region
// nested in another one): kernels called in the planner's steady state skip
// the region then and run the same loop serially (issue #17 item 4: 0 heap
// allocations per cycle). Only for loops whose iterations are independent,
// so the results are the same either way.
#pragma once

#include <omp.h>

namespace spot::detail {

// True when a parallel region entered here would get more than one thread.
inline bool team_worthwhile() { return omp_get_max_threads() > 1 && !omp_in_parallel(); }

}  // namespace spot::detail

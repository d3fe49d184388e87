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
// For a region whose body is a plain loop (no worksharing construct inside).
inline bool team_worthwhile() { return omp_get_max_threads() > 1 && !omp_in_parallel(); }

// For a region whose body holds worksharing constructs (`omp for`) and is
// bounded to `threads` threads: true when the region must be entered. Run
// outside it, the body's `omp for` loops are orphaned and serial — but only
// outside any active region: inside one they would bind to that region's
// team, so there the (nested, one-thread) region is still entered.
inline bool team_region_needed(int threads) { return omp_in_parallel() || threads > 1; }

}  // namespace spot::detail

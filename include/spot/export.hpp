// spot/export.hpp — which declarations libspot.so exports.
//
// The library is compiled with -fvisibility=hidden; every public header opens
// its namespace as `namespace spot SPOT_API {`, so what the headers declare
// is the exported API and everything else (the per-SIMD-target copies
// spot::N_AVX2::…, internals, Eigen/Highway template instances) stays inside
// the library. kernels/spot.map backs this up at link time. For the static
// library the attribute changes nothing a user can see.
#pragma once

#if defined(__GNUC__) || defined(__clang__)
#define SPOT_API __attribute__((visibility("default")))
#else
#define SPOT_API
#endif

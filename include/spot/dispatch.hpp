// spot/dispatch.hpp — which SIMD code path the vectorized kernels take.
//
// Every vectorized kernel is compiled once per SIMD target (Highway) and the
// best one the CPU supports is picked at run time. The environment variable
// SPOT_TARGET (read once, at the first kernel call) or set_target() pins one:
//   scalar  — Highway's portable emulation (no intrinsics), still vector code
//   sse4 | avx2 | avx512 | avx512_dl — that ISA, if the CPU has it (x86)
//   neon | sve | sve2 | sve_256 | sve2_128 — the same on aarch64 (sve_256:
//           SVE code for 256-bit vectors; sve2_128: SVE2 for 128-bit ones;
//           the aarch64 preset builds NEON only, docs/testing.md "aarch64")
//   best    — the default: the best target the CPU supports
// The scalar *reference* kernels (`*_reference` functions) are separate code
// and do not depend on this setting.
#pragma once

#include <string>
#include <vector>

#include "spot/export.hpp"

namespace spot SPOT_API {

// Names of the targets this build contains that this CPU can run, best first.
std::vector<std::string> available_targets();

// Pins the vectorized kernels to `name` (one of available_targets(), or
// "best"). Throws spot::InvalidArgument for an unknown or unsupported name.
void set_target(const std::string& name);

// The target the next vectorized kernel call will use, e.g. "avx512".
std::string current_target();

// Number of OpenMP threads the kernels use (default: OMP_NUM_THREADS or all
// cores). Results are bit-identical for every thread count.
void set_num_threads(int threads);
int num_threads();

}  // namespace SPOT_API

// Internal to kernels/belief/diffusion*.cc: the validation shared by the
// public entry (diffusion.cc) and the reference (diffusion_reference.cc), and
// the fast body's entry (diffusion_simd.cc, dispatched per SIMD target).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace spot::belief_detail {

// Largest kernel radius the fixed-size row table in DiffuseImpl holds.
inline constexpr int kMaxRadius = 1024;

// R = ceil(truncation_sigmas · σ) cells, 0 for σ = 0.
inline int kernel_radius(double sigma_cells, double truncation_sigmas) {
  return sigma_cells == 0.0 ? 0 : static_cast<int>(std::ceil(truncation_sigmas * sigma_cells));
}

// Throws InvalidArgument (prefixed with `where`) unless σ ∈ [0,
// kMaxDiffusionSigmaCells], truncation_sigmas ∈ [1, 12], border finite and
// R <= kMaxRadius.
void check_sigma(const char* where, double sigma_cells, double truncation_sigmas, float border);

// Both passes of (B2) in place on `field` with the float taps w[0 .. 2r]
// (the buffers as GaussianDiffusion::apply lays them out), on the best SIMD
// target (HWY_DYNAMIC_DISPATCH of DiffuseImpl).
void diffuse_fast(float* field, std::ptrdiff_t stride, int nx, int ny, const float* w, int r,
                  float border, float* scratch, std::ptrdiff_t sstride, float* pads,
                  std::ptrdiff_t pad_len, const float* border_row, std::ptrdiff_t bstride,
                  int max_threads, std::uint64_t* flags, std::uint64_t epoch);

}  // namespace spot::belief_detail

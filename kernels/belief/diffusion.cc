// Gaussian diffusion of the potential belief M_p (include/spot/belief.hpp,
// docs/model.md B1, B2): the public entry — validation, the float taps, the
// grow-only buffers — of GaussianDiffusion; its Highway body is
// diffusion_simd.cc, the definition diffusion_reference.cc.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "kernels/belief/diffusion_internal.hpp"
#include "kernels/common/dispatch_internal.hpp"
#include "spot/belief.hpp"
#include "spot/error.hpp"

namespace spot {

namespace {
float* align_to_line(float* p) {
  const auto a = reinterpret_cast<std::uintptr_t>(p);
  return reinterpret_cast<float*>((a + kGridAlignment - 1) / kGridAlignment * kGridAlignment);
}

// Per-thread row buffer: a padded row with a vector of slack, or, for the
// AVX-512 paths, a tile of 16-float columns (unaligned views) or a padded
// copy of the field's last row, copies of up to 2R of the thread's own
// rows and the row table of one strip (aligned fields); rounded to whole
// cache lines so that every thread's buffer is aligned.
std::ptrdiff_t row_buffer_floats(int nx, int ny, int r) {
  const std::ptrdiff_t cols = (nx + 15) / 16 * 16;
  const std::ptrdiff_t tile = 16 * (cols + 2 * r + 16) + 16 * cols;
  constexpr std::ptrdiff_t kFloatsPerPointer = sizeof(const float*) / sizeof(float);
  const std::ptrdiff_t strips = std::max(padded_stride(nx), padded_stride(ny)) + 2 * r * cols +
                                kFloatsPerPointer * (std::max(nx, ny) + 2 * r + 16);
  return (std::max<std::ptrdiff_t>({nx + 2 * r + 32, tile, strips}) + 15) / 16 * 16;
}

// Scratch floats: one border row of the longer padded row length, then
// either the horizontal pass's ny rows or the threads' transposed parts of
// the field (TransposedLayout: strips of 16 columns, nx rounded up to 16
// plus 2R rows each, ceil(ceil(ny/p)/16) strips for each of p ≤ `threads`
// threads: at most ny + 16·threads columns in all); 16 floats of slack for
// alignment.
std::size_t scratch_floats(int nx, int ny, int threads, int r) {
  const std::ptrdiff_t sstride = padded_stride(nx), tstride = padded_stride(ny);
  const std::ptrdiff_t trows = (nx + 15) / 16 * 16 + 2 * static_cast<std::ptrdiff_t>(r);
  return static_cast<std::size_t>(
      std::max(sstride, tstride) +
      std::max(sstride * ny, trows * (ny + 16 * static_cast<std::ptrdiff_t>(threads))) + 16);
}

}  // namespace

namespace belief_detail {

void check_sigma(const char* where, double sigma_cells, double truncation_sigmas, float border) {
  detail::require_range(where, "sigma_cells", sigma_cells, 0.0, kMaxDiffusionSigmaCells);
  detail::require_range(where, "truncation_sigmas", truncation_sigmas, 1.0, 12.0);
  detail::require_finite(where, "border", border);
  if (kernel_radius(sigma_cells, truncation_sigmas) > kMaxRadius) {
    throw InvalidArgument(
        std::string(where) +
        ".sigma_cells: kernel radius ceil(truncation_sigmas*sigma) exceeds 1024 cells");
  }
}
}  // namespace belief_detail

using belief_detail::check_sigma;
using belief_detail::kernel_radius;

GaussianDiffusion::GaussianDiffusion(int max_nx, int max_ny, double max_sigma_cells,
                                     double truncation_sigmas) {
  check_sigma("GaussianDiffusion", max_sigma_cells, truncation_sigmas, 0.0f);
  const int r = kernel_radius(max_sigma_cells, truncation_sigmas);
  taps_.reserve(2 * r + 1);
  scratch_.reserve(scratch_floats(max_nx, max_ny, std::max(1, omp_get_max_threads()), r));
  row_pad_.reserve(
      static_cast<std::size_t>(omp_get_max_threads()) * row_buffer_floats(max_nx, max_ny, r) + 16);
  flags_.assign(8 * static_cast<std::size_t>(std::max(1, omp_get_max_threads())), 0);
}

void GaussianDiffusion::apply(GridView field, double sigma_cells, float border,
                              double truncation_sigmas) {
  check_sigma("GaussianDiffusion.apply", sigma_cells, truncation_sigmas, border);
  const int nx = field.nx(), ny = field.ny();
  if (nx == 0 || ny == 0) return;
  const int r = kernel_radius(sigma_cells, truncation_sigmas);
  if (r == 0) return;  // σ = 0: the identity (B2)
  // Taps in double, then rounded to float once (cached for repeated σ).
  if (taps_.size() != static_cast<std::size_t>(2 * r + 1) || taps_sigma_ != sigma_cells ||
      taps_truncation_ != truncation_sigmas) {
    // Same arithmetic as gaussian_taps(), without its vector: the taps
    // change whenever the elapsed time does, and must not allocate.
    taps_.resize(2 * r + 1);
    double sum = 0.0;
    for (int m = -r; m <= r; ++m) sum += std::exp(-0.5 * (m * m) / (sigma_cells * sigma_cells));
    for (int m = -r; m <= r; ++m) {
      taps_[m + r] =
          static_cast<float>(std::exp(-0.5 * (m * m) / (sigma_cells * sigma_cells)) / sum);
    }
    taps_sigma_ = sigma_cells;
    taps_truncation_ = truncation_sigmas;
  }
  const std::ptrdiff_t sstride = padded_stride(nx);
  const int threads = std::max(1, omp_get_max_threads());
  const std::ptrdiff_t tstride = padded_stride(ny);
  const std::ptrdiff_t bstride = std::max(sstride, tstride);
  const std::ptrdiff_t pad_len = row_buffer_floats(nx, ny, r);
  // Grow-only buffers: after the first call on a grid no allocation happens.
  // 16 floats of slack so that the scratch rows can start on a 64-byte line:
  // the vertical pass then loads whole cache lines.
  const std::size_t scratch_need = scratch_floats(nx, ny, threads, r);
  if (scratch_.size() < scratch_need) scratch_.resize(scratch_need);
  if (row_pad_.size() < static_cast<std::size_t>(threads * pad_len + 16)) {
    row_pad_.resize(threads * pad_len + 16);
  }
  // One pass-1-done flag per thread, a cache line apart (DiffuseTwoVertical).
  if (flags_.size() < static_cast<std::size_t>(8 * threads)) flags_.resize(8 * threads, 0);
  float* border_row = align_to_line(scratch_.data());
  std::fill(border_row, border_row + bstride, border);
  float* scratch = border_row + bstride;
  detail::apply_target_from_env();
  belief_detail::diffuse_fast(field.data(), field.stride(), nx, ny, taps_.data(), r, border,
                              scratch, sstride, align_to_line(row_pad_.data()), pad_len, border_row,
                              bstride, threads, flags_.data(), ++epoch_);
}

void predict_potential_belief(GridView potential_belief, const BeliefParams& params,
                              double elapsed_s, GaussianDiffusion& diffusion) {
  const double sigma = diffusion_sigma_cells(params, elapsed_s, potential_belief.resolution());
  diffusion.apply(potential_belief, sigma, params.prior, params.truncation_sigmas);
}

}  // namespace spot

// spot/belief.hpp — the obstacle belief model of SPOT (docs/model.md §1):
// the potential-obstacle layer M_p (never-seen space that may hide a moving
// obstacle) and the recognized-obstacle layer M_r (tracked dynamic obstacles).
//
// Each kernel comes as `name_reference` (plain scalar code in double
// precision: the definition) and `name` (vectorized with runtime dispatch,
// cache-tiled, OpenMP over tiles; see spot/dispatch.hpp). Both are part of
// the library; tests hold the fast one to the reference within the tolerance
// stated next to each function.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "spot/export.hpp"
#include "spot/grid.hpp"

namespace spot SPOT_API {

// Parameters of the belief model (paper Table I). validate() throws
// spot::InvalidArgument naming the field.
struct BeliefParams {
  double sigma_v = 2.0;             // m²/s: diffusion covariance σ_v·Δt·I per step (B1)
  double sigma_a = 10.0;            // m²/s²: recognized covariance P_o + ½σ_a t_o² I (B4)
  double dt = 0.1;                  // s: belief step Δt
  float prior = 0.2f;               // P_prior: initial M_p and value outside the window
  double truncation_sigmas = 4.0;   // Gaussian kernels are cut at this many σ (>= 4)
  bool zero_occupied = true;        // M_p = 0 in statically occupied cells (B3)
  float occupied_threshold = 0.5f;  // occupancy value at or above which a cell is occupied
  void validate() const;
};

// Largest diffusion standard deviation accepted, in cells.
inline constexpr double kMaxDiffusionSigmaCells = 512.0;

// σ of the diffusion kernel in cells for `elapsed_s` of prediction:
// sqrt(σ_v · elapsed) / res (B1).
double diffusion_sigma_cells(const BeliefParams& params, double elapsed_s, double resolution);

// Normalised taps w[0..2R] of the 1-D Gaussian of standard deviation
// `sigma_cells` truncated at R = ceil(truncation_sigmas · σ) (B2); σ = 0 gives
// the single tap {1}. Computed in double.
std::vector<double> gaussian_taps(double sigma_cells, double truncation_sigmas);

// out = G_σ * in with the constant `border` outside the grid (B2), in double
// precision, exact for the truncated kernel. `in` and `out` must have the same
// nx, ny and must not overlap. Cost O(nx·ny·R).
void diffuse_reference(ConstGridView in, GridView out, double sigma_cells, float border,
                       double truncation_sigmas = 4.0);

// The fast diffusion: separable, SIMD horizontal pass, cache-tiled vertical
// pass, OpenMP over tiles, in place. Holds its scratch buffers so that calls
// after the first (same or smaller grid) do not allocate.
// Tolerance: max |fast − reference| ≤ 1e-5 for fields in [0, 1].
class GaussianDiffusion {
 public:
  GaussianDiffusion() = default;
  // Reserves scratch for grids up to max_nx × max_ny and σ up to max_sigma_cells.
  GaussianDiffusion(int max_nx, int max_ny, double max_sigma_cells = 8.0,
                    double truncation_sigmas = 4.0);

  // field ← G_σ * field, outside = border. Throws spot::InvalidArgument for
  // σ < 0, σ > kMaxDiffusionSigmaCells or non-finite values.
  void apply(GridView field, double sigma_cells, float border, double truncation_sigmas = 4.0);

 private:
  std::vector<float> taps_;  // 2R+1 taps, for taps_sigma_
  double taps_sigma_ = -1.0;
  double taps_truncation_ = -1.0;
  std::vector<float> scratch_;        // intermediate rows (padded stride)
  std::vector<float> row_pad_;        // per-thread padded row buffers
  std::vector<std::uint64_t> flags_;  // per-thread "pass 1 done" (epoch), 64 B apart
  std::uint64_t epoch_ = 0;           // number of apply() calls
};

// Belief predict (B1, B2): M_p ← G * M_p with σ = diffusion_sigma_cells(...),
// P_prior outside the window.
void predict_potential_belief(GridView potential_belief, const BeliefParams& params,
                              double elapsed_s, GaussianDiffusion& diffusion);

// B3: M_p ← 0 where occupancy >= params.occupied_threshold (if
// params.zero_occupied). `occupancy` must have the same nx, ny as M_p.
void clear_occupied(GridView potential_belief, ConstGridView occupancy, const BeliefParams& params);

// A recognized dynamic obstacle as the tracker reports it.
struct RecognizedObstacle {
  double x = 0.0, y = 0.0;                          // m, estimated position p̂_o
  double vx = 0.0, vy = 0.0;                        // m/s, estimated velocity
  double cov_xx = 0.0, cov_xy = 0.0, cov_yy = 0.0;  // m², position covariance P_o
  double age_s = 0.0;                               // s since last observed, t_o
  double radius = 0.3;                              // m, footprint radius (used by the optimizer)
};

// Throws spot::InvalidArgument naming obstacles[k].field, e.g.
// "obstacles[3].cov_xx: must be finite and in [0, 1e+12] (got -1)", unless:
// |x|, |y| <= 1e9 m; vx, vy finite; cov_xx, cov_yy in [0, 1e12] m²; cov_xy
// finite with cov_xy² <= cov_xx·cov_yy (positive semidefinite, up to a
// relative slack of 1e-9·max(cov_xx, cov_yy)²); age_s in [0, 1e6] s;
// radius finite >= 0.
void validate_obstacles(std::span<const RecognizedObstacle> obstacles);

// B4: M_r(x) = Σ_o N(x; p̂_o, Σ_o), Σ_o = P_o + ½σ_a t_o² I, with N the
// normalised 2-D density 1/(2π·sqrt(det Σ_o))·exp(−½ dᵀΣ_o⁻¹d), each
// Gaussian cut (0) where dᵀΣ_o⁻¹d > truncation_sigmas², evaluated at cell
// centres, summed in the order given. Overwrites `recognized_belief` (0 away
// from every obstacle; the padding between rows is not touched).
// Covariance floor: the eigenvalues of Σ_o are raised to at least (res/2)²
// (same eigenvectors), so that a Dirac (P_o = 0, t_o = 0) or a rank-1 Σ_o
// gives a finite blob of about one cell instead of NaN/inf: a point mass
// cannot be rasterised on the grid. Σ_o with both eigenvalues >= (res/2)²
// is used as is.
// Preconditions (spot::InvalidArgument otherwise): params.validate(), a
// valid geometry with resolution in [1e-6, 1e6] m, non-null data and
// stride >= nx for a non-empty grid, validate_obstacles(obstacles).
// Reference: double precision, every cell × every obstacle, O(nx·ny·n_o).
void rasterize_recognized_reference(GridView recognized_belief,
                                    std::span<const RecognizedObstacle> obstacles,
                                    const BeliefParams& params);
// Fast version, same preconditions: per obstacle and row, only the chord of
// its truncation ellipse; SIMD exp in float with row offsets taken in double
// (accurate for any grid origin); OpenMP over rows; no heap allocation.
// Cost O(nx·ny + Σ_o cells inside its ellipse). Bit-identical for any thread
// count. Tolerance: |fast − reference| <= 1e-5·peak + 1e-7 per cell, peak =
// max of the reference raster; the truncation decision is the reference's.
void rasterize_recognized(GridView recognized_belief, std::span<const RecognizedObstacle> obstacles,
                          const BeliefParams& params);

}  // namespace SPOT_API

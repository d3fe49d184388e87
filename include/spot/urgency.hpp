// spot/urgency.hpp — observation urgency of potential obstacles, U_p
// (docs/model.md U1–U3; paper §"Collision-aware Observation Urgency").
//
// For every cell p of the potential-obstacle belief M_p:
//   U_p(p) = M_p(p) · ∫_{t_min}^{T} λ_p(t) · N(p; τ(t), σ_v·t·I) · |J_vel(p,t)| dt      (U1)
//   J_vel(p,t) = d/dt (‖τ(t) − p‖ / t)
//              = ((τ − p)·τ̇) / (t·‖τ − p‖) − ‖τ − p‖ / t²   (first term 0 where ‖τ − p‖ < 1e-6 m)
// with τ the xy projection of the planned trajectory (time 0 = its start = now),
// N the 2-D isotropic normal density (1/(2π σ_v t))·exp(−‖p − τ‖² / (2 σ_v t)),
// T = min(horizon_s, trajectory duration), λ_p ≡ 1 or exp(−t/t_d).
//
// Three implementations, all part of the library:
//   potential_urgency            — fast: fixed quadrature nodes shared by all
//                                  cells (U3), Gaussian cut at k·σ (U2),
//                                  SIMD across a row, OpenMP over rows;
//   potential_urgency_reference  — the same discretisation (U2, U3) in plain
//                                  scalar double precision: its definition;
//   potential_urgency_adaptive   — SUNDIALS adaptive quadrature of U1 per cell
//                                  (no cut, trajectory evaluated exactly): the
//                                  accuracy reference.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "spot/export.hpp"
#include "spot/grid.hpp"
#include "spot/trajectory.hpp"

namespace spot SPOT_API {

// Gauss–Legendre points per quadrature sub-interval (U3).
inline constexpr int kUrgencyGaussOrder = 4;
// Largest quadrature node count (UrgencyParams::nodes, and the automatic count).
inline constexpr int kMaxUrgencyNodes = 1024;

// Parameters of U_p. validate() throws spot::InvalidArgument naming the field.
struct UrgencyParams {
  // m²/s: velocity prior Σ_vel = σ_v·I, so φ_p = N(p; τ(t), σ_v·t·I) (U1). Finite > 0.
  double sigma_v = 2.0;
  // s: lower limit of the time integral (the integrand is singular at t → 0 at
  // the UAV's own position). Finite > 0.
  double t_min = 0.1;
  // s: upper limit T = min(horizon_s, trajectory duration); T must exceed t_min.
  double horizon_s = 3.0;
  // s: t_d of the discount λ_p(t) = exp(−t / t_d); 0 = off, λ_p ≡ 1. Finite >= 0.
  double discount_time = 0.0;
  // Fixed quadrature nodes of the fast and reference kernels (U3); 0 =
  // automatic (from T, t_min, σ_v and the trajectory's top speed); otherwise
  // rounded up to a multiple of kUrgencyGaussOrder. In [0, kMaxUrgencyNodes].
  int nodes = 0;
  // k of the cut (U2): N is taken as 0 where ‖p − τ(t)‖² > k²·σ_v·t. The
  // neglected share of the map is about k·e^{−k²/2}/1.25 (1.5e-5 at k = 5).
  // Finite, in [3, 10].
  double cutoff_sigmas = 5.0;
  // Cells with M_p <= skip_threshold get U_p = 0 without evaluation (0: only
  // cells with M_p = 0, which is exact). Finite >= 0.
  double skip_threshold = 0.0;

  void validate() const;
};

// T = min(params.horizon_s, trajectory.duration()).
double urgency_horizon(const UniformBSpline& trajectory, const UrgencyParams& params);

// The fixed quadrature of U3: nodes t_n with weights w_n such that
// ∫_{t_min}^{T} f(t) dt ≈ Σ_n w_n f(t_n) for the integrand of U1.
struct UrgencyNodes {
  std::vector<double> t;       // s, ascending, inside (t_min, T)
  std::vector<double> weight;  // s: Gauss–Legendre weight × λ_p(t_n)
  double t_begin = 0.0;        // s: t_min
  double t_end = 0.0;          // s: T
  std::size_t size() const { return t.size(); }
};

// U3: composite kUrgencyGaussOrder-point Gauss–Legendre on S sub-intervals of
// [t_min, T] of width about h(t) = min(0.6·t, 0.25·sqrt(σ_v·t)/v_max), v_max
// the top xy speed of the control polygon (which bounds ‖τ̇‖): breakpoints
// equally spaced in φ(t) = ∫_{t_min}^{t} ds/h(s), S = ceil(φ(T)) (automatic;
// 68 nodes for 3 s at 2 m/s, 24 when hovering) or ceil(params.nodes /
// kUrgencyGaussOrder). The first term follows the Gaussian's growth ∝ t, the
// second the time a point at v_max needs to cross one σ = sqrt(σ_v·t).
// Throws like potential_urgency() for bad params, an empty trajectory or
// T <= t_min. Reuses out's storage.
void urgency_nodes(const UniformBSpline& trajectory, const UrgencyParams& params,
                   UrgencyNodes& out);

// What the last potential_urgency() call did.
struct PotentialUrgencyStats {
  int nodes = 0;                           // quadrature nodes used
  std::int64_t cells = 0;                  // nx·ny
  std::int64_t cells_evaluated = 0;        // cells with M_p > skip_threshold within reach of a node
  std::int64_t cell_node_evaluations = 0;  // integrand evaluations (SIMD lanes, incl. padding)
  // Share of the nx·ny·nodes integrand evaluations of a plain loop that were
  // skipped (M_p <= threshold, outside every node's k·σ disk).
  double skipped_fraction() const {
    const double full = static_cast<double>(cells) * nodes;
    return full > 0 ? 1.0 - static_cast<double>(cell_node_evaluations) / full : 0.0;
  }
};

// Workspace of the fast kernel: the node table, the trajectory samples, the
// per-node Gaussian factor tables and per-thread row buffers. Calls after the
// first with the same grid size, node count and thread count do not
// allocate. Not thread-safe: one workspace per concurrent caller.
class PotentialUrgency {
 public:
  PotentialUrgency();
  ~PotentialUrgency();
  PotentialUrgency(PotentialUrgency&&) noexcept;
  PotentialUrgency& operator=(PotentialUrgency&&) noexcept;
  PotentialUrgency(const PotentialUrgency&) = delete;
  PotentialUrgency& operator=(const PotentialUrgency&) = delete;

  // The node table and statistics of the last call.
  const UrgencyNodes& nodes() const;
  const PotentialUrgencyStats& stats() const;

  struct Impl;  // kernels/urgency/potential_urgency_internal.hpp

 private:
  friend void potential_urgency(ConstGridView, const UniformBSpline&, const UrgencyParams&,
                                GridView, PotentialUrgency&);
  std::unique_ptr<Impl> impl_;
};

// U1 with U2, U3 in float32: out(i, j) = M_p(i, j) · Σ_n w_n·N·|J_vel| at the
// cell centre. `out` must have the geometry of `potential_belief` and either
// be the same grid (in place) or not overlap it. Throws spot::InvalidArgument for bad
// params, an empty trajectory, T <= t_min, an empty or mismatched grid, or an
// M_p value that is negative or not finite (naming the cell; `out` is then
// untouched).
// Cost: nodes·(nx + ny) exps, then ~15 flops per cell and node inside the
// node's k·σ disk (no exp there: the Gaussian is separated into x and y
// factors).
// Accuracy: relative L1 error ≤ 1e-3 against potential_urgency_adaptive on
// the standard scenes (2–4e-4 measured at 2 m/s, ~1e-5 hovering); against
// potential_urgency_reference relative L1 ≤ 1e-5 and max-abs ≤ 1e-5·max.
void potential_urgency(ConstGridView potential_belief, const UniformBSpline& trajectory,
                       const UrgencyParams& params, GridView out, PotentialUrgency& workspace);

// The definition of the discretisation: same nodes and cut as
// potential_urgency(), scalar, double precision, exp per cell and node.
// Same preconditions. Cost O(nx·ny·nodes) exps.
void potential_urgency_reference(ConstGridView potential_belief, const UniformBSpline& trajectory,
                                 const UrgencyParams& params, GridView out);

// Options of the SUNDIALS adaptive quadrature. validate() throws
// spot::InvalidArgument naming the field.
struct AdaptiveQuadratureOptions {
  double rtol = 1e-8;   // relative tolerance, in [1e-14, 1e-2]
  double atol = 1e-14;  // absolute tolerance on a cell's integral (without M_p), finite > 0
  // Largest step in s = ln t (the integration variable); 0 = automatic:
  // min(0.1, 0.25·sqrt(σ_v/T)/v_max), so that no peak of width
  // sqrt(σ_v t)/v_max in t is stepped over. Finite >= 0.
  double max_step = 0.0;
  long max_steps = 100000;  // per cell, >= 1
  void validate() const;
};

// U1 per cell by ARKODE (explicit Runge–Kutta, Verner 8(5), on dq/ds =
// f(e^s)·e^s, s = ln t), without the cut; the trajectory is evaluated exactly
// at every time the solver asks for. Same preconditions as potential_urgency();
// OpenMP over rows. Cost: ~300–500 integrand evaluations per cell with
// M_p > skip_threshold (~30–60 µs). Accuracy ~1e-7 relative.
void potential_urgency_adaptive(ConstGridView potential_belief, const UniformBSpline& trajectory,
                                const UrgencyParams& params, GridView out,
                                const AdaptiveQuadratureOptions& options = {});

// The time integral of U1 at one point (x, y) (without the M_p factor), by the
// same adaptive quadrature.
double potential_urgency_integral_adaptive(double x, double y, const UniformBSpline& trajectory,
                                           const UrgencyParams& params,
                                           const AdaptiveQuadratureOptions& options = {});

}  // namespace SPOT_API

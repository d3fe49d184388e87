// spot/recognized_urgency.hpp — observation urgency of recognized dynamic
// obstacles (docs/model.md §6, U4–U8): the time integral of the density of the
// acceleration an obstacle needs to meet the planned trajectory, per obstacle.
//
//   U_r^o = ∫_{t_min}^{T} λ_r(t) · N(p_o + v_o t; τ(t), Σ(t)) · |J_acc(t)| dt     (U4)
//   Σ(t)  = P_o + ½ σ_a (t_o + t)² I                                              (U5)
//   J_acc(t) = d/dt ‖ 2 (τ(t) − p_o − v_o t) / (t_o + t)² ‖                       (U6)
//
// τ is the xy projection of the trajectory (time 0 = trajectory start = now),
// T = min(horizon_s, trajectory duration). `RecognizedUrgency` integrates with
// SUNDIALS ARKODE (adaptive explicit Runge–Kutta) after a cheap scan of the
// integrand that places breakpoints at its kinks and bounds the step where it
// is sharp (U7, U8); `recognized_urgency_reference` is an adaptive
// Gauss–Kronrod quadrature in long double, the definition the tests hold the
// SUNDIALS value to. No SUNDIALS type appears here.
#pragma once

#include <memory>
#include <span>

#include "spot/belief.hpp"
#include "spot/export.hpp"
#include "spot/trajectory.hpp"

namespace spot SPOT_API {

// Parameters of U_r (paper Table I; SPEC §3 readings). validate() throws
// spot::InvalidArgument naming the field.
struct RecognizedUrgencyParams {
  double sigma_a = 10.0;  // m²/s²: Σ_acc = σ_a·I, so Σ(t) = P_o + ½σ_a(t_o+t)²·I (U5); > 0
  double lambda_r = 6.0;       // weight λ_r of U_r; >= 0
  double discount_time = 0.0;  // s: t_d > 0 gives λ_r(t) = λ_r·exp(−t/t_d); 0 = constant λ_r
  double t_min = 0.1;          // s: lower integration limit (integrand singular at t → 0); > 0
  double horizon_s = 3.0;      // s: T = min(horizon_s, trajectory duration); > t_min
  // Integrator tolerances: each step's error estimate must satisfy
  // |err| <= rtol·(|y| + Û) + atol, y the running integral, Û a coarse
  // estimate of U from the scan (U8).
  double rtol = 3e-6;   // in [1e-13, 1e-2]
  double atol = 1e-12;  // in units of U_r, > 0
  // Largest step at time t (U7): at most max_step and
  // peak_fraction · σ_min(t) / v_rel, σ_min(t)² the smallest eigenvalue of
  // Σ(t) and v_rel = max‖τ̇‖ + ‖v_o‖ >= ‖τ̇ − v_o‖ over the horizon:
  // σ_min/v_rel is the shortest time over which the Gaussian factor can rise
  // and fall, so no step can jump over a peak of the integrand. Near close
  // approaches and where the integrand rises steeply the step is bounded
  // further (see kernels/urgency/recognized_urgency_sundials.cc).
  double peak_fraction = 1.5;  // in (0, 4]
  double max_step = 0.5;       // s, > 0
  void validate() const;
};

// Work done by the last RecognizedUrgency::evaluate (summed over obstacles).
struct RecognizedUrgencyStats {
  long steps = 0;                // accepted integrator steps
  long error_test_failures = 0;  // rejected steps
  long rhs_evaluations = 0;      // integrand evaluations (integrator and scan)
  long breakpoints = 0;          // kinks the integration was split at
  long close_approaches = 0;     // near misses that limited the step (U7)
  long fallbacks = 0;            // obstacles for which the integrator failed and
                                 // the reference quadrature was used instead
};

// Validates trajectory, obstacles and params and returns the integration end
// time T = min(params.horizon_s, trajectory.duration()). Throws
// spot::InvalidArgument naming the offending field: "obstacles[k].x", ...,
// "obstacles[k].age_s" (finite, >= 0), "obstacles[k].cov_xx" etc. (P_o
// positive semidefinite), "trajectory" (empty), "trajectory.duration" (must
// exceed t_min), or a RecognizedUrgencyParams field.
double validate_recognized_urgency(const UniformBSpline& trajectory,
                                   std::span<const RecognizedObstacle> obstacles,
                                   const RecognizedUrgencyParams& params);

// U_r^o of one obstacle by globally adaptive Gauss–Kronrod (G7K15) in long
// double: 256 equal panels over [t_min, T], the panel with the largest
// |K15 − G7| bisected until the summed estimate is <= max(1e-13·U, 1e-15);
// τ, τ̇ from UniformBSpline::position/velocity. Relative accuracy ~1e-13
// (checked against 4096 initial panels at 1e-16). Cost: ~300 panels, ~4.5k
// integrand evaluations (~1 ms); at most 4096 panels (an integrand at the
// rounding level, e.g. e ≡ 0, never converges). Validates its inputs like
// RecognizedUrgency.
double recognized_urgency_reference(const UniformBSpline& trajectory,
                                    const RecognizedObstacle& obstacle,
                                    const RecognizedUrgencyParams& params = {});

// The production U_r (U4–U8): a scan of the integrand at 48 nodes, then
// SUNDIALS ARKODE ERKStep (Dormand–Prince 5(4), ARKODE_DORMAND_PRINCE_7_4_5)
// on y' = integrand, y(t_min) = 0, integrated to T in ARK_ONE_STEP mode with
// stop times at the breakpoints and at t + h_max(t) (U7).
// - The solver memory is created once by the constructor and re-initialised
//   (ERKStepReInit) per obstacle: evaluate() does not allocate (its buffers
//   are reserved for splines of up to 450 segments; a longer one grows them
//   once).
// - Should the integrator fail (step budget of 20000 steps), the value is the
//   reference's, counted in last_stats().fallbacks.
// - Tolerance against the reference with the default parameters:
//   |U − U_ref| <= 1e-4·U_ref + 1e-12 (tests); measured on 600 random scenes
//   ≤ 3.1e-5, median 3e-7.
// - Cost: ~25–35 steps and ~250–300 integrand evaluations, ~25 µs per
//   obstacle (benchmark CPU time).
// - Not thread-safe: use one object per thread. A moved-from object may only
//   be destroyed or assigned to.
class RecognizedUrgency {
 public:
  RecognizedUrgency();
  ~RecognizedUrgency();
  RecognizedUrgency(RecognizedUrgency&&) noexcept;
  RecognizedUrgency& operator=(RecognizedUrgency&&) noexcept;
  RecognizedUrgency(const RecognizedUrgency&) = delete;
  RecognizedUrgency& operator=(const RecognizedUrgency&) = delete;

  // U_r^o of one obstacle (>= 0). Validates its inputs first.
  double evaluate(const UniformBSpline& trajectory, const RecognizedObstacle& obstacle,
                  const RecognizedUrgencyParams& params = {});

  // out[k] = U_r of obstacles[k]; out.size() must equal obstacles.size().
  // All inputs are validated before any obstacle is integrated.
  void evaluate(const UniformBSpline& trajectory, std::span<const RecognizedObstacle> obstacles,
                const RecognizedUrgencyParams& params, std::span<double> out);

  // Integrator work of the last evaluate call.
  const RecognizedUrgencyStats& last_stats() const;

  // Opaque identity of the SUNDIALS solver memory (for tests: it must not
  // change between calls).
  const void* solver_memory() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace SPOT_API

// U_p by SUNDIALS adaptive quadrature per cell (include/spot/urgency.hpp,
// docs/model.md U1): ARKODE's explicit Runge–Kutta integrator on the
// quadrature ODE dq/ds = f(e^s)·e^s, s = ln t ∈ [ln t_min, ln T], with the
// trajectory evaluated exactly at every stage time. Only *_sundials.cc files
// include SUNDIALS (this one and recognized_urgency_sundials.cc).
#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>
#include <omp.h>
#include <sundials/sundials_context.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "kernels/urgency/potential_urgency_internal.hpp"
#include "spot/error.hpp"
#include "spot/urgency.hpp"

namespace spot {

void AdaptiveQuadratureOptions::validate() const {
  detail::require_range("AdaptiveQuadratureOptions", "rtol", rtol, 1e-14, 1e-2);
  detail::require_positive("AdaptiveQuadratureOptions", "atol", atol);
  detail::require_non_negative("AdaptiveQuadratureOptions", "max_step", max_step);
  if (max_steps < 1) {
    throw InvalidArgument("AdaptiveQuadratureOptions.max_steps: must be >= 1 (got " +
                          std::to_string(max_steps) + ")");
  }
}

namespace {

// One point's integrand in s = ln t: f(t)·t, f the integrand of U1 with λ_p.
struct PointProblem {
  const UniformBSpline* trajectory = nullptr;
  const UrgencyParams* params = nullptr;
  double px = 0.0, py = 0.0;
};

int quadrature_rhs(sunrealtype s, N_Vector /*q*/, N_Vector dq, void* user_data) {
  const auto& p = *static_cast<const PointProblem*>(user_data);
  const double t = std::exp(s);
  const Eigen::Vector3d x = p.trajectory->position(t), v = p.trajectory->velocity(t);
  NV_Ith_S(dq, 0) =
      urgency_detail::discount(*p.params, t) *
      urgency_detail::integrand(p.params->sigma_v, t, p.px, p.py, x.x(), x.y(), v.x(), v.y()) * t;
  return 0;
}

// An ARKODE ERK integrator for the scalar quadrature, reused across points
// via ERKStepReInit.
class AdaptiveIntegrator {
 public:
  AdaptiveIntegrator(const UniformBSpline& trajectory, const UrgencyParams& params,
                     const AdaptiveQuadratureOptions& options, double T)
      : s0_(std::log(params.t_min)), s1_(std::log(T)), options_(options) {
    problem_.trajectory = &trajectory;
    problem_.params = &params;
    max_step_ = options.max_step;
    if (max_step_ == 0.0) {
      const double v_max = urgency_detail::top_speed(trajectory, T);
      max_step_ = 0.1;
      if (v_max > 0) max_step_ = std::min(max_step_, 0.25 * std::sqrt(params.sigma_v / T) / v_max);
    }
    try {
      if (SUNContext_Create(nullptr, &context_) != 0) fail("SUNContext_Create");
      q_ = N_VNew_Serial(1, context_);
      if (q_ == nullptr) fail("N_VNew_Serial");
      // Fused vector operations: one call per stage combination instead of
      // one per term (most of the cost for a 1-element state).
      check(N_VEnableFusedOps_Serial(q_, SUNTRUE), "N_VEnableFusedOps_Serial");
      NV_Ith_S(q_, 0) = 0.0;
      memory_ = ERKStepCreate(quadrature_rhs, s0_, q_, context_);
      if (memory_ == nullptr) fail("ERKStepCreate");
      // Options survive ERKStepReInit. Verner 8(5): of the ERK tables tried
      // (Dormand–Prince 5(4) takes ~25% more evaluations at rtol 1e-8).
      check(ERKStepSetTableNum(memory_, ARKODE_VERNER_8_5_6), "ERKStepSetTableNum");
      check(ERKStepSStolerances(memory_, options_.rtol, options_.atol), "ERKStepSStolerances");
      check(ERKStepSetMaxStep(memory_, max_step_), "ERKStepSetMaxStep");
      check(ERKStepSetMaxNumSteps(memory_, options_.max_steps), "ERKStepSetMaxNumSteps");
      check(ERKStepSetUserData(memory_, &problem_), "ERKStepSetUserData");
      check(ERKStepSetErrFile(memory_, nullptr), "ERKStepSetErrFile");
    } catch (...) {
      release();
      throw;
    }
  }
  ~AdaptiveIntegrator() { release(); }
  AdaptiveIntegrator(const AdaptiveIntegrator&) = delete;
  AdaptiveIntegrator& operator=(const AdaptiveIntegrator&) = delete;

  double integrate(double px, double py) {
    problem_.px = px;
    problem_.py = py;
    NV_Ith_S(q_, 0) = 0.0;
    check(ERKStepReInit(memory_, quadrature_rhs, s0_, q_), "ERKStepReInit");
    // The stop time is disabled once reached: set it for every point.
    check(ERKStepSetStopTime(memory_, s1_), "ERKStepSetStopTime");
    sunrealtype s_reached = s0_;
    check(ERKStepEvolve(memory_, s1_, q_, &s_reached, ARK_NORMAL), "ERKStepEvolve");
    return NV_Ith_S(q_, 0);
  }

 private:
  void release() {
    if (memory_ != nullptr) ERKStepFree(&memory_);
    if (q_ != nullptr) N_VDestroy(q_);
    if (context_ != nullptr) SUNContext_Free(&context_);
    memory_ = nullptr;
    q_ = nullptr;
    context_ = nullptr;
  }
  [[noreturn]] static void fail(const char* what) {
    throw InvalidArgument(std::string("potential_urgency_adaptive: SUNDIALS ") + what + " failed");
  }
  static void check(int flag, const char* what) {
    if (flag < 0) {
      std::ostringstream os;
      os << "potential_urgency_adaptive: SUNDIALS " << what << " failed (flag " << flag
         << "); try larger AdaptiveQuadratureOptions.max_steps or rtol";
      throw InvalidArgument(os.str());
    }
  }

  double s0_, s1_;
  AdaptiveQuadratureOptions options_;
  double max_step_ = 0.1;
  PointProblem problem_;
  SUNContext context_ = nullptr;
  N_Vector q_ = nullptr;
  void* memory_ = nullptr;
};

}  // namespace

double potential_urgency_integral_adaptive(double x, double y, const UniformBSpline& trajectory,
                                           const UrgencyParams& params,
                                           const AdaptiveQuadratureOptions& options) {
  const double T = urgency_detail::check_trajectory(trajectory, params);
  options.validate();
  detail::require_finite("potential_urgency_integral_adaptive", "x", x);
  detail::require_finite("potential_urgency_integral_adaptive", "y", y);
  AdaptiveIntegrator integrator(trajectory, params, options, T);
  return integrator.integrate(x, y);
}

void potential_urgency_adaptive(ConstGridView potential_belief, const UniformBSpline& trajectory,
                                const UrgencyParams& params, GridView out,
                                const AdaptiveQuadratureOptions& options) {
  const double T = urgency_detail::check_inputs(potential_belief, trajectory, params, out);
  options.validate();
  urgency_detail::check_belief_values(potential_belief);
  const GridGeometry g = potential_belief.geometry();
  // Results go to a buffer first so that in-place calls stay exact and a
  // SUNDIALS failure leaves `out` untouched.
  std::vector<float> result(static_cast<std::size_t>(g.nx) * g.ny, 0.0f);
  std::string error;
  // Exceptions must not leave the worksharing loop (its barrier): each thread
  // records the first failure and skips the rest of its cells.
  const auto record = [&error](const std::exception& e) {
#pragma omp critical(spot_urgency_adaptive_error)
    if (error.empty()) error = e.what();
  };
#pragma omp parallel
  {
    std::unique_ptr<AdaptiveIntegrator> integrator;
    try {
      integrator = std::make_unique<AdaptiveIntegrator>(trajectory, params, options, T);
    } catch (const std::exception& e) {
      record(e);
    }
#pragma omp for schedule(dynamic, 1)
    for (int j = 0; j < g.ny; ++j) {
      if (!integrator) continue;
      const float* mp = potential_belief.row(j);
      try {
        for (int i = 0; i < g.nx; ++i) {
          if (!(mp[i] > params.skip_threshold)) continue;
          const double q = integrator->integrate(g.cell_centre_x(i), g.cell_centre_y(j));
          result[static_cast<std::size_t>(j) * g.nx + i] = static_cast<float>(mp[i] * q);
        }
      } catch (const std::exception& e) {
        record(e);
        integrator.reset();
      }
    }
  }
  if (!error.empty()) throw InvalidArgument(error);
  for (int j = 0; j < g.ny; ++j) {
    std::copy_n(result.data() + static_cast<std::size_t>(j) * g.nx, g.nx, out.row(j));
  }
}

}  // namespace spot

// U_r of recognized obstacles, the public entry's validation
// (include/spot/recognized_urgency.hpp, docs/model.md U4–U6): the parameters,
// the trajectory and the obstacles, each failure naming its field; shared by
// the SUNDIALS production path (recognized_urgency_sundials.cc) and the
// definition (recognized_urgency_reference.cc).
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "spot/error.hpp"
#include "spot/recognized_urgency.hpp"

namespace spot {
namespace {

[[noreturn]] void fail(const std::string& field, const std::string& rule, double value) {
  std::ostringstream os;
  os << field << ": " << rule << " (got " << value << ")";
  throw InvalidArgument(os.str());
}

std::string obstacle_field(std::size_t k, const char* field) {
  return "obstacles[" + std::to_string(k) + "]." + field;
}

void check_obstacle(std::size_t k, const RecognizedObstacle& o) {
  const struct {
    const char* name;
    double value;
  } finite_fields[] = {{"x", o.x}, {"y", o.y}, {"vx", o.vx}, {"vy", o.vy}};
  for (const auto& f : finite_fields) {
    if (!std::isfinite(f.value)) fail(obstacle_field(k, f.name), "must be finite", f.value);
  }
  // Bounds keep Σ(t) = P_o + ½σ_a(t_o+t)² I far from overflow.
  if (!std::isfinite(o.age_s) || o.age_s < 0 || o.age_s > 1e6) {
    fail(obstacle_field(k, "age_s"), "must be finite and in [0, 1e6] s", o.age_s);
  }
  if (!std::isfinite(o.cov_xx) || o.cov_xx < 0 || o.cov_xx > 1e12) {
    fail(obstacle_field(k, "cov_xx"), "must be finite and in [0, 1e12]", o.cov_xx);
  }
  if (!std::isfinite(o.cov_yy) || o.cov_yy < 0 || o.cov_yy > 1e12) {
    fail(obstacle_field(k, "cov_yy"), "must be finite and in [0, 1e12]", o.cov_yy);
  }
  // P_o positive semidefinite: cov_xy² <= cov_xx·cov_yy (relative slack for
  // a covariance that is singular up to rounding).
  if (!std::isfinite(o.cov_xy) || o.cov_xy * o.cov_xy > o.cov_xx * o.cov_yy * (1.0 + 1e-12)) {
    fail(obstacle_field(k, "cov_xy"),
         "must be finite with cov_xy² <= cov_xx·cov_yy (P_o positive semidefinite)", o.cov_xy);
  }
}

}  // namespace

void RecognizedUrgencyParams::validate() const {
  constexpr const char* kOwner = "RecognizedUrgencyParams";
  detail::require_positive(kOwner, "sigma_a", sigma_a);
  detail::require_non_negative(kOwner, "lambda_r", lambda_r);
  detail::require_non_negative(kOwner, "discount_time", discount_time);
  detail::require_positive(kOwner, "t_min", t_min);
  detail::require_finite(kOwner, "horizon_s", horizon_s);
  if (!(horizon_s > t_min)) {
    fail(std::string(kOwner) + ".horizon_s", "must be > t_min = " + std::to_string(t_min),
         horizon_s);
  }
  detail::require_range(kOwner, "rtol", rtol, 1e-13, 1e-2);
  detail::require_positive(kOwner, "atol", atol);
  detail::require_positive(kOwner, "peak_fraction", peak_fraction);
  detail::require_range(kOwner, "peak_fraction", peak_fraction, 0.0, 4.0);
  detail::require_positive(kOwner, "max_step", max_step);
}

double validate_recognized_urgency(const UniformBSpline& trajectory,
                                   std::span<const RecognizedObstacle> obstacles,
                                   const RecognizedUrgencyParams& params) {
  params.validate();
  if (trajectory.empty()) {
    throw InvalidArgument("trajectory: must not be empty (need >= 4 control points)");
  }
  const double duration = trajectory.duration();
  if (!(duration > params.t_min)) {
    fail("trajectory.duration",
         "must be > RecognizedUrgencyParams.t_min = " + std::to_string(params.t_min) + " s",
         duration);
  }
  for (std::size_t k = 0; k < obstacles.size(); ++k) check_obstacle(k, obstacles[k]);
  return std::min(params.horizon_s, duration);
}

}  // namespace spot

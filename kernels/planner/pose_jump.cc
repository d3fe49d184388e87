// (F1) Pose-jump detection (kernels/planner/pose_jump.hpp).
#include "kernels/planner/pose_jump.hpp"

#include "spot/error.hpp"

namespace spot {

void PoseJumpParams::validate() const {
  const char* o = "PlannerParams.pose_jump";
  detail::require_range(o, "threshold", threshold, 0.0, 1e3);
  detail::require_range(o, "window", window, 1, planner::kMaxPoseJumpWindow);
  detail::require_range(o, "max_step_dt", max_step_dt, 0.0, 1e3);
  detail::require_positive(o, "max_step_dt", max_step_dt);
}

}  // namespace spot

namespace spot::planner {

namespace {
// (F1) Each window's offsets lie within this share of the threshold of its
// mean: a ramp (a velocity that does not match the positions) never passes
// with window >= 2, since its windows' means differ by window·s and spread
// by s·(window − 1)/2 for a slope of s per step.
constexpr double kSpreadShare = 0.25;
}  // namespace

void PoseJumpDetector::restart(double time, const Eigen::Vector2d& position,
                               const Eigen::Vector2d& velocity) {
  started_ = true;
  last_time_ = time;
  last_velocity_ = velocity;
  dead_reckoned_ = position;
  head_ = 0;
  count_ = 0;
}

Eigen::Vector2d PoseJumpDetector::mean(int first, int count) const {
  const int size = 2 * params_.window;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (int k = 0; k < count; ++k) sum += offsets_[(head_ + first + k) % size];
  return sum / count;
}

bool PoseJumpDetector::within(int first, int count, const Eigen::Vector2d& centre,
                              double radius) const {
  const int size = 2 * params_.window;
  for (int k = 0; k < count; ++k) {
    if ((offsets_[(head_ + first + k) % size] - centre).norm() > radius) return false;
  }
  return true;
}

Eigen::Vector2d PoseJumpDetector::update(double time, const Eigen::Vector2d& position,
                                         const Eigen::Vector2d& velocity) {
  const Eigen::Vector2d none = Eigen::Vector2d::Zero();
  if (params_.threshold <= 0.0) return none;
  if (!started_ || time - last_time_ > params_.max_step_dt) {
    restart(time, position, velocity);
  } else {
    dead_reckoned_ += 0.5 * (last_velocity_ + velocity) * (time - last_time_);
    last_time_ = time;
    last_velocity_ = velocity;
  }
  const int w = params_.window, size = 2 * w;
  // The ring holds the last 2·window offsets; head_ is the oldest once full.
  offsets_[(head_ + count_) % size] = position - dead_reckoned_;
  if (count_ < size) {
    ++count_;
  } else {
    head_ = (head_ + 1) % size;
  }
  if (count_ < size) return none;
  const Eigen::Vector2d pre = mean(0, w), post = mean(w, w);
  const Eigen::Vector2d jump = post - pre;
  const double spread = kSpreadShare * params_.threshold;
  if (jump.norm() <= params_.threshold || !within(0, w, pre, spread) ||
      !within(w, w, post, spread)) {
    return none;
  }
  restart(time, position, velocity);
  return jump;
}

}  // namespace spot::planner

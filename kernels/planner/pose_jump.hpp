// kernels/planner/pose_jump.hpp — (F1) the detector of a step of the
// position estimate (PoseJumpParams, include/spot/planner.hpp; docs/planner.md
// "Faults"). Internal to the planner (not installed).
#pragma once

#include <array>

#include <Eigen/Core>

#include "spot/planner.hpp"

namespace spot::planner {

// Largest PoseJumpParams::window (the ring holds two windows).
constexpr int kMaxPoseJumpWindow = 16;

class PoseJumpDetector {
 public:
  explicit PoseJumpDetector(const PoseJumpParams& params) : params_(params) {}

  // One step (time s, horizontal position and velocity of the estimate).
  // Returns the jump d (m) when (F1) declares one at this step, else 0; after
  // a jump (or a gap longer than max_step_dt) the windows start afresh.
  // Allocation-free, O(window).
  Eigen::Vector2d update(double time, const Eigen::Vector2d& position,
                         const Eigen::Vector2d& velocity);

 private:
  void restart(double time, const Eigen::Vector2d& position, const Eigen::Vector2d& velocity);
  Eigen::Vector2d mean(int first, int count) const;  // of the ring, oldest = 0
  bool within(int first, int count, const Eigen::Vector2d& centre, double radius) const;

  PoseJumpParams params_;
  bool started_ = false;
  double last_time_ = 0.0;
  Eigen::Vector2d last_velocity_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d dead_reckoned_ = Eigen::Vector2d::Zero();        // D_k
  std::array<Eigen::Vector2d, 2 * kMaxPoseJumpWindow> offsets_{};  // o, ring
  int head_ = 0;                                                   // next slot of the ring
  int count_ = 0;                                                  // offsets held, <= 2·window
};

}  // namespace spot::planner

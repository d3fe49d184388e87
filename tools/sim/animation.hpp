// An animation of one trial (spot run --animate FILE.gif): per replan, the
// potential belief M_p and the potential urgency U_p of the planner's window
// side by side, with the inflated map, the planned trajectory, the UAV, the
// camera sector and the true pedestrians; written as an animated GIF
// (giflib).
#pragma once

#include <memory>
#include <string>

#include "tools/sim/scenario.hpp"
#include "tools/sim/trial.hpp"

namespace spot::sim {

class Animation {
 public:
  // Frames are taken every `every` replans (0.1 s each by default).
  Animation(const Scenario& scenario, std::string path, int every = 2, int scale = 1);
  ~Animation();
  void add(const ReplanView& view);
  // Encodes and writes the file; throws std::runtime_error naming the path.
  void finish();
  int frames() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spot::sim

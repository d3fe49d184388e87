// The YAML inputs of `spot kernels urgency` (a trajectory and recognized
// obstacles), read with errors that name the file and key (spot::
// InvalidArgument, exit status 2). Separate from the CLI so that the fuzz
// target tests/fuzz/fuzz_kernel_inputs.cc reaches them.
#pragma once

#include <string>
#include <vector>

#include "spot/recognized_urgency.hpp"
#include "spot/trajectory.hpp"

namespace spot::tools {

// knot_span: > 0; control_points: at least 4 [x, y, z], finite.
UniformBSpline load_trajectory_yaml(const std::string& path);

// obstacles: [{position [x, y], velocity [vx, vy], covariance [xx, xy, yy],
// age, radius}]; position required. An empty path gives no obstacles.
std::vector<RecognizedObstacle> load_obstacles_yaml(const std::string& path);

}  // namespace spot::tools

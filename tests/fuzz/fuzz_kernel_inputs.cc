// libFuzzer target: the parameter YAML files of `spot kernels urgency`
// (tools/common/kernel_inputs.cc: the trajectory and the recognized
// obstacles, read with tools/common/yaml_input.cc), each through a
// per-process temporary file, then what the CLI does with them: U_p on a
// small grid and U_r per obstacle.
// Input: the trajectory YAML, optionally followed by a line "%%" and the
// obstacles YAML. Contract: each loader returns or throws
// spot::InvalidArgument naming the file; the kernels then return finite
// values or throw spot::InvalidArgument; nothing else.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "spot/error.hpp"
#include "spot/grid.hpp"
#include "spot/recognized_urgency.hpp"
#include "spot/urgency.hpp"
#include "tests/fuzz/fuzz_common.hpp"
#include "tools/common/kernel_inputs.hpp"

namespace spot::fuzz {

int kernel_inputs_one_input(const std::uint8_t* data, std::size_t size) {
  static TempFile traj_file(".trajectory.yaml"), obstacles_file(".obstacles.yaml");
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::size_t cut = text.find("\n%%\n");
  const std::string traj_text = text.substr(0, cut);
  const std::string obs_text = cut == std::string::npos ? std::string() : text.substr(cut + 4);
  const auto* traj_bytes = reinterpret_cast<const std::uint8_t*>(traj_text.data());
  const auto* obs_bytes = reinterpret_cast<const std::uint8_t*>(obs_text.data());
  UniformBSpline traj;
  std::vector<RecognizedObstacle> obstacles;
  bool traj_ok = false;
  try {
    traj = tools::load_trajectory_yaml(traj_file.write(traj_bytes, traj_text.size()));
    traj_ok = true;
  } catch (const InvalidArgument&) {
  }
  if (cut != std::string::npos) {
    try {
      obstacles = tools::load_obstacles_yaml(obstacles_file.write(obs_bytes, obs_text.size()));
    } catch (const InvalidArgument&) {
      obstacles.clear();
    }
  }
  if (!traj_ok) return 0;
  check(traj.size() >= 4 && traj.knot_span() > 0.0, "a loaded trajectory is usable");
  try {
    GridGeometry g;
    g.origin_x = -2.0;
    g.origin_y = -2.0;
    g.resolution = 0.25;
    g.nx = 16;
    g.ny = 16;
    Grid mp(g, 0.5f), up(g);
    UrgencyParams params;  // as spot kernels urgency: horizon 3 s, t_min 0.1 s
    params.horizon_s = 3.0;
    params.t_min = 0.1;
    PotentialUrgency workspace;
    potential_urgency(mp.view(), traj, params, up.view(), workspace);
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) check(std::isfinite(up(i, j)), "finite U_p");
  } catch (const InvalidArgument&) {
  }
  if (obstacles.empty()) return 0;
  try {
    RecognizedUrgencyParams rparams;
    rparams.horizon_s = 3.0;
    rparams.t_min = 0.1;
    std::vector<double> ur(obstacles.size());
    RecognizedUrgency recognized;
    recognized.evaluate(traj, obstacles, rparams, ur);
    for (double u : ur) check(std::isfinite(u), "finite U_r");
  } catch (const InvalidArgument&) {
  }
  return 0;
}

}  // namespace spot::fuzz

#ifndef SPOT_FUZZ_NO_MAIN
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return spot::fuzz::kernel_inputs_one_input(data, size);
}
#endif

// `spot kernels …`: runs one kernel on inputs from files and writes its
// outputs as .npy / JSON, so results can be checked outside the library.
//   spot kernels urgency --grid mp.npy --origin X Y --resolution R
//                        --trajectory traj.yaml [--obstacles obs.yaml]
//                        [--impl fast|reference|adaptive] [--out DIR]
//   spot kernels diffuse --grid mp.npy --origin X Y --resolution R
//                        [--elapsed S] [--impl fast|reference] [--out DIR]
// Grids: a 2-D float32/float64 .npy of shape (ny, nx), array[j, i] = cell
// (i, j), cell (0, 0)'s lower-left corner at the origin.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "spot/belief.hpp"
#include "spot/error.hpp"
#include "spot/recognized_urgency.hpp"
#include "spot/trajectory.hpp"
#include "spot/urgency.hpp"
#include "tools/cli/commands.hpp"
#include "tools/common/atomic_file.hpp"
#include "tools/common/kernel_inputs.hpp"
#include "tools/common/npy.hpp"
#include "tools/common/output_dir.hpp"
#include "tools/common/yaml_input.hpp"

namespace spot::cli {
namespace {

struct GridInput {
  std::string path;
  std::vector<double> origin{0.0, 0.0};
  double resolution = 0.1;
};

void add_grid_options(CLI::App* cmd, GridInput& in) {
  cmd->add_option("--grid", in.path, "Input grid (.npy, shape (ny, nx))")->required();
  cmd->add_option("--origin", in.origin, "World x y of cell (0,0)'s lower-left corner (m)")
      ->expected(2)
      ->capture_default_str();
  cmd->add_option("--resolution", in.resolution, "Cell side (m)")->capture_default_str();
}

Grid load_grid(const GridInput& in) {
  if (!(in.resolution > 0.0) || !std::isfinite(in.resolution)) {
    throw InvalidArgument("--resolution: must be finite and > 0");
  }
  return tools::read_npy_grid(in.path, in.origin[0], in.origin[1], in.resolution);
}

std::string prepare_out(const std::string& dir) {
  tools::make_output_dir(dir, "--out");
  return dir;
}

nlohmann::json grid_json(const GridGeometry& g) {
  return {{"nx", g.nx},
          {"ny", g.ny},
          {"origin", {g.origin_x, g.origin_y}},
          {"resolution", g.resolution}};
}

void write_json(const std::string& path, const nlohmann::json& j) {
  tools::write_file_atomic(path, j.dump(2) + "\n");  // temporary file + rename
}

double grid_sum(const Grid& g) {
  double s = 0.0;
  for (int j = 0; j < g.ny(); ++j)
    for (int i = 0; i < g.nx(); ++i) s += g(i, j);
  return s;
}

struct UrgencyArgs {
  GridInput grid;
  std::string trajectory, obstacles, impl = "fast", out = "out/kernels";
  double horizon = 3.0, t_min = 0.1;
};

int run_urgency(const UrgencyArgs& a) {
  const Grid mp = load_grid(a.grid);
  const UniformBSpline traj = tools::load_trajectory_yaml(a.trajectory);
  const std::vector<RecognizedObstacle> obstacles = tools::load_obstacles_yaml(a.obstacles);
  UrgencyParams params;
  params.horizon_s = a.horizon;
  params.t_min = a.t_min;
  params.validate();
  const std::string dir = prepare_out(a.out);
  Grid up(mp.geometry());
  const auto t0 = std::chrono::steady_clock::now();
  int nodes = 0;
  if (a.impl == "fast") {
    PotentialUrgency workspace;
    potential_urgency(mp.view(), traj, params, up.view(), workspace);
    nodes = workspace.stats().nodes;
  } else if (a.impl == "reference") {
    potential_urgency_reference(mp.view(), traj, params, up.view());
  } else if (a.impl == "adaptive") {
    potential_urgency_adaptive(mp.view(), traj, params, up.view());
  } else {
    throw InvalidArgument("--impl: must be fast, reference or adaptive (got '" + a.impl + "')");
  }
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  tools::write_npy(dir + "/urgency_potential.npy", up.view());
  RecognizedUrgencyParams rparams;
  rparams.horizon_s = a.horizon;
  rparams.t_min = a.t_min;
  std::vector<double> ur(obstacles.size());
  if (!obstacles.empty()) {
    RecognizedUrgency recognized;
    recognized.evaluate(traj, obstacles, rparams, ur);
  }
  const double res2 = mp.geometry().resolution * mp.geometry().resolution;
  nlohmann::json j = {{"kernel", "urgency"},
                      {"impl", a.impl},
                      {"grid", grid_json(mp.geometry())},
                      {"trajectory",
                       {{"file", a.trajectory},
                        {"control_points", traj.size()},
                        {"knot_span", traj.knot_span()},
                        {"duration", traj.duration()}}},
                      {"horizon", params.horizon_s},
                      {"t_min", params.t_min},
                      {"potential",
                       {{"file", "urgency_potential.npy"},
                        {"integral", grid_sum(up) * res2},
                        {"nodes", nodes},
                        {"time_ms", ms}}},
                      {"recognized", ur}};
  write_json(dir + "/urgency.json", j);
  std::printf("U_p: %s, integral %.6g, %.2f ms -> %s/urgency_potential.npy\n", a.impl.c_str(),
              grid_sum(up) * res2, ms, dir.c_str());
  for (std::size_t k = 0; k < ur.size(); ++k) std::printf("U_r[%zu] = %.6g\n", k, ur[k]);
  std::printf("summary: %s/urgency.json\n", dir.c_str());
  return 0;
}

struct DiffuseArgs {
  GridInput grid;
  std::string impl = "fast", out = "out/kernels";
  double elapsed = 0.1;
};

int run_diffuse(const DiffuseArgs& a) {
  Grid mp = load_grid(a.grid);
  BeliefParams params;
  const double sigma = diffusion_sigma_cells(params, a.elapsed, mp.geometry().resolution);
  const std::string dir = prepare_out(a.out);
  Grid out(mp.geometry());
  if (a.impl == "fast") {
    out = mp;
    GaussianDiffusion diffusion;
    diffusion.apply(out.view(), sigma, params.prior, params.truncation_sigmas);
  } else if (a.impl == "reference") {
    diffuse_reference(mp.view(), out.view(), sigma, params.prior, params.truncation_sigmas);
  } else {
    throw InvalidArgument("--impl: must be fast or reference (got '" + a.impl + "')");
  }
  tools::write_npy(dir + "/diffused.npy", out.view());
  write_json(dir + "/diffuse.json", {{"kernel", "diffuse"},
                                     {"impl", a.impl},
                                     {"grid", grid_json(mp.geometry())},
                                     {"elapsed_s", a.elapsed},
                                     {"sigma_cells", sigma},
                                     {"border", params.prior}});
  std::printf("diffused (sigma %.4f cells) -> %s/diffused.npy\n", sigma, dir.c_str());
  return 0;
}

}  // namespace

void register_kernels(CLI::App& app, Action& action) {
  CLI::App* kernels =
      app.add_subcommand("kernels", "Run one kernel on inputs from files (.npy, YAML)");
  kernels->require_subcommand(1);

  auto ua = std::make_shared<UrgencyArgs>();
  CLI::App* urgency =
      kernels->add_subcommand("urgency", "U_p map (.npy) and U_r per obstacle (JSON)");
  add_grid_options(urgency, ua->grid);
  urgency
      ->add_option("--trajectory", ua->trajectory, "YAML: knot_span, control_points [[x,y,z],...]")
      ->required();
  urgency->add_option("--obstacles", ua->obstacles,
                      "YAML: obstacles: [{position, velocity, covariance [xx,xy,yy], age}]");
  urgency->add_option("--impl", ua->impl, "fast | reference | adaptive (SUNDIALS)")
      ->capture_default_str();
  urgency->add_option("--horizon", ua->horizon, "T (s)")->capture_default_str();
  urgency->add_option("--t-min", ua->t_min, "t_min (s)")->capture_default_str();
  urgency->add_option("--out", ua->out, "Output directory")->capture_default_str();
  urgency->callback([&action, ua] { action = [ua] { return run_urgency(*ua); }; });

  auto da = std::make_shared<DiffuseArgs>();
  CLI::App* diffuse =
      kernels->add_subcommand("diffuse", "Belief predict (B1, B2) of a grid (.npy)");
  add_grid_options(diffuse, da->grid);
  diffuse->add_option("--elapsed", da->elapsed, "Prediction time (s)")->capture_default_str();
  diffuse->add_option("--impl", da->impl, "fast | reference")->capture_default_str();
  diffuse->add_option("--out", da->out, "Output directory")->capture_default_str();
  diffuse->callback([&action, da] { action = [da] { return run_diffuse(*da); }; });
}

}  // namespace spot::cli

// `spot demo belief`: flies a camera through an L-shaped corridor on the
// belief kernels alone (predict, visibility clearing, occupied cells, the
// recognized-obstacle raster) and writes a picture of M_p and M_r. It is the
// README's first command until `spot eval` exists.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "spot/belief.hpp"
#include "spot/error.hpp"
#include "spot/visibility.hpp"
#include "tools/cli/commands.hpp"
#include "tools/common/output_dir.hpp"
#include "tools/common/image.hpp"

namespace spot::cli {
namespace {

struct Box {
  double x0, y0, x1, y1;
};

// The simple-corner layout (SPEC 4): corridor 3 m wide along +x, then a 90°
// left turn around the inner wall corner at (8, 1.5).
const std::vector<Box> kWalls = {
    {-6.0, -2.0, 11.0, -1.5},  // outer wall of the first leg
    {-6.0, 1.5, 8.0, 2.0},     // inner wall of the first leg
    {10.5, -2.0, 11.0, 14.0},  // outer wall of the second leg
    {7.5, 2.0, 8.0, 14.0},     // inner wall of the second leg
};

void rasterize_walls(Grid& occupancy) {
  const GridGeometry& g = occupancy.geometry();
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const double x = g.cell_centre_x(i), y = g.cell_centre_y(j);
      float v = 0.0f;
      for (const Box& b : kWalls)
        if (x >= b.x0 && x <= b.x1 && y >= b.y0 && y <= b.y1) v = 1.0f;
      occupancy(i, j) = v;
    }
}

// Per-azimuth returns by marching each bin's centre ray through the
// occupancy grid (the simulator renders depth images with Embree instead).
void march_returns(const Grid& occupancy, const CameraPose2D& cam, const FovParams& fov,
                   std::vector<float>& ranges) {
  const GridGeometry& g = occupancy.geometry();
  const double hfov = fov.hfov_deg * M_PI / 180.0, w = hfov / ranges.size();
  for (std::size_t b = 0; b < ranges.size(); ++b) {
    const double a = cam.yaw - hfov / 2 + (b + 0.5) * w;
    ranges[b] = std::numeric_limits<float>::infinity();
    for (double r = 0.0; r <= fov.range_max; r += 0.5 * g.resolution) {
      const int i = g.cell_x(cam.x + r * std::cos(a)), j = g.cell_y(cam.y + r * std::sin(a));
      if (g.contains(i, j) && occupancy(i, j) >= 0.5f) {
        ranges[b] = static_cast<float>(r);
        break;
      }
    }
  }
}

// The camera path: along the first leg's centre line (y = 0) to the turn,
// then up the second leg (x = 9.25), at 1.5 m/s, looking where it flies.
void camera_at(double t, double& x, double& y, double& yaw) {
  const double speed = 1.5, x_start = -3.0, x_turn = 9.25;
  const double s = speed * t, first_leg = x_turn - x_start;
  if (s < first_leg) {
    x = x_start + s;
    y = 0.0;
    yaw = 0.0;
  } else {
    x = x_turn;
    y = std::min(s - first_leg, 12.0);
    yaw = M_PI / 2;
  }
}

int run_belief_demo(const std::string& out_dir, int steps, int cells) {
  if (steps < 1 || steps > 10000)
    throw InvalidArgument("demo belief --steps: must be in [1, 10000]");
  if (cells < 16 || cells > 4000)
    throw InvalidArgument("demo belief --size: must be in [16, 4000]");
  tools::make_output_dir(out_dir, "demo belief --out");
  BeliefParams params;
  FovParams fov;
  GridGeometry g;
  g.resolution = 0.1;
  g.nx = g.ny = cells;
  g.origin_x = 2.0 - 0.5 * cells * g.resolution;
  g.origin_y = 4.0 - 0.5 * cells * g.resolution;
  Grid potential(g, params.prior), recognized(g, 0.0f), occupancy(g, 0.0f), seen(g, 0.0f);
  rasterize_walls(occupancy);
  GaussianDiffusion diffusion(cells, cells);
  std::vector<float> ranges(88);
  std::vector<std::array<double, 2>> path;
  RecognizedObstacle pedestrian;
  pedestrian.cov_xx = pedestrian.cov_yy = 0.05;
  double t_predict = 0, t_clear = 0, t_raster = 0;
  using clock = std::chrono::steady_clock;
  auto us = [](clock::time_point a, clock::time_point b) {
    return std::chrono::duration<double, std::micro>(b - a).count();
  };
  for (int step = 0; step < steps; ++step) {
    const double t = step * params.dt;
    CameraPose2D cam;
    camera_at(t, cam.x, cam.y, cam.yaw);
    path.push_back({cam.x, cam.y});
    const auto t0 = clock::now();
    predict_potential_belief(potential.view(), params, params.dt, diffusion);
    const auto t1 = clock::now();
    march_returns(occupancy, cam, fov, ranges);
    clear_visible(potential.view(), cam, fov, ranges);
    mark_visible(seen.view(), cam, fov, ranges);
    clear_occupied(potential.view(), occupancy.view(), params);
    const auto t2 = clock::now();
    // A pedestrian behind the corner, last seen at the start, walking -y.
    pedestrian.x = 9.25;
    pedestrian.y = 12.0 - 0.8 * t;
    pedestrian.vy = -0.8;
    pedestrian.age_s = std::min(t, 2.0);
    rasterize_recognized(recognized.view(), std::span(&pedestrian, 1), params);
    const auto t3 = clock::now();
    t_predict += us(t0, t1);
    t_clear += us(t1, t2);
    t_raster += us(t2, t3);
  }
  // Picture: M_p (left) and M_r (right), walls black, path white.
  const int scale = cells <= 400 ? 2 : 1;
  tools::Image mp = tools::heat_map(potential.view(), 0.0, params.prior, scale);
  float peak = 0.0f;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) peak = std::max(peak, recognized(i, j));
  tools::Image mr = tools::heat_map(recognized.view(), 0.0, std::max(1e-6f, peak), scale);
  for (tools::Image* img : {&mp, &mr}) {
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        if (occupancy(i, j) >= 0.5f)
          img->fill_rect(i * scale, (g.ny - 1 - j) * scale, (i + 1) * scale, (g.ny - j) * scale,
                         {0, 0, 0});
    for (std::size_t k = 1; k < path.size(); ++k) {
      auto px = [&](double x) { return (x - g.origin_x) / g.resolution * scale; };
      auto py = [&](double y) { return (g.ny - (y - g.origin_y) / g.resolution) * scale; };
      img->line(px(path[k - 1][0]), py(path[k - 1][1]), px(path[k][0]), py(path[k][1]),
                {255, 255, 255}, 2);
    }
  }
  tools::Image both(mp.width() * 2 + 10, mp.height());
  both.paste(mp, 0, 0);
  both.paste(mr, mp.width() + 10, 0);
  const std::string png = out_dir + "/belief_demo.png";
  both.write_png(png);
  double sum = 0.0, seen_cells = 0.0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      sum += potential(i, j);
      seen_cells += seen(i, j);
    }
  std::printf("belief demo: %d steps of %.1f s on a %dx%d grid (%.1f m at %.2f m)\n", steps,
              params.dt, cells, cells, cells * g.resolution, g.resolution);
  std::printf("  cells ever seen        : %.0f (%.1f %%)\n", seen_cells,
              100.0 * seen_cells / g.cells());
  std::printf("  mean M_p               : %.4f (prior %.2f)\n", sum / g.cells(), params.prior);
  std::printf(
      "  per step, mean         : predict %.1f us, visibility+occupied %.1f us, M_r %.1f us\n",
      t_predict / steps, t_clear / steps, t_raster / steps);
  std::printf(
      "  picture                : %s (left M_p, right M_r; walls black, camera path white)\n",
      png.c_str());
  return 0;
}

}  // namespace

void register_demo(CLI::App& app, Action& action) {
  CLI::App* demo = app.add_subcommand("demo", "Small demonstrations of the kernels");
  demo->require_subcommand(1);
  CLI::App* belief =
      demo->add_subcommand("belief", "Belief map around a blind corner, as a picture");
  auto out = std::make_shared<std::string>("out");
  auto steps = std::make_shared<int>(150);
  auto size = std::make_shared<int>(400);
  belief->add_option("--out", *out, "Output directory")->capture_default_str();
  belief->add_option("--steps", *steps, "Belief steps of 0.1 s")->capture_default_str();
  belief->add_option("--size", *size, "Grid side in cells (0.1 m each)")->capture_default_str();
  belief->callback([&action, out, steps, size] {
    action = [out, steps, size] { return run_belief_demo(*out, *steps, *size); };
  });
}

}  // namespace spot::cli

// Camera yaw by occlusion-aware sector urgency (include/spot/camera_yaw.hpp,
// docs/model.md Y1–Y5): the three references, by brute force over every cell
// of the urgency grid with the exact bins of sector_yaw_internal.hpp, and the
// grid ray marching they see through (kernels/common/grid_ray_walk.hpp).
//
// The references must round exactly like the fast kernel (sector_yaw.cc,
// sector_yaw_simd.cc), which equals sector_yaw_from_radii_reference
// bit for bit: no fused multiply-add in any file of this kernel (GCC contracts
// by default in C++ when the target has FMA).
#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "kernels/common/grid_ray_walk.hpp"
#include "kernels/visibility/sector_yaw_internal.hpp"
#include "spot/camera_yaw.hpp"
#include "spot/error.hpp"

namespace spot {

namespace {

using yaw_detail::add_obstacles;
using yaw_detail::best_window;
using yaw_detail::BinEdges;
using yaw_detail::obstacle_directions;
using yaw_detail::prepare;
using yaw_detail::require_finite_bins;
using yaw_detail::validate_inputs;
using yaw_detail::validate_occupancy;
using yaw_detail::within;

// --------------------------------------------------------- grid ray marching

// Visits, in order, the cells of grid g that the ray (x0, y0) + t·(ux, uy),
// t ∈ [0, tmax], passes through, with the t at which it enters each, on the
// one grid walk (kernels/common/grid_ray_walk.hpp: diagonal step at an exact
// corner, accumulated boundaries). Stops when visit(i, j, t) returns true, or
// before the first cell entered after min(tmax, the grid's exit).
template <typename Visit>
void march(const GridGeometry& g, double x0, double y0, double ux, double uy, double tmax,
           Visit&& visit) {
  const detail::RayClip clip = detail::clip_ray_to_grid(g, x0, y0, ux, uy, tmax);
  if (!clip.hit) return;
  detail::walk_grid_ray(g, x0, y0, ux, uy, clip, [&](int i, int j, double t_in, double) {
    return !(t_in <= clip.t1) || visit(i, j, t_in);
  });
}

bool occupied_cell(ConstGridView occupancy, float threshold, int i, int j) {
  return occupancy.row(j)[i] >= threshold;
}

bool camera_in_wall(ConstGridView occupancy, float threshold, const CameraPose2D& camera) {
  const GridGeometry& g = occupancy.geometry();
  if (occupancy.empty()) return false;
  const double fi = (camera.x - g.origin_x) / g.resolution;
  const double fj = (camera.y - g.origin_y) / g.resolution;
  if (!(fi >= 0.0 && fj >= 0.0 && fi < g.nx && fj < g.ny)) return false;
  return occupied_cell(occupancy, threshold, static_cast<int>(fi), static_cast<int>(fj));
}

// Line of sight from the camera to point (x, y): no occupied cell is entered
// before the point's own cell (or before the point, if outside the grid).
bool line_of_sight(ConstGridView occupancy, float threshold, const CameraPose2D& camera, double x,
                   double y) {
  const GridGeometry& g = occupancy.geometry();
  const double dx = x - camera.x, dy = y - camera.y;
  const double dist = std::sqrt(dx * dx + dy * dy);
  if (dist == 0.0) return true;
  const int ti = static_cast<int>(std::floor((x - g.origin_x) / g.resolution));
  const int tj = static_cast<int>(std::floor((y - g.origin_y) / g.resolution));
  bool visible = true;
  march(g, camera.x, camera.y, dx / dist, dy / dist, dist, [&](int i, int j, double t) {
    if ((i == ti && j == tj) || t >= dist) return true;
    if (occupied_cell(occupancy, threshold, i, j)) {
      visible = false;
      return true;
    }
    return false;
  });
  return visible;
}

// Distance from the camera along unit direction (ux, uy) to the first
// occupied cell, capped at `range` (0 when the camera's own cell is occupied).
double ray_reach(ConstGridView occupancy, float threshold, const CameraPose2D& camera, double ux,
                 double uy, double range) {
  double hit = range;
  march(occupancy.geometry(), camera.x, camera.y, ux, uy, range, [&](int i, int j, double t) {
    if (!occupied_cell(occupancy, threshold, i, j)) return false;
    hit = std::min(range, t);
    return true;
  });
  return hit;
}

// ρ_k (Y2) and the obstacles' reach by marching through the occupancy grid.
void march_fan(ConstGridView occupancy, float threshold, const CameraPose2D& camera, double range,
               std::span<const ObstacleUrgency> obstacles, SectorYawScratch& s,
               std::span<double> rho) {
  for (int k = 0; k < s.bins; ++k) {
    rho[k] = ray_reach(occupancy, threshold, camera, s.ray_cos[k], s.ray_sin[k], range);
  }
  obstacle_directions(obstacles, camera, s);
  for (std::size_t o = 0; o < obstacles.size(); ++o) {
    s.obstacle_reach[o] =
        ray_reach(occupancy, threshold, camera, s.obstacle_cos[o], s.obstacle_sin[o], range);
  }
}

// B_k from cells by brute force over the whole urgency grid (Y3); visible(i,
// j, d2, k) says whether cell (i, j) at squared distance d2 in bin k counts.
// Cells beyond max_d2 are skipped before binning (they never count).
template <typename Visible>
void bin_cells_brute_force(ConstGridView urgency, const CameraPose2D& camera, const BinEdges& edges,
                           double max_d2, Visible&& visible, std::span<double> bins) {
  const GridGeometry& g = urgency.geometry();
  const double res2 = g.resolution * g.resolution;
  for (int j = 0; j < g.ny; ++j) {
    const float* row = urgency.row(j);
    const double dy = g.cell_centre_y(j) - camera.y;
    for (int i = 0; i < g.nx; ++i) {
      const double dx = g.cell_centre_x(i) - camera.x;
      const double d2 = dx * dx + dy * dy;
      if (d2 > max_d2) continue;
      const int k = edges.bin_of(dx, dy);
      if (visible(i, j, d2, k)) bins[k] += static_cast<double>(row[i]) * res2;
    }
  }
}

// Y3–Y5 by brute force over every cell for the radii in result.visible_radius.
void brute_force_from_radii(ConstGridView urgency, std::span<const ObstacleUrgency> obstacles,
                            const CameraPose2D& camera, const SectorYawParams& params,
                            std::span<const double> obstacle_reach, SectorYawResult& result) {
  const double rmin2 = params.fov.range_min * params.fov.range_min;
  const BinEdges edges(result.scratch);
  const std::vector<double>& rho = result.visible_radius;
  const double max_rho = *std::max_element(rho.begin(), rho.end());
  bin_cells_brute_force(
      urgency, camera, edges, max_rho * max_rho,
      [&](int, int, double d2, int k) { return within(d2, rmin2, rho[k]); }, result.bins);
  add_obstacles(obstacles, camera, rmin2, params.sensing_range(), obstacle_reach, edges,
                result.bins, result.obstacle_visible);
  require_finite_bins(result.bins);
  best_window(result);
}

}  // namespace

void sector_yaw_from_radii_reference(ConstGridView urgency,
                                     std::span<const ObstacleUrgency> obstacles,
                                     const CameraPose2D& camera, const SectorYawParams& params,
                                     std::span<const double> visible_radius,
                                     SectorYawResult& result) {
  validate_inputs(urgency, obstacles, camera, params);
  const int K = params.bin_count();
  if (static_cast<int>(visible_radius.size()) != K) {
    throw InvalidArgument("visible_radius: must have bin_count() = " + std::to_string(K) +
                          " values (got " + std::to_string(visible_radius.size()) + ")");
  }
  for (double r : visible_radius) {
    if (!(r >= 0.0) || std::isinf(r)) {
      throw InvalidArgument("visible_radius: must be finite and >= 0 (got " + std::to_string(r) +
                            ")");
    }
  }
  prepare(params, result);
  if (result.visible_radius.data() != visible_radius.data()) {
    result.visible_radius.assign(visible_radius.begin(), visible_radius.end());
  }
  brute_force_from_radii(urgency, obstacles, camera, params, {}, result);
}

void sector_yaw_fan_reference(ConstGridView occupancy, float occupied_threshold,
                              ConstGridView urgency, std::span<const ObstacleUrgency> obstacles,
                              const CameraPose2D& camera, const SectorYawParams& params,
                              SectorYawResult& result) {
  validate_inputs(urgency, obstacles, camera, params);
  validate_occupancy(occupancy, occupied_threshold);
  prepare(params, result);
  result.visible_radius.resize(result.scratch.bins);
  march_fan(occupancy, occupied_threshold, camera, params.sensing_range(), obstacles,
            result.scratch, result.visible_radius);
  brute_force_from_radii(urgency, obstacles, camera, params, result.scratch.obstacle_reach, result);
}

void sector_yaw_reference(ConstGridView occupancy, float occupied_threshold, ConstGridView urgency,
                          std::span<const ObstacleUrgency> obstacles, const CameraPose2D& camera,
                          const SectorYawParams& params, SectorYawResult& result) {
  validate_inputs(urgency, obstacles, camera, params);
  validate_occupancy(occupancy, occupied_threshold);
  prepare(params, result);
  result.visible_radius.clear();
  SectorYawScratch& s = result.scratch;
  const double range = params.sensing_range();
  const double rmin2 = params.fov.range_min * params.fov.range_min;
  const BinEdges edges(s);
  const bool blind = camera_in_wall(occupancy, occupied_threshold, camera);
  if (!blind) {
    const GridGeometry& g = urgency.geometry();
    bin_cells_brute_force(
        urgency, camera, edges, range * range,
        [&](int i, int j, double d2, int) {
          return within(d2, rmin2, range) && line_of_sight(occupancy, occupied_threshold, camera,
                                                           g.cell_centre_x(i), g.cell_centre_y(j));
        },
        result.bins);
  }
  obstacle_directions(obstacles, camera, s);
  for (std::size_t o = 0; o < obstacles.size(); ++o) {
    s.obstacle_reach[o] = blind ? 0.0
                                : ray_reach(occupancy, occupied_threshold, camera,
                                            s.obstacle_cos[o], s.obstacle_sin[o], range);
  }
  add_obstacles(obstacles, camera, rmin2, range, s.obstacle_reach, edges, result.bins,
                result.obstacle_visible);
  require_finite_bins(result.bins);
  best_window(result);
}

}  // namespace spot

// Camera yaw by occlusion-aware sector urgency (include/spot/camera_yaw.hpp,
// docs/model.md Y1–Y5): the parameters, the validation, the set-up of the
// direction tables, the obstacles, the circular sliding window and the public
// entry sector_yaw(). The fast binning of the cells is in sector_yaw_simd.cc,
// the three references in sector_yaw_reference.cc, what they share in
// sector_yaw_internal.hpp.
//
// Bin membership (Y1) is decided by cross products with the bin edge
// directions e_k = (cos kΔ, sin kΔ) from one table: d is in bin k iff
// e_k × d >= 0 and e_{k+1} × d < 0. Every d ≠ 0 is in exactly one bin (the
// sign of e_k × d changes exactly twice around the circle and the two bins
// next to the edge e_k read the same rounded product), so any search that
// ends in a bin satisfying the test finds the same bin: the references start
// from atan2, the fast kernel from a table on the pseudo-angle (within one
// bin) and corrects once, in SIMD. Sums run over the cells in row-major order
// in double in both, so B_k is bit-identical between the fast kernel and the
// brute-force reference given the same ρ_k.
//
// Schedule of the fast kernel: a SIMD pass (OpenMP over the rows of the disk)
// writes each cell's bin, or a dummy slot when the cell does not count, into a
// buffer; a scalar pass on one thread adds U·res² into the bins in cell order.
//
// The edge tests must round exactly like in the fast kernel and the
// references: no fused multiply-add in any file of this kernel (GCC contracts
// by default in C++ when the target has FMA); BinEdges (sector_yaw_internal.hpp)
// is compiled here under this pragma.
#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "kernels/common/dispatch_internal.hpp"
#include "kernels/visibility/sector_yaw_internal.hpp"
#include "spot/camera_yaw.hpp"
#include "spot/error.hpp"

namespace spot {

namespace {

using yaw_detail::add_obstacles;
using yaw_detail::best_window;
using yaw_detail::bin_cells_disk;
using yaw_detail::BinEdges;
using yaw_detail::kTwoPi;
using yaw_detail::obstacle_directions;
using yaw_detail::prepare;
using yaw_detail::require_finite_bins;
using yaw_detail::validate_inputs;

// Relative tolerance under which two window sums count as a tie (Y5).
constexpr double kTieTolerance = 1e-12;

// ---------------------------------------------------------------- validation

void validate_view(const char* name, ConstGridView view) {
  view.geometry().validate();
  if (!view.empty() && (view.data() == nullptr || view.stride() < view.nx())) {
    throw InvalidArgument(std::string(name) + ": must have data and stride >= nx (got stride " +
                          std::to_string(view.stride()) + ", nx " + std::to_string(view.nx()) +
                          ")");
  }
}

// Fills the direction tables for K bins (once per K) and sizes the outputs.
void build_guess_table(SectorYawScratch& s);

}  // namespace

namespace yaw_detail {

void validate_inputs(ConstGridView urgency, std::span<const ObstacleUrgency> obstacles,
                     const CameraPose2D& camera, const SectorYawParams& params) {
  params.validate();
  validate_view("urgency", urgency);
  detail::require_finite("CameraPose2D", "x", camera.x);
  detail::require_finite("CameraPose2D", "y", camera.y);
  for (const ObstacleUrgency& o : obstacles) {
    detail::require_finite("ObstacleUrgency", "x", o.x);
    detail::require_finite("ObstacleUrgency", "y", o.y);
    detail::require_non_negative("ObstacleUrgency", "value", o.value);
  }
}

void validate_occupancy(ConstGridView occupancy, float occupied_threshold) {
  validate_view("occupancy", occupancy);
  detail::require_finite("sector_yaw", "occupied_threshold", occupied_threshold);
}

// ------------------------------------------------------------------ bins (Y1)

void prepare(const SectorYawParams& params, SectorYawResult& result) {
  const int K = params.bin_count();
  SectorYawScratch& s = result.scratch;
  if (s.bins != K) {
    s.edge_cos.resize(K + 1);
    s.edge_sin.resize(K + 1);
    s.ray_cos.resize(K);
    s.ray_sin.resize(K);
    for (int k = 0; k < K; ++k) {
      const double edge = kTwoPi * k / K;
      const double centre = kTwoPi * (k + 0.5) / K;
      s.edge_cos[k] = std::cos(edge);
      s.edge_sin[k] = std::sin(edge);
      s.ray_cos[k] = std::cos(centre);
      s.ray_sin[k] = std::sin(centre);
    }
    s.edge_cos[K] = s.edge_cos[0];  // so that edge k + 1 needs no wrap
    s.edge_sin[K] = s.edge_sin[0];
    s.bins = K;
    build_guess_table(s);
  }
  result.bins.assign(K, 0.0);
  result.curve.resize(K);
  result.window_bins = params.window_bins();
  result.bin_width = params.bin_width();
}

}  // namespace yaw_detail

namespace {

// The pseudo-angle q ∈ [0, 4) of the SIMD row pass, cut into M cells of
// width ≤ Δ/4 (q grows at least half as fast as the angle, so a cell spans
// ≤ Δ/2). guess[c] is the exact bin of the direction at q_c − ε, ε = 1e-9:
// a computed q in cell c (error < 1e-15) lies in [q_c − ε, q_{c+1}), which
// holds at most one edge, g + 1, and is ≥ ε away from edge g, so the bin is
// g or g + 1 and the test against edge g + 1 is robust.
void build_guess_table(SectorYawScratch& s) {
  const int K = s.bins;
  const int M = static_cast<int>(std::ceil(16.0 * K / kTwoPi));
  constexpr double kEpsilon = 1e-9;
  s.guess.resize(M);
  s.next_cos.resize(M);
  s.next_sin.resize(M);
  s.guess_scale = M / 4.0;
  const BinEdges edges(s);
  for (int c = 0; c < M; ++c) {
    double q = 4.0 * c / M - kEpsilon;
    if (q < 0.0) q += 4.0;
    const int quadrant = std::min(3, static_cast<int>(q));
    const double f = q - quadrant;
    const double dx[4] = {1.0 - f, -f, -(1.0 - f), f};
    const double dy[4] = {f, 1.0 - f, -f, -(1.0 - f)};
    const int g = edges.bin_of(dx[quadrant], dy[quadrant]);
    s.guess[c] = g;
    s.next_cos[c] = s.edge_cos[g + 1];  // entry K is edge 0
    s.next_sin[c] = s.edge_sin[g + 1];
  }
}

}  // namespace

namespace yaw_detail {

// Unit directions from the camera to each obstacle (+x for one at the camera).
void obstacle_directions(std::span<const ObstacleUrgency> obstacles, const CameraPose2D& camera,
                         SectorYawScratch& s) {
  s.obstacle_cos.resize(obstacles.size());
  s.obstacle_sin.resize(obstacles.size());
  s.obstacle_reach.resize(obstacles.size());
  for (std::size_t o = 0; o < obstacles.size(); ++o) {
    const double dx = obstacles[o].x - camera.x, dy = obstacles[o].y - camera.y;
    const double r = std::sqrt(dx * dx + dy * dy);
    s.obstacle_cos[o] = r > 0.0 ? dx / r : 1.0;
    s.obstacle_sin[o] = r > 0.0 ? dy / r : 0.0;
  }
}

// Adds U_r^o of every obstacle in range, r_min ≤ r_o ≤ r_s, and unoccluded,
// r_o ≤ reach[o] (the free distance toward it; empty: no occlusion test), in
// span order (Y3); records which ones counted.
void add_obstacles(std::span<const ObstacleUrgency> obstacles, const CameraPose2D& camera,
                   double rmin2, double range, std::span<const double> reach, const BinEdges& edges,
                   std::span<double> bins, std::vector<std::uint8_t>& counted) {
  counted.resize(obstacles.size());
  for (std::size_t o = 0; o < obstacles.size(); ++o) {
    const double dx = obstacles[o].x - camera.x, dy = obstacles[o].y - camera.y;
    const double d2 = dx * dx + dy * dy;
    const bool visible = within(d2, rmin2, range) && (reach.empty() || within(d2, 0.0, reach[o]));
    counted[o] = visible ? 1 : 0;
    if (visible) bins[edges.bin_of(dx, dy)] += obstacles[o].value;
  }
}

void require_finite_bins(std::span<const double> bins) {
  for (double b : bins) {
    if (!std::isfinite(b)) {
      throw InvalidArgument(
          "urgency: the sector sums are not finite (non-finite or huge U_p "
          "values in range of the camera)");
    }
  }
}

// ------------------------------------------------------ windows and θ* (Y4, Y5)

// S_m by a circular sliding window; θ* is the middle of the first run of
// windows within the tie tolerance of the maximum (a single hot cell makes W
// windows tie: their middle points at it), or window 0 if all tie.
void best_window(SectorYawResult& r) {
  const int K = static_cast<int>(r.bins.size());
  const int W = r.window_bins;
  const std::vector<double>& B = r.bins;
  std::vector<double>& S = r.curve;
  double s = 0.0, scale = 0.0;
  for (int k = 0; k < W; ++k) s += B[k];
  for (int k = 0; k < K; ++k) scale += std::abs(B[k]);
  S[0] = s;
  for (int m = 1; m < K; ++m) {
    const int enter = m - 1 + W < K ? m - 1 + W : m - 1 + W - K;
    s = s - B[m - 1] + B[enter];
    S[m] = s;
  }
  double best = S[0];
  for (int m = 1; m < K; ++m) best = std::max(best, S[m]);
  const double floor_value = best - kTieTolerance * scale;
  auto tie = [&](int m) { return S[m] >= floor_value; };
  int start = -1;
  for (int m = 0; m < K; ++m) {
    if (tie(m) && !tie(m == 0 ? K - 1 : m - 1)) {
      start = m;
      break;
    }
  }
  int length = 1;
  if (start < 0) {
    start = 0;  // every window ties
  } else {
    while (length < K && tie((start + length) % K)) ++length;
  }
  const double middle = start + 0.5 * (length - 1);
  r.best_window = (start + (length - 1) / 2) % K;
  r.best_value = best;
  double yaw = std::remainder((middle + 0.5 * W) * r.bin_width, kTwoPi);
  if (yaw <= -std::numbers::pi) yaw += kTwoPi;
  r.best_yaw = yaw;
}

}  // namespace yaw_detail

// ------------------------------------------------------------------ params

void SectorYawParams::validate() const {
  if (!(fov.hfov_deg > 0.0 && fov.hfov_deg < 180.0)) {
    throw InvalidArgument("SectorYawParams.fov.hfov_deg: must be in (0, 180) (got " +
                          std::to_string(fov.hfov_deg) + ")");
  }
  detail::require_non_negative("SectorYawParams.fov", "range_min", fov.range_min);
  detail::require_finite("SectorYawParams.fov", "range_max", fov.range_max);
  if (!(fov.range_max > fov.range_min)) {
    throw InvalidArgument("SectorYawParams.fov.range_max: must be > range_min (got " +
                          std::to_string(fov.range_max) + ")");
  }
  detail::require_range("SectorYawParams", "bin_deg", bin_deg, 0.01, 1.0);
  detail::require_non_negative("SectorYawParams", "range", range);
  if (range != 0.0 && !(range > fov.range_min)) {
    throw InvalidArgument(
        "SectorYawParams.range: must be 0 (= fov.range_max) or > "
        "fov.range_min (got " +
        std::to_string(range) + ")");
  }
}

int SectorYawParams::bin_count() const {
  // A hair below the exact quotient, so that 360/bin_deg = 360.0000000001
  // from rounding still gives 360 bins.
  return std::clamp(static_cast<int>(std::ceil(360.0 / bin_deg - 1e-9)), 1, kMaxSectorBins);
}

double SectorYawParams::bin_width() const { return kTwoPi / bin_count(); }

int SectorYawParams::window_bins() const {
  const double w = std::round(fov.hfov_deg * std::numbers::pi / 180.0 / bin_width());
  return std::clamp(static_cast<int>(w), 1, bin_count());
}

double SectorYawParams::sensing_range() const { return range == 0.0 ? fov.range_max : range; }

double SectorYawResult::window_yaw(int m) const {
  double yaw = std::remainder((m + 0.5 * window_bins) * bin_width, kTwoPi);
  if (yaw <= -std::numbers::pi) yaw += kTwoPi;
  return yaw;
}

// ------------------------------------------------------------------ kernels

void sector_yaw(const OcclusionScene& scene, ConstGridView urgency,
                std::span<const ObstacleUrgency> obstacles, const CameraPose2D& camera,
                const SectorYawParams& params, SectorYawResult& result) {
  validate_inputs(urgency, obstacles, camera, params);
  prepare(params, result);
  SectorYawScratch& s = result.scratch;
  const double range = params.sensing_range();
  const double rmin2 = params.fov.range_min * params.fov.range_min;
  result.visible_radius.resize(s.bins);
  scene.cast_rays(camera.x, camera.y, s.ray_cos, s.ray_sin, range, result.visible_radius);
  obstacle_directions(obstacles, camera, s);
  scene.cast_rays(camera.x, camera.y, s.obstacle_cos, s.obstacle_sin, range, s.obstacle_reach);
  detail::apply_target_from_env();
  bin_cells_disk(urgency, camera, range, rmin2, result.visible_radius, s, result.bins);
  const BinEdges edges(s);
  add_obstacles(obstacles, camera, rmin2, range, s.obstacle_reach, edges, result.bins,
                result.obstacle_visible);
  require_finite_bins(result.bins);
  best_window(result);
}

}  // namespace spot

// spot/camera_yaw.hpp — where to point the camera: occlusion-aware sector
// urgency over azimuth bins and its exact maximiser θ* (docs/model.md Y1–Y5,
// SPEC 3.2 "Region sums: Sector" and "Camera yaw").
//
//   bins      k = 0..K−1, K = ceil(360 / bin_deg), Δ = 2π/K, edges
//             e_k = (cos kΔ, sin kΔ); direction d ≠ 0 is in bin k iff
//             e_k × d ≥ 0 and e_{k+1 mod K} × d < 0 (the azimuths
//             [kΔ, (k+1)Δ), 0 = +x, CCW); d = 0 is in bin 0              (Y1)
//   radius    ρ_k = min(r_s, h_k), h_k the distance of the first static
//             obstacle on the ray at the bin centre (k + ½)Δ              (Y2)
//   bin value B_k = Σ_{cells c in bin k, r_min ≤ ‖c − p‖ ≤ ρ_k} U_p(c)·res²
//                 + Σ_{obstacles o in bin k, r_min ≤ r_o ≤ min(r_s, h_o)} U_r^o  (Y3)
//             r_o = ‖p_o − p‖, h_o the first static hit on the ray toward p_o
//             itself (one extra ray per obstacle: a point obstacle near a
//             wall edge is not hidden by its bin's centre ray)
//   window    S_m = Σ_{k=m}^{m+W−1} B_{k mod K}, W = max(1, round(hfov/Δ))  (Y4)
//   θ*        S* = max_m S_m; m_0 = the first m (in 0..K−1) that starts a
//             circular run of L windows with S_m ≥ S* − 1e−12·Σ_k|B_k|;
//             θ* = (m_0 + (L−1)/2 + W/2)·Δ wrapped to (−π, π], the middle of
//             the run (a single hot cell makes W windows tie; their middle
//             points at it); if every window ties, m_0 = 0 and L = 1      (Y5)
//
// The fast path casts the K rays with Embree (16-ray packets; the grid
// walk when built without Embree) against boxes built from the static
// occupancy grid (OcclusionScene) and bins the cells of the disk row by row.
// Two references: sector_yaw_reference tests every cell's own line of sight
// by grid ray marching (the SPEC definition of R_θ), and
// sector_yaw_fan_reference uses the same one-ray-per-bin visibility as the
// fast path, in double precision, by brute force over all cells.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "spot/export.hpp"
#include "spot/grid.hpp"
#include "spot/visibility.hpp"

namespace spot SPOT_API {

// Largest number of azimuth bins (bin_deg >= 0.01°).
inline constexpr int kMaxSectorBins = 36000;

// A recognized obstacle's urgency U_r^o at its position p_o (SPEC 3.2).
struct ObstacleUrgency {
  double x = 0.0, y = 0.0;  // m, world position p_o
  double value = 0.0;       // U_r^o, finite and >= 0
};

// Parameters of the sector search. validate() throws spot::InvalidArgument
// naming the field.
struct SectorYawParams {
  FovParams fov{};       // hfov_deg sets the window W; range_min is r_min (Y3)
  double bin_deg = 1.0;  // requested bin width in [0.01, 1]: K = ceil(360/bin_deg), Δ = 2π/K
  double range = 0.0;    // m, sensing radius r_s (Y2); 0 means fov.range_max; else > range_min

  void validate() const;
  int bin_count() const;         // K
  double bin_width() const;      // Δ = 2π/K, rad
  int window_bins() const;       // W = max(1, round(hfov/Δ)), <= K
  double sensing_range() const;  // r_s
};

// Internal buffers of the sector kernels, reused across calls (bin edge and
// bin centre directions for the last K). No meaning to callers.
struct SectorYawScratch {
  int bins = 0;
  std::vector<double> edge_cos, edge_sin;  // direction of edge kΔ, K + 1 entries
  std::vector<double> ray_cos, ray_sin;    // direction of bin centre (k + ½)Δ
  std::vector<std::int64_t> guess;         // bin guess per pseudo-angle cell
  std::vector<double> next_cos, next_sin;  // per pseudo-angle cell: edge guess + 1
  double guess_scale = 0.0;
  std::vector<double> obstacle_cos, obstacle_sin, obstacle_reach;  // ray toward each obstacle
  std::vector<double> accum;                                       // K bins + dummy slots
  std::vector<int> row_spans;             // per disk row: j, first i, cell count
  std::vector<std::int64_t> row_offsets;  // per disk row: start in row_bins
  std::vector<std::int64_t> row_bins;     // bin (or dummy slot) of each cell of the disk
};

// Result and workspace: pass the same object every cycle; after the first
// call with a given K the kernels do not allocate.
struct SectorYawResult {
  double best_yaw = 0.0;               // θ*, rad in (−π, π] (Y5)
  double best_value = 0.0;             // S at θ*: the sector urgency U^{R_θ*}
  int best_window = 0;                 // m*, index into curve
  int window_bins = 0;                 // W
  double bin_width = 0.0;              // Δ, rad
  std::vector<double> bins;            // B_k, K values (Y3)
  std::vector<double> visible_radius;  // ρ_k, K values (Y2); empty for sector_yaw_reference
  std::vector<double> curve;           // S_m, K values: the window centred at window_yaw(m)
  std::vector<std::uint8_t> obstacle_visible;  // 1 where obstacle o counted in B (Y3)
  SectorYawScratch scratch;

  // Centre azimuth of window m, (m + W/2)·Δ wrapped to (−π, π].
  double window_yaw(int m) const;
};

// Cells [i0, i1) × [j0, j1) of the occupancy grid, all occupied.
struct OccupancyBox {
  int i0 = 0, j0 = 0, i1 = 0, j1 = 0;
};

// The static map as an Embree scene: every maximal horizontal run of
// occupied cells, merged with identical runs of the rows above it, becomes an
// axis-aligned box spanning z ∈ [−1, 1] m (four vertical quads); rays travel
// in the plane z = 0. The Embree device ("threads=1") and scene are created
// once; update() rebuilds the BVH only when the occupied set changed
// (~65 µs at 400² with a few walls). Move-only (a moved-from scene may only
// be destroyed or assigned). cast_rays() is const and may be called
// concurrently, but not during update().
//
// Built with SPOT_WITH_EMBREE=OFF (docs/integration.md), the same class runs
// on the project's grid ray walk (kernels/common/grid_ray_walk.hpp) over the
// occupied cells: the same API, boxes() and rebuild rule (a "rebuild" is then
// the box merge only), and cast_rays() gives t_in of the first occupied cell
// the walk enters, exactly sector_yaw_fan_reference's march. Against the
// Embree build: hit/miss agree and distances differ by < 1e-4 m (Embree's
// rays are float), except for rays passing within float rounding of an
// occupied cell's corner, which one backend may hit and the other pass (at an
// exact corner the walk steps diagonally); sector_yaw's θ* then agrees within
// one bin (tests/visibility/occlusion_gridwalk_test.cpp). Cost O(cells
// crossed) per ray instead of Embree's BVH traversal.
class OcclusionScene {
 public:
  // Throws std::runtime_error if Embree cannot create a device (never
  // without Embree).
  OcclusionScene();
  ~OcclusionScene();
  OcclusionScene(OcclusionScene&&) noexcept;
  OcclusionScene& operator=(OcclusionScene&&) noexcept;
  OcclusionScene(const OcclusionScene&) = delete;
  OcclusionScene& operator=(const OcclusionScene&) = delete;

  // A cell is occupied iff value >= occupied_threshold (NaN: free). Scans the
  // grid (SIMD, ~10 µs at 400²) and rebuilds the scene only when the occupied
  // set, nx, ny or the resolution changed; a new origin alone just moves the
  // scene. Returns true if it rebuilt. Throws spot::InvalidArgument for a bad
  // geometry, a stride < nx or a non-finite threshold.
  bool update(ConstGridView occupancy, float occupied_threshold);
  // Same, but returns false at once (no scan) when `version`, the geometry and
  // the threshold equal those of the previous update: the caller bumps
  // `version` whenever it edits the map.
  bool update(ConstGridView occupancy, float occupied_threshold, std::uint64_t version);

  // distance[k] = min(max_distance, distance along (dir_x[k], dir_y[k]) from
  // (x, y) to the first box face), for unit directions; 0 for every ray when
  // (x, y) lies in an occupied cell. Spans must have equal sizes. 16-ray
  // packets (rtcIntersect16; without Embree, one grid walk per ray). Before
  // the first update the scene is empty.
  void cast_rays(double x, double y, std::span<const double> dir_x, std::span<const double> dir_y,
                 double max_distance, std::span<double> distance) const;

  const GridGeometry& geometry() const;  // of the last update
  std::span<const OccupancyBox> boxes() const;
  bool occupied(int i, int j) const;   // false outside the grid
  std::int64_t rebuild_count() const;  // rebuilds so far

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The fast kernel: ρ_k and h_o by the OcclusionScene (K + #obstacles
// rays: Embree's 16-ray packets, or the grid walk without Embree, whose ρ_k
// and h_o are sector_yaw_fan_reference's bit for bit), then B_k over the
// cells of the disk of radius r_s around the camera (rows clipped to the
// chord; each cell's exact bin and visibility in SIMD, OpenMP over rows;
// U·res² added in cell order on one thread), then the O(K) circular sliding
// window. camera.yaw is not used. Cost at r_s = 6 m, res 0.1 m, 1° bins:
// ~45 µs on one thread, ~6 µs of it the rays (Embree). Bit-identical B_k to
// sector_yaw_from_radii_reference given the same ρ_k (and the obstacles it
// marks visible), to sector_yaw_reference when nothing occludes, and for
// every thread count. Does not allocate once `result` has served the same K
// and grid. Throws spot::InvalidArgument for bad params, grids, camera or
// obstacles, or when the sector sums are not finite.
void sector_yaw(const OcclusionScene& scene, ConstGridView urgency,
                std::span<const ObstacleUrgency> obstacles, const CameraPose2D& camera,
                const SectorYawParams& params, SectorYawResult& result);

// Reference with the SPEC's visibility: cell c (or obstacle o) is visible
// iff r_min ≤ r ≤ r_s and the segment from the camera to it crosses no
// occupied cell of `occupancy` before reaching its own cell (grid ray march,
// double); obstacles as in Y3 (h_o by the march). B_k then sums the visible
// cells and obstacles whose azimuth falls in bin k. A camera in an occupied
// cell sees nothing. Differs from the fan near occluder edges.
// result.visible_radius is left empty. Cost O(cells in range × r_s/res).
void sector_yaw_reference(ConstGridView occupancy, float occupied_threshold, ConstGridView urgency,
                          std::span<const ObstacleUrgency> obstacles, const CameraPose2D& camera,
                          const SectorYawParams& params, SectorYawResult& result);

// Reference with the fast path's visibility (Y2): ρ_k and h_o by a
// double-precision grid ray march along each bin centre and toward each
// obstacle, then Y3–Y5 by brute force over every cell of `urgency`. Agrees
// with sector_yaw up to rays grazing a box corner (Embree hits are float).
void sector_yaw_fan_reference(ConstGridView occupancy, float occupied_threshold,
                              ConstGridView urgency, std::span<const ObstacleUrgency> obstacles,
                              const CameraPose2D& camera, const SectorYawParams& params,
                              SectorYawResult& result);

// Y3–Y5 by brute force over every cell for given radii ρ_k (K values); the
// obstacles passed are taken as unoccluded (h_o = ∞): pass the ones the fast
// kernel's obstacle_visible marks to compare with it.
void sector_yaw_from_radii_reference(ConstGridView urgency,
                                     std::span<const ObstacleUrgency> obstacles,
                                     const CameraPose2D& camera, const SectorYawParams& params,
                                     std::span<const double> visible_radius,
                                     SectorYawResult& result);

}  // namespace SPOT_API

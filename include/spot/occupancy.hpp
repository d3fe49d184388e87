// spot/occupancy.hpp — the static occupancy map built online from depth
// returns (SPEC 4, perception; docs/model.md (M1)–(M3)): a log-odds grid in
// the horizontal plane that follows the UAV's window, free-space carving along
// the projected rays, and inflation by the UAV radius for planning.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "spot/export.hpp"
#include "spot/grid.hpp"
#include "spot/visibility.hpp"

namespace spot SPOT_API {

// Parameters of the occupancy map (EGO-Planner's defaults). validate()
// throws spot::InvalidArgument naming the field. logit(p) = ln(p / (1 − p)).
struct OccupancyParams {
  // (M1) a return in a cell adds l_hit = logit(p_hit); in (0.5, 1 − 1e-6].
  double p_hit = 0.65;
  // (M1) a ray through a cell adds l_miss = logit(p_miss); in [1e-6, 0.5).
  double p_miss = 0.35;
  // (M1) log-odds are clamped to [logit(p_min), logit(p_max)]; p_min in
  // [1e-6, 0.5), p_max in (0.5, 1 − 1e-6].
  double p_min = 0.12;
  double p_max = 0.90;
  // A cell is occupied when l > logit(p_occupied); in [0.5, p_max).
  double p_occupied = 0.80;
  // m, (M2) height band of the returns that count, [z_min, z_max]: finite,
  // z_max >= z_min.
  double z_min = 0.3;
  double z_max = 2.5;
  // m, (M3) UAV radius the occupied cells are inflated by; in [0, 100].
  double inflation_radius = 0.25;
  // m, (M2) horizontal range: farther (finite) returns carve free space up
  // to it and mark no hit; in (0, 1e6].
  double max_range = 6.0;
  void validate() const;
};

// Log-odds value of a never-observed cell (the window's entering value).
// Below any clamped log-odds (|logit(p)| <= 13.9 for the allowed p), finite,
// and not occupied under any threshold; probability queries report 0.5.
inline constexpr float kUnknownLogOdds = -1.0e6f;

// The occupancy map. Cell (i, j) holds a float log-odds l in
// [logit(p_min), logit(p_max)] once observed, kUnknownLogOdds before. Never NaN.
class OccupancyMap {
 public:
  OccupancyMap() = default;
  // All cells unknown. Validates geometry and params (spot::InvalidArgument).
  // Reserves the map-sized buffers; the image-sized ones grow on the first
  // frame of a size, the inflation's per-thread rows when the thread count
  // grows. Nothing else allocates.
  explicit OccupancyMap(const GridGeometry& geometry, const OccupancyParams& params = {});

  const OccupancyParams& params() const { return params_; }
  const GridGeometry& geometry() const { return log_odds_.geometry(); }
  int nx() const { return log_odds_.nx(); }
  int ny() const { return log_odds_.ny(); }
  // The log-odds grid (kUnknownLogOdds marks unknown cells).
  ConstGridView log_odds() const { return log_odds_.view(); }

  // Moves the window by whole cells (grid.hpp (G1)); world-anchored content
  // is kept, entering cells are unknown. Cost O(cells), no allocation.
  void shift(WindowShift shift);
  // shift(window_shift_to_centre(geometry(), x, y, hysteresis_cells)); returns it.
  WindowShift recentre(double x, double y, int hysteresis_cells = 0);

  // (M1), (M2): integrates one depth frame. depth: z-depth (m) along the
  // optical axis, row-major, row_stride floats per row, camera and pixel
  // conventions of spot/visibility.hpp (pixel (u, v) is the ray through
  // (u + ½, v + ½); x right, y down, z forward). A finite depth > 0 is a
  // return; 0, negative, NaN and ±inf are "no return" (SensorFrame's rule)
  // and change nothing: no hit, no carving — a missing return proves no cell
  // free (docs/model.md (M2)). A sensor that knows a ray saw nothing up to its
  // range passes that range (a finite depth), which carves up to max_range.
  // exclude_mask (nullable): intrinsics.width bytes per row, non-zero for
  // pixels on dynamic obstacles; those pixels are ignored entirely (no hit,
  // no carving). Every pixel is used (no subsampling).
  // Per pixel, with x_n = (u + ½ − c_x)/f_x, t = (v + ½ − c_y)/f_y,
  // k = sqrt(1 + x_n²): the point is kept when its height pose.z − t·z lies
  // in [z_min, z_max]; its horizontal range is r = z·k along the direction
  // (f + x_n·s)/k, f = (cos yaw, sin yaw), s = (sin yaw, −cos yaw). The ray
  // from the camera's (x, y) to range L = min(r, max_range) is traversed
  // cell by cell (Amanatides–Woo grid traversal; a corner crossing steps
  // diagonally): every cell it passes before the cell holding its end gets a
  // miss; the end cell gets a hit if r <= max_range, else a miss. A cell is updated at most once
  // per frame: with l_hit if any ray of the frame hit it, else with l_miss (M1). Cells outside the
  // window are skipped. Preconditions (else spot::InvalidArgument): valid intrinsics, non-null
  // depth, row_stride >= width, a finite pose. The fast version classifies the pixels with SIMD
  // (double precision, the reference's expressions), walks one ray per image column (all pixels of
  // a column share the horizontal direction) and finds each pixel's end cell on it by a search from
  // the previous pixel's: cost O(width·height + width·(cells per ray)), exactly the reference's
  // result. Serial (a 160×90 frame takes ~90 µs), hence identical for any thread count. The
  // reference walks a ray per pixel: O(width·height·(cells per ray)).
  void integrate_depth(const float* depth, int row_stride, const DepthIntrinsics& intrinsics,
                       const CameraPose3D& pose, const std::uint8_t* exclude_mask = nullptr);
  void integrate_depth_reference(const float* depth, int row_stride,
                                 const DepthIntrinsics& intrinsics, const CameraPose3D& pose,
                                 const std::uint8_t* exclude_mask = nullptr);

  // Cell queries. Outside the window: unknown, probability 0.5, not occupied.
  bool is_unknown(int i, int j) const;
  bool is_occupied(int i, int j) const;              // observed and l > logit(p_occupied)
  double occupancy_probability(int i, int j) const;  // 1 / (1 + e^−l); 0.5 when unknown

  // (M3) inflated(i, j) = 1 if some occupied cell (p, q) has
  // (i − p)² + (j − q)² <= R², R² = floor((inflation_radius / res)²·(1 + 1e-9))
  // (cell-centre distance <= radius; the slack keeps e.g. 0.3 m at 0.1 m
  // exactly 3 cells), else 0. Unknown cells count as free (planning treats
  // unknown as free; see unknown_mask()). `inflated` must have the map's nx,
  // ny (spot::InvalidArgument otherwise); only its cells are written.
  // Fast: per row, the vertical distance to the nearest occupied cell within
  // R rows (SIMD over columns), then a SIMD OR over the 2R + 1 columns of the
  // disk; OpenMP over rows; bit-identical to the reference for any thread
  // count; no allocation (unless the thread count grew). Cost
  // O(cells·(4R + 2)). Not const: it uses the map's scratch.
  void inflate(GridView inflated);
  // The reference: every cell against every offset of the disk. O(cells·R²).
  void inflate_reference(GridView inflated) const;

  // out(i, j) = 1 where is_occupied(i, j), else 0 (same nx, ny as the map).
  void occupied_mask(GridView out) const;
  // out(i, j) = 1 where is_unknown(i, j), else 0 (same nx, ny as the map).
  void unknown_mask(GridView out) const;

 private:
  struct RaySample {
    double length = 0.0;  // L = min(r, max_range), m
    bool hit = false;     // r <= max_range
  };
  void begin_frame();
  void mark_miss(int cell);
  void mark_hit(int cell);
  void end_frame();
  float* aligned_rows();  // inflation_rows_ from its first 64-byte boundary
  std::ptrdiff_t inflation_row_stride() const;
  void reserve_inflation_rows(int threads);

  OccupancyParams params_;
  float l_hit_ = 0.0f, l_miss_ = 0.0f, l_min_ = 0.0f, l_max_ = 0.0f, l_occupied_ = 0.0f;
  Grid log_odds_;
  // Per-frame bookkeeping, cells numbered j·stride + i as in log_odds_:
  // state_[c] says whether cell c was missed or hit in this frame (a hit
  // wins); touched_ lists the cells that are not kUntouched (capacity: all
  // cells); end_frame() applies them and resets their state. One byte per
  // cell keeps the state grid in cache.
  static constexpr std::uint8_t kUntouched = 0, kMissed = 1, kHit = 2;
  std::vector<std::uint8_t> state_;
  std::vector<std::int32_t> touched_;
  // Ray traversal buffers (nx + ny + 2 entries) and one column of samples.
  std::vector<std::int32_t> ray_cells_;
  std::vector<double> ray_exit_;
  std::vector<RaySample> column_;
  std::vector<double> row_slope_;                   // t of each image row
  std::vector<double> column_k_;                    // k of each image column
  std::vector<std::array<double, 3>> column_rays_;  // k, direction x, y of each column
  std::vector<double> pixel_ray_;  // per pixel: +L (hit), −L (no hit) or 0 (ignored)
  // Inflation scratch: one row of vertical distances per thread, with R
  // (rounded up to 16) margin columns on each side.
  std::vector<float> inflation_rows_;
  const float* inflation_rows_base_ = nullptr;        // aligned_rows() when it was laid out
  std::vector<float> inflation_width_;                // w(di) for di = −R..R
  std::vector<const float*> inflation_row_pointers_;  // per thread: 2R + 1 log-odds rows
  int inflation_cells_ = -1;                          // R the scratch is laid out for
};

}  // namespace SPOT_API

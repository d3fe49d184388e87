// spot/visibility.hpp — what the depth camera sees in the horizontal plane
// (docs/model.md §2, V1–V3): per-azimuth return distances from a depth frame,
// the set of visible cells, and the belief update M_p ← M_p·(1 − δ_vis).
#pragma once

#include <span>
#include <vector>

#include "spot/export.hpp"
#include "spot/grid.hpp"

namespace spot SPOT_API {

// Largest number of azimuth bins a call accepts (ranges.size()).
inline constexpr int kMaxAzimuthBins = 2048;
// Smallest bin width hfov / ranges.size() accepted, in rad. It keeps the bin
// edge directions strictly ordered after rounding, which is what makes the bin
// of a cell unique and the reference and fast kernels agree exactly.
inline constexpr double kMinAzimuthBinWidth = 1e-9;

// Largest FovParams::range_max accepted, in m (keeps r_max² far from overflow).
inline constexpr double kMaxCameraRange = 1e6;

// The camera's field of view in the plane. validate() throws
// spot::InvalidArgument naming the field.
struct FovParams {
  double hfov_deg = 87.0;  // horizontal field of view, in (0, 180)
  double range_min = 0.2;  // m, r_min >= 0
  double range_max = 6.0;  // m, r_max in (r_min, kMaxCameraRange]
  void validate() const;
};

// Camera position and world-frame yaw in the plane.
struct CameraPose2D {
  double x = 0.0, y = 0.0;  // m
  double yaw = 0.0;         // rad, world frame, 0 = +x, counter-clockwise (any finite value)
};

// Per-azimuth returns over the field of view: bin b covers world azimuths
// [yaw − hfov/2 + b·w, yaw − hfov/2 + (b+1)·w), w = hfov / ranges.size().
// ranges[b] is the distance (m) of the nearest static or dynamic return in
// that bin, +infinity when nothing was hit. (V1)
using AzimuthReturns = std::span<const float>;

// Pinhole intrinsics of a depth image (pixels; image x right, y down).
// validate(): width, height in [1, 65536]; fx, fy finite > 0; cx, cy finite.
struct DepthIntrinsics {
  int width = 160, height = 90;
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  void validate() const;
};

// Pose of the depth camera: optical axis horizontal along yaw, at height z.
struct CameraPose3D {
  double x = 0.0, y = 0.0, z = 0.0;  // m
  double yaw = 0.0;                  // rad
};

// V1: converts a depth image (z-depth in m along the optical axis, row-major,
// `row_stride` floats per row; 0, negative, NaN or +inf = no return) into
// per-azimuth returns. Pixel (u, v) is the ray through (u + 0.5, v + 0.5);
// camera frame x right, y down, z forward. Only points whose world height
// pose.z − y_c lies in [z_min, z_max] count; each counts with its horizontal
// distance sqrt(z_c² + x_c²) in the bin of its azimuth yaw + atan2(−x_c, z_c)
// (the minimum over the bin); points outside the FoV wedge are ignored. Bins
// nothing hit stay +infinity. fov.range_min/range_max do not filter returns.
// Throws spot::InvalidArgument for bad intrinsics, a null `depth`,
// row_stride < width, a non-finite pose, a bad band (z_min > z_max or not
// finite), a bad `fov`, an empty or too long `ranges`.
//
// The reference evaluates the formula per pixel in double. The fast version
// factors it (azimuth bin and distance factor per column, the height band as a
// depth interval per row, SIMD column minima) and does not allocate.
// Tolerance: fast vs reference per bin |Δ| <= 4e-7·range (float rounding of
// the distance); a pixel whose height or azimuth lies within rounding
// (~1e-15 relative) of a band or bin edge may fall on the other side.
// Cost: O(width·height).
void depth_to_azimuth_returns_reference(const float* depth, int row_stride,
                                        const DepthIntrinsics& intrinsics, const CameraPose3D& pose,
                                        double z_min, double z_max, const FovParams& fov,
                                        std::span<float> ranges);
void depth_to_azimuth_returns(const float* depth, int row_stride, const DepthIntrinsics& intrinsics,
                              const CameraPose3D& pose, double z_min, double z_max,
                              const FovParams& fov, std::span<float> ranges);

// V2: visibility of a cell centre c, with d = c − camera (double precision),
// n = ranges.size(), edge directions e_k = (cos a_k, sin a_k),
// a_k = yaw' − hfov/2 + k·hfov/n (k = 0..n, yaw' = yaw reduced to [−π, π]),
// and cross(e, d) = e_x·d_y − e_y·d_x:
//   r_min² <= |d|² <= r_max²,  d·(cos yaw, sin yaw) > 0,
//   cross(e_0, d) >= 0,  cross(e_n, d) < 0,
//   |d|² < ranges[b]²  for the bin b with cross(e_b, d) >= 0 > cross(e_{b+1}, d).
// Bin membership is decided by these cross products (no atan2), so the
// reference and the fast kernel agree exactly (same expressions, no FMA
// contraction). A cell exactly on a bin edge belongs to the bin on its left
// (counter-clockwise side); the camera's own position is never visible.
//
// mask ← 1 on visible cells, unchanged elsewhere. The reference tests every
// cell (cost O(nx·ny)). The fast version visits only the rows the sector can
// reach and, per row, the exact span of columns inside the disc and the wedge;
// it classifies that span with SIMD (bin from a polynomial atan guess, settled
// by the two cross products) and sets the visible cells with masked stores
// (cost O(sector cells + rows), ~15 µs for 6 m / 87° / 128 bins at 0.1 m on
// one core). It does not allocate (~50 KB of stack) and goes parallel over
// rows only for sectors of more than ~16k cells.
// Preconditions (else spot::InvalidArgument naming the field): valid fov and
// grid geometry, finite pose, 1 <= ranges.size() <= kMaxAzimuthBins,
// hfov/ranges.size() >= kMinAzimuthBinWidth, every ranges[k] >= 0 or +inf.
void mark_visible_reference(GridView mask, const CameraPose2D& camera, const FovParams& fov,
                            AzimuthReturns ranges);
void mark_visible(GridView mask, const CameraPose2D& camera, const FovParams& fov,
                  AzimuthReturns ranges);

// V3: belief update M_p ← M_p·(1 − δ_vis): visible cells set to 0, others
// unchanged. Same predicate, preconditions and costs as mark_visible; the fast
// version gives exactly the reference's result.
void clear_visible_reference(GridView potential_belief, const CameraPose2D& camera,
                             const FovParams& fov, AzimuthReturns ranges);
void clear_visible(GridView potential_belief, const CameraPose2D& camera, const FovParams& fov,
                   AzimuthReturns ranges);

// A run of visible cells of one grid row: cells (begin .. end−1, row).
struct VisibleSpan {
  int row = 0;
  int begin = 0;
  int end = 0;
};

// The visible cells of V2 as spans: `spans` is cleared, then filled with
// maximal runs, by increasing row then column. Exactly the cells
// mark_visible marks. Allocates only when `spans` has to grow (reuse it).
void visible_spans(const GridGeometry& geometry, const CameraPose2D& camera, const FovParams& fov,
                   AzimuthReturns ranges, std::vector<VisibleSpan>& spans);

}  // namespace SPOT_API

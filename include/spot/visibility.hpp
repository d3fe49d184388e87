// spot/visibility.hpp — what the depth camera sees in the horizontal plane
// (docs/model.md §1, V1–V3): per-azimuth return distances from a depth frame,
// the set of visible cells, and the belief update M_p ← M_p·(1 − δ_vis).
#pragma once

#include <span>

#include "spot/grid.hpp"

namespace spot {

// The camera's field of view in the plane. validate() throws
// spot::InvalidArgument naming the field.
struct FovParams {
  double hfov_deg = 87.0;  // horizontal field of view, in (0, 180)
  double range_min = 0.2;  // m, r_min >= 0
  double range_max = 6.0;  // m, r_max > r_min
  void validate() const;
};

// Camera position and world-frame yaw in the plane.
struct CameraPose2D {
  double x = 0.0, y = 0.0;  // m
  double yaw = 0.0;         // rad, world frame, 0 = +x, counter-clockwise
};

// Per-azimuth returns over the field of view: bin b covers world azimuths
// [yaw − hfov/2 + b·w, yaw − hfov/2 + (b+1)·w), w = hfov / ranges.size().
// ranges[b] is the distance (m) of the nearest static or dynamic return in
// that bin, +infinity when nothing was hit. (V1)
using AzimuthReturns = std::span<const float>;

// Pinhole intrinsics of a depth image (pixels; image x right, y down).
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
// `row_stride` floats per row; 0, NaN or +inf = no return) into per-azimuth
// returns. Only points whose world height lies in [z_min, z_max] count; each
// counts with its horizontal distance from the camera in the bin of its
// azimuth. Bins nothing hit stay +infinity. Throws spot::InvalidArgument for
// bad intrinsics, an empty `ranges` or a bad band.
void depth_to_azimuth_returns(const float* depth, int row_stride, const DepthIntrinsics& intrinsics,
                              const CameraPose3D& pose, double z_min, double z_max,
                              const FovParams& fov, std::span<float> ranges);

// V2: visibility of a cell centre c: r = ‖c − camera‖ in [r_min, r_max], c in
// one of the azimuth bins (so within ±hfov/2 of yaw), and r < ranges[bin].
// Bin membership is decided by cross products with the bin edge directions
// (no atan2), so the reference and the fast kernel agree exactly.
//
// mask ← 1 on visible cells, unchanged elsewhere. The reference tests every
// cell; the fast version visits only the rows and spans the wedge can reach.
void mark_visible_reference(GridView mask, const CameraPose2D& camera, const FovParams& fov,
                            AzimuthReturns ranges);
void mark_visible(GridView mask, const CameraPose2D& camera, const FovParams& fov,
                  AzimuthReturns ranges);

// V3: belief update M_p ← M_p·(1 − δ_vis): visible cells set to 0.
// The fast version must give exactly the reference's result.
void clear_visible_reference(GridView potential_belief, const CameraPose2D& camera,
                             const FovParams& fov, AzimuthReturns ranges);
void clear_visible(GridView potential_belief, const CameraPose2D& camera, const FovParams& fov,
                   AzimuthReturns ranges);

}  // namespace spot

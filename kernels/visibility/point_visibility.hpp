// kernels/visibility/point_visibility.hpp — V2 at world points, internal to
// the library: the one FoV test of the visibility kernels (class Sector,
// visibility_sector.hpp) for callers that ask about points rather than grid
// cells, e.g. the planner's tracker (K5 replace rule). Its members are
// compiled in visibility.cc, under that file's no-FMA-contraction rule, so a
// point gets the answer mark_visible gives a cell centre at the same offset.
#pragma once

#include "kernels/visibility/visibility_sector.hpp"
#include "spot/visibility.hpp"

namespace spot::visibility_internal {

// Built once per frame (O(ranges.size()) sines and cosines), then O(1) per
// point (bin settled from an atan2 guess); does not allocate (~50 KB
// object: keep it on the stack or in a member).
class PointVisibility {
 public:
  // Preconditions as mark_visible's (valid fov, finite camera, 1 <=
  // ranges.size() <= kMaxAzimuthBins, every range >= 0 or +inf): not checked
  // here; the caller validated the same frame (e.g. clear_visible). The
  // returns are copied (squared).
  PointVisibility(const CameraPose2D& camera, const FovParams& fov, AzimuthReturns ranges);

  // (V2, spot/visibility.hpp) for world point (x, y), m: with d = (x, y) −
  // camera, r_min² <= |d|² <= r_max², inside the wedge (clockwise edge
  // closed, counter-clockwise edge open) and |d|² below the squared return
  // of its bin (a point on a bin edge belongs to the counter-clockwise bin).
  bool visible(double x, double y) const;

 private:
  Sector sector_;
  double camera_x_, camera_y_;
};

}  // namespace spot::visibility_internal

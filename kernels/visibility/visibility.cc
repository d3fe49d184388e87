// Visibility of grid cells from the camera wedge, and the belief clearing
// (include/spot/visibility.hpp, docs/model.md V2, V3): the validation, the
// public entries and the row schedule of the fast kernel (rows in parallel,
// runs of visible bits to spans), and V2 at points (PointVisibility,
// point_visibility.hpp). The rows are classified by
// visibility_detail::classify_row (visibility_simd.cc); the per-cell
// reference is in visibility_reference.cc.
//
// Sector's inline arithmetic (visibility_sector.hpp: the candidate rows and
// the column interval of each row) is compiled here too, and must round as in
// visibility_simd.cc and the reference: no FMA contraction (GCC contracts by
// default when the target has FMA).
#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

#include <omp.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "kernels/common/dispatch_internal.hpp"
#include "kernels/common/parallel.hpp"
#include "kernels/visibility/point_visibility.hpp"
#include "kernels/visibility/visibility_internal.hpp"
#include "kernels/visibility/visibility_sector.hpp"
#include "spot/error.hpp"
#include "spot/visibility.hpp"

namespace spot {

namespace {

using visibility_detail::classify_row;
using visibility_internal::Sector;

// Above this many cells in the sector (~80 µs of work) the fast kernel uses
// OpenMP over rows. The standard problem (6 m, 87°, 0.1 m: ~2.7k cells) takes
// ~15 µs on one thread and ~10.5 µs on two with hot threads, but a 2-thread
// region on a loaded 2-core machine sometimes waits milliseconds for its
// second thread, so small sectors stay on the calling thread.
constexpr double kParallelSectorCells = 16384.0;
constexpr int kRowWords = (kMaxGridSide + 63) / 64;

using detail::fail;

void validate_camera(const CameraPose2D& camera) {
  detail::require_finite("CameraPose2D", "x", camera.x);
  detail::require_finite("CameraPose2D", "y", camera.y);
  detail::require_finite("CameraPose2D", "yaw", camera.yaw);
}

void validate_ranges(const char* function, const FovParams& fov, AzimuthReturns ranges) {
  const auto n = static_cast<double>(ranges.size());
  if (ranges.empty() || ranges.size() > static_cast<std::size_t>(kMaxAzimuthBins)) {
    std::ostringstream rule;
    rule << "size() must be in [1, " << kMaxAzimuthBins << "]";
    fail(function, "ranges", rule.str().c_str(), n);
  }
  if (!(fov.hfov_deg * visibility_internal::kPi / 180.0 / n >= kMinAzimuthBinWidth)) {
    fail(function, "ranges", "size() must leave bins of hfov/size() >= 1e-9 rad", n);
  }
  for (std::size_t k = 0; k < ranges.size(); ++k) {
    const float r = ranges[k];
    if (std::isnan(r) || r < 0.0f) {
      fail(function, "ranges[" + std::to_string(k) + "]", "must be >= 0 or +inf", r);
    }
  }
}

void validate_view(const char* function, const char* name, GridView view) {
  view.geometry().validate();
  if (view.empty()) return;
  if (view.data() == nullptr) fail(function, name, "data must not be null", 0.0);
  if (view.stride() < view.nx()) {
    fail(function, std::string(name) + ".stride", "must be >= nx",
         static_cast<double>(view.stride()));
  }
}

}  // namespace

namespace visibility_detail {

void validate_all(const char* function, const char* view_name, GridView view,
                  const CameraPose2D& camera, const FovParams& fov, AzimuthReturns ranges) {
  fov.validate();
  validate_camera(camera);
  validate_ranges(function, fov, ranges);
  validate_view(function, view_name, view);
}

}  // namespace visibility_detail

namespace {

using visibility_detail::validate_all;

// First position >= pos in [0, count) whose bit equals `set`, or count.
int next_bit(const uint64_t* bits, int count, int pos, bool set) {
  int w = pos >> 6;
  uint64_t x = (set ? bits[w] : ~bits[w]) & (~uint64_t{0} << (pos & 63));
  while (x == 0) {
    if (++w * 64 >= count) return count;
    x = set ? bits[w] : ~bits[w];
  }
  return std::min(count, w * 64 + std::countr_zero(x));
}

// The fast kernel: sets every visible cell of `view` to `value`. Rows are
// independent, so the result does not depend on the thread count.
void fill_visible(GridView view, const Sector& s, float value) {
  int j0 = 0, j1 = -1;
  s.candidate_rows(j0, j1);
  const auto row = [&](int j) {
    int count = 0;
    classify_row(s, j, view.row(j), value, nullptr, count);
  };
  // No region at one thread (libgomp allocates a team for each one entered).
  if (s.sector_cells() > kParallelSectorCells && detail::team_worthwhile()) {
#pragma omp parallel for schedule(static)
    for (int j = j0; j <= j1; ++j) row(j);
  } else {
    for (int j = j0; j <= j1; ++j) row(j);
  }
}

}  // namespace

namespace visibility_internal {

// Sector reads the geometry only for cell centres (dx(i), dy(j), rows and
// columns), which a point does not use: an empty grid.
PointVisibility::PointVisibility(const CameraPose2D& camera, const FovParams& fov,
                                 AzimuthReturns ranges)
    : sector_(GridGeometry{}, camera, fov, ranges), camera_x_(camera.x), camera_y_(camera.y) {}

bool PointVisibility::visible(double x, double y) const {
  return sector_.visible(x - camera_x_, y - camera_y_);
}

}  // namespace visibility_internal

void FovParams::validate() const {
  if (!(std::isfinite(hfov_deg) && hfov_deg > 0.0 && hfov_deg < 180.0)) {
    fail("FovParams", "hfov_deg", "must be finite and in (0, 180)", hfov_deg);
  }
  detail::require_non_negative("FovParams", "range_min", range_min);
  if (!(std::isfinite(range_max) && range_max > range_min && range_max <= kMaxCameraRange)) {
    fail("FovParams", "range_max", "must be finite, > range_min and <= 1e6", range_max);
  }
}

void mark_visible(GridView mask, const CameraPose2D& camera, const FovParams& fov,
                  AzimuthReturns ranges) {
  validate_all("mark_visible", "mask", mask, camera, fov, ranges);
  if (mask.empty()) return;
  detail::apply_target_from_env();
  const Sector sector(mask.geometry(), camera, fov, ranges);
  fill_visible(mask, sector, 1.0f);
}

void clear_visible(GridView potential_belief, const CameraPose2D& camera, const FovParams& fov,
                   AzimuthReturns ranges) {
  validate_all("clear_visible", "potential_belief", potential_belief, camera, fov, ranges);
  if (potential_belief.empty()) return;
  detail::apply_target_from_env();
  const Sector sector(potential_belief.geometry(), camera, fov, ranges);
  fill_visible(potential_belief, sector, 0.0f);
}

void visible_spans(const GridGeometry& geometry, const CameraPose2D& camera, const FovParams& fov,
                   AzimuthReturns ranges, std::vector<VisibleSpan>& spans) {
  fov.validate();
  validate_camera(camera);
  validate_ranges("visible_spans", fov, ranges);
  geometry.validate();
  spans.clear();
  if (geometry.nx == 0 || geometry.ny == 0) return;
  detail::apply_target_from_env();
  const Sector sector(geometry, camera, fov, ranges);
  int j0 = 0, j1 = -1;
  sector.candidate_rows(j0, j1);
  uint64_t bits[kRowWords];
  for (int j = j0; j <= j1; ++j) {
    int count = 0;
    const int i0 = classify_row(sector, j, nullptr, 0.0f, bits, count);
    for (int pos = count > 0 ? next_bit(bits, count, 0, true) : count; pos < count;) {
      const int end = next_bit(bits, count, pos, false);
      spans.push_back({j, i0 + pos, i0 + end});
      pos = end < count ? next_bit(bits, count, end, true) : count;
    }
  }
}

}  // namespace spot

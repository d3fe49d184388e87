// The reference of the visibility of grid cells from the camera wedge
// (include/spot/visibility.hpp, docs/model.md V2, V3): every cell of the grid
// through Sector::visible() (visibility_sector.hpp), the definition the fast
// kernel (visibility.cc, visibility_simd.cc) is compared against.
//
// Sector's inline arithmetic is compiled here and must round as in the fast
// kernel, which equals this reference exactly: no FMA contraction (GCC
// contracts by default when the target has FMA).
#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

#include "kernels/visibility/visibility_internal.hpp"
#include "kernels/visibility/visibility_sector.hpp"
#include "spot/visibility.hpp"

namespace spot {

namespace {

using visibility_detail::validate_all;
using visibility_internal::Sector;

// The reference: every cell of the grid through Sector::visible().
void fill_visible_reference(GridView view, const Sector& s, float value) {
  for (int j = 0; j < view.ny(); ++j) {
    const double dy = s.dy(j);
    float* row = view.row(j);
    for (int i = 0; i < view.nx(); ++i) {
      if (s.visible(s.dx(i), dy)) row[i] = value;
    }
  }
}

}  // namespace

void mark_visible_reference(GridView mask, const CameraPose2D& camera, const FovParams& fov,
                            AzimuthReturns ranges) {
  validate_all("mark_visible_reference", "mask", mask, camera, fov, ranges);
  if (mask.empty()) return;
  const Sector sector(mask.geometry(), camera, fov, ranges);
  fill_visible_reference(mask, sector, 1.0f);
}

void clear_visible_reference(GridView potential_belief, const CameraPose2D& camera,
                             const FovParams& fov, AzimuthReturns ranges) {
  validate_all("clear_visible_reference", "potential_belief", potential_belief, camera, fov,
               ranges);
  if (potential_belief.empty()) return;
  const Sector sector(potential_belief.geometry(), camera, fov, ranges);
  fill_visible_reference(potential_belief, sector, 0.0f);
}

}  // namespace spot

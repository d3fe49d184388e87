// The fast (R4), the Highway body of VisibleRegion (kernels/urgency/
// visible_region.cc; include/spot/visible_region.hpp, docs/model.md R4).
// Per point, the K rays run in groups of one vector (16 rays per AVX-512
// vector): per sample, the int32 fixed-point position of every ray steps by
// its table entry, the cell index is gathered from the occupancy (a wall
// stops the lane) and from U, and U·w_m is summed per lane in float. A group
// ends when all of its lanes have stopped (a wall or the window's edge) or
// after M samples. The group sums are added in double, in ray order, so the
// result is the same whatever the thread count.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/urgency/visible_region_simd.cc"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

#include <omp.h>

#include <array>
#include <cstddef>
#include <cstdint>

#include "kernels/common/parallel.hpp"
#include "kernels/urgency/visible_region_internal.hpp"

HWY_BEFORE_NAMESPACE();
namespace spot {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Below this many points the queries run on one thread (the lattice asks for
// one node at a time; a parallel region per node would wait on the other
// core for every node).
constexpr std::int64_t kVisibleParallelMinPoints = 64;

double VisibleOne(const detail::VisibleKernelArgs& a, double x, double y) {
  std::int32_t u0 = 0, v0 = 0;
  if (!detail::visible_start(a.geometry, x, y, a.range, &u0, &v0)) return 0.0;
  const hn::ScalableTag<std::int32_t> di;
  const hn::Rebind<float, decltype(di)> df;
  const int lanes = static_cast<int>(hn::Lanes(di));
  const int k_rays = a.rays;
  const auto nx = hn::Set(di, a.geometry.nx), ny = hn::Set(di, a.geometry.ny);
  const auto minus_one = hn::Set(di, -1);
  const auto su = hn::Set(di, static_cast<std::int32_t>(a.urgency_stride));
  const auto so = hn::Set(di, static_cast<std::int32_t>(a.occupied_stride));
  const auto wall = hn::Set(df, 0.5f);
  double total = 0.0;
  for (int k = 0; k < k_rays; k += lanes) {
    const auto step_u = hn::LoadU(di, a.du + k);
    const auto step_v = hn::LoadU(di, a.du + k_rays + k);
    auto u = hn::Add(hn::Set(di, u0), hn::LoadU(di, a.du + 2 * k_rays + k));
    auto v = hn::Add(hn::Set(di, v0), hn::LoadU(di, a.du + 3 * k_rays + k));
    auto alive = hn::FirstN(di, static_cast<std::size_t>(lanes));
    auto acc = hn::Zero(df);
    for (int m = 0; m < a.samples; ++m) {
      const auto i = hn::ShiftRight<detail::kVisibleFixedBits>(u);
      const auto j = hn::ShiftRight<detail::kVisibleFixedBits>(v);
      const auto inside = hn::And(hn::And(hn::Gt(i, minus_one), hn::Lt(i, nx)),
                                  hn::And(hn::Gt(j, minus_one), hn::Lt(j, ny)));
      alive = hn::And(alive, inside);
      if (hn::AllFalse(di, alive)) break;
      // Stopped lanes read cell (0, 0): always inside the grids.
      const auto io = hn::IfThenElseZero(alive, hn::Add(hn::Mul(j, so), i));
      const auto occ = hn::GatherIndex(df, a.occupied, io);
      alive = hn::And(alive, hn::RebindMask(di, hn::Lt(occ, wall)));
      const auto iu = hn::IfThenElseZero(alive, hn::Add(hn::Mul(j, su), i));
      const auto val = hn::IfThenElseZero(hn::RebindMask(df, alive), hn::GatherIndex(df, a.urgency, iu));
      acc = hn::MulAdd(val, hn::Set(df, a.weight[m]), acc);
      u = hn::Add(u, step_u);
      v = hn::Add(v, step_v);
    }
    total += static_cast<double>(hn::GetLane(hn::SumOfLanes(df, acc)));
  }
  return total;
}

void VisibleEvaluateImpl(const detail::VisibleKernelArgs& a, const std::array<double, 2>* points,
                         std::int64_t n, double* values) {
  if (n >= kVisibleParallelMinPoints && spot::detail::team_worthwhile()) {
#pragma omp parallel for schedule(static)
    for (std::int64_t k = 0; k < n; ++k) values[k] = VisibleOne(a, points[k][0], points[k][1]);
  } else {
    for (std::int64_t k = 0; k < n; ++k) values[k] = VisibleOne(a, points[k][0], points[k][1]);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace spot
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace spot {
HWY_EXPORT(VisibleEvaluateImpl);

namespace detail {

void visible_evaluate_fast(const VisibleKernelArgs& a, const std::array<double, 2>* points,
                           std::int64_t n, double* values) {
  HWY_DYNAMIC_DISPATCH(VisibleEvaluateImpl)(a, points, n, values);
}

}  // namespace detail
}  // namespace spot
#endif  // HWY_ONCE

// The fast (R4), the Highway body of VisibleRegion (kernels/urgency/
// visible_region.cc; include/spot/visible_region.hpp, docs/model.md R4).
// Per point, the K rays run in groups of one vector (16 rays per AVX-512
// vector): per sample, the int32 fixed-point position of every ray steps by
// its table entry, the block's value is gathered (a wall, −1, stops the
// lane) and Ū·w_m is summed per lane in float. A group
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

#if !HWY_HAVE_SCALABLE
// One group of rays (one vector), stepping in lockstep with the others.
template <class DI>
struct RayGroup {
  hn::Vec<DI> u, v, step_u, step_v;
  hn::Mask<DI> alive;
};

template <class DI>
HWY_INLINE RayGroup<DI> StartGroup(DI di, const detail::VisibleKernelArgs& a, int k,
                                   std::int32_t u0, std::int32_t v0) {
  const int k_rays = a.rays;
  return {hn::Add(hn::Set(di, u0), hn::LoadU(di, a.du + 2 * k_rays + k)),
          hn::Add(hn::Set(di, v0), hn::LoadU(di, a.du + 3 * k_rays + k)), hn::LoadU(di, a.du + k),
          hn::LoadU(di, a.du + k_rays + k), hn::FirstN(di, hn::Lanes(di))};
}

// One sample of a group: gathers the blocks under its live lanes, stops the
// lanes that left the window or hit a wall, returns Ū (0 on stopped lanes)
// and steps the positions.
template <class DI, class DF>
HWY_INLINE hn::Vec<DF> Sample(DI di, DF df, const detail::VisibleKernelArgs& a, RayGroup<DI>& g) {
  const auto i = hn::ShiftRight<detail::kVisibleFixedBits>(g.u);
  const auto j = hn::ShiftRight<detail::kVisibleFixedBits>(g.v);
  const auto minus_one = hn::Set(di, -1);
  const auto inside = hn::And(hn::And(hn::Gt(i, minus_one), hn::Lt(i, hn::Set(di, a.geometry.nx))),
                              hn::And(hn::Gt(j, minus_one), hn::Lt(j, hn::Set(di, a.geometry.ny))));
  g.alive = hn::And(g.alive, inside);
  // Stopped lanes read block (0, 0): always inside the grid.
  const auto index =
      hn::IfThenElseZero(g.alive, hn::Add(hn::Mul(j, hn::Set(di, a.geometry.nx)), i));
  const auto value = hn::GatherIndex(df, a.blocks, index);
  g.alive = hn::And(g.alive, hn::RebindMask(di, hn::Ge(value, hn::Zero(df))));  // a wall stops
  g.u = hn::Add(g.u, g.step_u);
  g.v = hn::Add(g.v, g.step_v);
  return hn::IfThenElseZero(hn::RebindMask(df, g.alive), value);
}

// Rays [k, k + 2·lanes) as two groups in lockstep (two independent gathers
// per sample), or [k, k + lanes) as one when `two` is false. Returns the
// float sum of Ū·w_m over their live samples.
template <class DI, class DF>
HWY_INLINE float RayPair(DI di, DF df, const detail::VisibleKernelArgs& a, int k, bool two,
                         std::int32_t u0, std::int32_t v0) {
  const int lanes = static_cast<int>(hn::Lanes(di));
  RayGroup<DI> g0 = StartGroup(di, a, k, u0, v0);
  RayGroup<DI> g1 = StartGroup(di, a, two ? k + lanes : k, u0, v0);
  if (!two) g1.alive = hn::FirstN(di, 0);
  auto acc0 = hn::Zero(df), acc1 = hn::Zero(df);
  for (int m = 0; m < a.samples; ++m) {
    const auto w = hn::Set(df, a.weight[m]);
    acc0 = hn::MulAdd(Sample(di, df, a, g0), w, acc0);
    acc1 = hn::MulAdd(Sample(di, df, a, g1), w, acc1);
    if (hn::AllFalse(di, hn::Or(g0.alive, g1.alive))) break;
  }
  return hn::GetLane(hn::SumOfLanes(df, hn::Add(acc0, acc1)));
}
#else   // HWY_HAVE_SCALABLE
// The scalable targets (SVE): the same groups and samples with a group's
// vectors as named locals (sizeless vectors cannot be struct members), and
// Sample on references to them. The same operations in the same order as
// above, so the same values.
template <class DI, class DF>
HWY_INLINE hn::Vec<DF> Sample(DI di, DF df, const detail::VisibleKernelArgs& a, hn::Vec<DI>& u,
                              hn::Vec<DI>& v, hn::Vec<DI> step_u, hn::Vec<DI> step_v,
                              hn::Mask<DI>& alive) {
  const auto i = hn::ShiftRight<detail::kVisibleFixedBits>(u);
  const auto j = hn::ShiftRight<detail::kVisibleFixedBits>(v);
  const auto minus_one = hn::Set(di, -1);
  const auto inside = hn::And(hn::And(hn::Gt(i, minus_one), hn::Lt(i, hn::Set(di, a.geometry.nx))),
                              hn::And(hn::Gt(j, minus_one), hn::Lt(j, hn::Set(di, a.geometry.ny))));
  alive = hn::And(alive, inside);
  // Stopped lanes read block (0, 0): always inside the grid.
  const auto index = hn::IfThenElseZero(alive, hn::Add(hn::Mul(j, hn::Set(di, a.geometry.nx)), i));
  const auto value = hn::GatherIndex(df, a.blocks, index);
  alive = hn::And(alive, hn::RebindMask(di, hn::Ge(value, hn::Zero(df))));  // a wall stops
  u = hn::Add(u, step_u);
  v = hn::Add(v, step_v);
  return hn::IfThenElseZero(hn::RebindMask(df, alive), value);
}

template <class DI, class DF>
HWY_INLINE float RayPair(DI di, DF df, const detail::VisibleKernelArgs& a, int k, bool two,
                         std::int32_t u0, std::int32_t v0) {
  const int lanes = static_cast<int>(hn::Lanes(di));
  const int k_rays = a.rays;
  const int k1 = two ? k + lanes : k;
  // Group 0: rays [k, k + lanes); group 1: [k1, k1 + lanes).
  auto u_0 = hn::Add(hn::Set(di, u0), hn::LoadU(di, a.du + 2 * k_rays + k));
  auto v_0 = hn::Add(hn::Set(di, v0), hn::LoadU(di, a.du + 3 * k_rays + k));
  const auto step_u0 = hn::LoadU(di, a.du + k), step_v0 = hn::LoadU(di, a.du + k_rays + k);
  auto alive0 = hn::FirstN(di, hn::Lanes(di));
  auto u_1 = hn::Add(hn::Set(di, u0), hn::LoadU(di, a.du + 2 * k_rays + k1));
  auto v_1 = hn::Add(hn::Set(di, v0), hn::LoadU(di, a.du + 3 * k_rays + k1));
  const auto step_u1 = hn::LoadU(di, a.du + k1), step_v1 = hn::LoadU(di, a.du + k_rays + k1);
  auto alive1 = two ? hn::FirstN(di, hn::Lanes(di)) : hn::FirstN(di, 0);
  auto acc0 = hn::Zero(df), acc1 = hn::Zero(df);
  for (int m = 0; m < a.samples; ++m) {
    const auto w = hn::Set(df, a.weight[m]);
    acc0 = hn::MulAdd(Sample(di, df, a, u_0, v_0, step_u0, step_v0, alive0), w, acc0);
    acc1 = hn::MulAdd(Sample(di, df, a, u_1, v_1, step_u1, step_v1, alive1), w, acc1);
    if (hn::AllFalse(di, hn::Or(alive0, alive1))) break;
  }
  return hn::GetLane(hn::SumOfLanes(df, hn::Add(acc0, acc1)));
}
#endif  // HWY_HAVE_SCALABLE

double VisibleOne(const detail::VisibleKernelArgs& a, double x, double y) {
  std::int32_t u0 = 0, v0 = 0;
  if (!detail::visible_start(a.geometry, x, y, a.range, &u0, &v0)) return 0.0;
  const hn::ScalableTag<std::int32_t> di;
  const hn::Rebind<float, decltype(di)> df;
  const int lanes = static_cast<int>(hn::Lanes(di));
  double total = 0.0;
  for (int k = 0; k < a.rays; k += 2 * lanes) {
    total += static_cast<double>(RayPair(di, df, a, k, k + lanes < a.rays, u0, v0));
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

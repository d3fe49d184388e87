// The occupancy scan of OcclusionScene::update (occlusion_scene.cc), its
// Highway body: one bitmask per grid row, bit set where the cell is occupied.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/visibility/occlusion_scene_simd.cc"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

#include <cstddef>
#include <cstdint>
#include <cstring>

HWY_BEFORE_NAMESPACE();
namespace spot {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// bits[j·words + q] bit b is set iff cell (64q + b, j) holds a value >=
// threshold. Lanes (1, 4, 8 or 16) divide 64, so a vector's mask never
// straddles two words.
void OccupancyBitsImpl(const float* HWY_RESTRICT data, std::ptrdiff_t stride, int nx, int ny,
                       float threshold, std::uint64_t* HWY_RESTRICT bits, int words) {
  const hn::ScalableTag<float> d;
  const int lanes = static_cast<int>(hn::Lanes(d));
  const auto thr = hn::Set(d, threshold);
  for (int j = 0; j < ny; ++j) {
    const float* row = data + static_cast<std::ptrdiff_t>(j) * stride;
    std::uint64_t* w = bits + static_cast<std::ptrdiff_t>(j) * words;
    std::memset(w, 0, sizeof(std::uint64_t) * static_cast<std::size_t>(words));
    int i = 0;
    for (; i + lanes <= nx; i += lanes) {
      // hn::Ge, not operator>=: SVE vectors are sizeless built-ins without
      // operators (on the other targets Ge is operator>=).
      const auto occupied = hn::Ge(hn::LoadU(d, row + i), thr);
      std::uint64_t b = 0;
      hn::StoreMaskBits(d, occupied, reinterpret_cast<std::uint8_t*>(&b));
      w[i >> 6] |= b << (i & 63);
    }
    for (; i < nx; ++i) {
      if (row[i] >= threshold) w[i >> 6] |= std::uint64_t{1} << (i & 63);
    }
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace spot
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include "kernels/visibility/occlusion_scene_internal.hpp"

namespace spot {

HWY_EXPORT(OccupancyBitsImpl);

namespace visibility_detail {

void occupancy_bits(const float* data, std::ptrdiff_t stride, int nx, int ny, float threshold,
                    std::uint64_t* bits, int words) {
  HWY_DYNAMIC_DISPATCH(OccupancyBitsImpl)(data, stride, nx, ny, threshold, bits, words);
}

}  // namespace visibility_detail

}  // namespace spot
#endif  // HWY_ONCE

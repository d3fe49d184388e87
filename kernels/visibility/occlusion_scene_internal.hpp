// Internal to kernels/visibility/occlusion_scene*.cc: the entry of the
// occupancy scan's Highway body (occlusion_scene_simd.cc), called by
// OcclusionScene::update (occlusion_scene.cc).
#pragma once

#include <cstddef>
#include <cstdint>

namespace spot::visibility_detail {

// bits[j·words + q] bit b is set iff cell (64q + b, j) of the row-major grid
// at `data` (rows `stride` floats apart, nx × ny) holds a value >= threshold;
// words >= ceil(nx / 64). On the best SIMD target (HWY_DYNAMIC_DISPATCH).
void occupancy_bits(const float* data, std::ptrdiff_t stride, int nx, int ny, float threshold,
                    std::uint64_t* bits, int words);

}  // namespace spot::visibility_detail

// spot/depth_filter.hpp — a depth pre-filter for noisy cameras
// (docs/model.md §8, M0): a per-frame test of the depth noise, and a median
// over a (2r+1)² window that the planner applies before the frame reaches
// the occupancy map (M1, M2) and the visibility returns (V1).
//
// Why: the occupancy update lets a return win over the rays that cross its
// cell in the same frame (M1). With independent noise of relative σ on every
// pixel, the nearest of the many returns that fall on a wall's cells marks
// the cell in front of it, frame after frame: walls grow by about 2σ·z
// toward the camera (~0.3 m at 5 m for σ = 3 %), and a doorway closes. A
// median over the window keeps depth edges and cuts σ by ~4 (5×5).
//
// Depth values: z > 0 and finite is a return; 0, negative, NaN and ±inf are
// "no return" (as in M2 and V1), pass through unchanged and never enter a
// median.
#pragma once

#include <cstdint>
#include <vector>

#include "spot/export.hpp"

namespace spot SPOT_API {

enum class DepthFilterMode {
  off,        // frames go to the map as they come
  automatic,  // a frame is filtered when depth_noise_test says it is noisy
  always,     // every frame is filtered
};

struct DepthFilterParams {
  DepthFilterMode mode = DepthFilterMode::automatic;
  // Relative depth noise σ (of z) above which `automatic` filters a frame; in
  // (0, 1). A rendered frame without noise estimates below 1e-3 on the
  // shipped scenes (docs/model.md M0), σ = 1 % of z estimates 0.010.
  double noise_threshold = 0.003;
  // Window (2r+1)² of the median, r in [1, 3].
  int radius = 2;
  // Fewest samples (pixels with four neighbouring returns) a frame needs for
  // the test to call it noisy, as a share of its pixels; in (0, 1]. A frame
  // mostly without returns (open space, a single close object) is left alone.
  double min_sample_share = 0.1;
  void validate() const;  // spot::InvalidArgument naming the field
};

// M0, the noise test. Samples: the pixels (u, v), 1 <= u < width − 1 and
// 1 <= v < height − 1, whose depth b and four neighbours (left a, right c,
// up d, down e) are all returns. A sample is "above" when both second
// differences exceed k·b in float: |(a + c) − 2b| > k·b and |(d + e) − 2b| >
// k·b, k = float(threshold·√6·0.37574). For independent noise of relative σ
// each second difference over b has standard deviation s = σ·√6, and the
// smaller of two such absolute values has median 0.37574·s; so "more than
// half the samples above" is "σ̂ = median(min)/(0.37574·√6) exceeds
// threshold". Taking the smaller of the two keeps the surfaces that curve in
// one direction only (a pillar or a pedestrian up close: z is constant along
// a column of a vertical surface for a level camera) from looking noisy; a
// depth edge or an occlusion boundary is a minority of the samples.
struct DepthNoiseEstimate {
  std::int64_t samples = 0;
  std::int64_t above = 0;
  bool noisy = false;  // samples >= min_sample_share·width·height and 2·above > samples
};

// Throws spot::InvalidArgument for a null depth, width or height outside
// [1, 65536], row_stride < width, or params that do not validate.
DepthNoiseEstimate depth_noise_test(const float* depth, int row_stride, int width, int height,
                                    const DepthFilterParams& params = {});
// The definition, pixel by pixel (tests compare the two: equal counts).
DepthNoiseEstimate depth_noise_test_reference(const float* depth, int row_stride, int width,
                                              int height, const DepthFilterParams& params = {});

// M0, the median. out(u, v) = depth(u, v) where that is not a return;
// otherwise the lower median (rank ⌊(n − 1)/2⌋ of n) of the returns in the
// window |du| <= r, |dv| <= r clipped to the image. out may not alias depth.
// Throws spot::InvalidArgument as depth_noise_test, and for radius outside
// [1, 3], a null out or out_stride < width.
void depth_median(const float* depth, int row_stride, int width, int height, int radius, float* out,
                  int out_stride);
// The definition (sorting every window); the fast one is bit-identical.
void depth_median_reference(const float* depth, int row_stride, int width, int height, int radius,
                            float* out, int out_stride);

// The planner's use of the two: one frame at a time, mode as in params.
// Holds the filtered copy; its buffer grows on the first frame of a larger
// size and is reused after that (no allocation per frame).
class DepthFilter {
 public:
  DepthFilter() = default;
  explicit DepthFilter(const DepthFilterParams& params);  // validates params

  // The depth to use for this frame: `depth` itself (filtered() false), or
  // the filtered copy (filtered() true) with *out_stride = width, valid until
  // the next call. Throws as depth_noise_test.
  const float* apply(const float* depth, int row_stride, int width, int height, int* out_stride);

  bool filtered() const { return filtered_; }                       // of the last apply()
  const DepthNoiseEstimate& estimate() const { return estimate_; }  // of the last apply()
  const DepthFilterParams& params() const { return params_; }

 private:
  DepthFilterParams params_;
  std::vector<float> buffer_;
  DepthNoiseEstimate estimate_;
  bool filtered_ = false;
};

}  // namespace SPOT_API

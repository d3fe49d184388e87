// The fast members of the occupancy map (include/spot/occupancy.hpp,
// docs/model.md (M2), (M3)): the Highway bodies (pixel classification, the
// inflation rows) and, in the HWY_ONCE part, OccupancyMap::integrate_depth and
// OccupancyMap::inflate, which dispatch to them (members: they use the map's
// private buffers). The rest of the map is in occupancy.cc, the references in
// occupancy_reference.cc.
//
// Integration schedule (M2): the reference walks one ray per pixel. The fast
// version classifies every pixel with SIMD in double precision (the same
// expressions, so the same results), then per image column — whose pixels
// all share one horizontal direction — walks the longest ray once and finds
// each pixel's end cell on it; consecutive pixels with equal range (a
// vertical surface) count once. A per-cell byte records miss / hit for the
// frame, and the touched cells are updated once at the end (M1).
//
// Inflation schedule (M3): a cell is inflated when some occupied cell lies in
// the disk of R² cells² around it. Split the disk into columns: with
// gv(i, j) = |Δj| <= R to the nearest occupied cell of column i (R + 1 if
// none within R rows), the cell is inflated iff gv(i + di, j) <= w(di) =
// floor(sqrt(R² − di²)) for some |di| <= R. Row by row (OpenMP over rows, no
// shared scratch): gv of the row from the 2R + 1 rows around it, SIMD across
// columns, into a per-thread row buffer with margins; then a SIMD OR of its
// 2R + 1 shifted loads. The log-odds rows stay in cache between neighbouring
// rows, so the map is read about once and the output written once.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/mapping/occupancy_simd.cc"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

#include <omp.h>

#include <algorithm>
#include <cstddef>
#include <limits>

#include "kernels/common/parallel.hpp"

HWY_BEFORE_NAMESPACE();
namespace spot {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// One row of (M3): gv from the 2R + 1 log-odds rows lrow[0..2R] (row j + dj
// at lrow[dj + R]; rows outside the map point at a never-occupied row), into
// gv[0, columns); then inflated out[0, nx). kR = R when it is a compile-time
// constant (the loops unroll), or −1 for a run-time R.
template <int kR>
HWY_INLINE void InflateRow(const float* const* HWY_RESTRICT lrow, float threshold_value,
                           float* HWY_RESTRICT gv, int columns, float* HWY_RESTRICT out, int nx,
                           int runtime_r, const float* HWY_RESTRICT width) {
  const hn::ScalableTag<float> d;
  const int N = static_cast<int>(hn::Lanes(d));
  const int R = kR >= 0 ? kR : runtime_r;
  const auto none = hn::Set(d, static_cast<float>(R + 1));
  const auto one = hn::Set(d, 1.0f);
  const auto threshold = hn::Set(d, threshold_value);
  for (int i = 0; i < columns; i += N) {
    // From the farthest rows in, the nearest occupied row wins.
    auto v = none;
    for (int dj = R; dj >= 1; --dj) {
      const auto hit = hn::Or(hn::Gt(hn::LoadU(d, lrow[R - dj] + i), threshold),
                              hn::Gt(hn::LoadU(d, lrow[R + dj] + i), threshold));
      v = hn::IfThenElse(hit, hn::Set(d, static_cast<float>(dj)), v);
    }
    v = hn::IfThenZeroElse(hn::Gt(hn::LoadU(d, lrow[R] + i), threshold), v);
    hn::StoreU(v, d, gv + i);
  }
  for (int i = 0; i < nx; i += N) {
    auto hit = hn::Le(hn::LoadU(d, gv + i), hn::Set(d, width[R]));
    for (int di = 1; di <= R; ++di) {
      const auto w = hn::Set(d, width[R + di]);  // w(−di) = w(di)
      hit = hn::Or(
          hit, hn::Or(hn::Le(hn::LoadU(d, gv + i - di), w), hn::Le(hn::LoadU(d, gv + i + di), w)));
    }
    const auto value = hn::IfThenElseZero(hit, one);
    if (i + N <= nx) {
      hn::StoreU(value, d, out + i);
    } else {
      HWY_ALIGN float lanes[hn::MaxLanes(d)];
      hn::Store(value, d, lanes);
      for (int k = 0; i + k < nx; ++k) out[i + k] = lanes[k];
    }
  }
}

// log_odds: the map (rows ls floats apart, readable up to `columns`, a
// multiple of 16 >= nx, padding not occupied); rows: per thread a row buffer
// of rs floats, cell i at rows[t·rs + i], valid for i in [−R, columns + R)
// with the margins holding R + 1, and `columns` zeros at rows[t·rs +
// zeros_offset] (a never-occupied log-odds row: the threshold is >= 0);
// row_pointers: 2R + 1 per thread; width: w(di) at width[di + R]. Writes inflated (rows os floats
// apart) on [0, nx) × [0, ny).
void InflateImpl(const float* log_odds, std::ptrdiff_t ls, float l_occupied, float* rows,
                 std::ptrdiff_t rs, int columns, float* inflated, std::ptrdiff_t os, int nx, int ny,
                 int radius_cells, const float* width, const float** row_pointers,
                 std::ptrdiff_t zeros_offset, int threads) {
  const int R = radius_cells;
  // At most `threads` threads: the row buffers are sized for that many. A
  // plain region may get more than omp_get_max_threads() said (LLVM's libomp
  // carries over the num_threads clause of an earlier region of this thread
  // that did not fork; docs/testing.md, "ThreadSanitizer").
  // No region at one thread (libgomp allocates a team for each one entered):
  // the body runs as is, its worksharing loops orphaned (serial).
  const auto team = [&]() {
    const int thread = omp_get_thread_num();
    float* gv = rows + thread * rs;
    const float* zeros = gv + zeros_offset;
    const float** lrow = row_pointers + thread * (2 * R + 1);
#pragma omp for schedule(static)
    for (int j = 0; j < ny; ++j) {
      for (int dj = -R; dj <= R; ++dj) {
        const int q = j + dj;
        lrow[dj + R] = q >= 0 && q < ny ? log_odds + q * ls : zeros;
      }
      float* out = inflated + j * os;
      switch (R) {
        case 0:
          InflateRow<0>(lrow, l_occupied, gv, columns, out, nx, R, width);
          break;
        case 1:
          InflateRow<1>(lrow, l_occupied, gv, columns, out, nx, R, width);
          break;
        case 2:
          InflateRow<2>(lrow, l_occupied, gv, columns, out, nx, R, width);
          break;
        case 3:
          InflateRow<3>(lrow, l_occupied, gv, columns, out, nx, R, width);
          break;
        case 4:
          InflateRow<4>(lrow, l_occupied, gv, columns, out, nx, R, width);
          break;
        case 5:
          InflateRow<5>(lrow, l_occupied, gv, columns, out, nx, R, width);
          break;
        default:
          InflateRow<-1>(lrow, l_occupied, gv, columns, out, nx, R, width);
          break;
      }
    }
  };
  if (spot::detail::team_region_needed(threads)) {
#pragma omp parallel num_threads(threads) if (threads > 1)
    team();
  } else {
    team();
  }
}

// (M2) per pixel of a depth image, rows × width, row v at depth + v·stride:
// out[v·width + u] = +r (a hit at horizontal range r = z·k[u] <= max_range),
// −max_range (counts, no hit: finite r > max_range), or 0 (does not count:
// no return — z <= 0, NaN or +inf — or the height pose_z − t[v]·z outside
// [z_min, z_max]).
// The same double arithmetic as pixel_ray() (no contraction), so the fast
// integration equals the reference exactly.
void ClassifyPixels(const float* HWY_RESTRICT depth, std::ptrdiff_t stride, int width, int rows,
                    const double* HWY_RESTRICT t, const double* HWY_RESTRICT k, double pose_z,
                    double z_min, double z_max, double max_range, double* HWY_RESTRICT out) {
  const hn::ScalableTag<double> dd;
  const hn::Rebind<float, decltype(dd)> df;
  const int N = static_cast<int>(hn::Lanes(dd));
  const auto zero = hn::Zero(dd);
  const auto inf = hn::Set(dd, std::numeric_limits<double>::infinity());
  const auto vz = hn::Set(dd, pose_z), lo = hn::Set(dd, z_min), hi = hn::Set(dd, z_max);
  const auto range = hn::Set(dd, max_range), no_hit = hn::Set(dd, -max_range);
  for (int v = 0; v < rows; ++v) {
    const float* HWY_RESTRICT row = depth + v * stride;
    double* HWY_RESTRICT o = out + static_cast<std::ptrdiff_t>(v) * width;
    const auto vt = hn::Set(dd, t[v]);
    int u = 0;
    for (; u + N <= width; u += N) {
      const auto z = hn::PromoteTo(dd, hn::LoadU(df, row + u));
      const auto height = hn::Sub(vz, hn::Mul(vt, z));
      const auto is_return = hn::And(hn::Gt(z, zero), hn::Lt(z, inf));
      const auto counts = hn::And(is_return, hn::And(hn::Ge(height, lo), hn::Le(height, hi)));
      const auto r = hn::Mul(z, hn::LoadU(dd, k + u));
      const auto value = hn::IfThenElse(hn::Le(r, range), r, no_hit);
      hn::StoreU(hn::IfThenElseZero(counts, value), dd, o + u);
    }
    for (; u < width; ++u) {
      const double z = row[u];
      const double height = pose_z - t[v] * z;
      const bool is_return = z > 0.0 && z < std::numeric_limits<double>::infinity();
      const bool counts = is_return && height >= z_min && height <= z_max;
      const double r = z * k[u];
      o[u] = counts ? (r <= max_range ? r : -max_range) : 0.0;
    }
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace spot
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "kernels/common/dispatch_internal.hpp"
#include "kernels/mapping/occupancy_internal.hpp"
#include "kernels/mapping/ray_traversal.hpp"
#include "spot/occupancy.hpp"

namespace spot {

HWY_EXPORT(InflateImpl);
HWY_EXPORT(ClassifyPixels);

namespace {

using occupancy_detail::column_ray;
using occupancy_detail::ColumnRay;
using occupancy_detail::kParallelMinCells;
using occupancy_detail::validate_frame;
using occupancy_detail::validate_output;

// t = (v + ½ − c_y) / f_y of each image row.
void row_slopes(const DepthIntrinsics& in, std::vector<double>& t) {
  if (t.size() < static_cast<std::size_t>(in.height)) t.resize(in.height);
  for (int v = 0; v < in.height; ++v) t[v] = (v + 0.5 - in.cy) / in.fy;
}

}  // namespace

void OccupancyMap::integrate_depth(const float* depth, int row_stride,
                                   const DepthIntrinsics& intrinsics, const CameraPose3D& pose,
                                   const std::uint8_t* exclude_mask) {
  validate_frame("OccupancyMap::integrate_depth", depth, row_stride, intrinsics, pose);
  const GridGeometry& g = log_odds_.geometry();
  if (g.nx == 0 || g.ny == 0) return;
  detail::apply_target_from_env();
  const int width = intrinsics.width, height = intrinsics.height;
  const auto pixels = static_cast<std::size_t>(width) * height;
  // Buffers grow on the first frame of a size only.
  if (column_.size() < static_cast<std::size_t>(height)) column_.resize(height);
  if (pixel_ray_.size() < pixels) pixel_ray_.resize(pixels);
  if (column_k_.size() < static_cast<std::size_t>(width)) column_k_.resize(width);
  if (column_rays_.size() < static_cast<std::size_t>(width)) column_rays_.resize(width);
  row_slopes(intrinsics, row_slope_);
  double* k = column_k_.data();
  const double cos_yaw = std::cos(pose.yaw), sin_yaw = std::sin(pose.yaw);
  for (int u = 0; u < width; ++u) {
    const ColumnRay c = column_ray(intrinsics, cos_yaw, sin_yaw, u);
    column_rays_[u] = {c.k, c.dir_x, c.dir_y};
    k[u] = c.k;
  }
  HWY_DYNAMIC_DISPATCH(ClassifyPixels)
  (depth, row_stride, width, height, row_slope_.data(), k, pose.z, params_.z_min, params_.z_max,
   params_.max_range, pixel_ray_.data());
  RaySample* HWY_RESTRICT samples_out = column_.data();
  begin_frame();
  for (int u = 0; u < width; ++u) {
    const std::array<double, 3>& c = column_rays_[u];  // k, dir_x, dir_y
    // The column's pixels that count, and the longest ray among them.
    int samples = 0;
    double longest = 0.0;
    const double* HWY_RESTRICT column_rays = pixel_ray_.data() + u;
    for (int v = 0; v < height; ++v) {
      const double value = column_rays[static_cast<std::size_t>(v) * width];
      if (value == 0.0) continue;
      if (exclude_mask != nullptr && exclude_mask[static_cast<std::size_t>(v) * width + u] != 0) {
        continue;
      }
      const double length = std::abs(value);
      const bool hit = value > 0.0;
      // A vertical surface gives the same depth all down a column: keep one.
      if (samples > 0 && length == samples_out[samples - 1].length &&
          hit == samples_out[samples - 1].hit) {
        continue;
      }
      samples_out[samples].length = length;
      samples_out[samples].hit = hit;
      longest = std::max(longest, length);
      ++samples;
    }
    if (samples == 0) continue;
    double t_enter;
    const int n = detail::traverse_ray(g, log_odds_.stride(), pose.x, pose.y, c[1], c[2], longest,
                                       ray_cells_.data(), ray_exit_.data(), &t_enter);
    if (n == 0) continue;
    // Each pixel's ray is a prefix of the longest one (traverse_ray's
    // contract): its end cell is the first with exit >= L. Misses form the
    // prefix [0, carved); hits are marked as found.
    int carved = 0;
    int end = 0;  // search hint: neighbouring pixels end in nearby cells
    for (int k = 0; k < samples; ++k) {
      const RaySample& s = column_[k];
      if (!(s.length > t_enter)) continue;
      // The first cell with exit >= L (n if none): from the hint, either way.
      while (end < n && ray_exit_[end] < s.length) ++end;
      while (end > 0 && ray_exit_[end - 1] >= s.length) --end;
      if (end >= n) {
        carved = n;
      } else if (s.hit) {
        mark_hit(ray_cells_[end]);
        carved = std::max(carved, end);
      } else {
        carved = std::max(carved, end + 1);
      }
    }
    for (int m = 0; m < carved; ++m) mark_miss(ray_cells_[m]);
  }
  end_frame();
}

void OccupancyMap::inflate(GridView inflated) {
  validate_output("OccupancyMap::inflate", inflated, geometry());
  if (inflated.empty()) return;
  detail::apply_target_from_env();
  const int r = inflation_cells_;
  const bool parallel = geometry().cells() >= kParallelMinCells;
  const int threads = parallel ? std::max(1, omp_get_max_threads()) : 1;
  reserve_inflation_rows(threads);  // allocates if threads grew
  const int columns = static_cast<int>(padded_stride(nx()));
  HWY_DYNAMIC_DISPATCH(InflateImpl)
  (log_odds_.data(), log_odds_.stride(), l_occupied_, aligned_rows() + padded_stride(r),
   inflation_row_stride(), columns, inflated.data(), inflated.stride(), nx(), ny(), r,
   inflation_width_.data(), inflation_row_pointers_.data(),
   inflation_row_stride() - columns - padded_stride(r), threads);
}

}  // namespace spot
#endif  // HWY_ONCE

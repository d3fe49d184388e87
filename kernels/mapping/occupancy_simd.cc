// The occupancy map (include/spot/occupancy.hpp, docs/model.md (M1)–(M3)):
// log-odds updates from depth frames, window shifts, queries, and the
// inflation by the UAV radius.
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
                 std::ptrdiff_t zeros_offset, bool parallel) {
  const int R = radius_cells;
#pragma omp parallel if (parallel)
  {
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
  }
}

// (M2) per pixel of a depth image, rows × width, row v at depth + v·stride:
// out[v·width + u] = +r (a hit at horizontal range r = z·k[u] <= max_range),
// −max_range (counts, no hit: r > max_range or z = +inf), or 0 (does not
// count: z <= 0 or NaN, or the height pose_z − t[v]·z — for z = +inf,
// pose_z − t[v]·zr[u] with zr = max_range / k — outside [z_min, z_max]).
// The same double arithmetic as pixel_ray() (no contraction), so the fast
// integration equals the reference exactly.
void ClassifyPixels(const float* HWY_RESTRICT depth, std::ptrdiff_t stride, int width, int rows,
                    const double* HWY_RESTRICT t, const double* HWY_RESTRICT k,
                    const double* HWY_RESTRICT zr, double pose_z, double z_min, double z_max,
                    double max_range, double* HWY_RESTRICT out) {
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
      const auto z_eval = hn::IfThenElse(hn::Eq(z, inf), hn::LoadU(dd, zr + u), z);
      const auto height = hn::Sub(vz, hn::Mul(vt, z_eval));
      const auto counts = hn::And(hn::Gt(z, zero), hn::And(hn::Ge(height, lo), hn::Le(height, hi)));
      const auto r = hn::Mul(z, hn::LoadU(dd, k + u));
      const auto value = hn::IfThenElse(hn::Le(r, range), r, no_hit);
      hn::StoreU(hn::IfThenElseZero(counts, value), dd, o + u);
    }
    for (; u < width; ++u) {
      const double z = row[u];
      const double height =
          pose_z - t[v] * (z == std::numeric_limits<double>::infinity() ? zr[u] : z);
      const bool counts = z > 0.0 && height >= z_min && height <= z_max;
      const double r = z * k[u];
      o[u] = counts ? (r <= max_range ? r : -max_range) : 0.0;
    }
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace spot
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>

#include "kernels/common/dispatch_internal.hpp"
#include "kernels/mapping/ray_traversal.hpp"
#include "spot/error.hpp"
#include "spot/occupancy.hpp"

namespace spot {

HWY_EXPORT(InflateImpl);
HWY_EXPORT(ClassifyPixels);

namespace {

// Maps smaller than this inflate on one thread (an OpenMP region costs ~3 µs).
constexpr std::int64_t kParallelMinCells = 16384;
constexpr double kInf = std::numeric_limits<double>::infinity();

[[noreturn]] void fail(const char* owner, const char* field, const char* rule, double value) {
  std::ostringstream os;
  os << owner << "." << field << ": " << rule << " (got " << value << ")";
  throw InvalidArgument(os.str());
}

double logit(double p) { return std::log(p / (1.0 - p)); }

// R² of (M3) in cells², and R = floor(sqrt(R²)) capped at the grid's larger
// side (offsets beyond it cannot reach an occupied cell). R² is capped at
// (2·kMaxGridSide)², which already covers every offset within a grid.
std::int64_t inflation_r2(const OccupancyParams& p, double res) {
  const double r = p.inflation_radius / res;
  const double cap = 4.0 * kMaxGridSide * kMaxGridSide;
  return static_cast<std::int64_t>(std::floor(std::min(r * r * (1.0 + 1e-9), cap)));
}
int inflation_cells(std::int64_t r2, const GridGeometry& g) {
  auto r = static_cast<std::int64_t>(std::floor(std::sqrt(static_cast<double>(r2))));
  while (r * r > r2) --r;
  while ((r + 1) * (r + 1) <= r2) ++r;
  return static_cast<int>(std::min<std::int64_t>(r, std::max(g.nx, g.ny)));
}

// One image column's horizontal ray: x_n, k = sqrt(1 + x_n²) and the unit
// direction (f + x_n·s)/k with f = (cos yaw, sin yaw), s = (sin yaw, −cos yaw)
// (M2). Shared by both integrations.
struct ColumnRay {
  double k = 1.0, dir_x = 0.0, dir_y = 0.0;
};
ColumnRay column_ray(const DepthIntrinsics& in, double cos_yaw, double sin_yaw, int u) {
  const double xn = (u + 0.5 - in.cx) / in.fx;
  const double fx = cos_yaw, fy = sin_yaw;
  const double sx = fy, sy = -fx;
  ColumnRay c;
  c.k = std::sqrt(1.0 + xn * xn);
  c.dir_x = (fx + xn * sx) / c.k;
  c.dir_y = (fy + xn * sy) / c.k;
  return c;
}

// The height band and range of (M2), copied out of the params (locals the
// compiler can keep in registers across the stores of the pixel loop).
struct Band {
  double z_min, z_max, max_range;
};

// The pixel's ray length L and whether it ends in a hit (M2); false when the
// pixel does not count (invalid depth or outside the height band).
inline bool pixel_ray(float depth, double t, double k, double pose_z, const Band& band,
                      double* length, bool* hit) {
  const double z = depth;
  if (!(z > 0.0)) return false;  // 0, negative, NaN: no information
  if (z == kInf) {
    const double height = pose_z - t * (band.max_range / k);
    if (!(height >= band.z_min && height <= band.z_max)) return false;
    *length = band.max_range;
    *hit = false;
    return true;
  }
  const double height = pose_z - t * z;
  if (!(height >= band.z_min && height <= band.z_max)) return false;
  const double r = z * k;
  *hit = r <= band.max_range;
  *length = *hit ? r : band.max_range;
  return true;
}

// t = (v + ½ − c_y) / f_y of each image row.
void row_slopes(const DepthIntrinsics& in, std::vector<double>& t) {
  if (t.size() < static_cast<std::size_t>(in.height)) t.resize(in.height);
  for (int v = 0; v < in.height; ++v) t[v] = (v + 0.5 - in.cy) / in.fy;
}

void validate_frame(const char* function, const float* depth, int row_stride,
                    const DepthIntrinsics& intrinsics, const CameraPose3D& pose) {
  intrinsics.validate();
  if (depth == nullptr) fail(function, "depth", "must not be null", 0.0);
  if (row_stride < intrinsics.width) {
    fail(function, "row_stride", "must be >= intrinsics.width", row_stride);
  }
  detail::require_finite("CameraPose3D", "x", pose.x);
  detail::require_finite("CameraPose3D", "y", pose.y);
  detail::require_finite("CameraPose3D", "z", pose.z);
  detail::require_finite("CameraPose3D", "yaw", pose.yaw);
}

void validate_output(const char* function, GridView out, const GridGeometry& g) {
  if (out.nx() != g.nx) fail(function, "out", "nx must equal the map's nx", out.nx());
  if (out.ny() != g.ny) fail(function, "out", "ny must equal the map's ny", out.ny());
  if (out.empty()) return;
  if (out.data() == nullptr) fail(function, "out", "data must not be null", 0.0);
  if (out.stride() < out.nx()) fail(function, "out", "stride must be >= nx", out.stride());
}

}  // namespace

void OccupancyParams::validate() const {
  constexpr double kP = 1e-6;
  if (!(std::isfinite(p_hit) && p_hit > 0.5 && p_hit <= 1.0 - kP)) {
    fail("OccupancyParams", "p_hit", "must be finite and in (0.5, 0.999999]", p_hit);
  }
  if (!(std::isfinite(p_miss) && p_miss >= kP && p_miss < 0.5)) {
    fail("OccupancyParams", "p_miss", "must be finite and in [1e-06, 0.5)", p_miss);
  }
  if (!(std::isfinite(p_min) && p_min >= kP && p_min < 0.5)) {
    fail("OccupancyParams", "p_min", "must be finite and in [1e-06, 0.5)", p_min);
  }
  if (!(std::isfinite(p_max) && p_max > 0.5 && p_max <= 1.0 - kP)) {
    fail("OccupancyParams", "p_max", "must be finite and in (0.5, 0.999999]", p_max);
  }
  if (!(std::isfinite(p_occupied) && p_occupied >= 0.5 && p_occupied < p_max)) {
    fail("OccupancyParams", "p_occupied", "must be finite and in [0.5, p_max)", p_occupied);
  }
  detail::require_finite("OccupancyParams", "z_min", z_min);
  if (!(std::isfinite(z_max) && z_max >= z_min)) {
    fail("OccupancyParams", "z_max", "must be finite and >= z_min", z_max);
  }
  detail::require_range("OccupancyParams", "inflation_radius", inflation_radius, 0.0, 100.0);
  if (!(std::isfinite(max_range) && max_range > 0.0 && max_range <= kMaxCameraRange)) {
    fail("OccupancyParams", "max_range", "must be finite and in (0, 1e+06]", max_range);
  }
}

OccupancyMap::OccupancyMap(const GridGeometry& geometry, const OccupancyParams& params)
    : params_(params) {
  geometry.validate();
  params.validate();
  l_hit_ = static_cast<float>(logit(params.p_hit));
  l_miss_ = static_cast<float>(logit(params.p_miss));
  l_min_ = static_cast<float>(logit(params.p_min));
  l_max_ = static_cast<float>(logit(params.p_max));
  l_occupied_ = static_cast<float>(logit(params.p_occupied));
  log_odds_.reshape(geometry, kUnknownLogOdds);
  // Frame states use the log-odds grid's layout (cell j·stride + i).
  const auto cells = static_cast<std::size_t>(log_odds_.stride()) * geometry.ny;
  state_.assign(cells, kUntouched);
  touched_.reserve(static_cast<std::size_t>(geometry.cells()));
  const auto ray_capacity = static_cast<std::size_t>(geometry.nx) + geometry.ny + 1;
  ray_cells_.resize(ray_capacity);
  ray_exit_.resize(ray_capacity);
  // Inflation scratch: margins of R (rounded up to 16) on both sides, set to
  // R + 1 once; the sweeps only write the interior.
  const std::int64_t r2 = inflation_r2(params, geometry.resolution);
  inflation_cells_ = inflation_cells(r2, geometry);
  const int r = inflation_cells_;
  inflation_width_.resize(2 * static_cast<std::size_t>(r) + 1);
  for (int di = -r; di <= r; ++di) {
    const std::int64_t rest = r2 - static_cast<std::int64_t>(di) * di;
    auto w = static_cast<std::int64_t>(std::floor(std::sqrt(static_cast<double>(rest))));
    while (w * w > rest) --w;
    while ((w + 1) * (w + 1) <= rest) ++w;
    inflation_width_[di + r] = static_cast<float>(std::min<std::int64_t>(w, r));
  }
  reserve_inflation_rows(omp_get_max_threads());
}

void OccupancyMap::shift(WindowShift s) { log_odds_.shift(s, kUnknownLogOdds); }

WindowShift OccupancyMap::recentre(double x, double y, int hysteresis_cells) {
  detail::require_finite("OccupancyMap::recentre", "x", x);
  detail::require_finite("OccupancyMap::recentre", "y", y);
  const WindowShift s = window_shift_to_centre(geometry(), x, y, hysteresis_cells);
  shift(s);
  return s;
}

void OccupancyMap::begin_frame() { touched_.clear(); }

inline void OccupancyMap::mark_miss(int cell) {
  if (state_[cell] == kUntouched) {
    state_[cell] = kMissed;
    touched_.push_back(cell);
  }
}

inline void OccupancyMap::mark_hit(int cell) {
  if (state_[cell] == kUntouched) touched_.push_back(cell);
  state_[cell] = kHit;
}

// (M1): l ← clamp((unknown ? 0 : l) + (hit ? l_hit : l_miss), l_min, l_max),
// once per touched cell; the cell's state goes back to untouched.
void OccupancyMap::end_frame() {
  float* const cells = log_odds_.data();
  for (const std::int32_t c : touched_) {
    float& l = cells[c];
    const float base = l == kUnknownLogOdds ? 0.0f : l;
    const float step = state_[c] == kHit ? l_hit_ : l_miss_;
    l = std::clamp(base + step, l_min_, l_max_);
    state_[c] = kUntouched;
  }
  touched_.clear();
}

void OccupancyMap::integrate_depth_reference(const float* depth, int row_stride,
                                             const DepthIntrinsics& intrinsics,
                                             const CameraPose3D& pose,
                                             const std::uint8_t* exclude_mask) {
  validate_frame("OccupancyMap::integrate_depth_reference", depth, row_stride, intrinsics, pose);
  const GridGeometry& g = log_odds_.geometry();
  if (g.nx == 0 || g.ny == 0) return;
  const Band band{params_.z_min, params_.z_max, params_.max_range};
  begin_frame();
  for (int v = 0; v < intrinsics.height; ++v) {
    const double t = (v + 0.5 - intrinsics.cy) / intrinsics.fy;
    for (int u = 0; u < intrinsics.width; ++u) {
      const std::size_t pixel = static_cast<std::size_t>(v) * intrinsics.width + u;
      if (exclude_mask != nullptr && exclude_mask[pixel] != 0) continue;
      const ColumnRay c = column_ray(intrinsics, std::cos(pose.yaw), std::sin(pose.yaw), u);
      double length;
      bool hit;
      if (!pixel_ray(depth[static_cast<std::size_t>(v) * row_stride + u], t, c.k, pose.z, band,
                     &length, &hit)) {
        continue;
      }
      double t_enter;
      const int n = detail::traverse_ray(g, log_odds_.stride(), pose.x, pose.y, c.dir_x, c.dir_y,
                                         length, ray_cells_.data(), ray_exit_.data(), &t_enter);
      if (n == 0) continue;
      for (int m = 0; m + 1 < n; ++m) mark_miss(ray_cells_[m]);
      if (hit && ray_exit_[n - 1] >= length) {
        mark_hit(ray_cells_[n - 1]);
      } else {
        mark_miss(ray_cells_[n - 1]);
      }
    }
  }
  end_frame();
}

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
  if (column_k_.size() < 2 * static_cast<std::size_t>(width)) column_k_.resize(2 * width);
  if (column_rays_.size() < static_cast<std::size_t>(width)) column_rays_.resize(width);
  row_slopes(intrinsics, row_slope_);
  double* k = column_k_.data();
  double* zr = k + width;
  const double cos_yaw = std::cos(pose.yaw), sin_yaw = std::sin(pose.yaw);
  for (int u = 0; u < width; ++u) {
    const ColumnRay c = column_ray(intrinsics, cos_yaw, sin_yaw, u);
    column_rays_[u] = {c.k, c.dir_x, c.dir_y};
    k[u] = c.k;
    zr[u] = params_.max_range / k[u];
  }
  HWY_DYNAMIC_DISPATCH(ClassifyPixels)
  (depth, row_stride, width, height, row_slope_.data(), k, zr, pose.z, params_.z_min, params_.z_max,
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

bool OccupancyMap::is_unknown(int i, int j) const {
  return !geometry().contains(i, j) || log_odds_(i, j) == kUnknownLogOdds;
}

bool OccupancyMap::is_occupied(int i, int j) const {
  return geometry().contains(i, j) && log_odds_(i, j) > l_occupied_;
}

double OccupancyMap::occupancy_probability(int i, int j) const {
  if (is_unknown(i, j)) return 0.5;
  return 1.0 / (1.0 + std::exp(-static_cast<double>(log_odds_(i, j))));
}

void OccupancyMap::occupied_mask(GridView out) const {
  validate_output("OccupancyMap::occupied_mask", out, geometry());
  // Row by row with restrict pointers, so that the compiler vectorises it
  // (cell by cell through is_occupied it was much slower: docs/performance.md,
  // "History").
  const float threshold = l_occupied_;
  // Bandwidth-bound: both threads' memory bandwidth for a large grid.
#pragma omp parallel for schedule(static) if (geometry().cells() >= kParallelMinCells)
  for (int j = 0; j < out.ny(); ++j) {
    const float* __restrict l = log_odds_.row(j);
    float* __restrict o = out.row(j);
    for (int i = 0; i < out.nx(); ++i) o[i] = l[i] > threshold ? 1.0f : 0.0f;
  }
}

void OccupancyMap::unknown_mask(GridView out) const {
  validate_output("OccupancyMap::unknown_mask", out, geometry());
  for (int j = 0; j < out.ny(); ++j) {
    for (int i = 0; i < out.nx(); ++i) out(i, j) = is_unknown(i, j) ? 1.0f : 0.0f;
  }
}

void OccupancyMap::inflate_reference(GridView inflated) const {
  validate_output("OccupancyMap::inflate_reference", inflated, geometry());
  const std::int64_t r2 = inflation_r2(params_, geometry().resolution);
  const int r = inflation_cells_;
  for (int j = 0; j < inflated.ny(); ++j) {
    for (int i = 0; i < inflated.nx(); ++i) {
      bool any = false;
      for (int dj = -r; dj <= r && !any; ++dj) {
        for (int di = -r; di <= r && !any; ++di) {
          if (static_cast<std::int64_t>(di) * di + static_cast<std::int64_t>(dj) * dj > r2) {
            continue;
          }
          any = is_occupied(i + di, j + dj);
        }
      }
      inflated(i, j) = any ? 1.0f : 0.0f;
    }
  }
}

// Per thread: the row buffer (margins, interior) and a zero row.
std::ptrdiff_t OccupancyMap::inflation_row_stride() const {
  return 2 * padded_stride(inflation_cells_) + 2 * padded_stride(nx());
}

// One row buffer per thread, each starting on a cache line (16 floats of
// slack): margins and interior set to R + 1 (the margins keep that value,
// the kernel writes the interior only), then a row of zeros. Also the
// per-thread row pointers. The layout depends on where the vector's storage
// starts, so a copied map lays it out again.
void OccupancyMap::reserve_inflation_rows(int threads) {
  const std::ptrdiff_t rs = inflation_row_stride();
  const auto need = static_cast<std::size_t>(rs) * threads + 16;
  const bool grow = inflation_rows_.size() < need;
  if (grow) inflation_rows_.resize(need);
  float* base = aligned_rows();
  if (grow || base != inflation_rows_base_) {
    std::fill(inflation_rows_.begin(), inflation_rows_.end(),
              static_cast<float>(inflation_cells_ + 1));
    const auto capacity =
        rs > 0 ? static_cast<std::ptrdiff_t>((inflation_rows_.size() - 16) / rs) : 0;
    const std::ptrdiff_t columns = padded_stride(nx());
    for (std::ptrdiff_t t = 0; t < capacity; ++t) {
      std::fill_n(base + t * rs + rs - columns, columns, 0.0f);
    }
    inflation_rows_base_ = base;
  }
  const auto pointers = static_cast<std::size_t>(2 * inflation_cells_ + 1) * threads;
  if (inflation_row_pointers_.size() < pointers) inflation_row_pointers_.resize(pointers);
}

float* OccupancyMap::aligned_rows() {
  const auto a = reinterpret_cast<std::uintptr_t>(inflation_rows_.data());
  return inflation_rows_.data() + ((64 - a % 64) % 64) / sizeof(float);
}

void OccupancyMap::inflate(GridView inflated) {
  validate_output("OccupancyMap::inflate", inflated, geometry());
  if (inflated.empty()) return;
  detail::apply_target_from_env();
  const int r = inflation_cells_;
  const bool parallel = geometry().cells() >= kParallelMinCells;
  reserve_inflation_rows(parallel ? omp_get_max_threads() : 1);  // allocates if threads grew
  const int columns = static_cast<int>(padded_stride(nx()));
  HWY_DYNAMIC_DISPATCH(InflateImpl)
  (log_odds_.data(), log_odds_.stride(), l_occupied_, aligned_rows() + padded_stride(r),
   inflation_row_stride(), columns, inflated.data(), inflated.stride(), nx(), ny(), r,
   inflation_width_.data(), inflation_row_pointers_.data(),
   inflation_row_stride() - columns - padded_stride(r), parallel);
}

}  // namespace spot
#endif  // HWY_ONCE

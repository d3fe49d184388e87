// Euclidean distance transforms (include/spot/distance_field.hpp,
// docs/model.md (D1), (D2)): the public entry — validation (each failure
// naming its field), the workspace — and the call into the fast kernel
// (distance_transform_simd.cc, where the maths and the schedules are stated);
// the double-precision Felzenszwalb–Huttenlocher reference is
// distance_transform_reference.cc.
#include <omp.h>

#include <cstddef>

#include "kernels/mapping/distance_transform_internal.hpp"
#include "spot/distance_field.hpp"
#include "spot/error.hpp"

namespace spot {

namespace {

using detail::fail;

template <typename T>
void validate_view(const char* function, const char* name, const BasicGridView<T>& view) {
  view.geometry().validate();
  if (view.empty()) return;
  if (view.data() == nullptr) fail(function, name, "data must not be null", 0.0);
  if (view.stride() < view.nx()) fail(function, name, "stride must be >= nx", view.stride());
}

}  // namespace

void detail::validate_distance_pair(const char* function, ConstGridView occupied,
                                    GridView distance) {
  validate_view(function, "occupied", occupied);
  validate_view(function, "distance", distance);
  if (distance.nx() != occupied.nx()) {
    fail(function, "distance", "nx must equal occupied.nx", distance.nx());
  }
  if (distance.ny() != occupied.ny()) {
    fail(function, "distance", "ny must equal occupied.ny", distance.ny());
  }
  if (distance.resolution() != occupied.resolution()) {
    fail(function, "distance", "resolution must equal occupied.resolution", distance.resolution());
  }
}

DistanceTransformWorkspace::DistanceTransformWorkspace(int max_nx, int max_ny, int threads) {
  reserve(max_nx, max_ny, threads);
}

void DistanceTransformWorkspace::reserve(int nx, int ny, int threads) {
  detail::require_range("DistanceTransformWorkspace", "nx", nx, 0, kMaxGridSide);
  detail::require_range("DistanceTransformWorkspace", "ny", ny, 0, kMaxGridSide);
  detail::require_range("DistanceTransformWorkspace", "threads", threads, 0, 4096);
  if (threads == 0) threads = omp_get_max_threads();
  // Every buffer has 64 bytes of slack for detail::align64.
  const auto need_columns = static_cast<std::size_t>(2 * padded_stride(nx)) * ny + 16;
  if (column_distance_.size() < need_columns) column_distance_.resize(need_columns);
  const detail::DistanceTransformLayout layout = detail::distance_transform_layout(nx, ny);
  const auto per = [threads](std::ptrdiff_t stride) {
    return static_cast<std::size_t>(stride) * threads + 16;
  };
  if (bits_.size() < per(layout.bits_stride)) bits_.resize(per(layout.bits_stride));
  if (envelope_.size() < per(layout.envelope_stride)) envelope_.resize(per(layout.envelope_stride));
  if (scratch_.size() < per(layout.scratch_stride)) scratch_.resize(per(layout.scratch_stride));
}

void distance_transform(ConstGridView occupied, GridView distance,
                        DistanceTransformWorkspace& workspace) {
  detail::validate_distance_pair("distance_transform", occupied, distance);
  if (occupied.empty()) return;
  detail::distance_transform_fast(occupied, distance, workspace, false);
}

void signed_distance_transform(ConstGridView occupied, GridView distance,
                               DistanceTransformWorkspace& workspace) {
  detail::validate_distance_pair("signed_distance_transform", occupied, distance);
  if (occupied.empty()) return;
  detail::distance_transform_fast(occupied, distance, workspace, true);
}

}  // namespace spot

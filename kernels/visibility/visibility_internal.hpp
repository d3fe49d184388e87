// Internal to kernels/visibility/visibility*.cc: the input checks shared by
// the public entries (visibility.cc) and the reference
// (visibility_reference.cc), and the fast row classifier
// (visibility_simd.cc, dispatched per SIMD target).
#pragma once

#include <cstdint>

#include "kernels/visibility/visibility_sector.hpp"
#include "spot/visibility.hpp"

namespace spot::visibility_detail {

// Throws InvalidArgument naming the field (prefixed with `function`): fov
// valid, camera finite, 1 <= ranges.size() <= kMaxAzimuthBins with bins of at
// least kMinAzimuthBinWidth and every range >= 0 or +inf, `view` (named
// `view_name`) with a valid geometry, data and stride >= nx unless empty.
void validate_all(const char* function, const char* view_name, GridView view,
                  const CameraPose2D& camera, const FovParams& fov, AzimuthReturns ranges);

// Classifies the sector columns of row j: sets visible cells of `row` (if not
// null) to `value`, or writes their bits (if not null; bit k <-> column
// i0 + k, room for (count + 63) / 64 words). Returns the first column i0;
// the number of columns in `count` (<= 0: none). SIMD on the best target when
// the bins are at least 1e-4 rad wide, the scalar row walk otherwise.
int classify_row(const visibility_internal::Sector& s, int j, float* row, float value,
                 uint64_t* bits, int& count);

}  // namespace spot::visibility_detail

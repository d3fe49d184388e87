// NumPy .npy files (format version 1.0/2.0) for 2-D float grids, so that
// kernel inputs and outputs can be checked outside the library
// (`spot kernels …`). Little-endian float32 or float64, C order.
#pragma once

#include <string>
#include <vector>

#include "spot/grid.hpp"

namespace spot::tools {

// Reads a 2-D array of shape (ny, nx) (rows = y) into `out` with the given
// origin and resolution. float64 input is converted to float32. Throws
// spot::InvalidArgument "<path>: <reason>" for a missing file, a header it
// cannot parse, another dtype or rank, Fortran order, truncation, or
// non-finite values or float64 values beyond float32's range.
Grid read_npy_grid(const std::string& path, double origin_x, double origin_y, double resolution);

// Writes `grid` as float32 of shape (ny, nx). Throws std::runtime_error
// naming the path when it cannot be written.
void write_npy(const std::string& path, ConstGridView grid);

}  // namespace spot::tools

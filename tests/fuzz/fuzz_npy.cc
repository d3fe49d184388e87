// libFuzzer target: the .npy reader (tools/common/npy.cc, read_npy_grid),
// through a per-process temporary file. Input: the file's bytes. Contract:
// a grid of the header's shape with finite values, or spot::InvalidArgument
// naming the file; never another exception, a crash or an allocation the
// file's size does not justify (libFuzzer's -rss_limit_mb / -malloc_limit_mb).
#include <cmath>
#include <cstdint>
#include <string>

#include "spot/error.hpp"
#include "tests/fuzz/fuzz_common.hpp"
#include "tools/common/npy.hpp"

namespace spot::fuzz {

int npy_one_input(const std::uint8_t* data, std::size_t size) {
  static TempFile file(".npy");
  const std::string& path = file.write(data, size);
  Grid g;
  try {
    g = tools::read_npy_grid(path, -1.0, 2.0, 0.1);
  } catch (const InvalidArgument& e) {
    check(std::string(e.what()).rfind(path + ": ", 0) == 0, "message names the file");
    return 0;
  }
  check(g.nx() >= 1 && g.ny() >= 1, "non-empty grid");
  // Every value came from the file: at least 4 bytes each.
  check(static_cast<double>(g.nx()) * g.ny() * 4.0 <= static_cast<double>(size),
        "shape fits the file");
  for (int j = 0; j < g.ny(); ++j)
    for (int i = 0; i < g.nx(); ++i) check(std::isfinite(g(i, j)), "finite values");
  check(g.geometry().origin_x == -1.0 && g.geometry().resolution == 0.1, "geometry as given");
  return 0;
}

}  // namespace spot::fuzz

#ifndef SPOT_FUZZ_NO_MAIN
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return spot::fuzz::npy_one_input(data, size);
}
#endif

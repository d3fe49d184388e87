// .npy reading and writing for 2-D float grids (tools/common/npy.hpp).
#include "tools/common/npy.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <cctype>
#include <stdexcept>

#include "spot/error.hpp"
#include "tools/common/atomic_file.hpp"

namespace spot::tools {
namespace {
[[noreturn]] void bad(const std::string& path, const std::string& why) {
  throw InvalidArgument(path + ": " + why);
}
}  // namespace

Grid read_npy_grid(const std::string& path, double origin_x, double origin_y, double resolution) {
  std::ifstream in(path, std::ios::binary);
  if (!in) bad(path, "cannot open (missing or unreadable)");
  char magic[8];
  if (!in.read(magic, 8) || std::memcmp(magic, "\x93NUMPY", 6) != 0) bad(path, "not a .npy file");
  const int major = static_cast<unsigned char>(magic[6]);
  std::uint32_t header_len = 0;
  if (major == 1) {
    unsigned char b[2];
    if (!in.read(reinterpret_cast<char*>(b), 2)) bad(path, "truncated header");
    header_len = b[0] | (b[1] << 8);
  } else if (major == 2 || major == 3) {
    unsigned char b[4];
    if (!in.read(reinterpret_cast<char*>(b), 4)) bad(path, "truncated header");
    header_len = b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<std::uint32_t>(b[3]) << 24);
  } else {
    bad(path, "unsupported .npy version " + std::to_string(major));
  }
  if (header_len > 65536) bad(path, "header too long");
  std::string header(header_len, '\0');
  if (!in.read(header.data(), header_len)) bad(path, "truncated header");
  // The header is a Python dict literal; find the three keys by hand.
  auto value_after = [&](const char* key) -> std::string {
    const std::size_t k = header.find(key);
    if (k == std::string::npos) bad(path, std::string("header has no ") + key);
    const std::size_t colon = header.find(':', k);
    if (colon == std::string::npos) bad(path, std::string("header: no value for ") + key);
    return header.substr(colon + 1);
  };
  std::string descr = value_after("'descr'");
  const std::size_t q0 = descr.find('\''), q1 = descr.find('\'', q0 + 1);
  if (q0 == std::string::npos || q1 == std::string::npos)
    bad(path, "header: 'descr' is not a string");
  descr = descr.substr(q0 + 1, q1 - q0 - 1);
  int item = 0;
  if (descr == "<f4" || descr == "=f4")
    item = 4;
  else if (descr == "<f8" || descr == "=f8")
    item = 8;
  else
    bad(path, "dtype '" + descr + "' unsupported (need little-endian float32 or float64)");
  const std::string order = value_after("'fortran_order'");
  if (order.find_first_not_of(" ") != order.find("False")) {
    bad(path, "Fortran order unsupported (save with np.ascontiguousarray)");
  }
  const std::string shape = value_after("'shape'");
  long dims[3] = {0, 0, 0};
  int rank = 0;
  {
    const std::size_t open = shape.find('('), close = shape.find(')');
    if (open == std::string::npos || close == std::string::npos || close < open)
      bad(path, "header: bad 'shape'");
    std::string inner = shape.substr(open + 1, close - open - 1);
    std::size_t pos = 0;
    while (pos < inner.size()) {
      while (pos < inner.size() && (inner[pos] == ' ' || inner[pos] == ',')) ++pos;
      if (pos >= inner.size()) break;
      std::size_t end = pos;
      while (end < inner.size() && std::isdigit(static_cast<unsigned char>(inner[end]))) ++end;
      if (end == pos || rank >= 3) bad(path, "shape must be 2-D (ny, nx)");
      dims[rank++] = std::stol(inner.substr(pos, end - pos));
      pos = end;
    }
  }
  if (rank != 2) bad(path, "shape must be 2-D (ny, nx)");
  const long ny = dims[0], nx = dims[1];
  if (nx < 1 || ny < 1 || nx > kMaxGridSide || ny > kMaxGridSide) {
    bad(path, "shape (" + std::to_string(ny) + ", " + std::to_string(nx) + ") outside [1, " +
                  std::to_string(kMaxGridSide) + "] per side");
  }
  GridGeometry g;
  g.origin_x = origin_x;
  g.origin_y = origin_y;
  g.resolution = resolution;
  g.nx = static_cast<int>(nx);
  g.ny = static_cast<int>(ny);
  g.validate();
  Grid grid(g);
  std::vector<char> row(static_cast<std::size_t>(nx) * item);
  for (long j = 0; j < ny; ++j) {
    if (!in.read(row.data(), static_cast<std::streamsize>(row.size()))) bad(path, "truncated data");
    for (long i = 0; i < nx; ++i) {
      double v;
      if (item == 4) {
        float f;
        std::memcpy(&f, row.data() + i * 4, 4);
        v = f;
      } else {
        std::memcpy(&v, row.data() + i * 8, 8);
      }
      if (!std::isfinite(v)) {
        bad(path, "non-finite value at row " + std::to_string(j) + ", column " + std::to_string(i));
      }
      // A float64 beyond float's range would become ±inf in the grid.
      if (std::fabs(v) > std::numeric_limits<float>::max()) {
        bad(path, "value out of float32 range at row " + std::to_string(j) + ", column " +
                      std::to_string(i));
      }
      grid(static_cast<int>(i), static_cast<int>(j)) = static_cast<float>(v);
    }
  }
  return grid;
}

void write_npy(const std::string& path, ConstGridView grid) {
  AtomicFile file(path, std::ios::binary);  // temporary file + rename
  std::ofstream& out = file.stream();
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" +
                       std::to_string(grid.ny()) + ", " + std::to_string(grid.nx()) + "), }";
  const std::size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header.push_back('\n');
  const std::uint16_t len = static_cast<std::uint16_t>(header.size());
  out.write("\x93NUMPY\x01\x00", 8);
  const char lb[2] = {static_cast<char>(len & 0xff), static_cast<char>(len >> 8)};
  out.write(lb, 2);
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  for (int j = 0; j < grid.ny(); ++j) {
    out.write(reinterpret_cast<const char*>(grid.row(j)),
              static_cast<std::streamsize>(grid.nx() * 4));
  }
  file.commit();
}

}  // namespace spot::tools

// Shared helpers for spot_bench: benchmark names as SPEC 7 spells them.
#pragma once

#include <cstdio>
#include <string>

namespace spot::bench {

// "BM_<kernel>/<impl>/<size>[/threads:N]" (threads <= 0: no suffix). Built
// with snprintf: GCC 12 -O3 raises a false -Werror=restrict on std::string
// concatenation here.
inline std::string name(const char* kernel, const char* impl, const char* size, int threads = 0) {
  char buf[256];
  if (threads > 0) {
    std::snprintf(buf, sizeof buf, "BM_%s/%s/%s/threads:%d", kernel, impl, size, threads);
  } else {
    std::snprintf(buf, sizeof buf, "BM_%s/%s/%s", kernel, impl, size);
  }
  return buf;
}

inline std::string name(const char* kernel, const char* impl, int size, int threads = 0) {
  return name(kernel, impl, std::to_string(size).c_str(), threads);
}

}  // namespace spot::bench

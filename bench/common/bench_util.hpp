// Shared helpers for spot_bench: benchmark names as SPEC 7 spells them, and
// quantiles of per-call wall times.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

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

// The q-quantile (nearest rank: the ceil(q·count)-th smallest) of the first
// `count` entries of `values`, which it reorders; 0 when count is 0. q = 0.5
// gives the lower median, entry (count − 1)/2 in sorted order.
inline double quantile(std::vector<double>& values, std::size_t count, double q) {
  count = std::min(count, values.size());
  if (count == 0) return 0.0;
  const auto rank = static_cast<std::size_t>(std::clamp(
      std::ceil(q * static_cast<double>(count)) - 1.0, 0.0, static_cast<double>(count - 1)));
  const auto first = values.begin(), nth = first + static_cast<std::ptrdiff_t>(rank);
  std::nth_element(first, nth, first + static_cast<std::ptrdiff_t>(count));
  return *nth;
}

}  // namespace spot::bench

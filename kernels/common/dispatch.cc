// Runtime SIMD target selection (include/spot/dispatch.hpp) on top of
// Highway's dynamic dispatch, plus the OpenMP thread count.
#include "spot/dispatch.hpp"

#include <omp.h>

#include <cstdint>
#include <cstdlib>
#include <mutex>

#include "hwy/targets.h"
#include "kernels/common/dispatch_internal.hpp"
#include "spot/error.hpp"

namespace spot {
namespace {

const char* target_name(int64_t bit) {
  switch (bit) {
    case HWY_EMU128:
      return "scalar";
    case HWY_SCALAR:
      return "scalar";
    case HWY_SSSE3:
      return "ssse3";
    case HWY_SSE4:
      return "sse4";
    case HWY_AVX2:
      return "avx2";
    case HWY_AVX3:
      return "avx512";
    case HWY_AVX3_DL:
      return "avx512_dl";
    case HWY_NEON:
      return "neon";
    case HWY_SVE:
      return "sve";
    case HWY_SVE2:
      return "sve2";
    case HWY_SVE_256:
      return "sve_256";
    case HWY_SVE2_128:
      return "sve2_128";
    default:
      return hwy::TargetName(bit);
  }
}

// Targets compiled into this build that the CPU can run, regardless of any
// pin currently in force (best first: lower bits are better on x86).
std::vector<int64_t> runnable_targets() {
  hwy::SetSupportedTargetsForTest(0);  // clear any pin to see the real CPU
  return hwy::SupportedAndGeneratedTargets();
}

int64_t g_pinned = 0;  // 0: best
std::mutex g_mutex;

void pin(int64_t bit) {
  hwy::SetSupportedTargetsForTest(bit);
  hwy::GetChosenTarget().Update(hwy::SupportedTargets());
  g_pinned = bit;
}

}  // namespace

std::vector<std::string> available_targets() {
  std::lock_guard<std::mutex> lock(g_mutex);
  std::vector<std::string> names;
  for (int64_t bit : runnable_targets()) names.emplace_back(target_name(bit));
  // runnable_targets() cleared the mock: restore the pin.
  pin(g_pinned);
  return names;
}

static void set_target_unchecked_env(const std::string& name) {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (name == "best" || name.empty()) {
    pin(0);
    return;
  }
  std::string known;
  for (int64_t bit : runnable_targets()) {
    if (name == target_name(bit)) {
      pin(bit);
      return;
    }
    known += std::string(known.empty() ? "" : "|") + target_name(bit);
  }
  pin(g_pinned);
  throw InvalidArgument("SPOT_TARGET: unknown or unsupported target '" + name +
                        "' (this CPU and build: best|" + known + ")");
}

void set_target(const std::string& name) {
  detail::apply_target_from_env();  // so a later first kernel call cannot override
  set_target_unchecked_env(name);
}

std::string current_target() {
  detail::apply_target_from_env();
  std::lock_guard<std::mutex> lock(g_mutex);
  const int64_t supported = hwy::SupportedTargets() & HWY_TARGETS;
  const int64_t best = supported & -supported;  // lowest set bit = best on x86
  return target_name(best);
}

void set_num_threads(int threads) {
  if (threads < 1 || threads > 1024) {
    throw InvalidArgument("set_num_threads: threads must be in [1, 1024] (got " +
                          std::to_string(threads) + ")");
  }
  omp_set_num_threads(threads);
}

int num_threads() { return omp_get_max_threads(); }

namespace detail {
void apply_target_from_env() {
  static std::once_flag once;
  std::call_once(once, [] {
    const char* env = std::getenv("SPOT_TARGET");
    if (env == nullptr || *env == '\0') return;
    set_target_unchecked_env(env);
  });
}
}  // namespace detail

}  // namespace spot

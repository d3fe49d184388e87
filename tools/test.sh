#!/usr/bin/env bash
# Sets everything up and runs all tests: installs the dependencies (Debian
# packages), builds the `release` preset and runs CTest, then does the same
# under AddressSanitizer + UndefinedBehaviorSanitizer (`asan` preset), then
# the bounded libFuzzer runs (`fuzz` preset: the fuzz targets only, ctest
# label fuzz, a fixed seed and number of inputs per target) and ThreadSanitizer (`tsan`
# preset: the parallel kernels' and the planner's tests and a one-trial
# `spot eval`, ctest label tsan) only when asked: `tools/test.sh tsan` (not
# in CI: it adds a third full library build; it passes clean,
# docs/testing.md "ThreadSanitizer").
# docs/testing.md has each preset's time.
#   tools/test.sh           release + asan + fuzz (what CI runs)
#   tools/test.sh release   one preset only (release | debug | asan | fuzz | tsan)
set -euo pipefail
cd "$(dirname "$0")/.."

bash tools/install-deps.sh

# ccache (CMakeLists.txt, SPOT_CCACHE): paths relative to the clone and no
# working directory in the hash, so that a fresh clone of the same sources
# hits the objects an earlier clone compiled (the debug info then names the
# earlier clone's paths). CCACHE_DISABLE=1 forces a cold build.
export CCACHE_BASEDIR="${PWD}" CCACHE_NOHASHDIR=1

presets=("$@")
[ ${#presets[@]} -gt 0 ] || presets=(release asan fuzz)
jobs=$(nproc)
for preset in "${presets[@]}"; do
  start=$SECONDS
  echo "=== ${preset}: configure and build"
  cmake --preset "${preset}" >/dev/null
  cmake --build --preset "${preset}" -j "${jobs}"
  echo "=== ${preset}: tests"
  ctest --preset "${preset}" -j "${jobs}" --timeout 600
  echo "=== ${preset}: $((SECONDS - start)) s (build + tests)"
done

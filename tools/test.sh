#!/usr/bin/env bash
# Sets everything up and runs all tests: installs the dependencies (Debian
# packages), builds the `release` preset and runs CTest, then does the same
# under AddressSanitizer + UndefinedBehaviorSanitizer (`asan` preset).
#   tools/test.sh           release + asan
#   tools/test.sh release   one preset only (release | debug | asan)
set -euo pipefail
cd "$(dirname "$0")/.."

bash tools/install-deps.sh

presets=("$@")
[ ${#presets[@]} -gt 0 ] || presets=(release asan)
jobs=$(nproc)
for preset in "${presets[@]}"; do
  echo "=== ${preset}: configure and build"
  cmake --preset "${preset}" >/dev/null
  cmake --build --preset "${preset}" -j "${jobs}"
  echo "=== ${preset}: tests"
  ctest --preset "${preset}" -j "${jobs}" --timeout 600
done

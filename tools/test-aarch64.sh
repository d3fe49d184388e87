#!/usr/bin/env bash
# The aarch64 cross-build and its kernel tests under qemu-user-static
# (docs/testing.md, "aarch64"): installs the cross toolchain and the arm64
# libraries (tools/install-deps.sh --aarch64), builds the `aarch64` preset
# (SPOT_WITH_EMBREE=OFF: the library and the kernel tests), and runs every
# test under qemu-aarch64 (CMAKE_CROSSCOMPILING_EMULATOR, qemu's default CPU
# `max`: NEON, SVE and SVE2 with 512-bit vectors, or the CPU of QEMU_CPU).
# The tests that loop over the SIMD targets (tests/common/targets.hpp,
# for_each_target) compare each one qemu runs against the scalar references.
# Prints the targets and the build and test times: qemu's times say nothing
# about the speed of an Arm CPU.
#   tools/test-aarch64.sh              build + all tests
#   tools/test-aarch64.sh -R REGEX     build + the tests matching REGEX
#   QEMU_CPU=max,sve-default-vector-length=16 tools/test-aarch64.sh
#                                      the same with 128-bit SVE vectors (adds
#                                      sve2_128; =32: 256 bits, adds sve_256)
set -euo pipefail
cd "$(dirname "$0")/.."

bash tools/install-deps.sh --aarch64

jobs=$(nproc)
start=$SECONDS
echo "=== aarch64: configure and build"
cmake --preset aarch64 >/dev/null
cmake --build --preset aarch64 -j "${jobs}"
built=$SECONDS
echo "=== aarch64: SIMD targets under qemu"
qemu-aarch64-static -L /usr/aarch64-linux-gnu -E LD_LIBRARY_PATH=/lib build/aarch64/tests/test_common_grid_test \
  --gtest_filter=Dispatch.TargetsCanBePinnedAndNamed |
  grep "SIMD targets" || true
echo "=== aarch64: tests"
status=0
ctest --preset aarch64 -j "${jobs}" "$@" || status=$?
echo "=== aarch64: build $((built - start)) s, tests $((SECONDS - built)) s (under qemu: not a timing of Arm)"
exit "${status}"

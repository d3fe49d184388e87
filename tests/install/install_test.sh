#!/usr/bin/env bash
# The install test (ctest label `install`): installs this build tree into a
# fresh prefix, as a user would, and builds tests/install/consumer against it
#   1. CMake, find_package(spot CONFIG REQUIRED)                -> shared library
#   2. CMake, find_package(spot CONFIG REQUIRED COMPONENTS static)
#   3. pkg-config: c++ main.cpp $(pkg-config --cflags --libs spot)
#   4. pkg-config --static, in a static-only prefix (components devel + static)
#   5. CMake without components against that static-only prefix
# and runs each consumer. Also checks that libspot.so exports spot:: symbols
# only (nm -D) and the installed CLI's --version.
# Usage: install_test.sh BINARY_DIR SOURCE_DIR CMAKE CXX GENERATOR LIBDIR (CMAKE_INSTALL_LIBDIR)
set -euo pipefail
bin=$1 src=$2 cmake=$3 cxx=$4 generator=$5 libdir=$6
consumer=$src/tests/install/consumer
tmp=$(mktemp -d "${TMPDIR:-/tmp}/spot-install-test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
# The user's environment, not ours: no launcher, no inherited search paths.
unset CMAKE_CXX_COMPILER_LAUNCHER CMAKE_C_COMPILER_LAUNCHER CMAKE_PREFIX_PATH PKG_CONFIG_PATH

step() { echo "== install test: $*"; }
run_quiet() {  # runs "$@", shows its output only if it fails
  local log=$tmp/step.log
  if ! "$@" >"$log" 2>&1; then cat "$log"; echo "install test: FAILED: $*" >&2; exit 1; fi
}
needs_libspot_so() { readelf -d "$1" | grep -q 'NEEDED.*libspot\.so'; }

prefix=$tmp/prefix
step "cmake --install $bin --prefix $prefix"
run_quiet "$cmake" --install "$bin" --prefix "$prefix"
version=$("$prefix/bin/spot" --version)
echo "$version"
[[ $version == "spot "[0-9]*.[0-9]*.[0-9]* ]] || { echo "bad spot --version: $version" >&2; exit 1; }

step "libspot.so exports only spot:: symbols"
leaks=$(nm -D --defined-only -C "$prefix/$libdir/libspot.so" | cut -d' ' -f3- |
        grep -Ev '^((typeinfo name|typeinfo|vtable|VTT) for |(non-)?virtual thunk to )?spot::' || true)
if [[ -n $leaks ]]; then echo "libspot.so exports non-spot:: symbols:"; echo "$leaks" | head -20; exit 1; fi
echo "$(nm -D --defined-only "$prefix/$libdir/libspot.so" | wc -l) symbols, all spot::"

for flavour in default static; do
  step "CMake consumer, $flavour"
  build=$tmp/cmake-$flavour
  component=$flavour; [[ $flavour == default ]] && component=""
  run_quiet "$cmake" -S "$consumer" -B "$build" -G "$generator" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_PREFIX_PATH="$prefix" -DSPOT_FLAVOUR="$component"
  run_quiet "$cmake" --build "$build"
  "$build/consumer"
  if [[ $flavour == default ]]; then
    needs_libspot_so "$build/consumer" || { echo "consumer does not link libspot.so" >&2; exit 1; }
  else
    ! needs_libspot_so "$build/consumer" || { echo "static consumer links libspot.so" >&2; exit 1; }
  fi
done

step "pkg-config consumer, shared"
export PKG_CONFIG_PATH=$prefix/$libdir/pkgconfig
flags=$(pkg-config --cflags --libs spot)
echo "pkg-config --cflags --libs spot: $flags"
# shellcheck disable=SC2086  # the flags are words
run_quiet "$cxx" -std=c++20 -O2 "$consumer/main.cpp" -o "$tmp/pc-shared" $flags \
  -Wl,-rpath,"$prefix/$libdir"
"$tmp/pc-shared"
needs_libspot_so "$tmp/pc-shared" || { echo "pkg-config consumer does not link libspot.so" >&2; exit 1; }

step "pkg-config consumer, static (a prefix holding only libspot.a)"
static_prefix=$tmp/static-prefix
run_quiet "$cmake" --install "$bin" --prefix "$static_prefix" --component devel
run_quiet "$cmake" --install "$bin" --prefix "$static_prefix" --component static
export PKG_CONFIG_PATH=$static_prefix/$libdir/pkgconfig
flags=$(pkg-config --static --cflags --libs spot)
echo "pkg-config --static --cflags --libs spot: $flags"
# shellcheck disable=SC2086
run_quiet "$cxx" -std=c++20 -O2 "$consumer/main.cpp" -o "$tmp/pc-static" $flags
"$tmp/pc-static"
! needs_libspot_so "$tmp/pc-static" || { echo "static pkg-config consumer links libspot.so" >&2; exit 1; }

step "CMake consumer, static-only prefix, no components (spot::spot is the static library)"
run_quiet "$cmake" -S "$consumer" -B "$tmp/cmake-static-only" -G "$generator" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_PREFIX_PATH="$static_prefix" -DSPOT_FLAVOUR=
run_quiet "$cmake" --build "$tmp/cmake-static-only"
"$tmp/cmake-static-only/consumer"

echo "install test: ok"

#!/usr/bin/env bash
# Installs the build and test dependencies of SPOT kernels from Debian's
# packages. Idempotent: packages already present are left alone, and apt is
# not touched at all when everything is installed.
#   tools/install-deps.sh            what the default presets and CI need
#   tools/install-deps.sh --aarch64  only the aarch64 cross-build and its qemu
#                                    tests (the aarch64 preset, docs/testing.md)
set -euo pipefail

if [ "${1:-}" = "--aarch64" ]; then
  # Debian's cross toolchain, user-mode qemu, and the arm64 multiarch
  # libraries of the library and its kernel tests (Eigen and LBFGSpp are
  # headers: the default list has them). SUNDIALS: the arm64 runtime
  # libraries only, its headers are the amd64 libsundials-dev's
  # (libsundials-dev:arm64 is not co-installable: it pulls gfortran:arm64 and
  # MPI; cmake/toolchains/aarch64-sundials). No Embree (amd64-only), so the
  # aarch64 preset builds with SPOT_WITH_EMBREE=OFF.
  packages=(
    g++-aarch64-linux-gnu qemu-user-static
    libhwy-dev:arm64 libgtest-dev:arm64 libgmock-dev:arm64
    libsundials-cvodes6:arm64 libsundials-arkode5:arm64 libsundials-nvecserial6:arm64
    libsundials-dev libeigen3-dev liblbfgspp-dev cmake ninja-build
  )
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  if ! dpkg --print-foreign-architectures | grep -qx arm64; then
    $SUDO dpkg --add-architecture arm64
    $SUDO apt-get update -qq
  fi
  missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    echo "install-deps --aarch64: all ${#packages[@]} packages present"
    exit 0
  fi
  $SUDO apt-get update -qq
  # Never trade an amd64 package for an arm64 one (e.g. a -dev package that
  # is not multi-arch): refuse if apt would remove anything.
  if $SUDO apt-get -s install --no-install-recommends "${missing[@]}" | grep -E '^(Remv|Purg) '; then
    echo "install-deps --aarch64: apt would remove the packages above; nothing installed" >&2
    exit 1
  fi
  echo "install-deps --aarch64: installing ${missing[*]}"
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  echo "install-deps --aarch64: done"
  exit 0
fi

packages=(
  build-essential cmake ninja-build pkg-config git
  ccache                 # compiler cache (CMakeLists.txt SPOT_CCACHE; CI rebuilds what changed)
  libeigen3-dev          # Eigen 3.4
  libembree-dev          # Embree 3 (ray casting: visibility, simulator)
  libsundials-dev        # SUNDIALS 6 (CVODES/ARKODE quadrature)
  libhwy-dev             # Google Highway (SIMD, runtime dispatch)
  libgtest-dev libgmock-dev
  libbenchmark-dev       # Google Benchmark
  libyaml-cpp-dev        # scenario and parameter files
  liblbfgspp-dev         # L-BFGS (header-only)
  libpng-dev             # pictures
  libcairo2-dev          # simulator pictures (maps, charts with text)
  libgif-dev             # animations of a run (spot run --animate)
  libcli11-dev           # command line parsing (spot CLI)
  nlohmann-json3-dev     # JSON output of the tools
  libopencv-imgproc-dev  # benchmark peer only (GaussianBlur); optional for the build
  pybind11-dev python3-pybind11 python3-dev  # the Python module (python/): pybind11, Python.h
  python3-numpy python3-pytest   # the Python module and its tests
  python3-matplotlib     # examples/python/ (plots)
  clang-format           # tools/format.sh and its ctest format.check
  chromium               # test only: headless check that spot profile's report.html draws its plots
  clang-14 libclang-rt-14-dev libfuzzer-14-dev  # the fuzz preset (libFuzzer, ASan + UBSan) and the tsan preset
  libomp-14-dev          # the tsan preset: LLVM's OpenMP and its Archer tool (GCC's libgomp gives TSan false positives)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"

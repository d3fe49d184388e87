#!/usr/bin/env bash
# Installs the build and test dependencies of SPOT kernels from Debian's
# packages. Idempotent: packages already present are left alone, and apt is
# not touched at all when everything is installed.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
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

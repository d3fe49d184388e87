# Cross-build for aarch64 (Jetson Orin-class Cortex-A78AE; docs/testing.md,
# "aarch64") with Debian's cross toolchain and arm64 multiarch libraries, as
# installed by `tools/install-deps.sh --aarch64`:
#   cmake --preset aarch64 && cmake --build --preset aarch64 && ctest --preset aarch64
# or tools/test-aarch64.sh. The tests run under qemu-user-static
# (CMAKE_CROSSCOMPILING_EMULATOR), so ctest runs them as on the host.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
# Debian multiarch: the arm64 packages' libraries and CMake configs are under
# /usr/lib/aarch64-linux-gnu, headers in /usr/include (searched by the cross
# compiler after its own /usr/aarch64-linux-gnu/include).
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
# Debian's libsundials-dev:arm64 cannot be installed beside the amd64 one (it
# is not multi-arch and pulls gfortran:arm64 and MPI): the arm64 runtime
# libraries are installed, the headers are the amd64 package's (the same
# configuration: double, 64-bit indices), and this config names them.
set(SUNDIALS_DIR ${CMAKE_CURRENT_LIST_DIR}/aarch64-sundials CACHE PATH "" FORCE)
# Run the tests (and gtest's test discovery) under user-mode emulation, with
# the cross toolchain's glibc: -L makes /lib/ld-linux-aarch64.so.1 the cross
# sysroot's loader, and LD_LIBRARY_PATH=/lib (inside that prefix) makes it
# load the sysroot's libc too; without it the loader finds libc6:arm64's newer
# libc in /lib/aarch64-linux-gnu first, and the mismatched pair hangs in the
# first pthread_create (every OpenMP region). The other arm64 libraries
# (Highway, SUNDIALS) are found in /usr/lib/aarch64-linux-gnu as usual.
find_program(SPOT_QEMU_AARCH64 NAMES qemu-aarch64-static qemu-aarch64 REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR ${SPOT_QEMU_AARCH64} -L /usr/aarch64-linux-gnu
                                  -E LD_LIBRARY_PATH=/lib)

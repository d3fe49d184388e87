# SPOT kernels: observation-aware planning kernels for a UAV with a steerable
# depth camera. See README.md for the two commands and docs/ for the model.
cmake_minimum_required(VERSION 3.25)
project(spot VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SPOT_WERROR "Treat warnings as errors" ON)
# Compile through ccache when it is installed and no launcher was given
# (tools/test.sh sets CCACHE_BASEDIR so that clones at other paths share the
# cache; CI's three presets then rebuild only what changed).
option(SPOT_CCACHE "Compile through ccache when it is found" ON)
if(SPOT_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(SPOT_CCACHE_PROGRAM ccache)
  if(SPOT_CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${SPOT_CCACHE_PROGRAM})
  endif()
endif()
option(SPOT_BUILD_TESTS "Build the tests" ON)
option(SPOT_BUILD_BENCH "Build spot_bench" ON)
option(SPOT_BUILD_EXAMPLES "Build examples/cpp (and test them)" ON)
option(SPOT_SANITIZE "Build with ASan and UBSan" OFF)
# libFuzzer targets (tests/fuzz; the fuzz preset sets the clang flags).
option(SPOT_FUZZ "Build the libFuzzer targets of tests/fuzz" OFF)
# Embree for the occlusion scene of the camera yaw (include/spot/camera_yaw.hpp)
# and for the simulator. OFF (e.g. aarch64, where Debian has no Embree): the
# occlusion scene runs on the project's own grid ray walk, and only the
# library and its kernel tests are built (tools/, bench/, python/ and
# examples/ need the simulator); docs/integration.md, "SPOT_WITH_EMBREE".
option(SPOT_WITH_EMBREE "Use Embree (occlusion scene, simulator, tools)" ON)
option(SPOT_BUILD_TOOLS "Build tools/ (the spot CLI, simulator, soak; needs Embree)" ON)
if(NOT SPOT_WITH_EMBREE OR NOT SPOT_BUILD_TOOLS)
  # Normal variables, so that they shadow the options without changing the cache.
  foreach(_spot_opt SPOT_BUILD_TOOLS SPOT_BUILD_BENCH SPOT_BUILD_EXAMPLES SPOT_BUILD_PYTHON)
    set(${_spot_opt} OFF)
  endforeach()
  message(STATUS "spot: SPOT_WITH_EMBREE=${SPOT_WITH_EMBREE}: the library and its kernel "
                 "tests only (no tools, bench, examples, python)")
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

# No -march=native anywhere: Highway 1.0.3 refuses it on this CPU, and runtime
# dispatch is what keeps one binary portable (SPEC, pitfalls).
set(SPOT_WARNINGS -Wall -Wextra -Wpedantic)
if(SPOT_WERROR)
  list(APPEND SPOT_WARNINGS -Werror)
endif()
if(SPOT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)  # CMAKE_INSTALL_LIBDIR etc., used by kernels/, tests/ and cmake/install.cmake

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(hwy REQUIRED)
if(SPOT_WITH_EMBREE)
  find_package(embree 3 REQUIRED)
endif()
find_package(SUNDIALS REQUIRED)
find_package(LBFGSpp REQUIRED)  # header-only; see cmake/FindLBFGSpp.cmake
if(SPOT_BUILD_TOOLS)
  find_package(yaml-cpp REQUIRED)
  find_package(PNG REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
  find_package(GIF REQUIRED)
endif()
if(SPOT_BUILD_BENCH)
  find_package(OpenCVImgproc QUIET)  # benchmark peer only
  if(OpenCVImgproc_FOUND)
    message(STATUS "spot: OpenCV imgproc found, BM_Diffuse/opencv is built")
  else()
    message(STATUS "spot: OpenCV imgproc not found, BM_Diffuse/opencv is skipped "
                   "(install libopencv-imgproc-dev to compare against it)")
  endif()
endif()

add_subdirectory(kernels)
if(SPOT_BUILD_TOOLS)
  add_subdirectory(tools)
endif()

if(SPOT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(SPOT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
elseif(SPOT_FUZZ AND SPOT_BUILD_TOOLS)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()

# The Python module (python/, pybind11). Not with the sanitizers: an extension
# built with ASan cannot be loaded by an uninstrumented interpreter without
# LD_PRELOAD of libasan, so the asan preset builds and tests the C++ only.
option(SPOT_BUILD_PYTHON "Build the Python module (needs pybind11, Python 3 headers)" ON)
if(SPOT_BUILD_PYTHON AND NOT SPOT_SANITIZE)
  add_subdirectory(python)
endif()

if(SPOT_BUILD_EXAMPLES)
  add_subdirectory(examples/cpp)
endif()

include(cmake/install.cmake)

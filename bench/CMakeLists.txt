# spot_bench: every microbenchmark (bench/<domain>/<kernel>_bench.cpp) in one
# Google Benchmark binary; --benchmark_format=json for machine-readable output.
file(GLOB_RECURSE SPOT_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(spot_bench ${SPOT_BENCH_SOURCES})
target_compile_options(spot_bench PRIVATE ${SPOT_WARNINGS})
target_include_directories(spot_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
target_link_libraries(spot_bench PRIVATE spot::spot spot_tools benchmark::benchmark
                      SUNDIALS::cvodes SUNDIALS::arkode SUNDIALS::nvecserial embree)
if(OpenCVImgproc_FOUND)
  target_link_libraries(spot_bench PRIVATE OpenCV::imgproc)
  target_compile_definitions(spot_bench PRIVATE SPOT_HAVE_OPENCV=1)
endif()

# The kernel library. Sources are organised by domain (common, belief,
# visibility, urgency, mapping, planner); every .cc below this folder is part
# of the library. Highway kernels compile themselves once per SIMD target
# (foreach_target.h) and are picked at run time.
file(GLOB_RECURSE SPOT_KERNEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(spot STATIC ${SPOT_KERNEL_SOURCES})
add_library(spot::spot ALIAS spot)
target_include_directories(spot
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(spot PRIVATE ${SPOT_WARNINGS})
target_link_libraries(spot
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE hwy::hwy hwy::hwy_contrib embree SUNDIALS::cvodes SUNDIALS::arkode
          SUNDIALS::nvecserial)
if(TARGET LBFGSpp::LBFGSpp)
  target_link_libraries(spot PRIVATE LBFGSpp::LBFGSpp)
endif()

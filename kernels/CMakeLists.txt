# The kernel library. Sources are organised by domain (common, belief,
# visibility, urgency, mapping, planner); every .cc below this folder is part
# of the library. Highway kernels compile themselves once per SIMD target
# (foreach_target.h) and are picked at run time.
#
# The sources compile once (spot_objects) into two libraries:
#   spot        — libspot.a, exported as spot::spot_static. In this tree
#                 spot::spot is this one: tests and tools may reach internals.
#   spot_shared — libspot.so.<version>, exported as spot::spot_shared. Only the
#                 spot:: API is exported (objects compiled -fvisibility=hidden,
#                 the headers mark the API: spot/export.hpp; spot.map drops
#                 the rest at link time); Highway, Embree, SUNDIALS stay private.
# The installed spot::spot (cmake/spotConfig.cmake.in) is the shared one
# unless the user asks for COMPONENTS static.
file(GLOB_RECURSE SPOT_KERNEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
# SPOT_WITH_EMBREE=OFF: the occlusion scene is the grid walk of
# visibility/occlusion_scene_gridwalk.cc, and the Embree one is left out.
if(NOT SPOT_WITH_EMBREE)
  list(REMOVE_ITEM SPOT_KERNEL_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/visibility/occlusion_scene.cc)
endif()
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.hpp.in
               ${PROJECT_BINARY_DIR}/include/spot/version.hpp @ONLY)

set(SPOT_PRIVATE_DEPS hwy::hwy hwy::hwy_contrib SUNDIALS::cvodes SUNDIALS::arkode
                      SUNDIALS::nvecserial LBFGSpp::LBFGSpp)
if(SPOT_WITH_EMBREE)
  list(APPEND SPOT_PRIVATE_DEPS embree)
endif()
set(SPOT_PUBLIC_INCLUDES
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

add_library(spot_objects OBJECT ${SPOT_KERNEL_SOURCES})
target_include_directories(spot_objects PUBLIC ${SPOT_PUBLIC_INCLUDES}
                                        PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(spot_objects PRIVATE ${SPOT_WARNINGS})
target_compile_definitions(spot_objects PRIVATE SPOT_WITH_EMBREE=$<BOOL:${SPOT_WITH_EMBREE}>)
# Hidden by default; the public headers mark the spot:: API (spot/export.hpp).
set_target_properties(spot_objects PROPERTIES CXX_VISIBILITY_PRESET hidden
                                              VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(spot_objects PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX
                                   PRIVATE ${SPOT_PRIVATE_DEPS})

add_library(spot STATIC $<TARGET_OBJECTS:spot_objects>)
add_library(spot::spot ALIAS spot)
add_library(spot::spot_static ALIAS spot)
set_target_properties(spot PROPERTIES EXPORT_NAME spot_static)
target_include_directories(spot PUBLIC ${SPOT_PUBLIC_INCLUDES})
target_link_libraries(spot PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE ${SPOT_PRIVATE_DEPS})

add_library(spot_shared SHARED $<TARGET_OBJECTS:spot_objects>)
add_library(spot::spot_shared ALIAS spot_shared)
set_target_properties(spot_shared PROPERTIES
  OUTPUT_NAME spot
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/spot.map)
target_include_directories(spot_shared PUBLIC ${SPOT_PUBLIC_INCLUDES})
target_link_options(spot_shared PRIVATE "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/spot.map")
# Every symbol resolved at link time (a missing dependency fails here, not in
# a user's program) — except under sanitizers, whose runtime (with clang) is
# linked into executables only.
if(NOT SPOT_SANITIZE AND NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
  target_link_options(spot_shared PRIVATE "LINKER:--no-undefined")
endif()
target_link_libraries(spot_shared PUBLIC Eigen3::Eigen PRIVATE OpenMP::OpenMP_CXX ${SPOT_PRIVATE_DEPS})

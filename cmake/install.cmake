# install(): what `cmake --install <build> --prefix P` puts under P.
#   include/spot/*.hpp            the public API (+ the generated version.hpp)
#   lib/libspot.so.<v>, libspot.a the shared library (only spot:: exported) and
#                                 the static one, from the same objects
#   lib/cmake/spot/               spotConfig.cmake, spotConfigVersion.cmake,
#                                 the two target files, FindLBFGSpp.cmake
#   lib/pkgconfig/spot.pc         pkg-config (--static adds the private deps)
#   bin/spot                      the CLI (not with SPOT_WITH_EMBREE=OFF)
#   share/doc/spot/               README.md and docs/
# Install components, for packagers and static-only trees: devel (headers,
# config, pkg-config), shared, static, cli, doc. A tree may hold either
# library or both; spotConfig.cmake loads what is there.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(SPOT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/spot)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/spot DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        COMPONENT devel)
install(FILES ${PROJECT_BINARY_DIR}/include/spot/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/spot COMPONENT devel)

install(TARGETS spot EXPORT spotTargets-static
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT static)
install(TARGETS spot_shared EXPORT spotTargets-shared
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT shared)
install(EXPORT spotTargets-static NAMESPACE spot:: DESTINATION ${SPOT_CMAKE_DIR} COMPONENT static)
install(EXPORT spotTargets-shared NAMESPACE spot:: DESTINATION ${SPOT_CMAKE_DIR} COMPONENT shared)
if(SPOT_BUILD_TOOLS)
  install(TARGETS spot_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT cli)
endif()

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/spotConfig.cmake.in
  ${PROJECT_BINARY_DIR}/spotConfig.cmake INSTALL_DESTINATION ${SPOT_CMAKE_DIR})
# 0.x: SameMajorVersion, as issue #16 asks; find_package(spot 0.1) accepts 0.y >= 0.1.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/spotConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/spotConfig.cmake ${PROJECT_BINARY_DIR}/spotConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/FindLBFGSpp.cmake
        DESTINATION ${SPOT_CMAKE_DIR} COMPONENT devel)

# spot.pc. Relocatable: prefix is found from the .pc file's own place.
# Libs.private names the libraries behind the static library's private
# dependencies (`pkg-config --static`); Requires.private is not used, as
# pkg-config would add libhwy's Cflags to every user's --cflags.
function(spot_pc_link_flags target out)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")   # e.g. SUNDIALS::cvodes -> sundials_cvodes_shared
    get_target_property(links ${target} INTERFACE_LINK_LIBRARIES)
    list(GET links 0 target)
  endif()
  get_target_property(loc ${target} LOCATION)
  get_filename_component(dir ${loc} DIRECTORY)
  get_filename_component(name ${loc} NAME)
  string(REGEX REPLACE "^lib([^.]+)\\..*$" "\\1" name "${name}")
  set(flags "-l${name}")
  if(NOT dir IN_LIST CMAKE_CXX_IMPLICIT_LINK_DIRECTORIES)
    set(flags "-L${dir} ${flags}")
  endif()
  set(${out} "${flags}" PARENT_SCOPE)
endfunction()
set(SPOT_PC_LIBS_PRIVATE "")
set(SPOT_PC_DEPS hwy::hwy_contrib hwy::hwy SUNDIALS::cvodes SUNDIALS::arkode SUNDIALS::nvecserial)
if(SPOT_WITH_EMBREE)
  list(INSERT SPOT_PC_DEPS 2 embree)
endif()
foreach(dep IN LISTS SPOT_PC_DEPS)
  spot_pc_link_flags(${dep} flags)
  string(APPEND SPOT_PC_LIBS_PRIVATE "${flags} ")
endforeach()
string(APPEND SPOT_PC_LIBS_PRIVATE "${OpenMP_CXX_FLAGS}")
file(RELATIVE_PATH SPOT_PC_PREFIX_FROM_PCDIR
     /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
string(REGEX REPLACE "/$" "" SPOT_PC_PREFIX_FROM_PCDIR "${SPOT_PC_PREFIX_FROM_PCDIR}")
configure_file(${PROJECT_SOURCE_DIR}/cmake/spot.pc.in ${PROJECT_BINARY_DIR}/spot.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/spot.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig
        COMPONENT devel)

install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT doc)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT doc
        FILES_MATCHING PATTERN "*.md" PATTERN "*.svg" PATTERN "*.png")

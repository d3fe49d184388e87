# install(): headers, the static library and a spotConfig.cmake so that a
# user's project can find_package(spot) and link spot::spot.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/spot DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS spot EXPORT spotTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS spot_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT spotTargets NAMESPACE spot:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/spot)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/spotConfig.cmake.in
  ${PROJECT_BINARY_DIR}/spotConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/spot)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/spotConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/spotConfig.cmake ${PROJECT_BINARY_DIR}/spotConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/spot)

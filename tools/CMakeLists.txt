# The `spot` command line tool. It reaches the library only through
# include/spot/ (SPEC 1.1).
file(GLOB_RECURSE SPOT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cc)
add_executable(spot_cli ${SPOT_CLI_SOURCES})
set_target_properties(spot_cli PROPERTIES OUTPUT_NAME spot)
target_compile_options(spot_cli PRIVATE ${SPOT_WARNINGS})
target_include_directories(spot_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(spot_cli PRIVATE spot::spot yaml-cpp PNG::PNG)

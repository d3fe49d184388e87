# The tools: the `spot` command line tool and what it is made of. They reach
# the library only through include/spot/ (SPEC 1.1).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

file(GLOB_RECURSE SPOT_TOOLS_COMMON_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cc)
add_library(spot_tools STATIC ${SPOT_TOOLS_COMMON_SOURCES})
target_compile_options(spot_tools PRIVATE ${SPOT_WARNINGS})
target_include_directories(spot_tools PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(spot_tools PUBLIC spot::spot yaml-cpp PNG::PNG nlohmann_json::nlohmann_json
                      PkgConfig::CAIRO GIF::GIF embree OpenMP::OpenMP_CXX)

file(GLOB_RECURSE SPOT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cc)
add_executable(spot_cli ${SPOT_CLI_SOURCES})
set_target_properties(spot_cli PROPERTIES OUTPUT_NAME spot)
target_compile_options(spot_cli PRIVATE ${SPOT_WARNINGS})
target_link_libraries(spot_cli PRIVATE spot_tools CLI11::CLI11)

# The planner example of docs/planner.md: the planner in a user's own loop.
add_executable(spot_planner_example ${CMAKE_CURRENT_SOURCE_DIR}/examples/planner_example.cc)
target_compile_options(spot_planner_example PRIVATE ${SPOT_WARNINGS})
target_link_libraries(spot_planner_example PRIVATE spot_tools)

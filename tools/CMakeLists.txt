# The tools: the `spot` command line tool and what it is made of. They reach
# the library only through include/spot/ (SPEC 1.1).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

file(GLOB_RECURSE SPOT_TOOLS_COMMON_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cc)

# The shipped scenarios, embedded as raw string literals in a source generated
# at configure time (order = builtin_scenario_names(): the paper's table, then
# the paper-faithful variants, which the default evaluation leaves out; see
# default_scenario_names()). Each file is a configure dependency, so editing
# one re-runs this step.
set(SPOT_BUILTIN_SCENARIOS street corner museum forest street_patrol museum_patrol corner_near)
set(SPOT_BUILTIN_SCENARIO_NAMES "")
set(SPOT_BUILTIN_SCENARIO_TEXTS "")
list(LENGTH SPOT_BUILTIN_SCENARIOS SPOT_BUILTIN_SCENARIO_COUNT)
file(GLOB SPOT_SCENARIO_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim/scenarios/*.yaml)
foreach(scenario IN LISTS SPOT_BUILTIN_SCENARIOS)
  set(yaml ${CMAKE_CURRENT_SOURCE_DIR}/sim/scenarios/${scenario}.yaml)
  if(NOT yaml IN_LIST SPOT_SCENARIO_FILES)
    message(FATAL_ERROR "builtin scenario file missing: ${yaml}")
  endif()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${yaml})
  file(READ ${yaml} text)
  string(FIND "${text}" ")spot_yaml\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${yaml} contains the raw-string delimiter )spot_yaml\"")
  endif()
  string(APPEND SPOT_BUILTIN_SCENARIO_NAMES "\n    \"${scenario}\",")
  string(APPEND SPOT_BUILTIN_SCENARIO_TEXTS "\n    R\"spot_yaml(${text})spot_yaml\",")
endforeach()
set(SPOT_BUILTIN_SCENARIOS_CC ${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_scenarios.cc)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/sim/builtin_scenarios.cc.in ${SPOT_BUILTIN_SCENARIOS_CC} @ONLY)

# build_info.cc: commit and build flags, refreshed at every build.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _spot_bt)
set(SPOT_BUILD_INFO_CC ${CMAKE_CURRENT_BINARY_DIR}/build_info.cc)
add_custom_target(spot_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${SPOT_BUILD_INFO_CC}
          "-DCOMPILER=${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
          -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
          "-DFLAGS=${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_spot_bt}}"
          -P ${PROJECT_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${SPOT_BUILD_INFO_CC}
  COMMENT "build info")
add_library(spot_tools STATIC ${SPOT_TOOLS_COMMON_SOURCES} ${SPOT_BUILTIN_SCENARIOS_CC} ${SPOT_BUILD_INFO_CC})
add_dependencies(spot_tools spot_build_info)
target_compile_options(spot_tools PRIVATE ${SPOT_WARNINGS})
target_include_directories(spot_tools PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(spot_tools PUBLIC spot::spot yaml-cpp PNG::PNG nlohmann_json::nlohmann_json
                      PkgConfig::CAIRO GIF::GIF embree OpenMP::OpenMP_CXX)

# The CLI's commands (everything of tools/cli but main.cc) as a library, so
# that the fuzz target and replay test of the argument parser
# (tests/fuzz/fuzz_cli.cc) link the same code as `spot`.
file(GLOB_RECURSE SPOT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cc)
list(REMOVE_ITEM SPOT_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cc)
add_library(spot_cli_commands STATIC ${SPOT_CLI_SOURCES})
target_compile_options(spot_cli_commands PRIVATE ${SPOT_WARNINGS})
target_link_libraries(spot_cli_commands PUBLIC spot_tools CLI11::CLI11)
add_executable(spot_cli ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cc)
set_target_properties(spot_cli PROPERTIES OUTPUT_NAME spot)
target_compile_options(spot_cli PRIVATE ${SPOT_WARNINGS})
target_link_libraries(spot_cli PRIVATE spot_cli_commands)

# The planner example of docs/planner.md: the planner in a user's own loop.
add_executable(spot_planner_example ${CMAKE_CURRENT_SOURCE_DIR}/examples/planner_example.cc)
target_compile_options(spot_planner_example PRIVATE ${SPOT_WARNINGS})
target_link_libraries(spot_planner_example PRIVATE spot_tools)

# spot_soak (docs/performance.md "Soak"): the planner for many cycles over
# generated worlds, counting heap allocations inside Planner::step. Its own
# executable because it replaces the process's malloc entry points.
add_executable(spot_soak ${CMAKE_CURRENT_SOURCE_DIR}/soak/soak_main.cc)
target_compile_options(spot_soak PRIVATE ${SPOT_WARNINGS})
target_link_libraries(spot_soak PRIVATE spot_tools CLI11::CLI11)

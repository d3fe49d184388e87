# One GoogleTest executable per tests/<domain>/<kernel>_test.cpp, registered
# with CTest test by test.
include(GoogleTest)
file(GLOB_RECURSE SPOT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# The tests that also carry the label `tsan` (the tsan preset builds and runs
# only those; docs/testing.md, "ThreadSanitizer"): every test of the kernels
# with OpenMP loops (belief, mapping, urgency, visibility) and of the planner.
set(SPOT_TSAN_TESTS
    belief/diffusion_test belief/recognized_raster_test
    mapping/distance_field_test mapping/occupancy_test
    planner/acceptance_test planner/blind_corner_test planner/guide_path_test planner/optimizer_test
    planner/planner_test planner/pose_jump_test planner/safety_check_test
    planner/safety_property_test planner/safety_test planner/servo_watch_test planner/tracker_test
    planner/solve_pool_test planner/trajectory_test
    urgency/potential_urgency_test urgency/potential_urgency_team_test urgency/recognized_urgency_test
    urgency/region_test urgency/visible_region_test
    visibility/depth_filter_test visibility/sector_yaw_test visibility/visibility_test)
# The kernel tests: those of the library's domains that do not reach tools/
# (the simulator, the CLI's helpers). Without the tools (SPOT_WITH_EMBREE=OFF,
# the aarch64 preset) only these are built, and they are all of ctest there.
set(SPOT_KERNEL_TEST_DOMAINS belief common mapping planner urgency visibility)
if(SPOT_BUILD_TOOLS)
  set(SPOT_TSAN_TEST_TARGETS spot_cli)
else()
  set(SPOT_TSAN_TEST_TARGETS "")
endif()
foreach(src IN LISTS SPOT_TEST_SOURCES)
  get_filename_component(stem ${src} NAME_WE)
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(domain ${dir} NAME)
  set(name test_${domain}_${stem})
  file(STRINGS ${src} tools_includes REGEX "#include \"tools/")
  if(NOT SPOT_BUILD_TOOLS AND (tools_includes OR NOT domain IN_LIST SPOT_KERNEL_TEST_DOMAINS))
    continue()
  endif()
  add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/common/lsan_suppressions.cc)
  target_compile_options(${name} PRIVATE ${SPOT_WARNINGS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
  # Where the tests find files of the source tree (golden results, scenarios).
  target_compile_definitions(${name} PRIVATE SPOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             SPOT_WITH_EMBREE=$<BOOL:${SPOT_WITH_EMBREE}>)
  target_link_libraries(${name} PRIVATE spot::spot GTest::gtest GTest::gtest_main
                        SUNDIALS::cvodes SUNDIALS::arkode SUNDIALS::nvecserial)
  if(SPOT_BUILD_TOOLS)
    target_link_libraries(${name} PRIVATE spot_tools embree)
  endif()
  # Under ThreadSanitizer the allocation counter wraps operator new at link
  # time instead of replacing it (tests/common/allocation_counter.hpp).
  if(CMAKE_CXX_FLAGS MATCHES "sanitize=thread")
    file(READ ${src} test_text)
    string(FIND "${test_text}" "common/allocation_counter.hpp\"" counts_allocations)
    if(NOT counts_allocations EQUAL -1)
      target_link_options(${name} PRIVATE "LINKER:--wrap=_Znwm,--wrap=_Znam")
    endif()
  endif()
  set(labels "")
  if("${domain}/${stem}" IN_LIST SPOT_TSAN_TESTS)
    set(labels tsan)
    list(APPEND SPOT_TSAN_TEST_TARGETS ${name})
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST
                       PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE" LABELS "${labels}")
endforeach()
# What the tsan preset builds (its build preset's only target): the tests
# labelled tsan and the CLI for sim.eval_tsan.
add_custom_target(spot_tsan_tests DEPENDS ${SPOT_TSAN_TEST_TARGETS})
# What follows needs the tools (the CLI, the simulator, spot_soak).
if(NOT SPOT_BUILD_TOOLS)
  return()
endif()

# Under ThreadSanitizer only (the tsan preset): a short closed-loop evaluation,
# every shipped scenario and method, one trial each, on two worker threads
# (tools/sim/evaluate.cc's pool) with the planner's OpenMP loops inside.
if(CMAKE_CXX_FLAGS MATCHES "sanitize=thread")
  add_test(NAME sim.eval_tsan
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/eval_tsan_test.sh $<TARGET_FILE:spot_cli>)
  set_tests_properties(sim.eval_tsan PROPERTIES LABELS tsan TIMEOUT 900)
endif()

# The fuzz targets (tests/fuzz): their corpora and regressions replayed here;
# the libFuzzer executables with SPOT_FUZZ (fuzz preset).
add_subdirectory(fuzz)

# End-to-end checks of the spot CLI (exit codes, outputs, error messages).
add_test(NAME cli.end_to_end COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/cli_test.sh $<TARGET_FILE:spot_cli>)
# The generated families: spot generate, spot eval --family and their errors.
add_test(NAME cli.family COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/family_cli_test.sh $<TARGET_FILE:spot_cli>)
# spot eval --camera-keep (docs/model.md Y9): bad values, one short run (~10 s).
add_test(NAME cli.keep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/keep_cli_test.sh $<TARGET_FILE:spot_cli>)
# spot eval --faults: the presets, a short faulty run and bad fault values/files.
add_test(NAME cli.faults COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/faults_cli_test.sh $<TARGET_FILE:spot_cli>)

# Every CLI output is written to a temporary file and renamed: failing runs
# (a bad scenario found late, --out that cannot be created after the trial, a
# bad shard, a bad option) keep the earlier outputs byte-identical (~10 s).
add_test(NAME cli.atomic_outputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/atomic_output_test.sh $<TARGET_FILE:spot_cli>)
# spot_soak (docs/performance.md "Soak"): option errors, a 2000-cycle soak's
# report, bounded RSS growth after warm-up (properties, never timings).
add_test(NAME tools.soak COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/soak_test.sh $<TARGET_FILE:spot_soak>)
# Under the sanitizers RSS says nothing about leaks (ASan's quarantine keeps
# freed memory: +120 MiB over the 2000 cycles; LeakSanitizer checks leaks
# there): the RSS bound is checked in release only.
if(SPOT_SANITIZE)
  set_tests_properties(tools.soak PROPERTIES ENVIRONMENT "SPOT_SOAK_SKIP_RSS=sanitizer build")
endif()
# The same with the steady-state allocation bound required: 0 heap
# allocations per cycle outside Embree's rtcCommitScene and steps that threw
# an exception, and inside it at most 3 per commit (the 2 Embree 3.13's BVH
# builder always makes plus its occasional node blocks;
# tests/tools/soak_test.sh, kEmbreePerCommit; docs/performance.md
# "Soak"). SPOT_SOAK_SITES=FILE spot_soak ... lists the call stack of every
# one left. Release only: under ASan only operator new is counted (~7 s).
add_test(NAME tools.soak_strict
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/soak_test.sh $<TARGET_FILE:spot_soak> --strict)
if(SPOT_SANITIZE)
  set_tests_properties(tools.soak_strict PROPERTIES DISABLED TRUE)
endif()

# The benchmark report's logic (regression rule, exponent fit, history) on
# canned JSON: no benchmark runs.
add_test(NAME tools.bench_report
         COMMAND /usr/bin/python3 -m unittest tests/tools/bench_report_test.py
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The mutation check's table (tools/mutation_check.py, docs/testing.md): every
# pattern occurs exactly once in its file, and the table printer and score on
# a canned result. No mutant is built here (each one rebuilds the library).
add_test(NAME tools.mutation_check
         COMMAND /usr/bin/python3 tools/mutation_check.py --self-test
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The format (.clang-format, clang-format 14): fails on any tracked C++ file
# that tools/format.sh would change, naming it. Needs a git checkout (the
# files are git's tracked ones).
if(EXISTS ${PROJECT_SOURCE_DIR}/.git)
  add_test(NAME format.check COMMAND bash tools/format.sh --check
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()

# `spot profile` end to end: report.html's plots drawn in headless Chromium
# (Debian package chromium; the test fails without it), trace.json valid.
add_test(NAME cli.profile_html COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/profile_html_test.sh $<TARGET_FILE:spot_cli>)
set_tests_properties(cli.profile_html PROPERTIES TIMEOUT 300)

# `cmake --install` into a fresh prefix, then a user's project built against
# it with CMake (shared, static) and pkg-config (shared, --static), and the
# exported symbols of libspot.so checked. Needs the default target built
# (both libraries and the CLI). Not registered with
# SPOT_SANITIZE: the sanitizer flags are part of the installed library's link,
# so a consumer built without them cannot link it; the release preset runs it.
if(NOT SPOT_SANITIZE)
  # The default evaluation's digest (tests/tools/eval_digest_test.sh): any
  # change of behaviour is visible and must be deliberate. Release only (FMA
  # contraction depends on the optimisation level) and ~45 s.
  add_test(NAME sim.default_eval_digest
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/eval_digest_test.sh $<TARGET_FILE:spot_cli>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(sim.default_eval_digest PROPERTIES LABELS digest TIMEOUT 600)
  add_test(NAME install.consumer
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR} ${CMAKE_COMMAND} ${CMAKE_CXX_COMPILER} ${CMAKE_GENERATOR}
                   ${CMAKE_INSTALL_LIBDIR})
  set_tests_properties(install.consumer PROPERTIES LABELS install TIMEOUT 300)
else()
  message(STATUS "spot: install.consumer is not registered with SPOT_SANITIZE "
                 "(the installed library carries the sanitizer link flags)")
endif()

# One GoogleTest executable per tests/<domain>/<kernel>_test.cpp, registered
# with CTest test by test.
include(GoogleTest)
file(GLOB_RECURSE SPOT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src IN LISTS SPOT_TEST_SOURCES)
  get_filename_component(stem ${src} NAME_WE)
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(domain ${dir} NAME)
  set(name test_${domain}_${stem})
  add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/common/lsan_suppressions.cc)
  target_compile_options(${name} PRIVATE ${SPOT_WARNINGS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
  # Where the tests find files of the source tree (golden results, scenarios).
  target_compile_definitions(${name} PRIVATE SPOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE spot::spot spot_tools GTest::gtest GTest::gtest_main
                        SUNDIALS::cvodes SUNDIALS::arkode SUNDIALS::nvecserial embree)
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST
                       PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
endforeach()

# End-to-end checks of the spot CLI (exit codes, outputs, error messages).
add_test(NAME cli.end_to_end COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/cli_test.sh $<TARGET_FILE:spot_cli>)
# The generated families: spot generate, spot eval --family and their errors.
add_test(NAME cli.family COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/family_cli_test.sh $<TARGET_FILE:spot_cli>)
# spot eval --faults: the presets, a short faulty run and bad fault values/files.
add_test(NAME cli.faults COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/faults_cli_test.sh $<TARGET_FILE:spot_cli>)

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

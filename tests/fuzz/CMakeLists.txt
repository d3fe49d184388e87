# Fuzz targets (docs/testing.md, "Fuzzing"). Each tests/fuzz/fuzz_<target>.cc
# defines spot::fuzz::<target>_one_input and, unless SPOT_FUZZ_NO_MAIN, the
# libFuzzer entry point.
#  - SPOT_FUZZ=ON (the fuzz preset: clang, ASan + UBSan + fuzzer coverage):
#    one libFuzzer executable fuzz_<target> each, and ctest fuzz.<target>
#    (label fuzz): a bounded, reproducible run, tools/fuzz.sh: a fixed seed and
#    a fixed number of inputs per target (about 25 s each on a quiet machine),
#    so CI tries exactly the inputs a local run tries.
#  - Otherwise (release, asan): test_fuzz_replay, a GoogleTest that runs every
#    target on its seed corpus and its regressions (tests/fuzz/corpus/<target>,
#    tests/fuzz/regressions/<target>), so inputs that once crashed stay fixed
#    under every preset.
set(SPOT_FUZZ_TARGETS scenario npy kernel_inputs planner_step cli)

if(SPOT_FUZZ)
  # Inputs per target of the ctest fuzz runs (SPOT_FUZZ_RUNS in the
  # environment overrides them all).
  set(SPOT_FUZZ_RUNS_scenario 6000)
  set(SPOT_FUZZ_RUNS_npy 15000)
  set(SPOT_FUZZ_RUNS_kernel_inputs 12000)
  set(SPOT_FUZZ_RUNS_planner_step 1000)
  set(SPOT_FUZZ_RUNS_cli 12000)
  foreach(target IN LISTS SPOT_FUZZ_TARGETS)
    set(exe fuzz_${target})
    add_executable(${exe} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${target}.cc)
    if(target STREQUAL "cli")
      target_link_libraries(${exe} PRIVATE spot_cli_commands)
    endif()
    target_include_directories(${exe} PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${exe} PRIVATE spot::spot spot_tools)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    add_test(NAME fuzz.${target}
             COMMAND bash ${PROJECT_SOURCE_DIR}/tools/fuzz.sh $<TARGET_FILE:${exe}> ${target}
                     ${PROJECT_SOURCE_DIR}/tests/fuzz ${SPOT_FUZZ_RUNS_${target}}
                     ${PROJECT_BINARY_DIR}/fuzz-artifacts)
    set_tests_properties(fuzz.${target} PROPERTIES LABELS fuzz TIMEOUT 900)
  endforeach()
  add_custom_target(spot_fuzz_targets)
  foreach(target IN LISTS SPOT_FUZZ_TARGETS)
    add_dependencies(spot_fuzz_targets fuzz_${target})
  endforeach()
else()
  set(sources ${CMAKE_CURRENT_SOURCE_DIR}/replay.cpp
              ${PROJECT_SOURCE_DIR}/tests/common/lsan_suppressions.cc)
  foreach(target IN LISTS SPOT_FUZZ_TARGETS)
    list(APPEND sources ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${target}.cc)
  endforeach()
  add_executable(test_fuzz_replay ${sources})
  target_compile_definitions(test_fuzz_replay PRIVATE SPOT_FUZZ_NO_MAIN
                             SPOT_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  target_include_directories(test_fuzz_replay PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(test_fuzz_replay PRIVATE spot::spot spot_tools spot_cli_commands GTest::gtest
                        GTest::gtest_main)
  gtest_discover_tests(test_fuzz_replay DISCOVERY_MODE PRE_TEST
                       PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
endif()

# Examples of the library used from a user's own code (docs/integration.md).
# They link the shared library, which exports only the spot:: API, so they
# can use nothing but include/spot/. Built with the project; run by CTest.
file(GLOB SPOT_CPP_EXAMPLES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src IN LISTS SPOT_CPP_EXAMPLES)
  get_filename_component(stem ${src} NAME_WE)
  add_executable(spot_example_${stem} ${src})
  target_compile_options(spot_example_${stem} PRIVATE ${SPOT_WARNINGS})
  target_link_libraries(spot_example_${stem} PRIVATE spot::spot_shared)
  if(SPOT_BUILD_TESTS)
    add_test(NAME example.cpp.${stem} COMMAND spot_example_${stem})
    set_tests_properties(example.cpp.${stem} PROPERTIES LABELS example
                         ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
  endif()
endforeach()

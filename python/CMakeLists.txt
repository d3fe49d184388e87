# The Python module `spot` (pybind11): the kernels and the Planner (spot._core)
# and the simulator (spot._core.sim, re-exported as spot.sim). Built into
# ${CMAKE_BINARY_DIR}/python/spot, so that
#   PYTHONPATH=build/release/python /usr/bin/python3 -c "import spot; print(spot.version())"
# works from the build tree; `cmake --install` puts the package into the
# interpreter's site-packages below the install prefix. See docs/python.md.
#
# Debian's interpreter, numpy and pybind11 (tools/install-deps.sh), not the
# first python3 on PATH: the extension must match the interpreter that loads it.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the spot module")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(NOT Python3_FOUND)
  message(STATUS "spot: Python 3 development files not found, the Python module is skipped")
  return()
endif()
find_package(pybind11 2.6 CONFIG QUIET
             HINTS /usr/lib/python3/dist-packages/pybind11/share/cmake/pybind11)
if(NOT pybind11_FOUND)
  message(STATUS "spot: pybind11 not found, the Python module is skipped "
                 "(install pybind11-dev python3-pybind11)")
  return()
endif()
message(STATUS "spot: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION})")

set(SPOT_PY_DIR ${CMAKE_CURRENT_BINARY_DIR}/spot)
pybind11_add_module(spot_python MODULE
  src/module.cc src/kernels.cc src/planner.cc src/sim.cc)
set_target_properties(spot_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${SPOT_PY_DIR}
  CXX_VISIBILITY_PRESET hidden)
target_compile_options(spot_python PRIVATE ${SPOT_WARNINGS})
target_link_libraries(spot_python PRIVATE spot::spot spot_tools)

# The pure-Python part of the package, copied next to the extension.
set(SPOT_PY_SOURCES __init__.py sim.py __init__.pyi py.typed)
foreach(f IN LISTS SPOT_PY_SOURCES)
  add_custom_command(OUTPUT ${SPOT_PY_DIR}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/package/spot/${f} ${SPOT_PY_DIR}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package/spot/${f})
  list(APPEND SPOT_PY_OUTPUTS ${SPOT_PY_DIR}/${f})
endforeach()
add_custom_target(spot_python_files ALL DEPENDS ${SPOT_PY_OUTPUTS})
add_dependencies(spot_python spot_python_files)

# site-packages relative to the install prefix (site_dir.py; Debian:
# lib/python3.11/dist-packages below /usr/local).
if(NOT DEFINED SPOT_PYTHON_INSTALL_DIR)
  execute_process(COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/site_dir.py
    OUTPUT_VARIABLE _spot_py_rel OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(_spot_py_rel STREQUAL "")
    set(_spot_py_rel ${Python3_SITEARCH})
  endif()
  set(SPOT_PYTHON_INSTALL_DIR ${_spot_py_rel} CACHE STRING
      "Where cmake --install puts the spot package (relative: below CMAKE_INSTALL_PREFIX)")
endif()
install(TARGETS spot_python LIBRARY DESTINATION ${SPOT_PYTHON_INSTALL_DIR}/spot)
install(FILES ${SPOT_PY_OUTPUTS} DESTINATION ${SPOT_PYTHON_INSTALL_DIR}/spot)

if(SPOT_BUILD_TESTS)
  add_test(NAME python_tests
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})  # not python/: its spot/ lacks _core
  set_tests_properties(python_tests PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};SPOT_CLI=$<TARGET_FILE:spot_cli>;MPLBACKEND=Agg"
    TIMEOUT 900)
endif()

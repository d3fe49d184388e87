# Writes build_info.cc (commit, dirty flag, compiler, flags) for the tools'
# reports. Run at every build by the spot_build_info target; the file is
# rewritten only when its content changes, so nothing relinks needlessly.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${SOURCE_DIR}
                OUTPUT_VARIABLE SPOT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR SPOT_COMMIT STREQUAL "")
  set(SPOT_COMMIT "unknown")
endif()
execute_process(COMMAND git status --porcelain --untracked-files=no WORKING_DIRECTORY ${SOURCE_DIR}
                OUTPUT_VARIABLE dirty OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(dirty STREQUAL "")
  set(SPOT_DIRTY "false")
else()
  set(SPOT_DIRTY "true")
endif()
configure_file(${SOURCE_DIR}/tools/common/build_info.cc.in ${OUTPUT} @ONLY)

# SPDX-License-Identifier: MIT
# One command-line convention for every tool (editor_tools/lib/common/cli.h), checked on each:
#   tool_cli_<tool>_help      --help: exit 0, the usage on stdout, nothing on stderr
#   tool_cli_<tool>_version   --version: exit 0, Flinch's release and the archive formats on stdout
#   tool_cli_<tool>_bad_usage an unknown option: exit 2, stderr names it and points at --help
# flinch-bake's merge and train commands are checked the same way. run_cli.cmake checks the exit
# code and the streams (CTest ignores the exit code once PASS_REGULAR_EXPRESSION is set).
if(NOT TARGET flinch-bake)
  return()
endif()

function(flinch_tool_cli_tests tool target)
  string(REPLACE " " "_" id "${tool}")
  set(exe $<TARGET_FILE:${target}>)
  set(run ${CMAKE_COMMAND} -DEXE=${exe} "-DPREFIX=${ARGN}")
  set(script -P ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/run_cli.cmake)  # after the -D's, or unseen
  add_test(NAME tool_cli_${id}_help COMMAND ${run} -DARG=--help -DEXPECT=0 ${script})
  add_test(NAME tool_cli_${id}_version COMMAND ${run} -DARG=--version -DEXPECT=0 ${script})
  add_test(NAME tool_cli_${id}_bad_usage
    COMMAND ${run} -DARG=--no-such-option -DEXPECT=2 ${script})
  set_tests_properties(tool_cli_${id}_help PROPERTIES LABELS "tools"
    PASS_REGULAR_EXPRESSION "CLI OK.*Usage:.*${tool}.*-h, --help.*--version")
  set_tests_properties(tool_cli_${id}_version PROPERTIES LABELS "tools"
    PASS_REGULAR_EXPRESSION
      "CLI OK.*${tool} ${PROJECT_VERSION}\n\\.flib reads version 1, writes version 1\n\\.fcls reads versions 2, 3, writes version 3\n\\.fobs reads version 1, writes version 1")
  set_tests_properties(tool_cli_${id}_bad_usage PROPERTIES LABELS "tools"
    PASS_REGULAR_EXPRESSION "CLI OK.*${tool}: Option .no-such-option. does not exist; see --help")
endfunction()

foreach(name import inspect author bake eval synth)
  flinch_tool_cli_tests("flinch-${name}" flinch-${name})
endforeach()
flinch_tool_cli_tests("flinch-bake merge" flinch-bake merge)
flinch_tool_cli_tests("flinch-bake train" flinch-bake train)

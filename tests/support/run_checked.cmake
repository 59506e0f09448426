# SPDX-License-Identifier: MIT
# For the check scripts that CTest runs with cmake -P, which read another program's output.
# run_checked(<test> <out-var> <command> [<arg>...]): runs the command and sets <out-var> to its
# standard output, or stops the script with the test's name, the command line, its exit code and
# its error output, so that a missing or broken tool is reported as such and not as a finding.
function(run_checked test out_var)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc STREQUAL "0")
    list(JOIN ARGN " " command)
    message(FATAL_ERROR "${test}: ${command} failed (${rc}):\n${err}")
  endif()
  set(${out_var} "${out}" PARENT_SCOPE)
endfunction()

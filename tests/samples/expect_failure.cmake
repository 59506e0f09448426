# SPDX-License-Identifier: MIT
# Runs PROGRAM with ARGS ("|"-separated) and passes only if it exits non-zero and its output
# matches EXPECT. (CTest's PASS_REGULAR_EXPRESSION alone ignores the exit code.)
string(REPLACE "|" ";" args "${ARGS}")
execute_process(COMMAND "${PROGRAM}" ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out
  ERROR_VARIABLE err)
message("${out}${err}")
if(rc EQUAL 0)
  message(FATAL_ERROR "${PROGRAM} exited 0; it should have failed")
endif()
if(NOT "${out}${err}" MATCHES "${EXPECT}")
  message(FATAL_ERROR "${PROGRAM} failed (${rc}) without printing '${EXPECT}'")
endif()

# SPDX-License-Identifier: MIT
# Runs one tool with one argument and prints "CLI OK" and its output when the exit code is the
# expected one and the output went to the right stream: stdout for a success (with stderr empty),
# stderr for a failure (with stdout empty).
#   -DEXE=<tool> [-DPREFIX=<command>] -DARG=<argument> -DEXPECT=<exit code>
set(args ${PREFIX} ${ARG})
execute_process(COMMAND "${EXE}" ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("exit code: ${rc}")
if(NOT rc EQUAL EXPECT)
  message("UNEXPECTED EXIT CODE ${rc} (wanted ${EXPECT})\nstdout:\n${out}\nstderr:\n${err}")
elseif(EXPECT EQUAL 0 AND (out STREQUAL "" OR NOT err STREQUAL ""))
  message("WRONG STREAM: a success prints on stdout only\nstdout:\n${out}\nstderr:\n${err}")
elseif(NOT EXPECT EQUAL 0 AND (err STREQUAL "" OR NOT out STREQUAL ""))
  message("WRONG STREAM: a failure prints on stderr only\nstdout:\n${out}\nstderr:\n${err}")
else()
  message("CLI OK\n${out}${err}")
endif()

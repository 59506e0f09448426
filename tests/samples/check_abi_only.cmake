# SPDX-License-Identifier: MIT
# Run by the CTest test sample_idle_host_abi_only:
#   cmake -DNM=<nm> -DREADELF=<readelf> -DPROGRAM=<idle_host> -P this
# The sample must reach Flinch through libflinch.so alone. A static copy of the runtime or of the
# editor tools linked into it (directly or through a library) would define C++ symbols of the
# flinch:: namespace in the executable: any such symbol fails the test, listed. As a check that
# the symbol table was read at all, the sample's own file writers (sample_files::) must be there,
# and libflinch.so must be a NEEDED library of the program.
if(NOT NM OR NOT READELF OR NOT EXISTS "${PROGRAM}")
  message(FATAL_ERROR "sample_idle_host_abi_only: needs -DNM, -DREADELF and an existing "
    "-DPROGRAM (got '${NM}', '${READELF}', '${PROGRAM}')")
endif()

include(${CMAKE_CURRENT_LIST_DIR}/../support/run_checked.cmake)
run_checked(sample_idle_host_abi_only symbols "${NM}" -C --defined-only "${PROGRAM}")
string(REPLACE "\n" ";" lines "${symbols}")
set(runtime_symbols "")
set(writer_symbols 0)
foreach(line IN LISTS lines)
  # The name follows "<value> <type> "; "flinch::" at its start or after a qualifier or a
  # template bracket is code of the flinch namespace (flinch_ C symbols are imports: undefined).
  if(line MATCHES "^[0-9a-fA-F]* *[A-Za-z] (.*)$")
    set(name "${CMAKE_MATCH_1}")
    if(name MATCHES "(^|[^A-Za-z0-9_])flinch::")
      list(APPEND runtime_symbols "${name}")
    elseif(name MATCHES "sample_files::")
      math(EXPR writer_symbols "${writer_symbols} + 1")
    endif()
  endif()
endforeach()
list(LENGTH runtime_symbols count)
if(count GREATER 0)
  list(SUBLIST runtime_symbols 0 20 first)
  list(JOIN first "\n  " shown)
  message(FATAL_ERROR "sample_idle_host_abi_only: ${PROGRAM} defines ${count} symbols of the "
    "flinch:: namespace, so it links a copy of the runtime or the tools beside libflinch.so:\n  ${shown}")
endif()

if(writer_symbols EQUAL 0)
  message(FATAL_ERROR "sample_idle_host_abi_only: no sample_files:: symbol in ${PROGRAM}; "
    "was the symbol table read (stripped binary)?")
endif()
run_checked(sample_idle_host_abi_only dynamic "${READELF}" -d "${PROGRAM}")
if(NOT dynamic MATCHES "NEEDED[^\n]*libflinch\\.so")
  message(FATAL_ERROR "sample_idle_host_abi_only: ${PROGRAM} does not load libflinch.so:\n${dynamic}")
endif()
message(STATUS "sample_idle_host_abi_only: ${writer_symbols} sample_files symbols, no flinch:: "
  "symbol, libflinch.so needed")

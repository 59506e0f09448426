# SPDX-License-Identifier: MIT
# Run by the CTest test abi_exports_only_flinch: cmake -DNM=<nm> -DLIBRARY=<libflinch.so> -P this
# Fails, listing them, if any defined dynamic symbol of LIBRARY does not start with "flinch_", or if
# it exports no flinch_ symbol at all. Every symbol type that is code or data counts (text, data,
# read-only data, bss, weak, unique, indirect function, common). Only absolute symbols (type A) are
# not checked: they hold no code or data (a version node of the version script shows up as one).
foreach(var NM LIBRARY)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "abi_exports_only_flinch: ${var} is not set")
  endif()
endforeach()
if(NOT EXISTS "${LIBRARY}")
  message(FATAL_ERROR "abi_exports_only_flinch: ${LIBRARY} does not exist")
endif()

include(${CMAKE_CURRENT_LIST_DIR}/../support/run_checked.cmake)
run_checked(abi_exports_only_flinch out "${NM}" -D --defined-only "${LIBRARY}")

set(exported "")
set(offending "")
set(unparsed "")
string(REPLACE "\n" ";" lines "${out}")
foreach(line IN LISTS lines)
  if(line STREQUAL "")
    continue()
  endif()
  # "<value> <type> <name>", the value may be blank; a versioned name ends in @VERSION or @@VERSION.
  if(NOT line MATCHES "^([0-9a-fA-F]*) +([A-Za-z]) +([^ ]+)$")
    list(APPEND unparsed "${line}")
    continue()
  endif()
  set(type "${CMAKE_MATCH_2}")
  set(name "${CMAKE_MATCH_3}")
  if(type STREQUAL "A")
    continue()
  endif()
  if(name MATCHES "^flinch_")
    list(APPEND exported "${name}")
  else()
    list(APPEND offending "${type} ${name}")
  endif()
endforeach()

if(unparsed)
  list(JOIN unparsed "\n  " text)
  message(FATAL_ERROR "abi_exports_only_flinch: cannot read these lines of nm's output:\n  ${text}")
endif()
if(offending)
  list(LENGTH offending count)
  list(JOIN offending "\n  " text)
  message(FATAL_ERROR "abi_exports_only_flinch: ${LIBRARY} exports ${count} symbol(s) without "
    "the flinch_ prefix (type name):\n  ${text}\nOnly flinch_* may leave the library: check "
    "plugin/flinch.map and the visibility of the code that defines them.")
endif()
if(NOT exported)
  message(FATAL_ERROR "abi_exports_only_flinch: ${LIBRARY} exports no flinch_ symbol at all")
endif()
list(LENGTH exported count)
message(STATUS "abi_exports_only_flinch: ${count} symbols, all flinch_*")

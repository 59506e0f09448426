# SPDX-License-Identifier: MIT
# The libFuzzer targets (FLINCH_FUZZ=ON, clang): one executable per input a studio feeds Flinch.
# ./flinch.sh fuzz [seconds] builds build-fuzz/ and runs each, seeded from tests/data; the inputs
# that ever crashed one are kept in tests/fuzz/regressions/<target>/ and replayed by the normal
# test suite (tests/fuzz/fuzz_regression_tests.cpp).
if(NOT FLINCH_BUILD_TOOLS)
  message(FATAL_ERROR "FLINCH_FUZZ needs the editor tools (FLINCH_BUILD_TOOLS=ON)")
endif()

function(flinch_fuzz_target name source number)
  add_executable(${name} ${CMAKE_CURRENT_LIST_DIR}/${source})
  target_compile_definitions(${name} PRIVATE FLINCH_FUZZ_TARGET=${number})
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/fuzz)
  flinch_set_warnings(${name})
endfunction()

flinch_fuzz_target(fuzz_flib fuzz_archives.cpp 1 flinch_tools)
flinch_fuzz_target(fuzz_fcls fuzz_archives.cpp 2 flinch_tools)
flinch_fuzz_target(fuzz_fobs fuzz_archives.cpp 3 flinch_tools)
flinch_fuzz_target(fuzz_bake_config fuzz_json.cpp 1 flinch_tools)
flinch_fuzz_target(fuzz_role_map fuzz_json.cpp 2 flinch_tools)
flinch_fuzz_target(fuzz_import fuzz_import.cpp 0 flinch_tools)
flinch_fuzz_target(fuzz_capi_load fuzz_capi_load.cpp 0 flinch::flinch)

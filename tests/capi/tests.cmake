# SPDX-License-Identifier: MIT
# capi_tests: the C ABI driven through the shared library itself (flinch-capi-tests links
# libflinch.so), so handles, hooks and errors are checked exactly as a host sees them. It also
# links the static runtime to write the .flib archives it loads: the shared library hides every
# runtime symbol behind its version script, so the two copies never meet. The sources are named
# *_suite.cpp so that the */*_tests.cpp glob of flinch-tests does not pick them up; every
# tests/capi/*_suite.cpp is part of it, so a new suite runs in the Release and the sanitizer
# builds alike. The axes conversion is internal to the plugin (not exported): its unit tests
# compile plugin/src/axes.cpp into the test program.
if(TARGET flinch)
  find_package(Threads REQUIRED)
  file(GLOB FLINCH_CAPI_SUITES CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/*_suite.cpp)
  # The samples' BVH reader and walk cycle (plain C++) are the host animation of the host-driven
  # suite, compiled in so that the tests do not need the samples to be configured.
  add_executable(flinch-capi-tests ${CMAKE_CURRENT_LIST_DIR}/../main.cpp ${FLINCH_CAPI_SUITES}
    ${PROJECT_SOURCE_DIR}/plugin/src/axes.cpp
    ${PROJECT_SOURCE_DIR}/samples/common/bvh_reader.cpp
    ${PROJECT_SOURCE_DIR}/samples/common/walk_cycle.cpp)
  target_link_libraries(flinch-capi-tests PRIVATE flinch flinch_runtime doctest::doctest
    Threads::Threads)
  target_include_directories(flinch-capi-tests PRIVATE ${PROJECT_SOURCE_DIR}/tests
    ${PROJECT_SOURCE_DIR}/plugin/src ${PROJECT_SOURCE_DIR}/samples)
  # The committed assets (assets/default.flib and .fcls) are found from the source tree, as
  # tests/support/default_library.h does for flinch-tests.
  target_compile_definitions(flinch-capi-tests PRIVATE FLINCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(FLINCH_SANITIZE OR FLINCH_TSAN)
    # As for flinch-tests: long randomised suites may run a shorter sample under the sanitizers.
    target_compile_definitions(flinch-capi-tests PRIVATE FLINCH_SANITIZED_TESTS=1)
  endif()
  flinch_set_warnings(flinch-capi-tests)
  add_test(NAME capi_tests COMMAND flinch-capi-tests --force-colors=0)
  set_tests_properties(capi_tests PROPERTIES LABELS "abi")
endif()

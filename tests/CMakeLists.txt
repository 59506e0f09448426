# SPDX-License-Identifier: MIT
# One doctest executable (tests/<area>/<thing>_tests.cpp, a TEST_SUITE each), registered with CTest,
# plus the C ABI checks, the package-consumer check and the benchmarks. Without the editor tools
# (FLINCH_BUILD_TOOLS=OFF) it needs none of their dependencies: a test file that uses tools code
# guards itself with FLINCH_HAVE_TOOLS, and a tests.cmake that runs a tool returns early when the
# tool is not a target.
find_package(doctest REQUIRED)

file(GLOB FLINCH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*_tests.cpp)
# The samples' BVH reader and walk cycle are plain C++: the walking tests drive a character with
# the same host animation the walking_host sample does.
add_executable(flinch-tests main.cpp ${FLINCH_TEST_SOURCES}
  ${PROJECT_SOURCE_DIR}/samples/common/bvh_reader.cpp
  ${PROJECT_SOURCE_DIR}/samples/common/walk_cycle.cpp)
target_link_libraries(flinch-tests PRIVATE flinch_runtime doctest::doctest)
if(FLINCH_BUILD_TOOLS)
  target_link_libraries(flinch-tests PRIVATE flinch_tools)
  target_compile_definitions(flinch-tests PRIVATE FLINCH_HAVE_TOOLS=1)
else()
  # Without the tools a test file keeps only its runtime cases, so a helper that only its tools
  # cases call (make_data in selection/classifier_tests.cpp) is left unused there.
  target_compile_options(flinch-tests PRIVATE -Wno-unused-function)
endif()
target_include_directories(flinch-tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/samples)
target_compile_definitions(flinch-tests PRIVATE
  FLINCH_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  FLINCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FLINCH_BINARY_DIR="${PROJECT_BINARY_DIR}")
if(FLINCH_SANITIZE OR FLINCH_TSAN)
  # Long randomised suites run a shorter sample under the ~20x slower sanitizer build.
  target_compile_definitions(flinch-tests PRIVATE FLINCH_SANITIZED_TESTS=1)
endif()
flinch_set_warnings(flinch-tests)
add_test(NAME unit_tests COMMAND flinch-tests --force-colors=0)

file(GLOB FLINCH_TEST_CMAKE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/tests.cmake)
foreach(f ${FLINCH_TEST_CMAKE})
  include(${f})
endforeach()

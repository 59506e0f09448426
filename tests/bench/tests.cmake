# SPDX-License-Identifier: MIT
# Google Benchmark programs: flinch-bench, from every tests/bench/*_bench.cpp (one file per area:
# anim_bench.cpp, import_bench.cpp, ...). Built when FLINCH_BUILD_BENCHMARKS is ON and
# find_package(benchmark) succeeds (Debian: libbenchmark-dev). A bench file that needs the editor
# tools guards itself with FLINCH_HAVE_TOOLS.
#   bench_smoke  runs every benchmark briefly, so that none of them rots unnoticed
if(NOT FLINCH_BUILD_BENCHMARKS)
  return()
endif()
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "flinch: Google Benchmark not found (libbenchmark-dev); flinch-bench is not built")
  return()
endif()

file(GLOB FLINCH_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/*_bench.cpp)
if(NOT TARGET flinch)
  list(FILTER FLINCH_BENCH_SOURCES EXCLUDE REGEX "/capi_[a-z_]*bench\\.cpp$")
endif()
add_executable(flinch-bench ${FLINCH_BENCH_SOURCES})
target_link_libraries(flinch-bench PRIVATE flinch_runtime benchmark::benchmark_main)
if(TARGET flinch_tools)
  target_link_libraries(flinch-bench PRIVATE flinch_tools)
  target_compile_definitions(flinch-bench PRIVATE FLINCH_HAVE_TOOLS=1)
endif()
# The C ABI benchmarks call libflinch.so as a host does; its version script hides the runtime's
# symbols, so its copy of the runtime never meets the static one.
if(TARGET flinch)
  target_link_libraries(flinch-bench PRIVATE flinch)
  # The host animation of capi_host_bench.cpp: the samples' BVH reader and walk cycle.
  target_sources(flinch-bench PRIVATE ${PROJECT_SOURCE_DIR}/samples/common/bvh_reader.cpp
    ${PROJECT_SOURCE_DIR}/samples/common/walk_cycle.cpp)
  target_include_directories(flinch-bench PRIVATE ${PROJECT_SOURCE_DIR}/samples)
endif()
target_include_directories(flinch-bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(flinch-bench PRIVATE
  FLINCH_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
  FLINCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
flinch_set_warnings(flinch-bench)

add_test(NAME bench_smoke
  COMMAND flinch-bench --benchmark_min_time=0.01 --benchmark_filter=.)
set_tests_properties(bench_smoke PROPERTIES LABELS "bench")

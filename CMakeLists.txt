# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.25)
project(flinch VERSION 0.7.0 LANGUAGES C CXX)

# Tests, tools and samples are built by default only when Flinch is the top-level project, so an
# engine that adds Flinch with add_subdirectory() gets the libraries alone.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(FLINCH_IS_TOP_LEVEL ON)
else()
  set(FLINCH_IS_TOP_LEVEL OFF)
endif()

option(FLINCH_BUILD_TOOLS "Build the editor tools (needs Assimp and libsvm)" ${FLINCH_IS_TOP_LEVEL})
option(FLINCH_BUILD_TESTS "Build the tests" ${FLINCH_IS_TOP_LEVEL})
option(FLINCH_BUILD_SAMPLES "Build the samples" ${FLINCH_IS_TOP_LEVEL})
option(FLINCH_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${FLINCH_IS_TOP_LEVEL})
option(FLINCH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FLINCH_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; ASan and UBSan on)" OFF)
option(FLINCH_TSAN "Build with ThreadSanitizer (./flinch.sh tsan: the multi-threaded tests)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_C_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(FlinchWarnings)
include(GNUInstallDirs)

if(FLINCH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(FLINCH_TSAN)
  if(FLINCH_SANITIZE OR FLINCH_FUZZ)
    message(FATAL_ERROR "FLINCH_TSAN cannot be combined with FLINCH_SANITIZE or FLINCH_FUZZ")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(FLINCH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FLINCH_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Every library is instrumented for the fuzzer's coverage; only the targets link its main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# --- dependencies (all from Debian 12 packages; see flinch.sh) -----------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# Module mode on purpose: Debian's BulletConfig.cmake has relative paths and names a library the
# package does not ship (see docs/decisions.md).
find_package(Bullet REQUIRED)
find_path(LBFGSPP_INCLUDE_DIR LBFGS.h REQUIRED)
# JSON (nlohmann_json), Assimp, libsvm and Cairo are the editor tools' own: editor_tools/ looks them
# up, so an engine that builds Flinch with FLINCH_BUILD_TOOLS=OFF needs none of them installed.

add_library(flinch_bullet INTERFACE)
target_include_directories(flinch_bullet SYSTEM INTERFACE ${BULLET_INCLUDE_DIRS})
target_link_libraries(flinch_bullet INTERFACE ${BULLET_LIBRARIES})

add_subdirectory(runtime)
add_subdirectory(plugin)
if(FLINCH_BUILD_TOOLS)
  add_subdirectory(editor_tools)
endif()
if(FLINCH_FUZZ)
  include(tests/fuzz/fuzz.cmake)
endif()
if(FLINCH_BUILD_TOOLS AND EXISTS ${PROJECT_SOURCE_DIR}/assets/CMakeLists.txt)
  add_subdirectory(assets)  # regenerates the embedded default library from its sources
endif()
if(FLINCH_BUILD_SAMPLES AND EXISTS ${PROJECT_SOURCE_DIR}/samples/CMakeLists.txt)
  add_subdirectory(samples)
endif()
if(FLINCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# --- install + package config, so that find_package(flinch) works --------------------------------
include(CMakePackageConfigHelpers)
if(TARGET flinch)
install(TARGETS flinch EXPORT flinchTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY plugin/include/flinch DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT flinchTargets NAMESPACE flinch:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flinch)
configure_package_config_file(cmake/flinchConfig.cmake.in
  ${PROJECT_BINARY_DIR}/flinchConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flinch)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/flinchConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/flinchConfig.cmake ${PROJECT_BINARY_DIR}/flinchConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flinch)
endif()

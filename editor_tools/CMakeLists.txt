# SPDX-License-Identifier: MIT
# libflinch_tools (import, bake, reports) and the command-line tools. Offline only: a game never
# links this. Its dependencies are looked up here, not at the top, so that a build without the
# tools (FLINCH_BUILD_TOOLS=OFF) neither needs nor finds them.
find_package(nlohmann_json 3.10 REQUIRED)
find_package(assimp REQUIRED)
find_package(ZLIB REQUIRED)  # the FBX screen inflates compressed curve arrays
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
find_path(LIBSVM_INCLUDE_DIR libsvm/svm.h REQUIRED)
find_library(LIBSVM_LIBRARY svm REQUIRED)

file(GLOB_RECURSE FLINCH_TOOLS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lib/*.cpp)
add_library(flinch_tools STATIC ${FLINCH_TOOLS_SOURCES})
add_library(flinch::tools ALIAS flinch_tools)
target_link_libraries(flinch_tools PUBLIC flinch_runtime nlohmann_json::nlohmann_json
  PRIVATE assimp::assimp ZLIB::ZLIB PkgConfig::CAIRO ${LIBSVM_LIBRARY})
target_include_directories(flinch_tools SYSTEM PRIVATE ${LIBSVM_INCLUDE_DIR})
# --version of every tool (editor_tools/lib/common/cli.h).
target_compile_definitions(flinch_tools PRIVATE FLINCH_RELEASE_VERSION="${PROJECT_VERSION}")
flinch_set_warnings(flinch_tools)

# Each tool is editor_tools/<name>/main.cpp and becomes flinch-<name>.
file(GLOB FLINCH_TOOL_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${FLINCH_TOOL_DIRS})
  get_filename_component(name ${dir} NAME)
  if(IS_DIRECTORY ${dir} AND NOT name STREQUAL "lib" AND EXISTS ${dir}/main.cpp)
    file(GLOB tool_sources CONFIGURE_DEPENDS ${dir}/*.cpp)
    add_executable(flinch-${name} ${tool_sources})
    target_link_libraries(flinch-${name} PRIVATE flinch_tools)
    flinch_set_warnings(flinch-${name})
  endif()
endforeach()

# flinch-bake --mpi, when OpenMPI (Debian's libopenmpi-dev) is present.
find_package(MPI COMPONENTS C)
if(MPI_C_FOUND AND TARGET flinch-bake)
  target_link_libraries(flinch-bake PRIVATE MPI::MPI_C)
  target_compile_definitions(flinch-bake PRIVATE FLINCH_HAVE_MPI=1)
endif()

# SPDX-License-Identifier: MIT
# Hosts that use Flinch through its C ABI only: flinch.h and libflinch.so, nothing of the runtime
# or the editor tools. idle_host writes its glTF (the skinned model it reads, too), BVH and PNG files with flinch_sample_files
# (samples/common), which works on the plain numbers the ABI hands out and has no dependency of
# its own (it encodes PNG itself), so the samples build wherever libflinch.so does, the
# runtime-only configuration (FLINCH_BUILD_TOOLS=OFF) included.
if(NOT TARGET flinch)
  return()
endif()

add_executable(hello_flinch hello_flinch/hello_flinch.c)
target_link_libraries(hello_flinch PRIVATE flinch)
set_target_properties(hello_flinch PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)

file(GLOB FLINCH_SAMPLE_FILES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cpp)
add_library(flinch_sample_files STATIC ${FLINCH_SAMPLE_FILES_SOURCES})
target_include_directories(flinch_sample_files PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
flinch_set_warnings(flinch_sample_files)

add_executable(idle_host idle_host/main.cpp)
target_link_libraries(idle_host PRIVATE flinch flinch_sample_files)
flinch_set_warnings(idle_host)

# walking_host: the game walks the character with a mocap walk cycle and flies its own balls.
add_executable(walking_host walking_host/main.cpp)
target_link_libraries(walking_host PRIVATE flinch flinch_sample_files)
flinch_set_warnings(walking_host)
# godot_arena_assets: the Godot arena's CesiumMan with Flinch's idle as one of its animations.
add_executable(godot_arena_assets godot_arena_assets/main.cpp)
target_link_libraries(godot_arena_assets PRIVATE flinch flinch_sample_files)
flinch_set_warnings(godot_arena_assets)
# Their CTest runs are registered in tests/samples/tests.cmake (after enable_testing()).

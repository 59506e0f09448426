# SPDX-License-Identifier: MIT
# The Godot plugin (plugin/godot), in Godot itself:
#   godot_arena_anticipate  CesiumMan in a FlinchWorld, three throws: the signals come, the bones
#                           move away from the idle and come back (run_arena.sh, headless)
#   godot_arena_bad_input   a missing library and an unmappable Skeleton: Godot errors name them,
#                           nothing crashes
#   godot_plugin_abi        the library needs libflinch.so's flinch_* symbols and libc/libm only
#   godot_editor_bake       the editor's bake action: its entry point (addons/flinch/bake.gd)
#                           headless on CesiumMan, errors, cancel and resume, the baked files
#                           loaded and anticipating; then the action pressed in the editor itself
#                           (run_editor_bake.sh, about 20 s)
# Not under the sanitizers: godot3-server is not instrumented, and cannot load a library that is.
if(NOT TARGET flinch_godot OR FLINCH_SANITIZE)
  return()
endif()
find_program(FLINCH_GODOT3_SERVER godot3-server REQUIRED)
foreach(scenario anticipate bad_input)
  add_test(NAME godot_arena_${scenario}
    COMMAND ${CMAKE_CURRENT_LIST_DIR}/run_arena.sh ${FLINCH_GODOT_ADDON} ${PROJECT_SOURCE_DIR}
            ${CMAKE_BINARY_DIR}/godot/arena_test ${scenario})
  # One project directory: its glTF import is shared.
  set_tests_properties(godot_arena_${scenario} PROPERTIES LABELS godot
                       RESOURCE_LOCK godot_arena_project TIMEOUT 600)
endforeach()
add_test(NAME godot_plugin_abi
  COMMAND ${CMAKE_COMMAND} -DLIBRARY=$<TARGET_FILE:flinch_godot>
          -P ${CMAKE_CURRENT_LIST_DIR}/check_plugin_abi.cmake)
set_tests_properties(godot_plugin_abi PROPERTIES LABELS "godot;abi")
# Needs the tools, which the addon's tools_path.txt names.
if(TARGET flinch-bake)
  add_test(NAME godot_editor_bake
    COMMAND ${CMAKE_CURRENT_LIST_DIR}/run_editor_bake.sh ${FLINCH_GODOT_ADDON}
            ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/godot/editor_bake_test)
  set_tests_properties(godot_editor_bake PROPERTIES LABELS godot TIMEOUT 300)
endif()

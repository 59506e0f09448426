# SPDX-License-Identifier: MIT
# The Godot plugin (plugin/godot), in Godot itself:
#   godot_arena_anticipate  CesiumMan in a FlinchWorld, three throws: the signals come, the bones
#                           move away from the idle and come back (run_arena.sh, headless)
#   godot_arena_rigid_body  the balls are RigidBodies of Godot's physics (FlinchWorld.track_body),
#                           their contacts with bone colliders reported as hits
#   godot_arena_bad_input   a missing library and an unmappable Skeleton: Godot errors name them,
#                           nothing crashes
#   godot_arena_render      samples/godot_arena rendered in Godot (GLES3 under Xvfb) for two
#                           throws: frames of each anticipation differ from the idle frame where
#                           the character is (render_check.gd)
#   godot_plugin_abi        the library needs libflinch.so's flinch_* symbols and libc/libm only
# Not under the sanitizers: godot3-server is not instrumented, and cannot load a library that is.
if(NOT TARGET flinch_godot OR FLINCH_SANITIZE)
  return()
endif()
find_program(FLINCH_GODOT3_SERVER godot3-server REQUIRED)
foreach(scenario anticipate rigid_body bad_input)
  add_test(NAME godot_arena_${scenario}
    COMMAND ${CMAKE_CURRENT_LIST_DIR}/run_arena.sh ${FLINCH_GODOT_ADDON} ${PROJECT_SOURCE_DIR}
            ${CMAKE_BINARY_DIR}/godot/arena_test ${scenario})
  # One project directory: its glTF import is shared.
  set_tests_properties(godot_arena_${scenario} PROPERTIES LABELS godot
                       RESOURCE_LOCK godot_arena_project TIMEOUT 600)
endforeach()
find_program(FLINCH_GODOT3 godot3 REQUIRED)
find_program(FLINCH_XVFB_RUN xvfb-run REQUIRED)
add_test(NAME godot_arena_render
  COMMAND ${CMAKE_CURRENT_LIST_DIR}/run_render.sh ${FLINCH_GODOT_ADDON} ${PROJECT_SOURCE_DIR}
          ${CMAKE_BINARY_DIR}/godot/arena_render $<TARGET_FILE:godot_arena_assets>)
set_tests_properties(godot_arena_render PROPERTIES LABELS godot TIMEOUT 600)
add_test(NAME godot_plugin_abi
  COMMAND ${CMAKE_COMMAND} -DLIBRARY=$<TARGET_FILE:flinch_godot>
          -P ${CMAKE_CURRENT_LIST_DIR}/check_plugin_abi.cmake)
set_tests_properties(godot_plugin_abi PROPERTIES LABELS "godot;abi")

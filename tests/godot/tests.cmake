# SPDX-License-Identifier: MIT
# The Godot plugin (plugin/godot), in Godot itself:
#   godot_arena_anticipate  CesiumMan in a FlinchWorld, three throws: the signals come, the bones
#                           move away from the idle and come back (run_arena.sh, headless)
#   godot_arena_animation   the same while CesiumMan follows its own walk in place, moved along
#                           at the walk's speed
#   godot_arena_own_idle    the same with CesiumMan following an idle animation of its own
#                           (Flinch's idle written into the model by godot_arena_assets)
#   godot_arena_rigid_body  the balls are RigidBodies of Godot's physics (FlinchWorld.track_body),
#                           their contacts with bone colliders reported as hits, each followed by
#                           the world's hit reaction (the reacted signal)
#   godot_arena_bad_input   a missing library, missing or unreadable hit reactions, an unmappable
#                           Skeleton and (with the tools) a classifier that does not fit its
#                           library: Godot errors name them, nothing crashes, the model's own walk
#                           plays on
#   godot_arena_render      samples/godot_arena rendered in Godot (GLES3 under Xvfb) for two
#                           throws: frames of each anticipation differ from the idle frame where
#                           the character is (render_check.gd)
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
# A library the default classifier was not baked on (the default clips without their mirror
# images), for bad_input's unfit classifier; authored by the tools, so only where they are built.
set(FLINCH_GODOT_OTHER_LIBRARY -)
if(TARGET flinch-author)
  set(FLINCH_GODOT_OTHER_LIBRARY ${CMAKE_BINARY_DIR}/godot/unmirrored.flib)
  add_test(NAME godot_unfit_library
    COMMAND flinch-author --library ${PROJECT_SOURCE_DIR}/assets/library
            -o ${FLINCH_GODOT_OTHER_LIBRARY} --no-mirror)
  set_tests_properties(godot_unfit_library PROPERTIES LABELS godot
                       FIXTURES_SETUP godot_unfit_library)
endif()
set(FLINCH_GODOT_SCENARIOS anticipate animation rigid_body bad_input)
if(TARGET godot_arena_assets) # the samples' program that gives CesiumMan an idle of its own
  list(APPEND FLINCH_GODOT_SCENARIOS own_idle)
endif()
foreach(scenario ${FLINCH_GODOT_SCENARIOS})
  set(extra "")
  if(scenario STREQUAL "bad_input")
    set(extra ${FLINCH_GODOT_OTHER_LIBRARY})
  elseif(scenario STREQUAL "own_idle")
    set(extra - $<TARGET_FILE:godot_arena_assets>)
  endif()
  add_test(NAME godot_arena_${scenario}
    COMMAND ${CMAKE_CURRENT_LIST_DIR}/run_arena.sh ${FLINCH_GODOT_ADDON} ${PROJECT_SOURCE_DIR}
            ${CMAKE_BINARY_DIR}/godot/arena_test ${scenario} ${extra})
  # One project directory: its glTF import is shared.
  set_tests_properties(godot_arena_${scenario} PROPERTIES LABELS godot
                       RESOURCE_LOCK godot_arena_project TIMEOUT 600)
endforeach()
if(TARGET flinch-author)
  set_tests_properties(godot_arena_bad_input PROPERTIES FIXTURES_REQUIRED godot_unfit_library)
endif()
if(TARGET godot_arena_assets) # the samples' program that gives the arena's model its idle
  find_program(FLINCH_GODOT3 godot3 REQUIRED)
  find_program(FLINCH_XVFB_RUN xvfb-run REQUIRED)
  add_test(NAME godot_arena_render
    COMMAND ${CMAKE_CURRENT_LIST_DIR}/run_render.sh ${FLINCH_GODOT_ADDON} ${PROJECT_SOURCE_DIR}
            ${CMAKE_BINARY_DIR}/godot/arena_render $<TARGET_FILE:godot_arena_assets>)
  set_tests_properties(godot_arena_render PROPERTIES LABELS godot TIMEOUT 600)
endif()
add_test(NAME godot_plugin_abi
  COMMAND ${CMAKE_COMMAND} -DLIBRARY=$<TARGET_FILE:flinch_godot>
          -P ${CMAKE_CURRENT_LIST_DIR}/check_plugin_abi.cmake)
set_tests_properties(godot_plugin_abi PROPERTIES LABELS "godot;abi")
# Needs the tools, which the addon's tools_path.txt names.
if(TARGET flinch-bake)
  set(own_idle_writer "")
  if(TARGET godot_arena_assets) # CesiumMan with an idle of its own, for the bake to put in
    set(own_idle_writer $<TARGET_FILE:godot_arena_assets>)
  endif()
  add_test(NAME godot_editor_bake
    COMMAND ${CMAKE_CURRENT_LIST_DIR}/run_editor_bake.sh ${FLINCH_GODOT_ADDON}
            ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/godot/editor_bake_test ${own_idle_writer})
  set_tests_properties(godot_editor_bake PROPERTIES LABELS godot TIMEOUT 300)
endif()

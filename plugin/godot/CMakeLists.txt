# SPDX-License-Identifier: MIT
# libflinch_godot.so: Flinch's GDNative library for Godot 3.2 (the nodes FlinchWorld and
# FlinchCharacter), over the C ABI alone: it includes flinch.h and links libflinch.so, nothing
# of the runtime. Built when FLINCH_GODOT_HEADERS names the GDNative headers, which are in no
# Debian binary package: ./flinch.sh fetches them from Debian's godot3 source package.
# The build assembles the addon a Godot project copies whole: addons/flinch/ with the library,
# libflinch.so beside it (found through the $ORIGIN rpath), the resources naming them, the
# editor plugin (plugin.cfg, GDScript) with the default library and bake config it bakes from.
set(FLINCH_GODOT_DEFAULT_HEADERS "${PROJECT_SOURCE_DIR}/build-deps/godot3/include")
if(NOT EXISTS "${FLINCH_GODOT_DEFAULT_HEADERS}/gdnative_api_struct.gen.h")
  set(FLINCH_GODOT_DEFAULT_HEADERS "")
endif()
set(FLINCH_GODOT_HEADERS "${FLINCH_GODOT_DEFAULT_HEADERS}" CACHE PATH
    "GDNative headers (gdnative/, nativescript/, gdnative_api_struct.gen.h) for the Godot plugin")
if(NOT FLINCH_GODOT_HEADERS)
  message(STATUS "Godot plugin: no GDNative headers (./flinch.sh setup fetches them); not built")
  return()
endif()
if(NOT EXISTS "${FLINCH_GODOT_HEADERS}/gdnative_api_struct.gen.h")
  message(FATAL_ERROR "FLINCH_GODOT_HEADERS (${FLINCH_GODOT_HEADERS}) has no "
                      "gdnative_api_struct.gen.h; ./flinch.sh setup fetches and generates it")
endif()

add_library(flinch_godot SHARED flinch_godot.c)
target_include_directories(flinch_godot SYSTEM PRIVATE ${FLINCH_GODOT_HEADERS})
target_link_libraries(flinch_godot PRIVATE flinch m)
target_link_options(flinch_godot PRIVATE -Wl,--no-undefined)
# Error messages are cut to their buffers on purpose.
target_compile_options(flinch_godot PRIVATE -Wall -Wextra -Wpedantic -Werror
  $<$<C_COMPILER_ID:GNU>:-Wno-format-truncation>)  # a GCC-only warning
set_target_properties(flinch_godot PROPERTIES
  C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
  BUILD_RPATH "$ORIGIN" INSTALL_RPATH "$ORIGIN")

# The addon, ready to copy into a project's res://addons/flinch.
set(FLINCH_GODOT_ADDON "${CMAKE_BINARY_DIR}/godot/addons/flinch" CACHE INTERNAL "")
file(GLOB FLINCH_GODOT_ADDON_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/addons/flinch/*)
add_custom_command(TARGET flinch_godot POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FLINCH_GODOT_ADDON}/bin
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:flinch_godot> ${FLINCH_GODOT_ADDON}/bin/
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:flinch>
          ${FLINCH_GODOT_ADDON}/bin/$<TARGET_SONAME_FILE_NAME:flinch>
  COMMENT "Assembling the Godot addon in ${FLINCH_GODOT_ADDON}")
# The addon's other files on every build (an edited script needs no relink to reach it).
add_custom_target(flinch_godot_addon ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FLINCH_GODOT_ADDON}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${FLINCH_GODOT_ADDON_FILES}
          ${PROJECT_SOURCE_DIR}/assets/default.flib ${PROJECT_SOURCE_DIR}/assets/bake/default.json
          ${FLINCH_GODOT_ADDON}
  VERBATIM)
add_dependencies(flinch_godot flinch_godot_addon)
# The editor's bake action (addons/flinch/bake.gd) runs flinch-bake: the addon built with the
# tools says where they are (a project setting or PATH serves an addon copied elsewhere).
if(FLINCH_BUILD_TOOLS)
  file(GENERATE OUTPUT ${FLINCH_GODOT_ADDON}/tools_path.txt
       CONTENT "$<TARGET_FILE_DIR:flinch-bake>\n")
endif()

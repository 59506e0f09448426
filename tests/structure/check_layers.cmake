# SPDX-License-Identifier: MIT
# The runtime's layers, checked from the sources: an area may include only itself and the areas
# below it, so there is no include cycle between areas, physics and synthesis never include each
# other, and the controller's headers never include the scene's.
#   cmake -DSOURCE_DIR=<repo> -P check_layers.cmake
# Rank by area; equal ranks may not include each other.
set(rank_core 0)
set(rank_anim 1)
set(rank_body 2)
set(rank_physics 4)
set(rank_synthesis 4)
set(rank_response 5)
set(rank_selection 6)
set(rank_control 7)
set(rank_io 7)

file(GLOB_RECURSE sources ${SOURCE_DIR}/runtime/*.h ${SOURCE_DIR}/runtime/*.cpp)
set(violations "")
foreach(file ${sources})
  file(RELATIVE_PATH rel ${SOURCE_DIR}/runtime ${file})
  string(REGEX MATCH "^[a-z_]+" area "${rel}")
  if(NOT DEFINED rank_${area})
    list(APPEND violations "runtime/${rel}: area '${area}' has no rank in check_layers.cmake")
    continue()
  endif()
  file(STRINGS ${file} includes REGEX "^#include \"runtime/")
  foreach(line ${includes})
    string(REGEX REPLACE "^#include \"runtime/([a-z_]+)/([^\"]+)\".*" "\\1;\\2" parts "${line}")
    list(GET parts 0 target)
    list(GET parts 1 header)
    if(target STREQUAL area)
      continue()
    endif()
    if(NOT DEFINED rank_${target} OR NOT rank_${target} LESS rank_${area})
      list(APPEND violations "runtime/${rel} (${area}) includes runtime/${target}/${header}")
    endif()
  endforeach()
endforeach()

# Inside control: the scene is built on the controller, never the other way.
foreach(header controller.h scene_records.h)
  file(STRINGS ${SOURCE_DIR}/runtime/control/${header} back REGEX "^#include \"runtime/control/scene\\.h\"")
  if(back)
    list(APPEND violations "runtime/control/${header} includes runtime/control/scene.h")
  endif()
endforeach()

list(LENGTH sources count)
if(violations)
  string(REPLACE ";" "\n  " text "${violations}")
  message(FATAL_ERROR "runtime layers broken:\n  ${text}")
endif()
message(STATUS "runtime layers hold in ${count} files")

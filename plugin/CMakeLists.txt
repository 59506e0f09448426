# SPDX-License-Identifier: MIT
# libflinch.so: the thin C ABI over the runtime. Only flinch_ symbols leave it (version script).
file(GLOB FLINCH_PLUGIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(NOT FLINCH_PLUGIN_SOURCES)
  message(WARNING "plugin/src has no sources yet")
  return()
endif()
add_library(flinch SHARED ${FLINCH_PLUGIN_SOURCES})
add_library(flinch::flinch ALIAS flinch)
target_include_directories(flinch PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The runtime is linked in whole and stays private: consumers see the C header only.
target_link_libraries(flinch PRIVATE $<BUILD_INTERFACE:flinch_runtime>)
target_compile_definitions(flinch PRIVATE FLINCH_BUILDING_LIBRARY)
target_link_options(flinch PRIVATE -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/flinch.map)
# Every symbol resolved at link time, except in the fuzz build: its coverage counters
# (__sancov_*) come from the fuzz target that loads the library.
if(NOT FLINCH_FUZZ)
  target_link_options(flinch PRIVATE -Wl,--no-undefined)
endif()
set_target_properties(flinch PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/flinch.map)
flinch_set_warnings(flinch)

add_subdirectory(godot)  # the Godot plugin, when its headers are given

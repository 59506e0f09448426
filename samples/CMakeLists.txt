# SPDX-License-Identifier: MIT
# Hosts that use Flinch through its C ABI only (libflinch.so); idle_host also links the editor
# tools, for writing its glTF, BVH and PNG files.
if(NOT TARGET flinch)
  return()
endif()

add_executable(hello_flinch hello_flinch/hello_flinch.c)
target_link_libraries(hello_flinch PRIVATE flinch)
set_target_properties(hello_flinch PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)

if(TARGET flinch_tools)
  add_executable(idle_host idle_host/main.cpp)
  target_link_libraries(idle_host PRIVATE flinch flinch_tools)
  flinch_set_warnings(idle_host)
endif()
# Their CTest runs are registered in tests/samples/tests.cmake (after enable_testing()).

# SPDX-License-Identifier: MIT
# The runtime's include layers (see check_layers.cmake).
add_test(NAME structure_runtime_layers
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -P ${CMAKE_CURRENT_LIST_DIR}/check_layers.cmake)

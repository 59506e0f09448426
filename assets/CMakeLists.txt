# SPDX-License-Identifier: MIT
# The embedded default library: flinch-author turns the animator-readable JSON sources under
# assets/library (format: assets/library/README.md) into assets/default.flib. The archive is a
# tracked file, regenerated in the source tree whenever a source or the tool changes, so that a
# checkout works without building the tools; tests/author/default_library_tests.cpp fails when
# the committed archive is stale.
file(GLOB_RECURSE FLINCH_LIBRARY_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/library/*.json)
set(FLINCH_DEFAULT_LIBRARY ${PROJECT_SOURCE_DIR}/assets/default.flib)

add_custom_command(
  OUTPUT ${FLINCH_DEFAULT_LIBRARY}
  COMMAND flinch-author --library ${CMAKE_CURRENT_SOURCE_DIR}/library -o ${FLINCH_DEFAULT_LIBRARY}
  DEPENDS flinch-author ${FLINCH_LIBRARY_SOURCES}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  COMMENT "Authoring the default clip library assets/default.flib"
  VERBATIM)
add_custom_target(flinch_default_library ALL DEPENDS ${FLINCH_DEFAULT_LIBRARY})

# The hit reactions (issue 19): the same stance and idle, the clips of assets/library/reactions/,
# into assets/reactions.flib; tests/author/reaction_library_tests.cpp fails when it is stale.
set(FLINCH_REACTION_LIBRARY ${PROJECT_SOURCE_DIR}/assets/reactions.flib)
add_custom_command(
  OUTPUT ${FLINCH_REACTION_LIBRARY}
  COMMAND flinch-author --library ${CMAKE_CURRENT_SOURCE_DIR}/library --clips reactions
          -o ${FLINCH_REACTION_LIBRARY}
  DEPENDS flinch-author ${FLINCH_LIBRARY_SOURCES}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  COMMENT "Authoring the hit reactions assets/reactions.flib"
  VERBATIM)
add_custom_target(flinch_reaction_library ALL DEPENDS ${FLINCH_REACTION_LIBRARY})

# SPDX-License-Identifier: MIT
# flinch-import on the command line:
#   import_cli_run_excerpt   imports the 75-frame CMU excerpt; exit 0 and the .flib is written
#   import_cli_manifest      a manifest (idle + a cut, tagged clip, mirrored): exit 0, 3 clips
#   import_cli_help          --help exits 0 and lists the options
#   import_cli_missing_file  exit != 0 and stderr names the file: "file not found"
#   import_cli_unsupported   exit != 0 and stderr names the .txt and "unsupported extension"
# run_import.cmake checks the exit code (CTest ignores it once PASS_REGULAR_EXPRESSION is set).
if(NOT TARGET flinch-import)
  return()
endif()

set(_import_dir ${CMAKE_CURRENT_BINARY_DIR}/import_cli)
file(MAKE_DIRECTORY ${_import_dir})
set(_data ${CMAKE_CURRENT_LIST_DIR}/../data)
set(_run ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:flinch-import>)

# One flinch-import run: EXPECT success or failure, ARGS its command line ('|' between the
# arguments), PASS what its output must match, and OUTPUT the archive a successful run writes.
function(flinch_import_cli_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "EXPECT;OUTPUT;ARGS;PASS" "")
  set(output)
  if(arg_OUTPUT)
    set(output -DOUTPUT=${arg_OUTPUT})
  endif()
  add_test(NAME ${name}
    COMMAND ${_run} -DEXPECT=${arg_EXPECT} ${output} "-DARGS=${arg_ARGS}"
      -P ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/run_import.cmake)
  set_tests_properties(${name} PROPERTIES PASS_REGULAR_EXPRESSION "${arg_PASS}" LABELS "import")
endfunction()

flinch_import_cli_test(import_cli_run_excerpt EXPECT success OUTPUT ${_import_dir}/run.flib
  ARGS "-o|${_import_dir}/run.flib|--mirror|${_data}/mocap/cmu_run_excerpt_75f.bvh"
  PASS "import succeeded.*cmu_run_excerpt_75f.*CMU Motionbuilder BVH.*wrote .*run\\.flib: 2 clips")

file(WRITE ${_import_dir}/manifest.json "{
  \"mirror\": true,
  \"clips\": [
    {\"file\": \"${_data}/mocap/pab_idle_fidget.fbx\", \"name\": \"idle\", \"idle\": true},
    {\"file\": \"${_data}/mocap/cmu_run_excerpt_75f.bvh\", \"name\": \"dodge\",
     \"frames\": [1, 40], \"region\": \"trunk\", \"direction\": \"left\"}
  ]
}
")
flinch_import_cli_test(import_cli_manifest EXPECT success OUTPUT ${_import_dir}/manifest.flib
  ARGS "-o|${_import_dir}/manifest.flib|--manifest|${_import_dir}/manifest.json"
  PASS "import succeeded.*dodge_mirror.*wrote .*manifest\\.flib: 3 clips")

flinch_import_cli_test(import_cli_help EXPECT success ARGS "--help"
  PASS "import succeeded.*--manifest.*--mirror.*--unit")

flinch_import_cli_test(import_cli_missing_file EXPECT failure
  ARGS "-o|${_import_dir}/missing.flib|${_import_dir}/no_such_take.bvh"
  PASS "failed as expected.*flinch-import: [^\n]*no_such_take\\.bvh: file not found")

file(WRITE ${_import_dir}/notes.txt "not a motion file\n")
flinch_import_cli_test(import_cli_unsupported EXPECT failure
  ARGS "-o|${_import_dir}/notes.flib|${_import_dir}/notes.txt"
  PASS "failed as expected.*flinch-import: [^\n]*notes\\.txt: unsupported extension")

unset(_import_dir)
unset(_data)
unset(_run)

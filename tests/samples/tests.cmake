# SPDX-License-Identifier: MIT
# Samples are tests: each runs headless under CTest, and again on a corrupt asset, where it must
# fail (a non-zero exit) with Flinch's message (the loader's error code in its output). idle_host
# is also checked to contain no code of the runtime or the editor tools (check_abi_only.cmake).
if(TARGET hello_flinch)
  # A library archive that is not one: the loader must refuse it, naming the problem.
  set(corrupt_assets ${PROJECT_BINARY_DIR}/samples/corrupt_assets)
  file(MAKE_DIRECTORY ${corrupt_assets})
  file(WRITE ${corrupt_assets}/default.flib "this is not a clip library\n")
  configure_file(${PROJECT_SOURCE_DIR}/assets/default.fcls ${corrupt_assets}/default.fcls COPYONLY)

  add_test(NAME sample_hello_flinch COMMAND hello_flinch --headless --frames 180
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set(expect_failure ${CMAKE_CURRENT_LIST_DIR}/expect_failure.cmake)
  add_test(NAME sample_hello_flinch_corrupt
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:hello_flinch>
      "-DARGS=--headless|--frames|10|${corrupt_assets}/default.flib|${corrupt_assets}/default.fcls"
      -DEXPECT=FLINCH_ERROR_CORRUPT_DATA -P ${expect_failure})
  if(TARGET idle_host)
    add_test(NAME sample_idle_host
      COMMAND idle_host --headless --throws 2 --out ${PROJECT_BINARY_DIR}/samples/idle_host_test
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    add_test(NAME sample_idle_host_corrupt
      COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:idle_host>
        "-DARGS=--headless|--throws|1|--assets|${corrupt_assets}|--out|${PROJECT_BINARY_DIR}/samples/idle_host_corrupt"
        -DEXPECT=FLINCH_ERROR_CORRUPT_DATA -P ${expect_failure})
    # idle_host reaches Flinch through libflinch.so alone: no runtime or tools code inside it.
    set(_flinch_nm "${CMAKE_NM}")
    if(NOT _flinch_nm)
      find_program(_flinch_nm nm REQUIRED)
    endif()
    set(_flinch_readelf "${CMAKE_READELF}")
    if(NOT _flinch_readelf)
      find_program(_flinch_readelf readelf REQUIRED)
    endif()
    add_test(NAME sample_idle_host_abi_only
      COMMAND ${CMAKE_COMMAND} "-DNM=${_flinch_nm}" "-DREADELF=${_flinch_readelf}"
        "-DPROGRAM=$<TARGET_FILE:idle_host>" -P ${CMAKE_CURRENT_LIST_DIR}/check_abi_only.cmake)
    add_test(NAME sample_walking_host_abi_only
      COMMAND ${CMAKE_COMMAND} "-DNM=${_flinch_nm}" "-DREADELF=${_flinch_readelf}"
        "-DPROGRAM=$<TARGET_FILE:walking_host>" -P ${CMAKE_CURRENT_LIST_DIR}/check_abi_only.cmake)
    add_test(NAME sample_godot_arena_assets_abi_only
      COMMAND ${CMAKE_COMMAND} "-DNM=${_flinch_nm}" "-DREADELF=${_flinch_readelf}"
        "-DPROGRAM=$<TARGET_FILE:godot_arena_assets>" -P ${CMAKE_CURRENT_LIST_DIR}/check_abi_only.cmake)
    unset(_flinch_nm)
    unset(_flinch_readelf)
    add_test(NAME sample_walking_host
      COMMAND walking_host --headless --throws 2 --out ${PROJECT_BINARY_DIR}/samples/walking_host_test
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    # A model file that is not one: the samples' glTF reader must refuse it, naming the file
    # and the place (truncated and bit-flipped models are sample_files_tests' cases).
    file(WRITE ${corrupt_assets}/not_a_model.glb "<not a glTF model>\n")
    add_test(NAME sample_idle_host_corrupt_model
      COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:idle_host>
        "-DARGS=--headless|--throws|1|--assets|${PROJECT_SOURCE_DIR}/assets|--model|${corrupt_assets}/not_a_model.glb|--out|${PROJECT_BINARY_DIR}/samples/idle_host_corrupt_model"
        "-DEXPECT=not_a_model.glb: glTF JSON: line 1, column 1 \\(byte 0\\): expected a value, found '<'"
        -P ${expect_failure})
    add_test(NAME sample_godot_arena_assets
      COMMAND godot_arena_assets --headless
        --out ${PROJECT_BINARY_DIR}/samples/godot_arena_assets_test/cesium_man_idle.glb
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    add_test(NAME sample_godot_arena_assets_corrupt
      COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:godot_arena_assets>
        "-DARGS=--headless|--assets|${corrupt_assets}|--out|${PROJECT_BINARY_DIR}/samples/godot_arena_assets_corrupt/x.glb"
        -DEXPECT=FLINCH_ERROR_CORRUPT_DATA -P ${expect_failure})
    set_tests_properties(sample_idle_host sample_hello_flinch sample_hello_flinch_corrupt
      sample_idle_host_corrupt sample_idle_host_abi_only sample_walking_host
      sample_walking_host_abi_only sample_idle_host_corrupt_model sample_godot_arena_assets
      sample_godot_arena_assets_abi_only sample_godot_arena_assets_corrupt PROPERTIES LABELS "sample")
  endif()
endif()

# sample_files_tests: the samples' own file code (JSON, the glTF reader, the skinned glTF writer)
# against libflinch.so, as the samples use it. The sources are named *_suite.cpp so that the
# */*_tests.cpp glob of flinch-tests does not pick them up.
if(TARGET flinch_sample_files)
  file(GLOB FLINCH_SAMPLE_SUITES CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/*_suite.cpp)
  add_executable(flinch-sample-tests ${CMAKE_CURRENT_LIST_DIR}/../main.cpp ${FLINCH_SAMPLE_SUITES})
  target_link_libraries(flinch-sample-tests PRIVATE flinch flinch_sample_files doctest::doctest)
  target_compile_definitions(flinch-sample-tests PRIVATE FLINCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  flinch_set_warnings(flinch-sample-tests)
  add_test(NAME sample_files_tests COMMAND flinch-sample-tests --force-colors=0)
  set_tests_properties(sample_files_tests PROPERTIES LABELS "sample")
endif()

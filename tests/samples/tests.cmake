# SPDX-License-Identifier: MIT
# Samples are tests: each runs headless under CTest, and again on a corrupt asset, where it must
# fail (a non-zero exit) with Flinch's message (the loader's error code in its output).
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
    set_tests_properties(sample_idle_host sample_hello_flinch sample_hello_flinch_corrupt
      sample_idle_host_corrupt PROPERTIES LABELS "sample")
  endif()
endif()

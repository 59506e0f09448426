# SPDX-License-Identifier: MIT
# The C# binding (bindings/csharp/Flinch.cs), checked under Mono as Unity would use it:
#   csharp_binding           FlinchBindingTest.exe drives libflinch.so through the binding only (a
#                            game, the rest of the ABI, its error paths) and holds every struct,
#                            field, enum and constant of it to what the C compiler made of flinch.h
#                            (flinch-abi-layout's output)
#   csharp_binding_complete  the binding imports exactly flinch.h's functions, from libflinch, and
#                            only flinch_ symbols that libflinch.so exports; abi_layout.c lists every
#                            type of flinch.h (check_binding.cmake)
# Mono is required wherever the tests are built: ./flinch.sh setup installs mono-mcs and
# mono-runtime.
if(TARGET flinch)
  find_program(FLINCH_MCS mcs)
  find_program(FLINCH_MONO mono)
  if(NOT FLINCH_MCS OR NOT FLINCH_MONO)
    message(FATAL_ERROR "tests/csharp: the C# binding tests need Mono's C# compiler (mcs: "
      "${FLINCH_MCS}) and runtime (mono: ${FLINCH_MONO}). Install the Debian packages mono-mcs and "
      "mono-runtime (./flinch.sh setup does), or configure with -DFLINCH_BUILD_TESTS=OFF.")
  endif()

  set(_flinch_cs_dir ${CMAKE_CURRENT_BINARY_DIR}/csharp)
  set(_flinch_cs_sources ${PROJECT_SOURCE_DIR}/bindings/csharp/Flinch.cs
    ${CMAKE_CURRENT_LIST_DIR}/FlinchBindingTest.cs)

  # What the C compiler makes of flinch.h: sizes, offsets, enum values, constants.
  add_executable(flinch-abi-layout ${CMAKE_CURRENT_LIST_DIR}/abi_layout.c)
  target_include_directories(flinch-abi-layout PRIVATE ${PROJECT_SOURCE_DIR}/plugin/include)
  set_target_properties(flinch-abi-layout PROPERTIES
    C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_compile_options(flinch-abi-layout PRIVATE -pedantic -Wall -Wextra -Werror)
  add_custom_command(OUTPUT ${_flinch_cs_dir}/abi_layout.txt
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_flinch_cs_dir}
    COMMAND flinch-abi-layout ${_flinch_cs_dir}/abi_layout.txt
    DEPENDS flinch-abi-layout
    COMMENT "Writing the C layout of flinch.h for the C# binding test"
    VERBATIM)

  # C# 7 (Mono 6.8's mcs, and what Unity compiles), warnings as errors.
  add_custom_command(OUTPUT ${_flinch_cs_dir}/FlinchBindingTest.exe
    BYPRODUCTS ${_flinch_cs_dir}/FlinchBindingTest.pdb
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_flinch_cs_dir}
    COMMAND ${FLINCH_MCS} -nologo -langversion:7 -warnaserror+ -debug -target:exe
      -out:${_flinch_cs_dir}/FlinchBindingTest.exe ${_flinch_cs_sources}
    DEPENDS ${_flinch_cs_sources}
    COMMENT "Compiling the C# binding and its test with mcs"
    VERBATIM)
  add_custom_target(flinch-csharp-test ALL
    DEPENDS ${_flinch_cs_dir}/FlinchBindingTest.exe ${_flinch_cs_dir}/abi_layout.txt)
  # The test loads libflinch.so with DllImport("flinch"), as a Unity player does: build it first.
  add_dependencies(flinch-csharp-test flinch)

  add_test(NAME csharp_binding
    COMMAND ${FLINCH_MONO} --debug ${_flinch_cs_dir}/FlinchBindingTest.exe
      ${_flinch_cs_dir}/abi_layout.txt ${PROJECT_SOURCE_DIR}/assets ${PROJECT_VERSION})
  # Mono finds libflinch.so for DllImport("flinch") on the library path.
  set_tests_properties(csharp_binding PROPERTIES LABELS "csharp"
    ENVIRONMENT_MODIFICATION "LD_LIBRARY_PATH=path_list_prepend:$<TARGET_FILE_DIR:flinch>")
  if(FLINCH_SANITIZE)
    # mono is not instrumented: the sanitizer runtime that libflinch.so needs must be loaded
    # first. Mono's own allocations are not freed at exit, so the leak check is off here (the test
    # counts every byte Flinch takes through its hooks instead).
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
      OUTPUT_VARIABLE _flinch_asan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(NOT IS_ABSOLUTE "${_flinch_asan_runtime}" OR NOT EXISTS "${_flinch_asan_runtime}")
      message(FATAL_ERROR "tests/csharp: ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so gives "
        "no AddressSanitizer runtime (\"${_flinch_asan_runtime}\") to preload into mono")
    endif()
    set_property(TEST csharp_binding APPEND PROPERTY ENVIRONMENT_MODIFICATION
      "LD_PRELOAD=set:${_flinch_asan_runtime}" "ASAN_OPTIONS=set:detect_leaks=0")
    unset(_flinch_asan_runtime)
  endif()

  set(_flinch_nm "${CMAKE_NM}")
  if(NOT _flinch_nm)
    find_program(_flinch_nm nm REQUIRED)
  endif()
  add_test(NAME csharp_binding_complete
    COMMAND ${CMAKE_COMMAND}
      "-DHEADER=${PROJECT_SOURCE_DIR}/plugin/include/flinch/flinch.h"
      "-DBINDING=${PROJECT_SOURCE_DIR}/bindings/csharp/Flinch.cs"
      "-DLAYOUT_SOURCE=${CMAKE_CURRENT_LIST_DIR}/abi_layout.c"
      "-DNM=${_flinch_nm}" "-DLIBRARY=$<TARGET_FILE:flinch>"
      -P ${CMAKE_CURRENT_LIST_DIR}/check_binding.cmake)
  set_tests_properties(csharp_binding_complete PROPERTIES LABELS "csharp")
  unset(_flinch_nm)
  unset(_flinch_cs_sources)
  unset(_flinch_cs_dir)
endif()

# Meta tests: sphmix as a package a stranger would use, and misuse that must not compile.
#
#  - meta_consumer: installs this build tree into a scratch prefix and builds and runs
#    consumer/ against it with find_package(sphmix 0.1 CONFIG REQUIRED).
#  - meta_compile_fail_<case>: each compile_fail/cases/<case>.cpp must compile with
#    -DSPHMIX_META_CONTROL (the misuse repaired) and must fail without it, with a diagnostic
#    containing every "// EXPECT-ERROR: <text>" line of the file. Drop a new file in cases/ to
#    add a test.
#
# Both build a small project at test time with this tree's compiler and generator (so the
# clang preset checks clang), in scratch directories under this binary directory. The
# consumer also gets this tree's flags and build type (so under the asan preset it runs
# sanitized); the compile-fail cases only need diagnostics and are built unoptimised.

set(_sphmix_meta_toolchain
    -DMETA_GENERATOR=${CMAKE_GENERATOR}
    -DMETA_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
    -DMETA_CXX_COMPILER=${CMAKE_CXX_COMPILER})

add_test(NAME meta_consumer
         COMMAND ${CMAKE_COMMAND} ${_sphmix_meta_toolchain}
                 "-DMETA_CXX_FLAGS=${CMAKE_CXX_FLAGS}"
                 -DMETA_BUILD_TYPE=${CMAKE_BUILD_TYPE}
                 -DSPHMIX_BINARY_DIR=${sphmix_BINARY_DIR}
                 -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(meta_consumer PROPERTIES LABELS meta TIMEOUT 300)

file(GLOB _sphmix_compile_fail_cases CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/cases/*.cpp)
foreach(_case IN LISTS _sphmix_compile_fail_cases)
  get_filename_component(_name ${_case} NAME_WE)
  add_test(NAME meta_compile_fail_${_name}
           COMMAND ${CMAKE_COMMAND} ${_sphmix_meta_toolchain}
                   -Dsphmix_DIR=${sphmix_BINARY_DIR}
                   -DPROJECT_DIR=${CMAKE_CURRENT_SOURCE_DIR}/compile_fail
                   -DCASE_SOURCE=${_case}
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/compile_fail/${_name}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_compile_fail.cmake)
  set_tests_properties(meta_compile_fail_${_name} PROPERTIES LABELS meta TIMEOUT 300)
endforeach()

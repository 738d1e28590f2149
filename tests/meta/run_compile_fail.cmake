# cmake -P script behind the meta_compile_fail_<case> tests. Passes only if
#  1. the case compiles with -DSPHMIX_META_CONTROL (so nothing else is broken), and
#  2. it fails to compile without, and
#  3. the compiler output contains, verbatim, every "// EXPECT-ERROR: <text>" line of the case.
#
# Inputs (-D): sphmix_DIR, PROJECT_DIR, CASE_SOURCE, WORK_DIR, META_GENERATOR,
# META_MAKE_PROGRAM and META_CXX_COMPILER.
cmake_minimum_required(VERSION 3.25)

foreach(var IN ITEMS sphmix_DIR PROJECT_DIR CASE_SOURCE WORK_DIR META_GENERATOR META_CXX_COMPILER)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_compile_fail.cmake: ${var} is not set")
  endif()
endforeach()

file(STRINGS ${CASE_SOURCE} expect_lines REGEX "^// EXPECT-ERROR: ")
if(NOT expect_lines)
  message(FATAL_ERROR "${CASE_SOURCE} has no '// EXPECT-ERROR: <text>' line")
endif()

file(REMOVE_RECURSE ${WORK_DIR})
execute_process(
  COMMAND ${CMAKE_COMMAND} -S ${PROJECT_DIR} -B ${WORK_DIR} -G ${META_GENERATOR}
          -DCMAKE_MAKE_PROGRAM=${META_MAKE_PROGRAM}
          -DCMAKE_CXX_COMPILER=${META_CXX_COMPILER}
          -DCMAKE_COLOR_DIAGNOSTICS=OFF
          -Dsphmix_DIR=${sphmix_DIR}
          -DCASE_SOURCE=${CASE_SOURCE}
  OUTPUT_VARIABLE out ERROR_VARIABLE out RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the compile-fail project failed:\n${out}")
endif()

execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR} --target control
                OUTPUT_VARIABLE out ERROR_VARIABLE out RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the control build (-DSPHMIX_META_CONTROL) of ${CASE_SOURCE} must compile, "
                      "but failed; the case is broken, not the misuse detected:\n${out}")
endif()

execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR} --target misuse
                OUTPUT_VARIABLE out ERROR_VARIABLE out RESULT_VARIABLE rc)
if(rc EQUAL 0)
  message(FATAL_ERROR "${CASE_SOURCE} compiled, but the misuse must be rejected")
endif()

set(missing "")
foreach(line IN LISTS expect_lines)
  string(REGEX REPLACE "^// EXPECT-ERROR: " "" text "${line}")
  string(STRIP "${text}" text)
  string(FIND "${out}" "${text}" at)
  if(at EQUAL -1)
    string(APPEND missing "  ${text}\n")
  else()
    message(STATUS "found in the diagnostic: ${text}")
  endif()
endforeach()
if(missing)
  message(FATAL_ERROR "${CASE_SOURCE} failed to compile as it should, but the diagnostic lacks:\n"
                      "${missing}compiler output:\n${out}")
endif()
message(STATUS "rejected with the expected diagnostic")

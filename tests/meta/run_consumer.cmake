# cmake -P script behind the meta_consumer test: install sphmix from the build tree into a
# scratch prefix, then configure, build and run consumer/ against that prefix only.
#
# Inputs (-D): SPHMIX_BINARY_DIR, CONSUMER_SOURCE_DIR, WORK_DIR and the META_* toolchain.
cmake_minimum_required(VERSION 3.25)

foreach(var IN ITEMS SPHMIX_BINARY_DIR CONSUMER_SOURCE_DIR WORK_DIR META_GENERATOR META_CXX_COMPILER)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_consumer.cmake: ${var} is not set")
  endif()
endforeach()

set(prefix ${WORK_DIR}/prefix)
set(build ${WORK_DIR}/build)
file(REMOVE_RECURSE ${WORK_DIR})

message(STATUS "consumer: installing ${SPHMIX_BINARY_DIR} into ${prefix}")
execute_process(COMMAND ${CMAKE_COMMAND} --install ${SPHMIX_BINARY_DIR} --prefix ${prefix} COMMAND_ERROR_IS_FATAL ANY)
if(NOT EXISTS ${prefix}/include/sphmix/sphmix.hpp)
  message(FATAL_ERROR "consumer: the install did not put sphmix/sphmix.hpp under ${prefix}/include")
endif()
# The library is installed apart from the project's cases: no scenario headers, and no header
# that needs toml++.
if(EXISTS ${prefix}/include/sphmix/scenario)
  message(FATAL_ERROR "consumer: the install holds the project's scenarios (${prefix}/include/sphmix/scenario)")
endif()
file(GLOB_RECURSE installed_headers ${prefix}/include/sphmix/*.hpp)
foreach(header IN LISTS installed_headers)
  file(STRINGS ${header} toml_lines REGEX "#include[ \t]*[<\"]toml")
  if(toml_lines)
    message(FATAL_ERROR "consumer: the installed ${header} includes toml++: ${toml_lines}")
  endif()
endforeach()

message(STATUS "consumer: configuring against ${prefix}")
execute_process(
  COMMAND ${CMAKE_COMMAND} -S ${CONSUMER_SOURCE_DIR} -B ${build} -G ${META_GENERATOR}
          -DCMAKE_MAKE_PROGRAM=${META_MAKE_PROGRAM}
          -DCMAKE_CXX_COMPILER=${META_CXX_COMPILER}
          "-DCMAKE_CXX_FLAGS=${META_CXX_FLAGS}"
          -DCMAKE_BUILD_TYPE=${META_BUILD_TYPE}
          -DCMAKE_PREFIX_PATH=${prefix}
          # Only the scratch prefix may provide sphmix: no package registries.
          -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
          -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF
          -DSPHMIX_EXPECTED_PREFIX=${prefix}
  COMMAND_ERROR_IS_FATAL ANY)

message(STATUS "consumer: building")
execute_process(COMMAND ${CMAKE_COMMAND} --build ${build} COMMAND_ERROR_IS_FATAL ANY)

message(STATUS "consumer: running")
execute_process(COMMAND ${build}/sphmix_consumer RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "consumer: sphmix_consumer exited with ${rc}")
endif()
message(STATUS "consumer: passed")

# A project that uses an *installed* sphmix the way the README says to. Built and run by the
# meta_consumer test (see ../run_consumer.cmake); also works by hand:
#   cmake -S tests/meta/consumer -B /tmp/c -DCMAKE_PREFIX_PATH=<sphmix prefix> && cmake --build /tmp/c
cmake_minimum_required(VERSION 3.24)
project(sphmix_consumer LANGUAGES CXX)

find_package(sphmix 0.1 CONFIG REQUIRED)

# When the test says where sphmix must come from, make sure it did (not from the source or
# build tree), headers included.
if(DEFINED SPHMIX_EXPECTED_PREFIX)
  file(REAL_PATH "${SPHMIX_EXPECTED_PREFIX}" _expected)
  file(REAL_PATH "${sphmix_DIR}" _found)
  string(FIND "${_found}/" "${_expected}/" _at)
  if(NOT _at EQUAL 0)
    message(FATAL_ERROR "sphmix was found at ${_found}, not under ${_expected}")
  endif()
  # File-set base directories show up wrapped in $<BUILD_INTERFACE:...>; unwrap them.
  get_target_property(_includes sphmix::sphmix INTERFACE_INCLUDE_DIRECTORIES)
  get_target_property(_header_dirs sphmix::sphmix HEADER_DIRS)
  string(REGEX REPLACE "\\$<BUILD_INTERFACE:([^>]*)>" "\\1" _includes "${_includes};${_header_dirs}")
  list(FILTER _includes EXCLUDE REGEX "-NOTFOUND$|^$")
  if(NOT _includes)
    message(FATAL_ERROR "sphmix::sphmix provides no include directory")
  endif()
  foreach(_dir IN LISTS _includes)
    file(REAL_PATH "${_dir}" _dir)
    string(FIND "${_dir}/" "${_expected}/" _at)
    if(NOT _at EQUAL 0)
      message(FATAL_ERROR "sphmix::sphmix adds the include directory ${_dir}, outside ${_expected}")
    endif()
  endforeach()
  message(STATUS "sphmix ${sphmix_VERSION} from ${_found}")
endif()

add_executable(sphmix_consumer main.cpp)
target_link_libraries(sphmix_consumer PRIVATE sphmix::sphmix)

# The libFuzzer target on the scenario reader: a project of its own (scripts/fuzz.sh configures
# it in build/fuzz with clang++-14), not part of the main build, which need not have clang.
cmake_minimum_required(VERSION 3.25)
project(sphmix_fuzz LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz target needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++-14")
endif()
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_path(SPHMIX_FUZZ_TOMLPP_INCLUDE_DIR toml++/toml.h REQUIRED)

add_executable(fuzz_scenario fuzz_scenario.cpp)
target_compile_features(fuzz_scenario PRIVATE cxx_std_20)
target_include_directories(fuzz_scenario PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../include
                                             ${CMAKE_CURRENT_SOURCE_DIR}/../examples/scenario/include)
target_include_directories(fuzz_scenario SYSTEM PRIVATE ${SPHMIX_FUZZ_TOMLPP_INCLUDE_DIR})
target_link_libraries(fuzz_scenario PRIVATE Eigen3::Eigen)
# Header-only toml++: its parser is compiled here, with the instrumentation.
target_compile_definitions(fuzz_scenario PRIVATE TOML_HEADER_ONLY=1)
target_compile_options(fuzz_scenario PRIVATE -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
                                             -fno-omit-frame-pointer -Wall -Wextra -Wpedantic)
target_link_options(fuzz_scenario PRIVATE -fsanitize=fuzzer,address,undefined)

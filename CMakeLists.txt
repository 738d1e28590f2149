cmake_minimum_required(VERSION 3.24)
project(sphmix VERSION 0.1.0 DESCRIPTION "Header-only SPH for saturated soil as a two-phase mixture" LANGUAGES CXX)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Tests, examples and benchmarks are built by default only when sphmix is the top-level project;
# a parent project that adds sphmix as a subdirectory gets just the library target.
option(SPHMIX_BUILD_TESTS "Build the sphmix tests" ${PROJECT_IS_TOP_LEVEL})
option(SPHMIX_BUILD_EXAMPLES "Build the sphmix examples" ${PROJECT_IS_TOP_LEVEL})
option(SPHMIX_BUILD_BENCHMARKS "Build the sphmix benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(SPHMIX_OPENMP "Use OpenMP for parallel particle loops" ON)
option(SPHMIX_WERROR "Treat warnings as errors in sphmix's own targets" OFF)
option(SPHMIX_VERIFY_HEADERS "Compile every public header on its own" ${PROJECT_IS_TOP_LEVEL})
# The sanitizer configurations (asan, clang-asan) set this: test cases tagged [long] (minutes
# under ASan, and their code paths are run by the shorter cases) are left to the release and
# clang configurations.
option(SPHMIX_SKIP_LONG_TESTS "ctest skips Catch2 test cases tagged [long]" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
if(SPHMIX_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
endif()

add_library(sphmix INTERFACE)
add_library(sphmix::sphmix ALIAS sphmix)
file(GLOB_RECURSE SPHMIX_HEADERS CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/include/sphmix/*.hpp")
target_sources(sphmix INTERFACE FILE_SET HEADERS BASE_DIRS "${PROJECT_SOURCE_DIR}/include" FILES ${SPHMIX_HEADERS})
target_compile_features(sphmix INTERFACE cxx_std_20)
target_link_libraries(sphmix INTERFACE Eigen3::Eigen)
if(SPHMIX_OPENMP)
  target_link_libraries(sphmix INTERFACE OpenMP::OpenMP_CXX)
endif()

if(SPHMIX_VERIFY_HEADERS)
  # Each public header becomes its own translation unit (target all_verify_interface_header_sets).
  set_property(TARGET sphmix PROPERTY VERIFY_INTERFACE_HEADER_SETS ON)
endif()

# Warning flags for sphmix's own tests, examples and benchmarks.
add_library(sphmix_warnings INTERFACE)
target_compile_options(sphmix_warnings INTERFACE -Wall -Wextra -Wpedantic $<$<BOOL:${SPHMIX_WERROR}>:-Werror>)

# ---- install and export -------------------------------------------------------------------
install(TARGETS sphmix EXPORT sphmixTargets FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(SPHMIX_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/sphmix)
install(EXPORT sphmixTargets NAMESPACE sphmix:: DESTINATION ${SPHMIX_CMAKE_DIR})
configure_package_config_file(cmake/sphmixConfig.cmake.in ${PROJECT_BINARY_DIR}/sphmixConfig.cmake
                              INSTALL_DESTINATION ${SPHMIX_CMAKE_DIR})
# Header-only: the package does not depend on the consumer's architecture.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/sphmixConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${PROJECT_BINARY_DIR}/sphmixConfig.cmake ${PROJECT_BINARY_DIR}/sphmixConfigVersion.cmake
        DESTINATION ${SPHMIX_CMAKE_DIR})
export(EXPORT sphmixTargets NAMESPACE sphmix:: FILE ${PROJECT_BINARY_DIR}/sphmixTargets.cmake)

# The project's own cases: the consolidation scenario and its TOML reader, the verification
# cases and their set-ups (examples/scenario, target sphmix::scenario). The examples, tests and
# benchmarks use them; they are not part of the installed library, and only they need toml++.
if(SPHMIX_BUILD_TESTS OR SPHMIX_BUILD_EXAMPLES OR SPHMIX_BUILD_BENCHMARKS)
  find_package(tomlplusplus 3 REQUIRED CONFIG)
  add_subdirectory(examples/scenario)
endif()

if(SPHMIX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SPHMIX_BUILD_EXAMPLES AND EXISTS ${PROJECT_SOURCE_DIR}/examples/CMakeLists.txt)
  add_subdirectory(examples)
endif()
if(SPHMIX_BUILD_BENCHMARKS AND EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

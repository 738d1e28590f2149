# Builds one compile-fail case twice, as two object libraries: `control` with
# -DSPHMIX_META_CONTROL (the misuse repaired; must compile) and `misuse` without (must fail).
# Configured and built at test time by ../run_compile_fail.cmake against the build tree's
# sphmix package (sphmix_DIR).
cmake_minimum_required(VERSION 3.24)
project(sphmix_compile_fail LANGUAGES CXX)

find_package(sphmix CONFIG REQUIRED)

add_library(control OBJECT EXCLUDE_FROM_ALL ${CASE_SOURCE})
target_compile_definitions(control PRIVATE SPHMIX_META_CONTROL)
target_link_libraries(control PRIVATE sphmix::sphmix)

add_library(misuse OBJECT EXCLUDE_FROM_ALL ${CASE_SOURCE})
target_link_libraries(misuse PRIVATE sphmix::sphmix)

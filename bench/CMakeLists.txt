find_package(benchmark REQUIRED)

# nanoflann (Debian 12: libnanoflann-dev 1.4.3) is a single header; it is the KD-tree baseline
# the cell list is compared against in the same binary.
find_path(SPHMIX_NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)

add_executable(bench_core bench_core.cpp)
target_include_directories(bench_core SYSTEM PRIVATE ${SPHMIX_NANOFLANN_INCLUDE_DIR})
target_link_libraries(bench_core PRIVATE sphmix::sphmix sphmix_warnings benchmark::benchmark)

# A seconds-long smoke run of the smallest cases, for CI: `ctest -L bench`.
if(SPHMIX_BUILD_TESTS)
  add_test(NAME bench_core_smoke
           COMMAND bench_core --benchmark_filter=N:1e3/|BM_kernel|BM_loop --benchmark_min_time=0.01)
  set_tests_properties(bench_core_smoke PROPERTIES LABELS "bench")
endif()

# One full two-phase step of the paper's assembly, and its terms one by one (docs/performance.md).
add_executable(bench_step bench_step.cpp)
target_link_libraries(bench_step PRIVATE sphmix::scenario sphmix_warnings benchmark::benchmark)
if(SPHMIX_BUILD_TESTS)
  add_test(NAME bench_step_smoke
           COMMAND bench_step --benchmark_filter=2D/N:1e3/threads:1 --benchmark_min_time=0.002)
  set_tests_properties(bench_step_smoke PROPERTIES LABELS "bench")
endif()

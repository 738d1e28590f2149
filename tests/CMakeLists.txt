find_package(Catch2 2.13 REQUIRED)

set(SPHMIX_TEST_ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")

# One Catch2 executable per area, mirroring include/sphmix/<area>/.
function(sphmix_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE sphmix::sphmix sphmix_warnings Catch2::Catch2WithMain)
  if(SPHMIX_SKIP_LONG_TESTS)
    # Every case but the [long] ones; "~[.]" keeps hidden cases hidden, as without a filter.
    add_test(NAME ${name} COMMAND ${name} "~[long]~[.]")
  else()
    add_test(NAME ${name} COMMAND ${name})
  endif()
  # ctest runs two tests at a time on this project's 2-core CI machine: each test gets one
  # OpenMP thread (tests that compare thread counts set them explicitly), and idle threads
  # sleep instead of spinning, so that a test never waits on a thread whose core is taken.
  set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABELS}" ENVIRONMENT "${SPHMIX_TEST_ENVIRONMENT}")
endfunction()

sphmix_add_test(test_kernel SOURCES kernel/test_kernels.cpp LABELS unit)
sphmix_add_test(test_particles SOURCES particles/test_particle_set.cpp LABELS unit)
sphmix_add_test(test_neighbour SOURCES neighbour/test_neighbour_search.cpp neighbour/test_pair_list.cpp
                neighbour/test_spatial_order.cpp LABELS unit)
sphmix_add_test(test_operators SOURCES operators/test_operators.cpp LABELS unit)
sphmix_add_test(test_parallel SOURCES parallel/test_determinism.cpp parallel/test_team.cpp parallel/test_governor.cpp
                LABELS unit)
# The same determinism checks with OpenMP regions instead of the thread team (the
# SPHMIX_OPENMP_REGIONS fallback of parallel/for_each.hpp), so that it stays correct.
sphmix_add_test(test_parallel_openmp_regions SOURCES parallel/test_determinism.cpp LABELS unit)
target_compile_definitions(test_parallel_openmp_regions PRIVATE SPHMIX_OPENMP_REGIONS)
sphmix_add_test(test_concepts SOURCES core/test_concepts.cpp LABELS unit)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/meta/CMakeLists.txt)
  add_subdirectory(meta)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/physics/CMakeLists.txt)
  add_subdirectory(physics)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/scenario/CMakeLists.txt)
  add_subdirectory(scenario)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/io/CMakeLists.txt)
  add_subdirectory(io)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/verification/CMakeLists.txt)
  add_subdirectory(verification)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/boundary/CMakeLists.txt)
  add_subdirectory(boundary)
endif()
add_subdirectory(analysis)
add_subdirectory(validation)
add_subdirectory(reliability)

find_package(Catch2 2.13 REQUIRED)

set(SPHMIX_TEST_ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")

# The Catch2 filter a ctest entry runs: every case of the given files (by the file-name tag
# that --filenames-as-tags gives each case), hidden cases left hidden and, with SPHMIX_SKIP_LONG_TESTS, the
# [long] ones left out.
function(sphmix_test_filter out)
  set(skip "~[.]")
  if(SPHMIX_SKIP_LONG_TESTS)
    set(skip "~[long]~[.]")
  endif()
  set(alternatives)
  foreach(src IN LISTS ARGN)
    get_filename_component(stem ${src} NAME_WE)
    list(APPEND alternatives "[#${stem}]${skip}")
  endforeach()
  list(JOIN alternatives "," spec)
  set(${out} "${spec}" PARENT_SCOPE)
endfunction()

# sphmix_add_test_group(<executable> LABELS <label>... TESTS <ctest name> <source> ...)
#
# One Catch2 executable built as a single translation unit (CMake's unity build) from several
# test files, each pair of TESTS naming a ctest entry and a file it runs (a name given with
# several files runs them all). The test files of an area instantiate the same mixtures,
# terms and stepping policies, and the compiler spends most of a test's build there: compiled
# together, they are instantiated once (the six validation files: 121 s with g++ -O3, against
# 6 x 60-77 s apart). Each file stays a ctest entry of its own, so that ctest still runs them
# two at a time and a failure names the file.
function(sphmix_add_test_group exe)
  cmake_parse_arguments(ARG "" "" "TESTS;LABELS" ${ARGN})
  list(LENGTH ARG_TESTS count)
  math(EXPR odd "${count} % 2")
  if(count EQUAL 0 OR odd)
    message(FATAL_ERROR "sphmix_add_test_group(${exe}): TESTS takes pairs <ctest name> <source>")
  endif()
  set(sources)
  set(names)
  math(EXPR last "${count} - 1")
  foreach(i RANGE 0 ${last} 2)
    math(EXPR j "${i} + 1")
    list(GET ARG_TESTS ${i} name)
    list(GET ARG_TESTS ${j} src)
    list(APPEND sources ${src})
    list(APPEND names ${name})
    list(APPEND _sources_of_${name} ${src})
  endforeach()
  list(REMOVE_DUPLICATES names)
  add_executable(${exe} ${sources})
  # sphmix::scenario brings the library and the project's cases, which many tests build on.
  target_link_libraries(${exe} PRIVATE sphmix::scenario sphmix_warnings Catch2::Catch2WithMain)
  set_target_properties(${exe} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  foreach(name IN LISTS names)
    sphmix_test_filter(spec ${_sources_of_${name}})
    # --warn NoTests: a filter that selects nothing (a renamed file) fails instead of passing.
    add_test(NAME ${name} COMMAND ${exe} --filenames-as-tags --warn NoTests "${spec}")
    # ctest runs two tests at a time on this project's 2-core CI machine: each test gets one
    # OpenMP thread (tests that compare thread counts set them explicitly), and idle threads
    # sleep instead of spinning, so that a test never waits on a thread whose core is taken.
    set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABELS}" ENVIRONMENT "${SPHMIX_TEST_ENVIRONMENT}")
  endforeach()
endfunction()

# An area's tests, one ctest entry for all its files.
function(sphmix_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LABELS" ${ARGN})
  set(pairs)
  foreach(src IN LISTS ARG_SOURCES)
    list(APPEND pairs ${name} ${src})
  endforeach()
  sphmix_add_test_group(${name} TESTS ${pairs} LABELS ${ARG_LABELS})
endfunction()

# Groups by what the files instantiate. Each group is one translation unit; test_parallel_openmp
# is apart because it compiles the determinism checks with a different definition.
sphmix_add_test_group(test_unit LABELS unit TESTS
  test_kernel kernel/test_kernels.cpp
  test_particles particles/test_particle_set.cpp
  test_neighbour neighbour/test_neighbour_search.cpp
  test_neighbour neighbour/test_pair_list.cpp
  test_neighbour neighbour/test_spatial_order.cpp
  test_operators operators/test_operators.cpp
  test_operators operators/test_linear_fit.cpp
  test_concepts core/test_concepts.cpp
  test_core core/test_positive_part.cpp
  test_step step/test_stepping.cpp
  test_step step/test_run.cpp
  test_io io/test_atomic_file.cpp
  test_io io/test_csv.cpp
  test_io io/test_vtu.cpp
  test_verification verification/test_biot1d.cpp
  test_verification verification/test_load_history.cpp
  test_verification verification/test_mandel.cpp
  test_setup setup/test_setup.cpp)
sphmix_add_test(test_parallel SOURCES parallel/test_determinism.cpp parallel/test_team.cpp parallel/test_governor.cpp
                LABELS unit)
# The same determinism checks with OpenMP regions instead of the thread team (the
# SPHMIX_OPENMP_REGIONS fallback of parallel/for_each.hpp), so that it stays correct.
sphmix_add_test(test_parallel_openmp_regions SOURCES parallel/test_determinism.cpp LABELS unit)
target_compile_definitions(test_parallel_openmp_regions PRIVATE SPHMIX_OPENMP_REGIONS)

# Physics of the mixture and its terms; boundary handlers against physics (frictional contact
# on a plane, the servo plate, ghost walls and a drained plate at rest, drainage through a
# porous plate, the tractions of no-slip and free-slip walls).
sphmix_add_test_group(test_physics LABELS physics TESTS
  test_materials physics/test_materials.cpp
  test_mixture physics/test_mixture.cpp
  test_artificial_stress physics/test_artificial_stress.cpp
  test_drucker_prager physics/test_drucker_prager.cpp
  test_infinite_slope physics/test_infinite_slope.cpp
  test_water_only step/test_water_only.cpp)
sphmix_add_test_group(test_boundary LABELS physics boundary TESTS
  test_boundary_sliding boundary/test_sliding_block.cpp
  test_boundary_servo boundary/test_servo_plate.cpp
  test_boundary_rest boundary/test_geostatic_rest.cpp
  test_boundary_drainage boundary/test_drainage.cpp
  test_boundary_drained_ghosts boundary/test_drained_ghosts.cpp
  test_boundary_slip boundary/test_noslip_walls.cpp
  test_boundary_free_surface boundary/test_free_surface.cpp
  test_box_faces setup/test_box_faces.cpp
  test_boundary_footing boundary/test_footing.cpp
  test_boundary_periodic_walls boundary/test_periodic_walls.cpp
  test_boundary_periodic_box boundary/test_periodic_box.cpp)

# What reads scenario files (TOML, through sphmix::scenario): the scenario reader, the memory
# estimate against a built consolidation mixture, checkpoint/restart bit for bit (servo drained
# plate included), corrupted and truncated checkpoints rejected, blow-up detection and the run
# watch.
sphmix_add_test_group(test_consolidation LABELS unit TESTS
  test_scenario scenario/test_consolidation_scenario.cpp
  test_scenario scenario/test_toml_text.cpp
  test_analysis analysis/test_resources.cpp
  test_reliability reliability/test_checkpoint.cpp
  test_reliability reliability/test_health.cpp
  test_reliability reliability/test_watch.cpp)
target_compile_definitions(test_consolidation PRIVATE
  SPHMIX_CONSOLIDATION_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples/consolidation")
set_tests_properties(test_reliability PROPERTIES LABELS "unit;reliability")

# Verification suite beyond the paper (docs/validation.md, "Verification suite"): short, coarse
# versions of the cases that examples/verification runs in full, each asserting its bound
# against reference numbers computed from the formulas (physics.md §4).
sphmix_add_test_group(validation LABELS validation TESTS
  validation_step_load validation/test_step_load.cpp
  validation_geostatic validation/test_geostatic.cpp
  validation_gravity validation/test_gravity_consolidation.cpp
  validation_oedometer3d validation/test_oedometer3d.cpp
  validation_mandel validation/test_mandel.cpp
  validation_seepage validation/test_seepage.cpp)

add_subdirectory(meta)

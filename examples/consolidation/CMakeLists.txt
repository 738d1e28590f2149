find_package(CLI11 REQUIRED)

add_executable(consolidation main.cpp)
target_link_libraries(consolidation PRIVATE sphmix::scenario sphmix_warnings CLI11::CLI11)

if(SPHMIX_BUILD_TESTS)
  # CI's short run of the main job: coarse, shortened end time, same error bound on the
  # pore pressure (5 % of the load for t >= 0.5 s) checked by the program itself.
  add_test(NAME consolidation_short
           COMMAND consolidation ${CMAKE_CURRENT_SOURCE_DIR}/paper.toml --end-time 2.0 --no-plots --no-vtu
                   --output ${CMAKE_CURRENT_BINARY_DIR}/short-run --check-pressure-error 0.05)
  set_tests_properties(consolidation_short PROPERTIES LABELS "validation" TIMEOUT 900
                       ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
  # Reliability paths of the example (reliability_test.cmake): restart after SIGTERM is bit for
  # bit, bad checkpoints refused; blow-ups diagnosed with the last good state written; every
  # bad scenario in bad_inputs/ rejected with its message.
  foreach(mode restart blowup bad_input)
    add_test(NAME consolidation_${mode}
             COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:consolidation> -DSRC=${CMAKE_CURRENT_SOURCE_DIR}
                     -DWORK=${CMAKE_CURRENT_BINARY_DIR}/reliability-${mode} -DMODE=${mode}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/reliability_test.cmake)
    set_tests_properties(consolidation_${mode} PROPERTIES LABELS "reliability" TIMEOUT 300
                         ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE;OMP_NUM_THREADS=1")
  endforeach()
  # The parameter sweep's CI subset (scripts/sweep.py --subset ci; docs/validation.md,
  # "Parameter sweep"): seven cheap cases at spacing H/20 with short end times, one at a time
  # (about a minute on one core in Release), each judged against Biot's solution by the sweep's
  # bounds; fails if any case breaks one. Needs Python >= 3.11 (tomllib): without it the test
  # is reported as skipped.
  find_package(Python3 3.11 COMPONENTS Interpreter)
  if(Python3_Interpreter_FOUND)
    add_test(NAME consolidation_sweep
             COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/sweep.py --subset ci --jobs 1
                     --binary $<TARGET_FILE:consolidation> --work ${CMAKE_CURRENT_BINARY_DIR}/sweep-ci)
  else()
    add_test(NAME consolidation_sweep
             COMMAND ${CMAKE_COMMAND} -E echo "consolidation_sweep skipped: no Python >= 3.11 interpreter found")
    set_tests_properties(consolidation_sweep PROPERTIES SKIP_REGULAR_EXPRESSION "consolidation_sweep skipped")
  endif()
  set_tests_properties(consolidation_sweep PROPERTIES LABELS "sweep" TIMEOUT 600
                       ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE;OMP_NUM_THREADS=1")
endif()

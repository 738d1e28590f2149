# A dry elastic block on a frictionless floor with free faces, from the library's public set-up
# API alone (a dry box, DrySoilStep, run()); its ctest checks the settled stresses against the
# exact static solution under both integrators.
add_executable(dry_block main.cpp)
target_link_libraries(dry_block PRIVATE sphmix::sphmix sphmix_warnings)
if(SPHMIX_BUILD_TESTS)
  add_test(NAME example_dry_block COMMAND dry_block)
  set_tests_properties(example_dry_block PROPERTIES LABELS "physics;example" ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
endif()

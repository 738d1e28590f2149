# A column of one's own geometry from the library's public set-up API alone (sphmix::sphmix, no
# scenario file, no toml++); its ctest runs it and checks the mid-depth pressure against Biot.
add_executable(column main.cpp)
target_link_libraries(column PRIVATE sphmix::sphmix sphmix_warnings)
if(SPHMIX_BUILD_TESTS)
  add_test(NAME example_column COMMAND column 2)
  add_test(NAME example_column_3d COMMAND column 3)
  set_tests_properties(example_column example_column_3d PROPERTIES LABELS "physics;example"
                       ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
endif()

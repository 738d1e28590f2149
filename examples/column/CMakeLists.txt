# A column of one's own geometry from the library's public set-up API alone (sphmix::sphmix, no
# scenario file, no toml++); its ctest runs it and checks the mid-depth pressure against Biot.
add_executable(column main.cpp)
target_link_libraries(column PRIVATE sphmix::sphmix sphmix_warnings)
if(SPHMIX_BUILD_TESTS)
  add_test(NAME example_column COMMAND column)
  set_tests_properties(example_column PROPERTIES LABELS "physics;example" ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
endif()

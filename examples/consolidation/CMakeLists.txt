find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)

add_executable(consolidation main.cpp)
target_link_libraries(consolidation PRIVATE sphmix::sphmix sphmix_warnings tomlplusplus::tomlplusplus CLI11::CLI11)

if(SPHMIX_BUILD_TESTS)
  # CI's short run of the main job: coarse, shortened end time, same error bound on the
  # pore pressure (5 % of the load for t >= 0.5 s) checked by the program itself.
  add_test(NAME consolidation_short
           COMMAND consolidation ${CMAKE_CURRENT_SOURCE_DIR}/paper.toml --end-time 2.0 --no-plots --no-vtu
                   --output ${CMAKE_CURRENT_BINARY_DIR}/short-run --check-pressure-error 0.05)
  set_tests_properties(consolidation_short PROPERTIES LABELS "validation" TIMEOUT 900
                       ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
endif()

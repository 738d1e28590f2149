# Verification suite beyond the paper (docs/validation.md, "Verification suite"): short, coarse
# versions of the cases that examples/verification runs in full, each asserting its bound
# against reference numbers computed from the formulas (physics.md §4).
find_package(tomlplusplus REQUIRED)
function(sphmix_add_validation name)
  sphmix_add_test(${name} SOURCES ${ARGN} LABELS validation)
  target_link_libraries(${name} PRIVATE tomlplusplus::tomlplusplus)
endfunction()
sphmix_add_validation(validation_step_load test_step_load.cpp)
sphmix_add_validation(validation_geostatic test_geostatic.cpp)
sphmix_add_validation(validation_gravity test_gravity_consolidation.cpp)
sphmix_add_validation(validation_oedometer3d test_oedometer3d.cpp)
sphmix_add_validation(validation_mandel test_mandel.cpp)
sphmix_add_validation(validation_seepage test_seepage.cpp)

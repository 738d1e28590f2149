# sphmix::scenario: the consolidation scenario (struct, TOML reader, set-up) and the
# verification cases (step load, geostatic stage, 3-D oedometer, Mandel, seepage). Header-only
# like the library, on top of it; toml++ v3 reads the scenario files. Not installed: a program
# of one's own builds its case from the library's headers (include/sphmix).
add_library(sphmix_scenario INTERFACE)
add_library(sphmix::scenario ALIAS sphmix_scenario)
file(GLOB_RECURSE SPHMIX_SCENARIO_HEADERS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/include/sphmix/scenario/*.hpp")
target_sources(sphmix_scenario INTERFACE FILE_SET HEADERS BASE_DIRS "${CMAKE_CURRENT_SOURCE_DIR}/include"
               FILES ${SPHMIX_SCENARIO_HEADERS})
target_link_libraries(sphmix_scenario INTERFACE sphmix::sphmix tomlplusplus::tomlplusplus)
if(SPHMIX_VERIFY_HEADERS)
  set_property(TARGET sphmix_scenario PROPERTY VERIFY_INTERFACE_HEADER_SETS ON)
endif()

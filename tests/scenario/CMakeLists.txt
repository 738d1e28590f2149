# Scenario files (TOML) need toml++ v3. Debian's libtomlplusplus-dev ships a CMake config
# (a shared library used with TOML_HEADER_ONLY=0 TOML_SHARED_LIB=1); otherwise try pkg-config,
# and fall back to the header alone (toml++ is header-only by default).
find_package(tomlplusplus 3 QUIET CONFIG)
set(_sphmix_toml_target "")
if(TARGET tomlplusplus::tomlplusplus)
  set(_sphmix_toml_target tomlplusplus::tomlplusplus)
else()
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(SPHMIX_TOMLPP QUIET IMPORTED_TARGET tomlplusplus>=3)
  endif()
  if(TARGET PkgConfig::SPHMIX_TOMLPP)
    set(_sphmix_toml_target PkgConfig::SPHMIX_TOMLPP)
  else()
    find_path(SPHMIX_TOMLPP_INCLUDE_DIR toml++/toml.h)
    if(SPHMIX_TOMLPP_INCLUDE_DIR)
      add_library(sphmix_tomlplusplus_headers INTERFACE)
      target_include_directories(sphmix_tomlplusplus_headers SYSTEM INTERFACE ${SPHMIX_TOMLPP_INCLUDE_DIR})
      target_compile_definitions(sphmix_tomlplusplus_headers INTERFACE TOML_HEADER_ONLY=1)
      set(_sphmix_toml_target sphmix_tomlplusplus_headers)
    endif()
  endif()
endif()

if(NOT _sphmix_toml_target)
  message(WARNING "toml++ (<toml++/toml.h>) not found: skipping the scenario tests")
  return()
endif()

sphmix_add_test(test_scenario SOURCES test_consolidation_scenario.cpp test_toml_text.cpp LABELS unit)
target_link_libraries(test_scenario PRIVATE ${_sphmix_toml_target})
target_compile_definitions(test_scenario PRIVATE
  SPHMIX_CONSOLIDATION_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples/consolidation")

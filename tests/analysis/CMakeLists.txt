# The memory estimate against a built consolidation mixture (scenario headers: toml++).
find_package(tomlplusplus REQUIRED)
sphmix_add_test(test_analysis SOURCES test_resources.cpp LABELS unit)
target_link_libraries(test_analysis PRIVATE tomlplusplus::tomlplusplus)

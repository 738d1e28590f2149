# Reliability: checkpoint/restart bit for bit (servo drained plate included), corrupted and
# truncated checkpoints rejected, blow-up detection. The consolidation set-up needs toml++.
find_package(tomlplusplus 3 QUIET CONFIG)
if(NOT TARGET tomlplusplus::tomlplusplus)
  message(WARNING "toml++ CMake package not found: skipping the reliability tests")
  return()
endif()
sphmix_add_test(test_reliability SOURCES test_checkpoint.cpp test_health.cpp test_watch.cpp LABELS unit reliability)
target_link_libraries(test_reliability PRIVATE tomlplusplus::tomlplusplus)

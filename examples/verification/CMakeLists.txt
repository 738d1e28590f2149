find_package(CLI11 REQUIRED)

# The verification suite's full runs (figures for docs/validation.md); the short versions are
# the `validation` ctests in tests/validation.
add_executable(verification main.cpp)
target_link_libraries(verification PRIVATE sphmix::scenario sphmix_warnings CLI11::CLI11)

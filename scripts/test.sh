#!/usr/bin/env bash
# The test command (README): from a fresh clone on Debian 12, installs what is missing
# (scripts/setup.sh; needs root or sudo), configures and builds the `release` preset
# (g++, Release, -Werror) and runs every test.
# Exits nonzero on any failure. Re-running reuses build/release.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

step() { printf '\n=== test.sh: %s ===\n' "$*"; }

step "setup (scripts/setup.sh)"
bash scripts/setup.sh

step "configure (cmake --preset release)"
cmake --preset release

step "build (cmake --build --preset release)"
cmake --build --preset release

step "test (ctest --preset release)"
ctest --preset release

step "all tests passed"

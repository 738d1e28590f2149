#!/usr/bin/env bash
# The main command (README): installs what is missing (scripts/setup.sh; needs root or sudo),
# builds the `release` preset and runs the main job. Extra arguments go to the job.
#
# The job is main_job below, the one place to change. For now it is a quick, representative
# subset of the core benchmarks (kernel evaluation; cell list build, visit, search and density
# against the nanoflann KD-tree, 2-D and 3-D, 1 and 2 threads, N = 1e4); set
# SPHMIX_BENCH_FILTER to choose others (".*" for all). The consolidation example will replace it.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

build_dir=build/release

main_job() {
  local bench="${build_dir}/bench/bench_core"
  if [[ ! -x "${bench}" ]]; then
    echo "run.sh: ${bench} was not built (no bench/ yet, or benchmarks disabled); nothing to run." >&2
    return 0
  fi
  local filter="${SPHMIX_BENCH_FILTER:-BM_kernel|/N:1e4/sorted/}"
  echo "run.sh: ${bench} --benchmark_filter='${filter}' $*"
  "${bench}" --benchmark_filter="${filter}" "$@"
}

step() { printf '\n=== run.sh: %s ===\n' "$*"; }

step "setup (scripts/setup.sh)"
bash scripts/setup.sh

step "configure and build (release preset)"
cmake --preset release
cmake --build --preset release

step "main job"
main_job "$@"

#!/usr/bin/env bash
# The main command (README): installs what is missing (scripts/setup.sh; needs root or sudo),
# configures the `release` preset, builds only the main job's target (the tests and benchmarks
# are the test command's: scripts/test.sh) and runs the main job. Extra arguments
# go to the job.
#
# The job is main_job below, the one place to change: the consolidation example with its
# built-in default scenario (the paper's case, 10 s simulated), leaving profiles.csv,
# history.csv, VTU/PVD files and PNG figures in ./consolidation-output. Extra arguments go to
# the program (e.g. a scenario file, --spacing 0.25, --end-time 2, --help).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

build_dir=build/release

main_job() {
  local exe="${build_dir}/examples/consolidation/consolidation"
  # Idle OpenMP threads sleep instead of spinning: on a machine whose cores are shared, spinning
  # threads waiting for a descheduled one made the paper case 19x slower (0.3 s simulated:
  # 27.2 s wall unset, 1.43 s passive; docs/performance.md). libgomp reads it at start-up.
  export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}"
  echo "run.sh: ${exe} --output consolidation-output $*"
  "${exe}" --output consolidation-output "$@"
}

step() { printf '\n=== run.sh: %s ===\n' "$*"; }

step "setup (scripts/setup.sh)"
bash scripts/setup.sh

step "configure (release preset) and build the example's target"
cmake --preset release
cmake --build "${build_dir}" --target consolidation

step "main job"
main_job "$@"

#!/usr/bin/env bash
# Threads on a shared machine: the consolidation example (paper case, release build) on one
# thread, on two fixed threads and on the default (automatic, governed) choice, with 0 and with
# N competing busy processes that this script starts itself, the runs alternated. Prints each
# run's wall time (the example's own timer, summary.txt's wall_s) and, per load, the median of
# each choice and its ratio to the best fixed count.
#   bash scripts/bench_contention.sh [end_time=2] [repeats=3] [busy=1]
# Needs build/release/examples/consolidation/consolidation (bash scripts/run.sh --help builds it).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
end_time="${1:-2}"
repeats="${2:-3}"
busy_max="${3:-1}"
exe=build/release/examples/consolidation/consolidation
[[ -x "${exe}" ]] || { echo "bench_contention: ${exe} is not built" >&2; exit 2; }
work=$(mktemp -d)
busy_pids=()
cleanup() { for p in "${busy_pids[@]}"; do kill "${p}" 2>/dev/null || true; done; rm -rf "${work}"; }
trap cleanup EXIT
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}"

run() {  # threads -> wall seconds
  "${exe}" --end-time "${end_time}" --threads "$1" --no-vtu --no-plots -q -o "${work}/run" >/dev/null
  sed -n 's/^wall_s = //p' "${work}/run/summary.txt"
}
median() { sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }

printf '%-6s %-9s %s\n' busy threads "wall_s (each run)"
for ((busy = 0; busy <= busy_max; ++busy)); do
  while ((${#busy_pids[@]} < busy)); do
    (while :; do :; done) &
    busy_pids+=($!)
  done
  declare -A walls=()
  for ((r = 0; r < repeats; ++r)); do
    for t in 1 2 0; do walls[$t]+="$(run "${t}") "; done
  done
  declare -A med=()
  for t in 1 2 0; do
    med[$t]=$(tr ' ' '\n' <<<"${walls[$t]}" | sed '/^$/d' | median)
    printf '%-6s %-9s %s\n' "${busy}" "$([[ $t == 0 ]] && echo default || echo "${t}")" "${walls[$t]}"
  done
  best=$(printf '%s\n' "${med[1]}" "${med[2]}" | sort -g | head -1)
  printf 'busy %d: median wall one thread %s s, two %s s, default %s s; default / best fixed = %.2f\n' "${busy}" \
    "${med[1]}" "${med[2]}" "${med[0]}" "$(awk -v d="${med[0]}" -v b="${best}" 'BEGIN {print d / b}')"
  unset walls med
done

#!/usr/bin/env bash
# Fuzzes the scenario reader (fuzz/fuzz_scenario.cpp) with libFuzzer for a bounded time.
#   bash scripts/fuzz.sh [SECONDS]      (default 60)
# Builds with clang++-14 -fsanitize=fuzzer,address,undefined in build/fuzz, seeds from the
# corpus kept in fuzz/corpus (valid and broken scenario files; never modified: new inputs go to
# build/fuzz/corpus), and exits nonzero if the fuzzer finds a crash, a hang, a leak, a sanitizer
# report or an exception other than ScenarioError; the input is saved as build/fuzz/crash-*.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

seconds="${1:-60}"
build=build/fuzz

cmake -S fuzz -B "${build}" -G Ninja -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "${build}" -j2

mkdir -p "${build}/corpus"
# -jobs/-workers stay at one: the machine has two cores shared with others.
set +e
"${build}/fuzz_scenario" "${build}/corpus" fuzz/corpus -dict=fuzz/scenario.dict \
  -max_total_time="${seconds}" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
  -artifact_prefix="${build}/" -print_final_stats=1 >"${build}/last-run.log" 2>&1
status=$?
set -e
if [[ ${status} -ne 0 ]]; then
  tail -n 40 "${build}/last-run.log" >&2
  echo "fuzz: FAILED (libFuzzer exit ${status}); input saved as ${build}/crash-* (or leak-*, timeout-*);" \
       "reproduce with: ${build}/fuzz_scenario <that file>; full log ${build}/last-run.log" >&2
  exit "${status}"
fi
grep -E '^(Done|stat::(number_of_executed_units|average_exec_per_sec|new_units_added|peak_rss_mb))' "${build}/last-run.log"
echo "fuzz: no crash in ${seconds} s (corpus: $(ls fuzz/corpus | wc -l) seeds + $(ls "${build}/corpus" | wc -l) found)"

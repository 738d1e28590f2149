#!/usr/bin/env python3
"""Tables and plot data from bench_step's JSON output (docs/performance.md, "The full
two-phase step"). Usage: step_table.py run1.json [run2.json ...] > step_throughput.dat
For each case the best (lowest real time) of the runs is kept. Prints one block per
(dimension, threads), one line per N: dim N_per_phase threads updates_per_s ms_per_step bytes_per_particle
list_bytes_per_particle updates_per_cpu_s (updates per second of process CPU time)."""
import json
import re
import sys

best = {}
for path in sys.argv[1:]:
    for b in json.load(open(path))["benchmarks"]:
        m = re.match(r"BM_step/(\d)D/N:(\w+)/threads:(\d)", b["name"])
        # Repetitions' aggregates (mean, median, stddev, cv) are not runs.
        if not m or b.get("error_occurred") or b.get("run_type") == "aggregate":
            continue
        key = (int(m.group(1)), int(b["N"]), int(m.group(3)))
        if key not in best or b["real_time"] < best[key]["real_time"]:
            best[key] = b
print("# dim N_per_phase threads updates_per_s ms_per_step bytes_per_particle list_bytes_per_particle updates_per_cpu_s")
print("# blocks (gnuplot index): 2-D 1 thread, 2-D 2 threads, 3-D 1 thread, 3-D 2 threads")
for dim, t in [(2, 1), (2, 2), (3, 1), (3, 2)]:
    for (d, n, tt), b in sorted(best.items()):
        if (d, tt) == (dim, t):
            print(d, n, tt, "%.4g" % b["updates_per_s"], "%.4g" % b["real_time"], "%.0f" % b["bytes_per_particle"],
                  "%.0f" % b["list_bytes_per_particle"], "%.4g" % (b["updates_per_s"] * b["real_time"] / b["cpu_time"]))
    print("\n")

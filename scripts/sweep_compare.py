#!/usr/bin/env python3
"""Side by side, as a Markdown table, the cases two sweep runs have in common.

    python3 scripts/sweep_compare.py BASE.csv OTHER.csv [--labels BASE OTHER]

BASE.csv and OTHER.csv are sweep.csv files written by scripts/sweep.py (for example
docs/validation/sweep.csv and the sweep.csv of a run with --set ... --work DIR). Each row gives,
for both runs, the worst pressure error (% of the load), the settlement error, the outflow over
Biot's, when the plate came within 1 % of its target for good, and whether the case met its bounds.
"""
import argparse
import csv
import math


def read(path):
    with open(path, newline="") as f:
        return {row["name"]: row for row in csv.DictReader(f)}


def pct(x, signed=False):
    v = 100.0 * float(x)
    return ("%+.1f %%" if signed else "%.1f %%") % v


def rise(x):
    v = float(x)
    return "never" if math.isnan(v) else "%.2f s" % v


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("base")
    ap.add_argument("other")
    ap.add_argument("--labels", nargs=2, default=["base", "other"])
    a = ap.parse_args()
    base, other = read(a.base), read(a.other)
    names = [n for n in base if n in other]
    lb, lo = a.labels
    head = "| case | worst p error, %s → %s | settlement error | outflow / Biot | plate within 1 %% from | result |"
    print(head % (lb, lo))
    print("| --- | --- | --- | --- | --- | --- |")
    for n in names:
        b, o = base[n], other[n]
        res = lambda r: "pass" if r["pass"] == "True" else "fail"
        print(
            "| %s | %s → %s | %s → %s | %.3g → %.3g | %s → %s | %s → %s |"
            % (
                n,
                pct(b["pressure_error"]),
                pct(o["pressure_error"]),
                pct(b["settlement_error"], True),
                pct(o["settlement_error"], True),
                float(b["outflow_over_biot"]),
                float(o["outflow_over_biot"]),
                rise(b["rise_time_s"]),
                rise(o["rise_time_s"]),
                res(b),
                res(o),
            )
        )


if __name__ == "__main__":
    main()

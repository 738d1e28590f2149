#!/usr/bin/env python3
"""Tables for docs/validation.md from consolidation output directories.

usage: tables.py RUN_DIR [RUN_DIR ...]

For every run: the max |p - p_Biot| along the centreline as a fraction of the load at each
profile time, the settlement error, outflow against settlement volume, pore-volume change and Biot's drained volume,
the plate-stress rise time and the run time (from summary.txt). Then, for runs that differ
only in spacing, the observed convergence order of the late-time (t >= 0.5 s) error.
"""
import csv
import math
import os
import sys


def read_summary(d):
    out = {}
    with open(os.path.join(d, "summary.txt")) as f:
        for line in f:
            k, _, v = line.partition("=")
            out[k.strip()] = float(v)
    return out


def read_profiles(d, load):
    err = {}
    with open(os.path.join(d, "profiles.csv")) as f:
        for r in csv.DictReader(f):
            t = float(r["time_s"])
            e = abs(float(r["p_excess_pa"]) - float(r["p_reference_pa"])) / load
            err[t] = max(err.get(t, 0.0), e)
    return err


def scenario_value(d, table, key):
    section = None
    with open(os.path.join(d, "scenario.toml")) as f:
        for line in f:
            line = line.split("#")[0].strip()
            if line.startswith("["):
                section = line.strip("[]")
            elif "=" in line and section == table:
                k, _, v = line.partition("=")
                if k.strip() == key:
                    return float(v)
    raise KeyError(key)


def main(dirs):
    rows = []
    for d in dirs:
        load = scenario_value(d, "load", "stress")
        s = read_summary(d)
        e = read_profiles(d, load)
        rows.append((d, scenario_value(d, "geometry", "spacing"), scenario_value(d, "water", "sound_speed"), s, e))
    times = sorted({t for r in rows for t in r[4]})
    print("| run | Δd [m] | c_f [m/s] | " + " | ".join(f"t = {t:g} s" for t in times) +
          " | worst t ≥ 0.5 s | settlement err | outflow / ΔV_pore | outflow / Biot | plate within 1 % from | wall [s] |")
    print("|" + " --- |" * (len(times) + 10))
    for d, dd, cf, s, e in rows:
        late = max((v for t, v in e.items() if t >= 0.5 - 1e-9), default=float("nan"))
        cells = [f"{100 * e[t]:.2f} %" if t in e else "" for t in times]
        serr = 100 * (s["settlement_m"] - s["settlement_reference_m"]) / s["settlement_reference_m"]
        rise = f"{s['plate_rise_time_s']:.2f} s" if s["plate_rise_time_s"] >= 0 else "never"
        # Biot's drained volume (settlement volume less the water's compression); a summary
        # without outflow_reference_m2 leaves the cell empty.
        biot = f"{s['outflow_m2'] / s['outflow_reference_m2']:.4f}" if "outflow_reference_m2" in s else ""
        print(f"| {os.path.basename(d.rstrip('/'))} | {dd:g} | {cf:g} | " + " | ".join(cells) +
              f" | {100 * late:.2f} % | {serr:+.2f} % | {s['outflow_m2'] / s['pore_volume_change_m2']:.4f} | {biot} | {rise} | {s['wall_s']:.1f} |")
    # Observed order between successive spacings of the same sound speed, on common times >= 0.5 s.
    by_cf = {}
    for r in rows:
        by_cf.setdefault(r[2], []).append(r)
    for cf, rs in sorted(by_cf.items()):
        rs.sort(key=lambda r: -r[1])
        for a, b in zip(rs, rs[1:]):
            common = [t for t in a[4] if t in b[4] and t >= 0.5 - 1e-9]
            if not common:
                continue
            ea = max(a[4][t] for t in common)
            eb = max(b[4][t] for t in common)
            order = math.log(ea / eb) / math.log(a[1] / b[1]) if ea > 0 and eb > 0 else float("nan")
            print(f"\nc_f = {cf:g} m/s: Δd {a[1]:g} → {b[1]:g} m, worst error over t ∈ {{{', '.join(f'{t:g}' for t in common)}}} s:"
                  f" {100 * ea:.2f} % → {100 * eb:.2f} %, observed order {order:.2f}")


if __name__ == "__main__":
    main(sys.argv[1:])

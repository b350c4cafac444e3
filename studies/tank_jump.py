#!/usr/bin/env python3
"""The hydrostatic tank at rest with a refinement zone at dx/2: how much the jump stirs it.

Runs `cases/hydrostatic_tank.toml` (uniform) and `cases/hydrostatic_tank_refined.toml` with the
default split (square, h from the spacing) under both pair treatments at the jump
(`refinement.jump`), with and without its Fickian shifting, and prints, over t in [T0, T1], the
largest speed over sqrt(g H) (H = 0.4 m) and the largest and mean pressure L2 error against the
hydrostatic pressure. The tank should stay at rest: every figure is an error.

    python3 studies/tank_jump.py --bin target/release/vrsph [--threads 1] [--from 0.1] [--to 1.0]
"""

import argparse
import csv
import math
import pathlib
import subprocess
import sys
import tempfile

DEFAULT_SPLIT = ["refinement.pattern=square", "refinement.split_h=spacing", "refinement.merge_h=spacing",
                 "refinement.orient=velocity"]
ROWS = [
    ("uniform tank", "cases/hydrostatic_tank.toml", []),
    ("zone at dx/2, symmetric", "cases/hydrostatic_tank_refined.toml", DEFAULT_SPLIT),
    ("zone at dx/2, corrected", "cases/hydrostatic_tank_refined.toml", DEFAULT_SPLIT + ["refinement.jump=corrected"]),
    ("zone at dx/2, symmetric, no shifting", "cases/hydrostatic_tank_refined.toml",
     DEFAULT_SPLIT + ["physics.shifting.a=0"]),
    ("zone at dx/2, corrected, no shifting", "cases/hydrostatic_tank_refined.toml",
     DEFAULT_SPLIT + ["refinement.jump=corrected", "physics.shifting.a=0"]),
    ("paper's split (the shipped refined case), symmetric", "cases/hydrostatic_tank_refined.toml", []),
    ("paper's split, corrected", "cases/hydrostatic_tank_refined.toml", ["refinement.jump=corrected"]),
]


def run(binary, case, sets, threads, until):
    with tempfile.TemporaryDirectory() as d:
        metrics = pathlib.Path(d) / "m.csv"
        cmd = [binary, "run", case, "--quiet", "--threads", str(threads), "--until", str(until), "--metrics",
               str(metrics)] + [a for kv in sets for a in ("--set", kv)]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            return None, r.stderr.strip().splitlines()[-1] if r.stderr.strip() else f"exit {r.returncode}"
        with open(metrics) as f:
            return list(csv.DictReader(f)), None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default="target/release/vrsph")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--from", dest="t0", type=float, default=0.1)
    ap.add_argument("--to", dest="t1", type=float, default=1.0)
    a = ap.parse_args()
    scale = math.sqrt(9.81 * 0.4)
    print(f"| run | max speed / sqrt(gH) | pressure L2, max | pressure L2, mean |  (t in [{a.t0}, {a.t1}] s)")
    print("|---|---:|---:|---:|")
    for name, case, sets in ROWS:
        rows, err = run(a.bin, case, sets, a.threads, a.t1)
        if rows is None:
            print(f"| {name} | {err} | | |")
            continue
        w = [r for r in rows if a.t0 <= float(r["time"]) <= a.t1 + 1e-9]
        v = max(float(r["velocity_max"]) for r in w) / scale
        p = [float(r["pressure_l2_rel"]) for r in w]
        print(f"| {name} | {100 * v:.2f}% | {100 * max(p):.2f}% | {100 * sum(p) / len(p):.2f}% |")
        sys.stdout.flush()


if __name__ == "__main__":
    main()

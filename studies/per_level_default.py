#!/usr/bin/env python3
"""Per-level time steps against the global step on the shipped refined cases that run in
minutes: should `time.multi_step = "levels"` be the default?

    cargo build --release
    python3 studies/per_level_default.py --bin target/release/vrsph --out out/per_level

Runs each case with `--set time.multi_step=off` and `=levels` (`--threads 2`, summary and
metrics into --out; a run whose summary is already there is reused) and prints a Markdown
table of each case's own error measure under both, the wall times and the rate evaluations:

- taylor_green_refined, poiseuille_refined: the summary's velocity L2 against the analytic
  solution;
- hydrostatic_tank_refined: the largest pressure L2 and speed of the metrics rows from
  t = 0.1 s (the refined tank test's measure), and the pressure L2 at the end;
- moving_square: the C_D window means over (0, 2], (2, 4], (4, 6], (6, 8] s against SPHERIC
  Test 6's reference (cases/data/spheric6_re100_cd.csv, pressure + viscous parts);
- cylinder_re20_small (studies/cases): the summary's C_D mean over its averaging window.

The long refined cases (cylinder_re20, cylinder_re100, schafer_turek_2d2_refined) are not run.

--set KEY=VALUE (repeatable) is passed to every run, both modes: `--set time.bin_band=none`
measures per-level stepping's band (the global step does not read it). Give each set of
overrides its own --out, as runs are reused by file name.
"""

import argparse
import csv
import json
import pathlib
import subprocess

ROOT = pathlib.Path(__file__).resolve().parent.parent
CASES = ["cases/taylor_green_refined.toml", "cases/poiseuille_refined.toml", "cases/hydrostatic_tank_refined.toml",
         "cases/moving_square.toml", "studies/cases/cylinder_re20_small.toml"]
MODES = ["off", "levels"]


def run(binary, case, mode, out, sets):
    name = pathlib.Path(case).stem
    summary, metrics = out / f"{name}.{mode}.json", out / f"{name}.{mode}.csv"
    if not summary.exists():
        subprocess.run([binary, "run", str(ROOT / case), "--threads", "2", "--quiet", "--set",
                        f"time.multi_step={mode}", "--summary", str(summary), "--metrics", str(metrics)]
                       + [arg for kv in sets for arg in ("--set", kv)],
                       check=True, capture_output=True)
    return json.loads(summary.read_text()), list(csv.DictReader(open(metrics)))


def series(rows, key):
    return [(float(r["time"]), float(r[key])) for r in rows if r.get(key) not in (None, "", "nan")]


def window_mean(s, a, b):
    v = [c for t, c in s if a < t <= b]
    return sum(v) / len(v)


def measures(name, summary, rows):
    """(label, value) pairs of the case's own error measure."""
    e = summary.get("errors") or {}
    if name in ("taylor_green_refined", "poiseuille_refined"):
        return [("velocity L2", f"{e['velocity_l2_rel']:.4%}")]
    if name == "hydrostatic_tank_refined":
        p = max(v for t, v in series(rows, "pressure_l2_rel") if t >= 0.1)
        u = max(v for t, v in series(rows, "velocity_max") if t >= 0.1)
        return [("largest pressure L2, t >= 0.1 s", f"{p:.3%}"), ("largest speed (m/s)", f"{u:.4f}"),
                ("pressure L2 at the end", f"{e['pressure_l2_rel']:.3%}")]
    if name == "moving_square":
        data = [ln.strip().split(",") for ln in open(ROOT / "cases/data/spheric6_re100_cd.csv")
                if not ln.startswith("#")][1:]
        ref = [(float(r[0]), float(r[1]) + float(r[2])) for r in data if r and r[0]]
        cd = series(rows, "body.square.cd")
        return [(f"C_D over ({a}, {a + 2}] s against the reference",
                 f"{window_mean(cd, a, a + 2) / window_mean(ref, a, a + 2) - 1:+.1%}") for a in (0, 2, 4, 6)]
    return [("C_D mean", f"{summary['bodies'][0]['cd_mean']:.4f}")]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=str(ROOT / "target/release/vrsph"))
    ap.add_argument("--out", default="out/per_level")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    print("| case | measure | global step | per-level steps |")
    print("|---|---|---:|---:|")
    for case in CASES:
        name = pathlib.Path(case).stem
        res = {m: run(a.bin, case, m, out, a.set) for m in MODES}
        got = {m: measures(name, *res[m]) for m in MODES}
        for (label, g), (_, lv) in zip(got["off"], got["levels"]):
            print(f"| {name} | {label} | {g} | {lv} |")
        s = {m: res[m][0] for m in MODES}
        print(f"| {name} | wall (s) | {s['off']['wall_secs']:.1f} | {s['levels']['wall_secs']:.1f} |")
        print(f"| {name} | rate evaluations (M); the cost model's ideal | {s['off']['evaluations'] / 1e6:.1f} "
              f"| {s['levels']['evaluations'] / 1e6:.1f}; {s['levels']['evaluations_ideal'] / 1e6:.1f} |")


if __name__ == "__main__":
    main()

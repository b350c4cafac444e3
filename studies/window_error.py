#!/usr/bin/env python3
"""How well a towed cylinder's window mean of C_D is known: runs the three-level layout of
studies/cylinder_zone_front.toml (row `moving`) and, with --reference, the uniform D/20 run,
each with --metrics, and prints the mean of body.cylinder.cd over the window [8, 10] s with
its standard error from block means (blocks of 0.1 to 1 s: the mean's error is read where it
stops growing with the block's length; the metrics rows are 0.05 s apart and correlated).

    cargo build --release
    python3 studies/window_error.py --bin target/release/vrsph [--reference]
"""

import argparse
import csv
import math
import pathlib
import subprocess
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
CASE = ROOT / "studies/cases/cylinder_re20_small.toml"
# The three-level layout (cylinder_zone_front.toml's `moving`, the quick study's `refined`).
from profile_step import CYLINDER_ZONES as ZONES, FICKIAN  # noqa: E402
WINDOW = (8.0, 10.0)


def run(binary, case, sets, metrics, threads):
    cmd = [binary, "run", str(case), "--threads", str(threads), "--quiet", "--metrics", str(metrics)]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True)
    with open(metrics) as f:
        rows = [(float(r["time"]), float(r["body.cylinder.cd"])) for r in csv.DictReader(f)]
    return [(t, cd) for t, cd in rows if WINDOW[0] <= t <= WINDOW[1]]


def block_errors(rows):
    cds = [cd for _, cd in rows]
    mean = sum(cds) / len(cds)
    out = []
    for length in (0.1, 0.25, 0.5, 1.0):
        blocks = {}
        for t, cd in rows:
            blocks.setdefault(min(int((t - WINDOW[0]) / length), int(round((WINDOW[1] - WINDOW[0]) / length)) - 1), []).append(cd)
        means = [sum(b) / len(b) for b in blocks.values()]
        k = len(means)
        if k < 2:
            continue
        var = sum((m - mean) ** 2 for m in means) / (k - 1)
        out.append((length, k, math.sqrt(var / k)))
    return mean, out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=str(ROOT / "target/release/vrsph"))
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--reference", action="store_true", help="also the uniform D/20 run (about 5 min)")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        layered = pathlib.Path(tmp) / "three_levels.toml"
        # The case's own zone (D/10 across the tank) is replaced by the study's two, as the
        # sweep's [[config.zone]] tables replace it.
        text = CASE.read_text()
        head, rest = text.split("[[zone]]", 1)
        layered.write_text(head + "[[probe]]" + rest.split("[[probe]]", 1)[1] + ZONES)
        runs = [("three levels (moving)", layered, FICKIAN)]
        if a.reference:
            runs.append(("uniform D/20 (refinement.every = 0)", CASE, FICKIAN + ["resolution.dx=0.05", "refinement.every=0"]))
        print("| run | rows in the window | C_D mean | standard error, blocks of 0.1 / 0.25 / 0.5 / 1 s (% of the mean) |")
        print("|---|---:|---:|---|")
        for name, case, sets in runs:
            rows = run(a.bin, case, sets, pathlib.Path(tmp) / "m.csv", a.threads)
            mean, errs = block_errors(rows)
            text = " / ".join(f"{100 * e / mean:.2f}" for _, _, e in errs)
            print(f"| {name} | {len(rows)} | {mean:.4f} | {text} |")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""vrsph against PySPH on the Taylor-Green vortex, per particle-step, paired (issue 41).

    cargo build --release
    python3 studies/pysph_throughput.py --bin target/release/vrsph > pysph.md

Each repetition runs vrsph, then PySPH, on the same case size and thread count (A B A B), so
that the machine's drift falls on both. Both run the Taylor-Green vortex at Re 100 in the unit
square from its lattice to `--tf` (0.02 s):

- vrsph: `vrsph run cases/taylor_green.toml --set resolution.dx=1/NX --set time.end=TF
  --threads T`, plain WCSPH as PySPH's scheme is (`--set physics.shifting.beta=0 --set
  physics.density_diffusion.xi=0`: pressure, laminar viscosity and continuity, cubic spline at
  h/dx 1.3); with `--default-case` the case as shipped (Xu shifting, density diffusion). The
  stepping loop's rate is the summary's `particle_steps_per_sec`.
- PySPH: `python -m pysph.examples.taylor_green --scheme wcsph --nx NX --tf TF
  --disable-output` (its example's WCSPH scheme, quintic spline; `--openmp` with
  OMP_NUM_THREADS=T above one thread); the loop's rate is particles x steps over the "Run
  took" seconds it prints, the steps `ceil(tf / dt)` from the dt it prints.

Also the whole process's wall time of each. Prints a Markdown table of the medians and their
ratios per particle-step. PySPH must be importable by `--python` (default: this interpreter;
`pip install pysph==1.0b2` needs a C compiler and builds for minutes); without it the script
says so and measures nothing. Its first run of a configuration compiles the generated kernels
(minutes); a warm-up run of each configuration comes before the timed ones.
"""

import argparse
import json
import math
import os
import pathlib
import re
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent


def pysph_available(python):
    r = subprocess.run([python, "-c", "import pysph; print(pysph.__version__)"], capture_output=True, text=True)
    return r.stdout.strip() if r.returncode == 0 else None


PLAIN = ["--set", "physics.shifting.beta=0", "--set", "physics.density_diffusion.xi=0"]


def run_vrsph(bin_, nx, tf, threads, out, plain):
    summary = pathlib.Path(out) / "summary.json"
    cmd = [
        bin_, "run", str(ROOT / "cases/taylor_green.toml"),
        "--set", f"resolution.dx={1.0 / nx!r}", "--set", f"time.end={tf}",
        "--threads", str(threads), "--summary", str(summary),
    ] + (PLAIN if plain else [])
    t0 = time.monotonic()
    subprocess.run(cmd, check=True, capture_output=True)
    wall = time.monotonic() - t0
    s = json.loads(summary.read_text())
    return s["particle_steps_per_sec"], s["particles"] * s["steps"] / wall


def run_pysph(python, nx, tf, threads, out):
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    cmd = [python, "-m", "pysph.examples.taylor_green", "--scheme", "wcsph", "--nx", str(nx), "--tf", str(tf),
           "--disable-output", "-d", str(out)]
    if threads > 1:
        cmd.append("--openmp")
    t0 = time.monotonic()
    r = subprocess.run(cmd, check=True, capture_output=True, text=True, env=env)
    wall = time.monotonic() - t0
    text = r.stdout + r.stderr
    n, dt = re.search(r"nfluid = (\d+), dt = ([0-9.eE+-]+)", text).groups()
    took = float(re.search(r"Run took: ([0-9.]+) secs", text).group(1))
    steps = math.ceil(float(tf) / float(dt) - 1e-9)
    ps = int(n) * steps
    return ps / took, ps / wall


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=str(ROOT / "target/release/vrsph"))
    ap.add_argument("--python", default=sys.executable, help="the interpreter PySPH is installed for")
    ap.add_argument("--nx", type=int, nargs="+", default=[200, 400], help="particles a side")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--tf", default="0.02", help="end time (s)")
    ap.add_argument("--reps", type=int, default=2)
    ap.add_argument("--default-case", action="store_true", help="vrsph's case as shipped, not plain WCSPH")
    a = ap.parse_args()
    version = pysph_available(a.python)
    if version is None:
        print(f"PySPH is not importable by {a.python}: nothing measured (pip install pysph==1.0b2).")
        return
    side = "the default case" if a.default_case else "plain WCSPH"
    print(f"# vrsph ({a.bin}, {side}) against PySPH {version}, Taylor-Green to t = {a.tf} s, "
          f"{a.reps} paired runs each")
    print()
    print("| particles | threads | vrsph loop (M/s) | PySPH loop (M/s) | ratio, loop | ratio, whole process |")
    print("|---:|---:|---:|---:|---:|---:|")
    for nx in a.nx:
        for threads in a.threads:
            with tempfile.TemporaryDirectory() as tmp:
                run_pysph(a.python, nx, "0.0005", threads, tmp)  # compiles the kernels
                v, p = [], []
                for _ in range(a.reps):
                    v.append(run_vrsph(a.bin, nx, a.tf, threads, tmp, not a.default_case))
                    p.append(run_pysph(a.python, nx, a.tf, threads, tmp))
            vl, vw = statistics.median(x[0] for x in v), statistics.median(x[1] for x in v)
            pl, pw = statistics.median(x[0] for x in p), statistics.median(x[1] for x in p)
            print(f"| {nx * nx} | {threads} | {vl / 1e6:.3f} | {pl / 1e6:.3f} | {vl / pl:.1f}x | {vw / pw:.1f}x |",
                  flush=True)


if __name__ == "__main__":
    main()

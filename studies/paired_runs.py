#!/usr/bin/env python3
"""Paired timing of two vrsph binaries on one case: A, B, A, B, ... on the same machine, so
that a change's speed-up is read off runs made minutes apart (this machine's speed moves by
10-30% over an hour; compare only the ratio printed at the end).

    python3 studies/paired_runs.py --a OLD_BIN --b NEW_BIN --pairs 3 --threads 1 -- \
        cases/taylor_green.toml --set resolution.dx=0.01 --steps 300

Everything after `--` is passed to `vrsph run` (with `--threads`, `--quiet` and `--summary`
added). Prints each run's wall time, each binary's median wall time and median stage times
(the summary's `stage_secs`), and the ratio of the medians (B over A). Also checks that the
two binaries' summaries agree on every key that does not measure the machine (the same keys
`summary_digest.py` keeps), and says so.
"""

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from summary_digest import VOLATILE  # the keys that measure the machine, not the run


def run(binary, args, threads, out):
    cmd = [binary, "run", *args, "--threads", str(threads), "--quiet", "--summary", str(out)]
    subprocess.run(cmd, check=True)
    return json.loads(Path(out).read_text())


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--a", required=True, help="the baseline binary")
    ap.add_argument("--b", required=True, help="the binary measured against it")
    ap.add_argument("--pairs", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("rest", nargs=argparse.REMAINDER, help="-- then the `vrsph run` arguments")
    o = ap.parse_args()
    args = o.rest[1:] if o.rest[:1] == ["--"] else o.rest
    if not args:
        sys.exit("give the case and its arguments after --")
    runs = {"A": [], "B": []}
    last = {}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(o.pairs):
            for name, binary in (("A", o.a), ("B", o.b)):
                s = run(binary, args, o.threads, Path(tmp) / f"{name}.json")
                runs[name].append(s)
                last[name] = s
                print(f"{name}: {s['wall_secs']:.3f} s", flush=True)
    med = {}
    for name, rs in runs.items():
        med[name] = statistics.median(r["wall_secs"] for r in rs)
        stages = {k: round(statistics.median(r["stage_secs"][k] for r in rs), 3) for k in rs[0]["stage_secs"]}
        print(f"{name} median {med[name]:.3f} s, stages {stages}")
    print(f"ratio B / A of the medians: {med['B'] / med['A']:.3f}")
    kept = {n: {k: v for k, v in s.items() if k not in VOLATILE} for n, s in last.items()}
    same = kept["A"] == kept["B"]
    print("summaries: the same results" if same else "summaries: the results DIFFER")


if __name__ == "__main__":
    main()

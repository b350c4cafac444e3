#!/usr/bin/env python3
"""A digest of every shipped case's summary, to show a refactor changes no result bit for bit.

Runs `vrsph run CASE --steps N --threads T --summary S --quiet` for every case in cases/ (and
studies/cases/), drops the keys that measure the machine rather than the run (wall time and
the rates derived from it, the stage timings, the thread count), and prints one line a case:
its name and the SHA-256 of the rest as canonical JSON. Run it before and after a change and
diff the outputs; with --threads 1 and --threads 2 the lines must also agree (determinism).

    python3 studies/summary_digest.py --bin target/release/vrsph --steps 40 > before.txt
    ... change ...
    python3 studies/summary_digest.py --bin target/release/vrsph --steps 40 > after.txt
    diff before.txt after.txt

--set KEY=VALUE applies an override to every case (time.multi_step=levels on the refined
cases covers per-level stepping). --full prints the summaries themselves (the same keys dropped) instead of their hashes, for
finding what moved.
"""

import argparse
import hashlib
import json
import pathlib
import subprocess
import sys
import tempfile

# Keys that depend on the machine and the moment, not on the run's numbers.
VOLATILE = {"wall_secs", "particle_steps_per_sec", "interactions_per_sec", "stage_secs", "threads"}


def digest(binary, case, steps, threads, full, sets):
    with tempfile.TemporaryDirectory() as d:
        summary = pathlib.Path(d) / "s.json"
        cmd = [binary, "run", str(case), "--steps", str(steps), "--threads", str(threads), "--quiet",
               "--summary", str(summary)] + [a for kv in sets for a in ("--set", kv)]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if not summary.exists():
            return f"exit {r.returncode}: {r.stderr.strip()[:200]}"
        s = json.loads(summary.read_text())
    for k in VOLATILE:
        s.pop(k, None)
    text = json.dumps(s, sort_keys=True)
    return text if full else hashlib.sha256(text.encode()).hexdigest()[:16]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default="target/release/vrsph")
    ap.add_argument("--steps", type=int, default=40)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--full", action="store_true")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="an override for every case (repeatable), e.g. time.multi_step=levels")
    ap.add_argument("cases", nargs="*", help="case files (default: every shipped case)")
    a = ap.parse_args()
    root = pathlib.Path(__file__).resolve().parent.parent
    cases = [pathlib.Path(c) for c in a.cases] or sorted(
        list((root / "cases").glob("*.toml")) + list((root / "studies" / "cases").glob("*.toml")))
    for c in cases:
        print(f"{c.name:40s} {digest(a.bin, c, a.steps, a.threads, a.full, a.set)}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""The most a refined row of a sweep could gain at equal error, with a perfect interface.

    vrsph sweep studies/taylor_green_resolution.toml --out out/tg_resolution --threads 2
    python3 studies/refinement_ceiling.py out/tg_resolution/sweep.csv \
        refined_25_50=uniform_25,uniform_50 refined_50_100=uniform_50,uniform_100 \
        refined_100_200=uniform_100,uniform_200

For each `REFINED=BASE,FINE` (rows of one sweep.csv: the refined row, the uniform row at its
base spacing and the one at its zone's spacing) it assumes an interface that costs nothing in
accuracy or time:

- the fine area fraction `a` from the refined row's mean particle count,
  `N = (1 - a) N_base + a N_fine`;
- the error of a run that had the fine run's error on `a` of the domain and the base run's on
  the rest, for a volume-weighted L2 norm: `e* = sqrt((1 - a) e_base^2 + a e_fine^2)`;
- its cost in particle-steps with one global step, `((1 - a) N_base + a N_fine) steps_fine`,
  and with ideal per-level steps, `(1 - a) N_base steps_base + a N_fine steps_fine`, turned into
  seconds at the faster of the two uniform rows' rates (particle-steps per second);
- the uniform front's time at `e*` (log-log interpolation between the two uniform rows that
  bracket it, as `vrsph sweep` computes its equal-error speed-up; `~` where extrapolated).

Prints a Markdown table: the row's error, wall time and equal-error speed-up as measured;
the speed-up it would have at its own error if it ran at the uniform rate (no overhead per
particle-step), with one global step and with ideal per-level steps; and the same for a
perfect interface, `e*`. The last two are the ceiling of a treatment that acts at the jump
only; a treatment that also lowers the coarse region's error (a corrected operator) can pass
`e*`, and the middle columns hold it to its own error.
"""

import csv
import math
import sys


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    rows = {r["name"]: r for r in csv.DictReader(open(sys.argv[1]))}

    def num(name, key):
        return float(rows[name][key])

    err = "velocity_l2_rel"
    uniform = sorted((num(n, err), num(n, "wall_secs")) for n, r in rows.items() if r["uniform"] == "true")

    def front(e):
        for (e1, t1), (e2, t2) in zip(uniform, uniform[1:]):
            if e1 <= e <= e2:
                return t1 * (e / e1) ** (math.log(t2 / t1) / math.log(e2 / e1)), False
        (e1, t1), (e2, t2) = uniform[:2] if e < uniform[0][0] else uniform[-2:]
        return t1 * (e / e1) ** (math.log(t2 / t1) / math.log(e2 / e1)), True

    def rate(n):
        return num(n, "particles_mean") * num(n, "steps") / num(n, "wall_secs")

    print("| row | fine area | error | wall (s) | speed-up | at the uniform rate: global step "
          "| per-level steps | perfect interface: error | global step | per-level steps |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for arg in sys.argv[2:]:
        refined, pair = arg.split("=")
        base, fine = pair.split(",")
        nb, nf, n = num(base, "particles_mean"), num(fine, "particles_mean"), num(refined, "particles_mean")
        a = (n - nb) / (nf - nb)
        eb, ef = num(base, err), num(fine, err)
        e_star = math.sqrt((1 - a) * eb**2 + a * ef**2)
        sb, sf = num(base, "steps"), num(fine, "steps")
        r = max(rate(base), rate(fine))
        t_global = ((1 - a) * nb + a * nf) * sf / r
        t_levels = ((1 - a) * nb * sb + a * nf * sf) / r
        e = num(refined, err)
        t_e, ext_e = front(e)
        t_star, ext_star = front(e_star)
        m, m_star = ("~" if ext_e else ""), ("~" if ext_star else "")
        print(f"| {refined} | {a:.2f} | {e:.3%} | {num(refined, 'wall_secs'):.3g} "
              f"| {num(refined, 'equal_error_speedup'):.2f} | {m}{t_e / t_global:.2f} | {m}{t_e / t_levels:.2f} "
              f"| {e_star:.3%} | {m_star}{t_star / t_global:.2f} | {m_star}{t_star / t_levels:.2f} |")


if __name__ == "__main__":
    main()

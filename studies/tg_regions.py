#!/usr/bin/env python3
"""Where the refined Taylor-Green vortex's velocity error sits: the volume-weighted L2 error
(relative, as the summary's `velocity_l2_rel`) over the whole box, the refinement zone
[0.25, 0.75]^2, the coarse rest, and the band of half-width 0.05 about the zone's edge, from a
ParaView frame. The analytic field is the case's (U = 1, L = 1, nu = 0.01, origin 0).

    vrsph run cases/taylor_green_refined.toml --threads 1 --vtk out/tgv --vtk-every 100000 [--set ...]
    python3 studies/tg_regions.py out/tgv    # the last frame and its time from out/tgv/run.pvd

Standard library only (the frames are ASCII).
"""

import math
import pathlib
import re
import sys


def arrays(path):
    text = pathlib.Path(path).read_text()

    def data(name):
        m = re.search(r'<DataArray[^>]*Name="%s"[^>]*>(.*?)</DataArray>' % name, text, re.S)
        return [float(v) for v in m.group(1).split()]

    pts = re.search(r"<Points>\s*<DataArray[^>]*>(.*?)</DataArray>", text, re.S).group(1).split()
    xyz = [float(v) for v in pts]
    return [(xyz[3 * i], xyz[3 * i + 1]) for i in range(len(xyz) // 3)], data("velocity"), data("mass"), \
        data("density"), data("wall")


def main():
    d = pathlib.Path(sys.argv[1])
    pvd = (d / "run.pvd").read_text()
    t, frame = re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', pvd)[-1]
    t = float(t)
    x, v, m, rho, wall = arrays(d / frame)
    amp = math.exp(-8.0 * math.pi ** 2 * 0.01 * t)
    k = 2.0 * math.pi
    sums = {r: [0.0, 0.0] for r in ("all", "fine region", "coarse region", "jump band")}
    for i, (px, py) in enumerate(x):
        if wall[i] > 0:
            continue
        ve = (-amp * math.cos(k * px) * math.sin(k * py), amp * math.sin(k * px) * math.cos(k * py))
        e2 = (v[3 * i] - ve[0]) ** 2 + (v[3 * i + 1] - ve[1]) ** 2
        r2 = ve[0] ** 2 + ve[1] ** 2
        vol = m[i] / rho[i]
        inside = 0.25 <= px <= 0.75 and 0.25 <= py <= 0.75
        # Distance to the zone's edge (the square's boundary).
        dx, dy = abs(px - 0.5) - 0.25, abs(py - 0.5) - 0.25
        edge = abs(max(dx, dy)) if (dx <= 0 or dy <= 0) else math.hypot(dx, dy)
        for r in ("all", "fine region" if inside else "coarse region") + (("jump band",) if edge < 0.05 else ()):
            sums[r][0] += vol * e2
            sums[r][1] += vol * r2
    print(f"t = {t:.4f} s, {frame}")
    print(" | ".join(f"{r} {100 * math.sqrt(a / b):.3f}%" for r, (a, b) in sums.items()))


if __name__ == "__main__":
    main()

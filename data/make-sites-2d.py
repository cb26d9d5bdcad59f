#!/usr/bin/env python3
"""Writes data/sites-2d.txt: 300 weighted sites in the unit square for `pdm diagram`.

Jittered 15 x 20 grid (deterministic seed); weight w = r^2 with r uniform in
[0, 0.9 h] (h = grid spacing), so power circles of radius r overlap and a few
small-weight sites next to heavy ones get empty (hidden) cells.
"""
import random

random.seed(20240601)
nx, ny = 15, 20
hx, hy = 1.0 / nx, 1.0 / ny
h = (hx * hy) ** 0.5
lines = ["# 300 weighted sites in [0,1]^2: x y w (data/make-sites-2d.py)"]
for j in range(ny):
    for i in range(nx):
        x = (i + 0.5 + random.uniform(-0.4, 0.4)) * hx
        y = (j + 0.5 + random.uniform(-0.4, 0.4)) * hy
        r = random.uniform(0.0, 0.9 * h)
        lines.append(f"{x:.6f} {y:.6f} {r * r:.8f}")
open(__file__.replace("make-sites-2d.py", "sites-2d.txt"), "w").write("\n".join(lines) + "\n")

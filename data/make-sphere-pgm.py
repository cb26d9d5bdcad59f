#!/usr/bin/env python3
"""Writes data/sphere-256.pgm, the main job's image: a 256x256 8-bit greyscale
PGM of a Lambert-shaded sphere (with a pure white specular highlight, so the
density is zero there) over a left-to-right grey ramp, plus a dark bar.
Usage: python3 data/make-sphere-pgm.py [OUT]"""
import math
import sys

N = 256
out = sys.argv[1] if len(sys.argv) > 1 else "data/sphere-256.pgm"
light = (-0.5, -0.6, 0.62)  # towards the viewer, from the upper left
norm = math.sqrt(sum(c * c for c in light))
light = tuple(c / norm for c in light)
pixels = bytearray()
for row in range(N):
    for col in range(N):
        x, y = (col + 0.5) / N, (row + 0.5) / N
        grey = 235 - 80 * x  # background ramp
        if 0.08 < x < 0.92 and 0.86 < y < 0.9:
            grey = 30  # dark bar
        dx, dy = (x - 0.55) / 0.33, (y - 0.45) / 0.33
        r2 = dx * dx + dy * dy
        if r2 < 1:
            nz = math.sqrt(1 - r2)
            lambert = max(0.0, dx * light[0] + dy * light[1] + nz * light[2])
            grey = 20 + 200 * lambert
            if lambert > 0.985:
                grey = 255  # specular highlight: pure white, zero density
        pixels.append(max(0, min(255, int(round(grey)))))
with open(out, "wb") as f:
    f.write(b"P5\n%d %d\n255\n" % (N, N))
    f.write(pixels)

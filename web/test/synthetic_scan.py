#!/usr/bin/python3
# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
"""A synthetic laser scan of any size, for measuring the page of `recur3d view` (web/test/perf.mjs).

    synthetic_scan.py --points N --out SCAN.ply

A spinning sensor at the origin of a 24 m x 14 m x 4 m room (floor at z = -1.5 m) with a round
pillar and a box in it: N rays on an azimuth x elevation grid (elevation -40..+40 degrees, the
grid twice as wide as high), 1 cm range noise, written as binary little-endian PLY (float32 x y
z). Prints the azimuth and elevation steps in degrees (the alpha to give recur3d).
"""
import argparse
import math
import os
import sys

import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=2_000_000)
    ap.add_argument("--out", required=True)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    if a.points < 100:
        sys.exit("synthetic_scan.py: --points must be at least 100")
    rows = max(10, int(round(math.sqrt(a.points / 2.0))))
    cols = int(math.ceil(a.points / rows))
    az = np.linspace(-math.pi, math.pi, cols, endpoint=False)
    el = np.radians(np.linspace(-40.0, 40.0, rows))
    A, E = np.meshgrid(az, el)
    d = np.stack([np.cos(E) * np.cos(A), np.cos(E) * np.sin(A), np.sin(E)], axis=-1).reshape(-1, 3)
    d = d[: a.points]
    lo = np.array([-9.0, -5.0, -1.5])
    hi = np.array([15.0, 9.0, 2.5])
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(d > 0, hi / d, np.where(d < 0, lo / d, np.inf)).min(axis=1)
    # A pillar of radius 0.6 m at (4, 2) and a box 2 x 1 x 1.2 m on the floor at (-4, -2.5).
    dx, dy = d[:, 0], d[:, 1]
    cx, cy, r = 4.0, 2.0, 0.6
    qa = dx * dx + dy * dy
    qb = -2 * (dx * cx + dy * cy)
    qc = cx * cx + cy * cy - r * r
    disc = qb * qb - 4 * qa * qc
    with np.errstate(invalid="ignore", divide="ignore"):
        tp = (-qb - np.sqrt(disc)) / (2 * qa)
    t = np.where((disc > 0) & (tp > 0) & (tp < t), tp, t)
    blo, bhi = np.array([-5.0, -3.0, -1.5]), np.array([-3.0, -2.0, -0.3])
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = blo / d, bhi / d
    tn = np.nanmax(np.minimum(t1, t2), axis=1)
    tf = np.nanmin(np.maximum(t1, t2), axis=1)
    t = np.where((tn < tf) & (tn > 0) & (tn < t), tn, t)
    rng = np.random.default_rng(a.seed)
    t = t + rng.normal(0.0, 0.01, t.shape)
    p = (d * t[:, None]).astype("<f4")
    header = ("ply\nformat binary_little_endian 1.0\ncomment synthetic_scan.py\n"
              f"element vertex {len(p)}\nproperty float x\nproperty float y\nproperty float z\n"
              "end_header\n").encode()
    tmp = a.out + ".tmp"
    with open(tmp, "wb") as f:
        f.write(header)
        f.write(p.tobytes())
    os.replace(tmp, a.out)
    print(f"{360.0 / cols:.6f} {80.0 / (rows - 1):.6f}")


if __name__ == "__main__":
    main()

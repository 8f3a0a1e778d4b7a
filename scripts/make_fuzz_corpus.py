#!/usr/bin/env python3
# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
"""Writes the seed corpora of tests/data/fuzz_corpus/NAME (one folder per fuzz target), kept small:
a small synthetic scan (points on a spherical grid, so the seeds hold no real data: real scans
stay in ../shared/data) in every encoding each reader knows,
the test fixtures' configs and manifests, and, with --recur3d BIN, HDF5 data sets, features
files, models, checkpoints and compact files written by recur3d itself from a tiny simulated
scene. Deterministic; run it again after a format changes.

Usage: scripts/make_fuzz_corpus.py [--recur3d build/recur3d]
"""
import argparse
import math
import os
import shutil
import struct
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CORPUS = os.path.join(ROOT, "tests", "data", "fuzz_corpus")


def put(target, name, data):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def lzf_literal(data):
    """LZF with literal runs only (control byte n-1, then n <= 32 bytes): valid for liblzf."""
    out = bytearray()
    for i in range(0, len(data), 32):
        chunk = data[i:i + 32]
        out.append(len(chunk) - 1)
        out += chunk
    return bytes(out)


def grid_points(n):
    """n points of a synthetic scan: a sphere of radius 5 m sampled 1° x 2° from the origin."""
    pts = []
    for i in range(n):
        az, el = math.radians(i % 20), math.radians(2 * (i // 20) - 10)
        pts.append((5.0 * math.cos(el) * math.cos(az), 5.0 * math.cos(el) * math.sin(az),
                    5.0 * math.sin(el)))
    return pts


def pcd_header(fields, sizes, types, counts, n, data, viewpoint="0 0 0 1 0 0 0"):
    return ("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
            f"FIELDS {fields}\nSIZE {sizes}\nTYPE {types}\nCOUNT {counts}\n"
            f"WIDTH {n}\nHEIGHT 1\nVIEWPOINT {viewpoint}\nPOINTS {n}\nDATA {data}\n")


def pcd_seeds(pts):
    n = len(pts)
    ascii_body = "".join(f"{x:.5g} {y:.5g} {z:.5g}\n" for x, y, z in pts)
    put("pcd", "ascii.pcd", pcd_header("x y z", "4 4 4", "F F F", "1 1 1", n, "ascii") + ascii_body)
    put("pcd", "ascii_rgb.pcd",
        pcd_header("x y z rgb", "4 4 4 4", "F F F U", "1 1 1 1", n, "ascii",
                   "1 2 3 1 0 0 0") +
        "".join(f"{x:.5g} {y:.5g} {z:.5g} {i * 97}\n" for i, (x, y, z) in enumerate(pts)))
    binary = b"".join(struct.pack("<3f", *p) for p in pts)
    put("pcd", "binary.pcd", pcd_header("x y z", "4 4 4", "F F F", "1 1 1", n, "binary").encode()
        + binary)
    # Mixed sizes and a counted field: x y z as doubles, a 2-value normal_x, an int8 label.
    mixed = b"".join(struct.pack("<3d2fb", x, y, z, 0.5, -0.5, i % 7) for i, (x, y, z) in
                     enumerate(pts))
    put("pcd", "binary_mixed.pcd",
        pcd_header("x y z n label", "8 8 8 4 1", "F F F F I", "1 1 1 2 1", n, "binary").encode()
        + mixed)
    # binary_compressed: the fields one after the other (structure of arrays), then LZF.
    soa = b"".join(struct.pack(f"<{n}f", *[p[a] for p in pts]) for a in range(3))
    lzf = lzf_literal(soa)
    put("pcd", "binary_compressed.pcd",
        pcd_header("x y z", "4 4 4", "F F F", "1 1 1", n, "binary_compressed").encode()
        + struct.pack("<II", len(lzf), len(soa)) + lzf)


def ply_seeds(pts):
    n = len(pts)
    head = ("ply\nformat {fmt} 1.0\ncomment from the PCL room scan\nelement vertex %d\n"
            "property float x\nproperty float y\nproperty float z\nproperty uchar red\n"
            "property uchar green\nproperty uchar blue\nelement face 1\n"
            "property list uchar int vertex_indices\nend_header\n") % n
    put("ply", "ascii.ply", head.format(fmt="ascii") +
        "".join(f"{x:.5g} {y:.5g} {z:.5g} {i % 256} 10 200\n" for i, (x, y, z) in
                enumerate(pts)) + "3 0 1 2\n")
    for fmt, e in (("binary_little_endian", "<"), ("binary_big_endian", ">")):
        body = b"".join(struct.pack(e + "3f3B", x, y, z, i % 256, 10, 200) for i, (x, y, z) in
                        enumerate(pts))
        body += struct.pack(e + "B3i", 3, 0, 1, 2)
        put("ply", fmt + ".ply", head.format(fmt=fmt).encode() + body)


def text_seeds(pts):
    put("xyz", "points.xyz", "".join(f"{x:.5g} {y:.5g} {z:.5g}\n" for x, y, z in pts))
    put("xyz", "comma_intensity.xyz", "# x, y, z, intensity\n" +
        "".join(f"{x:.4f},{y:.4f},{z:.4f},{i}\n" for i, (x, y, z) in enumerate(pts[:20])))
    # 3DTK: "x y z" lines in centimetres, left-handed (y up), as scanNNN.3d holds them.
    lines = [f"{100 * x:.4g} {100 * z:.4g} {100 * y:.4g}\n" for x, y, z in grid_points(60)]
    put("scan3d", "grid.3d", "".join(lines))
    put("scan3d", "with_reflectance.3d", "".join(l.rstrip("\n") + " 0.5\n" for l in lines[1:30]))
    put("scan3d_pose", "identity.pose", "0 0 0\n-0 0 -0\n")
    put("scan3d_pose", "rotated.pose", "1.5 -2 300\n10 45 -90\n")
    put("scan3d_frames", "identity.frames", "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1 2\n" * 2)
    put("scan3d_frames", "rotated.frames",
        "0 1 0 0 -1 0 0 0 0 0 1 0 5 6 7 1 2\n1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1 1\n")
    # KITTI: x y z reflectance as little-endian float32.
    kitti = b"".join(struct.pack("<4f", x, y, z, 0.25) for x, y, z in grid_points(200))
    put("kitti_bin", "grid.bin", kitti)
    put("scan_features", "grid.bin", kitti)
    # A dense ring, so that interest points and descriptors are reached at α = 1°.
    ring = b"".join(struct.pack("<4f", 5.0 * math.cos(a / 57.3),
                                5.0 * math.sin(a / 57.3), h * 0.1, 0.0)
                    for a in range(0, 360, 2) for h in range(-3, 4))
    put("scan_features", "ring.bin", ring[:16 * 4096])


def config_seeds():
    for src in ("configs/default.yaml", "tests/data/reproduce_tiny.yaml",
                "tests/data/sweep_tiny.yaml"):
        p = os.path.join(ROOT, src)
        if os.path.exists(p):
            put("config", os.path.basename(src), open(p).read())
    put("config", "set_line.yaml", "input.alpha_h_deg=0.5\nlearning: {max_candidates: 3}\n")
    put("manifest", "two.yaml",
        "name: two\n"
        "input: {min_range_m: 0.5, alpha_h_deg: 0.25, alpha_v_deg: 0.75}\n"
        "scans:\n"
        "  - file: sub/a.xyz\n"
        "    pose: [0, -1, 0, 10,  1, 0, 0, 20,  0, 0, 1, 30,  0, 0, 0, 1]\n"
        "  - file: sub/b.txt\n"
        "    format: xyz\n"
        "    unit_scale: 0.001\n"
        "    alpha_h_deg: 2\n")
    put("manifest", "poses.yaml",
        "name: kitti\nscans:\n  - {file: 000000.bin, format: kitti}\n"
        "  - file: scan001.3d\n    pose_file: scan001.pose\n    max_range_m: 80\n")


def h5_seeds(recur3d):
    """Data set, features, model, checkpoint and compact file written by recur3d itself."""
    tmp = tempfile.mkdtemp(prefix="recur3d_corpus_")
    try:
        cfg = os.path.join(tmp, "tiny.yaml")
        with open(cfg, "w") as f:
            f.write("learning: {max_candidates: 4, candidates_per_round: 2}\n")
        data = os.path.join(tmp, "data.h5")
        run = lambda *a: subprocess.run([recur3d, "--quiet", "--threads", "1", *a], check=True)
        run("simulate", "--preset", "tiny", "--out", data)
        put("dataset_h5", "sim_tiny.h5", open(data, "rb").read())
        # Few, small descriptors: the seed stays a few kB.
        fcfg = os.path.join(tmp, "features.yaml")
        with open(fcfg, "w") as f:
            f.write("features: {delta_m: 0.6, descriptor: {patch_size: 3}}\n")
        run("features", "--input", data, "--config", fcfg, "--out", os.path.join(tmp, "f.h5"))
        put("features_h5", "sim_tiny.h5", open(os.path.join(tmp, "f.h5"), "rb").read())
        model = os.path.join(tmp, "model.h5")
        run("learn", "--input", data, "--config", cfg, "--out", model,
            "--checkpoint", os.path.join(tmp, "model.ckpt"), "--checkpoint-every", "1")
        put("model_h5", "model.h5", open(model, "rb").read())
        if os.path.exists(os.path.join(tmp, "model.ckpt")):
            put("model_h5", "model.ckpt", open(os.path.join(tmp, "model.ckpt"), "rb").read())
        run("compress", "--input", data, "--out", os.path.join(tmp, "c.r3d"), "--config", cfg)
        put("r3d", "sim_tiny.r3d", open(os.path.join(tmp, "c.r3d"), "rb").read())
        put("codec", "r3d_head", open(os.path.join(tmp, "c.r3d"), "rb").read()[:4096])
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--recur3d", default=None, help="build/recur3d: also write the HDF5 seeds")
    args = ap.parse_args()
    pts = grid_points(40)
    pcd_seeds(pts)
    ply_seeds(pts)
    text_seeds(pts)
    config_seeds()
    put("codec", "zeros", bytes(64))
    put("codec", "ramp", bytes(range(256)))
    put("h5_struct", "ops", bytes(range(0, 256, 3)))
    put("h5_struct", "zeros", bytes(32))
    if args.recur3d:
        h5_seeds(args.recur3d)
    total = sum(os.path.getsize(os.path.join(dp, f)) for dp, _, fs in os.walk(CORPUS) for f in fs)
    print(f"corpus: {CORPUS}, {total} bytes")


if __name__ == "__main__":
    sys.exit(main())

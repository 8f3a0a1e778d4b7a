#!/usr/bin/python3
# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
"""The race of issue 12: recur3d's compact files against Draco on the real scans.

For each real scan, sweeps recur3d's rate knob (codec.target_inliers, per codec.words mode) and
Draco's position quantisation (-qp), decodes every stream, and measures rate, inliers and
outliers at sigma and 2 sigma with `recur3d measure` (one metric implementation for every
codec). Encode and decode wall times are medians of --runs runs. Writes codecs.csv, README.md
and plots/<scan>_rate_inliers.png into --out (default results/codecs), built in a temporary
folder and moved into place at the end.

    /usr/bin/python3 scripts/compare_codecs.py --real-data /work/shared/data/real

Progress goes to stderr. Exit 1 on a failed command, 2 on a usage error or a missing tool.
"""

import argparse
import csv
import datetime
import json
import os
import re
import shlex
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent

# name, file under --real-data, config, N after the config's cleaning (issue 12),
# G-PCC's best rate at >= 95 % inliers (issue 12: MPEG TMC13 v23 octree, measured separately).
SCANS = [
    ("room_scan1", "pcl_room_scans/room_scan1.pcd", "configs/real_pcl_room.yaml", 44973, 0.049),
    ("kitti_000000", "kitti_hdl64_patchwork/000000.bin", "configs/real_kitti.yaml", 124668, 0.060),
    ("3dtk_scan000", "3dtk_example_scans/scan000.3d", "configs/real_3dtk.yaml", 77458, 0.081),
]
GPCC_TARGET_FACTOR = 0.8  # issue 12: "where we are going" is 0.8 x G-PCC
INLIER_GOAL = 0.95  # best rate is taken over the points with at least this inlier share at sigma
OUTLIER_GOAL_2SIGMA = 0.10  # issue 12's "done when" bound on outliers at 2 sigma

FULL_TARGETS = [0.80, 0.85, 0.90, 0.93, 0.95, 0.96, 0.97, 0.98, 0.99]
QUICK_TARGETS = [0.90, 0.95, 0.99]
FULL_QP = list(range(8, 17))
QUICK_QP = [10, 11, 12, 14]

CSV_COLUMNS = [
    "scan", "codec", "mode", "knob", "value", "points", "decoded_points", "distinct_decoded",
    "bytes", "rate", "inliers", "outliers", "inliers_2sigma", "outliers_2sigma",
    "encode_s", "decode_s", "encode_points_per_s", "decode_points_per_s",
    "encode_internal_s", "decode_internal_s", "runs", "same_bytes_every_run",
    "words", "instances", "sections",
]


class RaceError(RuntimeError):
    """A tool failed or produced something unexpected; exit 1."""


def log(msg):
    print(f"compare_codecs: {msg}", file=sys.stderr, flush=True)


def run(cmd, cwd=None):
    """Runs cmd, returns (stdout, stderr, wall seconds); raises RaceError naming it on failure."""
    t0 = time.perf_counter()
    p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        tail = "\n".join((p.stderr or p.stdout).strip().splitlines()[-10:])
        raise RaceError(f"command failed (exit {p.returncode}): {shlex.join(map(str, cmd))}\n{tail}")
    return p.stdout, p.stderr, wall


def parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--real-data", type=Path, default=REPO.parent / "shared" / "data" / "real",
                    help="folder of the real data sets (default: <repo>/../shared/data/real)")
    ap.add_argument("--out", type=Path, default=REPO / "results" / "codecs",
                    help="output folder (default: results/codecs)")
    ap.add_argument("--binary", type=Path, default=REPO / "build" / "recur3d",
                    help="the recur3d executable (default: build/recur3d)")
    ap.add_argument("--quick", action="store_true",
                    help=f"fewer sweep points (targets {QUICK_TARGETS}, -qp {QUICK_QP})")
    ap.add_argument("--runs", type=int, default=3,
                    help="runs per encode and decode; times are their median (default 3)")
    ap.add_argument("--modes", default="none,learn",
                    help="recur3d codec.words modes to race, comma separated (default none,learn)")
    ap.add_argument("--learn-targets", default="0.95",
                    help="target_inliers values for the slow 'learn' mode (default 0.95; 'all' "
                         "= the same sweep as 'none')")
    ap.add_argument("--threads", type=int, default=0,
                    help="recur3d --threads for compress and decompress (default 0 = all cores)")
    a = ap.parse_args(argv)
    a.modes = [m.strip() for m in a.modes.split(",") if m.strip()]
    bad = [m for m in a.modes if m not in ("none", "learn")]
    if bad or not a.modes:
        ap.error(f"--modes: expected a list of none, learn; got {','.join(bad) or 'nothing'}")
    if a.runs < 1:
        ap.error("--runs must be >= 1")
    a.targets = QUICK_TARGETS if a.quick else FULL_TARGETS
    a.qps = QUICK_QP if a.quick else FULL_QP
    if a.learn_targets == "all":
        a.learn_targets = list(a.targets)
    else:
        try:
            a.learn_targets = [float(t) for t in a.learn_targets.split(",")]
        except ValueError:
            ap.error(f"--learn-targets: expected numbers or 'all', got {a.learn_targets}")
    return a


def check_tools(a):
    """Clear errors (exit 2) for what the run cannot start without."""
    problems = []
    if not (a.binary.is_file() and os.access(a.binary, os.X_OK)):
        problems.append(f"recur3d binary not found or not executable: {a.binary} (build it: "
                        "cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build)")
    for tool in ("draco_encoder", "draco_decoder"):
        if shutil.which(tool) is None:
            problems.append(f"{tool} not on PATH (Debian package 'draco'; scripts/setup.sh "
                            "installs it)")
    if not a.real_data.is_dir():
        problems.append(f"real data folder not found: {a.real_data} (pass --real-data DIR)")
    else:
        for name, rel, cfg, _, _ in SCANS:
            if not (a.real_data / rel).is_file():
                problems.append(f"{name}: {a.real_data / rel} not found")
            if not (REPO / cfg).is_file():
                problems.append(f"{name}: config {REPO / cfg} not found")
    for p in problems:
        log(f"error: {p}")
    if problems:
        sys.exit(2)


def read_ply_xyz(path):
    """x y z of a PLY's vertex element (ascii or binary, float or double) as an N x 3 array."""
    data = Path(path).read_bytes()
    end = data.find(b"end_header")
    if not data.startswith(b"ply") or end < 0:
        raise RaceError(f"{path}: not a PLY file")
    body = data[data.index(b"\n", end) + 1:]
    fmt, count, props, elements = None, 0, [], []
    for line in data[:end].decode("ascii", "replace").splitlines():
        w = line.split()
        if not w:
            continue
        if w[0] == "format":
            fmt = w[1]
        elif w[0] == "element":
            elements.append(w[1])
            if w[1] == "vertex":
                count = int(w[2])
        elif w[0] == "property" and elements == ["vertex"]:
            if w[1] == "list":
                raise RaceError(f"{path}: list property in the vertex element")
            props.append((w[2], w[1]))
    if not elements or elements[0] != "vertex":
        raise RaceError(f"{path}: expected the vertex element first, found {elements}")
    types = {"float": "f4", "float32": "f4", "double": "f8", "float64": "f8", "uchar": "u1",
             "uint8": "u1", "char": "i1", "int8": "i1", "short": "i2", "int16": "i2",
             "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4", "uint": "u4",
             "uint32": "u4"}
    if fmt == "ascii":
        rows = np.loadtxt(body.decode().splitlines()[:count], ndmin=2)
        names = [n for n, _ in props]
        return rows[:, [names.index(c) for c in "xyz"]]
    order = "<" if fmt == "binary_little_endian" else ">"
    dt = np.dtype([(n, order + types[t]) for n, t in props])
    v = np.frombuffer(body, dtype=dt, count=count)
    return np.stack([v["x"], v["y"], v["z"]], axis=1).astype(np.float64)


def write_ply_xyz(path, points):
    hdr = ("ply\nformat binary_little_endian 1.0\n"
           f"element vertex {len(points)}\nproperty float x\nproperty float y\n"
           "property float z\nend_header\n")
    Path(path).write_bytes(hdr.encode() + np.ascontiguousarray(points, dtype="<f4").tobytes())


def cleaned_points(a, scratch, name, data, cfg, expected_n):
    """The points after the config's cleaning (recur3d convert), world frame, and the sensor."""
    import h5py

    h5 = scratch / f"{name}_clean.h5"
    run([a.binary, "convert", data, "--config", cfg, "--out", h5, "--quiet"])
    with h5py.File(h5, "r") as f:
        keys = list(f["scans"].keys())
        if len(keys) != 1:
            raise RaceError(f"{data}: expected one scan, convert gave {len(keys)}")
        pts = f[f"scans/{keys[0]}/points"][:].astype(np.float64)
        origin = f[f"scans/{keys[0]}/T_world_sensor"][:3, 3]
    if len(pts) != expected_n:
        raise RaceError(f"{name}: {len(pts)} points after cleaning with {cfg}, expected "
                        f"{expected_n} (issue 12)")
    return pts, origin


def config_alpha_deg(cfg):
    """The coarser of the config's input.alpha_h_deg / alpha_v_deg (for the notes only)."""
    text = Path(cfg).read_text()
    vals = [float(m) for m in re.findall(r"alpha_[hv]_deg:\s*([0-9.eE+-]+)", text)]
    return max(vals) if vals else None


def measure(a, data, cfg, decoded, nbytes):
    out, _, _ = run([a.binary, "measure", "--input", data, "--config", cfg, "--decoded", decoded,
                     "--bytes", str(nbytes), "--json", "--quiet"])
    return json.loads(out)


def timed_runs(a, cmd, out_file, parse_internal):
    """Runs cmd --runs times; returns median wall s, median internal s, output of the last run,
    and whether every run wrote the same bytes."""
    walls, internals, digests, last = [], [], set(), None
    for _ in range(a.runs):
        if out_file.exists():
            out_file.unlink()
        stdout, stderr, wall = run(cmd)
        walls.append(wall)
        internal = parse_internal(stdout, stderr)
        if internal is not None:
            internals.append(internal)
        digests.add(out_file.read_bytes())
        last = stdout
    same = len(digests) == 1
    return (statistics.median(walls), statistics.median(internals) if internals else None,
            last, same)


def recur3d_internal_encode(stdout, _stderr):
    return json.loads(stdout)["encode_s"]


def recur3d_internal_decode(_stdout, stderr):
    m = re.search(r"decoded in ([0-9.]+) s", stderr)
    return float(m.group(1)) if m else None


def draco_internal(stdout, stderr):
    m = re.search(r"\((\d+) ms to (?:en|de)code\)", stdout + stderr)
    return int(m.group(1)) / 1000.0 if m else None


def row_common(name, n, decoded_file, nbytes, metric, enc, dec, runs, same):
    decoded = read_ply_xyz(decoded_file)
    distinct = len(np.unique(decoded.astype(np.float32), axis=0)) if len(decoded) else 0
    return {
        "scan": name, "points": metric["points"], "decoded_points": metric["decoded_points"],
        "distinct_decoded": distinct, "bytes": nbytes, "rate": metric["rate"],
        "inliers": metric["inliers"], "outliers": metric["outliers"],
        "inliers_2sigma": metric["inliers_2sigma"], "outliers_2sigma": metric["outliers_2sigma"],
        "encode_s": enc[0], "decode_s": dec[0], "encode_points_per_s": n / enc[0],
        "decode_points_per_s": n / dec[0], "encode_internal_s": enc[1],
        "decode_internal_s": dec[1], "runs": runs, "same_bytes_every_run": same,
    }


def race_recur3d(a, scratch, name, data, cfg, n, mode, target):
    r3d = scratch / f"{name}_{mode}_{target:.2f}.r3d"
    ply = scratch / f"{name}_{mode}_{target:.2f}.ply"
    threads = ["--threads", str(a.threads)]
    enc_wall, enc_int, js, same_enc = timed_runs(
        a, [a.binary, "compress", "--input", data, "--config", cfg, "--set",
            f"codec.words={mode}", "--target-inliers", str(target), "--out", r3d, "--json",
            "--quiet", *threads], r3d, recur3d_internal_encode)
    info = json.loads(js)
    if info["points"] != n:
        raise RaceError(f"{name}: compress read {info['points']} points, expected {n}")
    # Without --quiet: the info line carries the decoder's own time.
    dec_wall, dec_int, _, same_dec = timed_runs(
        a, [a.binary, "decompress", r3d, "--out", ply, *threads], ply, recur3d_internal_decode)
    nbytes = r3d.stat().st_size
    metric = measure(a, data, cfg, ply, nbytes)
    row = row_common(name, n, ply, nbytes, metric, (enc_wall, enc_int), (dec_wall, dec_int),
                     a.runs, same_enc and same_dec)
    row.update(codec="recur3d", mode=mode, knob="target_inliers", value=target,
               words=info["words"], instances=info["instances"],
               sections=" ".join(f"{k}={v}" for k, v in info["sections"].items()))
    return row


def race_draco(a, scratch, name, data, cfg, n, clean_ply, qp):
    drc = scratch / f"{name}_qp{qp}.drc"
    ply = scratch / f"{name}_qp{qp}.ply"
    enc = timed_runs(a, ["draco_encoder", "-point_cloud", "-i", clean_ply, "-o", drc, "-qp",
                         str(qp), "-cl", "10"], drc, draco_internal)
    dec = timed_runs(a, ["draco_decoder", "-i", drc, "-o", ply], ply, draco_internal)
    nbytes = drc.stat().st_size
    metric = measure(a, data, cfg, ply, nbytes)
    row = row_common(name, n, ply, nbytes, metric, enc[:2], dec[:2], a.runs, enc[3] and dec[3])
    row.update(codec="draco", mode="cl10", knob="qp", value=qp, words="", instances="",
               sections="")
    return row


def codec_label(row):
    return f"recur3d ({row['mode']})" if row["codec"] == "recur3d" else "Draco (-cl 10)"


def label_order(label):
    """Rows and curves in a fixed order: recur3d none, recur3d learn, Draco."""
    order = ["recur3d (none)", "recur3d (learn)", "Draco (-cl 10)"]
    return (order.index(label) if label in order else len(order), label)


def best_at_goal(rows):
    ok = [r for r in rows if r["inliers"] >= INLIER_GOAL]
    return min(ok, key=lambda r: (r["rate"], -r["inliers"])) if ok else None


def pct(x, digits=2):
    return f"{100.0 * x:.{digits}f} %"


def rate_pct(x):
    return f"{100.0 * x:.2f} %"


def plot_scan(path, name, n, rows, gpcc):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=120)
    styles = {"recur3d (none)": ("tab:blue", "o-"), "recur3d (learn)": ("tab:green", "s-"),
              "Draco (-cl 10)": ("tab:orange", "^-")}
    for label in sorted({codec_label(r) for r in rows}, key=label_order):
        rs = sorted((r for r in rows if codec_label(r) == label), key=lambda r: r["rate"])
        color, style = styles.get(label, ("tab:gray", "x-"))
        ax.plot([100 * r["rate"] for r in rs], [100 * r["inliers"] for r in rs], style,
                color=color, label=label, markersize=4)
    ax.plot([100 * gpcc], [100 * INLIER_GOAL], "D", color="tab:red",
            label="G-PCC (TMC13 v23, reference, not rerun)")
    ax.axvline(100 * GPCC_TARGET_FACTOR * gpcc, color="tab:red", ls=":", lw=1,
               label=f"{GPCC_TARGET_FACTOR:g} × G-PCC target")
    ax.axhline(100 * INLIER_GOAL, color="k", ls="--", lw=0.8, label="95 % inliers")
    ax.set_xscale("log")
    ticks = [t for t in (1, 1.5, 2, 3, 4, 5, 7, 10, 15, 20, 30, 50)
             if ax.get_xlim()[0] <= t <= ax.get_xlim()[1]]
    ax.set_xticks(ticks)
    ax.xaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda x, _: f"{x:g}"))
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_xlabel("rate (% of 12 B a point), log scale")
    ax.set_ylabel("inliers at σ (%)")
    ax.set_ylim(max(0.0, min(100 * r["inliers"] for r in rows) - 5), 100.5)
    ax.set_title(f"{name} (N = {n:,})")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def machine_info():
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    return cpu, os.cpu_count(), load


def git_info():
    def git(*args):
        p = subprocess.run(["git", "-C", str(REPO), *args], capture_output=True, text=True)
        return p.stdout.strip() if p.returncode == 0 else ""

    commit = git("rev-parse", "--short", "HEAD") or "unknown"
    dirty = bool(git("status", "--porcelain", "--untracked-files=no"))
    return commit, dirty


def package_version(pkg):
    p = subprocess.run(["dpkg-query", "-W", "-f=${Version}", pkg], capture_output=True, text=True)
    return p.stdout.strip() if p.returncode == 0 else "unknown"


def write_csv(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=CSV_COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})


def speed(x):
    return f"{x / 1e6:.2f} M" if x >= 1e6 else f"{x / 1e3:.0f} k"


def write_readme(path, a, meta, scan_info, rows):
    L = []
    L.append("# The race: recur3d against Draco (and G-PCC's reference figures)")
    L.append("")
    L.append("Generated by `scripts/compare_codecs.py` (issue 12, item 8); every number here except "
             "the G-PCC reference rows comes from the run described below. Do not edit by hand: "
             "rerun the script.")
    L.append("")
    L.append(f"- Command: `{meta['command']}`")
    L.append(f"- Date: {meta['date']}; commit `{meta['commit']}`"
             f"{' (dirty: uncommitted changes to tracked files)' if meta['dirty'] else ' (clean)'}")
    load = meta["load"]
    L.append(f"- Machine: {meta['cpu']}, {meta['cores']} cores"
             + (f"; load average {load[0]:.1f} at the start (shared machine: times are noisy)"
                if load else ""))
    L.append(f"- Tools: `{meta['binary']}` (threads {a.threads or 'all'}), Draco "
             f"{meta['draco']} (`draco_encoder -point_cloud -qp Q -cl 10`, `draco_decoder`)")
    L.append(f"- Sweep: recur3d `codec.target_inliers` {', '.join(f'{t:g}' for t in a.targets)} "
             f"(mode `none`); mode `learn` at {', '.join(f'{t:g}' for t in a.learn_targets)}; "
             f"Draco `-qp` {', '.join(map(str, a.qps))}. Modes raced: {', '.join(a.modes)}. "
             f"Times: median of {a.runs} run{'s' if a.runs > 1 else ''}.")
    L.append("")
    L.append("**Metric** (one implementation, `recur3d measure`, for every codec): σ_i = λ·range_i·"
             "tan(α/2), λ = 1, α the config's coarser axis, range from the sensor origin; inliers = "
             "share of the original (cleaned) points with a decoded point within σ_i; outliers = "
             "share of decoded points whose nearest original point j is farther than σ_j; rate = "
             "stream bytes / (12 B × N). Draco is fed the cleaned points (the config's range gates "
             "and duplicate dropping, via `recur3d convert`) as a binary float PLY; recur3d reads "
             "the raw scan with the same config.")
    L.append("")
    L.append("**Times**: points/s = N / time. In the tables per scan the time is the wall time "
             "of the whole process (start-up, reading the input, writing the output), so both "
             "codecs pay the same overheads; the speed table adds each codec's own timer "
             "(`encode_internal_s` / `decode_internal_s` in `codecs.csv`).")
    L.append("")
    L.append("## Best rate at ≥ 95 % inliers at σ")
    L.append("")
    for name, info in scan_info.items():
        gpcc, n = info["gpcc"], info["n"]
        target = GPCC_TARGET_FACTOR * gpcc
        srows = [r for r in rows if r["scan"] == name]
        L.append(f"### {name} (`{info['rel']}`, `{info['cfg']}`, N = {n:,}, α = "
                 f"{info['alpha']:g}°)")
        L.append("")
        L.append("| codec | setting | bytes | rate | inliers σ | outliers σ | inliers 2σ | "
                 "outliers 2σ | encode pts/s (process) | decode pts/s (process) |")
        L.append("|---|---|---|---|---|---|---|---|---|---|")
        bests = {}
        labels = sorted({codec_label(r) for r in srows}, key=label_order)
        for label in labels:
            crow = [r for r in srows if codec_label(r) == label]
            b = best_at_goal(crow)
            bests[label] = b
            if b is None:
                top = max(crow, key=lambda r: r["inliers"])
                L.append(f"| {label} | none reaches 95 % (best {pct(top['inliers'])} at "
                         f"{top['knob']} {top['value']:g}) | | | | | | | | |")
                continue
            L.append(f"| {label} | {b['knob']} {b['value']:g} | {b['bytes']:,} | "
                     f"**{rate_pct(b['rate'])}** | {pct(b['inliers'])} | {pct(b['outliers'])} | "
                     f"{pct(b['inliers_2sigma'])} | {pct(b['outliers_2sigma'])} | "
                     f"{speed(b['encode_points_per_s'])} | {speed(b['decode_points_per_s'])} |")
        L.append(f"| G-PCC (reference) | MPEG TMC13 v23 octree, measured separately, not rerun "
                 f"here | | {rate_pct(gpcc)} | ≥ 95 % | | | | | |")
        L.append(f"| target | {GPCC_TARGET_FACTOR:g} × G-PCC | | {rate_pct(target)} | ≥ 95 % | | "
                 f"| ≤ {pct(OUTLIER_GOAL_2SIGMA, 0)} | | |")
        L.append("")
        draco = bests.get("Draco (-cl 10)")
        for label, b in bests.items():
            if not label.startswith("recur3d") or b is None:
                continue
            parts = []
            if draco is not None:
                parts.append(f"{b['rate'] / draco['rate']:.2f} × Draco "
                             f"({100 * (b['rate'] - draco['rate']):+.2f} pp)")
            parts.append(f"{b['rate'] / gpcc:.2f} × G-PCC ({100 * (b['rate'] - gpcc):+.2f} pp)")
            parts.append(f"{b['rate'] / target:.2f} × the target "
                         f"({100 * (b['rate'] - target):+.2f} pp)")
            ok2 = b["outliers_2sigma"] <= OUTLIER_GOAL_2SIGMA
            beat = draco is not None and b["rate"] < draco["rate"]
            L.append(f"- {label}: {', '.join(parts)}; outliers at 2σ "
                     f"{'within' if ok2 else 'above'} {pct(OUTLIER_GOAL_2SIGMA, 0)}; "
                     f"{'smaller' if beat else 'not smaller'} than Draco's stream, "
                     f"{'under' if b['rate'] <= target else 'over'} the target.")
        L.append("")
        L.append(f"![{name}](plots/{name}_rate_inliers.png)")
        L.append("")
    L.append("## Encode and decode speed (points/s, every sweep point)")
    L.append("")
    L.append("Median over a codec's sweep points of N / time, with the range; *process* is the "
             "wall time of the command, *own* the codec's own timer (recur3d: `compress` from "
             "reading the input to the bytes, `decompress` decoding only; Draco: its \"ms to "
             "encode/decode\" line, whole milliseconds).")
    L.append("")
    L.append("| scan | codec | encode, process | encode, own | decode, process | decode, own |")
    L.append("|---|---|---|---|---|---|")

    def spread(vals):
        vals = [v for v in vals if v is not None]
        if not vals:
            return "n/a"
        return (f"{speed(statistics.median(vals))} ({speed(min(vals))}–{speed(max(vals))})")

    def own(r, key):
        t = r[key]
        return r["points"] / t if t else None

    for name in scan_info:
        srows = [r for r in rows if r["scan"] == name]
        for label in sorted({codec_label(r) for r in srows}, key=label_order):
            cr = [r for r in srows if codec_label(r) == label]
            L.append(f"| {name} | {label} | {spread(r['encode_points_per_s'] for r in cr)} | "
                     f"{spread(own(r, 'encode_internal_s') for r in cr)} | "
                     f"{spread(r['decode_points_per_s'] for r in cr)} | "
                     f"{spread(own(r, 'decode_internal_s') for r in cr)} |")
    L.append("")
    L.append("## Notes computed by the run")
    L.append("")
    for name, info in scan_info.items():
        srows = [r for r in rows if r["scan"] == name]
        dr = sorted((r for r in srows if r["codec"] == "draco"), key=lambda r: r["value"])
        steps = ", ".join(f"{int(r['value'])}: {1000 * info['extent'] / (2 ** int(r['value']) - 1):.1f}"
                          for r in dr)
        L.append(f"- {name}: σ ranges over {1000 * info['sigma'][0]:.1f} / "
                 f"{1000 * info['sigma'][1]:.1f} / {1000 * info['sigma'][2]:.1f} mm (5th "
                 f"percentile / median / 95th; from the cleaned points and the config's α, for "
                 f"orientation only). Draco's uniform step (largest bounding-box side "
                 f"{info['extent']:.2f} m / (2^qp − 1)), in mm by qp: {steps}.")
        dp = sorted({(r["codec"], r["mode"], r["decoded_points"]) for r in srows})
        counts = {}
        for c, m, k in dp:
            counts.setdefault(f"{c} ({m})", []).append(k)
        L.append("  Decoded points: " + "; ".join(
            f"{k} {min(v):,}" + (f"–{max(v):,}" if max(v) != min(v) else "")
            for k, v in counts.items()) + f" (N = {info['n']:,}).")
        if dr:
            L.append(f"  Distinct decoded positions of Draco: " + ", ".join(
                f"qp {int(r['value'])}: {r['distinct_decoded']:,}" for r in dr) + ".")
    if a.runs == 1:
        L.append("- One run per point: no check that repeated runs write the same bytes.")
    elif not all(r["same_bytes_every_run"] for r in rows):
        bad = [f"{r['scan']} {r['codec']} {r['knob']} {r['value']:g}" for r in rows
               if not r["same_bytes_every_run"]]
        L.append(f"- Output differed between runs for: {', '.join(bad)}.")
    else:
        L.append(f"- Every encode and decode wrote the same bytes in all {a.runs} runs.")
    L.append("")
    L.append("Files: `codecs.csv` (every sweep point: bytes, rate, inliers/outliers at σ and 2σ, "
             "decoded and distinct decoded points, times, recur3d's words, instances and section "
             "bytes), `plots/<scan>_rate_inliers.png`.")
    Path(path).write_text("\n".join(L) + "\n")


def main(argv):
    a = parse_args(argv)
    a.binary = a.binary.resolve()
    check_tools(a)
    meta = {"command": shlex.join(["/usr/bin/python3", *sys.argv]),
            "date": datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z"),
            "binary": os.path.relpath(a.binary, REPO) if a.binary.is_relative_to(REPO)
            else str(a.binary), "draco": package_version("draco")}
    meta["commit"], meta["dirty"] = git_info()
    meta["cpu"], meta["cores"], meta["load"] = machine_info()

    out = a.out.resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=out.parent))
    stage.chmod(0o755)  # mkdtemp makes it private; the results folder is not
    scratch = Path(tempfile.mkdtemp(prefix="compare_codecs-"))
    try:
        rows, scan_info = [], {}
        for name, rel, cfg_rel, n, gpcc in SCANS:
            data, cfg = a.real_data / rel, REPO / cfg_rel
            log(f"{name}: cleaning with {cfg_rel}")
            pts, origin = cleaned_points(a, scratch, name, data, cfg, n)
            clean_ply = scratch / f"{name}_clean.ply"
            write_ply_xyz(clean_ply, pts)
            alpha = config_alpha_deg(cfg)
            rng = np.linalg.norm(pts - origin, axis=1)
            sig = rng * np.tan(np.radians(alpha) / 2) if alpha else np.zeros(1)
            scan_info[name] = {"rel": rel, "cfg": cfg_rel, "n": n, "gpcc": gpcc, "alpha": alpha,
                               "extent": float((pts.max(0) - pts.min(0)).max()),
                               "sigma": np.percentile(sig, [5, 50, 95])}
            jobs = []
            for mode in a.modes:
                for t in (a.targets if mode == "none" else a.learn_targets):
                    jobs.append(("recur3d", mode, t))
            jobs += [("draco", "cl10", qp) for qp in a.qps]
            for i, (codec, mode, v) in enumerate(jobs, 1):
                t0 = time.perf_counter()
                if codec == "recur3d":
                    r = race_recur3d(a, scratch, name, data, cfg, n, mode, v)
                else:
                    r = race_draco(a, scratch, name, data, cfg, n, clean_ply, v)
                rows.append(r)
                log(f"{name} [{i}/{len(jobs)}] {codec} {mode} {r['knob']}={v:g}: "
                    f"{r['bytes']} B, rate {rate_pct(r['rate'])}, inliers {pct(r['inliers'])}, "
                    f"outliers 2σ {pct(r['outliers_2sigma'])} ({time.perf_counter() - t0:.1f} s)")
            for f in scratch.iterdir():  # the scan's streams and decoded clouds are not kept
                f.unlink()
        (stage / "plots").mkdir()
        for name, info in scan_info.items():
            plot_scan(stage / "plots" / f"{name}_rate_inliers.png", name, info["n"],
                      [r for r in rows if r["scan"] == name], info["gpcc"])
        write_csv(stage / "codecs.csv", rows)
        write_readme(stage / "README.md", a, meta, scan_info, rows)
        # Move into place: the old folder goes only once the new one is complete.
        old = None
        if out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
            out.rename(old / out.name)
        stage.rename(out)
        if old is not None:
            shutil.rmtree(old)
        log(f"wrote {out}/README.md, codecs.csv, plots/ ({len(rows)} sweep points)")
        return 0
    except RaceError as e:
        log(f"error: {e}")
        return 1
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
        if stage.exists():
            shutil.rmtree(stage, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

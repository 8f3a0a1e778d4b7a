#!/usr/bin/python3
# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
"""The large-data benchmark of issue 13: compress end to end, wall time and peak resident
memory (/usr/bin/time -v), for corridor_31 and campus_360 at 1 and 2 threads and for
building_100 at 25, 50 and 100 scans (input.max_scans). Medians of --runs runs, all in this
one run of the script; the decoded file's inliers by `recur3d measure`. Writes README.md and
bench.csv into --out (default results/large), built in a temporary folder, moved at the end.

    /usr/bin/python3 scripts/bench_large.py --runs 3

Simulated inputs are cached in --cache (default build/bench_cache). Progress goes to stderr.
"""

import argparse
import csv
import datetime
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def timed(cmd, threads):
    """Runs recur3d under /usr/bin/time -v; returns (wall s, peak RSS bytes, stdout)."""
    full = ["/usr/bin/time", "-v"] + cmd[:1] + ["--threads", str(threads)] + cmd[1:]
    p = subprocess.run(full, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"bench_large: failed ({p.returncode}): {' '.join(full)}\n{p.stderr[-2000:]}")
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", p.stderr).group(1)
    secs = 0.0
    for part in wall.split(":"):
        secs = 60.0 * secs + float(part)
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1)) * 1024
    return secs, rss, p.stdout


def simulated(exe, cache, preset):
    """The cached input of a simulated preset, simulated first if it is not there yet."""
    path = os.path.join(cache, preset + ".h5")
    if not os.path.exists(path):
        log(f"simulating {preset} …")
        subprocess.run([exe, "--quiet", "simulate", "--preset", preset, "--out", path], check=True)
    return path


def measured(exe, src, coded, nbytes, set_args, tmp):
    """`recur3d measure` of the decoded `coded` against `src`: its JSON (rate, inliers, …)."""
    dec = os.path.join(tmp, "x.h5")
    subprocess.run([exe, "--quiet", "decompress", coded, "--out", dec], check=True)
    return json.loads(subprocess.run(
        [exe, "--quiet", "measure", "--input", src, "--decoded", dec, "--bytes", str(nbytes),
         "--json"] + set_args,
        check=True, capture_output=True, text=True).stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--recur3d", default=os.path.join(ROOT, "build", "recur3d"))
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "large"))
    ap.add_argument("--cache", default=os.path.join(ROOT, "build", "bench_cache"))
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--skip-building", action="store_true", help="only corridor_31, campus_360")
    a = ap.parse_args()
    exe = a.recur3d
    os.makedirs(a.cache, exist_ok=True)
    presets = ["corridor_31", "campus_360"] + ([] if a.skip_building else ["building_100"])
    for p in presets:
        simulated(exe, a.cache, p)

    cases = []  # (name, input, threads, extra --set)
    for p in ["corridor_31", "campus_360"]:
        for t in (1, 2):
            cases.append((p, p, t, []))
    if not a.skip_building:
        for n in (25, 50, 100):
            cases.append((f"building_100[:{n}]", "building_100", 2, [f"input.max_scans={n}"]))

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, preset, threads, sets in cases:
            src = os.path.join(a.cache, preset + ".h5")
            out = os.path.join(tmp, "x.r3d")
            set_args = [x for s in sets for x in ("--set", s)]
            walls, rsss, info = [], [], None
            for r in range(a.runs):
                log(f"{name} threads {threads} run {r + 1}/{a.runs} …")
                w, rss, stdout = timed([exe, "--quiet", "compress", "--input", src, "--out", out,
                                        "--json"] + set_args, threads)
                walls.append(w)
                rsss.append(rss)
                info = json.loads(stdout)
            m = measured(exe, src, out, info["bytes"], set_args, tmp)
            rows.append({
                "case": name, "threads": threads, "points": info["points"],
                "wall_s_median": statistics.median(walls), "wall_s_runs": walls,
                "peak_rss_mib_median": statistics.median(rsss) / 2**20,
                "bytes": info["bytes"], "rate_pct": 100.0 * info["rate"],
                "inliers_sigma_pct": 100.0 * m["inliers"],
                "outliers_sigma_pct": 100.0 * m["outliers"],
                "outliers_2sigma_pct": 100.0 * m["outliers_2sigma"],
            })
            log(f"  {rows[-1]}")
        stage = tempfile.mkdtemp(dir=os.path.dirname(a.out) or ".")
        with open(os.path.join(stage, "bench.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=[k for k in rows[0] if k != "wall_s_runs"])
            w.writeheader()
            for r in rows:
                w.writerow({k: v for k, v in r.items() if k != "wall_s_runs"})
        speed = {}
        for p in ["corridor_31", "campus_360"]:
            t1 = next(r for r in rows if r["case"] == p and r["threads"] == 1)["wall_s_median"]
            t2 = next(r for r in rows if r["case"] == p and r["threads"] == 2)["wall_s_median"]
            speed[p] = t1 / t2
        with open(os.path.join(stage, "README.md"), "w") as f:
            f.write("# Large data sets: compress end to end (issue 13)\n\n")
            f.write(f"Written by `scripts/bench_large.py --runs {a.runs}` on "
                    f"{datetime.date.today()}, {os.cpu_count()} cores, with "
                    f"`{subprocess.run([exe, '--version'], capture_output=True, text=True).stdout.strip()}`"
                    ". Defaults (codec.words = none: streamed, run.scans_in_flight scans in memory). "
                    "Wall time and peak RSS from `/usr/bin/time -v`, medians of the runs; inliers "
                    "and outliers (at σ) of the decoded file by `recur3d measure`.\n\n")
            f.write("| case | threads | points | wall s (median) | runs | peak RSS MiB | bytes | "
                    "rate % | inliers σ % | outliers σ % | outliers 2σ % |\n"
                    "|---|---|---|---|---|---|---|---|---|---|---|\n")
            for r in rows:
                f.write(f"| {r['case']} | {r['threads']} | {r['points']:,} | {r['wall_s_median']:.2f} | "
                        f"{', '.join(f'{x:.2f}' for x in r['wall_s_runs'])} | "
                        f"{r['peak_rss_mib_median']:.0f} | {r['bytes']:,} | {r['rate_pct']:.2f} | "
                        f"{r['inliers_sigma_pct']:.2f} | {r['outliers_sigma_pct']:.2f} | "
                        f"{r['outliers_2sigma_pct']:.2f} |\n")
            f.write("\n1 → 2 threads (median wall time ratio): " +
                    ", ".join(f"{p} {s:.2f}×" for p, s in speed.items()) + "\n")
        if os.path.isdir(a.out):
            shutil.rmtree(a.out)
        os.replace(stage, a.out)
    log(f"wrote {a.out}")


if __name__ == "__main__":
    main()

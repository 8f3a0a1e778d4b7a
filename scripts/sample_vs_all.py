#!/usr/bin/python3
# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
"""Issue 13's comparison: the words mode learned on the default sample (codec.learn_sample_points)
against learned on everything (learn_sample_points=0), on corridor_31 and campus_360. Each
file is decoded (`recur3d decompress`) and measured (`recur3d measure`): rate, inliers and
outliers at σ and 2σ; wall time and peak RSS from /usr/bin/time -v. Writes README.md and runs.csv
into --out (default results/sample_vs_all).

    /usr/bin/python3 scripts/sample_vs_all.py

The settings (--set) are those of the runs in docs/performance.md: words learned with 40
candidates, δ = 0.25 m and words of at most 1,024 points, so that learning on all of corridor_31
fits this machine (about 25 min and 8 GB). Simulated inputs are cached in --cache (default
build/bench_cache), as scripts/bench_large.py does. Progress goes to stderr.
"""

import argparse
import csv
import datetime
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_large import ROOT, log, measured, simulated, timed  # noqa: E402

SETTINGS = ["codec.words=learn", "features.delta_m=0.25", "learning.max_candidates=40",
            "words.max_points=1024"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--recur3d", default=os.path.join(ROOT, "build", "recur3d"))
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "sample_vs_all"))
    ap.add_argument("--cache", default=os.path.join(ROOT, "build", "bench_cache"))
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()
    exe = a.recur3d
    os.makedirs(a.cache, exist_ok=True)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for preset in ["corridor_31", "campus_360"]:
            src = simulated(exe, a.cache, preset)
            for learned_on, extra in [("sample", []), ("everything", ["codec.learn_sample_points=0"])]:
                sets = [x for s in SETTINGS + extra for x in ("--set", s)]
                out = os.path.join(tmp, f"{preset}_{learned_on}.r3d")
                log(f"{preset}, learned on {learned_on} …")
                wall, rss, stdout = timed([exe, "--quiet", "compress", "--input", src, "--out",
                                           out, "--json"] + sets, a.threads)
                info = json.loads(stdout)
                m = measured(exe, src, out, info["bytes"], sets, tmp)
                rows.append({
                    "preset": preset, "learned_on": learned_on, "points": info["points"],
                    "wall_s": wall, "peak_rss_mib": rss / 2**20, "bytes": info["bytes"],
                    "words": info["words"], "instances": info["instances"],
                    "rate_pct": 100.0 * m["rate"], "inliers_sigma_pct": 100.0 * m["inliers"],
                    "outliers_sigma_pct": 100.0 * m["outliers"],
                    "outliers_2sigma_pct": 100.0 * m["outliers_2sigma"],
                })
                log(f"  {rows[-1]}")
    os.makedirs(a.out, exist_ok=True)
    version = subprocess.run([exe, "--version"], capture_output=True, text=True).stdout.strip()
    md = os.path.join(a.out, "README.md")
    with open(md + ".tmp", "w") as f:
        f.write("# Learning on the sample against learning on everything (issue 13)\n\n")
        f.write(f"Written by `scripts/sample_vs_all.py` on {datetime.date.today()}, "
                f"{os.cpu_count()} cores, {a.threads} threads, with `{version}`. Settings: "
                + ", ".join(f"`{s}`" for s in SETTINGS) + "; everything adds "
                "`codec.learn_sample_points=0`. Rates, inliers and outliers of the decoded file "
                "by `recur3d measure`; wall time and peak RSS from `/usr/bin/time -v`, one run "
                "each.\n\n")
        f.write("| data set | learned on | points | wall s | peak RSS MiB | bytes | words | "
                "instances | rate % | inliers σ % | outliers σ % | outliers 2σ % |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            f.write(f"| {r['preset']} | {r['learned_on']} | {r['points']:,} | {r['wall_s']:.0f} | "
                    f"{r['peak_rss_mib']:.0f} | {r['bytes']:,} | {r['words']} | "
                    f"{r['instances']:,} | {r['rate_pct']:.3f} | {r['inliers_sigma_pct']:.2f} | "
                    f"{r['outliers_sigma_pct']:.2f} | {r['outliers_2sigma_pct']:.2f} |\n")
        f.write("\nSample minus everything:\n\n")
        for preset in ["corridor_31", "campus_360"]:
            s = next(r for r in rows if r["preset"] == preset and r["learned_on"] == "sample")
            e = next(r for r in rows if r["preset"] == preset and r["learned_on"] == "everything")
            d_rate = s["rate_pct"] - e["rate_pct"]
            d_in = s["inliers_sigma_pct"] - e["inliers_sigma_pct"]
            ok = abs(d_rate) <= 1.0 and abs(d_in) <= 1.0
            f.write(f"- {preset}: rate {d_rate:+.3f} pp, inliers at σ {d_in:+.2f} pp: "
                    f"{'within' if ok else 'NOT within'} 1 pp.\n")
    os.replace(md + ".tmp", md)
    path = os.path.join(a.out, "runs.csv")
    with open(path + ".tmp", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    os.replace(path + ".tmp", path)
    log(f"wrote {md}")


if __name__ == "__main__":
    main()

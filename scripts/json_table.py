#!/usr/bin/env python3
# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
"""Renders `recur3d evaluate --json` outputs as one Markdown table (one row per file)."""
import json
import sys
from pathlib import Path


def main(paths):
    print("| run | N | \\|A\\| | δ [m] | \\|M\\| | compression | gzip | inliers σ | outliers σ "
          "| inliers 2σ | outliers 2σ | refinement [s] | run time [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for p in paths:
        d = json.loads(Path(p).read_text())
        pct = lambda k: f"{100.0 * d[k]:.1f} %"
        print(f"| {Path(p).stem} | {d['data_points']} | {d['alphabet_size']} | {d['delta_m']:.2f} "
              f"| {d['instances']} | {pct('compression_rate')} | {pct('gzip_rate')} "
              f"| {pct('inliers')} | {pct('outliers')} | {pct('inliers_2sigma')} "
              f"| {pct('outliers_2sigma')} | {d['timings_s'].get('refinement', 0.0):.1f} "
              f"| {d['runtime_s']:.1f} |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit("usage: json_table.py EVALUATE.json...")
    main(sys.argv[1:])

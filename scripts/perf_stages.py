#!/usr/bin/python3
# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
"""Where compress's CPU goes, by stage, from a sampled profile with call graphs.

Each sample is charged to the first frame, from the leaf up, that matches a stage's pattern
(the function names of stages/, codec/ and pipeline/; a parallel loop's body carries the name of
the function that runs it, so samples on TBB's worker threads are charged too). Samples that
match no stage (the scheduler, the allocator, the kernel) are "other". Usage, with a build whose
frames can be walked and the benchmark's set-up (learning the alphabet) left out by a delay:

    cmake -S . -B /tmp/fp -DCMAKE_BUILD_TYPE=Release -DRECUR3D_BUILD_BENCHMARKS=ON \\
          -DCMAKE_CXX_FLAGS="-fno-omit-frame-pointer -g1" && cmake --build /tmp/fp -j2 --target codec_bench
    perf record -D 12000 --call-graph fp -o /tmp/p.data -- /tmp/fp/tests/codec_bench \\
          --benchmark_filter='EncodeAlphabet/3/' --benchmark_min_time=15
    perf script -i /tmp/p.data | /usr/bin/python3 scripts/perf_stages.py
"""

import re
import sys

STAGES = [
    ("residual: pricing the steps", r"cells_cost_bits|CountOps"),
    ("residual: coding the cells", r"encode_cells|EncodeOps"),
    ("residual: inliers per step (estimate)", r"inliers_per_step"),
    ("residual: quantising", r"quantize_polar|cell_positions|order_by_key"),
    ("residual: the rest", r"encode_residual"),
    ("instances", r"code_instances|WithinIndex|instance_coder|encode_instances"),
    ("sites: radius grid", r"RadiusGrid::RadiusGrid"),
    ("sites: kd-tree", r"KdTree::KdTree|divideTree|buildIndex"),
    ("sites: range image", r"RangeImage::RangeImage"),
    ("sites: interest responses", r"interest_responses"),
    ("sites: interest selection", r"select_interest_points"),
    ("sites: cover", r"poisson_disk_cover"),
    ("sites: the rest", r"find_feature_sites"),
    ("describing the features", r"describe_feature_sites|compute_feature|height_patch"),
    ("placing the words", r"place_words|SphericalBuckets|assign_words"),
    ("settings check", r"warn_about_settings|settings_warnings|estimate_alpha"),
    ("compress: the rest", r"code_scan_alone|code_if_smaller|encode_placing|compress_dataset"),
]


def main():
    patterns = [(name, re.compile(p)) for name, p in STAGES]
    counts = {}
    total = 0
    frames = []

    def charge():
        nonlocal total
        if not frames:
            return
        total += 1
        for frame in frames:
            for name, p in patterns:
                if p.search(frame):
                    counts[name] = counts.get(name, 0) + 1
                    return
        counts["other"] = counts.get("other", 0) + 1

    for line in sys.stdin:
        if not line.strip():
            charge()
            frames = []
        elif line[0] in " \t":  # a frame: address, symbol (dso)
            parts = line.split(None, 1)
            if len(parts) == 2:
                frames.append(parts[1])
    charge()
    if total == 0:
        sys.exit("perf_stages: no samples with call graphs on stdin (perf record --call-graph fp)")
    for name in [n for n, _ in STAGES] + ["other"]:
        if name in counts:
            print(f"{100.0 * counts[name] / total:6.1f} %  {name}")
    print(f"{total} samples")


if __name__ == "__main__":
    main()

#!/usr/bin/env bash
# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
# Builds and runs the feature extraction benchmark (corridor_person preset and room_scan1.pcd),
# reporting medians over repetitions. Usage: scripts/bench_features.sh [BUILD_DIR] [THREADS]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build-bench}"
threads="${2:-2}"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DRECUR3D_BUILD_BENCHMARKS=ON >/dev/null
cmake --build "$build" --target features_bench -j2 >/dev/null
# TBB uses every core it sees; taskset pins the run to THREADS cores.
cores="0-$((threads - 1))"
taskset -c "$cores" "$build/tests/features_bench" --benchmark_repetitions=5 \
    --benchmark_report_aggregates_only=true --benchmark_counters_tabular=true

#!/bin/bash
# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
# Queues a sweep as an array job of N tasks and, after all of them succeed, the merge that
# writes sweep.csv, sweep.md and the plots. Run from the repository root:
#   scripts/slurm/submit_sweep.sh [N] [SWEEP.yaml] [OUT]
set -euo pipefail
n="${1:-4}"
export SWEEP="${2:-configs/sweep_delta_lambda.yaml}"
export OUT="${3:-results/sweeps/delta_lambda}"
export RECUR3D="${RECUR3D:-build/recur3d}"
array=$(sbatch --parsable --array="0-$((n - 1))" --export=ALL scripts/slurm/sweep_array.sbatch)
sbatch --dependency=afterok:"$array" --job-name=recur3d-merge --export=ALL \
    --wrap="$RECUR3D sweep --config $SWEEP --out $OUT --merge"
echo "array job $array ($n tasks) and its merge are queued; output in $OUT"

#!/bin/bash
# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
# A recur3d sweep as a Slurm array job: task I of N runs every N-th grid point (--shard I/N)
# into the same output folder on a shared file system. Submit with scripts/slurm/submit_sweep.sh,
# which also queues the merge after all tasks. Killed or preempted tasks resume: rerunning a
# task skips finished points and continues the point in progress from its checkpoint.
#SBATCH --job-name=recur3d-sweep
#SBATCH --array=0-3
#SBATCH --cpus-per-task=4
#SBATCH --mem=8G
#SBATCH --time=12:00:00
#SBATCH --requeue
#SBATCH --signal=B:TERM@120
#SBATCH --output=recur3d-sweep-%A_%a.out
set -euo pipefail
: "${RECUR3D:=build/recur3d}"
: "${SWEEP:=configs/sweep_delta_lambda.yaml}"
: "${OUT:=results/sweeps/delta_lambda}"
# SIGTERM (Slurm's warning before the time limit or preemption) reaches recur3d, which writes
# its checkpoint and exits; --requeue starts the task again later and it resumes.
exec "$RECUR3D" sweep --quiet --threads "${SLURM_CPUS_PER_TASK:-0}" --config "$SWEEP" \
    --out "$OUT" --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}"

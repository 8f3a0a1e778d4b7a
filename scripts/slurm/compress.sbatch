#!/bin/bash
# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
# `recur3d compress` of one data set across the nodes of a Slurm job (issue 15): srun starts one
# MPI rank per node (or per socket: --ntasks-per-node=2 with --cpus-per-task = cores a socket),
# scan s is read and coded on rank s mod N, rank 0 writes the file (and, with learned words,
# the model file and its checkpoints). The file is the one a single process writes, byte for
# byte. Submit from the repository root on a shared file system:
#   INPUT=data/city.h5 OUT=results/city.r3d sbatch scripts/slurm/compress.sbatch
#   INPUT=... OUT=... EXTRA="--set codec.words=learn" sbatch --nodes=8 scripts/slurm/compress.sbatch
# Before the time limit (SIGTERM 120 s ahead, --signal) or on preemption the step is stopped
# (a learning run checkpoints on rank 0 first) and the job requeued; the rerun resumes from the
# checkpoint (--resume is added when one exists), or, streamed, codes the scans again (it keeps
# no partial file: the output appears only when complete). A rank that dies ends the step
# (--kill-on-bad-exit) with a non-zero exit and no output file.
#SBATCH --job-name=recur3d-compress
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=8
#SBATCH --mem=16G
#SBATCH --time=04:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --signal=B:TERM@120
#SBATCH --output=recur3d-compress-%j.out
set -euo pipefail
: "${RECUR3D:=build/recur3d}"  # built with -DRECUR3D_MPI=ON (scripts/setup.sh does)
: "${INPUT:?set INPUT to the data set}"
: "${OUT:?set OUT to the .r3d file to write}"
: "${EXTRA:=}"                 # more compress options, e.g. "--set codec.words=learn"
: "${SRUN_MPI:=pmix}"          # srun's MPI plugin for Open MPI (pmix; pmi2 on older sites)

checkpoint="${OUT%.r3d}.model.h5.ckpt"
resume=()
if [ -f "$checkpoint" ]; then
    echo "compress.sbatch: resuming from $checkpoint (restart ${SLURM_RESTART_COUNT:-0})"
    resume=(--resume)
fi

step=""
on_term() {
    # Slurm's warning before the limit, or preemption: srun passes SIGTERM to every rank; rank 0
    # writes its checkpoint and ends the job, the others wait for it (pipeline/mpi.cpp).
    echo "compress.sbatch: SIGTERM, stopping the step and requeueing job $SLURM_JOB_ID"
    [ -n "$step" ] && kill -TERM "$step" 2>/dev/null || true
    [ -n "$step" ] && wait "$step" || true
    scontrol requeue "$SLURM_JOB_ID"
    exit 0
}
trap on_term TERM

# shellcheck disable=SC2086  # EXTRA is a list of options
srun --mpi="$SRUN_MPI" --kill-on-bad-exit=1 --cpu-bind=cores \
    "$RECUR3D" --threads "${SLURM_CPUS_PER_TASK:-0}" compress --input "$INPUT" --out "$OUT" \
    "${resume[@]}" $EXTRA &
step=$!
wait "$step"

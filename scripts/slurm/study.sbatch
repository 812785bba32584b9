#!/usr/bin/env bash
# One shard of a flipflow study per task of a Slurm job array:
#
#   sbatch --array=0-7 scripts/slurm/study.sbatch OUT COMMAND ARGS…
#   e.g. sbatch --array=0-7 scripts/slurm/study.sbatch runs/fig14 \
#          sweep worlds/baseline.ron --omega 40:130:91 --vary machine.panel.stiffness_n_per_m=3600,7200
#
# Task I of an N-task array runs `flipflow COMMAND ARGS… --shard auto --out OUT`, i.e.
# shard I/N (from SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT), into OUT/shard-I-of-N/.
# The array must be 0-(N-1) or 1-N with step 1. A task whose shard is already complete
# returns at once, so resubmitting the array after a failure redoes only what is
# missing. At a time limit Slurm sends SIGTERM; flipflow finishes the shard's files
# (marked incomplete) and exits with 143; merge then names the shard to re-run.
# Run `flipflow merge OUT` (merge.sbatch, or submit.sh for both) when all are done.
#
# FLIPFLOW: the flipflow binary (default: flipflow on PATH). Submit from the project's
# folder or give --chdir: the world files are found relative to it.
#SBATCH --job-name=flipflow-study
#SBATCH --cpus-per-task=1
set -euo pipefail
if [ $# -lt 2 ]; then
    echo "usage: sbatch --array=0-(N-1) $0 OUT COMMAND ARGS…" >&2
    exit 2
fi
out=$1
shift
# One rayon thread per CPU Slurm gave the task.
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
# exec: flipflow itself receives the scheduler's SIGTERM.
exec "${FLIPFLOW:-flipflow}" "$@" --shard auto --out "$out"

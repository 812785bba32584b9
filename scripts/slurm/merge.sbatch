#!/usr/bin/env bash
# The merge step of a sharded flipflow study, as a job (usually dependent on the array,
# see submit.sh):
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID scripts/slurm/merge.sbatch OUT
#
# Writes the files of a single run of the study into OUT; refuses (exit 1, nothing
# written) when a shard is missing, incomplete or of another study.
#SBATCH --job-name=flipflow-merge
#SBATCH --cpus-per-task=1
set -euo pipefail
exec "${FLIPFLOW:-flipflow}" merge "$@"

#!/usr/bin/env bash
# Submit a flipflow study as an N-task array plus a merge job that runs when every
# task has succeeded:
#
#   scripts/slurm/submit.sh N OUT COMMAND ARGS…
#   e.g. scripts/slurm/submit.sh 8 runs/fig14 sweep worlds/baseline.ron --omega 40:130:91
#
# Prints the array's and the merge's job ids. Task logs go to OUT/logs/. Set
# FLIPFLOW_SBATCH_WAIT=1 to return only when the merge has ended (its exit status is
# the script's), and SBATCH_ARGS for more sbatch options (e.g. "--time=02:00:00
# --partition=long"). FLIPFLOW is passed to the jobs (sbatch exports the environment).
set -euo pipefail
if [ $# -lt 3 ]; then
    echo "usage: $0 N OUT COMMAND ARGS…" >&2
    exit 2
fi
n=$1 out=$2
shift 2
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out/logs"
# shellcheck disable=SC2086
array=$(sbatch --parsable --array="0-$((n - 1))" --chdir="$PWD" \
    --output="$out/logs/%x-%A_%a.log" ${SBATCH_ARGS:-} \
    "$here/study.sbatch" "$out" "$@")
array=${array%%;*}
wait=()
[ "${FLIPFLOW_SBATCH_WAIT:-0}" = 1 ] && wait=(--wait)
echo "array job $array (${n} tasks)"
# shellcheck disable=SC2086
merge=$(sbatch --parsable "${wait[@]}" --dependency="afterok:$array" --kill-on-invalid-dep=yes \
    --chdir="$PWD" --output="$out/logs/%x-%j.log" ${SBATCH_ARGS:-} \
    "$here/merge.sbatch" "$out")
echo "merge job ${merge%%;*}"

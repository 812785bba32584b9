#!/usr/bin/env bash
# The Slurm array test: start a one-node cluster (one_node.sh), submit a sharded sweep
# (4 tasks over 2 curves × 9 points: 4 does not divide the points) and its dependent
# merge through sbatch, wait, and check that the merged sweep.csv and sweep.png are the
# single-machine run's, byte for byte. Stops the cluster at the end. Needs root and
# (first time) apt-get; run from anywhere: scripts/slurm/test_array.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
start=$(date +%s.%N)
bin=$PWD/target/release/flipflow
[ -x "$bin" ] || cargo build --release --locked
here=scripts/slurm
"$here/one_node.sh" start >/dev/null
trap '"$here/one_node.sh" stop 2>/dev/null' EXIT
eval "$("$here/one_node.sh" env)"
work=$(mktemp -d "${TMPDIR:-/tmp}/flipflow-slurm-test.XXXXXX")
study=(sweep worlds/baseline.ron --omega 50:100:9 --no-material)
if ! FLIPFLOW=$bin FLIPFLOW_SBATCH_WAIT=1 SBATCH_ARGS="--time=00:05:00" \
    "$here/submit.sh" 4 "$work/study" "${study[@]}"; then
    echo "slurm array test: the merge job failed; logs:" >&2
    tail -n +1 "$work"/study/logs/* >&2 || true
    exit 1
fi
"$bin" "${study[@]}" --out "$work/single" >/dev/null
for i in 0 1 2 3; do
    grep -q '"complete": true' "$work/study/shard-$i-of-4/shard.json" \
        || { echo "slurm array test: shard $i/4 did not complete" >&2; exit 1; }
done
for f in sweep.csv sweep.png; do
    cmp "$work/single/$f" "$work/study/$f" \
        || { echo "slurm array test: merged $f differs from the single run's" >&2; exit 1; }
done
rm -rf "$work"
"$here/one_node.sh" stop 2>/dev/null
trap - EXIT
awk -v a="$start" -v b="$(date +%s.%N)" \
    'BEGIN { printf "slurm array test passed: 4 array tasks + merge = the single run, bit for bit (%.1f s)\n", b - a }'

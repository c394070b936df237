#!/usr/bin/env bash
# Bake an asset library as a Slurm job array: task I of N bakes shard I/N (a stable partition by output
# name, so adding assets moves no others). Submit with as many array tasks as shards:
#
#   sbatch --array=0-$((N - 1)) examples/batch/slurm_array.sh JOBS OUT_ROOT N
#
# OUT_ROOT must be on a file system every node sees. Each task writes OUT_ROOT/report-I.jsonl; join them
# with `cat OUT_ROOT/report-*.jsonl`. Re-submitting skips every atlas that is up to date.
#SBATCH --job-name=impostor-batch
#SBATCH --cpus-per-task=4
set -euo pipefail
jobs=$1 out=$2 n=$3
srun "${IMPOSTOR:-impostor}" batch "$jobs" -o "$out" --shard "$SLURM_ARRAY_TASK_ID/$n" \
    --threads "${SLURM_CPUS_PER_TASK:-0}" --report "$out/report-$SLURM_ARRAY_TASK_ID.jsonl" --quiet

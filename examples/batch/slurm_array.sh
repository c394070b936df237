#!/usr/bin/env bash
# Bake an asset library as a Slurm job array: task I of N bakes shard I/N (a stable partition by output
# name, so adding assets moves no others). Submit with as many array tasks as shards, or let
# slurm_submit.sh (beside this file) count, submit, wait and join the reports:
#
#   sbatch --array=0-$((N - 1)) examples/batch/slurm_array.sh JOBS OUT_ROOT N [impostor batch options]
#
# Run by the tests on a one-node cluster (tests/farm): every asset baked once, atlases byte-identical to
# one local `impostor batch`, a task killed mid-write and requeued leaves no half atlas.
#
# - OUT_ROOT must be on a file system every node sees. Each atlas is written into a temporary folder beside
#   its final place (OUT_ROOT/NAME.tmp-PID: on the same file system, so the rename into place is atomic),
#   never into $TMPDIR; a task killed mid-write leaves that temporary, and the next run that bakes the
#   asset removes it. Each task writes OUT_ROOT/report-I.jsonl when its shard is done (atomically too);
#   join them with `cat OUT_ROOT/report-*.jsonl`.
# - Re-submitting (or `scontrol requeue JOBID`) skips every atlas that is up to date (same input SHA-1,
#   request and impostor version): a preempted task redoes only what it had not finished.
# - Resources: one task bakes one asset at a time with all its CPUs (--threads). Memory is per asset, not
#   per thread: peak RSS measured (docs/benchmarks.md, "A farm") 0.18 GB for a small asset at 256^2, 0.25 GB
#   for the duck at the default 512^2, 0.5 GB at 1024^2, 1.5 GB at 2048^2, 1.8 GB for 16 frames of the Fox
#   at 512^2. The 2 GB below fits the defaults with room; raise it with the resolution (about x3 per
#   doubling) and with frames. Override on the command line: sbatch -c 8 --mem=4G ...
# - Exit status of a task: impostor batch's (0; 13 when one of its assets failed, the report says which).
#SBATCH --job-name=impostor-batch
#SBATCH --cpus-per-task=4
#SBATCH --mem=2G
#SBATCH --requeue
set -euo pipefail
jobs=$1 out=$2 n=$3
shift 3
task=${SLURM_ARRAY_TASK_ID:?run this as a Slurm array task (sbatch --array=0-N-1)}
mkdir -p "$out"
srun "${IMPOSTOR:-impostor}" batch "$jobs" -o "$out" --shard "$task/$n" \
    --threads "${SLURM_CPUS_PER_TASK:-0}" --report "$out/report-$task.jsonl" --quiet "$@"

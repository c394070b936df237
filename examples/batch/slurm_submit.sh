#!/usr/bin/env bash
# Submit an asset library to Slurm as N array tasks of slurm_array.sh (beside this file), wait for them and
# join their reports; or, with --dry-run, say what it would bake and print the sbatch line, submitting nothing.
#
#   examples/batch/slurm_submit.sh JOBS OUT_ROOT N [--dry-run] [sbatch options...]
#   e.g. examples/batch/slurm_submit.sh assets.jsonl /shared/atlases 64 -c 8 --mem=4G --partition=bake
#
# Each task's log goes where sbatch puts it (slurm-JOB_TASK.out in the current folder; --output to change).
# IMPOSTOR names the executable (default: impostor on the PATH; every node needs it at the same path).
# Exit status: 0 when every asset is baked or up to date; 13 when some failed (OUT_ROOT/report.jsonl, the
# tasks' reports joined, says which and why); 0 with nothing submitted when everything is up to date.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
jobs=${1:?JOBS} out=${2:?OUT_ROOT} n=${3:?N (array tasks)}
shift 3
dry=0
[[ ${1:-} == --dry-run ]] && { dry=1; shift; }
impostor=${IMPOSTOR:-impostor}
[[ $n =~ ^[0-9]+$ && $n -ge 1 ]] || { echo "slurm_submit: N must be a whole number >= 1, not '$n'" >&2; exit 2; }
# What is to do: one dry run over the whole library (the tasks' shards are a partition of it).
plan=$("$impostor" batch "$jobs" -o "$out" --dry-run --report - --quiet) || [[ $? == 13 ]] || exit $?
pending=$(grep -c '"status":"pending"' <<< "$plan" || true)
skipped=$(grep -c '"status":"skipped"' <<< "$plan" || true)
failed=$(grep -c '"status":"failed"' <<< "$plan" || true)
echo "slurm_submit: $((pending + skipped + failed)) assets: $pending to bake, $skipped up to date, $failed failing"
cmd=(sbatch --parsable --wait --array="0-$((n - 1))" "$@"
     "$here/slurm_array.sh" "$jobs" "$out" "$n")
if ((dry)); then
    printf 'slurm_submit: would run: IMPOSTOR=%q' "$impostor"
    printf ' %q' "${cmd[@]}"
    echo
    exit 0
fi
if ((pending == 0 && failed == 0)); then
    echo "slurm_submit: everything is up to date; nothing submitted"
    exit 0
fi
mkdir -p "$out"
rm -f "$out"/report-[0-9]*.jsonl  # an earlier run's, perhaps of more tasks: each task writes its own again
status=0
IMPOSTOR=$impostor "${cmd[@]}" > /dev/null || status=$?
cat "$out"/report-*.jsonl > "$out/report.jsonl.tmp-$$" && mv "$out/report.jsonl.tmp-$$" "$out/report.jsonl"
baked=$(grep -c '"status":"ok"' "$out/report.jsonl" || true)
failed=$(grep -c '"status":"failed"' "$out/report.jsonl" || true)
echo "slurm_submit: done: $baked baked, $failed failed (report: $out/report.jsonl)"
((failed == 0)) || exit 13
exit "$status"

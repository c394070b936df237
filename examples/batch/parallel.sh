#!/usr/bin/env bash
# Bake an asset library as N shards with GNU parallel: on this machine's cores, or over ssh on the hosts
# HOSTS names (GNU parallel's --sshlogin list, e.g. HOSTS=4/node1,4/node2: four shards at a time on each;
# every host needs impostor at the same path and JOBS and OUT_ROOT as the same absolute paths, e.g. on a
# shared file system; PARALLEL_SSH is the ssh command). Each shard is one `impostor batch --shard I/N`
# process with its own report; the reports are joined into OUT_ROOT/report.jsonl. Re-running skips every
# atlas that is up to date. The tests run it on this machine's cores and over ssh to localhost (tests/farm).
#
#   examples/batch/parallel.sh JOBS OUT_ROOT [N] [more impostor batch options]
#
# JOBS is a JSON Lines file or a folder of meshes (see README, "impostor batch"); IMPOSTOR names the
# executable (default: impostor on the PATH). Exit status: 0 when every asset is baked or up to date, else
# the number of shards that had a failed asset (GNU parallel's count).
set -uo pipefail
jobs=$1 out=$2 n=${3:-$(nproc)}
shift $(($# < 3 ? $# : 3))
impostor=${IMPOSTOR:-impostor}
mkdir -p "$out"
hosts=()
[[ -n ${HOSTS:-} ]] && hosts=(--sshlogin "$HOSTS")
rm -f "$out"/report-[0-9]*.jsonl  # an earlier run's, perhaps of more shards: each shard writes its own again
parallel --halt never --line-buffer "${hosts[@]}" "$impostor" batch "$jobs" -o "$out" --shard {}/"$n" \
    --report "$out/report-{}.jsonl" --threads 1 --quiet "$@" ::: $(seq 0 $((n - 1)))
status=$?
cat "$out"/report-*.jsonl > "$out/report.jsonl"
exit $status

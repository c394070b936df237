#!/usr/bin/env bash
# Bake an asset library as N shards with GNU parallel: on this machine's cores, or on several hosts
# (add --sshlogin host1,host2 to the parallel line; every host needs impostor and the same paths, e.g. a
# shared file system). Each shard is one `impostor batch --shard I/N` process with its own report; the
# reports are joined into OUT_ROOT/report.jsonl. Re-running skips every atlas that is up to date.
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
parallel --halt never --line-buffer "$impostor" batch "$jobs" -o "$out" --shard {}/"$n" \
    --report "$out/report-{}.jsonl" --threads 1 --quiet "$@" ::: $(seq 0 $((n - 1)))
status=$?
cat "$out"/report-*.jsonl > "$out/report.jsonl"
exit $status

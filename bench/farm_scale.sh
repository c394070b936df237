#!/usr/bin/env bash
# The farm at scale: a generated library of COUNT small assets (bench/farm_library.sh) baked as one
# `impostor batch` and as N shards side by side (GNU parallel, the cores shared out), then a full resume
# (every atlas up to date) and one shard's fixed cost. Prints a Markdown table (README, docs/benchmarks.md).
#
#   bench/farm_scale.sh [COUNT=10000] [SHARDS="1 2 4 8"]     # IMPOSTOR: the executable (build/apps/impostor)
#
# Needs GNU parallel and GNU time (/usr/bin/time, Debian's `time`). Everything is written below a temporary
# folder, removed at the end (KEEP=1 keeps it).
set -euo pipefail
count=${1:-10000} shards=${2:-1 2 4 8}
here=$(cd "$(dirname "$0")" && pwd)
impostor=${IMPOSTOR:-$here/../build/apps/impostor}
cores=$(nproc)
work=$(mktemp -d /tmp/impostor-farm-scale.XXXXXX)
[[ ${KEEP:-0} == 1 ]] || trap 'rm -rf "$work"' EXIT
now() { date +%s.%N; }
bash "$here/farm_library.sh" "$count" "$work/lib"
jobs=$work/lib/jobs.jsonl
echo "library: $(wc -l < "$jobs") assets, $(du -sh "$work/lib" | cut -f1) of meshes and jobs; $cores cores; $("$impostor" --version)"
echo
echo "| shards N | threads each | wall s | assets/s | assets/s per core | peak RSS per process MB | RSS of all MB | reports KiB | atlases MiB | same bytes as N=1 |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for n in $shards; do
    out=$work/out-$n
    mkdir -p "$out"
    threads=$((cores / n > 0 ? cores / n : 1))
    t0=$(now)
    seq 0 $((n - 1)) | parallel -j "$n" --halt never "/usr/bin/time -f %M -o $work/rss-$n-{} $impostor batch $jobs -o $out \
        --shard {}/$n --threads $threads --report $out/report-{}.jsonl --quiet" || true
    t1=$(now)
    wall=$(echo "$t1 - $t0" | bc -l)
    done_count=$(cat "$out"/report-*.jsonl | grep -c '"status":"ok"' || true)
    peak=$(cat "$work"/rss-$n-* | sort -n | tail -1)
    sum=$(cat "$work"/rss-$n-* | paste -sd+ | bc)
    reports=$(cat "$out"/report-*.jsonl | wc -c)
    atlases=$(du -sm --exclude='report-*' "$out" | cut -f1)
    same="-"
    if [[ $n != 1 && -d $work/out-1 ]]; then
        diff -rq -x 'report-*' "$work/out-1" "$out" > /dev/null && same=yes || same=NO
    fi
    printf "| %d | %d | %.1f | %.1f | %.1f | %d | %d | %d | %d | %s |\n" "$n" "$threads" "$wall" \
        "$(echo "$done_count / $wall" | bc -l)" "$(echo "$done_count / $wall / $cores" | bc -l)" \
        $((peak / 1024)) $((sum / 1024)) $((reports / 1024)) "$atlases" "$same"
    [[ $done_count == "$(wc -l < "$jobs")" ]] || echo "| (only $done_count of $(wc -l < "$jobs") baked) |"
done
first=$(echo "$shards" | awk '{print $1}')
t0=$(now)
"$impostor" batch "$jobs" -o "$work/out-$first" --report "$work/resume.jsonl" --quiet
t1=$(now)
skipped=$(grep -c '"status":"skipped"' "$work/resume.jsonl" || true)
echo
printf "full resume (one process, %d of %d up to date): %.1f s, %.2f ms per asset\n" "$skipped" \
    "$(wc -l < "$jobs")" "$(echo "$t1 - $t0" | bc -l)" "$(echo "($t1 - $t0) * 1000 / $skipped" | bc -l)"
# One task of many: it reads the whole jobs file and partitions it, then bakes its few assets.
t0=$(now)
"$impostor" batch "$jobs" -o "$work/one-of-many" --shard 0/1000 --report "$work/one.jsonl" --quiet
t1=$(now)
printf "one task of 1000 shards (%d assets): %.2f s\n" "$(wc -l < "$work/one.jsonl")" "$(echo "$t1 - $t0" | bc -l)"
t0=$(now)
"$impostor" batch "$jobs" -o "$work/none" --shard 0/100000 --report "$work/none.jsonl" --quiet
t1=$(now)
printf "one task of 100000 shards (%d assets: reading and partitioning the jobs, start-up): %.2f s\n" \
    "$(wc -l < "$work/none.jsonl")" "$(echo "$t1 - $t0" | bc -l)"

#!/usr/bin/env bash
# Every frame-time table of the README, re-measured on this machine's GPU through EGL (issue 22): the
# headline's octahedral comparison (bench_octahedral --frame-times), impostors against triangles
# (bench_triangles), the march table (bench_preview), the 250 000-asteroid ring (examples/asteroids/run.sh)
# and, for the LOD table, the duck's chain with crowd costs (impostor lod --cost crowd: where an impostor
# should take over on this GPU). It says first which GPU and driver it ran on. Each step is bounded, so the
# whole run ends within about 5 minutes on a GPU; a step that runs out of time says so and the rest go on.
#   bash bench/gpu.sh [OUT_DIR (out/gpu)] [--quick]
# --quick: 2 models, a ring of 10 000 (checks the script on a machine without a GPU, where EGL is llvmpipe).
# Builds first where build/ has no benchmarks (README's first command sets the machine up). Frame times are
# the wall time from submission to glFinish; `impostor preview` also prints the GL's own timer query.
# IMPOSTOR_GL=osmesa bash bench/gpu.sh runs the same tables on OSMesa, for a side-by-side on one machine.
set -uo pipefail
cd "$(dirname "$0")/.."
out=out/gpu
quick=0
for a in "$@"; do
  case "$a" in
    --quick) quick=1 ;;
    *) out=$a ;;
  esac
done
mkdir -p "$out"
export IMPOSTOR_GL=${IMPOSTOR_GL:-egl}
start=$(date +%s)
if [[ ! -x build/bench/bench_octahedral ]]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >"$out/build.log" 2>&1 &&
    cmake --build build -j"$(nproc)" >>"$out/build.log" 2>&1 || { echo "gpu.sh: build failed, see $out/build.log"; exit 1; }
fi
exe=build/apps/impostor

{
  echo "# Frame times on $(hostname), $(date -u +%Y-%m-%dT%H:%MZ), IMPOSTOR_GL=$IMPOSTOR_GL"
  if command -v nvidia-smi >/dev/null; then
    echo "GPU (nvidia-smi): $(nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader | head -1)"
  fi
  # The renderer the GL reports, from one small picture.
  "$exe" bake examples/duck/Duck.glb -o "$out/duck" --quiet &&
    "$exe" preview "$out/duck" -o "$out/duck.png" --size 1024x768 --view 30,20 | sed 's/^/duck, one instance: /'
} | tee "$out/summary.md"

# step NAME SECONDS COMMAND...: runs it with a bound, its output in OUT/NAME.txt and on the terminal.
step() {
  local name=$1 limit=$2
  shift 2
  echo; echo "## $name (at most ${limit} s)"
  local t0=$(date +%s)
  timeout "$limit" "$@" > >(tee "$out/$name.txt") 2> "$out/$name.err"
  local rc=$?
  ((rc == 124)) && echo "gpu.sh: $name ran out of its ${limit} s (the table above is partial)"
  ((rc != 0 && rc != 124)) && echo "gpu.sh: $name failed ($rc), see $out/$name.err"
  echo "($name: $(($(date +%s) - t0)) s)"
} 

if ((quick)); then
  models=(../shared/models/Duck.glb ../shared/models/Box.glb)
  ring=10000
  counts=1,100,10000
  lod_sizes="--screen-sizes 64,16 --views 6"
else
  models=()  # every shared model and the generated shapes
  ring=250000
  counts=1,100,10000,250000
  lod_sizes=""
fi
{
  step octahedral 150 build/bench/bench_octahedral --frame-times "${models[@]}"
  step triangles 45 build/bench/bench_triangles "$counts"
  step march 30 build/bench/bench_preview
  step ring 45 bash examples/asteroids/run.sh "$out/asteroids" "$ring"
  step lod 45 "$exe" lod examples/duck/Duck.glb -o "$out/lod" --cost crowd $lod_sizes
  [[ -f "$out/lod/lod.json" ]] && python3 -c '
import json, sys
r = json.load(open(sys.argv[1]))
print("crowd ms per candidate and screen size (lod.json):")
for c in r["candidates"]:
    print("  %-10s %-14s %8d tri  %s" % (c["kind"], c["file"], c["triangles"], ", ".join("%s px %.1f" % (k, v) for k, v in c["crowd_ms"].items())))
' "$out/lod/lod.json"
  echo; echo "gpu.sh: $(($(date +%s) - start)) s in all; tables in $out/*.txt"
} | tee -a "$out/summary.md"

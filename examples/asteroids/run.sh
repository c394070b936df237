#!/usr/bin/env bash
# The paper's showcase (Risser 2007): 250 000 asteroid impostors in a ring around a planet, 1024 x 768,
# drawn with the defaults (level of detail by screen footprint), the exact march (--lod-pixels 0
# --lod-linear-pixels 0) and the paper's 10 linear + 8 bisection steps, and the same scene as triangles;
# then the impostors and the triangles again without instance culling (every instance drawn).
# Run from the repository root after the build (README, first command):
#   bash examples/asteroids/run.sh [OUT_DIR (out/asteroids)] [N (250000)]
# Each picture prints its frame time (llvmpipe on 2 cores: about 2 s for the impostors and 10-15 s for the
# triangles, each leaving out the instances hidden behind nearer ones; see the README).
set -euo pipefail
cd "$(dirname "$0")/../.."
exe=build/apps/impostor
out=${1:-out/asteroids}
n=${2:-250000}
mkdir -p "$out"
"$exe" bake examples/asteroids/asteroid.obj -o "$out/atlas"
view=(--ring "$n" --planet --size 1024x768 --view 20,15)
"$exe" preview "$out/atlas" -o "$out/ring.png" "${view[@]}"
"$exe" preview "$out/atlas" -o "$out/ring_exact.png" "${view[@]}" --lod-pixels 0 --lod-linear-pixels 0
"$exe" preview "$out/atlas" -o "$out/ring_linear10.png" "${view[@]}" --march linear --linear-steps 10 --binary-steps 8
"$exe" preview "$out/atlas" -o "$out/ring_triangles.png" "${view[@]}" --triangles examples/asteroids/asteroid.obj
# The README's two comparisons without instance culling (the impostors draw the same picture; the
# triangles take 1-1.5 min):
"$exe" preview "$out/atlas" -o "$out/ring_every.png" "${view[@]}" --instance-culling off
"$exe" preview "$out/atlas" -o "$out/ring_triangles_every.png" "${view[@]}" --triangles examples/asteroids/asteroid.obj \
    --instance-culling off

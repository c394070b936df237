#!/usr/bin/env bash
# The main job, on the shipped duck: bake it with the defaults, describe the atlas, draw nine views of it as
# a game would (one quad each, ray-marched) and check every default view against the real mesh.
#   bash examples/duck/run.sh [OUT_DIR]      (IMPOSTOR=path/to/impostor to use another build)
set -euo pipefail
cd "$(dirname "$0")/../.."
impostor=${IMPOSTOR:-build/apps/impostor}
out=${1:-out}
"$impostor" bake examples/duck/Duck.glb -o "$out/duck"
"$impostor" info "$out/duck"
"$impostor" preview "$out/duck" -o "$out/duck.png" --contact-sheet 9 --size 240x240
"$impostor" verify examples/duck/Duck.glb "$out/duck" --diff "$out/duck_diff.png"
echo "main job: $out/duck (the atlas), $out/duck.png (nine views), $out/duck_diff.png (against the mesh)"

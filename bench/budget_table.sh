#!/usr/bin/env bash
# What `impostor bake --screen-size` chooses, model by model: runs the search with the default target at
# each screen size given and prints a Markdown table from the manifests' `budget` blocks.
#   bash bench/budget_table.sh [SIZES] [MESH...]      (SIZES: comma-separated, default 64,128,256)
# Needs build/apps/impostor, python3 and ../shared/models (or the meshes given); without meshes, the
# generated shapes of bench/budget_shapes.py and seven shared models.
set -euo pipefail
cd "$(dirname "$0")/.."
exe=build/apps/impostor
sizes=${1:-64,128,256}
shift || true
models=${MODELS:-../shared/models}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if [ $# -eq 0 ]; then
    python3 bench/budget_shapes.py "$work/shapes"
    set -- "$work/shapes/sphere.obj" "$work/shapes/torus.obj" "$work/shapes/boards.obj" "$models/Box.glb" "$models/Duck.glb" "$models/bunny_closed.off" "$models/spot/spot_triangulated.obj" \
           "$models/FlightHelmet/FlightHelmet.gltf" "$models/kenney/grass-trees-tall.glb" "$models/Fox.glb"
fi
echo "| model | screen px | chosen | texture KiB | files KiB | trials | search s | IoU min | depth p95 max (R) | normal max | albedo min (dB) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for mesh in "$@"; do
    for px in ${sizes//,/ }; do
        out="$work/$(basename "$mesh").$px"
        if ! "$exe" bake "$mesh" -o "$out" --screen-size "$px" -q 2> "$work/err"; then
            why=$(head -1 "$work/err" | sed -E 's/^[^(]*\((.*)\)$/\1/; s/\|/\\|/g')
            echo "| $(basename "$mesh") | $px | none meets the target ($why) | | | | | | | | |"
            continue
        fi
        python3 - "$out/manifest.json" "$(basename "$mesh")" <<'PY'
import json, sys
m = json.load(open(sys.argv[1])); b = m["budget"]; c = b["chosen"]
print("| %s | %d | %d² along %s, %d layers, %s/%s | %.0f | %.0f | %d | %.1f | %.4f | %.4f | %.2f° | %.1f |" % (
    sys.argv[2], b["screen_size"], c["resolution"], c["axes"], c["layers"], c["depth_format"], c["normal_format"],
    c["bytes"]["texture"] / 1024, c["bytes"]["files"] / 1024, len(b["trials"]), b.get("seconds", 0),
    c["iou_min"], c["depth_error_p95_max"], c["normal_error_median_deg_max"], c["albedo_psnr_min"]))
PY
    done
done

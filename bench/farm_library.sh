#!/usr/bin/env bash
# A generated asset library for the farm benchmark (bench/farm_scale.sh): COUNT small meshes as OBJ files
# (boxes with random proportions, stacked boards, rods, crosses, stretched spheres; seeded, so the same
# COUNT gives the same files) and, where the shared models are there, one line in ten a copy of a real model
# (the textured duck, a box, the animated box, the bunny scan) under its own output name.
#
#   bench/farm_library.sh COUNT DIR [MODELS_DIR]   # writes DIR/meshes/*.obj and DIR/jobs.jsonl
set -euo pipefail
count=${1:?COUNT} dir=${2:?DIR} models=${3:-$(dirname "$0")/../../shared/models}
mkdir -p "$dir/meshes"
awk -v count="$count" -v dir="$dir/meshes" -v models="$models" -v have_models="$([[ -d $models ]] && echo 1 || echo 0)" '
function box(f, cx, cy, cz, hx, hy, hz,    i, b) {
    b = nv
    for (i = 0; i < 8; ++i)
        printf "v %.4f %.4f %.4f\n", cx + (i % 2 ? hx : -hx), cy + (int(i / 2) % 2 ? hy : -hy), cz + (int(i / 4) ? hz : -hz) > f
    nv += 8
    # the six faces, two triangles each, outward
    face(f, b, 0, 2, 3, 1); face(f, b, 4, 5, 7, 6); face(f, b, 0, 1, 5, 4)
    face(f, b, 2, 6, 7, 3); face(f, b, 0, 4, 6, 2); face(f, b, 1, 3, 7, 5)
}
function face(f, b, a, c, d, e) {
    printf "f %d %d %d\nf %d %d %d\n", b + a + 1, b + c + 1, b + d + 1, b + a + 1, b + d + 1, b + e + 1 > f
}
function rod(f, r, h, sides,    i, a, b) {
    b = nv
    for (i = 0; i < sides; ++i) {
        a = 2 * 3.14159265 * i / sides
        printf "v %.4f %.4f %.4f\nv %.4f %.4f %.4f\n", r * cos(a), -h, r * sin(a), r * cos(a), h, r * sin(a) > f
    }
    printf "v 0 %.4f 0\nv 0 %.4f 0\n", -h, h > f
    nv += 2 * sides + 2
    for (i = 0; i < sides; ++i) {
        j = (i + 1) % sides
        printf "f %d %d %d\nf %d %d %d\n", b + 2 * i + 1, b + 2 * i + 2, b + 2 * j + 2, b + 2 * i + 1, b + 2 * j + 2, b + 2 * j + 1 > f
        printf "f %d %d %d\nf %d %d %d\n", b + 2 * sides + 1, b + 2 * i + 1, b + 2 * j + 1, b + 2 * sides + 2, b + 2 * j + 2, b + 2 * i + 2 > f
    }
}
function sphere(f, sx, sy, sz, lat, lon,    i, j, t, p, b, a0, a1) {
    b = nv
    for (i = 0; i <= lat; ++i)
        for (j = 0; j < lon; ++j) {
            t = 3.14159265 * i / lat; p = 2 * 3.14159265 * j / lon
            printf "v %.4f %.4f %.4f\n", sx * sin(t) * cos(p), sy * cos(t), sz * sin(t) * sin(p) > f
        }
    nv += (lat + 1) * lon
    for (i = 0; i < lat; ++i)
        for (j = 0; j < lon; ++j) {
            a0 = b + i * lon + j + 1; a1 = b + i * lon + (j + 1) % lon + 1
            printf "f %d %d %d\nf %d %d %d\n", a0, a1 + lon, a0 + lon, a0, a1, a1 + lon > f
        }
}
BEGIN {
    srand(20261220)
    split("Duck.glb Box.glb BoxAnimated.glb bun_zipper.ply", real, " ")
    for (k = 0; k < count; ++k) {
        if (have_models && k % 10 == 9) {
            m = real[1 + int(k / 10) % 4]
            printf "{\"input\": \"%s/%s\", \"output\": \"real_%05d\", \"resolution\": 32}\n", models, m, k
            continue
        }
        f = sprintf("%s/a%05d.obj", dir, k); nv = 0; kind = k % 5
        if (kind == 0) box(f, 0, 0, 0, 0.2 + rand(), 0.2 + rand(), 0.2 + rand())
        else if (kind == 1) { n = 2 + int(rand() * 4); for (b = 0; b < n; ++b) box(f, 0, b * 0.3, 0, 1, 0.05 + 0.05 * rand(), 0.5 + rand() * 0.5) }
        else if (kind == 2) rod(f, 0.02 + 0.1 * rand(), 1, 6 + int(rand() * 10))
        else if (kind == 3) { box(f, 0, 0, 0, 1, 0.1, 0.1); box(f, 0, 0, 0, 0.1, 1, 0.1); box(f, 0, 0, 0, 0.1, 0.1, 0.2 + rand()) }
        else sphere(f, 0.5 + rand(), 0.5 + rand(), 0.5 + rand(), 6 + int(rand() * 6), 8 + int(rand() * 8))
        close(f)
        printf "{\"input\": \"meshes/a%05d.obj\", \"resolution\": 32}\n", k
    }
}' > "$dir/jobs.jsonl"

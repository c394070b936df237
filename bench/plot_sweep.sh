#!/usr/bin/env bash
# The README's sweep plots from bench_sweep's CSV: error (1 - worst IoU, log) against texture bytes, against
# frame time and against GPU bytes, per model, every setting a point (circles: hierarchical march,
# triangles: linear 16 + 8; blue: one axis, red: three; filled: u16 depth and oct16 normals, open: u8 and
# xyz8; green squares: the layer cap x filter series at 256^2; filled diamonds: BC block maps, open: ASTC),
# the Pareto frontier a line. Needs gnuplot (Debian: apt-get install gnuplot-nox).
#   build/bench/bench_sweep > sweep.csv && bash bench/plot_sweep.sh sweep.csv [OUT_DIR (bench/pictures)]
set -euo pipefail
csv=${1:?usage: plot_sweep.sh SWEEP.csv [OUT_DIR]}
out=${2:-$(dirname "$0")/pictures}
command -v gnuplot > /dev/null || { echo "plot_sweep.sh: gnuplot not found (apt-get install gnuplot-nox)" >&2; exit 3; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mapfile -t models < <(tail -n +2 "$csv" | cut -d, -f1 | awk '!seen[$0]++')
plot() {  # plot X_COLUMN PARETO_COLUMN XLABEL FILE
    local x=$1 p=$2 label=$3 file=$4
    {
        echo "set terminal pngcairo size $((560 * ${#models[@]})),600 font 'sans,10'"
        echo "set output '$file'"
        echo "set datafile separator ','"
        echo "set multiplot layout 1,${#models[@]}"
        echo "set logscale xy; set grid; set key bmargin center horizontal maxrows 4 box; set bmargin 13; set ylabel '1 - worst IoU (28 views, 256^2)'"
        echo "set xlabel '$label'"
        for m in "${models[@]}"; do
            echo "set title '$m'"
            local sel="(strcol(1) eq '$m' && strcol(20) eq 'main'"
            echo "plot \\"
            echo "  '$csv' every ::1 using (${sel} && strcol(7) eq 'hierarchical' && \$3 == 1 && strcol(5) eq 'u16') ? \$$x : 1/0):(1 - \$12 + 1e-4) with points pt 7 lc rgb '#1f5fbf' title 'hierarchical, 1 axis', \\"
            echo "  '' every ::1 using (${sel} && strcol(7) eq 'hierarchical' && \$3 == 1 && strcol(5) eq 'u8') ? \$$x : 1/0):(1 - \$12 + 1e-4) with points pt 6 lc rgb '#1f5fbf' notitle, \\"
            echo "  '' every ::1 using (${sel} && strcol(7) eq 'hierarchical' && \$3 == 3 && strcol(5) eq 'u16') ? \$$x : 1/0):(1 - \$12 + 1e-4) with points pt 7 lc rgb '#c0392b' title 'hierarchical, 3 axes', \\"
            echo "  '' every ::1 using (${sel} && strcol(7) eq 'hierarchical' && \$3 == 3 && strcol(5) eq 'u8') ? \$$x : 1/0):(1 - \$12 + 1e-4) with points pt 6 lc rgb '#c0392b' notitle, \\"
            echo "  '' every ::1 using (${sel} && strcol(7) eq 'linear' && \$3 == 1) ? \$$x : 1/0):(1 - \$12 + 1e-4) with points pt 9 lc rgb '#1f5fbf' title 'linear 16+8, 1 axis', \\"
            echo "  '' every ::1 using (${sel} && strcol(7) eq 'linear' && \$3 == 3) ? \$$x : 1/0):(1 - \$12 + 1e-4) with points pt 9 lc rgb '#c0392b' title 'linear 16+8, 3 axes', \\"
            echo "  '' every ::1 using ((strcol(1) eq '$m' && strcol(20) eq 'layers x filter') ? \$$x : 1/0):(1 - \$12 + 1e-4) with points pt 5 lc rgb '#27ae60' title 'layer cap x filter, 256^2', \\"
            echo "  '' every ::1 using ((strcol(1) eq '$m' && strcol(20) eq 'bc' && \$3 == 1) ? \$$x : 1/0):(1 - \$12 + 1e-4) with points pt 13 ps 1.3 lc rgb '#1f5fbf' title 'block maps (--textures bc), 1 axis', \\"
            echo "  '' every ::1 using ((strcol(1) eq '$m' && strcol(20) eq 'bc' && \$3 == 3) ? \$$x : 1/0):(1 - \$12 + 1e-4) with points pt 13 ps 1.3 lc rgb '#c0392b' title 'block maps, 3 axes', \\"
            echo "  '' every ::1 using ((strcol(1) eq '$m' && strcol(20) eq 'astc' && \$3 == 1) ? \$$x : 1/0):(1 - \$12 + 1e-4) with points pt 12 ps 1.6 lc rgb '#1f5fbf' title 'ASTC 4x4 maps (--textures astc), 1 axis', \\"
            echo "  '' every ::1 using ((strcol(1) eq '$m' && strcol(20) eq 'astc' && \$3 == 3) ? \$$x : 1/0):(1 - \$12 + 1e-4) with points pt 12 ps 1.6 lc rgb '#c0392b' title 'ASTC maps, 3 axes', \\"
            local front="$tmp/front_${x}_$(echo "$m" | tr -c 'A-Za-z0-9' _)"
            awk -F, -v m="$m" -v x="$x" -v p="$p" 'NR > 1 && $1 == m && $p == 1 { print $x "," (1 - $12 + 1e-4) }' "$csv" | sort -t, -g > "$front"
            echo "  '$front' using 1:2 with linespoints lw 2 pt 1 ps 2 lc rgb '#333333' title 'Pareto frontier'"
        done
        echo "unset multiplot"
    } | gnuplot
}
plot 8 16 'texture bytes' "$out/sweep_bytes.png"
plot 11 17 'frame ms (1024 x 768, llvmpipe)' "$out/sweep_time.png"
plot 21 23 'GPU bytes (bytes.gpu: everything the shaders read)' "$out/sweep_gpu.png"
echo "$out/sweep_bytes.png $out/sweep_time.png $out/sweep_gpu.png"

#!/usr/bin/env python3
"""The crossover table of docs/benchmarks.md ("Impostors against decimated meshes") from bench_lod's CSV.

For each model and screen size: the crowd's frame time of the cheapest decimated mesh (fewest triangles)
that meets the target, of the mesh, and of the impostor, under two targets: the default (`impostor lod`'s:
IoU >= min(0.995, 1 - 4/px), depth p95 <= 0.02 R, normal median <= 5 degrees, as bake --target), and the
same with the depth bound held to half a pixel where that is looser (depth p95 <= max(0.02, 1/px) R: at
16 px a pixel is 0.125 R, so 0.02 R is a sixth of one). The crossover: the largest size from which down
to the smallest the impostor meets the target and draws the crowd faster than every mesh that does.

  build/bench/bench_lod --csv lod.csv > lod.txt && python3 bench/lod_table.py lod.csv

The default target is libbake's (defaultBudgetIou, BudgetTarget); it is restated here only to loosen its
depth bound, and checked against the CSV's `meets` column (what `impostor lod` decided) on every row.
"""
import csv
import sys
from collections import defaultdict


def meets(row, size, half_pixel):
    iou = min(0.995, 1.0 - 4.0 / size)
    depth = max(0.02, 1.0 / size) if half_pixel else 0.02
    return float(row["iou_min"]) >= iou and float(row["depth_p95"]) <= depth and float(row["normal_deg"]) <= 5.0


def main(path):
    rows = defaultdict(list)  # (model, size) -> candidates
    models = []
    for r in csv.DictReader(open(path)):
        key = (r["model"], int(r["size"]))
        if meets(r, key[1], False) != (r["meets"] == "1") and r["kind"] != "mesh":
            sys.exit(f"lod_table.py: the default target here disagrees with impostor lod's on {r['model']} "
                     f"{r['file']} at {key[1]} px: update meets() to libbake's target")
        rows[key].append(r)
        if r["model"] not in models:
            models.append(r["model"])
    print("| model | px | crowd ms: mesh | cheapest decimated (default target) | cheapest decimated (depth within ½ px) "
          "| impostor | fastest that meets (default / ½ px) |")
    print("|---|---|---|---|---|---|---|")
    for model in models:
        sizes = sorted({s for (m, s) in rows if m == model}, reverse=True)
        cross = {False: 0, True: 0}
        alive = {False: True, True: True}
        lines = []
        for size in sorted(sizes):  # smallest first, for the crossover
            cands = rows[(model, size)]
            mesh = next(c for c in cands if c["kind"] == "mesh")
            imp = next(c for c in cands if c["kind"] == "impostor")
            cells, winners = [], []
            for half in (False, True):
                ok = [c for c in cands if c["kind"] == "decimated" and meets(c, size, half)]
                best = min(ok, key=lambda c: int(c["triangles"])) if ok else None
                cells.append(f"{best['file']} ({best['triangles']}): {float(best['crowd_ms']):.0f}" if best else "none")
                fine = [c for c in cands if c["kind"] == "mesh" or meets(c, size, half)]
                fastest = min(fine, key=lambda c: float(c["crowd_ms"]))
                winners.append(fastest["kind"] if fastest["kind"] != "decimated" else fastest["file"])
                rival = min(float(c["crowd_ms"]) for c in fine if c["kind"] != "impostor")
                if alive[half] and meets(imp, size, half) and float(imp["crowd_ms"]) < rival:
                    cross[half] = size
                else:
                    alive[half] = False
            imp_cell = f"{float(imp['crowd_ms']):.0f}" + ("" if meets(imp, size, False) else " (fails)")
            lines.append(f"| {model} | {size} | {float(mesh['crowd_ms']):.0f} ({mesh['triangles']} tri) | {cells[0]} | "
                         f"{cells[1]} | {imp_cell} | {winners[0]} / {winners[1]} |")
        for line in reversed(lines):
            print(line)
        say = lambda s: f"{s} px and below" if s else "none"
        print(f"| {model}: crossover | | | {say(cross[False])} | {say(cross[True])} | | |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "lod.csv")

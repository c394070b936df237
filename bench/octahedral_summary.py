#!/usr/bin/env python3
"""The README's tables from bench_octahedral's CSV: per model, dense-view IoU (mean / worst 5 %) of each atlas;
per view group, the mean over models of each figure. Usage: octahedral_summary.py octahedral.csv"""
import csv
import sys
from collections import defaultdict

rows = list(csv.DictReader(open(sys.argv[1])))
techniques = list(dict.fromkeys(r["technique"] for r in rows))
models = list(dict.fromkeys(r["model"] for r in rows))
by = {(r["model"], r["technique"], r["group"]): r for r in rows}

print("| model | " + " | ".join(techniques) + " |")
print("|---|" + "---|" * len(techniques))
for m in models:
    cells = []
    for t in techniques:
        r = by[(m, t, "dense")]
        cells.append(f"{float(r['iou_mean']):.3f} / {float(r['iou_worst5']):.3f}")
    print(f"| {m} | " + " | ".join(cells) + " |")

print()
print("| view group | atlas | IoU | depth p95 (R) | normal median (deg) | albedo PSNR (dB) |")
print("|---|---|---|---|---|---|")
for g in ["default", "dense", "poles", "horizon", "close", "far", "ground"]:
    for t in techniques:
        vals = defaultdict(list)
        for m in models:
            r = by.get((m, t, g))
            if not r:
                continue
            for k in ["iou_mean", "iou_worst5", "depth_p95_mean", "depth_p95_worst5", "normal_deg_mean",
                      "normal_deg_worst5", "albedo_db_mean", "albedo_db_worst5"]:
                if r[k] != "":
                    vals[k].append(float(r[k]))
        mean = lambda k: sum(vals[k]) / len(vals[k]) if vals[k] else float("nan")
        if g == "ground":
            print(f"| {g} | {t} | {mean('iou_mean'):.3f} / {mean('iou_worst5'):.3f} | | | |")
        else:
            print(f"| {g} | {t} | {mean('iou_mean'):.3f} / {mean('iou_worst5'):.3f} | "
                  f"{mean('depth_p95_mean'):.3f} / {mean('depth_p95_worst5'):.3f} | "
                  f"{mean('normal_deg_mean'):.1f} / {mean('normal_deg_worst5'):.1f} | "
                  f"{mean('albedo_db_mean'):.1f} / {mean('albedo_db_worst5'):.1f} |")

print()
print("| atlas | MiB (mean over models) | frame ms (mean) |")
print("|---|---|---|")
for t in techniques:
    rs = [by[(m, t, "dense")] for m in models]
    print(f"| {t} | {sum(int(r['texture_bytes']) for r in rs) / len(rs) / 1048576:.1f} | "
          f"{sum(float(r['frame_ms']) for r in rs) / len(rs):.0f} |")

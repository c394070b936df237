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
print("| atlas | MiB (mean over models) | GPU MiB (mean) | frame ms (mean) |")
print("|---|---|---|---|")
for t in techniques:
    rs = [by[(m, t, "dense")] for m in models]
    gpu = [int(r["gpu_bytes"]) for r in rs if r.get("gpu_bytes")]
    print(f"| {t} | {sum(int(r['texture_bytes']) for r in rs) / len(rs) / 1048576:.1f} | "
          f"{(f'{sum(gpu) / len(gpu) / 1048576:.1f}' if len(gpu) == len(rs) else '')} | "
          f"{sum(float(r['frame_ms']) for r in rs) / len(rs):.0f} |")

# At equal GPU memory, both block-compressed (issue 23): per model, the view groups where ours does not beat
# octahedral's BC3 atlas on the group's mean IoU, depth p95, normal error and albedo PSNR (lower is better for
# depth and normals; a tie where both print alike at the table's precision). Rows written before the bc rows: skipped.
octa = "octahedral full BC3"
for ours in ["ours bc = GPU bytes", "ours astc = GPU bytes"]:
    if ours not in techniques or octa not in techniques:
        continue
    print()
    print("| model | ours: resolution, GPU MiB | IoU dense, ours / octa | depth p95 dense | normal° dense | albedo dB | "
          "IoU poles | IoU horizon | IoU close 1.5 R | IoU far ~10 R | ground IoU | ms, ours / octa |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for m in models:
        a, b = by.get((m, ours, "dense")), by.get((m, octa, "dense"))
        if not a or not b:
            continue
        res = a["settings"].split(",")[0]
        gpu = f"{int(a['gpu_bytes']) / 1048576:.1f}" if a.get("gpu_bytes") else ""
        def two(k, f):
            return f"{float(a[k]):{f}} / {float(a[k.replace('mean', 'worst5')]):{f}} vs {float(b[k]):{f}} / {float(b[k.replace('mean', 'worst5')]):{f}}"
        alb = f"{float(a['albedo_db_mean']):.1f} vs {float(b['albedo_db_mean']):.1f}" if a["albedo_db_mean"] else "—"
        groups = []
        for g in ["poles", "horizon", "close", "far", "ground"]:
            x, y = by.get((m, ours, g)), by.get((m, octa, g))
            groups.append(f"{float(x['iou_mean']):.3f} vs {float(y['iou_mean']):.3f}" if x and y else "")
        print(f"| {m} | {res}, {gpu} | {two('iou_mean', '.3f')} | {two('depth_p95_mean', '.4f')} | "
              f"{two('normal_deg_mean', '.1f')} | {alb} | " + " | ".join(groups) +
              f" | {float(a['frame_ms']):.0f} / {float(b['frame_ms']):.0f} |")
    print()
    print(f"| model | {ours}: GPU MiB | figures of a view group lost against {octa} (IoU, depth p95, normal, albedo), and how many tied |")
    print("|---|---|---|")
    for m in models:
        lost, ties = [], 0
        for g in ["default", "dense", "poles", "horizon", "close", "far", "ground"]:
            a, b = by.get((m, ours, g)), by.get((m, octa, g))
            if not a or not b:
                continue
            checks = [("IoU", "iou_mean", 3, True), ("depth p95", "depth_p95_mean", 4, False),
                      ("normal", "normal_deg_mean", 1, False), ("albedo", "albedo_db_mean", 1, True)]
            for label, k, digits, higher in checks:
                if a[k] == "" or b[k] == "":
                    continue
                x, y = round(float(a[k]), digits), round(float(b[k]), digits)
                if label == "albedo" and min(x, y) >= 60.0:
                    continue  # verify's cap: no albedo error on either (no colour, or exact)
                if x == y:
                    ties += 1
                elif (x < y) == higher:
                    lost.append(f"{g} {label} {x} against {y}")
        gpu = by[(m, ours, "dense")].get("gpu_bytes", "")
        mib = f"{int(gpu) / 1048576:.1f}" if gpu else ""
        tied = f"{ties} tied" if ties else "none tied"
        print(f"| {m} | {mib} | {'; '.join(lost) if lost else 'none lost'}; {tied} |")

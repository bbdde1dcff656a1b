#!/usr/bin/env python3
"""Prints entries of hoplab sweep summaries (summary.json) as one markdown table.

usage: summarize.py FIELD LABEL=DIR [LABEL=DIR ...] [--models m1,m2] [--terrains 1,2]
FIELD: a Tables 4-6 field (fail_pct_robust, returned_pct_robust, ...) or a Table 7 metric
(p_z, p_a, ...: its mean). The paper's value is printed beside each entry where it has one.
"""
import json
import sys

TABLE_4 = [[77.67, 35.29, 2.74], [83.35, 64.40, 21.20], [90.58, 71.20, 37.50], [90.99, 56.67, 20.50],
           [95.81, 68.37, 36.21], [65.44, 40.15, 10.95], [77.24, 48.19, 20.03]]
TABLE_5 = [[78.38, 35.37, 2.79], [85.96, 64.54, 21.26], [91.70, 71.28, 37.58], [90.99, 56.67, 20.50],
           [95.81, 68.41, 36.21], [70.78, 41.76, 15.84], [82.69, 50.11, 26.00]]
TABLE_6 = [[22.08, 17.80, 95.18], [14.52, 16.69, 78.74], [8.86, 15.16, 62.42], [9.07, 17.16, 79.50],
           [4.20, 16.21, 63.79], [15.85, 17.09, 84.16], [10.21, 16.16, 74.00]]
TABLE_7_PA = [[0.771, 1.37, 0.826, 1.47, 0.460, 0.820], [2.24, 4.41, 2.64, 5.08, 1.40, 2.76],
              [0.215, 0.414, 0.241, 0.438, 0.128, 0.246]]
TABLE_7_PZ = [[0.694, 1.21, 0.724, 1.27, 0.409, 0.722], [1.31, 2.42, 1.40, 2.54, 0.779, 1.48],
              [0.107, 0.200, 0.122, 0.193, 0.0699, 0.132]]
COLUMN = {"slip": 0, "td-slip": 1, "md-slip": 2}


def paper(field, model, terrain):
    c, t = COLUMN.get(model), int(terrain)
    if c is None or t > 7:
        return None
    if field.startswith("fail_after_flat"):
        return TABLE_5[t - 1][c]
    if field.startswith("fail"):
        return TABLE_4[t - 1][c]
    if field.startswith("returned") or field.startswith("periodic"):
        return TABLE_6[t - 1][c]
    if field == "p_a" and 2 <= t <= 7:
        return TABLE_7_PA[c][t - 2]
    if field == "p_z" and 2 <= t <= 7:
        return TABLE_7_PZ[c][t - 2]
    return None


def value(entry, field):
    v = entry.get(field)
    return v["mean"] if isinstance(v, dict) else v


def main(argv):
    field, runs, models, terrains = argv[0], [], None, None
    i = 1
    while i < len(argv):
        a = argv[i]
        if a == "--models":
            models, i = argv[i + 1].split(","), i + 2
            continue
        if a == "--terrains":
            terrains, i = argv[i + 1].split(","), i + 2
            continue
        label, path = a.split("=", 1)
        runs.append((label, json.load(open(path + "/summary.json"))))
        i += 1
    first = runs[0][1]
    models = models or sorted(first)
    print(f"**{field}**\n")
    print("| model | terrain | " + " | ".join(l for l, _ in runs) + " | paper |")
    print("|---|---|" + "---|" * (len(runs) + 1))
    for m in models:
        for t in terrains or sorted(first[m], key=int):
            cells = []
            for _, s in runs:
                e = s.get(m, {}).get(t)
                v = None if e is None else value(e, field)
                cells.append("-" if v is None else f"{v:.3g}" if field.startswith("p_") else f"{v:.2f}")
            p = paper(field, m, t)
            print(f"| {m} | {t} | " + " | ".join(cells) + f" | {'-' if p is None else p} |")
    print()


if __name__ == "__main__":
    main(sys.argv[1:])

#!/usr/bin/env python3
"""Prints entries of hoplab sweep summaries (summary.json) as one markdown table.

usage: summarize.py FIELD LABEL=DIR [LABEL=DIR ...] [--models m1,m2] [--terrains 1,2]
FIELD: a Tables 4-6 field (fail_pct_robust, returned_pct_robust, ...) or a Table 7 metric
(p_z, p_a, ...: its mean). The paper's value is printed beside each entry where it has one.
"""
import json
import sys

import hoplab  # pip install crates/hoplab-py: the paper's tables, once, from the library


def paper(field, model, terrain):
    # A Table 7 metric is summarised by its mean.
    name = field + "_mean" if field in ("p_z", "p_ydot", "p_a") else field
    return hoplab.paper_value(model, int(terrain), name)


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

"""Every percentage that differs between two sweep summaries (rough-sweep or deadbeat
summary.json), and the largest difference: `python3 bench/summary_diff.py A.json B.json`."""
import json
import sys


def leaves(d, path=""):
    if isinstance(d, dict):
        for k, v in d.items():
            yield from leaves(v, f"{path}/{k}")
    elif isinstance(d, list):
        for i, v in enumerate(d):
            yield from leaves(v, f"{path}/{i}")
    else:
        yield path, d


def main(a_path, b_path):
    a = dict(leaves(json.load(open(a_path))))
    b = dict(leaves(json.load(open(b_path))))
    worst, n = 0.0, 0
    for k in sorted(set(a) & set(b)):
        va, vb = a[k], b[k]
        if "pct" in k and isinstance(va, (int, float)) and isinstance(vb, (int, float)):
            n += 1
            if va != vb:
                print(k, va, vb)
                worst = max(worst, abs(va - vb))
    print(f"compared {n} percentages; largest difference {worst} points")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])

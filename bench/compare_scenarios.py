#!/usr/bin/env python3
"""Runs every scenarios/*.toml with two hoplab binaries and compares every file they write.

    python3 bench/compare_scenarios.py OLD_BINARY NEW_BINARY [--out DIR] [--skip NAME ...]

Each binary's outputs go to DIR/a and DIR/b (`hoplab run FILE --out DIR/x/NAME`, its stdout
beside it). Files are compared byte for byte; a file that differs is compared again with the
output folder's path and timing fields (seconds, "took 12.7 s", "(0.3 ms per cell)") masked. The
script prints the first differing line of every file that still differs and exits 1 if any does.
The full-grid files (paper2-tables4-6, paper2-table7, robustness-viability-td-slip) are skipped
by default: they take minutes to an hour.
"""
import argparse
import filecmp
import os
import re
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SLOW = ["paper2-tables4-6", "paper2-table7", "robustness-viability-td-slip"]
TIME = re.compile(r"\d+(\.\d+)?(e-?\d+)? ?(s|ms|µs)\b")
SECONDS = re.compile(r'"([a-z_]*seconds)": [0-9.e-]+')


def run_all(binary, out, skip):
    times = {}
    for f in sorted(os.listdir(os.path.join(ROOT, "scenarios"))):
        name, ext = os.path.splitext(f)
        if ext != ".toml" or name in skip:
            continue
        t0 = time.time()
        with open(os.path.join(out, name + ".stdout"), "wb") as so:
            rc = subprocess.run([binary, "run", os.path.join(ROOT, "scenarios", f), "--out", os.path.join(out, name)],
                                stdout=so, stderr=subprocess.DEVNULL).returncode
        times[name] = (rc, time.time() - t0)
    return times


def masked(path, root):
    text = open(path, encoding="utf-8").read().replace(root, "OUT")
    return SECONDS.sub(r'"\1": T', TIME.sub("T", text))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("old")
    p.add_argument("new")
    p.add_argument("--out", default="/tmp/hoplab-compare-scenarios")
    p.add_argument("--skip", nargs="*", default=SLOW)
    a = p.parse_args()
    dirs = [os.path.abspath(os.path.join(a.out, x)) for x in ("a", "b")]
    for d, binary in zip(dirs, (a.old, a.new)):
        os.makedirs(d, exist_ok=True)
        for name, (rc, secs) in run_all(os.path.abspath(binary), d, a.skip).items():
            print(f"{binary}: {name} exit {rc}, {secs:.1f} s")
    same, differ = 0, []
    for root, _, files in os.walk(dirs[0]):
        for f in files:
            pa = os.path.join(root, f)
            rel = os.path.relpath(pa, dirs[0])
            pb = os.path.join(dirs[1], rel)
            if not os.path.exists(pb):
                differ.append(rel + " (missing in b)")
                continue
            if filecmp.cmp(pa, pb, shallow=False):
                same += 1
                continue
            try:
                ta, tb = masked(pa, dirs[0]), masked(pb, dirs[1])
            except UnicodeDecodeError:
                differ.append(rel + " (binary)")
                continue
            if ta == tb:
                same += 1
                continue
            differ.append(rel)
            first = next((x, y) for x, y in zip(ta.splitlines() + [""], tb.splitlines() + [""]) if x != y)
            print(f"{rel}:\n  a: {first[0][:200]}\n  b: {first[1][:200]}")
    for root, _, files in os.walk(dirs[1]):
        for f in files:
            rel = os.path.relpath(os.path.join(root, f), dirs[1])
            if not os.path.exists(os.path.join(dirs[0], rel)):
                differ.append(rel + " (only in b)")
    print(f"{same} files identical (paths and timings masked), {len(differ)} differ")
    for d in differ:
        print("  differs:", d)
    sys.exit(1 if differ else 0)


if __name__ == "__main__":
    main()

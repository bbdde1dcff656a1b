#!/usr/bin/env python3
"""Issue 25, experiment b, the pair that decides first: terrains 6/7 only, every setting of
b-terrain-calibration.py (same terrain files, seeds and draws), MD-SLIP, FIT_GRID, DRAWS draws.
The spectrum hypothesis is rejected if no setting fits both members of a pair within 3 points;
terrains 6-7 are the pair furthest from the paper, so this runs them alone where the full fit
would take too long. Prints each setting's mean Table 4 entry (robust reading) beside the paper's.
"""
import itertools
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(__file__))
from summarize import paper  # noqa: E402

HOPLAB = os.environ.get("HOPLAB", "target/release/hoplab")
OUT = os.environ.get("OUT", "out/issue25/b")
FIT_GRID = os.environ.get("FIT_GRID", "20x20")
DRAWS = int(os.environ.get("DRAWS", "8"))
WAVELENGTHS = [1.0, 2.0, 4.0]
BANDWIDTHS = [0.1, 0.5]
RECORDS = [10.0, 1000.0]


def run(args):
    subprocess.run([HOPLAB, *args], check=True, stdout=subprocess.DEVNULL)


def main():
    os.makedirs(f"{OUT}/terrains", exist_ok=True)
    print("| setting (wavelength, bandwidth, record) | T6 | T7 | largest miss |\n|---|---|---|---|")
    best = None
    for w, b, rec in itertools.product(WAVELENGTHS, BANDWIDTHS, RECORDS):
        vals = {6: [], 7: []}
        for d in range(DRAWS):
            files = []
            for t in (6, 7):
                f = f"{OUT}/terrains/t{t}-w{w}-b{b}-L{rec}-d{d}.json"
                if not os.path.exists(f):
                    run(["terrain", "--id", str(t), "--wavelength", str(w), "--bandwidth", str(b), "--record",
                         str(rec), "--seed", "25", "--member", str(d), "--save", f])
                files += ["--terrain-file", f]
            full = f"{OUT}/fit/w{w}-b{b}-L{rec}-d{d}/summary.json"  # the six-terrain fit's run, if made
            if os.path.exists(full):
                s = json.load(open(full))["md-slip"]
                got = {6: s["12"], 7: s["13"]}
            else:
                out = f"{OUT}/pair67/w{w}-b{b}-L{rec}-d{d}"
                if not os.path.exists(f"{out}/summary.json"):
                    run(["rough-sweep", "--models", "md-slip", "--grid", FIT_GRID, "--steps", "1000", "--out", out,
                         "--json", "--resume", *files])
                s = json.load(open(f"{out}/summary.json"))["md-slip"]
                got = {6: s["8"], 7: s["9"]}
            for t in (6, 7):
                vals[t].append(got[t]["fail_pct_robust"])
        m = {t: sum(v) / len(v) for t, v in vals.items()}
        miss = max(abs(m[t] - paper("fail_pct_robust", "md-slip", t)) for t in (6, 7))
        best = min(best or (miss, (w, b, rec)), (miss, (w, b, rec)))
        print(f"| ({w}, {b}, {rec}) | {m[6]:.2f} | {m[7]:.2f} | {miss:.2f} |", flush=True)
    print(f"| paper | {paper('fail_pct_robust', 'md-slip', 6)} | {paper('fail_pct_robust', 'md-slip', 7)} | |")
    print(f"\nbest setting {best[1]}: largest miss {best[0]:.2f} points; "
          f"pair 6/7 fitted within 3 points: {best[0] <= 3.0}")


if __name__ == "__main__":
    main()

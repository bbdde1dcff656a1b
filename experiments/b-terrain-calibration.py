#!/usr/bin/env python3
"""Issue 25, experiment b: calibrate the terrains' spectrum on MD-SLIP's six rough Table 4 entries,
freeze it, and predict SLIP's and TD-SLIP's Tables 4-5 and Table 7.

Fit: for every record length L and every (centre wavelength, relative bandwidth) of the grid
below, DRAWS spectral terrains per paper terrain (`hoplab terrain --wavelength ... --save`; 3, 5,
7 are 2, 4, 6 of the same draw doubled) run under `rough-sweep --models md-slip` on FIT_GRID;
each setting's Table 4 entry is the mean over the draws (robust reading). Per pair (2/3, 4/5,
6/7) the setting nearest the paper (largest miss of the two members) is chosen for each L, and
the L with the smallest largest miss over all six entries is frozen. The hypothesis is rejected
if no setting fits both members of a pair within 3 points, or if the frozen choice's predictions
miss Tables 4-5 by more than 3 (SLIP) / 6 (TD-SLIP) points.

Predictions (the frozen choice, DRAWS draws, PREDICT_GRID; only when every pair fits, unless
PREDICT_ANYWAY=1): SLIP and TD-SLIP Tables 4-5
(rough-sweep) and Table 7 (deadbeat, P_a).
"""
import itertools
import json
import os
import subprocess
import sys

HOPLAB = os.environ.get("HOPLAB", "target/release/hoplab")
OUT = os.environ.get("OUT", "out/issue25/b")
FIT_GRID = os.environ.get("FIT_GRID", "20x20")
PREDICT_GRID = os.environ.get("PREDICT_GRID", "20x20")
DRAWS = int(os.environ.get("DRAWS", "8"))
WAVELENGTHS = [1.0, 2.0, 4.0]
BANDWIDTHS = [0.1, 0.5]
RECORDS = [10.0, 1000.0]
sys.path.insert(0, os.path.dirname(__file__))
from summarize import paper  # noqa: E402

PAIRS = [(2, 3), (4, 5), (6, 7)]


def run(args):
    subprocess.run([HOPLAB, *args], check=True, stdout=subprocess.DEVNULL)


def profiles(setting, draw, pair_settings=None):
    """Terrain files 2-7 of one draw: `setting` for every pair, or `pair_settings[pair]`."""
    files = []
    for pair in PAIRS:
        w, b, rec = pair_settings[pair] if pair_settings else setting
        for t in pair:
            f = f"{OUT}/terrains/t{t}-w{w}-b{b}-L{rec}-d{draw}.json"
            if not os.path.exists(f):
                run(["terrain", "--id", str(t), "--wavelength", str(w), "--bandwidth", str(b), "--record", str(rec),
                     "--seed", "25", "--member", str(draw), "--save", f])
            files.append(f)
    return files


def sweep(command, models, files, grid, out):
    if not os.path.exists(f"{out}/summary.json"):
        args = [command, "--models", models, "--grid", grid, "--steps", "1000", "--out", out, "--json", "--resume"]
        for f in files:
            args += ["--terrain-file", f]
        run(args)
    s = json.load(open(f"{out}/summary.json"))
    # terrains 8..13 are the files for paper terrains 2..7
    return {m: {int(t) - 6: v for t, v in s[m].items()} for m in s}


def mean(v):
    return sum(v) / len(v)


def main():
    os.makedirs(f"{OUT}/terrains", exist_ok=True)
    fit = {}
    for setting in itertools.product(WAVELENGTHS, BANDWIDTHS, RECORDS):
        w, b, rec = setting
        runs = [sweep("rough-sweep", "md-slip", profiles(setting, d), FIT_GRID, f"{OUT}/fit/w{w}-b{b}-L{rec}-d{d}")
                for d in range(DRAWS)]
        fit[setting] = {t: mean([r["md-slip"][t]["fail_pct_robust"] for r in runs]) for t in range(2, 8)}
        print(f"fit {setting}: " + " ".join(f"T{t} {fit[setting][t]:.2f}" for t in range(2, 8)), flush=True)
    miss = lambda s, t: abs(fit[s][t] - paper("fail_pct_robust", "md-slip", t))
    best_by_record = {}
    for rec in RECORDS:
        chosen = {}
        for pair in PAIRS:
            cands = [s for s in fit if s[2] == rec]
            chosen[pair] = min(cands, key=lambda s: max(miss(s, t) for t in pair))
        worst = max(miss(chosen[p], t) for p in PAIRS for t in p)
        best_by_record[rec] = (worst, chosen)
    rec = min(best_by_record, key=lambda r: best_by_record[r][0])
    worst, chosen = best_by_record[rec]
    print("\n## Fit (MD-SLIP, Table 4 robust, mean over draws)\n")
    print("| setting (wavelength, bandwidth, record) | " + " | ".join(f"T{t}" for t in range(2, 8)) + " |")
    print("|---|" + "---|" * 6)
    for s in sorted(fit):
        print(f"| {s} | " + " | ".join(f"{fit[s][t]:.2f}" for t in range(2, 8)) + " |")
    print("| paper | " + " | ".join(f"{paper('fail_pct_robust', 'md-slip', t)}" for t in range(2, 8)) + " |\n")
    for r, (wst, ch) in sorted(best_by_record.items()):
        print(f"record {r}: per pair " + ", ".join(f"{p}: {ch[p][:2]}" for p in PAIRS) + f"; largest miss {wst:.2f} points")
    pair_fits = {p: max(miss(chosen[p], t) for t in p) for p in PAIRS}
    print(f"\nfrozen: record {rec}, " + ", ".join(f"pair {p}: wavelength {chosen[p][0]}, bandwidth {chosen[p][1]} "
                                                 f"(largest miss {pair_fits[p]:.2f})" for p in PAIRS))
    fits = all(v <= 3.0 for v in pair_fits.values())
    print(f"every pair fitted within 3 points: {fits}\n")
    if not fits and os.environ.get("PREDICT_ANYWAY") != "1":
        print("predictions not run (PREDICT_ANYWAY=1 runs them): the fit alone rejects the hypothesis")
        print("verdict: rejected")
        return
    # Predictions with the frozen choice.
    rough, dead = [], []
    for d in range(DRAWS):
        files = profiles(None, d, chosen)
        rough.append(sweep("rough-sweep", "slip,td-slip", files, PREDICT_GRID, f"{OUT}/predict/rough-d{d}"))
        dead.append(sweep("deadbeat", "slip,td-slip", files, PREDICT_GRID, f"{OUT}/predict/deadbeat-d{d}"))
    print("## Predictions (frozen choice, mean over draws)\n")
    print("| model | quantity | " + " | ".join(f"T{t}" for t in range(2, 8)) + " | largest miss |")
    print("|---|---|" + "---|" * 7)
    ok = True
    for m, tol in [("slip", 3.0), ("td-slip", 6.0)]:
        for field in ["fail_pct_robust", "fail_after_flat_pct_robust"]:
            vals = {t: mean([r[m][t][field] for r in rough]) for t in range(2, 8)}
            worst_m = max(abs(vals[t] - paper(field, m, t)) for t in vals)
            ok &= worst_m <= tol
            print(f"| {m} | {field} | " + " | ".join(f"{vals[t]:.2f} ({paper(field, m, t)})" for t in vals) +
                  f" | {worst_m:.2f} (tolerance {tol}) |")
        vals = {t: mean([r[m][t]["p_a"]["mean"] for r in dead]) for t in range(2, 8)}
        print(f"| {m} | Table 7 P_a | " + " | ".join(f"{vals[t]:.3g} ({paper('p_a', m, t)})" for t in vals) +
              f" | lowest on T{min(vals, key=vals.get)} |")
    print(f"\npredictions within tolerance: {ok}; verdict: {'confirmed' if fits and ok else 'rejected'}")


if __name__ == "__main__":
    main()

"""How fast a sweep's rows reach pandas: 10^5 rows of a rough sweep, as the Python package hands
them over (NumPy columns from the library, no text in between), against reading the same rows
from the CLI's rough-sweep.csv with pandas (the baseline: what a script did before).

    python bench/python_columns.py [--dir DIR]

The sweep (70 x 70 cells, 3 models, 7 terrains = 102,900 rows; 1 stride each, no perturbed runs)
is computed once into DIR (about a minute on 2 cores) and then merged from its chunks; the timed
part is the merge and the hand-over, and the DataFrame built from it.
"""

import argparse
import platform
import statistics
import tempfile
import time

import pandas as pd

import hoplab

SWEEP = dict(grid=(70, 70), steps=1, flat_steps=1, perturb=0.0)


def best(f, n=5):
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
    return min(times), statistics.median(times), out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dir", default=None)
    a = ap.parse_args()
    d = a.dir or tempfile.mkdtemp(prefix="hoplab-columns-")
    t0 = time.perf_counter()
    hoplab.rough_sweep(**SWEEP, out=d, progress=False, as_dataframe=False)
    print(f"sweep computed (or merged) in {time.perf_counter() - t0:.1f} s into {d}")
    import json

    config = json.dumps(dict(models=["slip", "td-slip", "md-slip"], terrains=list(range(1, 8)), grid=list(SWEEP["grid"]),
                             steps=1, flat_steps=1, perturb=0.0))
    merge, merge_med, raw = best(lambda: hoplab._hoplab.study_run("rough-sweep", config, out=d))
    parts = raw["seconds"]
    cols = raw["columns"]
    frame, frame_med, df = best(lambda: pd.DataFrame(cols))
    total, total_med, (df2, _) = best(lambda: hoplab.rough_sweep(**SWEEP, out=d, progress=False))
    csv, csv_med, df3 = best(lambda: pd.read_csv(f"{d}/rough-sweep.csv"))
    n = len(df)
    assert n == len(df2) == len(df3) >= 100_000
    print(f"machine: {platform.machine()}, {platform.processor() or 'cpu'}; python {platform.python_version()}, pandas {pd.__version__}")
    print(f"{n} rows x {len(df.columns)} columns (best / median of 5)")
    print(f"  merge of the chunks and hand-over as NumPy columns: {merge:.3f} / {merge_med:.3f} s, of which (last run)")
    print(f"    reading the chunks, summary, table: {parts['run']:.3f} s; writing the files: {parts['write']:.3f} s;")
    print(f"    the hand-over of the columns to NumPy: {parts['columns']:.3f} s")
    print(f"  hand-over + pandas.DataFrame (rows becoming a DataFrame): {parts['columns'] + frame:.3f} s  (target < 0.5 s)")
    print(f"  pandas.DataFrame from the columns:                  {frame:.3f} / {frame_med:.3f} s")
    print(f"  hoplab.rough_sweep(..., out=DIR) to a DataFrame:    {total:.3f} / {total_med:.3f} s  (merge, files and DataFrame)")
    print(f"  baseline, pandas.read_csv(rough-sweep.csv):         {csv:.3f} / {csv_med:.3f} s  (ratio {csv / total:.2f})")


if __name__ == "__main__":
    main()

"""Strides per second: hoplab.apex_map (200,000 elements, one stride each, run in a Python thread)
against `hoplab apex --strides 200000` (one run of 200,000 strides) on the same gait, at
rtol = 1e-10, measured side by side. Run: python bench/python_rate.py [path/to/hoplab]
(after `pip install crates/hoplab-py` and `cargo build --release`)."""
import os
import subprocess
import sys
import threading
import time

import numpy as np

import hoplab

N = 200_000
GAIT = dict(z=1.02, vy=2.3, theta=0.4349372362269446)  # the SLIP's periodic gait (paper 2, Fig. 2)
cli = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "target", "release", "hoplab")


def python_rate():
    z, vy, th = np.full(N, GAIT["z"]), np.full(N, GAIT["vy"]), np.full(N, GAIT["theta"])
    box = {}
    t = threading.Thread(target=lambda: box.update(out=hoplab.apex_map("slip", z, vy, th, c=0.0, rtol=1e-10)))
    t0 = time.perf_counter()
    t.start()
    ticks = 0
    while t.is_alive():
        ticks += 1
        time.sleep(0.001)
    t.join()
    wall = time.perf_counter() - t0
    assert not box["out"].fell.any()
    return N / wall, ticks


def cli_rate():
    args = [cli, "apex", "--model", "slip", "--z", str(GAIT["z"]), "--vy", str(GAIT["vy"]), "--theta", str(GAIT["theta"])]
    t0 = time.perf_counter()
    subprocess.run([*args, "--strides", str(N), "--rtol", "1e-10", "--json"], check=True, capture_output=True)
    return N / (time.perf_counter() - t0)


best_py, best_cli, ticks = 0.0, 0.0, 0
for _ in range(3):
    r, ticks = python_rate()
    best_py = max(best_py, r)
    best_cli = max(best_cli, cli_rate())
print(f"hoplab.apex_map, {N} elements in a thread: {best_py:,.0f} strides/s (main thread ticked {ticks} times meanwhile)")
print(f"hoplab apex --strides {N}:                {best_cli:,.0f} strides/s")
print(f"ratio Python / CLI: {best_py / best_cli:.2f} on {os.cpu_count()} cores (best of 3 each)")

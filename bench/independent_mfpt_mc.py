#!/usr/bin/env python3
"""A Monte Carlo of the SLIP's mean first-passage time that shares no code with hoplab (issue 35).

hoplab's own Monte Carlo (`hoplab mfpt --episodes N`) steps the chain's transition function
(`StochasticSlip::step`), so it checks the discretisation, not the stride, the ground shift or the
fall rules. This one steps bench/scipy_slip.py's SciPy stride (solve_ivp, DOP853; checked against
shared/notes/reference-values.json by `scipy_slip.py --check`), draws the ground height of every
stride from NumPy's PCG64 (not hoplab's SplitMix64), and applies the rules written out here:

- the conservative SLIP (k = 36) from the apex (z, ydot) = (1.02, 2.3) on its energy level
  E = z + ydot^2 / 2, with a fixed touchdown angle (the flat-ground gait's, `hoplab mfpt` prints it
  as `theta_fixed`);
- each stride meets ground at height h ~ N(0, sigma^2): the stride runs from the apex height
  z - h above that ground, and the next apex is its apex height + h (the datum frame, where the
  energy stays E);
- a fall: the apex at or below the ground (z - h <= 0), any failed stride (no touchdown, no
  compression, the body on the ground, no liftoff, backward, no ascent), a next apex not moving
  forward, or a next apex height outside the chain's mesh, [0.05 E, 0.995 E] (the chain absorbs
  those as falls);
- the MFPT counts strides up to and including the falling one, as hoplab's chain does.

Prints one JSON object: per sigma the episodes, mean, 95 % interval (mean +- 1.96 sd / sqrt(n)),
how many falls each rule made, and with --chain the chain's MFPT and whether it lies inside.

    python3 bench/independent_mfpt_mc.py --sigmas 0.035,0.04,0.06 --episodes 500,1000,2000 \
        --theta 0.4349372362311539 --chain 226.162556,93.101459,16.063963 --workers 2
"""

import argparse
import json
import math
import multiprocessing as mp
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from scipy_slip import stride  # noqa: E402

K = 36.0
MAX_STRIDES = 100_000


def episode(args):
    """One episode's strides to the fall (counted), and the rule that ended it."""
    z0, vy0, theta, sigma, seed, rtol = args
    rng = np.random.Generator(np.random.PCG64(seed))
    energy = z0 + 0.5 * vy0 * vy0
    lo, hi = 0.05 * energy, 0.995 * energy
    z, vy = z0, vy0
    for n in range(1, MAX_STRIDES + 1):
        h = sigma * rng.standard_normal()
        if z - h <= 0.0:
            return n, "apex_below_ground"
        s = stride(z - h, vy, theta, K, 0.0, method="DOP853", rtol=rtol, atol=rtol)
        if s["status"] != "ok":
            return n, s["status"]
        z, vy = s["za1"] + h, s["yd1"]
        if vy <= 0.0:
            return n, "not_forward"
        if not lo <= z <= hi:
            return n, "outside_mesh"
    return MAX_STRIDES, "censored"


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--sigmas", default="0.035,0.04,0.06")
    p.add_argument("--episodes", default="500,1000,2000", help="per sigma, comma-separated")
    p.add_argument("--z", type=float, default=1.02)
    p.add_argument("--vy", type=float, default=2.3)
    p.add_argument("--theta", type=float, default=0.4349372362311539, help="the fixed touchdown angle [rad]")
    p.add_argument("--rtol", type=float, default=1e-10)
    p.add_argument("--seed", type=int, default=2026)
    p.add_argument("--chain", default=None, help="the chain's MFPT per sigma, to test against the interval")
    p.add_argument("--workers", type=int, default=2)
    a = p.parse_args()
    sigmas = [float(s) for s in a.sigmas.split(",")]
    counts = [int(e) for e in a.episodes.split(",")]
    chain = [float(c) for c in a.chain.split(",")] if a.chain else [None] * len(sigmas)
    if not (len(counts) == len(sigmas) == len(chain)):
        p.error("give one episode count (and chain MFPT) per sigma")
    rows = []
    with mp.Pool(a.workers) as pool:
        for i, (sigma, n, m) in enumerate(zip(sigmas, counts, chain)):
            t = time.perf_counter()
            jobs = [(a.z, a.vy, a.theta, sigma, a.seed * 1_000_003 + 10_007 * i + e, a.rtol) for e in range(n)]
            res = pool.map(episode, jobs, chunksize=16)
            lengths = np.array([r[0] for r in res], dtype=float)
            rules = {}
            for _, why in res:
                rules[why] = rules.get(why, 0) + 1
            mean = float(lengths.mean())
            half = 1.96 * float(lengths.std(ddof=1)) / math.sqrt(n)
            row = {"sigma": sigma, "episodes": n, "strides": int(lengths.sum()), "mean": mean,
                   "low": mean - half, "high": mean + half, "falls_by_rule": rules,
                   "seconds": time.perf_counter() - t}
            if m is not None:
                row["chain"] = m
                row["chain_inside_95"] = bool(mean - half <= m <= mean + half)
                row["relative_error"] = abs(m - mean) / mean
            rows.append(row)
            print(json.dumps(row), file=sys.stderr)
    print(json.dumps({"k": K, "z": a.z, "vy": a.vy, "theta": a.theta, "rtol": a.rtol, "rows": rows}, indent=1))


if __name__ == "__main__":
    main()

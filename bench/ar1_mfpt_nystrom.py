#!/usr/bin/env python3
"""An outside oracle for hoplab's MFPT chain (issue 35): the AR(1) map x' = a x + sigma e,
e ~ N(0, 1), failing when |x'| > 1. Its mean first-passage time m(x) solves the integral equation

    m(x) = 1 + int_{-1}^{1} p(x' | x) m(x') dx',   p(x' | x) = phi((x' - a x) / sigma) / sigma,

solved here by Nystrom's method on Gauss-Legendre nodes (SciPy), independently of hoplab (no
mesh, no interpolation, no ground cells). Prints m(0) per sigma at n and 2n nodes: the numbers the
Rust test `the_chain_matches_an_ar1_nystrom_oracle` holds.

    python3 bench/ar1_mfpt_nystrom.py
"""
import json

import numpy as np
from scipy.stats import norm

A = 0.5
SIGMAS = [0.5, 0.3, 0.2, 0.15, 0.13]


def mfpt_at_zero(sigma: float, n: int) -> float:
    x, w = np.polynomial.legendre.leggauss(n)
    k = w[None, :] * norm.pdf((x[None, :] - A * x[:, None]) / sigma) / sigma
    m = np.linalg.solve(np.eye(n) - k, np.ones(n))
    # Nystrom's interpolation at x = 0.
    return float(1.0 + np.sum(w * norm.pdf(x / sigma) / sigma * m))


def main():
    out = []
    for s in SIGMAS:
        a, b = mfpt_at_zero(s, 200), mfpt_at_zero(s, 400)
        out.append({"sigma": s, "mfpt_at_0": b, "rel_change_200_to_400": abs(a / b - 1)})
    print(json.dumps({"a": A, "rows": out}, indent=1))


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""An outside oracle for hoplab's MFPT chain (issue 35): the AR(1) map x' = a x + sigma e,
e ~ N(0, 1), failing when |x'| > 1. Its mean first-passage time m(x) solves the integral equation

    m(x) = 1 + int_{-1}^{1} p(x' | x) m(x') dx',   p(x' | x) = phi((x' - a x) / sigma) / sigma,

discretised here by Nystrom's method on Gauss-Legendre nodes (SciPy), independently of hoplab (no
mesh, no interpolation, no ground cells), and solved two ways:

- `lu`: the dense solve (I - K) m = 1. Exact up to rounding, but the rows of K sum to 1 - f only up
  to rounding (~1e-16), which is the whole fall rate once it is below ~1e-13: beyond an MFPT of
  ~1e9 the solve loses its digits (1e-3 at 3.7e10, 5 % at 1.9e12).
- `spectral`: the dominant eigenpair of K (left pi, right psi) and the fall rate
  1 - lambda = sum(pi f) / sum(pi), with each node's fall mass f = Phi((-1 - a x) / sigma) +
  1 - Phi((1 - a x) / sigma) from the normal tails (no subtraction); m(0) = (k_0 . psi)(pi . 1) /
  ((pi . psi)(1 - lambda)). It drops the other eigenvalues' terms, O(1 / m) relative: for
  m >= 1e8 it is the oracle (200 -> 800 nodes: changes below 1e-11, up to an MFPT of 4e26).

The survival curve P(T > s) from x = 0 is iterated on the same kernel (`survival`). Prints m(0)
and P(T > s) per sigma: the numbers the Rust tests `the_chain_matches_an_ar1_nystrom_oracle` and
`the_survival_curve_matches_the_ar1_nystrom_oracle` hold.

    python3 bench/ar1_mfpt_nystrom.py
"""
import json

import numpy as np
import scipy.linalg as sl
from scipy.stats import norm

A = 0.5
LU_SIGMAS = [0.5, 0.3, 0.2, 0.15]
SPECTRAL_SIGMAS = [0.15, 0.14, 0.13, 0.09]


def kernel(sigma: float, n: int):
    x, w = np.polynomial.legendre.leggauss(n)
    k = w[None, :] * norm.pdf((x[None, :] - A * x[:, None]) / sigma) / sigma
    k0 = w * norm.pdf(x / sigma) / sigma
    return x, k, k0


def lu(sigma: float, n: int) -> float:
    x, k, k0 = kernel(sigma, n)
    m = np.linalg.solve(np.eye(n) - k, np.ones(n))
    # Nystrom's interpolation at x = 0.
    return float(1.0 + k0 @ m)


def spectral(sigma: float, n: int) -> float:
    x, k, k0 = kernel(sigma, n)
    fall = norm.sf((1 - A * x) / sigma) + norm.cdf((-1 - A * x) / sigma)
    lam, left, right = sl.eig(k, left=True, right=True)
    i = int(np.argmax(lam.real))
    pi, psi = np.abs(left[:, i].real), np.abs(right[:, i].real)
    rate = (pi @ fall) / pi.sum()
    return float((k0 @ psi) * pi.sum() / (pi @ psi) / rate)


def survival(sigma: float, n: int, steps) -> list:
    """P(T > s) from x = 0 for each s in `steps`: 1 at s = 0, then k0 . K^(s - 1) 1."""
    x, k, k0 = kernel(sigma, n)
    v, out, done = np.ones(n), {}, 1
    for s in range(1, max(steps) + 1):
        if s > 1:
            v = k @ v
        out[s] = float(k0 @ v)
        done = s
    return [out[s] if s else 1.0 for s in steps if s <= done]


SURVIVAL_SIGMAS = [0.5, 0.3]
SURVIVAL_STEPS = [1, 10, 100, 1000]


def main():
    rows = []
    for s in SURVIVAL_SIGMAS:
        a, b = survival(s, 200, SURVIVAL_STEPS), survival(s, 400, SURVIVAL_STEPS)
        rows.append({"sigma": s, "method": "survival", "steps": SURVIVAL_STEPS, "p_survive_at_0": b,
                     "max_rel_change_200_to_400": max(abs(u / v - 1) for u, v in zip(a, b))})
    for s in LU_SIGMAS:
        a, b = lu(s, 200), lu(s, 400)
        rows.append({"sigma": s, "method": "lu", "mfpt_at_0": b, "rel_change_200_to_400": abs(a / b - 1)})
    for s in SPECTRAL_SIGMAS:
        a, b = spectral(s, 200), spectral(s, 800)
        rows.append({"sigma": s, "method": "spectral", "mfpt_at_0": b, "rel_change_200_to_800": abs(a / b - 1),
                     "lu_400_rel_error": lu(s, 400) / b - 1})
    print(json.dumps({"a": A, "rows": rows}, indent=1))


if __name__ == "__main__":
    main()

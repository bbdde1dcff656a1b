#!/usr/bin/env python3
"""SciPy peer baseline for hoplab's `hoplab bench`: one apex-to-apex SLIP stride.

Computes and times ONE apex-to-apex stride of the non-dimensional SLIP (conservative, c = 0) or the
dissipative SLIP (c > 0), using the same conventions as shared/notes/conventions.md and the Rust code:

  * leg rest length 1, g = 1, mass 1; y horizontal (forward +y), z vertical, flat ground z = 0;
  * leg angle theta from the vertical, positive when the toe is ahead of the hip:
    z = r cos(theta), y = y_toe - r sin(theta);
  * flight is ballistic and solved in closed form; touchdown descending at z = cos(theta_td), r = 1;
  * stance (polar state r, theta, rdot, thetadot) is integrated with scipy.integrate.solve_ivp:
      rddot     = r thetadot^2 + k (1 - r) - cos(theta) - c rdot
      thetaddot = (sin(theta) - 2 rdot thetadot) / r
    liftoff when the leg force k (1 - r) - c rdot falls through zero; fall when r cos(theta) reaches 0;
  * next apex z_a1 = z_lo + zdot_lo^2 / 2, ydot_a1 = ydot_lo.

Prints one JSON object on stdout (strides per second, the stride's outcome, and a tight-tolerance reference).
With --check it also validates against shared/notes/reference-values.json ("slip_apex_map"); the per-row
check is printed on stderr and summarised under "check" in the JSON.

  python3 bench/scipy_slip.py --model dissipative-slip --k 36 --c 0.96 --z 1.02 --vy 2.3 \
      --theta 0.4349372362269446 --method DOP853 --rtol 1e-10 --atol 1e-10 --seconds 3 --check
"""

import argparse
import json
import math
import platform
import sys
import time
from pathlib import Path

import numpy as np
import scipy
from scipy.integrate import solve_ivp

T_MAX = 20.0  # stance longer than this: "no_liftoff"
DEFAULT_REFERENCE = Path(__file__).resolve().parents[2] / "shared" / "notes" / "reference-values.json"


def stride(za, vy, theta_td, k, c, method="DOP853", rtol=1e-10, atol=1e-10):
    """One apex-to-apex stride from apex (y=0, z=za, ydot=vy, zdot=0). Returns a dict with "status"."""
    out = {"status": None, "za1": None, "yd1": None, "t_stance": None, "theta_lo": None,
           "t_liftoff": None, "rd_td": None, "thd_td": None, "dy_stride": None}

    # Flight (closed form): z(t) = za - t^2/2, touchdown when z = cos(theta_td) on the way down.
    z_td = math.cos(theta_td)
    if za <= z_td:
        out["status"] = "no_touchdown"
        return out
    t_desc = math.sqrt(2.0 * (za - z_td))
    yd_td, zd_td = vy, -t_desc

    # Cartesian -> polar at touchdown (r = 1).
    s, co = math.sin(theta_td), math.cos(theta_td)
    rd_td = -yd_td * s + zd_td * co
    thd_td = -(yd_td * co + zd_td * s)
    out["rd_td"], out["thd_td"] = rd_td, thd_td
    if rd_td >= 0.0:
        out["status"] = "no_compression"
        return out

    def rhs(t, x):
        r, th, rd, thd = x.tolist()  # Python floats: much faster scalar math than numpy scalars
        return (rd, thd,
                r * thd * thd + k * (1.0 - r) - math.cos(th) - c * rd,
                (math.sin(th) - 2.0 * rd * thd) / r)

    # Liftoff: leg force falls through zero. For c = 0 it is exactly 0 at t = 0 and then rises; scipy only
    # reports a "down" crossing when g_new <= 0, so direction = -1 rejects that t = 0 root (checked in --check:
    # t_stance matches the reference).
    def liftoff(t, x):
        return k * (1.0 - x[0]) - c * x[2]
    liftoff.terminal, liftoff.direction = True, -1

    def fall(t, x):  # body height r cos(theta) reaches the ground
        return x[0] * math.cos(x[1])
    fall.terminal, fall.direction = True, -1

    sol = solve_ivp(rhs, (0.0, T_MAX), np.array([1.0, theta_td, rd_td, thd_td]), method=method,
                    rtol=rtol, atol=atol, events=(liftoff, fall), dense_output=False)
    if sol.t_events[1].size:
        out["status"] = "fall_ground"
        return out
    if not sol.t_events[0].size:
        out["status"] = "no_liftoff"
        return out

    t_st = float(sol.t_events[0][0])
    r, th, rd, thd = sol.y_events[0][0].tolist()
    out["t_stance"], out["theta_lo"], out["t_liftoff"] = t_st, th, t_desc + t_st

    # Polar -> Cartesian at liftoff.
    yd_lo = -rd * math.sin(th) - r * math.cos(th) * thd
    zd_lo = rd * math.cos(th) - r * math.sin(th) * thd
    z_lo = r * math.cos(th)
    if yd_lo < 0.0:
        out["status"] = "backward"
        return out
    if zd_lo <= 0.0:
        out["status"] = "no_ascent"
        return out
    out["status"] = "ok"
    out["za1"], out["yd1"] = z_lo + 0.5 * zd_lo * zd_lo, yd_lo
    # y: apex 0 -> touchdown vy t_desc = y_toe - sin(theta_td) -> liftoff y_toe - r_lo sin(theta_lo)
    #    -> next apex after rising for zdot_lo (g = 1).
    out["dy_stride"] = vy * t_desc + (math.sin(theta_td) - r * math.sin(th)) + yd_lo * zd_lo
    return out


def check(path):
    """Compare with slip_apex_map at DOP853 rtol 1e-12 atol 1e-13. Details on stderr, summary returned."""
    rows = json.loads(Path(path).read_text())["slip_apex_map"]["rows"]
    fields = ("za1", "yd1", "t_stance", "theta_lo", "rd_td", "thd_td", "dy_stride")
    max_err = {f: 0.0 for f in fields}
    bad_status = 0
    for row in rows:
        got = stride(row["za0"], row["yd0"], row["theta_td"], row["k"], row["c"],
                     method="DOP853", rtol=1e-12, atol=1e-13)
        errs = {}
        for f in fields:
            if row.get(f) is not None:
                errs[f] = abs(got[f] - row[f]) if got[f] is not None else math.inf
                max_err[f] = max(max_err[f], errs[f])
        bad_status += got["status"] != row["status"]
        print(f"check za0={row['za0']:<5} yd0={row['yd0']:<4} th={row['theta_td']:<4} c={row['c']:<5} "
              f"{row['status']:>10} -> {got['status']:<10} max|err|={max(errs.values()):.2e}", file=sys.stderr)
    tol = 1e-9
    ok = bad_status == 0 and all(e <= tol for e in max_err.values())
    print(f"check: {len(rows)} rows, {bad_status} status mismatches, "
          + ", ".join(f"{f} {e:.1e}" for f, e in max_err.items()) + f" -> {'PASS' if ok else 'FAIL'}",
          file=sys.stderr)
    return {"rows": len(rows), "status_mismatches": bad_status, "tol": tol, "max_abs_err": max_err, "pass": ok}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--model", choices=("slip", "dissipative-slip"), default="slip")
    p.add_argument("--k", type=float, default=36.0)
    p.add_argument("--c", type=float, default=None, help="leg damping (0 for slip; default 0.96 for dissipative-slip)")
    p.add_argument("--z", type=float, default=1.02, help="apex height")
    p.add_argument("--vy", type=float, default=2.3, help="apex forward speed")
    p.add_argument("--theta", type=float, default=0.4349372362269446, help="touchdown leg angle")
    p.add_argument("--method", default="DOP853", help="solve_ivp method (DOP853, RK45, Radau, ...)")
    p.add_argument("--rtol", type=float, default=1e-10)
    p.add_argument("--atol", type=float, default=1e-10)
    p.add_argument("--seconds", type=float, default=3.0, help="approximate wall time to spend timing")
    p.add_argument("--check", action="store_true", help="validate against the reference values")
    p.add_argument("--reference-file", default=str(DEFAULT_REFERENCE))
    p.add_argument("--cases", default=None,
                   help='JSON list of [z, vy, theta] apex states; the timed unit is then the whole set '
                        '(overrides --z, --vy, --theta), and per-case results are reported under "cases"')
    a = p.parse_args()

    if a.model == "slip":
        if a.c not in (None, 0.0):
            p.error("--model slip is conservative: use --c 0 or --model dissipative-slip")
        c = 0.0
    else:
        c = 0.96 if a.c is None else a.c
        if c < 0.0:
            p.error("--c must be >= 0")

    cases = json.loads(a.cases) if a.cases else [[a.z, a.vy, a.theta]]
    references = [stride(z, vy, th, a.k, c, method="DOP853", rtol=1e-13, atol=1e-14) for z, vy, th in cases]  # untimed
    reference = references[0]

    def run_set():
        return [stride(z, vy, th, a.k, c, method=a.method, rtol=a.rtol, atol=a.atol) for z, vy, th in cases]

    # Timed loop: whole sets of strides (flight + stance + liftoff map) for about --seconds, at least 3
    # of them, in chunks of about 0.1 s. The best chunk's rate is reported beside the mean: on a shared
    # machine the best chunk is the least disturbed measurement (as timeit's minimum), and hoplab's
    # bench reports its own best batch the same way. Rates are in strides per second.
    n, t0 = 0, time.perf_counter()
    best = 0.0
    chunk_n, chunk_t0 = 0, t0
    while True:
        results = run_set()
        n += len(cases)
        chunk_n += len(cases)
        now = time.perf_counter()
        if now - chunk_t0 >= 0.1:
            best = max(best, chunk_n / (now - chunk_t0))
            chunk_n, chunk_t0 = 0, now
        elapsed = now - t0
        if n >= 3 * len(cases) and elapsed >= a.seconds:
            break
    if best == 0.0:
        best = n / elapsed
    res = results[0]

    out = {"model": a.model, "k": a.k, "c": c, "z": a.z, "vy": a.vy, "theta": a.theta, "method": a.method,
           "rtol": a.rtol, "atol": a.atol, "strides": n, "seconds": elapsed, "strides_per_second": n / elapsed, "strides_per_second_best": best,
           "status": res["status"], "za1": res["za1"], "yd1": res["yd1"], "t_stance": res["t_stance"],
           "theta_lo": res["theta_lo"], "t_liftoff": res["t_liftoff"],
           "reference": {f: reference[f] for f in ("za1", "yd1", "t_stance")},
           "cases": [{"z": z, "vy": vy, "theta": th, "status": r["status"], "za1": r["za1"], "yd1": r["yd1"],
                      "reference": {f: ref[f] for f in ("status", "za1", "yd1")}}
                     for (z, vy, th), r, ref in zip(cases, results, references)],
           "scipy_version": scipy.__version__, "numpy_version": np.__version__,
           "python_version": platform.python_version()}
    if a.check:
        out["check"] = check(a.reference_file)
    print(json.dumps(out))


if __name__ == "__main__":
    main()

"""vibly against hoplab on one SLIP viability study, measured in the same run.

Runs vibly's own `compute_Q_map` / `compute_QV` / `project_Q2S` (Heim & Sproewitz 2019; github
sheim/vibly, MIT; not part of hoplab: give its checkout with --vibly, and have numpy, scipy and
numba installed) and `hoplab.viability` on the same dimensional set-up made non-dimensional, then
compares Q_F, Q_V and S_V cell for cell (listing any disagreeing cell with the distance of hoplab's
next state from the nearest bin edge) and reports both times. With --save it writes vibly's arrays
as a fixture (.npz).

    python bench/vibly_viability.py --vibly PATH [--k 10000 --mass 80 --height 1.0 --speed 4.0]
        [--s 0.15,1,121 --a 0,60,91] [--save out.npz]
"""

import argparse
import sys
import time

import numpy as np


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vibly", help="a checkout of github sheim/vibly (to import its modules)")
    ap.add_argument("--k", type=float, default=8200.0, help="stiffness [N/m]")
    ap.add_argument("--mass", type=float, default=80.0)
    ap.add_argument("--height", type=float, default=0.85, help="apex height [m]")
    ap.add_argument("--speed", type=float, default=5.5, help="apex speed [m/s]")
    ap.add_argument("--s", default="0.1,1,181", help="s grid: linspace(A, B, N)[:-1]")
    ap.add_argument("--a", default="-10,70,161", help="angle grid [deg]: linspace(A, B, N)")
    ap.add_argument("--fixture", help="compare hoplab with this vibly .npz instead of running vibly")
    ap.add_argument("--save", help="write vibly's Q_map, Q_F, Q_V, S_M, Q_M, s_grid, a_grid here")
    a = ap.parse_args()
    g = 9.81
    s0, s1, sn = a.s.split(",")
    a0, a1, an = a.a.split(",")
    s_grid = np.linspace(float(s0), float(s1), int(sn))[:-1]
    a_grid = np.radians(np.linspace(float(a0), float(a1), int(an)))

    if a.fixture:
        ref = dict(np.load(a.fixture))
        t_vibly = float("nan")
    else:
        sys.path.insert(0, a.vibly)
        import models.slip as slip
        import viability as vibly

        p = {"mass": a.mass, "stiffness": a.k, "resting_length": 1.0, "gravity": g,
             "angle_of_attack": 1 / 5 * np.pi, "actuator_resting_length": 0}
        x0 = slip.reset_leg(np.array([0, a.height, a.speed, 0, 0, 0, 0], dtype=float), p)
        p["x0"] = x0
        p["total_energy"] = slip.compute_total_energy(x0, p)
        grids = {"states": (s_grid,), "actions": (a_grid,)}
        p_map = slip.p_map
        p_map.p, p_map.x, p_map.sa2xp, p_map.xp2s = p, x0, slip.sa2xp, slip.xp2s
        t = time.perf_counter()
        res = vibly.compute_Q_map(grids, p_map, parallel=False)
        q_v, s_v = vibly.compute_QV(res.q_map, grids, Q_V=~res.q_fail)
        s_m = vibly.project_Q2S(q_v, grids, proj_opt=np.mean)
        q_m = vibly.map_S2Q(res.q_map, s_m, grids["states"], Q_V=q_v)
        t_vibly = time.perf_counter() - t
        ref = {"Q_map": res.q_map, "Q_F": res.q_fail, "Q_V": q_v, "S_M": s_m, "Q_M": q_m, "s_grid": s_grid, "a_grid": a_grid}
        if a.save:
            np.savez_compressed(a.save, **ref)

    import hoplab

    K = a.k / (a.mass * g)
    E = a.height + a.speed**2 / (2 * g)
    t = time.perf_counter()
    r = hoplab.viability("slip", k=K, energy=E, s_grid=s_grid, theta_grid=a_grid)
    t_hoplab = time.perf_counter() - t
    n = r.q_fail.size
    same = (r.q_fail == ref["Q_F"]) & (r.q_viable == ref["Q_V"]) & (r.q_map == ref["Q_map"])
    print(f"{n} cells ({len(s_grid)} states x {len(a_grid)} angles), k = {K:.6f}, E = {E:.6f}")
    print(f"Q_F equal: {(r.q_fail == ref['Q_F']).mean() * 100:.3f} %, Q_V equal: {(r.q_viable == ref['Q_V']).mean() * 100:.3f} %, "
          f"next bin equal: {(r.q_map == ref['Q_map']).mean() * 100:.3f} %, all three: {same.mean() * 100:.3f} %")
    print(f"S_V equal: {bool((r.s_viable == ref['Q_V'].any(axis=1)).all())}")
    edges = np.concatenate([s_grid])
    for i, j in zip(*np.nonzero(~same)):
        x = r.next_state[i, j, 0]
        d = np.min(np.abs(edges - x)) if np.isfinite(x) else float("nan")
        print(f"  differs: state {i} (s {s_grid[i]:.4f}), angle {j} ({np.degrees(a_grid[j]):.2f} deg): "
              f"fail {r.q_fail[i, j]}/{ref['Q_F'][i, j]}, bin {r.q_map[i, j]}/{ref['Q_map'][i, j]}, "
              f"viable {r.q_viable[i, j]}/{ref['Q_V'][i, j]}, next s {x:.10f}, distance from a bin edge {d:.3e}")
    print(f"time: vibly {t_vibly:.2f} s (one core), hoplab {t_hoplab:.3f} s (all cores); ratio {t_vibly / t_hoplab:.0f}x")


if __name__ == "__main__":
    main()

"""vibly's own kernel code against hoplab's, on vibly's satellite fixture and on hoplab's TD-SLIP map.

1. vibly's closed_satellite11.npz (301 x 241 states x 11 actions, nearest binning): vibly's
   `compute_QV` (Q_on_grid all true), `project_Q2S(np.mean)` and `map_S2Q` (no Q_on_grid), timed,
   against `hoplab.kernel(Q_map, Q_F, s_grid)`: Q_V, S_V, S_M, Q_M compared cell for cell.
2. hoplab's TD-SLIP map (`hoplab.viability`, 20 x 20 apex states x 10 x 10 actions, bins as
   np.digitize numbers them): vibly's `compute_QV` / `project_Q2S` / `map_S2Q` run on hoplab's
   Q_map and Q_F, against hoplab's own Q_V, S_M and Q_M, cell for cell.
3. With --value-iteration: vibly's `control.Q_value_iteration` on the satellite (its test's
   rewards and warm start) against `hoplab.q_value_iteration`, timed.

vibly (github sheim/vibly, MIT) is not part of hoplab: give a checkout with --vibly.

    python bench/vibly_kernel.py --vibly PATH [--value-iteration]
"""

import argparse
import pathlib
import sys
import time

import numpy as np

import hoplab

FIXTURES = pathlib.Path(__file__).resolve().parents[1] / "tests" / "data" / "vibly"


def same(name, a, b):
    n = int(np.sum(a != b))
    print(f"  {name}: {'equal cell for cell' if n == 0 else f'{n} cells differ'} ({a.size} cells)")
    return n == 0


def satellite(vibly):
    d = np.load(FIXTURES / "closed_satellite11.npz")
    grids = {"states": (d["s_grid_0"], d["s_grid_1"]), "actions": (d["a_grid"],)}
    print("1. vibly's closed_satellite11.npz, 301 x 241 x 11 pairs")
    t = time.perf_counter()
    q_v, s_v = vibly.compute_QV(d["Q_map"], grids, Q_V=~d["Q_F"], Q_on_grid=np.ones(d["Q_map"].shape, dtype=bool))
    s_m = vibly.project_Q2S(q_v, grids, proj_opt=np.mean)
    q_m = vibly.map_S2Q(d["Q_map"], s_m, grids["states"], Q_V=q_v)
    t_vibly = time.perf_counter() - t
    t = time.perf_counter()
    k = hoplab.kernel(d["Q_map"], d["Q_F"], grids["states"])
    t_hoplab = time.perf_counter() - t
    ok = all([
        same("Q_V vibly / fixture", q_v, d["Q_V"]),
        same("Q_V hoplab / vibly", k.q_viable, q_v),
        same("S_V hoplab / vibly", k.s_viable, s_v),
        same("S_M hoplab / vibly", k.s_m, s_m),
        same("Q_M hoplab / vibly", k.q_m, q_m),
    ])
    removed = int((~d["Q_F"]).sum() - q_v.sum())
    print(f"  pairs removed by the iteration: {removed}")
    print(f"  vibly {t_vibly:.2f} s, hoplab {t_hoplab:.3f} s: {t_vibly / t_hoplab:.0f}x")
    return ok


def td_slip(vibly):
    z = np.linspace(0.8, 2.0, 20)
    vy = np.linspace(0.5, 3.0, 20)
    theta = np.linspace(0.3, 0.6, 10)
    alpha = np.linspace(0.0, 1.0, 10)
    print("2. hoplab's TD-SLIP map (c = 0.96), z 0.8..2.0 x ydot 0.5..3.0 (20 x 20), theta 0.3..0.6 x alpha 0..1 (10 x 10)")
    r = hoplab.viability("td-slip", z_grid=z, vy_grid=vy, theta_grid=theta, alpha_grid=alpha)
    grids = {"states": (z, vy), "actions": (theta, alpha)}
    t = time.perf_counter()
    q_v, s_v = vibly.compute_QV(r.q_map, grids, Q_V=~r.q_fail)
    s_m = vibly.project_Q2S(q_v, grids, proj_opt=np.mean)
    q_m = vibly.map_S2Q(r.q_map, s_m, grids["states"], Q_V=q_v)
    t_vibly = time.perf_counter() - t
    nonfail = int((~r.q_fail).sum())
    unviable = nonfail - int(q_v.sum())
    print(f"  non-failing pairs {nonfail}, unviable by vibly {unviable} ({100 * unviable / nonfail:.1f} %)")
    ok = all([
        same("Q_V hoplab / vibly", r.q_viable, q_v),
        same("S_V hoplab / vibly", r.s_viable, s_v),
        same("S_M hoplab / vibly", r.s_measure, s_m),
        same("Q_M hoplab / vibly", r.q_measure, q_m),
    ])
    print(f"  vibly's kernel on it {t_vibly:.2f} s")
    return ok and unviable > 0.01 * nonfail


def value_iteration(vibly_root):
    sys.path.insert(0, str(vibly_root))
    import control

    d = np.load(FIXTURES / "closed_satellite11.npz")
    ref = np.load(FIXTURES / "satellite_q_value.npz")
    grids = {"states": (d["s_grid_0"], d["s_grid_1"]), "actions": (d["a_grid"],)}
    on = np.ones(d["Q_map"].shape, dtype=bool)
    radius, reach = float(d["p_radius"]), float(d["p_radio_range"])
    home = lambda s, a: 1.0 if np.allclose(s, [10.0, 0.0]) else 0.0  # noqa: E731
    lost = lambda scale: (lambda s, a: -scale if s[0] >= reach or s[0] <= radius else 0.0)  # noqa: E731
    print("3. vibly's Q_value_iteration on the satellite (gamma 0.6, threshold 1e-6, warm start)")
    t = time.perf_counter()
    warm, r0 = control.Q_value_iteration(d["Q_map"], grids, (home, lost(0.0)), 0.6, Q_on_grid=on,
                                         stopping_threshold=1e-6, max_iter=1000, output_R=True)
    q, r1 = control.Q_value_iteration(d["Q_map"], grids, (home, lost(1.0)), 0.6, Q_on_grid=on,
                                      stopping_threshold=1e-6, max_iter=1000, output_R=True, Q_values=warm)
    t_vibly = time.perf_counter() - t
    t = time.perf_counter()
    hw = hoplab.q_value_iteration(d["Q_map"], grids["states"], r0, 0.6, stopping_threshold=1e-6)
    h = hoplab.q_value_iteration(d["Q_map"], grids["states"], r1, 0.6, q_values=hw.q_value, stopping_threshold=1e-6)
    t_hoplab = time.perf_counter() - t
    err = float(np.abs(h.q_value - q).max())
    print(f"  max |Q hoplab - Q vibly| {err:.1e}, |Q vibly - fixture| {float(np.abs(q - ref['Q_value']).max()):.1e}; sweeps {hw.sweeps} + {h.sweeps}")
    print(f"  vibly {t_vibly:.1f} s, hoplab {t_hoplab:.3f} s: {t_vibly / t_hoplab:.0f}x")
    return err <= 1e-8


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vibly", required=True, help="a checkout of github sheim/vibly")
    ap.add_argument("--value-iteration", action="store_true", help="also time vibly's value iteration (about a minute)")
    a = ap.parse_args()
    sys.path.insert(0, a.vibly)
    import viability as vibly

    ok = satellite(vibly)
    ok = td_slip(vibly) and ok
    if a.value_iteration:
        ok = value_iteration(a.vibly) and ok
    print("all equal" if ok else "DIFFER")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()

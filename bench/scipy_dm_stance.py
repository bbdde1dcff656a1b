#!/usr/bin/env python3
"""SciPy peer baseline for hoplab's Detailed Model stance: one stance of the DM monopod on compliant ground.

Simulates and times, with scipy.integrate.solve_ivp and event functions, ONE stance of the Detailed
Model (DM) monopod of paper 1 (Sect. 4, Fig. 8, Appendix A) on the "stiff" ground of Table 3, SI
units, from touchdown to liftoff, with the stick-slip friction of eq. 23 as phases. Each discrete
switch is an event (`.terminal`, `.direction`) and solve_ivp is restarted from the event state with
the new discrete state (the usual MATLAB/SciPy pattern); dense_output=False.

Model (SI units, y up, ground surface at y = 0)
-----------------------------------------------
  q = [l, gamma, x_ft, y_ft]: leg length, leg angle from the vertical (positive when the foot is
  ahead of the body), foot position. Body at (x_ft - l sin gamma, y_ft + l cos gamma) (eqs. 24-25).
  Table 4: M = 4, m_l = 0.5 (rod, centre at half the leg length), I_l = 0.00325, L = 0.3,
  k = 12000, b_l = 3, b_h = 0.2, g = 9.81; M_a = M + m_l/4, M_b = M + m_l/2, s = sin gamma,
  c = cos gamma, m_t = M + m_l.
  Equations of motion (eq. 26) H(q) qddot + V(q, qdot) = T = [0, tau, F_t, F_g] with (Appendix A)
    H = [[M_a, 0, -M_b s, M_b c], [0, M_a l^2 + I_l, -M_b l c, -M_b l s],
         [-M_b s, -M_b l c, m_t, 0], [M_b c, -M_b l s, 0, m_t]]                       (eq. A.1)
    V = [b_l ldot - k (L - l) + M_b g c - M_a l gammadot^2,
         b_h gammadot - M_b g l s + 2 M_a l ldot gammadot,
         M_b l gammadot^2 s - 2 M_b ldot gammadot c,
         m_t g - M_b l gammadot^2 c - 2 M_b ldot gammadot s]
  (eq. A.2 with ldot in the Coriolis terms, as derived from the Lagrangian; see
  docs/derivations/dm_lagrangian.py). Constant hip torque tau (--tau, -1.3 N m) during the stance.
  State x = [l, gamma, x_ft, y_ft, ldot, gammadot, xdot_ft, ydot_ft, W_g, W_t, W_d, W_a]: the DM
  state, then the work absorbed by the ground's normal force (integral of F_g pdot), by friction
  (-integral of F_t xdot_ft), by the dampers (integral of b_l ldot^2 + b_h gammadot^2), and done by
  the actuator (integral of tau gammadot), as in hoplab's monopod run state.

  The 4x4 and 3x3 solves are done in closed form with the block structure of H: the foot block is
  m_t I and the leg-foot coupling B satisfies B B^T = diag(M_b^2, M_b^2 l^2), so the Schur complement
  of the slip solve is diagonal; the stick solve (xddot_ft = 0) eliminates yddot_ft from a 3x3.

  Ground ("stiff", Table 3): Hunt-Crossley normal force with penetration p = -y_ft, pdot = -ydot_ft,
    F_g = max(0, (k_g + b_g pdot) p^n) for p > 0, else 0;  k_g = 4e5, b_g = 1.5 * 0.2 * k_g, n = 1.5
  (one impact instance, lambda = 1, no permanent deformation: the compression / restitution split
  is not needed). Friction (eq. 23), mu_s = 0.7, mu_c = 0.6, with stick and slip as phases:
    slip(d)   d = sign(xdot_ft) fixed for the phase; F_t = -mu_c F_g d; full 4x4 solve.
              Event: xdot_ft reaches 0 (terminal, direction -d). There xdot_ft is set to 0 exactly
              and the stick force F_t_req is computed (rows 1, 2, 4 of H qddot = T - V with
              xddot_ft = 0 give [lddot, gammaddot, yddot_ft]; F_t_req = H31 lddot + H32 gammaddot
              + H34 yddot_ft + V3). The other tangential forces are F_par = -F_t_req:
              |F_par| <= mu_s F_g -> stick, else slip(sign F_par).
    stick     xdot_ft = 0 and xddot_ft = 0 held, F_t = F_t_req. Event: mu_s F_g - |F_t_req| falls
              through 0 (terminal) -> slip(sign F_par), F_par = -F_t_req.
  The stance ends ("liftoff") when the normal force reaches zero: p falls through 0, or the rate
  factor k_g + b_g pdot falls through 0 (terminal events). It ends as "fell" if the body height
  y_ft + l cos gamma falls through 0.

  Touchdown: foot on the surface, x_ft = y_ft = 0, l = L = 0.3, gamma = 0.1129 (--gamma), the leg
  neither extending nor rotating (ldot = gammadot = 0), so the foot moves with the body:
  xdot_ft = 0.76, ydot_ft = -0.60 (--vx, --vy). F_g = 0 there: the foot starts in slip(+1).

  Energy E = 0.5 qdot^T H qdot + m_t g y_ft + M_b g l c + 0.5 k (L - l)^2, so that
  E_end - E0 = W_a - W_g - W_t - W_d; energy_balance_error =
  |(E_end - E0) - (W_a - W_g - W_t - W_d)| / (|W_a| + |W_g| + |W_t| + |W_d|).

Restarts and events at t0: solve_ivp's event test is "up: g <= 0 <= g_new", "down: g >= 0 >= g_new",
so an event whose value is exactly 0 at t0 of a fresh call is reported at t0 only if it then moves in
its direction. At touchdown p = 0 exactly and rises (pdot = 0.6 > 0), so "p falling" is not reported.
After a switch into slip(d) xdot_ft = 0 exactly and moves towards d, away from the slip event's
direction -d; after a switch into stick the static margin is >= 0 and the event looks for it falling.
Zero-length segments are counted; more than a few in a row are treated as chattering (an error).

Outputs: outcome, liftoff time (from touchdown) and state, the stick/slip switches (count, times,
kinds), the slip time from touchdown to the first stick and the total slip time, the body liftoff
velocity, the work integrals and the energy-balance error; a tight reference run (--ref-method,
default DOP853, at rtol 1e-12, atol 1e-14) and the max abs difference of the timed run's liftoff
state and time from it; the solver work per run (solve_ivp calls, RHS evaluations) and the best and
mean wall time per run (runs repeated for about --seconds). One JSON object on stdout.

  python3 bench/scipy_dm_stance.py --method Radau --rtol 1e-8 --atol 1e-10 --seconds 2
  python3 bench/scipy_dm_stance.py --method LSODA --rtol 1e-8 --atol 1e-10 --seconds 2
"""

import argparse
import json
import math
import platform
import time

import numpy as np
import scipy
from scipy.integrate import solve_ivp

T_MAX = 2.0            # no end of stance within this time after touchdown -> error
MAX_ZERO_SEGMENTS = 8  # consecutive terminal events at t0 of a call before we call it chattering
MAX_SWITCHES = 10_000  # stick/slip switches in one stance before we call it chattering
STATE_NAMES = ("l", "gamma", "x_ft", "y_ft", "ldot", "gammadot", "xdot_ft", "ydot_ft")


def params(tau=-1.3):
    """Paper 1, Table 4 (robot) and Table 3 "stiff" (ground)."""
    M, m_l = 4.0, 0.5
    k_g = 4e5
    return dict(M=M, m_l=m_l, I_l=0.00325, L=0.3, k=12000.0, b_l=3.0, b_h=0.2, g=9.81,
                Ma=M + m_l / 4.0, Mb=M + m_l / 2.0, mt=M + m_l, tau=tau,
                k_g=k_g, b_g=1.5 * 0.2 * k_g, n=1.5, mu_s=0.7, mu_c=0.6)


def mass_matrix(P, x):
    """Eq. A.1 (used for the energy only; the RHS uses the closed-form solves below)."""
    l, s, c = x[0], math.sin(x[1]), math.cos(x[1])
    Ma, Mb, mt, I_l = P["Ma"], P["Mb"], P["mt"], P["I_l"]
    return np.array([[Ma, 0.0, -Mb * s, Mb * c],
                     [0.0, Ma * l * l + I_l, -Mb * l * c, -Mb * l * s],
                     [-Mb * s, -Mb * l * c, mt, 0.0],
                     [Mb * c, -Mb * l * s, 0.0, mt]])


def energy(P, x):
    qd = np.asarray(x[4:8], dtype=float)
    l, c = x[0], math.cos(x[1])
    return (0.5 * qd @ mass_matrix(P, x) @ qd + P["mt"] * P["g"] * x[3] + P["Mb"] * P["g"] * l * c
            + 0.5 * P["k"] * (P["L"] - l) ** 2)


def body(x):
    """Body position and velocity (eqs. 24-25)."""
    l, gm, xf, yf, ld, gd, xd, yd = (float(v) for v in x[:8])
    s, c = math.sin(gm), math.cos(gm)
    return [xf - l * s, yf + l * c, xd - ld * s - l * gd * c, yd + ld * c - l * gd * s]


def make_dynamics(P):
    """Closures: normal force, slip and stick accelerations (paper 1 eq. 26 / Appendix A, eq. 23)."""
    Ma, Mb, mt, I_l = P["Ma"], P["Mb"], P["mt"], P["I_l"]
    L, k, b_l, b_h, g, tau = P["L"], P["k"], P["b_l"], P["b_h"], P["g"], P["tau"]
    k_g, b_g, n, mu_c = P["k_g"], P["b_g"], P["n"], P["mu_c"]
    D0 = Ma - Mb * Mb / mt  # Schur complement of the foot block m_t I: diag(D0, D0 l^2 + I_l)

    def normal_force(yf, yd):
        """Hunt-Crossley, p = -y_ft (never adhesive)."""
        p = -yf
        if p <= 0.0:
            return 0.0
        F = (k_g - b_g * yd) * p ** n
        return F if F > 0.0 else 0.0

    def bias(l, s, c, ld, gd):
        """V(q, qdot) of Appendix A (eq. A.2 with ldot in the Coriolis terms)."""
        return (b_l * ld - k * (L - l) + Mb * g * c - Ma * l * gd * gd,
                b_h * gd - Mb * g * l * s + 2.0 * Ma * l * ld * gd,
                Mb * l * gd * gd * s - 2.0 * Mb * ld * gd * c,
                mt * g - Mb * l * gd * gd * c - 2.0 * Mb * ld * gd * s)

    def accel_slip(l, s, c, ld, gd, F_t, F_g):
        """qddot from the full H qddot = T - V (eq. 26), T = [0, tau, F_t, F_g]."""
        V0, V1, V2, V3 = bias(l, s, c, ld, gd)
        r0, r1, r2, r3 = -V0, tau - V1, F_t - V2, F_g - V3
        # (A - B B^T / m_t) a = r_a - B r_f / m_t with B B^T = diag(Mb^2, Mb^2 l^2).
        a0 = (r0 - Mb * (c * r3 - s * r2) / mt) / D0
        a1 = (r1 + Mb * l * (c * r2 + s * r3) / mt) / (D0 * l * l + I_l)
        # Foot rows: m_t qf = r_f - B^T a.
        xdd = (r2 + Mb * (s * a0 + l * c * a1)) / mt
        ydd = (r3 - Mb * (c * a0 - l * s * a1)) / mt
        return a0, a1, xdd, ydd

    def accel_stick(l, s, c, ld, gd, F_g):
        """Rows 1, 2, 4 of H qddot = T - V with xddot_ft = 0 -> (lddot, gammaddot, yddot_ft), and the
        tangential force the ground must supply, F_t_req = H31 lddot + H32 gammaddot + H34 yddot + V3."""
        V0, V1, V2, V3 = bias(l, s, c, ld, gd)
        r0, r1, r3 = -V0, tau - V1, F_g - V3
        J = Ma * l * l + I_l
        # a0 = (r0 - Mb c a3) / Ma, a1 = (r1 + Mb l s a3) / J, substituted into row 4.
        a3 = (r3 - Mb * c * r0 / Ma + Mb * l * s * r1 / J) / (
            mt - Mb * Mb * c * c / Ma - Mb * Mb * l * l * s * s / J)
        a0 = (r0 - Mb * c * a3) / Ma
        a1 = (r1 + Mb * l * s * a3) / J
        F_req = -Mb * s * a0 - Mb * l * c * a1 + V2  # H34 = 0
        return a0, a1, a3, F_req

    def stick_force(x):
        l, gm, ld, gd = float(x[0]), float(x[1]), float(x[4]), float(x[5])
        F_g = normal_force(float(x[3]), float(x[7]))
        return accel_stick(l, math.sin(gm), math.cos(gm), ld, gd, F_g)[3], F_g

    def make_rhs(phase):
        """phase = +1 / -1: slip in that direction; 0: stick."""
        if phase == 0:
            def rhs(t, x):
                l, gm, xf, yf, ld, gd, xd, yd = x[:8].tolist()  # Python floats: fast scalar math
                s, c = math.sin(gm), math.cos(gm)
                F_g = normal_force(yf, yd)
                a0, a1, a3, F_t = accel_stick(l, s, c, ld, gd, F_g)
                # xdot_ft = 0 is held: x_ft' = 0, xdot_ft' = 0; friction does no work.
                return [ld, gd, 0.0, yd, a0, a1, 0.0, a3,
                        -F_g * yd, 0.0, b_l * ld * ld + b_h * gd * gd, tau * gd]
        else:
            d = float(phase)

            def rhs(t, x):
                l, gm, xf, yf, ld, gd, xd, yd = x[:8].tolist()
                s, c = math.sin(gm), math.cos(gm)
                F_g = normal_force(yf, yd)
                F_t = -mu_c * F_g * d  # eq. 23, slip
                a0, a1, a2, a3 = accel_slip(l, s, c, ld, gd, F_t, F_g)
                return [ld, gd, xd, yd, a0, a1, a2, a3,
                        -F_g * yd, -F_t * xd, b_l * ld * ld + b_h * gd * gd, tau * gd]
        return rhs

    return dict(normal_force=normal_force, stick_force=stick_force, make_rhs=make_rhs,
                accel_slip=accel_slip, accel_stick=accel_stick, bias=bias)


def event(fun, kind, terminal, direction):
    fun.kind, fun.terminal, fun.direction = kind, terminal, direction
    return fun


def phase_name(ph):
    return "stick" if ph == 0 else ("slip+" if ph > 0 else "slip-")


def initial_state(P, gamma, vx, vy):
    """Touchdown: foot at (0, 0) with the body's velocity, leg at rest length, not extending or rotating."""
    return np.array([P["L"], gamma, 0.0, 0.0, 0.0, 0.0, vx, vy, 0.0, 0.0, 0.0, 0.0])


def simulate(P, D, x0, method, rtol, atol):
    """One stance from touchdown (t = 0). Returns the outcome dict."""
    k_g, b_g, mu_s = P["k_g"], P["b_g"], P["mu_s"]
    normal_force, stick_force, make_rhs = D["normal_force"], D["stick_force"], D["make_rhs"]

    x = x0.copy()
    t = 0.0
    E0 = energy(P, x)
    ph = 1 if x[6] > 0.0 else -1  # F_g = 0 at touchdown: the foot slips with its velocity
    calls = nfev = zero_segments = zero_run = 0
    switches = []  # (t, from, to)
    t_first_stick = None
    slip_time = 0.0
    outcome = None

    # Stance-end and fall events (the same in every phase).
    ev_p = event(lambda t, x: -x[3], "force_zero", True, -1)                 # p falls through 0
    ev_rate = event(lambda t, x: k_g - b_g * x[7], "force_zero", True, -1)   # k_g + b_g pdot falls through 0
    ev_fall = event(lambda t, x: x[3] + x[0] * math.cos(x[1]), "fell", True, -1)

    def stick_margin(t, x):
        F_req, F_g = stick_force(x)
        return mu_s * F_g - abs(F_req)

    ev_stick_end = event(stick_margin, "stick_end", True, -1)
    ev_slip_end = {d: event(lambda t, x: x[6], "slip_end", True, -d) for d in (1, -1)}

    while True:
        evs = [ev_p, ev_rate, ev_fall, ev_stick_end if ph == 0 else ev_slip_end[ph]]
        sol = solve_ivp(make_rhs(ph), (t, T_MAX), x, method=method, rtol=rtol, atol=atol, events=evs,
                        dense_output=False)
        calls += 1
        nfev += sol.nfev
        if sol.status < 0:
            raise RuntimeError(f"solve_ivp failed at t = {t}: {sol.message}")
        if sol.status == 0:
            raise RuntimeError(f"no end of stance within {T_MAX} s")
        t_new, x = float(sol.t[-1]), sol.y[:, -1].copy()
        zero_run = zero_run + 1 if t_new == t else 0
        zero_segments += t_new == t
        if zero_run > MAX_ZERO_SEGMENTS:
            raise RuntimeError(f"{zero_run} terminal events in a row at t = {t} (chattering)")
        if ph != 0:
            slip_time += t_new - t
        t = t_new
        kind = next(ev.kind for ev, te in zip(evs, sol.t_events) if ev.terminal and te.size)

        if kind in ("force_zero", "fell"):
            outcome = "liftoff" if kind == "force_zero" else "fell"
            break
        if len(switches) >= MAX_SWITCHES:
            raise RuntimeError(f"more than {MAX_SWITCHES} stick/slip switches (chattering)")
        x[6] = 0.0  # both switches happen at xdot_ft = 0 (slip end located there; stick holds it)
        F_req, F_g = stick_force(x)
        F_par = -F_req
        if kind == "slip_end":  # eq. 23: stick inside the static cone, else slip along F_par
            new = 0 if abs(F_par) <= mu_s * F_g else (1 if F_par > 0.0 else -1)
        else:  # stick_end
            new = 1 if F_par > 0.0 else -1
        switches.append((t, phase_name(ph), phase_name(new)))
        if new == 0 and t_first_stick is None:
            t_first_stick = t
        ph = new

    W_g, W_t, W_d, W_a = (float(v) for v in x[8:12])
    E_end = energy(P, x)
    denom = abs(W_a) + abs(W_g) + abs(W_t) + abs(W_d)
    b = body(x)
    return {
        "outcome": outcome,
        "t_liftoff": t,
        "liftoff_state": [float(v) for v in x[:8]],
        "final_phase": phase_name(ph),
        "switches": len(switches),
        "switch_times": [s[0] for s in switches],
        "switch_kinds": [f"{s[1]}->{s[2]}" for s in switches],
        "slip_time_to_first_stick": t_first_stick,
        "slip_time_total": slip_time,
        "body_liftoff_position": b[:2],
        "body_liftoff_velocity": b[2:],
        "normal_force_at_end": normal_force(float(x[3]), float(x[7])),
        "W_g": W_g, "W_t": W_t, "W_d": W_d, "W_a": W_a,
        "E0": E0, "E_end": E_end,
        "energy_balance_error": abs((E_end - E0) - (W_a - W_g - W_t - W_d)) / denom if denom > 0 else 0.0,
        "solve_ivp_calls": calls, "nfev": nfev, "zero_length_segments": zero_segments,
    }


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--method", choices=("Radau", "LSODA", "BDF", "DOP853", "RK45"), default="Radau")
    p.add_argument("--rtol", type=float, default=1e-8)
    p.add_argument("--atol", type=float, default=1e-10)
    p.add_argument("--seconds", type=float, default=3.0, help="approximate wall time to spend timing")
    p.add_argument("--tau", type=float, default=-1.3, help="constant hip torque in stance [N m]")
    p.add_argument("--gamma", type=float, default=0.1129, help="touchdown leg angle [rad]")
    p.add_argument("--vx", type=float, default=0.76, help="body (= foot) touchdown velocity x [m/s]")
    p.add_argument("--vy", type=float, default=-0.60, help="body (= foot) touchdown velocity y [m/s]")
    p.add_argument("--ref-method", choices=("DOP853", "Radau"), default="DOP853")
    p.add_argument("--ref-rtol", type=float, default=1e-12)
    p.add_argument("--ref-atol", type=float, default=1e-14)
    a = p.parse_args()
    if a.vy >= 0.0 or a.vx == 0.0:
        p.error("--vy must be < 0 (the foot moves into the ground) and --vx nonzero (slip at touchdown)")

    P = params(a.tau)
    D = make_dynamics(P)
    x0 = initial_state(P, a.gamma, a.vx, a.vy)

    ref = simulate(P, D, x0, a.ref_method, a.ref_rtol, a.ref_atol)

    # Timed loop: whole runs until about --seconds have elapsed (at least one run).
    runs, walls = 0, []
    t0 = time.perf_counter()
    while True:
        r0 = time.perf_counter()
        res = simulate(P, D, x0, a.method, a.rtol, a.atol)
        now = time.perf_counter()
        walls.append(now - r0)
        runs += 1
        if now - t0 >= a.seconds:
            break

    out = {"model": "dm-stance", "ground": "stiff", "method": a.method, "rtol": a.rtol, "atol": a.atol,
           "tau": a.tau, "touchdown": {"gamma": a.gamma, "vx": a.vx, "vy": a.vy},
           "state_names": list(STATE_NAMES)}
    out.update(res)
    out["reference"] = {"method": a.ref_method, "rtol": a.ref_rtol, "atol": a.ref_atol,
                        "outcome": ref["outcome"], "t_liftoff": ref["t_liftoff"],
                        "liftoff_state": ref["liftoff_state"], "switches": ref["switches"],
                        "switch_times": ref["switch_times"],
                        "slip_time_to_first_stick": ref["slip_time_to_first_stick"],
                        "energy_balance_error": ref["energy_balance_error"], "nfev": ref["nfev"]}
    out["ref_max_abs_diff_state"] = max(abs(u - v) for u, v in zip(res["liftoff_state"], ref["liftoff_state"]))
    out["ref_abs_diff_t_liftoff"] = abs(res["t_liftoff"] - ref["t_liftoff"])
    out["ref_same_switches"] = res["switch_kinds"] == ref["switch_kinds"]
    out.update({"wall_s_per_run": sum(walls) / runs, "wall_s_best": min(walls), "runs": runs})
    out.update({"python": platform.python_version(), "scipy": scipy.__version__, "numpy": np.__version__})
    print(json.dumps(out))


if __name__ == "__main__":
    main()

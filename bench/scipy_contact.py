#!/usr/bin/env python3
"""SciPy peer baseline for hoplab's stiff-contact runs: a two-body system on viscoplastic ground.

Simulates and times, with scipy.integrate.solve_ivp and event functions, one of two SI-unit cases of
paper 1, Sect. 3 (the falling two-body system of Figs. 5-6 on the viscoplastic ground of eqs. 18-22,
impact instances as in Table 1). Each discrete switch is an event (`.terminal`, `.direction`) and
solve_ivp is restarted from the event state with the new discrete state, the usual MATLAB/SciPy
pattern; dense_output=False.

Model (SI units, y up, ground surface at y = 0)
-----------------------------------------------
  Upper mass m_u = 4 kg, lower mass (foot) m_l = 0.1 kg, leg spring k = 12000 N/m of rest length
  L = 0.30 m, leg damper B = 3 N s/m (--damping), g = 9.81 m/s^2, drop height h = 0.01 m.
  State x = [y_u, v_u, p, pdot, W_g, W_d, W_a]: upper height and velocity, foot penetration
  p = -y_foot (positive into the ground) and its rate, the work absorbed by the ground and by the
  damper, and the actuator's work. Leg length l = y_u + p, extension rate ld = v_u + pdot, leg force
  (pushing the masses apart) f = k (L - l) - B ld + F_a with the actuator thrust F_a (0 in the drop).
    y_u' = v_u    v_u' = f / m_u - g    p' = pdot    pdot' = (f - F) / m_l + g
    W_g' = F pdot    W_d' = B ld^2    W_a' = F_a ld
  Energy E = m_u v_u^2 / 2 + m_l pdot^2 / 2 + m_u g y_u - m_l g p + k (l - L)^2 / 2, so that
  E_end - E0 = W_a - W_g - W_d.

  Ground (eqs. 17-22): k_g = 1e6 N/m^n, b_g = 1.5 c_a k_g with c_a = 0.2 (3e5), n = 1.5. In an
  impact instance with stiffness factor lam and reference (free) level y_ref, with s = p - y_ref:
    F = max(0, (lam k_g + b_g pdot) s^n) if s > 0, else 0          (eq. 18, never adhesive)
  lambda law eq. 20: lambda_r(i) = 1 + a (1 - exp(-i beta)), a = 0.5, beta = 1;
  eq. 19: lambda_c(1) = 1, lambda_c(i) = lambda_r(i - 1) for i >= 2.

  Impact instances at one ground spot (Table 1). The spot remembers (y_e, impacts), initially (0, 0).
    strike       p - y_e rises through 0 (foot in the air): instance i = impacts + 1, compression with
                 lam = lambda_c(i), y_ref = y_e.
    compression  ends when pdot falls through 0 at the deepest point y_cmax = p (eq. 21):
                 restitution with lam_r = lambda_r(i) and the new free level (eq. 22, force continuity)
                 y_ref' = y_cmax (1 - q) + y_ref q, q = (lam_c / lam_r)^(1/n); max_depth = max(., y_cmax).
    restitution  (a) pdot rises through 0 with the force on: recompression, i += 1,
                 lam = lambda_c(i) (= lambda_r(i - 1)), y_ref unchanged, back to compression;
                 (b) force zero: s falls through 0, or the rate factor lam k_g + b_g pdot falls through
                 0: the contact ends and the spot becomes (y_e, impacts) = (y_ref, i).
    air          F = 0 until the next strike on the same spot (its memory carries over).

  --case two-body (paper 1, Figs. 5-6): release from rest with the foot h above the ground and the
  spring at rest; free fall in closed form to the first contact, t_fall = sqrt(2 h / g), both masses
  at speed v = g t_fall downwards (v_u = -v, pdot = +v), y_u = L, p = 0. Then the instance logic.
  When the force reaches zero: if the centre-of-mass velocity (m_u v_u - m_l pdot) / (m_u + m_l) > 0
  the stance is over (stop), otherwise it is a rebound: the foot flies (F = 0) and strikes again.
  Outputs recompressions, rebounds, residual_depth (final y_e), max_depth, max_force, energy_lost
  (W_g), damper_loss (W_d), energy_balance_error = |(E0 - E_end) - (W_g + W_d)| / (W_g + W_d) and
  impact_duration (first contact to the end of the stance).

  --case hopper (a --duration = 10 s vertical hopping run): the same start; runs until t = duration,
  hopping on the same spot. Thrust F_a = F_t (--thrust, 60 N) while the thrust state is On, else 0.
  Per contact: at every strike the state is Armed; ld rising through 0 while Armed (the leg starts to
  extend after its deepest compression) -> On, with l_off = l + stroke (--stroke, 0.01 m);
  l - l_off rising through 0 while On -> Done; the contact ending (force zero) -> Done. Each hop
  thus gets at most F_t * stroke of actuator work, and the hopping settles on a steady apex. Every force-zero end of contact goes to the air phase; it counts as a
  rebound if the centre-of-mass velocity is <= 0 there, else as a liftoff. In the air, apexes are
  v_u falling through 0 (non-terminal event); hops = apex count.
  energy_balance_error = |(E_end - E0) - (W_a - W_g - W_d)| / (W_a + W_g + W_d).

  E0 is the energy at release (free fall conserves it). max_force is the largest F over the
  contacts: at the solver's steps, at every segment boundary and at the roots of dF/dt (falling
  through 0, a non-terminal event: the force peaks), with
    dF/dt = b_g pddot s^n + (lam k_g + b_g pdot) n s^(n-1) pdot.

Restarts and events at t0: solve_ivp's event test is "up: g <= 0 <= g_new", "down: g >= 0 >= g_new",
so an event whose value is exactly 0 at t0 of a fresh call IS reported at t0 if it then moves in its
direction, and is not if it moves against it (checked with SciPy 1.17 for all methods). Every switch
above hands over to events that are either nonzero at t0 or the same function with the opposite
direction, moving away (pdot falling -> pdot rising, s falling -> strike rising), so no nudge is
needed. The one exact zero is the hopper's first strike: ld = v_u + pdot = 0 exactly there, and it
falls (ld' = -F / m_l), so "ld rising" is correctly not reported at t0. A terminal event that SciPy reports at t0 anyway is a genuine crossing at the switch instant
and is processed like any other; such zero-length segments are counted and more than a few in a row
are treated as chattering (an error).

Prints one JSON object on stdout: the outcome of the last timed run, the solver work (solve_ivp
calls, RHS evaluations) and the mean wall time per run (runs repeated for about --seconds).

  python3 bench/scipy_contact.py --case two-body --method Radau --rtol 1e-8 --atol 1e-10 --seconds 3
  python3 bench/scipy_contact.py --case hopper --method LSODA --rtol 1e-8 --atol 1e-10 --seconds 3
"""

import argparse
import json
import math
import platform
import time

import numpy as np
import scipy
from scipy.integrate import solve_ivp

T_MAX_DROP = 10.0      # two-body: no end of stance within this time after the release -> error
MAX_ZERO_SEGMENTS = 8  # consecutive terminal events at t0 of a call before we call it chattering
MAX_INSTANCES = 10_000  # impact instances in one contact before we call it chattering


def params(damping=3.0, thrust=60.0, stroke=0.01):
    """Paper 1 defaults (Sect. 3, Figs. 5-6)."""
    k_g = 1e6
    return dict(m_u=4.0, m_l=0.1, k=12000.0, L=0.30, B=damping, g=9.81, h=0.01,
                k_g=k_g, b_g=1.5 * 0.2 * k_g, n=1.5, a=0.5, beta=1.0, F_t=thrust, stroke=stroke)


def lambda_r(P, i):
    """Eq. 20: lambda_r of instance i >= 1."""
    return 1.0 + P["a"] * (1.0 - math.exp(-i * P["beta"]))


def lambda_c(P, i):
    """Eq. 19: lambda_c of instance i >= 1."""
    return 1.0 if i == 1 else lambda_r(P, i - 1)


def energy(P, x):
    yu, vu, p, pd = x[0], x[1], x[2], x[3]
    l = yu + p
    return (0.5 * P["m_u"] * vu * vu + 0.5 * P["m_l"] * pd * pd + P["m_u"] * P["g"] * yu
            - P["m_l"] * P["g"] * p + 0.5 * P["k"] * (l - P["L"]) ** 2)


def com_velocity(P, x):
    return (P["m_u"] * x[1] - P["m_l"] * x[3]) / (P["m_u"] + P["m_l"])


def make_phase(P, contact, inst, F_a):
    """The RHS, the force and dF/dt of one phase: contact (inst = (i, lam, y_ref, restitution)) or air."""
    m_u, m_l, k, L, B, g = P["m_u"], P["m_l"], P["k"], P["L"], P["B"], P["g"]
    k_g, b_g, n = P["k_g"], P["b_g"], P["n"]
    lam, y_ref = (inst[1], inst[2]) if contact else (0.0, 0.0)
    kl = lam * k_g

    def force(p, pd):
        if not contact:
            return 0.0
        s = p - y_ref
        if s <= 0.0:
            return 0.0
        F = (kl + b_g * pd) * s ** n
        return F if F > 0.0 else 0.0

    def rhs(t, x):
        yu, vu, p, pd = x[:4].tolist()  # Python floats: much faster scalar math than numpy scalars
        ld = vu + pd
        f = k * (L - yu - p) - B * ld + F_a
        F = force(p, pd)
        return [vu, f / m_u - g, pd, (f - F) / m_l + g, F * pd, B * ld * ld, F_a * ld]

    def dforce(t, x):
        p, pd = float(x[2]), float(x[3])
        s = p - y_ref
        if s <= 0.0:
            return 0.0
        yu, vu = float(x[0]), float(x[1])
        ld = vu + pd
        f = k * (L - yu - p) - B * ld + F_a
        rate = kl + b_g * pd
        pdd = (f - force(p, pd)) / m_l + g
        return b_g * pdd * s ** n + rate * n * s ** (n - 1.0) * pd

    return rhs, force, dforce


def event(fun, kind, terminal, direction):
    fun.kind, fun.terminal, fun.direction = kind, terminal, direction
    return fun


def simulate(P, case, method, rtol, atol, duration=10.0):
    """One run of `case` ("two-body" or "hopper"). Returns the outcome dict."""
    hopper = case == "hopper"
    L, g, h = P["L"], P["g"], P["h"]
    k_g, b_g = P["k_g"], P["b_g"]

    x_release = np.array([h + L, 0.0, -h, 0.0, 0.0, 0.0, 0.0])
    E0 = energy(P, x_release)
    # Free fall to the first contact in closed form (the spring stays at rest).
    t_fall = math.sqrt(2.0 * h / g)
    v = g * t_fall
    x = np.array([L, -v, 0.0, v, 0.0, 0.0, 0.0])
    t = t_contact = t_fall
    t_end = duration if hopper else t_fall + T_MAX_DROP

    spot_ye, spot_impacts = 0.0, 0
    # Discrete state: contact flag, instance (i, lam, y_ref, restitution), thrust state.
    contact = True
    inst = (spot_impacts + 1, lambda_c(P, spot_impacts + 1), spot_ye, False)
    thrust = "armed" if hopper else "done"
    l_off = math.inf
    c = dict(recompressions=0, rebounds=0, liftoffs=0, contacts=1, calls=0, nfev=0, zero_segments=0)
    max_depth = max_force = 0.0
    apexes = []
    zero_run = 0
    stance_over = False

    while True:
        F_a = P["F_t"] if thrust == "on" else 0.0
        rhs, force, dforce = make_phase(P, contact, inst, F_a)
        evs = []
        if contact:
            i, lam, y_ref, rest = inst
            if i > MAX_INSTANCES:
                raise RuntimeError(f"more than {MAX_INSTANCES} impact instances in one contact (chattering)")
            if rest:
                evs.append(event(lambda t, x: x[3], "recompression", True, +1))
                evs.append(event(lambda t, x, y=y_ref: x[2] - y, "force_zero", True, -1))
                evs.append(event(lambda t, x, r=lam * k_g: r + b_g * x[3], "force_zero", True, -1))
            else:
                evs.append(event(lambda t, x: x[3], "restitution", True, -1))
            evs.append(event(dforce, "force_peak", False, -1))
            if thrust == "armed":
                evs.append(event(lambda t, x: x[1] + x[3], "thrust_on", True, +1))
            elif thrust == "on":
                evs.append(event(lambda t, x, lo=l_off: x[0] + x[2] - lo, "thrust_done", True, +1))
            # The force at the segment's start (a thrust switch can put the peak on a boundary).
            max_force = max(max_force, force(float(x[2]), float(x[3])))
        else:
            evs.append(event(lambda t, x, y=spot_ye: x[2] - y, "strike", True, +1))
            if hopper:
                evs.append(event(lambda t, x: x[1], "apex", False, -1))

        sol = solve_ivp(rhs, (t, t_end), x, method=method, rtol=rtol, atol=atol, events=evs,
                        dense_output=False)
        c["calls"] += 1
        c["nfev"] += sol.nfev
        if sol.status < 0:
            raise RuntimeError(f"solve_ivp failed at t = {t}: {sol.message}")

        # Non-terminal events and the force at the steps.
        for ev, te, ye in zip(evs, sol.t_events, sol.y_events):
            if ev.kind == "force_peak":
                for y in ye:
                    max_force = max(max_force, force(float(y[2]), float(y[3])))
            elif ev.kind == "apex":
                apexes.extend(float(y[0]) for y in ye)
        if contact:
            i, lam, y_ref, rest = inst
            s = sol.y[2] - y_ref
            Fs = np.where(s > 0.0, (lam * k_g + b_g * sol.y[3]) * np.maximum(s, 0.0) ** P["n"], 0.0)
            max_force = max(max_force, float(Fs.max()))

        t_new, x = float(sol.t[-1]), sol.y[:, -1].copy()
        if sol.status == 0:  # reached t_end
            if hopper:
                t = t_new
                break
            raise RuntimeError(f"no end of stance within {T_MAX_DROP} s")
        zero_run = zero_run + 1 if t_new == t else 0
        c["zero_segments"] += t_new == t
        if zero_run > MAX_ZERO_SEGMENTS:
            raise RuntimeError(f"{zero_run} terminal events in a row at t = {t} (chattering)")
        t = t_new
        # The terminal event that stopped the call (SciPy records only the first one in time).
        kind = next(ev.kind for ev, te in zip(evs, sol.t_events) if ev.terminal and te.size)

        if kind == "strike":
            contact = True
            inst = (spot_impacts + 1, lambda_c(P, spot_impacts + 1), spot_ye, False)
            c["contacts"] += 1
            if hopper:
                thrust = "armed"
        elif kind == "restitution":  # eqs. 21-22
            i, lam_c_i, y_ref, _ = inst
            y_cmax = float(x[2])
            lam_r_i = lambda_r(P, i)
            q = (lam_c_i / lam_r_i) ** (1.0 / P["n"])
            inst = (i, lam_r_i, y_cmax * (1.0 - q) + y_ref * q, True)
            max_depth = max(max_depth, y_cmax)
        elif kind == "recompression":
            i, _, y_ref, _ = inst
            inst = (i + 1, lambda_c(P, i + 1), y_ref, False)
            c["recompressions"] += 1
        elif kind == "thrust_on":
            thrust = "on"
            l_off = x[0] + x[2] + P["stroke"]
        elif kind == "thrust_done":
            thrust = "done"
        elif kind == "force_zero":
            i, _, y_ref, _ = inst
            spot_ye, spot_impacts = y_ref, i
            contact = False
            up = com_velocity(P, x) > 0.0
            if hopper:
                thrust = "done"
                c["liftoffs" if up else "rebounds"] += 1
            elif up:
                stance_over = True
                break
            else:
                c["rebounds"] += 1

    W_g, W_d, W_a = float(x[4]), float(x[5]), float(x[6])
    E_end = energy(P, x)
    out = {"recompressions": c["recompressions"], "rebounds": c["rebounds"]}
    if hopper:
        last = apexes[-5:]
        out.update({
            "hops": len(apexes), "liftoffs": c["liftoffs"], "contacts": c["contacts"],
            "crater_depth": spot_ye, "impacts": spot_impacts, "max_depth": max_depth,
            "last_apex_heights": last, "mean_last_apex_height": sum(last) / len(last) if last else None,
            "max_force": max_force, "W_g": W_g, "W_d": W_d, "W_a": W_a,
            "energy_balance_error": abs((E_end - E0) - (W_a - W_g - W_d)) / (W_a + W_g + W_d),
            "t_end": t,
        })
    else:
        assert stance_over
        out.update({
            "residual_depth": spot_ye, "impacts": spot_impacts, "max_depth": max_depth,
            "max_force": max_force, "energy_lost": W_g, "damper_loss": W_d,
            "energy_balance_error": abs((E0 - E_end) - (W_g + W_d)) / (W_g + W_d),
            "impact_duration": t - t_contact,
        })
    out.update({"solve_ivp_calls": c["calls"], "nfev": c["nfev"], "zero_length_segments": c["zero_segments"]})
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--case", choices=("two-body", "hopper"), default="two-body")
    p.add_argument("--method", choices=("Radau", "LSODA", "BDF", "DOP853", "RK45"), default="Radau")
    p.add_argument("--rtol", type=float, default=1e-8)
    p.add_argument("--atol", type=float, default=1e-10)
    p.add_argument("--seconds", type=float, default=3.0, help="approximate wall time to spend timing")
    p.add_argument("--damping", type=float, default=3.0, help="leg damping B [N s/m]")
    p.add_argument("--thrust", type=float, default=60.0, help="hopper: actuator thrust F_t [N]")
    p.add_argument("--duration", type=float, default=10.0, help="hopper: simulated time [s]")
    p.add_argument("--stroke", type=float, default=0.01, help="hopper: leg extension under thrust [m]")
    a = p.parse_args()
    if a.damping < 0.0 or a.thrust < 0.0 or a.duration <= 0.0:
        p.error("--damping and --thrust must be >= 0 and --duration > 0")

    P = params(a.damping, a.thrust, a.stroke)

    # Timed loop: whole runs until about --seconds have elapsed (at least one run).
    runs, walls = 0, []
    t0 = time.perf_counter()
    while True:
        r0 = time.perf_counter()
        res = simulate(P, a.case, a.method, a.rtol, a.atol, a.duration)
        now = time.perf_counter()
        walls.append(now - r0)
        runs += 1
        if now - t0 >= a.seconds:
            break
    wall = sum(walls) / runs

    out = {"case": a.case, "method": a.method, "rtol": a.rtol, "atol": a.atol, "damping": a.damping}
    if a.case == "hopper":
        out.update({"thrust": a.thrust, "duration": a.duration})
    out.update(res)
    out.update({"wall_s_per_run": wall, "wall_s_best": min(walls), "runs": runs})
    if a.case == "hopper":
        out["real_time_factor"] = a.duration / wall
    out.update({"python": platform.python_version(), "scipy": scipy.__version__, "numpy": np.__version__})
    print(json.dumps(out))


if __name__ == "__main__":
    main()

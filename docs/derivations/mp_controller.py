#!/usr/bin/env python3
"""MultiPart (MP) controller of paper 1 (Vasilopoulos et al. 2018), Sect. 2(b), eqs. 10-15:
derivation checks of f (touchdown angle, eq. 14) and g (stance torque, eq. 15) for the Simple Model.

Derivation and final formulas: docs/derivations/mp-controller.md.

The script
  1. checks symbolically (SymPy) that eq. 38 with B.1-B.6 solves eq. 11 (eq. 34 with k' = k,
     b' = b, M' = m_b) with the initial conditions 35-36, that ydot(dt) has the delta form of
     B.12-B.15, that eps1..eps6 (B.16-B.21) are the first-order Taylor expansions of the two square
     roots in cos(gamma), and that the linearised eq. 41 is exactly rho1 cos(g) + rho2 sin(g) = r;
  2. checks the closed forms numerically against scipy.integrate.solve_ivp of the linear ODE;
  3. solves the touchdown angle: exact eq. 41 (root finding) against the closed form, and shows
     which branch / sign of eq. 42 is the right one;
  4. checks the stance torque formula (linearised eq. 1 integrated over the stance) against
     solve_ivp of the linearised horizontal equation;
  5. compares with the full nonlinear SM (eqs. 1-4): one stride, and a closed loop of strides,
     for m_b = 4 kg, L = 0.30 m, k = 12000 N/m, b = 3 N s/m, g = 9.81, h_des = 0.35, xdot_des = 1.

Exit status non-zero if a check fails.  Run:  python3 docs/derivations/mp_controller.py
"""
import math
import sys

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

failures = []


def check(name, cond, detail=""):
    print(f"  [{'ok' if cond else 'FAIL'}] {name}" + (f"   ({detail})" if detail else ""))
    if not cond:
        failures.append(name)


# =====================================================================================
# 1. Symbolic checks
# =====================================================================================
print("=" * 80)
print("1. Symbolic checks (SymPy)")
t, dt = sp.symbols("t Delta_t", positive=True)
m, k, b, L, g, xd = sp.symbols("m k b L g xdot_des", positive=True)
gam, ydtd, yap, h, yft = sp.symbols("gamma_td ydot_td y_apex h_des y_ft", real=True)
C, S = sp.symbols("C S", real=True)  # stand-ins for cos(gamma_td), sin(gamma_td)
w = xd / L
a1 = -b / (2 * m)
a2 = sp.sqrt(4 * m * k - b ** 2) / (2 * m)
D = (k - m * w ** 2) ** 2 + (b * w) ** 2
A = k * L * (k - m * w ** 2) / D  # B.3
B = -k * b * xd / D  # B.4
mu = m * g / k
c1 = (L - A) * sp.cos(gam) - B * sp.sin(gam) + mu  # B.5
c2 = (ydtd - A * w * sp.sin(gam) + B * w * sp.cos(gam) - c1 * a1) / a2  # B.6 (errata 6)
phi = gam - w * t
y38 = (sp.exp(a1 * t) * (c1 * sp.cos(a2 * t) + c2 * sp.sin(a2 * t))
       + A * sp.cos(phi) + B * sp.sin(phi) - mu)  # eq. 38

# homogeneous part: a1 +- i a2 are the roots of m s^2 + b s + k
s_root = a1 + sp.I * a2
check("a1 + i a2 is a root of m s^2 + b s + k (B.1, B.2)",
      sp.simplify(sp.expand(m * s_root ** 2 + b * s_root + k)) == 0)
# particular part: coefficients of cos(phi), sin(phi)
P = sp.symbols("P", real=True)
yp = A * sp.cos(P) + B * sp.sin(P)
# d/dt acts on P = gam - w t as dP/dt = -w
yp_d = -w * sp.diff(yp, P)
yp_dd = w ** 2 * sp.diff(yp, P, 2)
res_p = sp.expand(m * yp_dd + b * yp_d + k * yp - k * L * sp.cos(P))
check("A cos + B sin (B.3, B.4) is the particular solution for the k L cos(gamma_td - xdot t/L) forcing",
      sp.simplify(res_p.coeff(sp.cos(P))) == 0 and sp.simplify(res_p.coeff(sp.sin(P))) == 0)
check("-m g / k is the particular solution for the -m g forcing", sp.simplify(k * (-mu) + m * g) == 0)
# full residual of eq. 11 (numerical spot values, exact arithmetic) and initial conditions
res11 = m * sp.diff(y38, t, 2) + b * sp.diff(y38, t) + k * y38 - k * L * sp.cos(phi) + m * g
spot = {m: 4, k: 12000, b: 3, L: sp.Rational(3, 10), g: sp.Rational(981, 100), xd: 1,
        gam: sp.Rational(1, 10), ydtd: -1, t: sp.Rational(3, 100)}
check("eq. 38 satisfies eq. 11 (residual at a spot point, 50 digits)",
      abs(sp.N(res11.subs(spot), 50)) < 1e-35, f"{float(abs(sp.N(res11.subs(spot), 50))):.1e}")
check("y(0) = L cos(gamma_td)  (eq. 35)", sp.simplify(y38.subs(t, 0) - L * sp.cos(gam)) == 0)
check("ydot(0) = ydot_td,est  (eq. 36, B.6 read with errata 6)",
      sp.simplify(sp.diff(y38, t).subs(t, 0) - ydtd) == 0)

# ydot(dt) in the delta form of B.12-B.15
E1 = sp.exp(a1 * dt)
d1 = a1 * E1 * sp.cos(a2 * dt) - a2 * E1 * sp.sin(a2 * dt)
d2 = a1 * E1 * sp.sin(a2 * dt) + a2 * E1 * sp.cos(a2 * dt)
d3 = -A * w * sp.sin(w * dt) - B * w * sp.cos(w * dt)
d4 = A * w * sp.cos(w * dt) - B * w * sp.sin(w * dt)
yd_dt = sp.diff(y38, t).subs(t, dt)
check("ydot(dt) == c1 delta1 + c2 delta2 + delta3 cos(gamma_td) + delta4 sin(gamma_td)",
      sp.simplify(sp.expand(sp.expand_trig(yd_dt - (c1 * d1 + c2 * d2 + d3 * sp.cos(gam) + d4 * sp.sin(gam))))) == 0)

# Taylor expansions in u = cos(.) about u = 1 (vertical leg)
u = sp.symbols("u", positive=True)
Q = sp.sqrt(2 * g * (h - L - yft))
Pq = sp.sqrt(2 * g * (yap - L))
e1 = Q + g * L / Q
e2 = -g * L / Q
e3 = e2 * sp.cos(w * dt)
e4 = e2 * sp.sin(w * dt)
e5 = -Pq - g * L / Pq
e6 = g * L / Pq
f_lo = sp.sqrt(2 * g * (h - yft - L * u))  # eq. 40 with eq. 39, u = cos(gamma_td - w dt)
f_td = -sp.sqrt(2 * g * (yap - L * u))  # eq. 36 with eq. 35, u = cos(gamma_td)
tay_lo = f_lo.subs(u, 1) + sp.diff(f_lo, u).subs(u, 1) * (u - 1)
tay_td = f_td.subs(u, 1) + sp.diff(f_td, u).subs(u, 1) * (u - 1)
check("eps1 + eps2 u is the 1st-order Taylor of sqrt(2g(h_des - y_ft - L u)) at u = 1 (B.16, B.17)",
      sp.simplify(tay_lo - (e1 + e2 * u)) == 0)
check("eps5 + eps6 u is the 1st-order Taylor of -sqrt(2g(y_apex - L u)) at u = 1 (B.20, B.21)",
      sp.simplify(tay_td - (e5 + e6 * u)) == 0)
check("eps2 cos(gamma_td - w dt) == eps3 cos(gamma_td) + eps4 sin(gamma_td) (B.18, B.19)",
      sp.simplify(sp.expand_trig(e2 * sp.cos(gam - w * dt)) - e3 * sp.cos(gam) - e4 * sp.sin(gam)) == 0)

# linearised eq. 41 in the form rho1 C + rho2 S = r (C, S independent symbols)
c1C = (L - A) * C - B * S + mu
c2C = (e5 + e6 * C - A * w * S + B * w * C - c1C * a1) / a2
lhs = c1C * d1 + c2C * d2 + d3 * C + d4 * S - (e1 + e3 * C + e4 * S)
r_ = e1 + d2 / a2 * (a1 * mu - e5) - d1 * mu  # B.9
rho1 = d1 * (L - A) + d2 / a2 * (B * w - a1 * (L - A) + e6) + d3 - e3  # B.10
rho2 = -B * d1 + d2 / a2 * (-A * w + a1 * B) + d4 - e4  # B.11
check("linearised eq. 41 == rho1 cos(gamma_td) + rho2 sin(gamma_td) - r (B.9-B.11), identically",
      sp.simplify(sp.expand(lhs - (rho1 * C + rho2 * S - r_))) == 0)

# the same for the 'self-consistent' variant: apex of the linear model's own y(dt), ydot(dt)
# ydot(dt) = sqrt(2g(h - y(dt))) ~ eps1 + eps2 y(dt)/L  (same Taylor point: y(dt) ~ L)
y_dt_C = c1C * E1 * sp.cos(a2 * dt) + c2C * E1 * sp.sin(a2 * dt) + \
    A * (C * sp.cos(w * dt) + S * sp.sin(w * dt)) + B * (S * sp.cos(w * dt) - C * sp.sin(w * dt)) - mu
lhs_S = sp.expand(c1C * d1 + c2C * d2 + d3 * C + d4 * S - (e1 + e2 * y_dt_C / L))
check("variant S (apex from the model's y(dt)) is also affine in (cos, sin): rho1' C + rho2' S = r'",
      all(sp.expand(sp.diff(lhs_S, *v)) == 0 for v in ((C, 2), (S, 2), (C, S))))

# =====================================================================================
# Numerical implementation (what the Rust code would do)
# =====================================================================================
G = 9.81


class Robot:
    def __init__(self, m=4.0, L=0.30, k=12000.0, b=3.0, g=G):
        self.m, self.L, self.k, self.b, self.g = m, L, k, b, g


def consts(R, xdes):
    w = xdes / R.L
    a1 = -R.b / (2 * R.m)
    a2 = math.sqrt(4 * R.m * R.k - R.b ** 2) / (2 * R.m)
    D = (R.k - R.m * w * w) ** 2 + (R.b * w) ** 2
    A = R.k * R.L * (R.k - R.m * w * w) / D
    B = -R.k * R.b * xdes / D
    return w, a1, a2, A, B


def y_lin(R, xdes, gtd, ydtd, t):
    """eq. 38 and its derivative; t may be an array."""
    w, a1, a2, A, B = consts(R, xdes)
    mu = R.m * R.g / R.k
    c1 = (R.L - A) * math.cos(gtd) - B * math.sin(gtd) + mu
    c2 = (ydtd - A * w * math.sin(gtd) + B * w * math.cos(gtd) - c1 * a1) / a2
    ph = gtd - w * t
    e = np.exp(a1 * t)
    y = e * (c1 * np.cos(a2 * t) + c2 * np.sin(a2 * t)) + A * np.cos(ph) + B * np.sin(ph) - mu
    yd = (e * (c1 * (a1 * np.cos(a2 * t) - a2 * np.sin(a2 * t)) + c2 * (a1 * np.sin(a2 * t) + a2 * np.cos(a2 * t)))
          + A * w * np.sin(ph) - B * w * np.cos(ph))
    ydd = (-R.b * yd - R.k * y + R.k * R.L * np.cos(ph) - R.m * R.g) / R.m
    return y, yd, ydd


def gamma_td_closed(R, y_apex, dts, xdes, hdes, yft=0.0, variant="P"):
    """Touchdown angle in closed form (eq. 42 corrected: asin form), rigid ground yft = 0.
    variant 'P': paper (eqs. 39-41: y_lo = y_ft + L cos(gamma_lo)); 'S': apex of the model's y(dt)."""
    w, a1, a2, A, B = consts(R, xdes)
    L, g = R.L, R.g
    mu = R.m * g / R.k
    E = math.exp(a1 * dts)
    Cc, Ss = math.cos(a2 * dts), math.sin(a2 * dts)
    d1 = E * (a1 * Cc - a2 * Ss)
    d2 = E * (a1 * Ss + a2 * Cc)
    d3 = -A * w * math.sin(w * dts) - B * w * math.cos(w * dts)
    d4 = A * w * math.cos(w * dts) - B * w * math.sin(w * dts)
    Q = math.sqrt(2 * g * (hdes - L - yft))
    e1 = Q + g * L / Q
    e2 = -g * L / Q
    e3 = e2 * math.cos(w * dts)
    e4 = e2 * math.sin(w * dts)
    Pq = math.sqrt(2 * g * (y_apex - L))
    e5 = -Pq - g * L / Pq
    e6 = g * L / Pq
    if variant == "P":
        r = e1 + d2 / a2 * (a1 * mu - e5) - d1 * mu  # B.9
        r1 = d1 * (L - A) + d2 / a2 * (B * w - a1 * (L - A) + e6) + d3 - e3  # B.10
        r2 = -B * d1 + d2 / a2 * (-A * w + a1 * B) + d4 - e4  # B.11
    else:
        # y(dt) = k1 C + k2 S + k0 ; ydot(dt) = p1 C + p2 S + p0 (ydot_td linearised as eps5 + eps6 C)
        def aff(Cv, Sv):
            c1 = (L - A) * Cv - B * Sv + mu
            c2 = (e5 + e6 * Cv - A * w * Sv + B * w * Cv - c1 * a1) / a2
            cl = Cv * math.cos(w * dts) + Sv * math.sin(w * dts)
            sl = Sv * math.cos(w * dts) - Cv * math.sin(w * dts)
            Y = E * (c1 * Cc + c2 * Ss) + A * cl + B * sl - mu
            Yd = c1 * d1 + c2 * d2 + d3 * Cv + d4 * Sv
            return Yd - (e1 + e2 * (Y - yft) / L)
        f0 = aff(0.0, 0.0)
        r1 = aff(1.0, 0.0) - f0
        r2 = aff(0.0, 1.0) - f0
        r = -f0
    Rr = math.hypot(r1, r2)
    out = dict(r=r, rho1=r1, rho2=r2, R=Rr)
    out["gamma"] = math.asin(r / Rr) - math.atan2(r1, r2)  # principal root (corrected eq. 42)
    out["theta_atan2_minus_acos"] = math.atan2(r2, r1) - math.acos(r / Rr)
    out["paper_eq42_literal"] = math.atan(r2 / r1) + math.acos(r / Rr)  # theta = atan(rho2/rho1), '+'
    return out


def eq41_residual(R, y_apex, dts, xdes, hdes, gtd, yft=0.0, variant="P"):
    """exact (un-linearised) eq. 41: ydot(dt) - ydot_lo,des."""
    ydtd = -math.sqrt(2 * R.g * (y_apex - R.L * math.cos(gtd)))
    y, yd, _ = y_lin(R, xdes, gtd, ydtd, dts)
    ylo = yft + R.L * math.cos(gtd - xdes * dts / R.L) if variant == "P" else y
    return yd - math.sqrt(2 * R.g * (hdes - ylo))


def gamma_td_exact(R, y_apex, dts, xdes, hdes, variant="P", guess=None):
    if guess is None:
        guess = gamma_td_closed(R, y_apex, dts, xdes, hdes, variant=variant)["gamma"]
    f = lambda x: eq41_residual(R, y_apex, dts, xdes, hdes, x, variant=variant)
    lo, hi = guess - 0.05, guess + 0.05
    return brentq(f, lo, hi, xtol=1e-15, rtol=1e-15)


def tau_s_closed(R, y_apex, dts, xdes, gtd, xd_td, lo_model="model"):
    """Stance torque (eq. 15), linearised eq. 1 integrated over the stance.
    lo_model 'model': y_lo, ydot_lo from eq. 38 at dts; 'paper': y_lo = L cos(gamma_lo), ydot_lo = ydot_lo,des."""
    L, g, m = R.L, R.g, R.m
    w = xdes / L
    glo = gtd - w * dts
    ytd = L * math.cos(gtd)
    ydtd = -math.sqrt(2 * g * (y_apex - ytd))
    if lo_model == "model":
        ylo, ydlo, _ = y_lin(R, xdes, gtd, ydtd, dts)
    else:
        raise ValueError
    impulse = (ydlo * glo - ydtd * gtd) + w * (ylo - ytd) + g * dts * (gtd + glo) / 2  # = int (yddot + g) gamma dt
    return m * L / dts * (xd_td - xdes - impulse), dict(ylo=float(ylo), ydlo=float(ydlo), ydtd=ydtd, glo=glo)


def tau_s_paper_lo(R, y_apex, dts, xdes, hdes, gtd, xd_td):
    L, g, m = R.L, R.g, R.m
    w = xdes / L
    glo = gtd - w * dts
    ytd = L * math.cos(gtd)
    ydtd = -math.sqrt(2 * g * (y_apex - ytd))
    ylo = L * math.cos(glo)
    ydlo = math.sqrt(2 * g * (hdes - ylo))
    impulse = (ydlo * glo - ydtd * gtd) + w * (ylo - ytd) + g * dts * (gtd + glo) / 2
    return m * L / dts * (xd_td - xdes - impulse)


Rb = Robot()
m_, L_, k_, b_, g_ = Rb.m, Rb.L, Rb.k, Rb.b, Rb.g
HDES, XDES = 0.35, 1.0
DT0 = math.pi * math.sqrt(m_ / k_)  # half the natural period (eq. 51), first-stride estimate

# =====================================================================================
# 2. closed-form y(t) vs solve_ivp of eq. 11
# =====================================================================================
print("=" * 80)
print("2. Closed form y(t) (eq. 38) vs solve_ivp of eq. 11 (rtol 1e-12, atol 1e-14)")
worst = 0.0
for gtd, ydtd, xdes in [(0.10, -1.0, 1.0), (0.25, -0.6, 0.5), (-0.05, -1.4, 2.0), (0.0, 0.0, 0.0)]:
    w = xdes / L_
    rhs = lambda tt, s: [s[1], (-b_ * s[1] - k_ * s[0] + k_ * L_ * math.cos(gtd - w * tt) - m_ * g_) / m_]
    T = np.linspace(0, 0.08, 161)
    sol = solve_ivp(rhs, [0, 0.08], [L_ * math.cos(gtd), ydtd], t_eval=T, rtol=1e-12, atol=1e-14, method="DOP853")
    y, yd, _ = y_lin(Rb, xdes, gtd, ydtd, T) if xdes > 0 else (None, None, None)
    if xdes == 0:  # B.3-B.4 hold for xdes = 0 too (A = L, B = 0)
        y, yd, _ = y_lin(Rb, 1e-300, gtd, ydtd, T)
    err = max(np.max(np.abs(y - sol.y[0])), np.max(np.abs(yd - sol.y[1])) * 1e-2)
    worst = max(worst, err)
    print(f"    gamma_td={gtd:+.2f} ydot_td={ydtd:+.2f} xdot_des={xdes:.1f}: max|y err| = "
          f"{np.max(np.abs(y - sol.y[0])):.2e} m, max|ydot err| = {np.max(np.abs(yd - sol.y[1])):.2e} m/s")
check("eq. 38 matches the integrated eq. 11 (y to 1e-10 m, ydot to 1e-8 m/s)", worst < 1e-10)

# =====================================================================================
# 3. touchdown angle
# =====================================================================================
print("=" * 80)
print("3. Touchdown angle gamma_td (eqs. 39-42, B.7-B.21 with k'=k, b'=b, M'=m_b, y_ft,lo = 0)")
cases = [  # (y_apex,est, dt_prev, xdot_des, h_des)
    (0.35, DT0, 1.0, 0.35), (0.33, DT0, 1.0, 0.35), (0.37, 0.0612, 1.0, 0.35), (0.32, 0.060, 0.8, 0.34),
    (0.34, 0.062, 1.5, 0.36), (0.36, 0.058, 0.5, 0.33), (0.40, 0.065, 2.0, 0.40), (0.31, 0.0574, 0.3, 0.31),
]
print("    y_ap    dt      xdes  hdes  | rho1      rho2     r        | gamma closed  gamma exact41  diff      "
      "| paper eq.42 literal")
worst_alg, worst_lin, worst_branch = 0.0, 0.0, 0.0
for yap_, dts, xdes, hdes in cases:
    out = gamma_td_closed(Rb, yap_, dts, xdes, hdes)
    gam_c = out["gamma"]
    ex = gamma_td_exact(Rb, yap_, dts, xdes, hdes)
    alg = out["rho1"] * math.cos(gam_c) + out["rho2"] * math.sin(gam_c) - out["r"]
    worst_alg = max(worst_alg, abs(alg))
    worst_lin = max(worst_lin, abs(gam_c - ex))
    worst_branch = max(worst_branch, abs(gam_c - out["theta_atan2_minus_acos"]))
    print(f"    {yap_:.3f} {dts:.4f} {xdes:4.1f} {hdes:5.2f} | {out['rho1']:+.4f} {out['rho2']:+.4f} {out['r']:+.5f}"
          f" | {gam_c:+.6f}     {ex:+.6f}     {gam_c - ex:+.1e} | {out['paper_eq42_literal']:+.6f}")
    check_rho2 = out["rho2"] > 0
    if not check_rho2:
        failures.append("rho2 > 0")
check("closed form solves the linearised eq. 41 (rho1 cos + rho2 sin = r) to 1e-12", worst_alg < 1e-12,
      f"{worst_alg:.1e}")
check("asin(r/R) - atan2(rho1, rho2) == atan2(rho2, rho1) - acos(r/R)", worst_branch < 1e-12)
check("rho2 > 0 in every case (so asin(r/R) - atan(rho1/rho2) is the principal root)",
      "rho2 > 0" not in failures)
check("Taylor-linearised gamma_td within 1e-2 rad of the exact root of eq. 41", worst_lin < 1e-2,
      f"worst {worst_lin:.1e} rad; it grows with |gamma_td| and as y_apex, h_des approach L")
out0 = gamma_td_closed(Rb, 0.35, DT0, 1.0, 0.35)
lit = out0["paper_eq42_literal"]
res_lit = eq41_residual(Rb, 0.35, DT0, 1.0, 0.35, lit)
print(f"    paper's eq. 42 as printed (theta = atan(rho2/rho1), '+ acos'): gamma = {lit:+.6f} rad; its eq. 41"
      f" residual {res_lit:+.3f} m/s; the '+' root solves rho1 C + rho2 S = -r when rho1 < 0, and is")
print("    the far root (~ pi) when rho1 > 0. The physical root is theta - acos(r/R), theta = atan2(rho2, rho1).")
check("paper's eq. 42 as printed (principal atan, +acos) is NOT the physical root here", abs(lit - out0["gamma"]) > 1e-2)

# variant S (self-consistent apex) vs paper's variant P
print("    variant S (apex from the model's own y(dt), ydot(dt)) vs paper's variant P (y_lo = L cos gamma_lo):")
for yap_, dts, xdes, hdes in cases[:4]:
    gP = gamma_td_exact(Rb, yap_, dts, xdes, hdes, "P")
    gS = gamma_td_exact(Rb, yap_, dts, xdes, hdes, "S")
    gSc = gamma_td_closed(Rb, yap_, dts, xdes, hdes, variant="S")["gamma"]
    print(f"      y_ap={yap_:.3f} dt={dts:.4f}: gamma_P = {gP:+.6f}, gamma_S = {gS:+.6f} (closed {gSc:+.6f}),"
          f" S - P = {gS - gP:+.2e} rad")

# =====================================================================================
# 4. stance torque vs solve_ivp of the linearised horizontal equation
# =====================================================================================
print("=" * 80)
print("4. Stance torque tau_s: m xddot = -m (yddot + g) gamma(t) - tau_s / L with gamma = gamma_td - xdot_des t / L,")
print("   y(t) from eq. 11; integrate over [0, dt] and require xdot(dt) = xdot_des")
worst_tau = 0.0
for yap_, dts, xdes, hdes, xtd in [(0.35, DT0, 1.0, 0.35, 1.0), (0.33, 0.061, 1.0, 0.35, 0.9),
                                   (0.37, 0.060, 0.8, 0.34, 1.0), (0.34, 0.062, 1.5, 0.36, 1.2)]:
    gtd = gamma_td_closed(Rb, yap_, dts, xdes, hdes)["gamma"]
    tau, info = tau_s_closed(Rb, yap_, dts, xdes, gtd, xtd)
    w = xdes / L_

    def rhs(tt, s):
        y, yd, x, xdv = s
        ydd = (-b_ * yd - k_ * y + k_ * L_ * math.cos(gtd - w * tt) - m_ * g_) / m_
        return [yd, ydd, xdv, -(ydd + g_) * (gtd - w * tt) - tau / (m_ * L_)]

    sol = solve_ivp(rhs, [0, dts], [L_ * math.cos(gtd), info["ydtd"], 0.0, xtd], rtol=1e-12, atol=1e-14,
                    method="DOP853")
    err = abs(sol.y[3, -1] - xdes)
    worst_tau = max(worst_tau, err)
    tau_p = tau_s_paper_lo(Rb, yap_, dts, xdes, hdes, gtd, xtd)
    print(f"    y_ap={yap_:.3f} dt={dts:.4f} xdes={xdes} xdot_td={xtd}: gamma_td={gtd:+.5f}, tau_s={tau:+.5f} N m,"
          f" xdot(dt) - xdes = {err:.1e};  tau with y_lo=L cos g_lo, ydot_lo=ydot_lo,des: {tau_p:+.5f}")
check("tau_s closed form gives xdot(dt) = xdot_des in the linearised model to 1e-10 m/s", worst_tau < 1e-10,
      f"{worst_tau:.1e}")

# =====================================================================================
# 5. Full nonlinear SM (eqs. 1-4)
# =====================================================================================
print("=" * 80)
print("5. Full nonlinear Simple Model: eqs. 1-2 in stance (foot pinned), eqs. 3-4 in flight")


def sm_stance(R, gtd, ydtd, xdtd, tau, event="force"):
    """Stance from touchdown (l = L, gamma = gtd) with constant tau; body relative to the foot."""
    m, L, k, b, g = R.m, R.L, R.k, R.b, R.g

    def geom(s):
        x, y, xdv, ydv = s
        l = math.hypot(x, y)
        sg, cg = -x / l, y / l
        ld = (x * xdv + y * ydv) / l
        return l, sg, cg, ld

    def f(tt, s):
        l, sg, cg, ld = geom(s)
        # eq. 1: m xdd + k(L-l) sg - b ld sg = -tau cg / l ; eq. 2: m ydd + m g - k(L-l) cg + b ld cg = -tau sg / l
        xdd = (-k * (L - l) * sg + b * ld * sg - tau * cg / l) / m
        ydd = (-m * g + k * (L - l) * cg - b * ld * cg - tau * sg / l) / m
        return [s[2], s[3], xdd, ydd]

    def lo_force(tt, s):  # vertical ground reaction of the massless leg
        l, sg, cg, ld = geom(s)
        return (k * (L - l) - b * ld) * cg - tau * sg / l if tt > 1e-6 else 1.0

    def lo_length(tt, s):
        l, sg, cg, ld = geom(s)
        return l - L if tt > 1e-6 else -1.0

    ev = lo_force if event == "force" else lo_length
    ev.terminal = True
    ev.direction = -1 if event == "force" else 1
    s0 = [-L * math.sin(gtd), L * math.cos(gtd), xdtd, ydtd]
    sol = solve_ivp(f, [0, 1.0], s0, events=ev, rtol=1e-11, atol=1e-13, method="DOP853", dense_output=True)
    te = sol.t_events[0][0]
    se = sol.y_events[0][0]
    return te, se, sol


# 5a. one stride from a symmetric-looking previous liftoff
print("5a. One stride. Previous liftoff: y_lo = L cos(0.095), ydot_lo set for an apex of 0.35, xdot_lo = 1.0,")
print("    previous stance duration = nonlinear stance time of the passive symmetric gait")
# previous stance duration: that of the nonlinear stance for gamma_td=0.1, apex 0.35, tau = 0
ydtd0 = -math.sqrt(2 * g_ * (0.35 - L_ * math.cos(0.1)))
dt_prev, _, _ = sm_stance(Rb, 0.1, ydtd0, 1.0, 0.0)
ylo_prev = L_ * math.cos(0.095)
ydlo_prev = math.sqrt(2 * g_ * (0.35 - ylo_prev))
yap_est = ylo_prev + ydlo_prev ** 2 / (2 * g_)
gtd = gamma_td_closed(Rb, yap_est, dt_prev, XDES, HDES)["gamma"]
tau, info = tau_s_closed(Rb, yap_est, dt_prev, XDES, gtd, 1.0)
ydtd = -math.sqrt(2 * g_ * (yap_est - L_ * math.cos(gtd)))
te, se, sol = sm_stance(Rb, gtd, ydtd, 1.0, tau)
apex_nl = se[1] + se[3] ** 2 / (2 * g_)
T = np.linspace(0, min(te, dt_prev), 200)
ylin_T, ydlin_T, _ = y_lin(Rb, XDES, gtd, ydtd, T)
ynl_T = sol.sol(T)[1]
print(f"    dt_prev = {dt_prev:.5f} s (half natural period {DT0:.5f} s); gamma_td = {gtd:+.5f} rad, tau_s = {tau:+.4f} N m")
print(f"    predicted (linear) at dt_prev: y_lo = {info['ylo']:.5f}, ydot_lo = {info['ydlo']:.5f}, "
      f"gamma_lo = {info['glo']:+.5f}, apex {info['ylo'] + info['ydlo'] ** 2 / (2 * g_):.5f}")
glo_nl = math.atan2(-se[0], se[1])
print(f"    nonlinear SM:  stance {te:.5f} s, y_lo = {se[1]:.5f}, ydot_lo = {se[3]:.5f}, gamma_lo = {glo_nl:+.5f},"
      f" xdot_lo = {se[2]:.5f}, apex {apex_nl:.5f}")
print(f"    max |y_linear(t) - y_nonlinear(t)| over the stance: {np.max(np.abs(ylin_T - ynl_T)) * 1e3:.3f} mm")
check("one stride: nonlinear apex within 5 mm of h_des", abs(apex_nl - HDES) < 5e-3, f"{(apex_nl - HDES) * 1e3:+.2f} mm")
check("one stride: nonlinear xdot_lo within 0.05 m/s of xdot_des", abs(se[2] - XDES) < 0.05,
      f"{se[2] - XDES:+.4f} m/s")


# 5b. closed loop
def closed_loop(R, h0, x0, hdes, xdes, n=30, variant="P", event="force", tau_lo="model", exact=False):
    """Strides from an apex (h0, x0). Returns list of (apex, xdot at apex, gamma_td, tau, stance time)."""
    g = R.g
    # initial 'previous liftoff' = the apex itself (ballistic flight is invertible), dt_prev = eq. 51 half period
    ylo, ydlo, xdlo = h0, 0.0, x0
    dt_prev = math.pi * math.sqrt(R.m / R.k)
    rows = []
    for j in range(n):
        yap = ylo + ydlo ** 2 / (2 * g)
        if exact:
            gtd = gamma_td_exact(R, yap, dt_prev, xdes, hdes, variant)
        else:
            gtd = gamma_td_closed(R, yap, dt_prev, xdes, hdes, variant=variant)["gamma"]
        if tau_lo == "model":
            tau, _ = tau_s_closed(R, yap, dt_prev, xdes, gtd, xdlo)
        else:
            tau = tau_s_paper_lo(R, yap, dt_prev, xdes, hdes, gtd, xdlo)
        if yap <= R.L * math.cos(gtd):
            raise RuntimeError("no touchdown")
        ydtd = -math.sqrt(2 * g * (yap - R.L * math.cos(gtd)))
        te, se, _ = sm_stance(R, gtd, ydtd, xdlo, tau, event)
        ylo, xdlo, ydlo = se[1], se[2], se[3]
        if ydlo <= 0:
            raise RuntimeError("no ascent")
        dt_prev = te
        rows.append((ylo + ydlo ** 2 / (2 * g), xdlo, gtd, tau, te))
    return rows


print("5b. Closed loop on the nonlinear SM from apex h0 = 0.32 m, xdot0 = 1.0 m/s (paper's Fig. 10 start),")
print("    h_des = 0.35 m, xdot_des = 1.0 m/s; gamma_td from the corrected eq. 42, tau_s from the torque formula")
rows = closed_loop(Rb, 0.32, 1.0, HDES, XDES, n=30)
for j, (ap, xv, gt, ta, ts) in enumerate(rows):
    if j < 6 or j % 6 == 5:
        print(f"    stride {j + 1:2d}: apex {ap:.5f} m, xdot {xv:.5f} m/s, gamma_td {gt:+.5f}, tau_s {ta:+.4f} N m, "
              f"stance {ts * 1e3:.3f} ms")
ap_ss, xv_ss = rows[-1][0], rows[-1][1]
check("closed loop: steady apex within 3 mm of h_des", abs(ap_ss - HDES) < 3e-3, f"{(ap_ss - HDES) * 1e3:+.2f} mm")
check("closed loop: steady xdot within 0.02 m/s of xdot_des", abs(xv_ss - XDES) < 0.02, f"{xv_ss - XDES:+.4f} m/s")
check("closed loop: settled (last two strides agree to 0.1 mm and 1e-3 m/s)",
      abs(rows[-1][0] - rows[-2][0]) < 1e-4 and abs(rows[-1][1] - rows[-2][1]) < 1e-3)

print("    sensitivity of the steady state (stride 30) to the choices made:")
for label, kw in [("as above (variant P, closed-form eq. 42, liftoff at zero ground force)", {}),
                  ("exact root of eq. 41 instead of its Taylor form", dict(exact=True)),
                  ("variant S (apex from the model's own y(dt))", dict(variant="S")),
                  ("liftoff at l = L instead of zero ground force", dict(event="length")),
                  ("tau_s with y_lo = L cos g_lo, ydot_lo = ydot_lo,des", dict(tau_lo="paper")),
                  ("xdot_des = 0.8 (Fig. 10's speed), h_des = 0.34", dict(hdes=0.34, xdes=0.8)),
                  ("xdot_des = 1.5, h_des = 0.36", dict(hdes=0.36, xdes=1.5))]:
    hd = kw.pop("hdes", HDES)
    xv_d = kw.pop("xdes", XDES)
    rr = closed_loop(Rb, 0.32, 1.0, hd, xv_d, n=30, **kw)
    print(f"      {label:72s}: apex {rr[-1][0]:.5f} ({(rr[-1][0] - hd) * 1e3:+.2f} mm), "
          f"xdot {rr[-1][1]:.5f} ({rr[-1][1] - xv_d:+.4f}), tau_s {rr[-1][3]:+.4f}")
    if kw == {} and label.startswith("xdot_des"):
        check(f"closed loop at {label}: apex within 5 mm and xdot within 0.05 m/s",
              abs(rr[-1][0] - hd) < 5e-3 and abs(rr[-1][1] - xv_d) < 0.05)

print("=" * 80)
if failures:
    print(f"{len(failures)} check(s) FAILED:")
    for f_ in failures:
        print("  - " + f_)
    sys.exit(1)
print("All checks passed.")

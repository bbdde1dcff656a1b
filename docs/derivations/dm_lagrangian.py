#!/usr/bin/env python3
"""Detailed Model (DM) of paper 1 (Vasilopoulos, Paraskevas, Papadopoulos 2018), Sect. 4 and Appendix A.

Derives with SymPy the Lagrangian equations of motion H(q) qddot + V(q, qdot) = T for
q = [l, gamma, x_ft, y_ft] and compares them with the paper's eq. A.1 (H), eq. A.2 (V, as printed)
and the corrected V of the shared errata (Paper 1, item 2).

Model (as stated in the brief and in Sect. 4 of the paper):
  * body: point mass M at (x_ft - l sin g, y_ft + l cos g)                (eqs. 24-25)
  * leg: rod of mass m_l, centre of mass at HALF THE CURRENT LEG LENGTH,
         (x_ft - (l/2) sin g, y_ft + (l/2) cos g), moment of inertia I_l about that centre
  * leg spring potential (1/2) k (L - l)^2, gravity g on both masses
  * generalised non-conservative forces: -b_l ldot (on l), tau - b_h gammadot (on gamma),
    F_t (on x_ft), F_g (on y_ft). The dampers are moved into V (as eq. A.2 does), so T = [0, tau, F_t, F_g].

Run:  python3 docs/derivations/dm_lagrangian.py
Exit status 0 iff every assertion about the derived equations holds.
"""
import sys

import sympy as sp

t = sp.symbols("t", real=True)
M, m_l, I_l, k, L, g, b_l, b_h = sp.symbols("M m_l I_l k L g b_l b_h", positive=True)
tau, F_t, F_g = sp.symbols("tau F_t F_g", real=True)

# generalised coordinates as functions of time (for the Lagrangian), and plain symbols (for printing)
lf, gf, xf, yf = (sp.Function(n, real=True)(t) for n in ("l", "gamma", "x_ft", "y_ft"))
qf = sp.Matrix([lf, gf, xf, yf])
l, gm, x, y = sp.symbols("l gamma x_ft y_ft", real=True)
ld, gd, xd, yd = sp.symbols("ldot gammadot xdot_ft ydot_ft", real=True)
ldd, gdd, xdd, ydd = sp.symbols("lddot gammaddot xddot_ft yddot_ft", real=True)
q = sp.Matrix([l, gm, x, y])
qd = sp.Matrix([ld, gd, xd, yd])
qdd = sp.Matrix([ldd, gdd, xdd, ydd])


def to_symbols(expr):
    """Replace q(t), qdot(t), qddot(t) by plain symbols (highest derivatives first)."""
    rep = {}
    for f, s2, s1, s0 in zip(qf, qdd, qd, q):
        rep[f.diff(t, 2)] = s2
    expr = expr.subs(rep)
    rep = {f.diff(t): s1 for f, s1 in zip(qf, qd)}
    expr = expr.subs(rep)
    rep = {f: s0 for f, s0 in zip(qf, q)}
    return expr.subs(rep)


# ---------------------------------------------------------------- kinematics and energies
r_body = sp.Matrix([xf - lf * sp.sin(gf), yf + lf * sp.cos(gf)])
r_leg = sp.Matrix([xf - lf / 2 * sp.sin(gf), yf + lf / 2 * sp.cos(gf)])
v_body = r_body.diff(t)
v_leg = r_leg.diff(t)

T_kin = (sp.Rational(1, 2) * M * v_body.dot(v_body)
         + sp.Rational(1, 2) * m_l * v_leg.dot(v_leg)
         + sp.Rational(1, 2) * I_l * gf.diff(t) ** 2)
V_grav = M * g * r_body[1] + m_l * g * r_leg[1]
V_spring = sp.Rational(1, 2) * k * (L - lf) ** 2
Lag = T_kin - V_grav - V_spring

# Euler-Lagrange: d/dt(dLag/dqdot) - dLag/dq = Q_nc, Q_nc = [-b_l ldot, tau - b_h gammadot, F_t, F_g]
EL = sp.Matrix([sp.diff(Lag, f.diff(t)).diff(t) - sp.diff(Lag, f) for f in qf])
EL = EL.applyfunc(lambda e: sp.expand(to_symbols(e)))

# split EL = H qddot + V_cons (V_cons: Coriolis/centripetal + gravity + spring)
H = sp.Matrix(4, 4, lambda i, j: sp.simplify(EL[i].coeff(qdd[j])))
V_cons = (EL - H * qdd).applyfunc(sp.simplify)
assert all(sp.simplify(V_cons[i].diff(s)) == 0 for i in range(4) for s in qdd), "V must not contain qddot"
V_damp = sp.Matrix([b_l * ld, b_h * gd, 0, 0])
V = (V_cons + V_damp).applyfunc(sp.simplify)
Tvec = sp.Matrix([0, tau, F_t, F_g])

Ma = M + m_l / 4
Mb = M + m_l / 2
s, c = sp.sin(gm), sp.cos(gm)

failures = []


def check(name, cond):
    print(f"  [{'ok' if cond else 'FAIL'}] {name}")
    if not cond:
        failures.append(name)


def is_zero(e):
    return sp.simplify(sp.expand(e)) == 0


print("=" * 78)
print("Derived mass matrix H(q):")
sp.pprint(H, wrap_line=False)
print("\nDerived V(q, qdot) (dampers included, as in eq. A.2):")
for i in range(4):
    print(f"  V{i + 1} = {sp.simplify(V[i])}")

# ---------------------------------------------------------------- compare H with eq. A.1
H_paper = sp.Matrix([
    [Ma, 0, -Mb * s, Mb * c],
    [0, Ma * l ** 2 + I_l, -Mb * l * c, -Mb * l * s],
    [-Mb * s, -Mb * l * c, M + m_l, 0],
    [Mb * c, -Mb * l * s, 0, M + m_l],
])
print("\nComparison with the paper's H (eq. A.1, M_a = M + m_l/4, M_b = M + m_l/2):")
dH = (H - H_paper).applyfunc(lambda e: sp.simplify(sp.expand(e)))
check("H derived == H of eq. A.1 (every entry, incl. H11 = M_a and H22 = M_a l^2 + I_l)", dH == sp.zeros(4, 4))
print(f"    H11 = {sp.factor(H[0, 0])}   (= M_a: body M plus rod m_l (1/2)^2, since the rod centre moves at ldot/2)")
print(f"    H22 = {sp.collect(sp.expand(H[1, 1]), l)}   (= M_a l^2 + I_l)")

# the alternative reading (rod of fixed length: centre at a FIXED distance L/2 from the foot) would give
# a different H; shown only to make clear which model eq. A.1 belongs to
r_leg_fixed = sp.Matrix([xf - L / 2 * sp.sin(gf), yf + L / 2 * sp.cos(gf)])
v_lf = r_leg_fixed.diff(t)
T_fixed = (sp.Rational(1, 2) * M * v_body.dot(v_body) + sp.Rational(1, 2) * m_l * v_lf.dot(v_lf)
           + sp.Rational(1, 2) * I_l * gf.diff(t) ** 2)
EL_f = sp.Matrix([sp.diff(T_fixed, f.diff(t)).diff(t) - sp.diff(T_fixed, f) for f in qf])
EL_f = EL_f.applyfunc(lambda e: sp.expand(to_symbols(e)))
H_fixed = sp.Matrix(4, 4, lambda i, j: sp.factor(sp.simplify(EL_f[i].coeff(qdd[j]))))
print("    (for contrast, a rod centre fixed at L/2 from the foot would give H11 = "
      f"{H_fixed[0, 0]}, H22 = {H_fixed[1, 1]}, H13 = {H_fixed[0, 2]}, H23 = {H_fixed[1, 2]}:")
print("     not eq. A.1; so eq. A.1 is the model with the rod centre at l/2, as the brief states)")
check("the fixed-centre reading does NOT reproduce eq. A.1 (so A.1 belongs to the l/2 model)",
      (H_fixed - H_paper).applyfunc(lambda e: sp.simplify(e)) != sp.zeros(4, 4))

# ---------------------------------------------------------------- compare V with the errata and the print
V_errata = sp.Matrix([
    b_l * ld - k * (L - l) + Mb * g * c - Ma * l * gd ** 2,
    b_h * gd - Mb * g * l * s + 2 * Ma * l * ld * gd,
    Mb * l * gd ** 2 * s - 2 * Mb * ld * gd * c,
    (M + m_l) * g - Mb * l * gd ** 2 * c - 2 * Mb * ld * gd * s,
])
V_printed = sp.Matrix([  # eq. A.2 exactly as printed (no ldot in the Coriolis terms)
    b_l * ld - k * (L - l) + Mb * g * c - Ma * l * gd ** 2,
    b_h * gd - Mb * g * l * s + 2 * Ma * l * gd,
    Mb * l * gd ** 2 * s - 2 * Mb * l * gd * c,
    (M + m_l) * g - Mb * l * gd ** 2 * c - 2 * Mb * l * gd * s,
])
print("\nComparison with the errata-corrected V (Paper 1, item 2):")
for i in range(4):
    check(f"V{i + 1} derived == V{i + 1} errata", is_zero(V[i] - V_errata[i]))
print("\nComparison with eq. A.2 as printed (expected to differ in V2..V4):")
for i in range(4):
    d = sp.factor(sp.simplify(V_printed[i] - V[i]))
    print(f"    V{i + 1}(printed) - V{i + 1}(derived) = {d}")
check("printed V1 is right", is_zero(V_printed[0] - V[0]))
check("printed V2..V4 are wrong (they need ldot in place of l / next to l)",
      all(not is_zero(V_printed[i] - V[i]) for i in (1, 2, 3)))
# Dimensional remark: printed V2 = ... + 2 M_a l gammadot has units kg m / s, not N m.

# ---------------------------------------------------------------- total energy and power balance
E = to_symbols(T_kin + V_grav + V_spring)
E = sp.simplify(sp.expand(E))
print("\nTotal energy E(q, qdot) = kinetic + gravity + spring:")
print(f"  E = {E}")
T_quad = sp.simplify(sp.Rational(1, 2) * (qd.T * H * qd)[0])
E_alt = T_quad + (M + m_l) * g * y + Mb * g * l * c + sp.Rational(1, 2) * k * (L - l) ** 2
check("E == (1/2) qdot^T H qdot + (M+m_l) g y_ft + M_b g l cos(gamma) + (1/2) k (L-l)^2", is_zero(E - E_alt))
print("  i.e. E = (1/2) qdot^T H(q) qdot + (M + m_l) g y_ft + M_b g l cos(gamma) + (1/2) k (L - l)^2")

# dE/dt as a function of (q, qdot, qddot)
dEdt = sum(sp.diff(E, q[i]) * qd[i] + sp.diff(E, qd[i]) * qdd[i] for i in range(4))
# identity: dE/dt == qdot^T (H qddot + V_cons)  (holds for any qddot)
check("dE/dt == qdot^T (H qddot + V - V_damp) identically", is_zero(dEdt - (qd.T * (H * qdd + V_cons))[0]))
# along solutions H qddot = T - V, hence dE/dt = qdot^T (T - V + V_cons) = qdot^T (T - V_damp)
# (the identity above holds for every qddot, so this substitution is exact; substituting
# qddot = H^-1 (T - V) symbolically gives the same but is slow, so it is checked numerically below)
dEdt_sol = sp.expand((qd.T * (Tvec - V + V_cons))[0])
power = -b_l * ld ** 2 - b_h * gd ** 2 + tau * gd + F_t * xd + F_g * yd
print(f"  along solutions dE/dt = {dEdt_sol}")
check("along solutions dE/dt == -b_l ldot^2 - b_h gammadot^2 + tau gammadot + F_t xdot_ft + F_g ydot_ft",
      is_zero(dEdt_sol - power))
# the printed V breaks the power balance: with H qddot = T - V_printed,
# dE/dt - power = qdot^T (V - V_printed)
resid_p = sp.factor(sp.simplify((qd.T * (V - V_printed))[0]))
print(f"  with the printed V, dE/dt - power = {resid_p}   (nonzero: not energy-consistent)")
check("printed V violates the power balance", not is_zero(resid_p))

# ---------------------------------------------------------------- pinned foot (rigid ground, stick)
print("\n" + "=" * 78)
print("Pinned foot: x_ft, y_ft fixed (xdot_ft = ydot_ft = xddot_ft = yddot_ft = 0).")
pin = {xd: 0, yd: 0, xdd: 0, ydd: 0}
Hr = H[0:2, 0:2]
Vr = V[0:2, 0].subs(pin)
print("Reduced 2x2 system  Hr [lddot, gammaddot]^T + Vr = [0, tau]^T:")
sp.pprint(Hr, wrap_line=False)
print(f"  Vr1 = {Vr[0]}\n  Vr2 = {Vr[1]}")
check("Hr is diagonal: diag(M_a, M_a l^2 + I_l)", is_zero(Hr[0, 1]) and is_zero(Hr[0, 0] - Ma)
      and is_zero(Hr[1, 1] - (Ma * l ** 2 + I_l)))
acc = Hr.LUsolve(sp.Matrix([0, tau]) - Vr)
lddot_pin = sp.simplify(acc[0])
gddot_pin = sp.simplify(acc[1])
print(f"  lddot     = {lddot_pin}")
print(f"  gammaddot = {gddot_pin}")
check("lddot == (k(L-l) - b_l ldot - M_b g cos(gamma) + M_a l gammadot^2) / M_a",
      is_zero(lddot_pin - (k * (L - l) - b_l * ld - Mb * g * c + Ma * l * gd ** 2) / Ma))
check("gammaddot == (tau - b_h gammadot + M_b g l sin(gamma) - 2 M_a l ldot gammadot) / (M_a l^2 + I_l)",
      is_zero(gddot_pin - (tau - b_h * gd + Mb * g * l * s - 2 * Ma * l * ld * gd) / (Ma * l ** 2 + I_l)))

# constraint forces: rows 3 and 4 with the foot pinned give the F_t, F_g that hold it still
Ft_req = sp.simplify((H[2, 0:2] * sp.Matrix([ldd, gdd]))[0] + V[2].subs(pin))
Fg_req = sp.simplify((H[3, 0:2] * sp.Matrix([ldd, gdd]))[0] + V[3].subs(pin))
print("Constraint forces in terms of (l, gamma, ldot, gammadot, lddot, gammaddot):")
print(f"  F_t = {Ft_req}")
print(f"  F_g = {Fg_req}")
Ft_form = -Mb * (s * ldd + l * c * gdd) + Mb * (l * gd ** 2 * s - 2 * ld * gd * c)
Fg_form = (M + m_l) * g + Mb * (c * ldd - l * s * gdd) - Mb * (l * gd ** 2 * c + 2 * ld * gd * s)
check("F_t == -M_b (s lddot + l c gammaddot) + M_b (l gammadot^2 s - 2 ldot gammadot c)", is_zero(Ft_req - Ft_form))
check("F_g == (M+m_l) g + M_b (c lddot - l s gammaddot) - M_b (l gammadot^2 c + 2 ldot gammadot s)",
      is_zero(Fg_req - Fg_form))
# physical reading: F = (M + m_l) * (acceleration of the system's centre of mass) + weight
xc = (M * r_body[0] + m_l * r_leg[0]) / (M + m_l)
yc = (M * r_body[1] + m_l * r_leg[1]) / (M + m_l)
axc = to_symbols(xc.diff(t, 2)).subs(pin)
ayc = to_symbols(yc.diff(t, 2)).subs(pin)
check("F_t == (M+m_l) xddot_cm and F_g == (M+m_l)(yddot_cm + g) (Newton for the whole robot)",
      is_zero(Ft_req - (M + m_l) * axc) and is_zero(Fg_req - (M + m_l) * (ayc + g)))
# with the accelerations eliminated (state and tau only)
Ft_state = sp.simplify(Ft_req.subs({ldd: lddot_pin, gdd: gddot_pin}))
Fg_state = sp.simplify(Fg_req.subs({ldd: lddot_pin, gdd: gddot_pin}))
print("Constraint forces with lddot, gammaddot of the pinned system substituted (state and tau only):")
print(f"  F_t = {Ft_state}")
print(f"  F_g = {Fg_state}")

# ---------------------------------------------------------------- impact onto rigid ground (extra)
print("\nExtra, plastic touchdown on rigid ground (foot velocity -> 0 by an impulse on x_ft, y_ft only):")
print("  rows 1-2 of H qdot are conserved across the impulse: Hr [ldot+, gdot+] = Hr [ldot-, gdot-] + Hrf [xdot-, ydot-]")
Hrf = H[0:2, 2:4]
post = sp.simplify(Hr.LUsolve(Hr * sp.Matrix([ld, gd]) + Hrf * sp.Matrix([xd, yd])))
print(f"  ldot+ = {post[0]}")
print(f"  gammadot+ = {post[1]}")
# with m_l = 0, I_l = 0 the body velocity must be unchanged (massless foot): check
vb = sp.Matrix([xd - ld * s - l * c * gd, yd + ld * c - l * s * gd])
vb_post = sp.Matrix([-post[0] * s - l * c * post[1], post[0] * c - l * s * post[1]])
check("with m_l = I_l = 0 the body velocity is continuous through the impact",
      is_zero((vb - vb_post).subs({m_l: 0, I_l: 0})[0]) and is_zero((vb - vb_post).subs({m_l: 0, I_l: 0})[1]))

# ---------------------------------------------------------------- numeric spot check (Table 4 values)
import random

random.seed(1)
vals = {M: 4.0, m_l: 0.5, I_l: 0.00325, L: 0.3, k: 12000.0, b_l: 3.0, b_h: 0.2, g: 9.81}
pt = {l: 0.27, gm: 0.2, x: 0.1, y: -0.001, ld: 0.4, gd: -3.0, xd: 0.05, yd: -0.2,
      tau: 0.5, F_t: 3.0, F_g: 80.0}
Hn = H.subs(vals).subs(pt)
Vn = V.subs(vals).subs(pt)
qddn = Hn.LUsolve(sp.Matrix([0, pt[tau], pt[F_t], pt[F_g]]) - Vn)
Pn = float(dEdt.subs(vals).subs(pt).subs({qdd[i]: qddn[i] for i in range(4)}))
Pexp = float(power.subs(vals).subs(pt))
print(f"\nNumeric spot check (Table 4 values): dE/dt = {Pn:.12g}, power = {Pexp:.12g}")
check("numeric power balance to 1e-9 (qddot = H^-1 (T - V) solved numerically)",
      abs(Pn - Pexp) < 1e-9 * max(1.0, abs(Pexp)))
qddp = Hn.LUsolve(sp.Matrix([0, pt[tau], pt[F_t], pt[F_g]]) - V_printed.subs(vals).subs(pt))
Pp = float(dEdt.subs(vals).subs(pt).subs({qdd[i]: qddp[i] for i in range(4)}))
print(f"  with the printed V: dE/dt = {Pp:.12g} (differs from the power by {Pp - Pexp:.6g} W)")

print("\n" + "=" * 78)
if failures:
    print(f"{len(failures)} check(s) FAILED:")
    for f in failures:
        print("  - " + f)
    sys.exit(1)
print("All checks passed: H of eq. A.1 is right; V is the errata-corrected one (printed V2..V4 lack ldot).")

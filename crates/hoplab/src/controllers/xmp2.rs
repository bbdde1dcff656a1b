//! The Extended MultiPart controller II (x-MP-II, paper 1, Sect. 4, Table 2, Appendix B). At each
//! liftoff it fits an equivalent spring-damper to the stance just ended (k' from its duration,
//! eqs. 27-28; b' from its measured losses, eqs. 29-33), predicts the body's vertical motion over
//! the next stance (eq. 38) and picks the touchdown angle that reaches the commanded apex height
//! (eq. 41, solved numerically; eq. 42's Taylor form is computed beside it), and sets the stance
//! torque from an energy balance (eqs. 43-50). It compensates the slip after touchdown with the
//! maximum negative torque for the previous stance's slip interval, and rejects false liftoffs
//! (contacts shorter than half the leg's natural period, eq. 51).
//!
//! Errata used (shared notes): eq. 31 and 49 integrate velocities squared, eq. 44/46 use
//! (I_l / 2) gammadot^2, and B.6's gammadot_td,est is the vertical touchdown velocity of eq. 36.

use super::{Controller, ControllerRecord, SetPoint, StanceRecord};
use crate::hybrid::root::brent;
use crate::models::detailed_monopod::DetailedMonopod;

/// Which controller: x-MP-II, or the MultiPart controller (MP, Sect. 2(b)) that x-MP-II extends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Variant {
    /// x-MP-II as built here ("energy-balanced"): eq. 41 solved numerically with the measured
    /// liftoff leg length in eq. 39, eqs. 43-44 in full, the leg's ringing energy in E_des, the
    /// next apex energy predicted apex-to-apex, the slip compensation's work subtracted
    /// (docs/paper-deviations.md, "Energies").
    XMp2,
    /// x-MP-II as printed (Table 2): eq. 42 on its physical branch for the touchdown angle (eq. 39
    /// with L), eqs. 45-46 for the energies, eq. 47 as it stands; only the documented errata
    /// (eqs. 31, 44/46, 49, B.6).
    XMp2AsPrinted,
    /// MP: the same prediction with the robot's nominal k' = k, b' = b_l, M' = M (no ground
    /// compliance), the torque from the nominal losses only (the leg and hip dampers), no slip
    /// compensation and no false-liftoff rejection.
    Mp,
}

/// hoplab's departures from Table 2, each a switch (docs/paper-deviations.md, "Energies"): all on
/// in the energy-balanced x-MP-II, all off as printed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Switches {
    /// The touchdown angle from eq. 41 solved numerically (off: eq. 42, Table 2).
    pub eq41: bool,
    /// Eq. 39 with the leg length measured at the last liftoff (off: L).
    pub measured_leg_length: bool,
    /// Eqs. 43-44 in full, the leg's mass included (off: eqs. 45-46).
    pub full_energies: bool,
    /// The leg's ringing energy at the last apex added to E_des.
    pub ringing: bool,
    /// The next apex energy predicted apex-to-apex, the slip compensation's work subtracted (off:
    /// eq. 47 as it stands, an apex energy against a liftoff one).
    pub apex_to_apex: bool,
}

impl Variant {
    /// The switches of each variant.
    pub fn switches(&self) -> Switches {
        let on =
            Switches { eq41: true, measured_leg_length: true, full_energies: true, ringing: true, apex_to_apex: true };
        match self {
            Variant::XMp2 => on,
            Variant::XMp2AsPrinted => Switches {
                eq41: false,
                measured_leg_length: false,
                full_energies: false,
                ringing: false,
                apex_to_apex: false,
            },
            Variant::Mp => Switches { measured_leg_length: false, apex_to_apex: false, ..on },
        }
    }
}

/// x-MP-II's knowledge of the robot (never of the ground).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct XMp2 {
    pub variant: Variant,
    /// The departures from Table 2 in use (the variant's unless overridden).
    pub switches: Switches,
    pub robot: DetailedMonopod,
    set: SetPoint,
    /// Equivalent stiffness k' [N/m] and damping b' [N s/m] (M' = M).
    pub k_eq: f64,
    pub b_eq: f64,
    gamma: f64,
    tau: f64,
    slip: f64,
    /// The previous stance and the prediction's inputs.
    prev: Option<StanceRecord>,
    /// eq. 42's touchdown angle beside the numerical solution of eq. 41, at the last update.
    pub gamma_taylor: f64,
    /// The energy outside eq. 43's ordered apex motion at the last apex, and the whole energy
    /// there [J].
    internal: f64,
    apex_energy: f64,
}

/// What x-MP-II (or MP) planned at a liftoff for the next stride: eq. 42's touchdown angle beside
/// eq. 41's numerical one, and the equivalent k' [N/m], b' [N s/m] of its prediction (eqs. 27, 31).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlanRecord {
    pub gamma_eq42: f64,
    pub k_eq: f64,
    pub b_eq: f64,
}

/// The vertical stance prediction of eq. 38 and its derivative, for touchdown angle gamma.
#[derive(Debug, Clone, Copy)]
pub struct Prediction {
    a1: f64,
    a2: f64,
    a: f64,
    b: f64,
    c1: f64,
    c2: f64,
    w: f64,
    gamma: f64,
    offset: f64,
}

/// The equivalent spring-mass of the stance: M', k', b', the leg length L and gravity g.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Equivalent {
    pub m: f64,
    pub k: f64,
    pub b: f64,
    pub l: f64,
    pub g: f64,
}

impl Prediction {
    /// Eq. 34 with y(0) = L cos gamma (eq. 35), ydot(0) = ydot_td (eq. 36); Appendix B's constants.
    pub fn new(e: &Equivalent, xdot_des: f64, gamma: f64, ydot_td: f64) -> Self {
        let Equivalent { m, k, b, l, g } = *e;
        let w = xdot_des / l;
        let a1 = -b / (2.0 * m);
        let a2 = (4.0 * m * k - b * b).max(0.0).sqrt() / (2.0 * m);
        let den = (k - m * w * w).powi(2) + (b * w).powi(2);
        let a = k * l * (k - m * w * w) / den; // B.3
        let bb = -k * b * xdot_des / den; // B.4
        let offset = m * g / k;
        let c1 = (l - a) * gamma.cos() - bb * gamma.sin() + offset; // B.5
        let c2 = (ydot_td - a * w * gamma.sin() + bb * w * gamma.cos() - c1 * a1) / a2; // B.6
        Self { a1, a2, a, b: bb, c1, c2, w, gamma, offset }
    }
    pub fn y(&self, t: f64) -> f64 {
        let e = (self.a1 * t).exp();
        let ph = self.gamma - self.w * t;
        e * (self.c1 * (self.a2 * t).cos() + self.c2 * (self.a2 * t).sin()) + self.a * ph.cos() + self.b * ph.sin()
            - self.offset
    }
    pub fn ydot(&self, t: f64) -> f64 {
        let e = (self.a1 * t).exp();
        let (c, s) = ((self.a2 * t).cos(), (self.a2 * t).sin());
        let ph = self.gamma - self.w * t;
        e * (self.a1 * (self.c1 * c + self.c2 * s) + self.a2 * (self.c2 * c - self.c1 * s))
            + self.w * (self.a * ph.sin() - self.b * ph.cos())
    }
}

/// Eq. 41 for the touchdown angle: the predicted liftoff velocity (eq. 38 from eqs. 35-36) equals
/// the one that reaches h_des from the estimated liftoff height (eqs. 39-40, the foot at y_ft_lo,
/// the leg at l_lo); the root nearest `near` by Brent's method, or None.
pub fn solve_eq41(
    eq: &Equivalent,
    set: SetPoint,
    y_apex: f64,
    y_ft_lo: f64,
    l_lo: f64,
    dt: f64,
    near: f64,
) -> Option<f64> {
    let (l, g, xd) = (eq.l, eq.g, set.xdot_des);
    let f = |gam: f64| {
        let y_td = l * gam.cos(); // eq. 35
        let ydot_td = -(2.0 * g * (y_apex - y_td).max(0.0)).sqrt(); // eq. 36
        let p = Prediction::new(eq, xd, gam, ydot_td);
        let y_lo = y_ft_lo + l_lo * (gam - xd * dt / l).cos(); // eq. 39
        let ydot_lo_des = (2.0 * g * (set.h_des - y_lo).max(0.0)).sqrt(); // eq. 40
        p.ydot(dt) - ydot_lo_des
    };
    // Scan outwards from `near` for a bracket.
    for i in 1..=60 {
        let d = 0.01 * i as f64;
        for (lo, hi) in [(near - d, near - d + 0.01), (near + d - 0.01, near + d)] {
            let (fl, fh) = (f(lo), f(hi));
            if fl.is_finite() && fh.is_finite() && fl * fh <= 0.0 {
                return brent(f, lo, hi, fl, fh, 1e-12);
            }
        }
    }
    None
}

impl XMp2 {
    /// Before the first stride x-MP-II assumes k' = k, b' = b_l, a stance of half the natural
    /// period (pi sqrt(M / k)), no slip, zero stance torque, and the touchdown angle of a
    /// symmetric stance at the initial speed, asin(xdot0 Delta t_s / (2 L)).
    pub fn new(variant: Variant, robot: DetailedMonopod, xdot0: f64, set: SetPoint) -> Self {
        let dt = std::f64::consts::PI * (robot.body_mass / robot.k).sqrt();
        let gamma = (xdot0 * dt / (2.0 * robot.length)).clamp(-0.9, 0.9).asin();
        Self {
            variant,
            switches: variant.switches(),
            robot,
            set,
            k_eq: robot.k,
            b_eq: robot.leg_damping,
            gamma,
            tau: 0.0,
            slip: 0.0,
            prev: None,
            gamma_taylor: gamma,
            internal: 0.0,
            apex_energy: f64::NAN,
        }
    }

    /// Eq. 41 solved for gamma_td by Brent's method near the previous angle, and eq. 42.
    fn touchdown_angle(&mut self, st: &StanceRecord, dt: f64) -> f64 {
        let r = &self.robot;
        let (m, l, g) = (r.body_mass, r.length, r.gravity);
        let eq = Equivalent { m, k: self.k_eq, b: self.b_eq, l, g };
        let y_apex = st.body_lo[1] + st.body_lo[3].powi(2) / (2.0 * g); // eq. 37
                                                                        // Eq. 39 with the leg length measured at the last liftoff (the DM lifts off when the
                                                                        // ground force vanishes, slightly beyond L), as the paper takes the foot's depth from it.
        let l_lo = if self.switches.measured_leg_length { st.l_lo } else { l };
        self.gamma_taylor = self.eq42(st, dt, y_apex);
        if !self.switches.eq41 {
            return self.gamma_taylor.clamp(-0.9, 0.9); // Table 2: eq. 42
        }
        let best = solve_eq41(&eq, self.set, y_apex, st.y_ft_lo, l_lo, dt, self.gamma);
        best.unwrap_or(self.gamma_taylor).clamp(-0.9, 0.9)
    }

    /// Eq. 42 with Appendix B (B.7-B.21), B.6's rate read as ydot_td,est, on the physical branch.
    fn eq42(&self, st: &StanceRecord, dt: f64, y_apex: f64) -> f64 {
        let r = &self.robot;
        let (m, l, g) = (r.body_mass, r.length, r.gravity);
        let (k, b) = (self.k_eq, self.b_eq);
        let xd = self.set.xdot_des;
        let p = Prediction::new(&Equivalent { m, k, b, l, g }, xd, 0.0, 0.0);
        let (a1, a2, aa, bb) = (p.a1, p.a2, p.a, p.b);
        let e = (a1 * dt).exp();
        let d1 = a1 * e * (a2 * dt).cos() - a2 * e * (a2 * dt).sin(); // B.12
        let d2 = a1 * e * (a2 * dt).sin() + a2 * e * (a2 * dt).cos(); // B.13
        let ph = xd * dt / l;
        let d3 = -aa * xd / l * ph.sin() - bb * xd / l * ph.cos(); // B.14
        let d4 = aa * xd / l * ph.cos() - bb * xd / l * ph.sin(); // B.15
        let q = (2.0 * g * (self.set.h_des - l - st.y_ft_lo)).max(1e-12).sqrt();
        let e1 = q + g * l / q; // B.16
        let e2 = -g * l / q; // B.17
        let (e3, e4) = (e2 * ph.cos(), e2 * ph.sin()); // B.18-B.19
        let s = (2.0 * g * (y_apex - l)).max(1e-12).sqrt();
        let e5 = -s - g * l / s; // B.20
        let e6 = g * l / s; // B.21
        let mg = m * g / k;
        let rho1 = d1 * (l - aa) + d2 / a2 * (bb * xd / l - a1 * (l - aa) + e6) + d3 - e3; // B.10
        let rho2 = -bb * d1 + d2 / a2 * (-aa * xd / l + a1 * bb) + d4 - e4; // B.11
        let rr = e1 + d2 / a2 * (a1 * mg - e5) - d1 * mg; // B.9
        let theta = rho2.atan2(rho1); // B.7
        let big_r = (rho1 * rho1 + rho2 * rho2).sqrt(); // B.8
                                                        // R cos(gamma - theta) = r has two roots, theta +- acos(r / R); eq. 42 prints "+", which
                                                        // lands near pi here; the physical one (matching eq. 41's root) is "-"
                                                        // (docs/paper-deviations.md).
        theta - (rr / big_r).clamp(-1.0, 1.0).acos()
    }
}

impl Controller for XMp2 {
    fn name(&self) -> &'static str {
        match self.variant {
            _ if self.switches != self.variant.switches() => "x-mp-ii-custom",
            Variant::XMp2 => "x-mp-ii",
            Variant::XMp2AsPrinted => "x-mp-ii-as-printed",
            Variant::Mp => "mp",
        }
    }
    fn gamma_td(&self) -> f64 {
        self.gamma
    }
    fn stance_torque(&self) -> f64 {
        self.tau
    }
    fn record(&self) -> ControllerRecord {
        ControllerRecord::XMp2(PlanRecord { gamma_eq42: self.gamma_taylor, k_eq: self.k_eq, b_eq: self.b_eq })
    }
    fn on_apex(&mut self, _body: [f64; 4], energy: f64, ordered: f64) {
        (self.internal, self.apex_energy) = (energy - ordered, energy);
    }
    fn slip_compensation(&self) -> (f64, f64) {
        match self.variant {
            Variant::XMp2 | Variant::XMp2AsPrinted => (self.slip, -self.robot.tau_max),
            Variant::Mp => (0.0, 0.0),
        }
    }
    fn on_liftoff(&mut self, st: &StanceRecord, set: SetPoint) {
        self.set = set;
        let r = self.robot;
        let dt = st.t_liftoff - st.t_touchdown; // eq. 28
        let t_n = 2.0 * std::f64::consts::PI * (r.body_mass / r.k).sqrt(); // eq. 51
        let xmp = self.variant != Variant::Mp;
        if xmp && dt <= 0.5 * t_n {
            return; // a false liftoff: keep gamma_td and tau_s (Table 2)
        }
        let m = r.body_mass;
        let w = std::f64::consts::PI / dt;
        if xmp {
            self.k_eq = w * w * m; // eq. 27
            let dl = (r.length - st.y_min).max(1e-6); // eq. 29 (y_min above the foot's level)
            let losses = st.ground_work + st.friction_work + st.damper_work; // eqs. 32-33
                                                                             // Eq. 31, capped below critical damping so that a2 stays real.
            self.b_eq = (losses / (dl * dl * w * w * dt / 2.0)).min(1.99 * (m * self.k_eq).sqrt());
        }
        // MP predicts its stance with the nominal spring: half its natural period.
        let dt_pred = if xmp { dt } else { 0.5 * t_n };
        self.gamma = self.touchdown_angle(st, dt_pred);
        // MP knows no ground losses: it budgets only for its dampers.
        let (ground, friction) = if xmp { (st.ground_work, st.friction_work) } else { (0.0, 0.0) };
        // Torque from the energy balance (eqs. 45-50).
        let g = r.gravity;
        // Eq. 43 and eq. 44 in full: with m_l / M = 0.125 (Table 4) the leg's share is not
        // negligible, and eqs. 45-46 leave the speed about 12% short (docs/paper-deviations.md).
        let ml = r.leg_mass;
        let e_damp = st.damper_work + st.flight_damper_work; // eq. 49, the whole gait
        let sw = self.switches;
        let (e_des, e_lo) = if sw.full_energies {
            let e_des = 0.5 * (m + ml) * set.xdot_des.powi(2)
                + m * g * set.h_des
                + ml * g * (set.h_des - 0.5 * r.length * self.gamma.cos()); // eq. 43
            (e_des, st.energy_lo) // eq. 44
        } else {
            let [_, y_lo, xd_lo, yd_lo] = st.body_lo;
            let e_lo = 0.5 * m * (xd_lo * xd_lo + yd_lo * yd_lo)
                + 0.5 * r.leg_inertia * st.gammadot_lo.powi(2)
                + m * g * y_lo
                + 0.5 * r.k * (r.length - st.l_lo).powi(2); // eq. 46 (errata: gammadot squared)
            (0.5 * m * set.xdot_des.powi(2) + m * g * set.h_des, e_lo) // eq. 45
        };
        // The leg's ringing at the apex (docs/paper-deviations.md).
        let e_des = if sw.ringing { e_des + self.internal } else { e_des };
        let mut e_ms = (e_des - e_lo) + ground + friction + e_damp - st.flight_actuator_work; // eq. 47
        let sweep = st.gamma_lo - st.gamma_td;
        // Eq. 47 compares an apex energy (E_des) with a liftoff one (E_lo). x-MP-II as built here
        // compares apex with apex: the next apex is predicted from this liftoff plus the energy
        // the last flight gained from liftoff to apex, and the other changes over a gait (ground,
        // dampers, servo) are the last gait's measured ones (docs/paper-deviations.md).
        let mut slip_extra = 0.0;
        if let (true, Some(prev)) = (sw.apex_to_apex, self.prev.filter(|_| self.apex_energy.is_finite())) {
            let gain_up = self.apex_energy - prev.energy_lo; // liftoff j-2 -> apex j-1
            let next_apex = e_lo + gain_up;
            let other = next_apex - self.apex_energy - st.actuator_work; // the last gait without its stance work
            e_ms = e_des - next_apex - other;
            slip_extra = st.actuator_work - st.torque * sweep; // what the slip compensation added
        }
        if sweep.abs() > 1e-6 {
            self.tau = ((e_ms - slip_extra) / sweep).clamp(-r.tau_max, r.tau_max);
            // eq. 50
        }
        self.slip = st.slip_start;
        self.prev = Some(*st);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Eq. 38 solves eq. 34: its initial values are eqs. 35-36 and its residual vanishes.
    #[test]
    fn the_prediction_solves_the_linearised_stance() {
        let (m, k, b, l, g, xd, gam, yd0) = (4.0, 9000.0, 25.0, 0.3, 9.81, 0.8, 0.15, -0.5);
        let p = Prediction::new(&Equivalent { m, k, b, l, g }, xd, gam, yd0);
        assert!((p.y(0.0) - l * gam.cos()).abs() < 1e-12);
        assert!((p.ydot(0.0) - yd0).abs() < 1e-12);
        for t in [0.01, 0.03, 0.07] {
            let h = 1e-5;
            let ydd = (p.y(t + h) - 2.0 * p.y(t) + p.y(t - h)) / (h * h);
            let yd = (p.y(t + h) - p.y(t - h)) / (2.0 * h);
            assert!((yd - p.ydot(t)).abs() < 1e-7, "ydot");
            let res = m * ydd + b * yd + k * p.y(t) - (k * l * (gam - xd * t / l).cos() - m * g);
            assert!(res.abs() < 1e-3 * k * l, "residual {res}");
        }
    }
}

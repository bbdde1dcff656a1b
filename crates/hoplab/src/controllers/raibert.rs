//! Raibert's foot placement (paper 1, Sect. 2(a), eqs. 6-9) with a moderate constant stance
//! torque: the foot is placed ahead of the body by the neutral point plus a speed correction,
//! Delta x_f = xdot_lo Delta t_s / 2 + k_x (xdot_lo - xdot_des) (eq. 8), and the touchdown angle is
//! gamma_td = asin(Delta x_f / L), from the *total* displacement of eq. 8 (eq. 9 prints only the
//! correction; shared notes' errata 3). It regulates the forward speed only.

use super::{Controller, SetPoint, StanceRecord};

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RaibertGains {
    /// Speed gain k_x of eq. 7 [s].
    pub k_x: f64,
    /// The constant stance torque [N m] (negative pushes the body forward: gamma falls in stance).
    pub stance_torque: f64,
}

impl Default for RaibertGains {
    /// hoplab's choice (the paper gives neither): k_x = 0.05 s, tau_s = -0.6 N m.
    fn default() -> Self {
        Self { k_x: 0.05, stance_torque: -0.6 }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Raibert {
    pub gains: RaibertGains,
    pub leg_length: f64,
    set: SetPoint,
    xdot_lo: f64,
    dt_stance: f64,
}

impl Raibert {
    /// Before its first stride it assumes the initial speed as the last liftoff speed and half the
    /// leg spring's natural period, pi sqrt(M / k), as the last stance duration.
    pub fn new(gains: RaibertGains, leg_length: f64, body_mass: f64, k: f64, xdot0: f64, set: SetPoint) -> Self {
        Self { gains, leg_length, set, xdot_lo: xdot0, dt_stance: std::f64::consts::PI * (body_mass / k).sqrt() }
    }
}

impl Controller for Raibert {
    fn name(&self) -> &'static str {
        "raibert"
    }
    fn gamma_td(&self) -> f64 {
        let dx = self.xdot_lo * self.dt_stance / 2.0 + self.gains.k_x * (self.xdot_lo - self.set.xdot_des);
        (dx / self.leg_length).clamp(-0.9, 0.9).asin()
    }
    fn stance_torque(&self) -> f64 {
        self.gains.stance_torque
    }
    fn on_liftoff(&mut self, stance: &StanceRecord, set: SetPoint) {
        self.xdot_lo = stance.body_lo[2];
        self.dt_stance = stance.t_liftoff - stance.t_touchdown;
        self.set = set;
    }
}

//! The MultiPart controller (MP, paper 1, Sect. 2(b), eqs. 10-15) for the Simple Model on rigid
//! ground: the touchdown angle from eq. 41 with the robot's nominal k, b, m_b (eq. 14), and the
//! stance torque from the linearised eq. 1 integrated over the stance (eq. 15), as derived in
//! docs/derivations/mp-controller.md:
//! tau_s = (m_b L / Dt) (xdot_lo - xdot_des - J),
//! J = (ydot_lo* gamma_lo - ydot_td gamma_td) + w (y_lo* - y_td) + g Dt (gamma_td + gamma_lo) / 2,
//! w = xdot_des / L, gamma_lo = gamma_td - w Dt, and y_lo*, ydot_lo* eq. 38 at Dt.

use super::xmp2::{solve_eq41, Equivalent, Prediction};
use super::{Controller, SetPoint, StanceRecord};
use crate::models::simple_monopod::SimpleMonopod;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MpSimple {
    pub robot: SimpleMonopod,
    set: SetPoint,
    gamma: f64,
    tau: f64,
}

impl MpSimple {
    /// Before the first stride: the touchdown angle of a symmetric stance at the initial speed
    /// over half the natural period, and no torque.
    pub fn new(robot: SimpleMonopod, xdot0: f64, set: SetPoint) -> Self {
        let dt = std::f64::consts::PI * (robot.body_mass / robot.k).sqrt();
        Self { robot, set, gamma: (xdot0 * dt / (2.0 * robot.length)).clamp(-0.9, 0.9).asin(), tau: 0.0 }
    }
}

impl Controller for MpSimple {
    fn name(&self) -> &'static str {
        "mp"
    }
    fn gamma_td(&self) -> f64 {
        self.gamma
    }
    fn stance_torque(&self) -> f64 {
        self.tau
    }
    fn on_liftoff(&mut self, st: &StanceRecord, set: SetPoint) {
        self.set = set;
        let r = &self.robot;
        let (m, l, g) = (r.body_mass, r.length, r.gravity);
        let eq = Equivalent { m, k: r.k, b: r.damping, l, g };
        let dt = st.t_liftoff - st.t_touchdown;
        let y_apex = st.body_lo[1] + st.body_lo[3].powi(2) / (2.0 * g); // eq. 37
        if let Some(gam) = solve_eq41(&eq, set, y_apex, 0.0, l, dt, self.gamma) {
            self.gamma = gam.clamp(-0.9, 0.9);
        }
        // Eq. 15 (docs/derivations/mp-controller.md, (d)).
        let w = set.xdot_des / l;
        let (g_td, g_lo) = (self.gamma, self.gamma - w * dt);
        let y_td = l * g_td.cos();
        let ydot_td = -(2.0 * g * (y_apex - y_td).max(0.0)).sqrt();
        let p = Prediction::new(&eq, set.xdot_des, g_td, ydot_td);
        let (y_lo, ydot_lo) = (p.y(dt), p.ydot(dt));
        let j = (ydot_lo * g_lo - ydot_td * g_td) + w * (y_lo - y_td) + g * dt * (g_td + g_lo) / 2.0;
        self.tau = m * l / dt * (st.body_lo[2] - set.xdot_des - j);
    }
}

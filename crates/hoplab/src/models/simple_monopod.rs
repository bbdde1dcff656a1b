//! The Simple Model (SM) of paper 1 (Sect. 2, eqs. 1-5), SI units: a point body m_b on a massless
//! springy leg (k, rest length L, damping b), stance about a revolute foot on rigid ground,
//! ballistic flight. The leg is massless, so the flight servo (eq. 5) has nothing to move: the leg
//! is at the commanded touchdown angle when the foot lands.
//!
//! Stance state [x, y, xdot, ydot] of the body with the foot at (x_f, 0); gamma from the
//! vertical, positive when the foot is ahead of the body: x = x_f - l sin gamma, y = l cos gamma.

use crate::hybrid::{Direction, GuardSpec, Phase};
use crate::params::{non_negative, positive, ParamError};

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimpleMonopod {
    /// Body mass m_b [kg] (Sect. 2: 4).
    pub body_mass: f64,
    /// Leg rest length L [m] (0.30), stiffness k [N/m] (12,000), damping b [N s/m] (3).
    pub length: f64,
    pub k: f64,
    pub damping: f64,
    pub gravity: f64,
}

impl Default for SimpleMonopod {
    fn default() -> Self {
        Self { body_mass: 4.0, length: 0.30, k: 12_000.0, damping: 3.0, gravity: 9.81 }
    }
}

impl SimpleMonopod {
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("body_mass", self.body_mass)?;
        positive("length", self.length)?;
        positive("k", self.k)?;
        non_negative("damping", self.damping)?;
        positive("gravity", self.gravity)?;
        Ok(())
    }

    /// Leg length, its rate, sin and cos of gamma for the body state `s` about the foot at x_f.
    #[inline]
    pub fn leg(&self, x_f: f64, s: &[f64; 4]) -> (f64, f64, f64, f64) {
        let (dx, y) = (s[0] - x_f, s[1]);
        let l = (dx * dx + y * y).sqrt();
        let ld = (dx * s[2] + y * s[3]) / l;
        (l, ld, -dx / l, y / l)
    }

    /// The leg's axial force k (L - l) - b ldot (positive pushes the body away from the foot).
    #[inline]
    pub fn leg_force(&self, x_f: f64, s: &[f64; 4]) -> f64 {
        let (l, ld, _, _) = self.leg(x_f, s);
        self.k * (self.length - l) - self.damping * ld
    }

    /// Eqs. 1-2 with hip torque tau.
    #[inline]
    pub fn stance(&self, x_f: f64, s: &[f64; 4], tau: f64) -> [f64; 4] {
        let (l, ld, sg, cg) = self.leg(x_f, s);
        let f = self.k * (self.length - l) - self.damping * ld;
        let m = self.body_mass;
        [s[2], s[3], (-f * sg - tau * cg / l) / m, (f * cg - tau * sg / l) / m - self.gravity]
    }

    /// Kinetic + potential + spring energy in stance.
    pub fn energy(&self, x_f: f64, s: &[f64; 4]) -> f64 {
        let (l, _, _, _) = self.leg(x_f, s);
        0.5 * self.body_mass * (s[2] * s[2] + s[3] * s[3])
            + self.body_mass * self.gravity * s[1]
            + 0.5 * self.k * (self.length - l).powi(2)
    }
}

/// Stance about the foot at x_f: state [x, y, xdot, ydot, W_d, W_a] (damper and actuator work).
pub struct Stance<'a> {
    pub robot: &'a SimpleMonopod,
    pub x_f: f64,
    pub tau: f64,
}

/// The stance's guards.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StanceGuard {
    /// The leg force falls through 0.
    Liftoff,
    /// The body reaches the ground.
    Fall,
}

impl Phase<6, 2> for Stance<'_> {
    type Guard = StanceGuard;
    const GUARDS: [StanceGuard; 2] = [StanceGuard::Liftoff, StanceGuard::Fall];
    fn derivative(&self, _t: f64, x: &[f64; 6]) -> [f64; 6] {
        let s = [x[0], x[1], x[2], x[3]];
        let d = self.robot.stance(self.x_f, &s, self.tau);
        let (l, ld, sg, cg) = self.robot.leg(self.x_f, &s);
        // Hip power: tau gammadot, gammadot = -(xdot cos g + ydot sin g) / l.
        let gd = -(x[2] * cg + x[3] * sg) / l;
        [d[0], d[1], d[2], d[3], self.robot.damping * ld * ld, self.tau * gd]
    }
    /// [liftoff: the leg force falls through 0, fall: the body reaches the ground].
    fn guards(&self, _t: f64, x: &[f64; 6]) -> [f64; 2] {
        [self.robot.leg_force(self.x_f, &[x[0], x[1], x[2], x[3]]), x[1]]
    }
    fn guard_specs(&self) -> [GuardSpec; 2] {
        [GuardSpec::terminal(Direction::Falling), GuardSpec::terminal(Direction::Falling)]
    }
}

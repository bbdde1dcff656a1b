//! The Detailed Model's continuous modes over compliant ground (paper 1, Sects. 4-5, Appendix A):
//! flight with the PD leg servo (eq. 5) and stance on one impact instance of the ground's normal
//! law (Table 1) with stick-slip friction (eq. 23), each a `Phase` with its named guards. The run
//! that switches between them (and the controller acting at its events) is
//! `analysis::monopod::monopod_run`.
//!
//! State [l, gamma, x_ft, y_ft, ldot, gammadot, xdot_ft, ydot_ft, W_g, W_t, W_d, W_a]: the DM
//! state, then the work absorbed by the ground's normal force (the integral of F_g dp), by
//! friction (-integral of F_t dx_ft), by the leg and hip dampers, and done by the hip actuator.

use crate::ground::contact::{ContactGuard, Instance, Viscoplastic};
use crate::ground::friction::{Friction, Tangential};
use crate::hybrid::{Direction, GuardSpec, Phase};
use crate::models::detailed_monopod::{DetailedMonopod, DmState};

pub type RunState = [f64; 12];

/// A torque saturated at the actuator's limit.
#[inline]
pub fn sat(tau: f64, max: f64) -> f64 {
    tau.clamp(-max, max)
}

pub fn dm_of(x: &RunState) -> DmState {
    let mut d = [0.0; 8];
    d.copy_from_slice(&x[..8]);
    d
}

/// Derivative of the run state from the DM accelerations and the forces.
#[inline]
pub fn run_derivative(r: &DetailedMonopod, x: &RunState, qdd: [f64; 4], tau: f64, f_t: f64, f_g: f64) -> RunState {
    let (ld, gd) = (x[4], x[5]);
    [
        x[4],
        x[5],
        x[6],
        x[7],
        qdd[0],
        qdd[1],
        qdd[2],
        qdd[3],
        -f_g * x[7],
        -f_t * x[6],
        r.leg_damping * ld * ld + r.hip_damping * gd * gd,
        tau * gd,
    ]
}

/// Flight; `crater(x_ft)` is the permanent depth of the struck spot under the foot (0 on fresh
/// ground), so that touchdown is on the crater's free level.
pub struct Flight<'a, C> {
    pub robot: &'a DetailedMonopod,
    /// The leg servo's gains (eq. 5).
    pub kp: f64,
    pub kd: f64,
    pub gamma_td: f64,
    pub crater: C,
}

impl<C> Flight<'_, C> {
    /// The servo's hip torque toward the commanded touchdown angle (eq. 5), saturated.
    #[inline]
    pub fn tau(&self, x: &RunState) -> f64 {
        sat(self.kp * (self.gamma_td - x[1]) - self.kd * x[5], self.robot.tau_max)
    }
}

/// The flight's guards.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FlightGuard {
    /// The foot reaches the ground (its crater's free level).
    Touchdown,
    /// The body's vertical velocity falls through 0 (observed).
    Apex,
    /// The body reaches the ground.
    Fall,
}

impl<C: Fn(f64) -> f64> Phase<12, 3> for Flight<'_, C> {
    type Guard = FlightGuard;
    const GUARDS: [FlightGuard; 3] = [FlightGuard::Touchdown, FlightGuard::Apex, FlightGuard::Fall];
    fn derivative(&self, _t: f64, x: &RunState) -> RunState {
        let r = &self.robot;
        let tau = self.tau(x);
        let qdd = r.accel_free(&dm_of(x), tau, 0.0, 0.0);
        run_derivative(r, x, qdd, tau, 0.0, 0.0)
    }
    /// [touchdown: the foot reaches the ground (its crater's free level), apex: body ydot falls
    /// through 0, fall: the body reaches the ground].
    fn guards(&self, _t: f64, x: &RunState) -> [f64; 3] {
        let b = self.robot.body(&dm_of(x));
        [x[3] + (self.crater)(x[2]), b[3], b[1]]
    }
    fn guard_specs(&self) -> [GuardSpec; 3] {
        [
            GuardSpec::terminal(Direction::Falling),
            GuardSpec::observe(Direction::Falling),
            GuardSpec::terminal(Direction::Falling),
        ]
    }
}

pub struct Stance<'a> {
    pub robot: &'a DetailedMonopod,
    pub law: &'a Viscoplastic,
    pub friction: Friction,
    pub inst: Instance,
    pub tang: Tangential,
    pub tau: f64,
    /// End of the slip compensation (infinite when none).
    pub t_switch: f64,
}

impl Stance<'_> {
    /// The tangential force the ground must supply to hold the foot still here.
    pub fn stick_force(&self, x: &RunState) -> f64 {
        let f_g = self.inst.force(self.law, -x[3], -x[7]);
        self.robot.accel_stick(&dm_of(x), self.tau, f_g).1
    }
    /// Accelerations and the tangential force.
    pub fn dynamics(&self, x: &RunState) -> ([f64; 4], f64, f64) {
        let r = &self.robot;
        let f_g = self.inst.force(self.law, -x[3], -x[7]);
        match self.tang {
            Tangential::Stick => {
                let (a, f_t) = r.accel_stick(&dm_of(x), self.tau, f_g);
                ([a[0], a[1], 0.0, a[2]], f_t, f_g)
            }
            Tangential::Slip(d) => {
                let f_t = self.friction.slip_force(d, f_g);
                (r.accel_free(&dm_of(x), self.tau, f_t, f_g), f_t, f_g)
            }
        }
    }
}

/// The stance's guards.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StanceGuard {
    Contact(ContactGuard),
    /// Stick <-> slip (eq. 23).
    Friction,
    /// The body reaches the ground.
    Fall,
    /// The slip compensation's torque ends.
    CompensationEnd,
}

impl Phase<12, 7> for Stance<'_> {
    type Guard = StanceGuard;
    const GUARDS: [StanceGuard; 7] = [
        StanceGuard::Contact(ContactGuard::Turn),
        StanceGuard::Contact(ContactGuard::FreeLevel),
        StanceGuard::Contact(ContactGuard::RateZero),
        StanceGuard::Contact(ContactGuard::ForcePeak),
        StanceGuard::Friction,
        StanceGuard::Fall,
        StanceGuard::CompensationEnd,
    ];
    fn derivative(&self, _t: f64, x: &RunState) -> RunState {
        let (qdd, f_t, f_g) = self.dynamics(x);
        run_derivative(self.robot, x, qdd, self.tau, f_t, f_g)
    }
    /// [the instance's four guards (penetration p = -y_ft), the friction guard, fall, end of
    /// the slip compensation].
    fn guards(&self, t: f64, x: &RunState) -> [f64; 7] {
        let (qdd, f_t, f_g) = self.dynamics(x);
        let [a, b, c, d] = self.inst.guards(self.law, -x[3], -x[7], -qdd[3]);
        let fr = self.friction.guard(self.tang, x[6], f_g, -f_t);
        [a, b, c, d, fr, self.robot.body(&dm_of(x))[1], t - self.t_switch]
    }
    fn guard_specs(&self) -> [GuardSpec; 7] {
        let [a, b, c, d] = self.inst.guard_specs();
        [
            a,
            b,
            c,
            d,
            Friction::guard_spec(self.tang),
            GuardSpec::terminal(Direction::Falling),
            GuardSpec::terminal(Direction::Rising),
        ]
    }
}

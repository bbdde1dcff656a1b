//! SLIP and dissipative SLIP stance (paper 2, eqs. 5-6).
//!
//! The paper writes the stance in polar coordinates:
//! `rddot = r thetadot^2 + k (1 - r) - cos(theta) - c rdot`,
//! `thetaddot = (sin(theta) - 2 rdot thetadot) / r`.
//! hoplab integrates the same dynamics in Cartesian coordinates of the body relative to the toe,
//! p = (p_y, p_z), which needs no trigonometric function per derivative evaluation
//! (docs/integrator.md):
//! `pddot = F p / r + (tau / r^2) (-p_z, p_y) + (0, -1)`, `F = k (1 - r) - c rdot`, `r = |p|`,
//! `rdot = p . pdot / r`; the hip torque tau (TD-SLIP) acts along e_theta = (-p_z, p_y) / r.
//!
//! The polar form is kept in the tests as a cross-check. Liftoff when the leg force F falls
//! through zero (for c = 0: r = 1 with rdot > 0); a fall when the body reaches the toe's height.

use super::flight::{to_cartesian, to_polar, Cartesian};
use super::{Control, Fall, Leg, Liftoff, Polar, Stance, StanceSample, StanceSamples, T_STANCE_MAX};
use crate::hybrid::{solve, Direction, GuardSpec, NoObserver, Phase, PhaseEnd, SampleEvery, Settings};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slip {
    pub leg: Leg,
}

/// The stance phase of a SLIP leg with an optional hip torque tau(t), in Cartesian coordinates
/// relative to the toe: state [p_y, p_z, pdot_y, pdot_z].
pub(crate) struct SlipStance<F: Fn(f64) -> f64> {
    pub k: f64,
    pub c: f64,
    pub torque: F,
}

/// The stance's guards.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum SlipGuard {
    /// The leg force falls through zero.
    Liftoff,
    /// The body reaches the toe's height.
    Fall,
}

impl<F: Fn(f64) -> f64> SlipStance<F> {
    /// Leg force F = k (1 - r) - c rdot and 1/r (one square root, one division).
    #[inline(always)]
    fn leg_force(&self, x: &[f64; 4]) -> (f64, f64) {
        let r = (x[0] * x[0] + x[1] * x[1]).sqrt();
        let inv_r = 1.0 / r;
        let rd = (x[0] * x[2] + x[1] * x[3]) * inv_r;
        (self.k * (1.0 - r) - self.c * rd, inv_r)
    }
}

impl<F: Fn(f64) -> f64> Phase<4, 2> for SlipStance<F> {
    type Guard = SlipGuard;
    const GUARDS: [SlipGuard; 2] = [SlipGuard::Liftoff, SlipGuard::Fall];
    #[inline]
    fn derivative(&self, t: f64, x: &[f64; 4]) -> [f64; 4] {
        let (f, inv_r) = self.leg_force(x);
        let radial = f * inv_r;
        let tangential = (self.torque)(t) * inv_r * inv_r;
        [x[2], x[3], radial * x[0] - tangential * x[1], radial * x[1] + tangential * x[0] - 1.0]
    }
    #[inline]
    fn guards(&self, _t: f64, x: &[f64; 4]) -> [f64; 2] {
        [self.leg_force(x).0, x[1]]
    }
    fn guard_specs(&self) -> [GuardSpec; 2] {
        [GuardSpec::terminal(Direction::Falling), GuardSpec::terminal(Direction::Falling)]
    }
}

fn cartesian(x: &Polar) -> [f64; 4] {
    let b = to_cartesian(x, 0.0, 0.0);
    [b.y, b.z, b.ydot, b.zdot]
}

fn polar(x: &[f64; 4]) -> Polar {
    to_polar(&Cartesian { y: x[0], z: x[1], ydot: x[2], zdot: x[3] }, 0.0, 0.0)
}

/// Integrates a SLIP-type stance from touchdown to liftoff.
pub(crate) fn integrate_stance<F: Fn(f64) -> f64>(
    phase: &SlipStance<F>,
    x_td: Polar,
    settings: &Settings,
    samples: Option<&mut StanceSamples>,
) -> Result<Liftoff, Fall> {
    let x0 = cartesian(&x_td);
    let end = match samples {
        None => solve(phase, 0.0, x0, T_STANCE_MAX, settings, &mut NoObserver)?,
        Some(out) => {
            let (dt, list) = (out.dt, &mut out.samples);
            let mut sampler = SampleEvery::new(0.0, dt, 0, |t, x: &[f64; 4]| {
                list.push(StanceSample { t, x: polar(x), torque: (phase.torque)(t), dr_act: 0.0 })
            });
            let end = solve(phase, 0.0, x0, T_STANCE_MAX, settings, &mut sampler)?;
            if let PhaseEnd::Event(e) = &end {
                out.samples.push(StanceSample { t: e.t, x: polar(&e.x), torque: (phase.torque)(e.t), dr_act: 0.0 });
            }
            end
        }
    };
    match end {
        PhaseEnd::Event(e) => match e.guard {
            SlipGuard::Liftoff => Ok(Liftoff { t: e.t, x: polar(&e.x) }),
            SlipGuard::Fall => Err(super::stance_fall(&polar(&e.x))),
        },
        PhaseEnd::TimeLimit { .. } => Err(Fall::NoLiftoff { t_max: T_STANCE_MAX }),
    }
}

impl Stance for Slip {
    fn leg(&self) -> Leg {
        self.leg
    }
    fn stance(
        &self,
        x_td: Polar,
        _control: &Control,
        settings: &Settings,
        samples: Option<&mut StanceSamples>,
    ) -> Result<Liftoff, Fall> {
        let phase = SlipStance { k: self.leg.k, c: self.leg.c, torque: |_| 0.0 };
        integrate_stance(&phase, x_td, settings, samples)
    }
}

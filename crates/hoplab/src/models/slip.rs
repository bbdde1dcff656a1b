//! SLIP and dissipative SLIP stance (paper 2, eqs. 5-6), integrated numerically:
//! rddot = r thetadot^2 + k (1 - r) - cos(theta) - c rdot + (torque terms of TD-SLIP, see there),
//! thetaddot = (sin(theta) - 2 rdot thetadot) / r.
//! Liftoff when the leg force k (1 - r) - c rdot falls through zero (for c = 0: r = 1, rdot > 0).

use super::{sample_dense, stance_fall, Control, Fall, Leg, Liftoff, Polar, Stance, StanceSamples, T_STANCE_MAX};
use crate::hybrid::{dopri5::Dopri5, integrate, Direction, GuardSpec, Phase, PhaseEnd, Settings};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slip {
    pub leg: Leg,
}

/// The stance phase of a SLIP leg with an optional hip torque tau(t) (eq. 12 with the
/// Coriolis term of eq. 6; see docs/paper-deviations.md).
pub(crate) struct SlipStance<F: Fn(f64) -> f64> {
    pub k: f64,
    pub c: f64,
    pub torque: F,
}

pub(crate) const LIFTOFF: usize = 0;

impl<F: Fn(f64) -> f64> Phase<4, 2> for SlipStance<F> {
    #[inline]
    fn derivative(&self, t: f64, x: &[f64; 4]) -> [f64; 4] {
        let [r, th, rd, thd] = *x;
        let (s, c) = th.sin_cos();
        let tau = (self.torque)(t);
        [
            rd,
            thd,
            r * thd * thd + self.k * (1.0 - r) - c - self.c * rd,
            (s - 2.0 * rd * thd) / r + tau / (r * r),
        ]
    }
    #[inline]
    fn guards(&self, _t: f64, x: &[f64; 4]) -> [f64; 2] {
        [self.k * (1.0 - x[0]) - self.c * x[2], x[0] * x[1].cos()]
    }
    fn guard_specs(&self) -> [GuardSpec; 2] {
        [GuardSpec::terminal(Direction::Falling), GuardSpec::terminal(Direction::Falling)]
    }
}

/// Integrates a SLIP-type stance from touchdown to liftoff.
pub(crate) fn integrate_stance<F: Fn(f64) -> f64>(
    phase: &SlipStance<F>,
    x_td: Polar,
    settings: &Settings,
    samples: Option<&mut StanceSamples>,
) -> Result<Liftoff, Fall> {
    let end = match samples {
        None => integrate::<Dopri5<4>, _, 4, 2>(phase, 0.0, x_td, T_STANCE_MAX, settings, |_, _, _| {}, |_| {})?,
        Some(out) => {
            let end = integrate::<Dopri5<4>, _, 4, 2>(
                phase,
                0.0,
                x_td,
                T_STANCE_MAX,
                settings,
                |d, ta, tb| sample_dense(out, d, ta, tb, |t, _| ((phase.torque)(t), 0.0)),
                |_| {},
            )?;
            if let PhaseEnd::Event(e) = &end {
                out.samples.push(super::StanceSample { t: e.t, x: e.x, torque: (phase.torque)(e.t), dr_act: 0.0 });
            }
            end
        }
    };
    match end {
        PhaseEnd::Event(e) if e.guard == LIFTOFF => Ok(Liftoff { t: e.t, x: e.x }),
        PhaseEnd::Event(e) => Err(stance_fall(&e.x)),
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

//! A block on a plane with static-plus-Coulomb friction (paper 1, eq. 23): the test bench of the
//! stick and slip phases. The plane is inclined by `incline` (rad, rising along +x), the block
//! may be pushed along x by a sinusoidal force, and the normal force is m g cos(incline).
//!
//! State [x, v] along the plane. Every stick-slip switch is a located event
//! (`ground::friction`), so the switch times can be compared with closed forms.

use crate::ground::friction::{Friction, FrictionGuard, Tangential};
use crate::hybrid::driver::Limits;
use crate::hybrid::{
    simulate, EngineError, Flow, GuardSpec, Hybrid, Jump, Phase, PhaseEnd, Return, SampleEvery, Settings,
};
use crate::params::{finite, non_negative, positive, ParamError};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlidingBlock {
    pub mass: f64,
    pub gravity: f64,
    /// Plane inclination [rad], |incline| < pi/2.
    pub incline: f64,
    pub friction: Friction,
    /// Push along +x: amplitude * sin(omega t) [N].
    pub push_amplitude: f64,
    pub push_omega: f64,
    /// Initial velocity along the plane [m/s].
    pub v0: f64,
}

/// A stick-slip switch: at time t the contact entered `state`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionSwitch {
    pub t: f64,
    pub x: f64,
    pub state: Tangential,
}

impl SlidingBlock {
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("mass", self.mass)?;
        non_negative("gravity", self.gravity)?;
        finite("incline", self.incline)?;
        if self.incline.abs() >= std::f64::consts::FRAC_PI_2 {
            return Err(ParamError::new("incline", self.incline, "must be less than pi/2 in magnitude"));
        }
        finite("push_amplitude", self.push_amplitude)?;
        finite("push_omega", self.push_omega)?;
        finite("v0", self.v0)?;
        self.friction.validate()
    }

    /// The normal force m g cos(incline).
    pub fn normal(&self) -> f64 {
        self.mass * self.gravity * self.incline.cos()
    }

    /// The tangential forces other than friction: gravity down the plane and the push.
    pub fn drive(&self, t: f64) -> f64 {
        self.push_amplitude * (self.push_omega * t).sin() - self.mass * self.gravity * self.incline.sin()
    }

    /// The stick-slip switches until `t_end` (the initial state first, at t = 0).
    pub fn run(&self, t_end: f64, settings: &Settings) -> Result<Vec<FrictionSwitch>, SlideError> {
        Ok(self.run_sampled(t_end, settings, 0.0)?.0)
    }

    /// The switches and, every `dt` seconds (0: none), the block's state and forces.
    pub fn run_sampled(
        &self,
        t_end: f64,
        settings: &Settings,
        dt: f64,
    ) -> Result<(Vec<FrictionSwitch>, Vec<SlideSample>), SlideError> {
        self.validate()?;
        let state = self.friction.state(self.v0, self.normal(), self.drive(0.0));
        let switches = vec![FrictionSwitch { t: 0.0, x: 0.0, state }];
        let mut system = Sliding { block: self, switches, samples: Vec::new(), dt, next: 0 };
        let limits = Limits { t_end, max_jumps: MAX_SWITCHES };
        match simulate(&mut system, state, 0.0, [0.0, self.v0], limits, settings)? {
            Return::JumpLimit { .. } => Err(SlideError::Chattering(MAX_SWITCHES)),
            Return::TimeLimit { .. } | Return::Stopped { .. } => Ok((system.switches, system.samples)),
        }
    }

    /// The friction force on the block in `state` (paper 1, eq. 23): in stick it balances the
    /// drive, in slip it is the Coulomb force against the motion.
    pub fn friction_force(&self, state: Tangential, t: f64) -> f64 {
        match state {
            Tangential::Stick => -self.drive(t),
            Tangential::Slip(d) => self.friction.slip_force(d, self.normal()),
        }
    }
}

/// The block at one sample time.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SlideSample {
    pub t: f64,
    /// Position [m] and velocity [m/s] along the plane.
    pub x: f64,
    pub v: f64,
    /// Push plus gravity along the plane [N].
    pub drive: f64,
    pub friction: f64,
    /// +1 sliding forward, -1 backward, 0 sticking.
    pub slip: i8,
}

/// The block as a hybrid system: one mode per contact state, one guard (the friction switch).
struct Sliding<'a> {
    block: &'a SlidingBlock,
    switches: Vec<FrictionSwitch>,
    samples: Vec<SlideSample>,
    /// Sample step (0: none) and the next sample's index.
    dt: f64,
    next: u64,
}

impl Hybrid<2> for Sliding<'_> {
    type Mode = Tangential;
    type Guard = FrictionGuard;
    type Outcome = std::convert::Infallible;
    type Error = EngineError;
    fn flow(&mut self, state: &Tangential, flow: Flow<'_, 2>) -> Result<PhaseEnd<2, FrictionGuard>, EngineError> {
        let (b, state, samples) = (self.block, *state, &mut self.samples);
        let slip = match state {
            Tangential::Stick => 0,
            Tangential::Slip(d) => d,
        };
        let mut sampler = SampleEvery::new(0.0, self.dt, self.next, |t, x: &[f64; 2]| {
            samples.push(SlideSample {
                t,
                x: x[0],
                v: x[1],
                drive: b.drive(t),
                friction: b.friction_force(state, t),
                slip,
            })
        });
        let end = flow.run(&Slide { block: b, state }, &mut sampler)?;
        self.next = sampler.next;
        Ok(end)
    }
    /// Both the stick and the slip guard end at rest (paper 1, eq. 23).
    fn jump(
        &mut self,
        state: &Tangential,
        _guard: FrictionGuard,
        t: f64,
        x: &mut [f64; 2],
    ) -> Result<Jump<Tangential, std::convert::Infallible>, EngineError> {
        let b = self.block;
        x[1] = 0.0;
        let next = b.friction.switch(*state, b.normal(), b.drive(t));
        self.switches.push(FrictionSwitch { t, x: x[0], state: next });
        Ok(Jump::To(next))
    }
}

const MAX_SWITCHES: usize = 100_000;

#[derive(Debug, thiserror::Error)]
pub enum SlideError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error("numerical failure: {0}")]
    Numerical(#[from] EngineError),
    #[error("more than {0} stick-slip switches: the contact chatters")]
    Chattering(usize),
}

struct Slide<'a> {
    block: &'a SlidingBlock,
    state: Tangential,
}

impl Phase<2, 1> for Slide<'_> {
    type Guard = FrictionGuard;
    const GUARDS: [FrictionGuard; 1] = [FrictionGuard::Switch];
    fn derivative(&self, t: f64, x: &[f64; 2]) -> [f64; 2] {
        match self.state {
            Tangential::Stick => [0.0, 0.0],
            Tangential::Slip(d) => {
                let b = self.block;
                [x[1], (b.drive(t) + b.friction.slip_force(d, b.normal())) / b.mass]
            }
        }
    }
    fn guards(&self, t: f64, x: &[f64; 2]) -> [f64; 1] {
        let b = self.block;
        [b.friction.guard(self.state, x[1], b.normal(), b.drive(t))]
    }
    fn guard_specs(&self) -> [GuardSpec; 1] {
        [Friction::guard_spec(self.state)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hybrid::root::brent;

    const G: f64 = 9.81;

    fn block(incline: f64, amplitude: f64, omega: f64, v0: f64) -> SlidingBlock {
        SlidingBlock {
            mass: 2.0,
            gravity: G,
            incline,
            friction: Friction::new(0.6, 0.5).unwrap(),
            push_amplitude: amplitude,
            push_omega: omega,
            v0,
        }
    }

    /// Launched up an incline, the block stops at t1 = v0 / (g (sin phi + mu_c cos phi)). Below the
    /// friction angle (tan phi < mu_s) it sticks there for good; above it, it turns there and
    /// slides back down with no further switch.
    #[test]
    fn block_on_an_incline_sticks_or_slides_back_at_the_analytic_times() {
        let s = Settings::with_tolerance(1e-12, 1e-12);
        let v0 = 3.0;
        // tan(0.4) = 0.42 < 0.6: it sticks.
        let phi = 0.4;
        let sw = block(phi, 0.0, 0.0, v0).run(5.0, &s).unwrap();
        let t1 = v0 / (G * (phi.sin() + 0.5 * phi.cos()));
        assert_eq!(sw.len(), 2, "{sw:?}");
        assert_eq!(sw[1].state, Tangential::Stick);
        assert!((sw[1].t - t1).abs() < 1e-9, "stick at {} vs {t1}", sw[1].t);
        assert!((sw[1].x - 0.5 * v0 * t1).abs() < 1e-9);
        // tan(0.7) = 0.84 > 0.6: it slides back down.
        let phi = 0.7;
        let sw = block(phi, 0.0, 0.0, v0).run(5.0, &s).unwrap();
        let t1 = v0 / (G * (phi.sin() + 0.5 * phi.cos()));
        assert_eq!(sw.iter().map(|w| w.state).collect::<Vec<_>>(), [Tangential::Slip(1), Tangential::Slip(-1)]);
        assert!((sw[1].t - t1).abs() < 1e-9, "turn at {} vs {t1}", sw[1].t);
        eprintln!("incline: stick/turn times within {:.1e} s of the closed form", (sw[1].t - t1).abs());
    }

    /// A block at rest on flat ground pushed by A sin(w t) with A > mu_s m g: it sticks until the
    /// push reaches mu_s m g (t1 = asin(mu_s m g / A) / w), slips while
    /// m v(t) = A / w (cos w t1 - cos w t) - mu_c m g (t - t1) > 0, sticks again at its root t2 if
    /// the push is inside the cone there, and slips backwards when the push reaches -mu_s m g at
    /// t3 = (pi + asin(mu_s m g / A)) / w.
    #[test]
    fn pushed_block_reproduces_the_analytic_stick_and_slip_times() {
        let (m, a, w) = (2.0, 14.0, 2.0);
        let b = block(0.0, a, w, 0.0);
        let sw = b.run(3.5, &Settings::with_tolerance(1e-12, 1e-12)).unwrap();
        let (fs, fc) = (0.6 * m * G, 0.5 * m * G);
        let t1 = (fs / a).asin() / w;
        let v = |t: f64| (a / w * ((w * t1).cos() - (w * t).cos()) - fc * (t - t1)) / m;
        let (lo, hi) = (t1 + 0.1, 3.0);
        let t2 = brent(v, lo, hi, v(lo), v(hi), 1e-15).unwrap();
        assert!((a * (w * t2).sin()).abs() < fs, "the analytic case sticks at t2");
        let t3 = (std::f64::consts::PI + (fs / a).asin()) / w;
        let states: Vec<_> = sw.iter().map(|s| s.state).collect();
        assert_eq!(
            states[..4],
            [Tangential::Stick, Tangential::Slip(1), Tangential::Stick, Tangential::Slip(-1)],
            "{sw:?}"
        );
        let worst = [(sw[1].t, t1), (sw[2].t, t2), (sw[3].t, t3)]
            .iter()
            .map(|(got, want)| (got - want).abs())
            .fold(0.0, f64::max);
        eprintln!("pushed block: t1 = {t1:.9}, t2 = {t2:.9}, t3 = {t3:.9}; worst error {worst:.1e} s");
        assert!(worst < 1e-6, "worst switch-time error {worst:e} s");
        assert!(worst < 1e-9, "event location is far better than the 1e-6 s acceptance: {worst:e}");
    }

    /// The sampled motion of the pushed block follows the closed form: at rest with the friction
    /// balancing the push inside the static cone until t1, then v(t) of the test above with the
    /// Coulomb force -mu_c N, and the same switches as without sampling.
    #[test]
    fn pushed_block_samples_follow_the_closed_form() {
        let (m, a, w) = (2.0, 14.0, 2.0);
        let b = block(0.0, a, w, 0.0);
        let s = Settings::with_tolerance(1e-12, 1e-12);
        let (sw, samples) = b.run_sampled(3.5, &s, 1e-3).unwrap();
        assert_eq!(sw, b.run(3.5, &s).unwrap(), "sampling changes no switch");
        assert_eq!(samples.len(), 3501, "one sample per ms, both ends included");
        let (fs, fc) = (0.6 * m * G, 0.5 * m * G);
        let (t1, t2) = (sw[1].t, sw[2].t);
        let v = |t: f64| (a / w * ((w * t1).cos() - (w * t).cos()) - fc * (t - t1)) / m;
        let mut worst: f64 = 0.0;
        for p in &samples {
            assert!((p.drive - a * (w * p.t).sin()).abs() < 1e-12);
            if p.t < t1 || (p.t > t2 && p.t < sw[3].t) {
                assert_eq!((p.slip, p.v), (0, 0.0), "at rest at {}", p.t);
                assert!((p.friction + p.drive).abs() < 1e-12 && p.friction.abs() <= fs, "{p:?}");
            } else if p.t > t1 && p.t < t2 {
                assert_eq!(p.slip, 1);
                assert!((p.friction + fc).abs() < 1e-12, "{p:?}");
                worst = worst.max((p.v - v(p.t)).abs());
            }
        }
        eprintln!("sampled slip velocity within {worst:.1e} m/s of the closed form");
        assert!(worst < 1e-9, "{worst:e}");
    }

    #[test]
    fn non_physical_blocks_are_refused() {
        let mut b = block(0.0, 0.0, 0.0, 1.0);
        b.friction.mu_c = 0.9;
        assert!(matches!(b.run(1.0, &Settings::default()), Err(SlideError::Param(e)) if e.field == "mu_c"));
        b = block(0.0, 0.0, 0.0, 1.0);
        b.mass = -1.0;
        assert!(matches!(b.run(1.0, &Settings::default()), Err(SlideError::Param(e)) if e.field == "mass"));
    }
}

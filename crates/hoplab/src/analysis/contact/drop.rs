//! A body dropped onto compliant ground (paper 1, Sect. 3, Fig. 4): free fall in closed form, then
//! the impact with the viscoplastic law of `ground::contact` as a hybrid system (Table 1's
//! algorithm), each switch an event located on the integrator's dense output:
//! - compression (pdot >= 0) ends when pdot falls through 0: the deepest point y_cmax, lambda_r
//!   and the new free level y_e (eq. 22);
//! - restitution ends when the force reaches zero, which is the body reaching the free level
//!   (p = y_e) or the rate factor lambda k_g + b_g pdot reaching 0 (the ground would pull: never
//!   adhesive); or, with the force still positive, when pdot rises through 0: a recompression,
//!   instance i + 1 at the same spot (eq. 19).
//!
//! The state carries the work absorbed by the ground, W = integral of F dp, for the energy balance.

use crate::ground::contact::{ContactGuard, Instance, Spot, Switch, Viscoplastic};
use crate::hybrid::driver::Limits;
use crate::hybrid::observe::each_sample;
use crate::hybrid::{
    simulate, Dense, EngineError, Event, Flow, GuardSpec, Hybrid, Jump, Observer, Phase, PhaseEnd, Return, Settings,
};
use crate::params::{positive, ParamError};

/// A point mass dropped from rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallDrop {
    /// Mass [kg].
    pub mass: f64,
    /// Drop height above the ground's surface [m].
    pub height: f64,
    /// Gravity [m/s^2] (9.81; 0 isolates the contact law).
    pub gravity: f64,
    pub ground: Viscoplastic,
}

/// One sample of the impact.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ImpactSample {
    pub t: f64,
    /// Penetration p [m], positive into the ground.
    pub depth: f64,
    pub velocity: f64,
    pub force: f64,
}

/// What an impact did.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DropOutcome {
    pub impact_velocity: f64,
    /// Upward speed when the force reached zero.
    pub rebound_velocity: f64,
    /// Impact instances after the first at the same spot (eq. 19).
    pub recompressions: u32,
    /// Times the body left the ground (this single-impact drop: 1).
    pub rebounds: u32,
    /// Permanent depth y_e left in the ground [m].
    pub residual_depth: f64,
    pub max_depth: f64,
    pub max_force: f64,
    /// Work absorbed by the ground, the integral of F dp over the impact [J].
    pub energy_lost: f64,
    /// |kinetic + potential change - W| / W over the impact.
    pub energy_balance_error: f64,
    pub impact_duration: f64,
    /// The spot's memory after the impact.
    pub spot: Spot,
    #[serde(skip)]
    pub samples: Vec<ImpactSample>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DropError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error("numerical failure: {0}")]
    Numerical(#[from] EngineError),
    #[error("the impact did not end within {0} s")]
    NoSeparation(f64),
    #[error("more than {0} impact instances at one spot: the contact chatters (Zeno)")]
    Chattering(u32),
}

const MAX_INSTANCES: u32 = 10_000;
/// The longest an impact may last [s] (then `DropError::NoSeparation`).
pub const MAX_IMPACT_TIME: f64 = 10.0;

/// The contact phase of one instance: state [p, pdot, W].
struct Contact<'a> {
    m: f64,
    g: f64,
    ground: &'a Viscoplastic,
    inst: Instance,
}

impl Contact<'_> {
    fn force(&self, x: &[f64; 3]) -> f64 {
        self.inst.force(self.ground, x[0], x[1])
    }
}

impl Phase<3, 4> for Contact<'_> {
    type Guard = ContactGuard;
    const GUARDS: [ContactGuard; 4] = ContactGuard::ALL;
    fn derivative(&self, _t: f64, x: &[f64; 3]) -> [f64; 3] {
        let f = self.force(x);
        [x[1], self.g - f / self.m, f * x[1]]
    }
    fn guards(&self, _t: f64, x: &[f64; 3]) -> [f64; 4] {
        let acc = self.g - self.force(x) / self.m;
        self.inst.guards(self.ground, x[0], x[1], acc)
    }
    fn guard_specs(&self) -> [GuardSpec; 4] {
        self.inst.guard_specs()
    }
}

/// The record of an impact: the force peak and, every `dt` from `t0`, samples (shared by the
/// drops and the hopper).
#[derive(Debug, Clone, PartialEq)]
pub struct ImpactLog {
    pub t0: f64,
    pub dt: f64,
    /// Index of the next sample (t0 + next dt).
    pub next: u64,
    pub max_force: f64,
    pub samples: Vec<ImpactSample>,
}

impl ImpactLog {
    pub fn new(t0: f64, dt: f64) -> Self {
        Self { t0, dt, next: 0, max_force: 0.0, samples: Vec::new() }
    }
    /// An observer of one contact phase writing into this log: `force(x)` is the phase's normal
    /// force and `p` the index of the penetration in the state (its rate follows it).
    pub fn watch<const N: usize, F: Fn(&[f64; N]) -> f64>(&mut self, force: F, p: usize) -> ImpactWatch<'_, F> {
        ImpactWatch { log: self, force, p }
    }
}

/// See [`ImpactLog::watch`].
pub struct ImpactWatch<'a, F> {
    log: &'a mut ImpactLog,
    force: F,
    p: usize,
}

impl<const N: usize, D: Dense<N>, K, F: Fn(&[f64; N]) -> f64> Observer<N, D, K> for ImpactWatch<'_, F> {
    const WANTS_DENSE: bool = true;
    fn step(&mut self, dense: &D, ta: f64, tb: f64) {
        let (log, force, p) = (&mut *self.log, &self.force, self.p);
        each_sample(log.t0, log.dt, &mut log.next, ta, tb, |t| {
            let x = dense.eval(t);
            log.samples.push(ImpactSample { t, depth: x[p], velocity: x[p + 1], force: force(&x) });
        });
        log.max_force = log.max_force.max(force(&dense.eval(tb)));
    }
    fn event(&mut self, e: &Event<N, K>) {
        self.log.max_force = self.log.max_force.max((self.force)(&e.x));
    }
}

/// The impact as a hybrid system: one mode per impact instance (eq. 19), each switch of Table 1
/// a jump.
struct Impact<'a> {
    drop: &'a BallDrop,
    log: ImpactLog,
    max_depth: f64,
    recompressions: u32,
}

impl Hybrid<3> for Impact<'_> {
    type Mode = Instance;
    type Guard = ContactGuard;
    type Outcome = Instance;
    type Error = DropError;
    fn flow(&mut self, inst: &Instance, flow: Flow<'_, 3>) -> Result<PhaseEnd<3, ContactGuard>, DropError> {
        if inst.i > MAX_INSTANCES {
            return Err(DropError::Chattering(MAX_INSTANCES));
        }
        let phase = Contact { m: self.drop.mass, g: self.drop.gravity, ground: &self.drop.ground, inst: *inst };
        Ok(flow.run(&phase, &mut self.log.watch(|x: &[f64; 3]| phase.force(x), 0))?)
    }
    fn jump(
        &mut self,
        inst: &Instance,
        guard: ContactGuard,
        _t: f64,
        x: &mut [f64; 3],
    ) -> Result<Jump<Instance, Instance>, DropError> {
        let mut next = *inst;
        Ok(match next.switch(&self.drop.ground, guard, x[0]) {
            Switch::Restitution => {
                self.max_depth = self.max_depth.max(x[0]);
                Jump::To(next)
            }
            Switch::Recompression => {
                self.recompressions += 1;
                Jump::To(next)
            }
            Switch::ForceZero => Jump::Stop(next),
        })
    }
}

impl BallDrop {
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("mass", self.mass)?;
        crate::params::non_negative("height", self.height)?;
        crate::params::non_negative("gravity", self.gravity)?;
        self.ground.validate()
    }

    /// The drop onto a fresh spot: free fall from `height`, then the impact, sampled every `dt`
    /// seconds from touchdown (0: no samples).
    pub fn run(&self, settings: &Settings, dt: f64) -> Result<DropOutcome, DropError> {
        self.run_on(Spot::default(), settings, dt)
    }

    /// The drop onto a struck spot: the body falls `height` plus the spot's permanent depth and
    /// continues its history (instance impacts + 1, eq. 19).
    pub fn run_on(&self, spot: Spot, settings: &Settings, dt: f64) -> Result<DropOutcome, DropError> {
        self.validate()?;
        let v0 = (2.0 * self.gravity * (self.height + spot.y_e)).sqrt();
        if v0 == 0.0 {
            return Err(ParamError::new(
                "height",
                self.height,
                "the body must reach the ground with some speed: give a height > 0 (and gravity > 0)",
            )
            .into());
        }
        self.impact_on(spot, v0, settings, dt)
    }

    /// The impact on a fresh spot at downward speed `v0` [m/s].
    pub fn impact(&self, v0: f64, settings: &Settings, dt: f64) -> Result<DropOutcome, DropError> {
        self.impact_on(Spot::default(), v0, settings, dt)
    }

    /// The impact on `spot` at downward speed `v0` [m/s], from its free level.
    pub fn impact_on(&self, spot: Spot, v0: f64, settings: &Settings, dt: f64) -> Result<DropOutcome, DropError> {
        self.validate()?;
        positive("impact velocity", v0)?;
        let g = self.gravity;
        let inst = Instance::strike(&self.ground, &spot);
        let p0 = inst.y_ref;
        let mut impact = Impact { drop: self, log: ImpactLog::new(0.0, dt), max_depth: 0.0, recompressions: 0 };
        let limits = Limits { t_end: MAX_IMPACT_TIME, max_jumps: usize::MAX };
        let (inst, t, x) = match simulate(&mut impact, inst, 0.0, [p0, v0, 0.0], limits, settings)? {
            Return::Stopped { outcome, t, x } => (outcome, t, x),
            Return::TimeLimit { .. } | Return::JumpLimit { .. } => {
                return Err(DropError::NoSeparation(MAX_IMPACT_TIME))
            }
        };
        let Impact { log: ImpactLog { max_force, samples, .. }, max_depth, recompressions, .. } = impact;
        let spot = inst.spot();
        let (m, w) = (self.mass, x[2]);
        let rebound = -x[1];
        // Work-energy balance over the impact: from (p0, v0) to (p, -rebound).
        let balance = 0.5 * m * v0 * v0 + m * g * (x[0] - p0) - 0.5 * m * rebound * rebound;
        Ok(DropOutcome {
            impact_velocity: v0,
            rebound_velocity: rebound,
            recompressions,
            rebounds: 1,
            residual_depth: spot.y_e,
            max_depth,
            max_force,
            energy_lost: w,
            energy_balance_error: super::super::energy_balance_error(balance, w, w, 0.0),
            impact_duration: t,
            spot,
            samples,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ground::contact::Lambda;
    use crate::hybrid::root::brent;

    fn reference() -> serde_json::Value {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/reference-values.json");
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
    }

    fn fig4(lambda: f64) -> BallDrop {
        let hc = Viscoplastic::hunt_crossley(8e4, 0.2, 1.5).unwrap();
        BallDrop {
            mass: 1.0,
            height: 0.5,
            gravity: 9.81,
            ground: Viscoplastic { lambda: Lambda::Fixed { compression: 1.0, restitution: lambda }, ..hc },
        }
    }

    /// Paper 1, Fig. 4 against the shared notes' independent values (SciPy).
    #[test]
    fn ball_drop_matches_reference_values() {
        let refv = reference();
        let mut worst: f64 = 0.0;
        for row in refv["viscoplastic_ball_drop"]["rows"].as_array().unwrap() {
            let f = |k: &str| row[k].as_f64().unwrap();
            let out = fig4(f("lambda")).run(&Settings::with_tolerance(1e-12, 1e-14), 0.0).unwrap();
            for (ours, key) in [
                (out.impact_velocity, "v_impact"),
                (out.max_depth, "y_cmax_m"),
                (out.residual_depth, "y_e_m"),
                (out.rebound_velocity, "rebound_velocity_mps"),
                (out.energy_lost, "energy_lost_J"),
                (out.max_force, "max_force_N"),
                (out.impact_duration, "contact_duration_s"),
            ] {
                let rel = (ours - f(key)).abs() / f(key).abs().max(1e-3);
                worst = worst.max(rel);
                assert!(rel < 1e-6, "lambda {}: {key} = {ours} vs {}", f("lambda"), f(key));
            }
            assert!(out.energy_balance_error < 1e-9, "{}", out.energy_balance_error);
        }
        eprintln!("ball drop vs reference values: worst relative difference {worst:.2e}");
    }

    /// Hunt-Crossley without gravity: m v dv/dp = -k p^n (1 + c v) separates, so the exit speed
    /// v_o solves c v_o - ln(1 + c v_o) = c v_i - ln(1 + c v_i) with v_o < 0 (c = b_g / k_g); the
    /// free level stays at 0. The viscoplastic law with lambda_r = lambda_c is the same law.
    #[test]
    fn hunt_crossley_restitution_follows_its_exact_relation() {
        let drop = BallDrop { gravity: 0.0, ..fig4(1.0) };
        let v_i: f64 = 3.0;
        let out = drop.impact(v_i, &Settings::with_tolerance(1e-12, 1e-14), 0.0).unwrap();
        let c = drop.ground.b_g / drop.ground.k_g;
        let h = |v: f64| c * v - (1.0 + c * v).ln();
        let target = h(v_i);
        let v_o =
            brent(|v| h(v) - target, -1.0 / c + 1e-12, -1e-9, h(-1.0 / c + 1e-12) - target, h(-1e-9) - target, 1e-15)
                .unwrap();
        assert!((out.rebound_velocity + v_o).abs() < 1e-8, "{} vs {}", out.rebound_velocity, -v_o);
        assert_eq!(out.residual_depth, 0.0);
        assert_eq!(out.recompressions, 0);
        // Energy lost = the kinetic energy difference.
        let de = 0.5 * (v_i * v_i - v_o * v_o);
        assert!((out.energy_lost - de).abs() < 1e-9 * de);
        // Eq. 20 with a = 0 (lambda_r = lambda_c = 1) is the same law, to the last bit.
        let growth =
            BallDrop { ground: Viscoplastic { lambda: Lambda::Growth { a: 0.0, beta: 1.0 }, ..drop.ground }, ..drop };
        let same = growth.impact(v_i, &Settings::with_tolerance(1e-12, 1e-14), 0.0).unwrap();
        assert_eq!(same.rebound_velocity, out.rebound_velocity);
        assert_eq!(same.energy_lost, out.energy_lost);
    }

    /// Kelvin-Voigt in closed form: m pddot = m g - k p - b pdot from p = 0, pdot = v_i is the
    /// damped oscillator p = p_s + exp(-s t) (A cos w t + B sin w t), p_s = m g / k, s = b / 2m;
    /// the impact ends where the force k p + b pdot falls through zero (before p returns to 0).
    #[test]
    fn kelvin_voigt_impact_matches_the_damped_oscillator() {
        let (m, k, b, g) = (1.0, 8e4, 100.0, 9.81);
        let drop = BallDrop { mass: m, height: 0.5, gravity: g, ground: Viscoplastic::kelvin_voigt(k, b).unwrap() };
        let out = drop.run(&Settings::with_tolerance(1e-12, 1e-14), 0.0).unwrap();
        let v_i = (2.0 * g * 0.5f64).sqrt();
        let (ps, sg) = (m * g / k, b / (2.0 * m));
        let w = (k / m - sg * sg).sqrt();
        let (ca, cb) = (-ps, (v_i - sg * ps) / w);
        let p = |t: f64| ps + (-sg * t).exp() * (ca * (w * t).cos() + cb * (w * t).sin());
        let v = |t: f64| (-sg * t).exp() * ((-sg * ca + w * cb) * (w * t).cos() + (-sg * cb - w * ca) * (w * t).sin());
        let f = |t: f64| k * p(t) + b * v(t);
        let (lo, hi) = (0.5 * std::f64::consts::PI / w, std::f64::consts::PI / w);
        let t_end = brent(f, lo, hi, f(lo), f(hi), 1e-15).unwrap();
        assert!((out.impact_duration - t_end).abs() < 1e-9, "{} vs {t_end}", out.impact_duration);
        assert!((out.rebound_velocity + v(t_end)).abs() < 1e-8, "{} vs {}", out.rebound_velocity, -v(t_end));
        assert_eq!(out.residual_depth, 0.0);
        assert!(out.energy_balance_error < 1e-9, "{}", out.energy_balance_error);
        eprintln!(
            "Kelvin-Voigt: impact {:.9} s (closed form {t_end:.9}), exit speed {:.9} m/s ({:.9})",
            out.impact_duration,
            out.rebound_velocity,
            -v(t_end)
        );
    }

    /// A second drop on a struck spot continues its history: instance 2 compresses from the
    /// crater's free level with lambda_c = lambda_r(1) (eq. 19), so it deepens the crater less
    /// than the first, and its energy balance (from the crater's level) still closes.
    #[test]
    fn repeated_drops_on_a_spot_deepen_its_crater_less_each_time() {
        let hc = Viscoplastic::hunt_crossley(8e4, 0.2, 1.5).unwrap();
        let d = BallDrop {
            mass: 1.0,
            height: 0.2,
            gravity: 9.81,
            ground: Viscoplastic { lambda: Lambda::Growth { a: 1.0, beta: 1.0 }, ..hc },
        };
        let s = Settings::with_tolerance(1e-12, 1e-14);
        let first = d.run(&s, 0.0).unwrap();
        let second = d.run_on(first.spot, &s, 0.0).unwrap();
        let third = d.run_on(second.spot, &s, 0.0).unwrap();
        assert_eq!((first.spot.impacts, second.spot.impacts, third.spot.impacts), (1, 2, 3));
        let d1 = first.residual_depth;
        let (d2, d3) = (second.residual_depth - d1, third.residual_depth - second.residual_depth);
        assert!(d1 > d2 && d2 > d3 && d3 > 0.0, "crater increments {d1} {d2} {d3}");
        assert!(second.energy_balance_error < 1e-9 && third.energy_balance_error < 1e-9);
        assert!(second.impact_velocity > first.impact_velocity, "it falls into the crater");
    }
}

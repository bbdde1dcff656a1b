//! The falling two-body system of paper 1, Sect. 3, Figs. 5-7: an upper mass on a leg spring
//! (stiffness k, rest length L, damping B) over a lower mass (the foot) that strikes viscoplastic
//! ground. Recompressions (the foot turns back down with the ground force still on: instance
//! i + 1 at the same spot) and rebounds (the foot leaves the ground while the system's centre of
//! mass still moves down, and strikes the same spot again) repeat until the foot leaves the ground
//! with the centre of mass moving up: the end of the stance.
//!
//! State [y_u, v_u, p, pdot, W_g, W_d, W_a]: upper height and velocity, the foot's penetration
//! p = -y_l and its rate, the work absorbed by the ground (integral of F dp) and by the leg
//! damper, and the work done by a leg actuator (zero here; `vertical_hopper` thrusts).

use crate::analysis::contact::drop::{DropError, ImpactLog, ImpactSample};
use crate::ground::contact::{ContactGuard, Damping, Instance, Lambda, Spot, Switch, Viscoplastic};
use crate::hybrid::driver::Limits;
use crate::hybrid::{
    simulate, Direction, Flow, GuardSpec, Hybrid, Jump, NoObserver, Phase, PhaseEnd, Return, Settings,
};
use crate::params::{non_negative, positive, ParamError};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoBodyDrop {
    /// Upper mass [kg] (paper 1: 4).
    pub upper: f64,
    /// Lower mass [kg] (paper 1: 0.1).
    pub lower: f64,
    /// Leg spring stiffness [N/m] (12,000) and rest length [m] (0.30).
    pub k: f64,
    pub length: f64,
    /// Leg damping B [N s/m] (the paper does not give it).
    pub damping: f64,
    /// Height of the foot above the ground at release, from rest with the spring at rest [m].
    pub height: f64,
    pub gravity: f64,
    pub ground: Viscoplastic,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TwoBodyOutcome {
    pub recompressions: u32,
    /// Times the foot left the ground before the stance ended.
    pub rebounds: u32,
    /// [start, end] of each rebound: the foot in the air within the stance [s].
    pub rebound_intervals: Vec<[f64; 2]>,
    pub residual_depth: f64,
    pub max_depth: f64,
    pub max_force: f64,
    /// Work absorbed by the ground [J].
    pub energy_lost: f64,
    pub damper_loss: f64,
    /// |mechanical energy lost - (ground + damper work)| / (ground + damper work).
    pub energy_balance_error: f64,
    /// From the first contact to the end of the stance [s].
    pub impact_duration: f64,
    /// The struck spot's memory after the drop (written as its impact instances, `impacts`;
    /// its permanent depth is `residual_depth`).
    /// (A record read back holds the count alone: `report::run` carries the spot beside it.)
    #[serde(rename = "impacts", serialize_with = "impacts", deserialize_with = "spot_of_impacts")]
    pub spot: Spot,
    #[serde(skip)]
    pub samples: Vec<ImpactSample>,
}

fn impacts<S: serde::Serializer>(spot: &Spot, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_u32(spot.impacts)
}

fn spot_of_impacts<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Spot, D::Error> {
    let impacts = <u32 as serde::Deserialize>::deserialize(d)?;
    Ok(Spot { impacts, ..Spot::default() })
}

/// A single body's drop as the one-body case of the two-body outcome: no rebounds of a lower
/// body, no leg damper.
impl From<crate::analysis::contact::drop::DropOutcome> for TwoBodyOutcome {
    fn from(o: crate::analysis::contact::drop::DropOutcome) -> Self {
        TwoBodyOutcome {
            recompressions: o.recompressions,
            rebounds: 0,
            rebound_intervals: Vec::new(),
            residual_depth: o.residual_depth,
            max_depth: o.max_depth,
            max_force: o.max_force,
            energy_lost: o.energy_lost,
            damper_loss: 0.0,
            energy_balance_error: o.energy_balance_error,
            impact_duration: o.impact_duration,
            spot: o.spot,
            samples: o.samples,
        }
    }
}

/// The longest a two-body drop may run from its release [s].
pub const MAX_TIME: f64 = 10.0;
const MAX_INSTANCES: u32 = 10_000;

impl TwoBodyDrop {
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("upper", self.upper)?;
        positive("lower", self.lower)?;
        positive("k", self.k)?;
        positive("length", self.length)?;
        non_negative("leg-damping", self.damping)?;
        positive("height", self.height)?;
        positive("gravity", self.gravity)?;
        self.ground.validate()
    }

    /// Leg length y_u - y_l (y_l = -p) and extension rate.
    pub(crate) fn leg_length(x: &[f64; 7]) -> (f64, f64) {
        (x[0] + x[2], x[1] + x[3])
    }

    /// The state derivative under ground force `f_g` and actuator force `f_a` (along the leg,
    /// pushing the masses apart).
    pub(crate) fn derivative(&self, x: &[f64; 7], f_g: f64, f_a: f64) -> [f64; 7] {
        let (l, ld) = Self::leg_length(x);
        let f_s = self.k * (self.length - l) - self.damping * ld + f_a;
        let g = self.gravity;
        [x[1], f_s / self.upper - g, x[3], (f_s - f_g) / self.lower + g, f_g * x[3], self.damping * ld * ld, f_a * ld]
    }

    /// Kinetic + potential + spring energy.
    pub(crate) fn energy(&self, x: &[f64; 7]) -> f64 {
        let l = x[0] + x[2];
        let g = self.gravity;
        0.5 * self.upper * x[1] * x[1] + 0.5 * self.lower * x[3] * x[3] + self.upper * g * x[0] - self.lower * g * x[2]
            + 0.5 * self.k * (l - self.length).powi(2)
    }

    pub(crate) fn com_velocity(&self, x: &[f64; 7]) -> f64 {
        (self.upper * x[1] - self.lower * x[3]) / (self.upper + self.lower)
    }

    /// Paper 1's set-up of Figs. 5-6 with leg damping `damping`: upper 4 kg, foot 0.1 kg, leg
    /// 12,000 N/m of rest length 0.30 m, dropped from 1 cm on k_g = 1e6 N/m^1.5 (n = 1.5,
    /// c_a = 0.2) with eq. 20, a = 0.5, beta = 1.
    pub fn paper1(damping: f64) -> Self {
        let hc = Viscoplastic {
            k_g: 1e6,
            b_g: 1.5 * 0.2 * 1e6,
            n: 1.5,
            lambda: Lambda::ELASTIC,
            damping: Damping::HuntCrossley,
        };
        TwoBodyDrop {
            upper: 4.0,
            lower: 0.1,
            k: 12_000.0,
            length: 0.30,
            damping,
            height: 0.01,
            gravity: 9.81,
            ground: Viscoplastic { lambda: Lambda::Growth { a: 0.5, beta: 1.0 }, ..hc },
        }
    }

    /// At release: from rest, the foot `height` above the ground and the spring at rest.
    pub(crate) fn release(&self) -> [f64; 7] {
        [self.height + self.length, 0.0, -self.height, 0.0, 0.0, 0.0, 0.0]
    }

    /// The free fall from release to the first contact with a spot of free level `y_e`, in
    /// closed form (the spring stays at rest); returns the contact time twice (now, and the
    /// stance start).
    pub(crate) fn fall(&self, x: &mut [f64; 7], y_e: f64) -> (f64, f64) {
        let t_fall = (2.0 * (self.height + y_e) / self.gravity).sqrt();
        let v = self.gravity * t_fall;
        (x[0], x[1], x[2], x[3]) = (self.length - y_e, -v, y_e, v);
        (t_fall, t_fall)
    }

    /// The drop, its stance sampled every `dt` seconds from the first contact (0: no samples).
    pub fn run(&self, settings: &Settings, dt: f64) -> Result<TwoBodyOutcome, DropError> {
        self.run_on(Spot::default(), settings, dt)
    }

    /// The drop onto a struck spot, continuing its history (eq. 19).
    pub fn run_on(&self, spot: Spot, settings: &Settings, dt: f64) -> Result<TwoBodyOutcome, DropError> {
        self.validate()?;
        let mut x = self.release();
        let e0 = self.energy(&x);
        let (t, t_contact) = self.fall(&mut x, spot.y_e);
        let mut stance = Stance {
            drop: self,
            log: ImpactLog::new(t_contact, dt),
            spot,
            max_depth: 0.0,
            recompressions: 0,
            rebound_intervals: Vec::new(),
            t_off: f64::NAN,
        };
        let limits = Limits { t_end: MAX_TIME, max_jumps: usize::MAX };
        let mode = FootMode::Contact(Instance::strike(&self.ground, &spot));
        let (t, x) = match simulate(&mut stance, mode, t, x, limits, settings)? {
            Return::Stopped { t, x, .. } => (t, x),
            Return::TimeLimit { .. } | Return::JumpLimit { .. } => return Err(DropError::NoSeparation(MAX_TIME)),
        };
        let Stance {
            log: ImpactLog { max_force, samples, .. },
            spot,
            max_depth,
            recompressions,
            rebound_intervals,
            ..
        } = stance;
        let rebounds = rebound_intervals.len() as u32;
        let (w_g, w_d) = (x[4], x[5]);
        let lost = e0 - self.energy(&x);
        Ok(TwoBodyOutcome {
            recompressions,
            rebounds,
            rebound_intervals,
            residual_depth: spot.y_e,
            max_depth,
            max_force,
            energy_lost: w_g,
            damper_loss: w_d,
            energy_balance_error: super::super::energy_balance_error(lost, w_g + w_d, w_g + w_d, 0.0),
            impact_duration: t - t_contact,
            spot,
            samples,
        })
    }
}

struct FootContact<'a> {
    drop: &'a TwoBodyDrop,
    inst: Instance,
}

/// The stance of the two-body system as a hybrid system: the foot on the ground (one mode per
/// impact instance) or in the air between rebounds.
#[derive(Debug, Clone, Copy, PartialEq)]
enum FootMode {
    Contact(Instance),
    Air,
}

/// The guards of both modes.
#[derive(Debug, Clone, Copy, PartialEq)]
enum FootGuard {
    Contact(ContactGuard),
    Air(AirGuard),
}

struct Stance<'a> {
    drop: &'a TwoBodyDrop,
    log: ImpactLog,
    /// The spot's memory at the last force zero.
    spot: Spot,
    max_depth: f64,
    recompressions: u32,
    rebound_intervals: Vec<[f64; 2]>,
    /// When the foot last left the ground.
    t_off: f64,
}

impl Hybrid<7> for Stance<'_> {
    type Mode = FootMode;
    type Guard = FootGuard;
    type Outcome = ();
    type Error = DropError;
    fn flow(&mut self, mode: &FootMode, flow: Flow<'_, 7>) -> Result<PhaseEnd<7, FootGuard>, DropError> {
        Ok(match *mode {
            FootMode::Contact(inst) => {
                if inst.i > MAX_INSTANCES {
                    return Err(DropError::Chattering(MAX_INSTANCES));
                }
                let gr = &self.drop.ground;
                let phase = FootContact { drop: self.drop, inst };
                let watch = &mut self.log.watch(|s: &[f64; 7]| inst.force(gr, s[2], s[3]), 2);
                flow.run(&phase, watch)?.named(FootGuard::Contact)
            }
            FootMode::Air => {
                let air = FootInAir { drop: self.drop, y_e: self.spot.y_e };
                flow.run(&air, &mut NoObserver)?.named(FootGuard::Air)
            }
        })
    }
    fn jump(
        &mut self,
        mode: &FootMode,
        guard: FootGuard,
        t: f64,
        x: &mut [f64; 7],
    ) -> Result<Jump<FootMode, ()>, DropError> {
        let gr = &self.drop.ground;
        Ok(match (*mode, guard) {
            (FootMode::Contact(mut inst), FootGuard::Contact(g)) => match inst.switch(gr, g, x[2]) {
                Switch::Restitution => {
                    self.max_depth = self.max_depth.max(x[2]);
                    Jump::To(FootMode::Contact(inst))
                }
                Switch::Recompression => {
                    self.recompressions += 1;
                    Jump::To(FootMode::Contact(inst))
                }
                Switch::ForceZero => {
                    self.spot = inst.spot();
                    if self.drop.com_velocity(x) > 0.0 {
                        Jump::Stop(()) // the stance is over
                    } else {
                        // A rebound: the foot flies until it strikes the same spot again.
                        self.t_off = t;
                        Jump::To(FootMode::Air)
                    }
                }
            },
            (_, _) => {
                // The foot strikes its spot again (AirGuard::Touchdown).
                self.rebound_intervals.push([self.t_off, t]);
                Jump::To(FootMode::Contact(Instance::strike(gr, &self.spot)))
            }
        })
    }
}

impl Phase<7, 4> for FootContact<'_> {
    type Guard = ContactGuard;
    const GUARDS: [ContactGuard; 4] = ContactGuard::ALL;
    fn derivative(&self, _t: f64, x: &[f64; 7]) -> [f64; 7] {
        self.drop.derivative(x, self.inst.force(&self.drop.ground, x[2], x[3]), 0.0)
    }
    fn guards(&self, t: f64, x: &[f64; 7]) -> [f64; 4] {
        let d = self.derivative(t, x);
        self.inst.guards(&self.drop.ground, x[2], x[3], d[3])
    }
    fn guard_specs(&self) -> [GuardSpec; 4] {
        self.inst.guard_specs()
    }
}

/// The foot off the ground: the terminal guard is its penetration rising through the spot's
/// free level (touchdown); the upper mass's apex (v_u falling through 0) is observed.
pub(crate) struct FootInAir<'a> {
    pub drop: &'a TwoBodyDrop,
    pub y_e: f64,
}

/// The guards of the foot in the air.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum AirGuard {
    /// The foot reaches the spot's free level.
    Touchdown,
    /// The upper mass's apex (observed).
    Apex,
}

impl Phase<7, 2> for FootInAir<'_> {
    type Guard = AirGuard;
    const GUARDS: [AirGuard; 2] = [AirGuard::Touchdown, AirGuard::Apex];
    fn derivative(&self, _t: f64, x: &[f64; 7]) -> [f64; 7] {
        self.drop.derivative(x, 0.0, 0.0)
    }
    fn guards(&self, _t: f64, x: &[f64; 7]) -> [f64; 2] {
        [x[2] - self.y_e, x[1]]
    }
    fn guard_specs(&self) -> [GuardSpec; 2] {
        [GuardSpec::terminal(Direction::Rising), GuardSpec::observe(Direction::Falling)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Paper 1, Fig. 6 reports five recompressions and about 0.45 mm of remaining compression;
    /// with the leg damping of the paper's simple model (b = 3 N s/m, Sect. 2) hoplab finds five
    /// recompressions and 0.28 mm (docs/paper-deviations.md).
    #[test]
    fn two_body_drop_closes_its_energy_balance_and_recompresses() {
        for b in [0.0, 3.0, 10.0] {
            let out = TwoBodyDrop::paper1(b).run(&Settings::with_tolerance(1e-10, 1e-12), 0.0).unwrap();
            assert!(out.energy_balance_error < 1e-6, "B = {b}: {}", out.energy_balance_error);
            assert!(out.residual_depth > 0.0 && out.residual_depth < out.max_depth);
            if b == 3.0 {
                assert_eq!(out.recompressions, 5);
            }
            // Unchanged when the tolerance is tightened 100 times.
            let tight = TwoBodyDrop::paper1(b).run(&Settings::with_tolerance(1e-12, 1e-14), 0.0).unwrap();
            assert_eq!((tight.recompressions, tight.rebounds), (out.recompressions, out.rebounds));
            assert!((tight.residual_depth - out.residual_depth).abs() < 1e-9 * out.residual_depth.max(1e-3));
            eprintln!(
                "B = {b}: {} recompressions, {} rebounds, residual {:.4} mm, max depth {:.4} mm, max force {:.1} N, stance {:.4} s, energy error {:.1e}",
                out.recompressions,
                out.rebounds,
                1e3 * out.residual_depth,
                1e3 * out.max_depth,
                out.max_force,
                out.impact_duration,
                out.energy_balance_error
            );
        }
    }
}

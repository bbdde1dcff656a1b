//! A vertical hopper on stiff compliant ground: the two-body system of `two_body_drop` with a leg
//! actuator that thrusts a fixed stroke after each deepest leg compression, hopping on one spot so
//! that the spot's memory (permanent depth, impact count) carries over from hop to hop. It is the
//! 10 s stiff-contact benchmark of docs/performance.md, with a SciPy peer in bench/scipy_contact.py
//! that implements the same model.
//!
//! Every contact runs the impact instances of Table 1 (paper 1), and ends when the force reaches
//! zero: the foot is then in the air until it strikes the spot's free level again. At each strike
//! the thrust is armed; when the leg starts to extend (ld rises through 0) it pushes with
//! `thrust` newtons along the leg until the leg has extended by `stroke` from there (or the
//! contact ends), so that each hop receives at most thrust * stroke joules.

use crate::analysis::contact::drop::{DropError, ImpactLog, ImpactSample};
use crate::analysis::contact::two_body_drop::{AirGuard, FootInAir, TwoBodyDrop};
use crate::ground::contact::{ContactGuard, GroundMemory, Instance, Switch};
use crate::hybrid::driver::Limits;
use crate::hybrid::{
    simulate, Direction, EventLog, Flow, GuardSpec, Hybrid, Jump, Phase, PhaseEnd, Return, SampleEvery, Settings,
};
use crate::params::{positive, ParamError};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerticalHopper {
    /// The body, leg, ground and release height.
    pub body: TwoBodyDrop,
    /// Actuator force [N].
    pub thrust: f64,
    /// Leg extension over which the thrust acts [m].
    pub stroke: f64,
    /// Simulated time [s].
    pub duration: f64,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HopperOutcome {
    /// Apexes of the upper mass in flight.
    pub hops: u32,
    pub apex_heights: Vec<f64>,
    /// Contacts (strikes), those that ended with the centre of mass rising (liftoffs) and the
    /// others (rebounds).
    pub contacts: u32,
    pub liftoffs: u32,
    pub rebounds: u32,
    pub recompressions: u32,
    /// The spot after the run: its permanent depth [m] and impact instances.
    pub crater_depth: f64,
    pub impacts: u32,
    pub max_force: f64,
    pub ground_work: f64,
    pub damper_work: f64,
    pub actuator_work: f64,
    /// |(E_end - E_0) - (W_a - W_g - W_d)| / (W_a + W_g + W_d).
    pub energy_balance_error: f64,
    /// Phases integrated (each a restart of the integrator at an event).
    pub phases: u32,
    #[serde(skip)]
    pub samples: Vec<ImpactSample>,
    /// Both masses every sample step, in contact and in the air (for the animation page).
    #[serde(skip)]
    pub motion: Vec<HopperSample>,
}

/// The hopper at one sample time: heights above the original surface [m], forces [N].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HopperSample {
    pub t: f64,
    /// Upper mass (body).
    pub body: f64,
    /// Lower mass (foot); negative inside the ground.
    pub foot: f64,
    pub ground_force: f64,
    pub thrust: f64,
    /// The foot on the ground (an impact instance running; the force may be zero at its ends).
    pub contact: bool,
}

/// The thrust's state within one contact.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Thrust {
    Armed,
    /// Pushing until the leg length reaches this.
    On(f64),
    Done,
}

const MAX_PHASES: u32 = 1_000_000;

impl VerticalHopper {
    /// The benchmark of docs/performance.md: the Figs. 5-6 system (B = 3 N s/m) with 60 N of
    /// thrust over 1 cm per hop, for `duration` seconds.
    pub fn benchmark(duration: f64) -> Self {
        Self { body: TwoBodyDrop::paper1(3.0), thrust: 60.0, stroke: 0.01, duration }
    }

    pub fn validate(&self) -> Result<(), ParamError> {
        self.body.validate()?;
        crate::params::non_negative("thrust", self.thrust)?;
        positive("stroke", self.stroke)?;
        if self.stroke >= self.body.length {
            return Err(ParamError::new("stroke", self.stroke, "must be shorter than the leg's rest length"));
        }
        positive("duration", self.duration)?;
        Ok(())
    }

    /// Runs for `duration`, sampling the ground force every `dt` seconds (0: no samples).
    pub fn run(&self, settings: &Settings, dt: f64) -> Result<HopperOutcome, DropError> {
        self.validate()?;
        let b = &self.body;
        let memory = GroundMemory::new(0.0)?;
        let mut x = b.release();
        let e0 = b.energy(&x);
        let (t, _) = b.fall(&mut x, 0.0);
        let out = HopperOutcome {
            hops: 0,
            apex_heights: Vec::new(),
            contacts: 1,
            liftoffs: 0,
            rebounds: 0,
            recompressions: 0,
            crater_depth: 0.0,
            impacts: 0,
            max_force: 0.0,
            ground_work: 0.0,
            damper_work: 0.0,
            actuator_work: 0.0,
            energy_balance_error: 0.0,
            phases: 0,
            samples: Vec::new(),
            motion: Vec::new(),
        };
        // A strike on the spot under the foot (x = 0: the hopper stays on one spot).
        let mode = HopperMode::Contact(Instance::strike(&b.ground, &memory.spot_at(0.0)), Thrust::Armed);
        let mut hopper = Hopping { hopper: self, memory, log: ImpactLog::new(t, dt), motion_next: 0, out };
        let limits = Limits { t_end: self.duration, max_jumps: usize::MAX };
        let x = match simulate(&mut hopper, mode, t, x, limits, settings)? {
            Return::TimeLimit { mode, x, .. } => {
                if let HopperMode::Contact(inst, _) = mode {
                    hopper.memory.record(0.0, inst.spot());
                }
                x
            }
            Return::Stopped { outcome, .. } => match outcome {},
            Return::JumpLimit { .. } => return Err(DropError::Chattering(MAX_PHASES)),
        };
        let Hopping { memory, log, mut out, .. } = hopper;
        (out.max_force, out.samples) = (log.max_force, log.samples);
        let spot = memory.spot_at(0.0);
        (out.crater_depth, out.impacts) = (spot.y_e, spot.impacts);
        (out.ground_work, out.damper_work, out.actuator_work) = (x[4], x[5], x[6]);
        let change = b.energy(&x) - e0;
        out.energy_balance_error =
            super::super::energy_balance_error(change, x[6] - x[4] - x[5], x[4] + x[5] + x[6], e0);
        Ok(out)
    }
}

/// The hopper's modes: the foot on the ground (an impact instance, the thrust's state) or in the air.
#[derive(Debug, Clone, Copy, PartialEq)]
enum HopperMode {
    Contact(Instance, Thrust),
    Air,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum HoppingGuard {
    Contact(ContactGuard),
    /// The leg starts to extend (ld rises through 0): the thrust starts.
    ThrustOn,
    /// The leg has extended by the stroke: the thrust stops.
    ThrustOff,
    Air(AirGuard),
}

/// The run as a hybrid system; counts go into `out` as they happen.
struct Hopping<'a> {
    hopper: &'a VerticalHopper,
    memory: GroundMemory,
    /// Contact samples (times from `log.t0` every `log.dt`).
    log: ImpactLog,
    /// The next motion sample (same grid as `log`, but through the flights too).
    motion_next: u64,
    out: HopperOutcome,
}

impl Hybrid<7> for Hopping<'_> {
    type Mode = HopperMode;
    type Guard = HoppingGuard;
    type Outcome = std::convert::Infallible;
    type Error = DropError;
    fn flow(&mut self, mode: &HopperMode, flow: Flow<'_, 7>) -> Result<PhaseEnd<7, HoppingGuard>, DropError> {
        self.out.phases += 1;
        let b = &self.hopper.body;
        Ok(match *mode {
            HopperMode::Contact(inst, thrust) => {
                if self.out.phases > MAX_PHASES {
                    return Err(DropError::Chattering(MAX_PHASES));
                }
                let phase = HopperContact { hopper: self.hopper, inst, thrust };
                let f_a = if matches!(thrust, Thrust::On(_)) { self.hopper.thrust } else { 0.0 };
                let force = |s: &[f64; 7]| inst.force(&b.ground, s[2], s[3]);
                let motion = &mut self.out.motion;
                let sampler = SampleEvery::new(self.log.t0, self.log.dt, self.motion_next, |t, s: &[f64; 7]| {
                    motion.push(HopperSample {
                        t,
                        body: s[0],
                        foot: -s[2],
                        ground_force: force(s),
                        thrust: f_a,
                        contact: true,
                    })
                });
                let mut observer = (self.log.watch(force, 2), sampler);
                let end = flow.run(&phase, &mut observer)?;
                self.motion_next = observer.1.next;
                end
            }
            HopperMode::Air => {
                let air = FootInAir { drop: b, y_e: self.memory.spot_at(0.0).y_e };
                let motion = &mut self.out.motion;
                let sampler = SampleEvery::new(self.log.t0, self.log.dt, self.motion_next, |t, s: &[f64; 7]| {
                    motion.push(HopperSample {
                        t,
                        body: s[0],
                        foot: -s[2],
                        ground_force: 0.0,
                        thrust: 0.0,
                        contact: false,
                    })
                });
                let mut observer = (EventLog::default(), sampler);
                let end = flow.run(&air, &mut observer)?;
                self.motion_next = observer.1.next;
                let apexes = observer.0;
                for a in &apexes.0 {
                    self.out.hops += 1;
                    self.out.apex_heights.push(a.x[0]);
                }
                end.named(HoppingGuard::Air)
            }
        })
    }
    fn jump(
        &mut self,
        mode: &HopperMode,
        guard: HoppingGuard,
        _t: f64,
        x: &mut [f64; 7],
    ) -> Result<Jump<HopperMode, std::convert::Infallible>, DropError> {
        let (h, b) = (self.hopper, &self.hopper.body);
        let HopperMode::Contact(mut inst, thrust) = *mode else {
            // The foot strikes its spot again (AirGuard::Touchdown): the thrust is armed.
            self.out.contacts += 1;
            return Ok(Jump::To(HopperMode::Contact(
                Instance::strike(&b.ground, &self.memory.spot_at(0.0)),
                Thrust::Armed,
            )));
        };
        Ok(Jump::To(match guard {
            HoppingGuard::ThrustOn => HopperMode::Contact(inst, Thrust::On(TwoBodyDrop::leg_length(x).0 + h.stroke)),
            HoppingGuard::ThrustOff => HopperMode::Contact(inst, Thrust::Done),
            HoppingGuard::Contact(g) => match inst.switch(&b.ground, g, x[2]) {
                Switch::Restitution => HopperMode::Contact(inst, thrust),
                Switch::Recompression => {
                    self.out.recompressions += 1;
                    HopperMode::Contact(inst, thrust)
                }
                Switch::ForceZero => {
                    self.memory.record(0.0, inst.spot());
                    if b.com_velocity(x) > 0.0 {
                        self.out.liftoffs += 1;
                    } else {
                        self.out.rebounds += 1;
                    }
                    HopperMode::Air
                }
            },
            HoppingGuard::Air(_) => HopperMode::Air,
        }))
    }
}

/// The foot on the ground: the instance's four guards, then [ld (thrust on, when armed),
/// l - l_off (thrust off, when on)].
struct HopperContact<'a> {
    hopper: &'a VerticalHopper,
    inst: Instance,
    thrust: Thrust,
}

impl Phase<7, 6> for HopperContact<'_> {
    type Guard = HoppingGuard;
    const GUARDS: [HoppingGuard; 6] = [
        HoppingGuard::Contact(ContactGuard::Turn),
        HoppingGuard::Contact(ContactGuard::FreeLevel),
        HoppingGuard::Contact(ContactGuard::RateZero),
        HoppingGuard::Contact(ContactGuard::ForcePeak),
        HoppingGuard::ThrustOn,
        HoppingGuard::ThrustOff,
    ];
    fn derivative(&self, _t: f64, x: &[f64; 7]) -> [f64; 7] {
        let b = &self.hopper.body;
        let f_a = if matches!(self.thrust, Thrust::On(_)) { self.hopper.thrust } else { 0.0 };
        b.derivative(x, self.inst.force(&b.ground, x[2], x[3]), f_a)
    }
    fn guards(&self, t: f64, x: &[f64; 7]) -> [f64; 6] {
        let d = self.derivative(t, x);
        let [a, b, c, e] = self.inst.guards(&self.hopper.body.ground, x[2], x[3], d[3]);
        let (l, ld) = TwoBodyDrop::leg_length(x);
        let (g4, g5) = match self.thrust {
            Thrust::Armed => (ld, -1.0),
            Thrust::On(l_off) => (-1.0, l - l_off),
            Thrust::Done => (-1.0, -1.0),
        };
        [a, b, c, e, g4, g5]
    }
    fn guard_specs(&self) -> [GuardSpec; 6] {
        let [a, b, c, e] = self.inst.guard_specs();
        [a, b, c, e, GuardSpec::terminal(Direction::Rising), GuardSpec::terminal(Direction::Rising)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hopper keeps hopping on its spot, closes its energy balance with the actuator's work,
    /// and its counts and crater do not change when the tolerance is tightened 100 times.
    #[test]
    fn vertical_hopper_hops_on_its_crater_and_closes_its_energy_balance() {
        let h = VerticalHopper::benchmark(3.0);
        let out = h.run(&Settings::with_tolerance(1e-10, 1e-12), 0.0).unwrap();
        eprintln!(
            "{} hops, {} contacts ({} rebounds), {} recompressions, crater {:.4} mm after {} impacts, apexes {:?}, energy error {:.1e}",
            out.hops,
            out.contacts,
            out.rebounds,
            out.recompressions,
            1e3 * out.crater_depth,
            out.impacts,
            out.apex_heights.iter().rev().take(3).collect::<Vec<_>>(),
            out.energy_balance_error
        );
        assert!(out.hops > 5, "{} hops", out.hops);
        assert!(out.energy_balance_error < 1e-6, "{}", out.energy_balance_error);
        assert!(out.actuator_work <= h.thrust * h.stroke * out.contacts as f64 * (1.0 + 1e-9));
        assert!(out.crater_depth > 0.0 && out.impacts > out.contacts);
        // The motion samples (every 0.1 ms) see each apex to within g dt^2 / 2 and the leg never
        // shorter than the two masses allow; the foot is above ground whenever the force is zero.
        let dt = 1e-4;
        let sampled = h.run(&Settings::with_tolerance(1e-10, 1e-12), dt).unwrap();
        assert_eq!(sampled.motion.len(), ((h.duration - sampled.motion[0].t) / dt).floor() as usize + 1);
        let highest = sampled.motion.iter().map(|m| m.body).fold(f64::MIN, f64::max);
        let apex = sampled.apex_heights.iter().copied().fold(f64::MIN, f64::max);
        assert!(highest <= apex + 1e-12 && apex - highest < 9.81 * dt * dt, "{highest} vs {apex}");
        assert!(sampled.motion.iter().all(|m| m.body > m.foot && (m.contact || m.foot >= -out.crater_depth - 1e-12)));
        assert_eq!(sampled.hops, out.hops);
        let tight = h.run(&Settings::with_tolerance(1e-12, 1e-14), 0.0).unwrap();
        assert_eq!((tight.hops, tight.contacts, tight.recompressions), (out.hops, out.contacts, out.recompressions));
        assert!((tight.crater_depth - out.crater_depth).abs() < 1e-9);
    }
}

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

use super::drop::{DropError, ImpactSample, Recorder};
use super::two_body_drop::{FootInAir, TwoBodyDrop};
use crate::ground::contact::{GroundMemory, Instance, Switch};
use crate::hybrid::dop853::Dop853;
use crate::hybrid::{integrate, Direction, EventLog, GuardSpec, Phase, PhaseEnd, Settings};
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

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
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
        let gr = &b.ground;
        let mut memory = GroundMemory::new(0.0)?;
        let mut x = b.release();
        let e0 = b.energy(&x);
        let (mut t, _) = b.fall(&mut x, 0.0);
        let mut out = HopperOutcome {
            hops: 0,
            apex_heights: Vec::new(),
            contacts: 0,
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
        };
        let mut next_sample = t;
        'strikes: while t < self.duration {
            // A strike on the spot under the foot (x = 0: the hopper stays on one spot).
            let mut inst = Instance::strike(gr, &memory.spot_at(0.0));
            let mut thrust = Thrust::Armed;
            out.contacts += 1;
            loop {
                out.phases += 1;
                if out.phases > MAX_PHASES {
                    return Err(DropError::Chattering(MAX_PHASES));
                }
                let phase = HopperContact { hopper: self, inst, thrust };
                let force = |s: &[f64; 7]| inst.force(gr, s[2], s[3]);
                let mut rec = Recorder {
                    force: &force,
                    p: 2,
                    dt,
                    next: next_sample,
                    max_force: out.max_force,
                    samples: Vec::new(),
                };
                let end = integrate::<Dop853<7>, _, _, 7, 6>(&phase, t, x, self.duration, settings, &mut rec)?;
                (out.max_force, next_sample) = (rec.max_force, rec.next);
                out.samples.append(&mut rec.samples);
                let e = match end {
                    PhaseEnd::Event(e) => e,
                    PhaseEnd::TimeLimit { x: xe, .. } => {
                        x = xe;
                        memory.record(0.0, inst.spot());
                        break 'strikes;
                    }
                };
                (t, x) = (e.t, e.x);
                match e.guard {
                    4 => thrust = Thrust::On(TwoBodyDrop::leg_length(&x).0 + self.stroke),
                    5 => thrust = Thrust::Done,
                    g => match inst.switch(gr, g, x[2]) {
                        Switch::Restitution => {}
                        Switch::Recompression => out.recompressions += 1,
                        Switch::ForceZero => break,
                    },
                }
            }
            memory.record(0.0, inst.spot());
            if b.com_velocity(&x) > 0.0 {
                out.liftoffs += 1;
            } else {
                out.rebounds += 1;
            }
            out.phases += 1;
            let air = FootInAir { drop: b, y_e: memory.spot_at(0.0).y_e };
            let mut apexes = EventLog::default();
            let end = integrate::<Dop853<7>, _, _, 7, 2>(&air, t, x, self.duration, settings, &mut apexes)?;
            for a in &apexes.0 {
                out.hops += 1;
                out.apex_heights.push(a.x[0]);
            }
            (t, x) = match end {
                PhaseEnd::Event(e) => (e.t, e.x),
                PhaseEnd::TimeLimit { t, x } => (t, x),
            };
        }
        let spot = memory.spot_at(0.0);
        (out.crater_depth, out.impacts) = (spot.y_e, spot.impacts);
        (out.ground_work, out.damper_work, out.actuator_work) = (x[4], x[5], x[6]);
        let change = b.energy(&x) - e0;
        out.energy_balance_error = ((change - (x[6] - x[4] - x[5])) / (x[4] + x[5] + x[6])).abs();
        Ok(out)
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
        let tight = h.run(&Settings::with_tolerance(1e-12, 1e-14), 0.0).unwrap();
        assert_eq!((tight.hops, tight.contacts, tight.recompressions), (out.hops, out.contacts, out.recompressions));
        assert!((tight.crater_depth - out.crater_depth).abs() < 1e-9);
    }
}

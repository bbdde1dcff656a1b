//! The Detailed Model hopping over compliant ground (paper 1, Sects. 4-5): flight with the PD leg
//! servo (eq. 5), stance on the ground model of the segment under the foot (normal contact of
//! Table 1 with ground memory, stick-slip friction of eq. 23), and a controller that acts at the
//! stride events (liftoff, apex, touchdown). Every switch is a located event: touchdown, the
//! impact instances' compression / restitution / recompression / force zero, stick <-> slip,
//! apex, and a fall (the body reaching the ground).
//!
//! State [l, gamma, x_ft, y_ft, ldot, gammadot, xdot_ft, ydot_ft, W_g, W_t, W_d, W_a]: the DM
//! state, then the work absorbed by the ground's normal force (the integral of F_g dp), by
//! friction (-integral of F_t dx_ft), by the leg and hip dampers, and done by the hip actuator.

use crate::controllers::{Controller, SetPoint, StanceRecord};
use crate::ground::compliant::GroundType;
use crate::ground::contact::{GroundMemory, Instance, Spot, Switch, Viscoplastic};
use crate::ground::friction::{Friction, Tangential};
use crate::hybrid::dop853::Dop853;
use crate::hybrid::{integrate, Direction, EngineError, GuardSpec, Phase, PhaseEnd, Settings};
use crate::models::detailed_monopod::{DetailedMonopod, DmState};
use crate::params::ParamError;

pub type RunState = [f64; 12];

/// A stretch of ground along x: [x_start, x_end) with its type.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GroundSegment {
    pub x_start: f64,
    pub ground: GroundType,
}

/// One stride of the record: the apex that ends it and the stance before it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StrideRow {
    pub stride: u32,
    pub t_apex: f64,
    pub apex_height: f64,
    pub forward_speed: f64,
    /// The segment (index) the stance was on.
    pub segment: usize,
    pub h_des: f64,
    pub xdot_des: f64,
    /// The touchdown angle the controller chose at this stance's liftoff for the next stride
    /// (eq. 41 solved numerically for MP and x-MP-II), and eq. 42's Taylor form beside it.
    pub gamma_next: f64,
    pub gamma_next_eq42: f64,
    /// The equivalent k' [N/m] and b' [N s/m] of the next stride's prediction (eqs. 27, 31).
    pub k_eq_next: f64,
    pub b_eq_next: f64,
    #[serde(flatten)]
    pub stance: StanceRecord,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MonopodRun {
    pub controller: &'static str,
    /// |(E_end - E_0) - (W_a - W_g - W_t - W_d)| / (W_a + W_g + W_t + W_d) over the run.
    pub energy_balance_error: f64,
    pub strides: Vec<StrideRow>,
    /// Why the run ended early, if it did.
    pub fell: Option<String>,
    pub ground_memory: GroundMemory,
    /// Largest |torque| applied [N m].
    pub max_torque: f64,
    /// Samples every `sample_dt` if asked.
    #[serde(skip)]
    pub samples: Vec<Sample>,
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error("numerical failure: {0}")]
    Numerical(#[from] EngineError),
}

/// The run: robot, ground segments (sorted by x_start, the first from -infinity), flight servo
/// gains, and the set point by stride (`schedule(stride)`).
pub struct Monopod<'a> {
    pub robot: DetailedMonopod,
    pub segments: &'a [GroundSegment],
    pub kp: f64,
    pub kd: f64,
    pub footprint: f64,
    /// Time-series sampling interval [s] (0: none).
    pub sample_dt: f64,
}

#[inline]
fn sat(tau: f64, max: f64) -> f64 {
    tau.clamp(-max, max)
}

impl Monopod<'_> {
    pub fn segment_at(&self, x: f64) -> usize {
        self.segments.iter().rposition(|s| s.x_start <= x).unwrap_or(0)
    }

    /// Runs `strides` strides from the apex body state (x = 0, height h0, speed xdot0), the leg at
    /// the controller's touchdown angle and rest length.
    pub fn run(
        &self,
        controller: &mut dyn Controller,
        schedule: &dyn Fn(usize, u32) -> SetPoint,
        h0: f64,
        xdot0: f64,
        strides: u32,
        settings: &Settings,
    ) -> Result<MonopodRun, RunError> {
        self.robot.validate()?;
        for s in self.segments {
            s.ground.validate()?;
        }
        let r = &self.robot;
        let mut memory = GroundMemory::new(self.footprint)?;
        let dm = r.from_body([0.0, h0, xdot0, 0.0], r.length, controller.gamma_td());
        let mut x: RunState = [0.0; 12];
        x[..8].copy_from_slice(&dm);
        let e0 = r.energy(&dm);
        let mut t = 0.0;
        let mut out = MonopodRun {
            controller: controller.name(),
            energy_balance_error: 0.0,
            strides: Vec::new(),
            fell: None,
            ground_memory: memory.clone(),
            max_torque: 0.0,
            samples: Vec::new(),
        };
        let mut set = schedule(self.segment_at(0.0), 0);
        let mut stride = 0u32;
        let mut last_stance = StanceRecord::default();
        let mut last_segment = 0usize;
        let mut stanced = false;
        let mut w_lo = [0.0f64; 4];
        let mut next_gamma = (f64::NAN, f64::NAN);
        let mut next_sample = 0.0;
        let mut next_eq = (f64::NAN, f64::NAN);
        let t_end = T_END;
        'run: while stride < strides {
            // Flight: PD servo to gamma_td until touchdown.
            let gamma_td = controller.gamma_td();
            let flight = Flight { m: self, gamma_td, crater: |xf: f64| memory.spot_at(xf).y_e };
            let forces = |s: &RunState| (flight.tau(s), 0.0, 0.0);
            let mut log = Watch {
                robot: r,
                y_min: f64::INFINITY,
                events: Vec::new(),
                dt: self.sample_dt,
                next: &mut next_sample,
                samples: &mut out.samples,
                forces,
                stance: false,
            };
            let end = integrate::<Dop853<12>, _, _, 12, 3>(&flight, t, x, t_end, settings, &mut log)?;
            for e in &std::mem::take(&mut log.events) {
                if e.guard == 1 {
                    let d = dm_of(&e.x);
                    let b = r.body(&d);
                    let (m, ml, g) = (r.body_mass, r.leg_mass, r.gravity);
                    let ordered = 0.5 * (m + ml) * (b[2] * b[2] + b[3] * b[3])
                        + m * g * b[1]
                        + ml * g * (b[1] - 0.5 * d[0] * d[1].cos());
                    controller.on_apex(b, r.energy(&d), ordered);
                    if stanced {
                        stride += 1;
                        out.strides.push(StrideRow {
                            stride,
                            t_apex: e.t,
                            apex_height: b[1],
                            forward_speed: b[2],
                            segment: last_segment,
                            h_des: set.h_des,
                            xdot_des: set.xdot_des,
                            gamma_next: next_gamma.0,
                            gamma_next_eq42: next_gamma.1,
                            k_eq_next: next_eq.0,
                            b_eq_next: next_eq.1,
                            stance: last_stance,
                        });
                        stanced = false;
                        if stride >= strides {
                            break 'run;
                        }
                    }
                }
            }
            let e = match end {
                PhaseEnd::Event(e) => e,
                PhaseEnd::TimeLimit { .. } => break,
            };
            (t, x) = (e.t, e.x);
            if e.guard == 2 {
                out.fell = Some(format!("the body reached the ground in flight at t = {t:.3} s"));
                break;
            }
            // Touchdown on the segment under the foot.
            let seg = self.segment_at(x[2]);
            last_segment = seg;
            let ground = self.segments[seg].ground;
            let law = ground.normal.compliant("the monopod (rigid ground: use the simple model)")?;
            let x_spot = x[2];
            let tau_s = sat(controller.stance_torque(), r.tau_max);
            let mut rec = StanceRecord {
                gamma_cmd: gamma_td,
                torque: tau_s,
                t_touchdown: t,
                body_td: r.body(&dm_of(&x)),
                gamma_td: x[1],
                y_min: f64::INFINITY,
                instances: 1,
                ..Default::default()
            };
            let w0 = [x[8], x[9], x[10], x[11]];
            (rec.flight_damper_work, rec.flight_actuator_work) = (x[10] - w_lo[2], x[11] - w_lo[3]);
            let comp = controller.slip_compensation();
            out.max_torque =
                out.max_torque.max(tau_s.abs()).max(if comp.0 > 0.0 { sat(comp.1, r.tau_max).abs() } else { 0.0 });
            let spot = memory.spot_at(x_spot);
            let watch = (&mut next_sample, &mut out.samples);
            match self.stance(&ground, &law, spot, tau_s, comp, &mut rec, &mut t, &mut x, settings, watch)? {
                StanceEnd::Liftoff(s) => memory.record(x_spot, s),
                StanceEnd::Fell(why) => {
                    out.fell = Some(why);
                    break 'run;
                }
                StanceEnd::TimeLimit => break 'run,
            }
            rec.t_liftoff = t;
            rec.body_lo = r.body(&dm_of(&x));
            rec.gamma_lo = x[1];
            rec.y_ft_lo = x[3];
            (rec.l_lo, rec.ldot_lo, rec.gammadot_lo) = (x[0], x[4], x[5]);
            rec.energy_lo = r.energy(&dm_of(&x));
            w_lo = [x[8], x[9], x[10], x[11]];
            (rec.ground_work, rec.friction_work, rec.damper_work, rec.actuator_work) =
                (x[8] - w0[0], x[9] - w0[1], x[10] - w0[2], x[11] - w0[3]);
            set = schedule(self.segment_at(x[2]), stride);
            controller.on_liftoff(&rec, set);
            next_gamma = (controller.gamma_td(), controller.gamma_taylor());
            next_eq = controller.equivalent();
            last_stance = rec;
            stanced = true;
        }
        out.ground_memory = memory;
        let (w_g, w_t, w_d, w_a) = (x[8], x[9], x[10], x[11]);
        let change = r.energy(&dm_of(&x)) - e0;
        out.energy_balance_error = ((change - (w_a - w_g - w_t - w_d)) / (w_a + w_g + w_t + w_d)).abs();
        Ok(out)
    }
    /// One stance from touchdown at (t, x) on `spot` with stance torque `tau_s` and slip
    /// compensation (duration, torque): impact instances, stick-slip, until the normal force
    /// vanishes. Updates t, x and the record's slip times, instances and lowest body height.
    #[allow(clippy::too_many_arguments)]
    pub fn stance(
        &self,
        ground: &GroundType,
        law: &Viscoplastic,
        spot: Spot,
        tau_s: f64,
        (slip_dt, slip_tau): (f64, f64),
        rec: &mut StanceRecord,
        t: &mut f64,
        x: &mut RunState,
        settings: &Settings,
        (next_sample, samples): (&mut f64, &mut Vec<Sample>),
    ) -> Result<StanceEnd, RunError> {
        let r = &self.robot;
        let slip_tau = sat(slip_tau, r.tau_max);
        let mut inst = Instance::strike(law, &spot);
        let mut compensating = slip_dt > 0.0;
        let t_comp_end = *t + slip_dt;
        let mut tang = ground.friction.state(x[6], 0.0, 0.0);
        let mut slip_since = if matches!(tang, Tangential::Slip(_)) { Some(*t) } else { None };
        let mut first_stick = true;
        let mut switches = 0u32;
        loop {
            switches += 1;
            if switches > 100_000 {
                return Ok(StanceEnd::Fell(format!(
                    "stance chattering at t = {:.4} s (more than 100,000 switches)",
                    *t
                )));
            }
            if tang == Tangential::Stick {
                x[6] = 0.0;
            }
            let tau = if compensating { slip_tau } else { tau_s };
            let t_switch = if compensating { t_comp_end } else { f64::INFINITY };
            let phase = Stance { m: self, law, friction: ground.friction, inst, tang, tau, t_switch };
            let forces = |s: &RunState| {
                let (_, f_t, f_g) = phase.dynamics(s);
                (phase.tau, f_g, f_t)
            };
            let mut obs = Watch {
                robot: r,
                y_min: rec.y_min,
                events: Vec::new(),
                dt: self.sample_dt,
                next: &mut *next_sample,
                samples: &mut *samples,
                forces,
                stance: true,
            };
            let end = integrate::<Dop853<12>, _, _, 12, 7>(&phase, *t, *x, T_END, settings, &mut obs)?;
            rec.y_min = obs.y_min;
            let PhaseEnd::Event(e) = end else { return Ok(StanceEnd::TimeLimit) };
            (*t, *x) = (e.t, e.x);
            let p = -x[3];
            match e.guard {
                0..=3 => match inst.switch(law, e.guard, p) {
                    Switch::Restitution => {}
                    Switch::Recompression => {
                        rec.recompressions += 1;
                        rec.instances += 1;
                    }
                    Switch::ForceZero => break,
                },
                4 => {
                    let f_n = inst.force(law, p, -x[7]);
                    let f_par = -phase.stick_force(x);
                    let next = ground.friction.switch(tang, f_n, f_par);
                    if let (Some(t0), Tangential::Stick) = (slip_since, next) {
                        rec.slip_time += *t - t0;
                        if first_stick {
                            rec.slip_start = *t - rec.t_touchdown;
                            first_stick = false;
                        }
                        slip_since = None;
                    }
                    if matches!(next, Tangential::Slip(_)) && slip_since.is_none() {
                        slip_since = Some(*t);
                    }
                    tang = next;
                    rec.friction_switches += 1;
                }
                5 => return Ok(StanceEnd::Fell(format!("the body reached the ground in stance at t = {:.3} s", *t))),
                _ => compensating = false,
            }
        }
        if let Some(t0) = slip_since {
            rec.slip_time += *t - t0;
        }
        Ok(StanceEnd::Liftoff(inst.spot()))
    }
}

/// How a stance ended.
#[derive(Debug, Clone, PartialEq)]
pub enum StanceEnd {
    /// The normal force vanished: the spot's memory after the stance.
    Liftoff(Spot),
    Fell(String),
    TimeLimit,
}

const T_END: f64 = 1e3;

fn dm_of(x: &RunState) -> DmState {
    let mut d = [0.0; 8];
    d.copy_from_slice(&x[..8]);
    d
}

/// Derivative of the run state from the DM accelerations and the forces.
#[inline]
fn run_derivative(r: &DetailedMonopod, x: &RunState, qdd: [f64; 4], tau: f64, f_t: f64, f_g: f64) -> RunState {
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
struct Flight<'a, 'b, C> {
    m: &'a Monopod<'b>,
    gamma_td: f64,
    crater: C,
}

impl<C> Flight<'_, '_, C> {
    #[inline]
    fn tau(&self, x: &RunState) -> f64 {
        sat(self.m.kp * (self.gamma_td - x[1]) - self.m.kd * x[5], self.m.robot.tau_max)
    }
}

impl<C: Fn(f64) -> f64> Phase<12, 3> for Flight<'_, '_, C> {
    fn derivative(&self, _t: f64, x: &RunState) -> RunState {
        let r = &self.m.robot;
        let tau = self.tau(x);
        let qdd = r.accel_free(&dm_of(x), tau, 0.0, 0.0);
        run_derivative(r, x, qdd, tau, 0.0, 0.0)
    }
    /// [touchdown: the foot reaches the ground (its crater's free level), apex: body ydot falls
    /// through 0, fall: the body reaches the ground].
    fn guards(&self, _t: f64, x: &RunState) -> [f64; 3] {
        let b = self.m.robot.body(&dm_of(x));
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

struct Stance<'a, 'b> {
    m: &'a Monopod<'b>,
    law: &'a Viscoplastic,
    friction: Friction,
    inst: Instance,
    tang: Tangential,
    tau: f64,
    /// End of the slip compensation (infinite when none).
    t_switch: f64,
}

impl Stance<'_, '_> {
    /// The tangential force the ground must supply to hold the foot still here.
    fn stick_force(&self, x: &RunState) -> f64 {
        let f_g = self.inst.force(self.law, -x[3], -x[7]);
        self.m.robot.accel_stick(&dm_of(x), self.tau, f_g).1
    }
    /// Accelerations and the tangential force.
    fn dynamics(&self, x: &RunState) -> ([f64; 4], f64, f64) {
        let r = &self.m.robot;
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

impl Phase<12, 7> for Stance<'_, '_> {
    fn derivative(&self, _t: f64, x: &RunState) -> RunState {
        let (qdd, f_t, f_g) = self.dynamics(x);
        run_derivative(&self.m.robot, x, qdd, self.tau, f_t, f_g)
    }
    /// [the instance's four guards (penetration p = -y_ft), the friction guard, fall, end of
    /// the slip compensation].
    fn guards(&self, t: f64, x: &RunState) -> [f64; 7] {
        let (qdd, f_t, f_g) = self.dynamics(x);
        let [a, b, c, d] = self.inst.guards(self.law, -x[3], -x[7], -qdd[3]);
        let fr = self.friction.guard(self.tang, x[6], f_g, -f_t);
        [a, b, c, d, fr, self.m.robot.body(&dm_of(x))[1], t - self.t_switch]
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

/// One time-series sample of a run.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Sample {
    pub t: f64,
    pub body_x: f64,
    pub body_y: f64,
    pub gamma: f64,
    pub l: f64,
    pub foot_xdot: f64,
    /// Hip torque [N m], normal and tangential ground forces [N].
    pub torque: f64,
    pub f_normal: f64,
    pub f_tangential: f64,
    pub stance: bool,
}

/// Watches a phase: the lowest body height, the non-terminal events (apexes), and samples every
/// `dt` (0: none) with the phase's torque and forces.
struct Watch<'a, F> {
    robot: &'a DetailedMonopod,
    y_min: f64,
    events: Vec<crate::hybrid::Event<12>>,
    dt: f64,
    next: &'a mut f64,
    samples: &'a mut Vec<Sample>,
    forces: F,
    stance: bool,
}

impl<D: crate::hybrid::Dense<12>, F: Fn(&RunState) -> (f64, f64, f64)> crate::hybrid::Observer<12, D> for Watch<'_, F> {
    const WANTS_DENSE: bool = true;
    fn step(&mut self, dense: &D, ta: f64, tb: f64) {
        for t in [0.5 * (ta + tb), tb] {
            self.y_min = self.y_min.min(self.robot.body(&dm_of(&dense.eval(t)))[1]);
        }
        if self.dt > 0.0 {
            while *self.next <= tb {
                let x = dense.eval(*self.next);
                let b = self.robot.body(&dm_of(&x));
                let (torque, f_normal, f_tangential) = (self.forces)(&x);
                self.samples.push(Sample {
                    t: *self.next,
                    body_x: b[0],
                    body_y: b[1],
                    gamma: x[1],
                    l: x[0],
                    foot_xdot: x[6],
                    torque,
                    f_normal,
                    f_tangential,
                    stance: self.stance,
                });
                *self.next += self.dt;
            }
        }
    }
    fn event(&mut self, e: &crate::hybrid::Event<12>) {
        self.events.push(*e);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::raibert::{Raibert, RaibertGains};

    fn stiff() -> [GroundSegment; 1] {
        [GroundSegment { x_start: f64::NEG_INFINITY, ground: GroundType::preset("stiff").unwrap() }]
    }

    /// Raibert's controller on stiff ground holds the commanded speed (it does not regulate
    /// height); the run's energy balance closes with ground, friction, damper and actuator work;
    /// the torque stays within tau_max; each stance has located slips and recompressions.
    #[test]
    fn raibert_on_stiff_ground_holds_its_speed_and_closes_the_energy_balance() {
        let segs = stiff();
        let m = Monopod {
            robot: DetailedMonopod::default(),
            segments: &segs,
            kp: 150.0,
            kd: 2.4,
            footprint: 0.01,
            sample_dt: 0.0,
        };
        let set = SetPoint { h_des: 0.32, xdot_des: 0.8 };
        let mut c = Raibert::new(RaibertGains { k_x: 0.05, stance_torque: -2.0 }, 0.3, 4.0, 12_000.0, 1.0, set);
        let run = m.run(&mut c, &|_, _| set, 0.32, 1.0, 30, &Settings::with_tolerance(1e-9, 1e-11)).unwrap();
        assert!(run.fell.is_none(), "{:?}", run.fell);
        assert_eq!(run.strides.len(), 30);
        let last = run.strides.last().unwrap();
        eprintln!(
            "Raibert, stiff ground: stride 30 apex {:.4} m, speed {:.4} m/s, slip {:.4} s, {} instances; energy balance {:.1e}",
            last.apex_height, last.forward_speed, last.stance.slip_time, last.stance.instances, run.energy_balance_error
        );
        assert!((last.forward_speed - 0.8).abs() < 0.01 * 0.8, "{}", last.forward_speed);
        assert!(run.energy_balance_error < 1e-6, "{}", run.energy_balance_error);
        assert!(run.max_torque <= m.robot.tau_max);
        assert!(run.strides.iter().all(|s| s.stance.slip_time > 0.0 && s.stance.ground_work > 0.0));
        // The foot strikes new spots every stride: the ground memory holds them all.
        assert!(run.ground_memory.spots.len() >= 30);
    }
}

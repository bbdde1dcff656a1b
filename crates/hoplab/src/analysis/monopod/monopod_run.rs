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

use crate::controllers::{Controller, ControllerRecord, SetPoint, StanceRecord};
use crate::ground::compliant::GroundType;
use crate::ground::contact::{GroundMemory, Instance, Spot, Switch, Viscoplastic};
use crate::ground::friction::{Friction, Tangential};
use crate::hybrid::driver::Limits;
use crate::hybrid::{
    simulate, Dense, EngineError, Event, EventLog, Flow, Hybrid, Jump, Observer, PhaseEnd, Return, SampleEvery,
    Settings,
};
use crate::models::detailed_monopod::DetailedMonopod;
use crate::params::ParamError;

pub use crate::models::monopod_phases::{dm_of, Flight, FlightGuard, RunState, Stance, StanceGuard};

/// A stretch of ground along x: [x_start, x_end) with its type.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GroundSegment {
    pub x_start: f64,
    pub ground: GroundType,
}

/// One stride of the record: the apex that ends it and the stance before it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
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
    /// (eq. 41 solved numerically for MP and x-MP-II).
    pub gamma_next: f64,
    /// The controller's own record of that plan (x-MP-II, MP: eq. 42's angle, k', b').
    pub plan: ControllerRecord,
    #[serde(flatten)]
    pub stance: StanceRecord,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MonopodRun {
    pub controller: String,
    /// |(E_end - E_0) - (W_a - W_g - W_t - W_d)| / (W_a + W_g + W_t + W_d) over the run.
    pub energy_balance_error: f64,
    pub strides: Vec<StrideRow>,
    /// Why the run ended early, if it did.
    pub fell: Option<MonopodFall>,
    pub ground_memory: GroundMemory,
    /// Largest |torque| applied [N m].
    pub max_torque: f64,
    /// Samples every `sample_dt` if asked.
    #[serde(skip)]
    pub samples: Vec<Sample>,
}

/// Why a monopod run ended before its strides.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, thiserror::Error)]
#[serde(tag = "code", rename_all = "snake_case")]
pub enum MonopodFall {
    #[error("the body reached the ground in flight at t = {t:.3} s")]
    GroundInFlight { t: f64 },
    #[error("the body reached the ground in stance at t = {t:.3} s")]
    GroundInStance { t: f64 },
    #[error("stance chattering at t = {t:.4} s (more than {switches} switches)")]
    StanceChattering { t: f64, switches: u32 },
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

use crate::models::monopod_phases::sat;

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
        let memory = GroundMemory::new(self.footprint)?;
        let dm = r.from_body([0.0, h0, xdot0, 0.0], r.length, controller.gamma_td());
        let mut x: RunState = [0.0; 12];
        x[..8].copy_from_slice(&dm);
        let e0 = r.energy(&dm);
        let set = schedule(self.segment_at(0.0), 0);
        let mut out = MonopodRun {
            controller: controller.name().to_string(),
            energy_balance_error: 0.0,
            strides: Vec::new(),
            fell: None,
            ground_memory: GroundMemory::new(self.footprint)?,
            max_torque: 0.0,
            samples: Vec::new(),
        };
        let mut hop = Hopping::new(self, controller, schedule, set, strides, memory);
        let x_end = if strides == 0 {
            x
        } else {
            let mode = MonopodMode::Flight { gamma_td: hop.controller.gamma_td() };
            match simulate(&mut hop, mode, 0.0, x, Limits { t_end: T_END, max_jumps: usize::MAX }, settings)? {
                Return::Stopped { outcome, x, .. } => {
                    out.fell = match outcome {
                        HopEnd::Fell(f) => Some(f),
                        HopEnd::Strides | HopEnd::Liftoff(_) => None,
                    };
                    x
                }
                Return::TimeLimit { x, .. } | Return::JumpLimit { x, .. } => x,
            }
        };
        (out.strides, out.ground_memory, out.max_torque, out.samples) =
            (hop.rows, hop.memory, hop.max_torque, hop.samples);
        let (w_g, w_t, w_d, w_a) = (x_end[8], x_end[9], x_end[10], x_end[11]);
        let change = r.energy(&dm_of(&x_end)) - e0;
        out.energy_balance_error =
            super::super::energy_balance_error(change, w_a - w_g - w_t - w_d, w_a + w_g + w_t + w_d, e0);
        Ok(out)
    }

    /// One stance from touchdown at (t, x) on `spot` of ground segment `segment` with stance
    /// torque `tau_s` and slip compensation (duration, torque): impact instances, stick-slip,
    /// until the normal force vanishes. Updates t, x and the record's slip times, instances,
    /// lowest body height and works.
    #[allow(clippy::too_many_arguments)]
    pub fn stance(
        &self,
        segment: usize,
        spot: Spot,
        tau_s: f64,
        compensation: (f64, f64),
        rec: &mut StanceRecord,
        t: &mut f64,
        x: &mut RunState,
        settings: &Settings,
    ) -> Result<StanceEnd, RunError> {
        let mut passive = Passive;
        let none = SetPoint { h_des: f64::NAN, xdot_des: f64::NAN };
        let schedule = |_: usize, _: u32| none;
        let memory = GroundMemory::new(self.footprint)?;
        let mut hop = Hopping::new(self, &mut passive, &schedule, none, 0, memory);
        hop.single_stance = true;
        hop.rec = *rec;
        let mode = hop.touch_down(segment, spot, tau_s, compensation, *t, x)?;
        let end = simulate(&mut hop, mode, *t, *x, Limits { t_end: T_END, max_jumps: usize::MAX }, settings)?;
        *rec = hop.rec;
        Ok(match end {
            Return::Stopped { outcome, t: te, x: xe } => {
                (*t, *x) = (te, xe);
                match outcome {
                    HopEnd::Fell(f) => StanceEnd::Fell(f),
                    HopEnd::Liftoff(spot) => StanceEnd::Liftoff(spot),
                    HopEnd::Strides => StanceEnd::TimeLimit,
                }
            }
            Return::TimeLimit { t: te, x: xe, .. } | Return::JumpLimit { t: te, x: xe, .. } => {
                (*t, *x) = (te, xe);
                StanceEnd::TimeLimit
            }
        })
    }
}

/// Paper 1, Fig. 9: x-MP-II's prediction of the body's vertical motion over a stance (eq. 38,
/// with the k', b', touchdown angle and stance time it chose at the previous liftoff) against the
/// simulated motion, and the predicted liftoff height and velocity (eqs. 39-40) beside the actual
/// ones, for stride 10 (or the last).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PredictionCheck {
    pub stride: u32,
    pub liftoff_height_predicted: f64,
    pub liftoff_height_actual: f64,
    pub liftoff_velocity_predicted: f64,
    pub liftoff_velocity_actual: f64,
    /// Eq. 38 itself at the predicted stance time.
    pub liftoff_height_eq38: f64,
    pub liftoff_velocity_eq38: f64,
    /// (time from touchdown [s], body height [m]): eq. 38, and the simulation's samples.
    #[serde(skip)]
    pub predicted: Vec<(f64, f64)>,
    #[serde(skip)]
    pub simulated: Vec<(f64, f64)>,
}

impl MonopodRun {
    /// The ground segment where the run fell: that of its last stride (the first segment when it
    /// fell before completing one), or None when it did not fall.
    pub fn fell_segment(&self) -> Option<usize> {
        self.fell.map(|_| self.strides.last().map_or(0, |s| s.segment))
    }

    /// The Fig. 9 check of this run's x-MP-II (or MP) plan; None without samples, without
    /// three strides, or for a controller that keeps no plan.
    pub fn prediction_check(&self, robot: &DetailedMonopod) -> Option<PredictionCheck> {
        use crate::controllers::xmp2::{Equivalent, Prediction};
        if self.samples.is_empty() || self.strides.len() < 3 {
            return None;
        }
        let k = self.strides.len().min(10) - 2;
        let (prev, next) = (&self.strides[k], &self.strides[k + 1]);
        let ControllerRecord::XMp2(plan) = prev.plan else { return None };
        let (g, l) = (robot.gravity, robot.length);
        let st = &prev.stance;
        let dt = st.t_liftoff - st.t_touchdown;
        let y_apex = st.body_lo[1] + st.body_lo[3].powi(2) / (2.0 * g);
        let gam = prev.gamma_next;
        let ydot_td = -(2.0 * g * (y_apex - l * gam.cos()).max(0.0)).sqrt();
        let eq = Equivalent { m: robot.body_mass, k: plan.k_eq, b: plan.b_eq, l, g };
        let p = Prediction::new(&eq, next.xdot_des, gam, ydot_td);
        let t0 = next.stance.t_touchdown;
        let y_lo_pred = st.y_ft_lo + st.l_lo * (gam - next.xdot_des * dt / l).cos(); // eq. 39
        let yd_lo_pred = (2.0 * g * (next.h_des - y_lo_pred).max(0.0)).sqrt(); // eq. 40
        let simulated = self
            .samples
            .iter()
            .filter(|x| x.t >= t0 && x.t <= next.stance.t_liftoff)
            .map(|x| (x.t - t0, x.body_y))
            .collect();
        let n = 200;
        let predicted = (0..=n).map(|i| dt * i as f64 / n as f64).map(|t| (t, p.y(t))).collect();
        Some(PredictionCheck {
            stride: next.stride,
            liftoff_height_predicted: y_lo_pred,
            liftoff_height_actual: next.stance.body_lo[1],
            liftoff_velocity_predicted: yd_lo_pred,
            liftoff_velocity_actual: next.stance.body_lo[3],
            liftoff_height_eq38: p.y(dt),
            liftoff_velocity_eq38: p.ydot(dt),
            predicted,
            simulated,
        })
    }
}

/// A controller that changes nothing (for a lone stance).
struct Passive;
impl Controller for Passive {
    fn name(&self) -> &'static str {
        "none"
    }
    fn gamma_td(&self) -> f64 {
        0.0
    }
    fn stance_torque(&self) -> f64 {
        0.0
    }
    fn on_liftoff(&mut self, _stance: &StanceRecord, _set: SetPoint) {}
}

/// How a stance ended.
#[derive(Debug, Clone, PartialEq)]
pub enum StanceEnd {
    /// The normal force vanished: the spot's memory after the stance.
    Liftoff(Spot),
    Fell(MonopodFall),
    TimeLimit,
}

/// Switches in one stance after which it chatters.
const MAX_STANCE_SWITCHES: u32 = 100_000;

/// The run's modes: flight toward the commanded touchdown angle (eq. 5), or stance in one impact
/// instance and one friction state, with the slip compensation's torque on or off.
#[derive(Debug, Clone, Copy, PartialEq)]
enum MonopodMode {
    Flight { gamma_td: f64 },
    Stance { inst: Instance, tang: Tangential, compensating: bool },
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum HopGuard {
    Flight(FlightGuard),
    Stance(StanceGuard),
    /// The commanded strides are done (at an apex).
    Strides,
    /// The stance switched more than `MAX_STANCE_SWITCHES` times.
    Chattering,
}

/// How the run stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
enum HopEnd {
    Strides,
    /// A lone stance lifted off, leaving the spot's memory.
    Liftoff(Spot),
    Fell(MonopodFall),
}

/// The stance in progress: its ground, torques and bookkeeping.
#[derive(Debug, Clone, Copy)]
struct StanceCtx {
    segment: usize,
    law: Viscoplastic,
    friction: Friction,
    tau_s: f64,
    slip_tau: f64,
    t_comp_end: f64,
    slip_since: Option<f64>,
    first_stick: bool,
    switches: u32,
    /// The work integrals at touchdown.
    w0: [f64; 4],
}

impl StanceCtx {
    /// The hip torque: the slip compensation's while it lasts, then the stance torque.
    fn torque(&self, compensating: bool) -> f64 {
        if compensating {
            self.slip_tau
        } else {
            self.tau_s
        }
    }
}

/// The run as a hybrid system: the controller acts at the jumps (touchdown, liftoff) and at the
/// apexes observed in flight.
struct Hopping<'m, 'c> {
    m: &'m Monopod<'m>,
    controller: &'c mut dyn Controller,
    schedule: &'c dyn Fn(usize, u32) -> SetPoint,
    set: SetPoint,
    strides: u32,
    memory: GroundMemory,
    /// Stop at the first liftoff (a lone stance).
    single_stance: bool,
    stride: u32,
    stanced: bool,
    rows: Vec<StrideRow>,
    rec: StanceRecord,
    last_stance: StanceRecord,
    ctx: Option<StanceCtx>,
    x_spot: f64,
    w_lo: [f64; 4],
    next_gamma: f64,
    next_plan: ControllerRecord,
    max_torque: f64,
    samples: Vec<Sample>,
    next_sample: u64,
}

impl<'m, 'c> Hopping<'m, 'c> {
    fn new(
        m: &'m Monopod<'m>,
        controller: &'c mut dyn Controller,
        schedule: &'c dyn Fn(usize, u32) -> SetPoint,
        set: SetPoint,
        strides: u32,
        memory: GroundMemory,
    ) -> Self {
        Self {
            m,
            controller,
            schedule,
            set,
            strides,
            memory,
            single_stance: false,
            stride: 0,
            stanced: false,
            rows: Vec::new(),
            rec: StanceRecord::default(),
            last_stance: StanceRecord::default(),
            ctx: None,
            x_spot: 0.0,
            w_lo: [0.0; 4],
            next_gamma: f64::NAN,
            next_plan: ControllerRecord::None,
            max_torque: 0.0,
            samples: Vec::new(),
            next_sample: 0,
        }
    }

    /// Touchdown on `segment` at `spot`: the stance's context and its first mode.
    fn touch_down(
        &mut self,
        segment: usize,
        spot: Spot,
        tau_s: f64,
        (slip_dt, slip_tau): (f64, f64),
        t: f64,
        x: &RunState,
    ) -> Result<MonopodMode, RunError> {
        let ground = self.m.segments[segment].ground;
        let law = ground.normal.compliant("the monopod (rigid ground: use the simple model)")?;
        let tang = ground.friction.state(x[6], 0.0, 0.0);
        self.ctx = Some(StanceCtx {
            segment,
            law,
            friction: ground.friction,
            tau_s,
            slip_tau: sat(slip_tau, self.m.robot.tau_max),
            t_comp_end: t + slip_dt,
            slip_since: if matches!(tang, Tangential::Slip(_)) { Some(t) } else { None },
            first_stick: true,
            switches: 0,
            w0: [x[8], x[9], x[10], x[11]],
        });
        self.x_spot = x[2];
        Ok(MonopodMode::Stance { inst: Instance::strike(&law, &spot), tang, compensating: slip_dt > 0.0 })
    }

    /// The apexes of a flight: the controller sees each; the stride after a stance ends at it.
    /// Returns the apex at which the commanded strides are done.
    fn apexes(&mut self, events: &[Event<12, FlightGuard>]) -> Option<Event<12, FlightGuard>> {
        let r = &self.m.robot;
        for e in events {
            let d = dm_of(&e.x);
            let b = r.body(&d);
            let (m, ml, g) = (r.body_mass, r.leg_mass, r.gravity);
            let ordered =
                0.5 * (m + ml) * (b[2] * b[2] + b[3] * b[3]) + m * g * b[1] + ml * g * (b[1] - 0.5 * d[0] * d[1].cos());
            self.controller.on_apex(b, r.energy(&d), ordered);
            if self.stanced {
                self.stride += 1;
                self.rows.push(StrideRow {
                    stride: self.stride,
                    t_apex: e.t,
                    apex_height: b[1],
                    forward_speed: b[2],
                    segment: self.last_stance_segment(),
                    h_des: self.set.h_des,
                    xdot_des: self.set.xdot_des,
                    gamma_next: self.next_gamma,
                    plan: self.next_plan,
                    stance: self.last_stance,
                });
                self.stanced = false;
                if self.stride >= self.strides {
                    return Some(*e);
                }
            }
        }
        None
    }

    fn last_stance_segment(&self) -> usize {
        self.ctx.map_or(0, |c| c.segment)
    }

    /// Liftoff: the stance's record completed, the controller's next stride.
    fn lift_off(&mut self, inst: &Instance, t: f64, x: &RunState) {
        let r = &self.m.robot;
        let Some(ctx) = self.ctx.as_mut() else { return };
        let rec = &mut self.rec;
        if let Some(t0) = ctx.slip_since.take() {
            rec.slip_time += t - t0;
        }
        self.memory.record(self.x_spot, inst.spot());
        rec.t_liftoff = t;
        rec.body_lo = r.body(&dm_of(x));
        rec.gamma_lo = x[1];
        rec.y_ft_lo = x[3];
        (rec.l_lo, rec.ldot_lo, rec.gammadot_lo) = (x[0], x[4], x[5]);
        rec.energy_lo = r.energy(&dm_of(x));
        self.w_lo = [x[8], x[9], x[10], x[11]];
        let w0 = ctx.w0;
        (rec.ground_work, rec.friction_work, rec.damper_work, rec.actuator_work) =
            (x[8] - w0[0], x[9] - w0[1], x[10] - w0[2], x[11] - w0[3]);
        if self.single_stance {
            return;
        }
        self.set = (self.schedule)(self.m.segment_at(x[2]), self.stride);
        self.controller.on_liftoff(rec, self.set);
        (self.next_gamma, self.next_plan) = (self.controller.gamma_td(), self.controller.record());
        self.last_stance = *rec;
        self.stanced = true;
    }
}

impl Hybrid<12> for Hopping<'_, '_> {
    type Mode = MonopodMode;
    type Guard = HopGuard;
    type Outcome = HopEnd;
    type Error = RunError;
    fn flow(&mut self, mode: &MonopodMode, flow: Flow<'_, 12>) -> Result<PhaseEnd<12, HopGuard>, RunError> {
        let m = self.m;
        let r = &m.robot;
        let (dt, next) = (m.sample_dt, self.next_sample);
        match *mode {
            MonopodMode::Flight { gamma_td } => {
                let memory = &self.memory;
                let flight =
                    Flight { robot: r, kp: m.kp, kd: m.kd, gamma_td, crater: |xf: f64| memory.spot_at(xf).y_e };
                let samples = &mut self.samples;
                let sampler = SampleEvery::new(0.0, dt, next, |t, x: &RunState| {
                    samples.push(sample(r, t, x, (flight.tau(x), 0.0, 0.0), false))
                });
                let mut obs = (sampler, EventLog::default());
                let end = flow.run(&flight, &mut obs)?;
                let (sampler, log) = obs;
                self.next_sample = sampler.next;
                if let Some(e) = self.apexes(&log.0) {
                    return Ok(PhaseEnd::Event(e.named(|_| HopGuard::Strides)));
                }
                Ok(end.named(HopGuard::Flight))
            }
            MonopodMode::Stance { inst, tang, compensating } => {
                let Some(ctx) = self.ctx.as_mut() else { unreachable!("a stance starts at a touchdown") };
                ctx.switches += 1;
                if ctx.switches > MAX_STANCE_SWITCHES {
                    return Ok(PhaseEnd::Event(Event { guard: HopGuard::Chattering, t: flow.t, x: flow.x }));
                }
                let mut flow = flow;
                if tang == Tangential::Stick {
                    flow.x[6] = 0.0;
                }
                let tau = ctx.torque(compensating);
                let t_switch = if compensating { ctx.t_comp_end } else { f64::INFINITY };
                let phase = Stance { robot: r, law: &ctx.law, friction: ctx.friction, inst, tang, tau, t_switch };
                let samples = &mut self.samples;
                let sampler = SampleEvery::new(0.0, dt, next, |t, x: &RunState| {
                    let (_, f_t, f_g) = phase.dynamics(x);
                    samples.push(sample(r, t, x, (phase.tau, f_g, f_t), true))
                });
                let mut obs = (sampler, Lowest { robot: r, y_min: self.rec.y_min });
                let end = flow.run(&phase, &mut obs)?;
                let (sampler, lowest) = obs;
                (self.next_sample, self.rec.y_min) = (sampler.next, lowest.y_min);
                Ok(end.named(HopGuard::Stance))
            }
        }
    }

    fn jump(
        &mut self,
        mode: &MonopodMode,
        guard: HopGuard,
        t: f64,
        x: &mut RunState,
    ) -> Result<Jump<MonopodMode, HopEnd>, RunError> {
        let r = &self.m.robot;
        let fell = |f| Ok(Jump::Stop(HopEnd::Fell(f)));
        match (*mode, guard) {
            (_, HopGuard::Strides) => Ok(Jump::Stop(HopEnd::Strides)),
            (_, HopGuard::Chattering) => fell(MonopodFall::StanceChattering { t, switches: MAX_STANCE_SWITCHES }),
            (_, HopGuard::Flight(FlightGuard::Fall)) => fell(MonopodFall::GroundInFlight { t }),
            (_, HopGuard::Stance(StanceGuard::Fall)) => fell(MonopodFall::GroundInStance { t }),
            (MonopodMode::Flight { gamma_td }, _) => {
                // Touchdown on the segment under the foot.
                let segment = self.m.segment_at(x[2]);
                let tau_s = sat(self.controller.stance_torque(), r.tau_max);
                self.rec = StanceRecord {
                    gamma_cmd: gamma_td,
                    torque: tau_s,
                    t_touchdown: t,
                    body_td: r.body(&dm_of(x)),
                    gamma_td: x[1],
                    y_min: f64::INFINITY,
                    instances: 1,
                    ..Default::default()
                };
                (self.rec.flight_damper_work, self.rec.flight_actuator_work) =
                    (x[10] - self.w_lo[2], x[11] - self.w_lo[3]);
                let comp = self.controller.slip_compensation();
                self.max_torque =
                    self.max_torque.max(tau_s.abs()).max(if comp.0 > 0.0 { sat(comp.1, r.tau_max).abs() } else { 0.0 });
                let spot = self.memory.spot_at(x[2]);
                Ok(Jump::To(self.touch_down(segment, spot, tau_s, comp, t, x)?))
            }
            (MonopodMode::Stance { mut inst, tang, compensating }, HopGuard::Stance(g)) => {
                let Some(ctx) = self.ctx.as_mut() else { unreachable!("a stance starts at a touchdown") };
                let rec = &mut self.rec;
                let p = -x[3];
                let stance = |inst, tang, compensating| Ok(Jump::To(MonopodMode::Stance { inst, tang, compensating }));
                match g {
                    StanceGuard::Contact(c) => match inst.switch(&ctx.law, c, p) {
                        Switch::Restitution => stance(inst, tang, compensating),
                        Switch::Recompression => {
                            rec.recompressions += 1;
                            rec.instances += 1;
                            stance(inst, tang, compensating)
                        }
                        Switch::ForceZero => {
                            self.lift_off(&inst, t, x);
                            if self.single_stance {
                                return Ok(Jump::Stop(HopEnd::Liftoff(inst.spot())));
                            }
                            Ok(Jump::To(MonopodMode::Flight { gamma_td: self.controller.gamma_td() }))
                        }
                    },
                    StanceGuard::Friction => {
                        let phase = Stance {
                            robot: &self.m.robot,
                            law: &ctx.law,
                            friction: ctx.friction,
                            inst,
                            tang,
                            tau: ctx.torque(compensating),
                            t_switch: f64::INFINITY,
                        };
                        let f_n = inst.force(&ctx.law, p, -x[7]);
                        let next = ctx.friction.switch(tang, f_n, -phase.stick_force(x));
                        if let (Some(t0), Tangential::Stick) = (ctx.slip_since, next) {
                            rec.slip_time += t - t0;
                            if ctx.first_stick {
                                rec.slip_start = t - rec.t_touchdown;
                                ctx.first_stick = false;
                            }
                            ctx.slip_since = None;
                        }
                        if matches!(next, Tangential::Slip(_)) && ctx.slip_since.is_none() {
                            ctx.slip_since = Some(t);
                        }
                        rec.friction_switches += 1;
                        stance(inst, next, compensating)
                    }
                    StanceGuard::CompensationEnd => stance(inst, tang, false),
                    StanceGuard::Fall => unreachable!("handled above"),
                }
            }
            (MonopodMode::Stance { .. }, HopGuard::Flight(_)) => unreachable!("a flight guard in stance"),
        }
    }
}

/// The lowest body height over the steps (at each step's middle and end).
struct Lowest<'a> {
    robot: &'a DetailedMonopod,
    y_min: f64,
}

impl<D: Dense<12>, K> Observer<12, D, K> for Lowest<'_> {
    const WANTS_DENSE: bool = true;
    fn step(&mut self, dense: &D, ta: f64, tb: f64) {
        for t in [0.5 * (ta + tb), tb] {
            self.y_min = self.y_min.min(self.robot.body(&dm_of(&dense.eval(t)))[1]);
        }
    }
}

/// One time-series sample with the phase's (torque, normal force, tangential force).
fn sample(
    r: &DetailedMonopod,
    t: f64,
    x: &RunState,
    (torque, f_normal, f_tangential): (f64, f64, f64),
    stance: bool,
) -> Sample {
    let b = r.body(&dm_of(x));
    Sample {
        t,
        body_x: b[0],
        body_y: b[1],
        gamma: x[1],
        l: x[0],
        foot_xdot: x[6],
        torque,
        f_normal,
        f_tangential,
        stance,
    }
}

/// The longest simulated time of one monopod run [s].
pub const T_END: f64 = 1e3;

/// One time-series sample of a run.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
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

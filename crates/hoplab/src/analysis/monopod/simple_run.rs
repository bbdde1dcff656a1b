//! The Simple Model hopping on rigid ground (paper 1, Sect. 2, Fig. 2): ballistic flight in closed
//! form (eqs. 3-4) with the massless leg at the commanded touchdown angle, stance about the pinned
//! foot (eqs. 1-2) until the leg force vanishes (a located event), under a controller acting at
//! the stride events.

use crate::analysis::monopod::monopod_run::StrideRow;
use crate::controllers::{Controller, SetPoint, StanceRecord};
use crate::hybrid::driver::Limits;
use crate::hybrid::{simulate, EngineError, Event, Flow, Hybrid, Jump, NoObserver, PhaseEnd, Return, Settings};
use crate::models::simple_monopod::{SimpleMonopod, Stance, StanceGuard};
use crate::params::ParamError;

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SimpleRun {
    pub controller: String,
    pub strides: Vec<StrideRow>,
    pub fell: Option<SimpleFall>,
    /// Largest |stance torque| [N m].
    pub max_torque: f64,
}

/// Why a Simple Model run ended early.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, thiserror::Error)]
#[serde(tag = "code", rename_all = "snake_case")]
pub enum SimpleFall {
    #[error("stride {stride}: the apex ({apex:.4} m) is below the touchdown height")]
    ApexBelowTouchdown { stride: u32, apex: f64 },
    #[error("stride {stride}: no liftoff within {t_max} s")]
    NoLiftoff { stride: u32, t_max: f64 },
    #[error("stride {stride}: the body reached the ground at t = {t:.3} s")]
    BodyHitGround { stride: u32, t: f64 },
    #[error("stride {stride}: no ascent after liftoff")]
    NoAscent { stride: u32 },
}

#[derive(Debug, thiserror::Error)]
pub enum SimpleRunError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error("numerical failure: {0}")]
    Numerical(#[from] EngineError),
}

/// Runs `strides` strides from the apex (height h0, speed xdot0) at the set point `set`.
pub fn run(
    robot: &SimpleMonopod,
    controller: &mut dyn Controller,
    set: SetPoint,
    h0: f64,
    xdot0: f64,
    strides: u32,
    settings: &Settings,
) -> Result<SimpleRun, SimpleRunError> {
    robot.validate()?;
    let out = SimpleRun { controller: controller.name().to_string(), strides: Vec::new(), fell: None, max_torque: 0.0 };
    let mut system = Hopping { robot, controller, set, strides, out, stride: 1, t_td: 0.0, body_td: [0.0; 4] };
    // The body [x, y, xdot, ydot] at the apex, with the damper and actuator work.
    let x0 = [0.0, h0, xdot0, 0.0, 0.0, 0.0];
    let limits = Limits { t_end: f64::INFINITY, max_jumps: usize::MAX };
    if strides > 0 {
        match simulate(&mut system, SimpleMode::Descent, 0.0, x0, limits, settings)? {
            Return::Stopped { outcome: Some(fall), .. } => system.out.fell = Some(fall),
            Return::Stopped { outcome: None, .. } | Return::TimeLimit { .. } | Return::JumpLimit { .. } => {}
        }
    }
    Ok(system.out)
}

/// Stance time after which a stance without liftoff is a fall [s].
const T_STANCE_MAX: f64 = 10.0;

/// The phases of a stride: flight from the apex down to touchdown (closed form, eqs. 3-4), the
/// stance about the pinned foot (integrated), flight up to the next apex (closed form).
#[derive(Debug, Clone, Copy, PartialEq)]
enum SimpleMode {
    Descent,
    Stance { x_f: f64, tau: f64 },
    Ascent,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum SimpleGuard {
    Touchdown,
    Stance(StanceGuard),
    /// The stance did not end within `T_STANCE_MAX`.
    StanceTimeout,
    Apex,
    /// The apex of the descent is below the touchdown height.
    NoTouchdown,
}

struct Hopping<'a> {
    robot: &'a SimpleMonopod,
    controller: &'a mut dyn Controller,
    set: SetPoint,
    strides: u32,
    out: SimpleRun,
    stride: u32,
    t_td: f64,
    body_td: [f64; 4],
}

impl Hybrid<6> for Hopping<'_> {
    type Mode = SimpleMode;
    type Guard = SimpleGuard;
    /// The run ends after its strides (None) or with a fall.
    type Outcome = Option<SimpleFall>;
    type Error = SimpleRunError;
    fn flow(&mut self, mode: &SimpleMode, flow: Flow<'_, 6>) -> Result<PhaseEnd<6, SimpleGuard>, SimpleRunError> {
        let (g, l0) = (self.robot.gravity, self.robot.length);
        let (t, b) = (flow.t, flow.x);
        let event = |guard, t, x| Ok(PhaseEnd::Event(Event { guard, t, x }));
        match *mode {
            SimpleMode::Descent => {
                let y_td = l0 * self.controller.gamma_td().cos();
                if b[1] <= y_td {
                    return event(SimpleGuard::NoTouchdown, t, b);
                }
                let t_fall = (2.0 * (b[1] - y_td) / g).sqrt();
                event(SimpleGuard::Touchdown, t + t_fall, [b[0] + b[2] * t_fall, y_td, b[2], -g * t_fall, 0.0, 0.0])
            }
            SimpleMode::Stance { x_f, tau } => {
                let phase = Stance { robot: self.robot, x_f, tau };
                let stance = Flow { t_end: t + T_STANCE_MAX, ..flow };
                Ok(match stance.run(&phase, &mut NoObserver)? {
                    PhaseEnd::TimeLimit { t, x } => PhaseEnd::Event(Event { guard: SimpleGuard::StanceTimeout, t, x }),
                    end => end.named(SimpleGuard::Stance),
                })
            }
            SimpleMode::Ascent => {
                let t_up = b[3] / g;
                event(
                    SimpleGuard::Apex,
                    t + t_up,
                    [b[0] + b[2] * t_up, b[1] + b[3] * b[3] / (2.0 * g), b[2], 0.0, 0.0, 0.0],
                )
            }
        }
    }
    fn jump(
        &mut self,
        _mode: &SimpleMode,
        guard: SimpleGuard,
        t: f64,
        x: &mut [f64; 6],
    ) -> Result<Jump<SimpleMode, Option<SimpleFall>>, SimpleRunError> {
        let stride = self.stride;
        let fall = |f| Ok(Jump::Stop(Some(f)));
        match guard {
            SimpleGuard::NoTouchdown => fall(SimpleFall::ApexBelowTouchdown { stride, apex: x[1] }),
            SimpleGuard::StanceTimeout => fall(SimpleFall::NoLiftoff { stride, t_max: T_STANCE_MAX }),
            SimpleGuard::Stance(StanceGuard::Fall) => fall(SimpleFall::BodyHitGround { stride, t }),
            SimpleGuard::Touchdown => {
                let gamma = self.controller.gamma_td();
                let x_f = x[0] + self.robot.length * gamma.sin();
                let tau = self.controller.stance_torque();
                self.out.max_torque = self.out.max_torque.max(tau.abs());
                (self.t_td, self.body_td) = (t, [x[0], x[1], x[2], x[3]]);
                Ok(Jump::To(SimpleMode::Stance { x_f, tau }))
            }
            SimpleGuard::Stance(StanceGuard::Liftoff) => {
                let SimpleMode::Stance { x_f, tau } = *_mode else { unreachable!("liftoff outside stance") };
                let robot = self.robot;
                let lo = [x[0], x[1], x[2], x[3]];
                let (l, ld, sg, cg) = robot.leg(x_f, &lo);
                let gamma = self.controller.gamma_td();
                let rec = StanceRecord {
                    t_touchdown: self.t_td,
                    t_liftoff: t,
                    body_td: self.body_td,
                    body_lo: lo,
                    gamma_td: gamma,
                    gamma_lo: sg.atan2(cg),
                    gamma_cmd: gamma,
                    torque: tau,
                    l_lo: l,
                    ldot_lo: ld,
                    damper_work: x[4],
                    actuator_work: x[5],
                    energy_lo: robot.energy(x_f, &lo),
                    y_min: f64::NAN,
                    instances: 1,
                    ..Default::default()
                };
                self.controller.on_liftoff(&rec, self.set);
                if lo[3] <= 0.0 {
                    return fall(SimpleFall::NoAscent { stride });
                }
                self.out.strides.push(StrideRow {
                    stride,
                    t_apex: f64::NAN,
                    apex_height: f64::NAN,
                    forward_speed: lo[2],
                    segment: 0,
                    h_des: self.set.h_des,
                    xdot_des: self.set.xdot_des,
                    gamma_next: self.controller.gamma_td(),
                    plan: self.controller.record(),
                    stance: rec,
                });
                Ok(Jump::To(SimpleMode::Ascent))
            }
            SimpleGuard::Apex => {
                let row = self.out.strides.last_mut().expect("an ascent follows a recorded stance");
                (row.t_apex, row.apex_height) = (t, x[1]);
                self.stride += 1;
                Ok(if stride >= self.strides { Jump::Stop(None) } else { Jump::To(SimpleMode::Descent) })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::mp_simple::MpSimple;
    use crate::controllers::raibert::{Raibert, RaibertGains};

    /// Paper 1, Fig. 2: on rigid ground MP regulates both the apex height and the forward speed
    /// (within 0.1% and 0.8% here, as docs/derivations/mp-controller.md predicts); Raibert's
    /// controller regulates only the speed.
    #[test]
    fn fig2_mp_regulates_height_and_speed_raibert_only_speed() {
        let r = SimpleMonopod::default();
        let set = SetPoint { h_des: 0.35, xdot_des: 1.0 };
        let s = Settings::with_tolerance(1e-10, 1e-12);
        let mut mp = MpSimple::new(r, 0.8, set);
        let a = run(&r, &mut mp, set, 0.32, 0.8, 30, &s).unwrap();
        let mut ra =
            Raibert::new(RaibertGains { k_x: 0.05, stance_torque: -0.6 }, r.length, r.body_mass, r.k, 0.8, set);
        let b = run(&r, &mut ra, set, 0.32, 0.8, 30, &s).unwrap();
        assert!(a.fell.is_none() && b.fell.is_none(), "{:?} {:?}", a.fell, b.fell);
        let (la, lb) = (a.strides.last().unwrap(), b.strides.last().unwrap());
        eprintln!(
            "Fig. 2, stride 30: MP apex {:.4} m, {:.4} m/s (tau {:.3}); Raibert apex {:.4} m, {:.4} m/s",
            la.apex_height, la.forward_speed, la.stance.torque, lb.apex_height, lb.forward_speed
        );
        assert!((la.apex_height - 0.35).abs() < 0.01 * 0.35, "MP height {}", la.apex_height);
        assert!((la.forward_speed - 1.0).abs() < 0.02, "MP speed {}", la.forward_speed);
        // Raibert's constant stance torque pushes on, so its foot placement settles a little above
        // the commanded speed (by the torque's push over k_x); it does not regulate the height.
        assert!((lb.forward_speed - 1.0).abs() < 0.06, "Raibert speed {}", lb.forward_speed);
    }
}

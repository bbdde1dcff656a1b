//! The Simple Model hopping on rigid ground (paper 1, Sect. 2, Fig. 2): ballistic flight in closed
//! form (eqs. 3-4) with the massless leg at the commanded touchdown angle, stance about the pinned
//! foot (eqs. 1-2) until the leg force vanishes (a located event), under a controller acting at
//! the stride events.

use super::monopod_run::StrideRow;
use crate::controllers::{Controller, SetPoint, StanceRecord};
use crate::hybrid::dop853::Dop853;
use crate::hybrid::{integrate, Direction, EngineError, GuardSpec, NoObserver, Phase, PhaseEnd, Settings};
use crate::models::simple_monopod::SimpleMonopod;
use crate::params::ParamError;

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SimpleRun {
    pub controller: &'static str,
    pub strides: Vec<StrideRow>,
    pub fell: Option<String>,
    /// Largest |stance torque| [N m].
    pub max_torque: f64,
}

#[derive(Debug, thiserror::Error)]
pub enum SimpleRunError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error("numerical failure: {0}")]
    Numerical(#[from] EngineError),
}

/// Stance about the foot at x_f: state [x, y, xdot, ydot, W_d, W_a] (damper and actuator work).
struct Stance<'a> {
    robot: &'a SimpleMonopod,
    x_f: f64,
    tau: f64,
}

impl Phase<6, 2> for Stance<'_> {
    fn derivative(&self, _t: f64, x: &[f64; 6]) -> [f64; 6] {
        let s = [x[0], x[1], x[2], x[3]];
        let d = self.robot.stance(self.x_f, &s, self.tau);
        let (l, ld, sg, cg) = self.robot.leg(self.x_f, &s);
        // Hip power: tau gammadot, gammadot = -(xdot cos g + ydot sin g) / l.
        let gd = -(x[2] * cg + x[3] * sg) / l;
        [d[0], d[1], d[2], d[3], self.robot.damping * ld * ld, self.tau * gd]
    }
    /// [liftoff: the leg force falls through 0, fall: the body reaches the ground].
    fn guards(&self, _t: f64, x: &[f64; 6]) -> [f64; 2] {
        [self.robot.leg_force(self.x_f, &[x[0], x[1], x[2], x[3]]), x[1]]
    }
    fn guard_specs(&self) -> [GuardSpec; 2] {
        [GuardSpec::terminal(Direction::Falling), GuardSpec::terminal(Direction::Falling)]
    }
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
    let (g, l0) = (robot.gravity, robot.length);
    let mut out = SimpleRun { controller: controller.name(), strides: Vec::new(), fell: None, max_torque: 0.0 };
    // Body [x, y, xdot, ydot] at the apex, and its time.
    let (mut t, mut b) = (0.0, [0.0, h0, xdot0, 0.0]);
    for stride in 1..=strides {
        // Flight from the apex to touchdown at y = L cos gamma_td (eqs. 3-4).
        let gamma = controller.gamma_td();
        let y_td = l0 * gamma.cos();
        if b[1] <= y_td {
            out.fell = Some(format!("stride {stride}: the apex ({:.4} m) is below the touchdown height", b[1]));
            break;
        }
        let t_fall = (2.0 * (b[1] - y_td) / g).sqrt();
        t += t_fall;
        let body_td = [b[0] + b[2] * t_fall, y_td, b[2], -g * t_fall];
        let x_f = body_td[0] + l0 * gamma.sin();
        let tau = controller.stance_torque();
        out.max_torque = out.max_torque.max(tau.abs());
        let phase = Stance { robot, x_f, tau };
        let x0 = [body_td[0], body_td[1], body_td[2], body_td[3], 0.0, 0.0];
        let t_td = t;
        let end = integrate::<Dop853<6>, _, _, 6, 2>(&phase, t, x0, t + 10.0, settings, &mut NoObserver)?;
        let PhaseEnd::Event(e) = end else {
            out.fell = Some(format!("stride {stride}: no liftoff within 10 s"));
            break;
        };
        if e.guard == 1 {
            out.fell = Some(format!("stride {stride}: the body reached the ground at t = {:.3} s", e.t));
            break;
        }
        t = e.t;
        let lo = [e.x[0], e.x[1], e.x[2], e.x[3]];
        let (l, ld, sg, cg) = robot.leg(x_f, &lo);
        let rec = StanceRecord {
            t_touchdown: t_td,
            t_liftoff: t,
            body_td,
            body_lo: lo,
            gamma_td: gamma,
            gamma_lo: sg.atan2(cg),
            gamma_cmd: gamma,
            torque: tau,
            l_lo: l,
            ldot_lo: ld,
            damper_work: e.x[4],
            actuator_work: e.x[5],
            energy_lo: robot.energy(x_f, &lo),
            y_min: f64::NAN,
            instances: 1,
            ..Default::default()
        };
        controller.on_liftoff(&rec, set);
        if lo[3] <= 0.0 {
            out.fell = Some(format!("stride {stride}: no ascent after liftoff"));
            break;
        }
        // Ballistic to the next apex.
        let t_up = lo[3] / g;
        t += t_up;
        b = [lo[0] + lo[2] * t_up, lo[1] + lo[3] * lo[3] / (2.0 * g), lo[2], 0.0];
        out.strides.push(StrideRow {
            stride,
            t_apex: t,
            apex_height: b[1],
            forward_speed: b[2],
            segment: 0,
            h_des: set.h_des,
            xdot_des: set.xdot_des,
            gamma_next: controller.gamma_td(),
            gamma_next_eq42: controller.gamma_taylor(),
            k_eq_next: controller.equivalent().0,
            b_eq_next: controller.equivalent().1,
            stance: rec,
        });
    }
    Ok(out)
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

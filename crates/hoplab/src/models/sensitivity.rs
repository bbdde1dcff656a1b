//! Exact Jacobians of the apex map on flat ground (paper 2, eq. 38), from the variational
//! equations of the stance and the saltation of its guards (docs/sensitivities.md), instead of
//! finite differences of the map (eq. 39).
//!
//! The flat-ground map is apex -> touchdown (closed form, eq. 28 and R_td) -> stance (eq. 29) ->
//! liftoff (R_lo) -> apex (eq. 30). The flight parts are differentiated by hand; the stance by
//! integrating S = dx/dp alongside x (SLIP, dissipative SLIP, TD-SLIP) or on dual numbers through
//! its closed form (MD-SLIP); the liftoff time's dependence through its guard. TD-SLIP's torque
//! depends on the touchdown state through tau0 = alpha / thetadot_td and on t_f, itself the
//! solution of t_f = T_lo(t_f): both enter by the chain rule and the implicit function theorem.

use crate::hybrid::Settings;
use crate::models::flight::touchdown;
use crate::models::slip::{stance_sensitivity, SlipVariational};
use crate::models::{md_slip, Control, Fall, Model, Stance, WarmStart};

/// d(z_a1, ydot_a1)/d(z_a0, ydot_a0).
pub type Jacobian = [[f64; 2]; 2];

/// How a Jacobian was obtained (reported with every fixed point).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum JacobianMethod {
    /// Variational equations integrated with the stance, saltation at liftoff.
    Variational,
    /// The closed-form stance on dual numbers, implicit differentiation at liftoff (MD-SLIP).
    VariationalClosedForm,
    /// Finite differences of the map (eq. 39), forward or central.
    ForwardDifference,
    CentralDifference,
}

impl JacobianMethod {
    pub fn label(self) -> &'static str {
        match self {
            JacobianMethod::Variational => "variational (stance variational equations, liftoff saltation)",
            JacobianMethod::VariationalClosedForm => {
                "variational (closed-form stance on dual numbers, implicit liftoff time)"
            }
            JacobianMethod::ForwardDifference => "forward difference (eq. 39)",
            JacobianMethod::CentralDifference => "central difference",
        }
    }
}

/// The exact Jacobian d(z_a1, ydot_a1)/d(z_a0, ydot_a0) at (z, vy) with `control` held fixed,
/// and its method; `None` for a model without one (the active SLIP: its Jacobian is the identity
/// on its gait family and it has no fixed-point search).
pub fn exact_apex_jacobian(
    model: &Model,
    z: f64,
    vy: f64,
    control: &Control,
    settings: &Settings,
) -> Option<Result<(Jacobian, JacobianMethod), Fall>> {
    let (leg, tau_law) = match model {
        Model::Slip(m) => (m.leg, None),
        Model::TdSlip(m) => (m.leg, Some(m)),
        Model::MdSlip(m) => {
            return Some(
                md_slip::apex_jacobian(m.leg, control, z, vy).map(|j| (j, JacobianMethod::VariationalClosedForm)),
            )
        }
        Model::ActiveSlip(_) => return None,
    };
    Some(
        slip_family_jacobian(leg, tau_law, control, z, vy, Inputs::Apex, settings, WarmStart::default())
            .map(|j| (j, JacobianMethod::Variational)),
    )
}

/// What a Jacobian differentiates with respect to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Inputs {
    /// The apex state (z_a0, ydot_a0): stability (eq. 38).
    Apex,
    /// TD-SLIP's control (theta_td, alpha): Newton for its gaits and the deadbeat inverse map.
    Control,
}

/// TD-SLIP's d(z_a1, ydot_a1)/d(theta_td, alpha) at the apex (z, vy), exact.
pub fn td_control_jacobian(
    model: &Model,
    z: f64,
    vy: f64,
    control: &Control,
    settings: &Settings,
) -> Result<Jacobian, Fall> {
    match model {
        Model::TdSlip(_) => control_jacobian(model, z, vy, control, settings, WarmStart::default()),
        _ => Err(Fall::SingularControl { why: "the (theta, alpha) Jacobian is TD-SLIP's" }),
    }
}

/// d(z_a1, ydot_a1)/d(theta_td, alpha) at the apex (z, vy), exact, for the numerically integrated
/// SLIP family: TD-SLIP's two inputs, or the SLIP's theta_td (its alpha column is zero). `warm`
/// starts TD-SLIP's t_f solve (a run's own warm start, or the default).
pub fn control_jacobian(
    model: &Model,
    z: f64,
    vy: f64,
    control: &Control,
    settings: &Settings,
    warm: WarmStart,
) -> Result<Jacobian, Fall> {
    match model {
        Model::TdSlip(m) => slip_family_jacobian(m.leg, Some(m), control, z, vy, Inputs::Control, settings, warm),
        Model::Slip(m) => slip_family_jacobian(m.leg, None, control, z, vy, Inputs::Control, settings, warm),
        _ => {
            Err(Fall::SingularControl { why: "a control Jacobian by the variational equations needs SLIP or TD-SLIP" })
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn slip_family_jacobian(
    leg: crate::models::Leg,
    tau_law: Option<&crate::models::td_slip::TdSlip>,
    control: &Control,
    z: f64,
    vy: f64,
    inputs: Inputs,
    settings: &Settings,
    warm: WarmStart,
) -> Result<Jacobian, Fall> {
    let th = control.theta_td;
    let (s, c) = th.sin_cos();
    let drop = z - c;
    if drop <= 0.0 {
        return Err(Fall::NoTouchdown);
    }
    let zd = -(2.0 * drop).sqrt(); // eq. 28
    let x_td = touchdown(th, vy, zd); // R_td
    let thd = x_td[3]; // thetadot_td = -(ydot cos + zdot sin) at r = 1
                       // d(touchdown state)/d(inputs) in Cartesian coordinates about the toe (columns), with
                       // d(thetadot_td) and d(alpha) per input. Apex: dzdot/dz = 1/zdot. Control: the toe moves
                       // round the hip, p = (-sin, cos), and dzdot/dtheta = sin/zdot.
    let (s0, dthd, dalpha) = match inputs {
        Inputs::Apex => ([[0.0, 0.0], [0.0, 0.0], [0.0, 1.0], [1.0 / zd, 0.0]], [-s / zd, -c], [0.0, 0.0]),
        Inputs::Control => {
            let dzd = s / zd;
            ([[-c, 0.0], [-s, 0.0], [0.0, 0.0], [dzd, 0.0]], [vy * s - dzd * s - zd * c, 0.0], [0.0, 1.0])
        }
    };
    // TD-SLIP: tau0 = alpha/thetadot_td, and t_f = T_lo(t_f) (at alpha = 0 the unactuated
    // stance time, the limit of the torque's shape).
    let (tau0, t_f, dtau0) = match tau_law {
        Some(td) => {
            if thd == 0.0 {
                return Err(Fall::SingularControl { why: "TD-SLIP: tau0 = alpha / thetadot_td with thetadot_td = 0" });
            }
            let tau0 = control.alpha / thd;
            let t_f = if tau0 == 0.0 {
                td.stance(x_td, control, settings, None)?.t
            } else {
                td.consistent_tf(x_td, tau0, settings, warm)?.0
            };
            let dtau0: [f64; 2] = std::array::from_fn(|j| dalpha[j] / thd - control.alpha / (thd * thd) * dthd[j]);
            (tau0, t_f, dtau0)
        }
        None => (0.0, 1.0, [0.0; 2]),
    };
    let phase = SlipVariational { k: leg.k, c: leg.c, tau0, t_f };
    let lo = stance_sensitivity(&phase, x_td, s0, settings)?;
    // t_f = T_lo(p, tau0(p), t_f): dt_f/dp = -(dT/dp + dT/dtau0 dtau0/dp) / (dT/dt_f - 1);
    // without torque t_f does not enter.
    let dtf: [f64; 2] = match tau_law {
        Some(_) if tau0 != 0.0 => std::array::from_fn(|j| -(lo.dt[j] + lo.dt[2] * dtau0[j]) / (lo.dt[3] - 1.0)),
        _ => [0.0; 2],
    };
    let total = |i: usize, j: usize| lo.dx[i][j] + lo.dx[i][2] * dtau0[j] + lo.dx[i][3] * dtf[j];
    // F_lo^a (eq. 30) about a toe at height 0: z_a = p_z + pdot_z^2/2, ydot_a = pdot_y.
    Ok(std::array::from_fn(|i| {
        std::array::from_fn(|col| if i == 0 { total(1, col) + lo.x[3] * total(3, col) } else { total(2, col) })
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::gaits::fixed_point::{fixed_points, Options, Unknowns};
    use crate::analysis::gaits::stability::{apex_jacobian, Difference};
    use crate::models::apex_map::Target;

    /// Central differences of the map at steps h and h/2, Richardson-extrapolated (error O(h^4)).
    fn richardson(model: &Model, z: f64, vy: f64, control: &Control, s: &Settings) -> [[f64; 2]; 2] {
        let h = 1e-3;
        let a = apex_jacobian(model, z, vy, control, s, h, Difference::Central).unwrap();
        let b = apex_jacobian(model, z, vy, control, s, h / 2.0, Difference::Central).unwrap();
        std::array::from_fn(|i| std::array::from_fn(|j| (4.0 * b[i][j] - a[i][j]) / 3.0))
    }

    /// Every model's exact Jacobian agrees with Richardson-extrapolated central differences at
    /// its gaits and away from them (a fixed control, any apex): to 1e-9 (measured: 1e-12 to 1.2e-11).
    #[test]
    fn exact_jacobians_agree_with_richardson_extrapolated_differences() {
        let s = Settings::with_tolerance(1e-13, 1e-13);
        let cases = [
            (Model::new(crate::models::ModelKind::Slip, 36.0, 0.0).unwrap(), 1.3, 1.4),
            (Model::new(crate::models::ModelKind::Slip, 20.0, 0.0).unwrap(), 1.6, 0.8),
            (Model::new(crate::models::ModelKind::TdSlip, 36.0, 0.96).unwrap(), 1.3, 1.4),
            (Model::new(crate::models::ModelKind::TdSlip, 36.0, 0.96).unwrap(), 1.8, 2.5),
            (Model::new(crate::models::ModelKind::MdSlip, 36.0, 0.96).unwrap(), 1.3, 1.4),
            (Model::new(crate::models::ModelKind::MdSlip, 36.0, 0.96).unwrap(), 1.7, 2.6),
        ];
        for (m, z, vy) in cases {
            let unknowns = Unknowns::natural(&m).unwrap();
            let gait = fixed_points(&m, Target { z, vy }, unknowns, &Options::default()).unwrap().remove(0);
            // At the gait and 3% off it (the map with the gait's control held).
            for (zz, vv) in [(z, vy), (z * 1.03, vy * 0.97)] {
                let (exact, method) = exact_apex_jacobian(&m, zz, vv, &gait.control, &s).unwrap().unwrap();
                let fd = richardson(&m, zz, vv, &gait.control, &s);
                for i in 0..2 {
                    for j in 0..2 {
                        assert!(
                            (exact[i][j] - fd[i][j]).abs() < 1e-9 * (1.0 + fd[i][j].abs()),
                            "{m:?} at ({zz}, {vv}), {method:?}: J[{i}][{j}] = {} vs {}",
                            exact[i][j],
                            fd[i][j]
                        );
                    }
                }
            }
        }
    }

    /// TD-SLIP's (theta, alpha) Jacobian against Richardson-extrapolated central differences in
    /// the control, at alpha > 0, alpha < 0 and alpha = 0.
    #[test]
    fn td_control_jacobian_agrees_with_richardson_extrapolated_differences() {
        let s = Settings::with_tolerance(1e-13, 1e-13);
        let m = Model::new(crate::models::ModelKind::TdSlip, 36.0, 0.96).unwrap();
        let map = |th: f64, al: f64| {
            let c = Control { theta_td: th, alpha: al, ..Control::default() };
            let a = crate::models::apex_map::stride(
                &m,
                &crate::ground::Flat,
                crate::models::apex_map::Apex::new(1.4, 1.3).unwrap(),
                &c,
                &s,
                None,
            );
            let a = a.next.unwrap();
            [a.z, a.vy]
        };
        for (th, al) in [(0.4, 0.8), (0.45, -0.6), (0.35, 0.0)] {
            let exact =
                td_control_jacobian(&m, 1.4, 1.3, &Control { theta_td: th, alpha: al, ..Control::default() }, &s)
                    .unwrap();
            let cd = |h: f64, col: usize| -> [f64; 2] {
                let (p, q) =
                    if col == 0 { (map(th + h, al), map(th - h, al)) } else { (map(th, al + h), map(th, al - h)) };
                [(p[0] - q[0]) / (2.0 * h), (p[1] - q[1]) / (2.0 * h)]
            };
            for col in 0..2 {
                let (a, b) = (cd(1e-3, col), cd(5e-4, col));
                for i in 0..2 {
                    let fd = (4.0 * b[i] - a[i]) / 3.0;
                    assert!(
                        (exact[i][col] - fd).abs() < 1e-8 * (1.0 + fd.abs()),
                        "({th}, {al}) J[{i}][{col}] = {} vs {fd}",
                        exact[i][col]
                    );
                }
            }
        }
    }

    /// A dissipative SLIP (c > 0, no gait) and a tolerance sweep: the variational Jacobian
    /// converges as rtol tightens (1e-8 -> 1e-12 agree to 1e-6, 1e-11 -> 1e-13 to 1e-9).
    #[test]
    fn variational_jacobians_converge_under_tighter_tolerances() {
        let m = Model::new(crate::models::ModelKind::DissipativeSlip, 36.0, 0.96).unwrap();
        let control = Control { theta_td: 0.35, ..Control::default() };
        let at = |rtol: f64| {
            exact_apex_jacobian(&m, 1.4, 1.2, &control, &Settings::with_tolerance(rtol, rtol)).unwrap().unwrap().0
        };
        let (a, b, c, d) = (at(1e-8), at(1e-11), at(1e-12), at(1e-13));
        for i in 0..2 {
            for j in 0..2 {
                assert!((a[i][j] - c[i][j]).abs() < 1e-6, "{a:?} vs {c:?}");
                assert!((b[i][j] - d[i][j]).abs() < 1e-9, "{b:?} vs {d:?}");
            }
        }
    }
}

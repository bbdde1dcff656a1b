//! The deadbeat controller of paper 2 (Sect. 5.2, Fig. 13), an [`ApexController`]: at every apex
//! w_i the controller solves F_a^a(w_i, u) = w^d for the model's control u on flat ground (the
//! controller does not know the terrain, as in the paper), applies u for one stride on the real
//! terrain, and repeats. The closed-loop runs and their tracking errors (eqs. 44-46) are in
//! `analysis::terrain::deadbeat`.
//!
//! Inputs: SLIP u = theta_td (one input, two targets: the least-squares solution; the
//! conservative SLIP keeps its energy, so both targets are met together when they share it);
//! TD-SLIP u = (theta_td, alpha) (square); MD-SLIP u = (theta_td, C0, C1) (one more input than
//! targets: the minimum-norm Gauss-Newton step, so the solution chosen is the one nearest the
//! previous stride's control, starting from the flat-ground gait).
//!
//! The residual is relative, r = ((z_a1 - z^d)/z^d, (ydot_a1 - ydot^d)/ydot^d), as in eq. 46.
//! Newton steps use a Jacobian from forward differences, kept between strides and refreshed by
//! Broyden's update; a step is halved until the residual decreases. Each stride starts from a
//! predictor: the previous solution moved by the state Jacobian d r / d w times the apex change.

use super::ApexController;
use crate::ground::Flat;
use crate::hybrid::lanes::{block_on, Engine};
use crate::hybrid::Settings;
use crate::models::apex_map::{stride_on, Apex, Target};
use crate::models::sensitivity::{control_jacobian, exact_apex_jacobian};
use crate::models::StanceEngine;
use crate::models::{Control, Model, WarmStart};

/// Largest number of inputs (MD-SLIP).
const M: usize = 3;

/// Residual below which the inverse map counts as solved (relative): 100 times below the smallest
/// tracking error measured (1e-4 and up; P_a of Table 7 is 1e-3 to 1e-2), 1000 times above the
/// map's noise (rtol 1e-10). At 1e-8 the solve took a third map evaluation in most strides for
/// digits Table 7 cannot show (docs/performance.md).
pub const SOLVE_TOLERANCE: f64 = 1e-6;

/// Below this residual a step that does not decrease it is the integration's noise floor (or, for
/// the one-input SLIP, the least-squares minimum): the solve stops there.
const NOISE_FLOOR: f64 = 1e-7;

const MAX_ITERATIONS: usize = 12;
const FD_STEP: f64 = 1e-7;

/// The deadbeat controller of one run.
#[derive(Debug, Clone)]
pub struct Deadbeat<'a> {
    model: &'a Model,
    desired: Target,
    settings: Settings,
    /// Number of inputs used: 1, 2 or 3.
    m: usize,
    jacobian: Option<[[f64; M]; 2]>,
    /// d r / d (z_a, ydot_a) of the current apex, for the predictor.
    state_jacobian: Option<[[f64; 2]; 2]>,
    /// The previous solve: apex, inputs and residual.
    last: Option<(Apex, [f64; M], [f64; 2])>,
    warm: WarmStart,
    /// Map evaluations so far (cost accounting).
    pub evaluations: usize,
}

/// Why deadbeat control cannot be set up.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum DeadbeatError {
    #[error("deadbeat control needs the model's control inputs: slip (theta), td-slip (theta, alpha) or md-slip (theta, C0, C1)")]
    NoInputs,
    #[error("desired apex (z = {z}, vy = {vy}): both must be positive and finite (eqs. 44-46 divide by them)")]
    Desired { z: f64, vy: f64 },
}

impl<'a> Deadbeat<'a> {
    pub fn new(model: &'a Model, desired: Target, settings: Settings) -> Result<Self, DeadbeatError> {
        let m = match model {
            Model::Slip(s) if s.leg.c == 0.0 => 1,
            Model::TdSlip(_) => 2,
            Model::MdSlip(_) => 3,
            _ => return Err(DeadbeatError::NoInputs),
        };
        if !(desired.z > 0.0 && desired.vy > 0.0 && desired.z.is_finite() && desired.vy.is_finite()) {
            return Err(DeadbeatError::Desired { z: desired.z, vy: desired.vy });
        }
        Ok(Self {
            model,
            desired,
            settings,
            m,
            jacobian: None,
            state_jacobian: None,
            last: None,
            warm: WarmStart::default(),
            evaluations: 0,
        })
    }

    /// The control with the inputs `u` (the others as in `base`).
    fn control_of(&self, base: &Control, u: &[f64; M]) -> Control {
        match self.m {
            1 => Control { theta_td: u[0], ..*base },
            2 => Control { theta_td: u[0], alpha: u[1], ..*base },
            _ => Control { theta_td: u[0], c0: u[1], c1: u[2], ..*base },
        }
    }
    fn inputs_of(&self, c: &Control) -> [f64; M] {
        match self.m {
            1 => [c.theta_td, 0.0, 0.0],
            2 => [c.theta_td, c.alpha, 0.0],
            _ => [c.theta_td, c.c0, c.c1],
        }
    }

    /// The relative residual of one flat-ground stride from `apex` with inputs `u`.
    async fn residual(&mut self, e: StanceEngine<'_>, apex: Apex, base: &Control, u: &[f64; M]) -> Option<[f64; 2]> {
        self.evaluations += 1;
        let c = self.control_of(base, u);
        if c.validate().is_err() {
            return None;
        }
        let a = stride_on(e, self.model, &Flat, apex, &c, &self.settings, &mut self.warm).await.next.ok()?;
        Some([(a.z - self.desired.z) / self.desired.z, (a.vy - self.desired.vy) / self.desired.vy])
    }

    async fn fd_jacobian(
        &mut self,
        e: StanceEngine<'_>,
        apex: Apex,
        base: &Control,
        u: &[f64; M],
        r: [f64; 2],
    ) -> Option<[[f64; M]; 2]> {
        let mut j = [[0.0; M]; 2];
        for k in 0..self.m {
            let mut up = *u;
            up[k] += FD_STEP;
            let rp = self.residual(e, apex, base, &up).await?;
            j[0][k] = (rp[0] - r[0]) / FD_STEP;
            j[1][k] = (rp[1] - r[1]) / FD_STEP;
        }
        Some(j)
    }

    /// Gauss-Newton step -J^+ r: least squares for one input, minimum norm for more.
    fn step(&self, j: &[[f64; M]; 2], r: [f64; 2]) -> Option<[f64; M]> {
        let m = self.m;
        let mut du = [0.0; M];
        if m == 1 {
            let jtj = j[0][0] * j[0][0] + j[1][0] * j[1][0];
            if jtj == 0.0 {
                return None;
            }
            du[0] = -(j[0][0] * r[0] + j[1][0] * r[1]) / jtj;
            return Some(du);
        }
        // J J^T (2 x 2) y = r, du = -J^T y.
        let dot = |a: usize, b: usize| (0..m).map(|k| j[a][k] * j[b][k]).sum::<f64>();
        let (a, b, d) = (dot(0, 0), dot(0, 1), dot(1, 1));
        let det = a * d - b * b;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let y = [(d * r[0] - b * r[1]) / det, (-b * r[0] + a * r[1]) / det];
        for (k, v) in du.iter_mut().enumerate().take(m) {
            *v = -(j[0][k] * y[0] + j[1][k] * y[1]);
        }
        Some(du)
    }

    /// The control that takes `apex` to the desired apex on flat ground, starting from `prev`.
    /// Never fails: when the inverse map has no solution it returns the best control it found.
    pub fn control(&mut self, apex: Apex, prev: &Control) -> Control {
        block_on(self.control_on(Engine::Scalar, apex, prev))
    }

    /// [`Deadbeat::control`] with the inverse map's strides on engine `e` (in a lane).
    pub async fn control_on(&mut self, e: StanceEngine<'_>, apex: Apex, prev: &Control) -> Control {
        let norm = |r: [f64; 2]| r[0].abs().max(r[1].abs());
        // Predictor: the residual at the new apex with the previous inputs, from the state
        // Jacobian, and a Newton step on it; one map evaluation then checks it.
        let mut u = self.inputs_of(prev);
        if let (Some(jw), Some(j), Some((a0, u0, r0))) = (self.state_jacobian, self.jacobian, self.last) {
            let dw = [apex.z - a0.z, apex.vy - a0.vy];
            let rp = [r0[0] + jw[0][0] * dw[0] + jw[0][1] * dw[1], r0[1] + jw[1][0] * dw[0] + jw[1][1] * dw[1]];
            if let Some(du) = self.step(&j, rp) {
                for k in 0..self.m {
                    u[k] = u0[k] + du[k];
                }
            }
        }
        let mut r = match self.residual(e, apex, prev, &u).await {
            Some(r) => r,
            None => {
                u = self.inputs_of(prev);
                match self.residual(e, apex, prev, &u).await {
                    Some(r) => r,
                    None => return *prev,
                }
            }
        };
        if self.state_jacobian.is_none() {
            let exact = self.exact_state_jacobian(apex, &self.control_of(prev, &u));
            self.state_jacobian = match exact {
                Some(j) => Some(j),
                None => self.fd_state_jacobian(e, apex, prev, &u, r).await,
            };
        }
        let mut refreshed = false;
        for _ in 0..MAX_ITERATIONS {
            // Solved when the residual left in the range of J is within tolerance: all of it for
            // two or three inputs, its projection on J for the one-input SLIP, whose least-squares
            // minimum is not zero once rounding has moved its energy off the desired apex's.
            let reachable = match (self.m, self.jacobian) {
                (1, Some(j)) => {
                    let jj = j[0][0].hypot(j[1][0]);
                    if jj > 0.0 {
                        (j[0][0] * r[0] + j[1][0] * r[1]).abs() / jj
                    } else {
                        norm(r)
                    }
                }
                _ => norm(r),
            };
            if reachable <= SOLVE_TOLERANCE {
                break;
            }
            let j = match self.jacobian {
                Some(j) => j,
                None => {
                    // A refresh: exact where the model has it, else forward differences.
                    let exact = self.exact_control_jacobian(apex, &self.control_of(prev, &u));
                    let j = match exact {
                        Some(j) => Some(j),
                        None => self.fd_jacobian(e, apex, prev, &u, r).await,
                    };
                    match j {
                        Some(j) => {
                            refreshed = true;
                            j
                        }
                        None => break,
                    }
                }
            };
            self.jacobian = Some(j);
            let Some(du) = self.step(&j, r) else {
                self.jacobian = None;
                if refreshed {
                    break;
                }
                continue;
            };
            if (0..self.m).all(|k| du[k].abs() <= 1e-13 * (1.0 + u[k].abs())) {
                break; // the least-squares minimum
            }
            let mut lambda = 1.0;
            let mut accepted = false;
            while lambda > 1.0 / 64.0 {
                let mut un = u;
                for k in 0..self.m {
                    un[k] += lambda * du[k];
                }
                if let Some(rn) = self.residual(e, apex, prev, &un).await {
                    if norm(rn) < norm(r) {
                        // Broyden's update of J with the step taken.
                        let s: [f64; M] = std::array::from_fn(|k| un[k] - u[k]);
                        let ss: f64 = s[..self.m].iter().map(|v| v * v).sum();
                        let mut jn = j;
                        for i in 0..2 {
                            let js: f64 = (0..self.m).map(|k| j[i][k] * s[k]).sum();
                            let y = rn[i] - r[i] - js;
                            for k in 0..self.m {
                                jn[i][k] += y * s[k] / ss;
                            }
                        }
                        self.jacobian = Some(jn);
                        (u, r, accepted) = (un, rn, true);
                        break;
                    }
                }
                lambda *= 0.5;
            }
            if !accepted {
                // A stale Jacobian: refresh it once, else stop at the best point.
                if refreshed || norm(r) < NOISE_FLOOR {
                    break;
                }
                self.jacobian = None;
            }
        }
        self.last = Some((apex, u, r));
        self.control_of(prev, &u)
    }

    /// d r / d u from the variational equations (SLIP: theta_td; TD-SLIP: theta_td, alpha),
    /// one evaluation with sensitivities; `None` for MD-SLIP (forward differences) or a failed
    /// stride.
    fn exact_control_jacobian(&mut self, apex: Apex, control: &Control) -> Option<[[f64; M]; 2]> {
        if matches!(self.model, Model::MdSlip(_)) {
            return None;
        }
        self.evaluations += 1;
        let j = control_jacobian(self.model, apex.z, apex.vy, control, &self.settings, self.warm).ok()?;
        Some(self.relative(std::array::from_fn(|i| std::array::from_fn(|k| if k < self.m { j[i][k] } else { 0.0 }))))
    }

    /// d r / d (z_a, ydot_a), exact (variational equations; MD-SLIP's closed form on duals).
    fn exact_state_jacobian(&mut self, apex: Apex, control: &Control) -> Option<[[f64; 2]; 2]> {
        self.evaluations += 1;
        let (j, _) = exact_apex_jacobian(self.model, apex.z, apex.vy, control, &self.settings)?.ok()?;
        Some(self.relative(j))
    }

    /// A Jacobian of the apex (z_a1, ydot_a1) as one of the relative residual (eq. 46's scaling).
    fn relative<const K: usize>(&self, j: [[f64; K]; 2]) -> [[f64; K]; 2] {
        let d = [self.desired.z, self.desired.vy];
        std::array::from_fn(|i| j[i].map(|v| v / d[i]))
    }

    /// d r / d (z_a, ydot_a) by forward differences.
    async fn fd_state_jacobian(
        &mut self,
        e: StanceEngine<'_>,
        apex: Apex,
        base: &Control,
        u: &[f64; M],
        r: [f64; 2],
    ) -> Option<[[f64; 2]; 2]> {
        let mut j = [[0.0; 2]; 2];
        for k in 0..2 {
            let mut a = apex;
            if k == 0 {
                a.z += FD_STEP;
            } else {
                a.vy += FD_STEP;
            }
            let rp = self.residual(e, a, base, u).await?;
            j[0][k] = (rp[0] - r[0]) / FD_STEP;
            j[1][k] = (rp[1] - r[1]) / FD_STEP;
        }
        Some(j)
    }
}

impl ApexController for Deadbeat<'_> {
    fn control(&mut self, apex: Apex, previous: &Control) -> Control {
        Deadbeat::control(self, apex, previous)
    }
    async fn control_on(&mut self, engine: StanceEngine<'_>, apex: Apex, previous: &Control) -> Control {
        Deadbeat::control_on(self, engine, apex, previous).await
    }
    fn evaluations(&self) -> usize {
        self.evaluations
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::gaits::fixed_point::Options;
    use crate::analysis::terrain::rough_terrain::gait_for;
    use crate::models::apex_map::stride_warm;
    use crate::models::ModelKind;

    fn s() -> Settings {
        Settings::with_tolerance(1e-10, 1e-10)
    }

    /// On flat ground the inverse map is exact: from any reachable apex, one stride lands on the
    /// desired one.
    #[test]
    fn deadbeat_reaches_the_desired_apex_in_one_flat_stride() {
        for (kind, c) in [(ModelKind::TdSlip, 0.96), (ModelKind::MdSlip, 0.96)] {
            let model = Model::new(kind, 36.0, c).unwrap();
            let desired = Target { z: 1.4, vy: 2.0 };
            let gait = gait_for(&model, desired, &Options { settings: s(), ..Options::default() }).unwrap();
            let mut db = Deadbeat::new(&model, desired, s()).unwrap();
            // Start off the gait: a different apex.
            let start = Apex::new(1.35, 2.05).unwrap();
            let u = db.control(start, &gait.control);
            let a = stride_warm(&model, &Flat, start, &u, &s(), &mut WarmStart::default()).next.unwrap();
            let (ez, ev) = ((a.z - desired.z) / desired.z, (a.vy - desired.vy) / desired.vy);
            assert!(ez.abs().max(ev.abs()) <= SOLVE_TOLERANCE, "{kind:?}: {a:?} with {u:?}");
        }
    }

    /// The exact Jacobians the controller uses (variational equations; MD-SLIP's closed form)
    /// agree with its forward differences (step 1e-7, at rtol 1e-12: good to about 1e-6), inputs
    /// and scaling by the desired apex included, for every model and input it has.
    #[test]
    fn exact_jacobians_agree_with_forward_differences() {
        let tight = Settings::with_tolerance(1e-12, 1e-12);
        for (kind, c) in [(ModelKind::Slip, 0.0), (ModelKind::TdSlip, 0.96), (ModelKind::MdSlip, 0.96)] {
            let model = Model::new(kind, 36.0, c).unwrap();
            let desired = Target { z: 1.4, vy: 2.0 };
            let gait = gait_for(&model, desired, &Options { settings: tight, ..Options::default() }).unwrap();
            let mut db = Deadbeat::new(&model, desired, tight).unwrap();
            let apex = Apex::new(1.38, 2.03).unwrap();
            let u = db.inputs_of(&gait.control);
            let r = block_on(db.residual(Engine::Scalar, apex, &gait.control, &u)).unwrap();
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-5 * (1.0 + b.abs());
            let exact = db.exact_state_jacobian(apex, &gait.control).unwrap();
            let fd = block_on(db.fd_state_jacobian(Engine::Scalar, apex, &gait.control, &u, r)).unwrap();
            for i in 0..2 {
                for k in 0..2 {
                    assert!(close(exact[i][k], fd[i][k]), "{kind:?} state J[{i}][{k}]: {exact:?} vs {fd:?}");
                }
            }
            match db.exact_control_jacobian(apex, &gait.control) {
                Some(exact) => {
                    let fd = block_on(db.fd_jacobian(Engine::Scalar, apex, &gait.control, &u, r)).unwrap();
                    for i in 0..2 {
                        for k in 0..M {
                            assert!(close(exact[i][k], fd[i][k]), "{kind:?} control J[{i}][{k}]: {exact:?} vs {fd:?}");
                        }
                    }
                }
                None => assert_eq!(kind, ModelKind::MdSlip),
            }
        }
    }
}

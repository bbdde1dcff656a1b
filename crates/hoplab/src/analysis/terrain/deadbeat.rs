//! Deadbeat control by the inverse of the apex map (paper 2, Sect. 5.2, Fig. 13): at every apex
//! w_i the controller solves F_a^a(w_i, u) = w^d for the model's control u on flat ground (the
//! controller does not know the terrain, as in the paper), applies u for one stride on the real
//! terrain, and repeats. Tracking errors P_z, P_ydot, P_a of eqs. 44-46.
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

use super::Failure;
use crate::analysis::gaits::apex_map::{stride_warm, Apex};
use crate::analysis::gaits::fixed_point::{Options, Target};
use crate::analysis::gaits::sensitivity::{control_jacobian, exact_apex_jacobian};
use crate::analysis::terrain::rough_terrain::{gait_for, Cell};
use crate::ground::{Flat, Terrain};
use crate::hybrid::Settings;
use crate::models::{Control, FallCode, Model, ModelKind, WarmStart};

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
    fn residual(&mut self, apex: Apex, base: &Control, u: &[f64; M]) -> Option<[f64; 2]> {
        self.evaluations += 1;
        let c = self.control_of(base, u);
        if c.validate().is_err() {
            return None;
        }
        let a = stride_warm(self.model, &Flat, apex, &c, &self.settings, &mut self.warm).next.ok()?;
        Some([(a.z - self.desired.z) / self.desired.z, (a.vy - self.desired.vy) / self.desired.vy])
    }

    fn fd_jacobian(&mut self, apex: Apex, base: &Control, u: &[f64; M], r: [f64; 2]) -> Option<[[f64; M]; 2]> {
        let mut j = [[0.0; M]; 2];
        for k in 0..self.m {
            let mut up = *u;
            up[k] += FD_STEP;
            let rp = self.residual(apex, base, &up)?;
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
        let mut r = match self.residual(apex, prev, &u) {
            Some(r) => r,
            None => {
                u = self.inputs_of(prev);
                match self.residual(apex, prev, &u) {
                    Some(r) => r,
                    None => return *prev,
                }
            }
        };
        if self.state_jacobian.is_none() {
            let exact = self.exact_state_jacobian(apex, &self.control_of(prev, &u));
            self.state_jacobian = exact.or_else(|| self.fd_state_jacobian(apex, prev, &u, r));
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
                    match exact.or_else(|| self.fd_jacobian(apex, prev, &u, r)) {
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
                if let Some(rn) = self.residual(apex, prev, &un) {
                    if norm(rn) < norm(r) {
                        // Broyden's update of J with the step taken.
                        let s: Vec<f64> = (0..self.m).map(|k| un[k] - u[k]).collect();
                        let ss: f64 = s.iter().map(|v| v * v).sum();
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
    fn fd_state_jacobian(&mut self, apex: Apex, base: &Control, u: &[f64; M], r: [f64; 2]) -> Option<[[f64; 2]; 2]> {
        let mut j = [[0.0; 2]; 2];
        for k in 0..2 {
            let mut a = apex;
            if k == 0 {
                a.z += FD_STEP;
            } else {
                a.vy += FD_STEP;
            }
            let rp = self.residual(a, base, u)?;
            j[0][k] = (rp[0] - r[0]) / FD_STEP;
            j[1][k] = (rp[1] - r[1]) / FD_STEP;
        }
        Some(j)
    }
}

/// A closed-loop run and its tracking errors (eqs. 44-46, in percent, over the apexes reached).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosedLoop {
    pub steps: usize,
    pub fall: Option<FallCode>,
    /// Apex height measured from the datum z = 0 (the reading of eq. 44 hoplab uses by default).
    pub p_z: f64,
    pub p_vy: f64,
    pub p_a: f64,
    /// The "ground" reading of eq. 44: apex height measured from the terrain directly below the
    /// apex, z_ai - h(y_ai) (the controller is the same; only the measurement differs).
    pub p_z_ground: f64,
    pub p_a_ground: f64,
    /// Inverse-map evaluations per stride.
    pub evaluations_per_step: f64,
}

/// Up to `steps` strides on `terrain` under deadbeat control towards `desired`, starting at the
/// desired apex with the flat-ground gait's control `start_control`.
pub fn closed_loop<T: Terrain>(
    model: &Model,
    terrain: &T,
    desired: Target,
    start_control: &Control,
    steps: usize,
    settings: &Settings,
    on_apex: impl FnMut(&Apex, &Control),
) -> Result<ClosedLoop, DeadbeatError> {
    let start = Apex { t: 0.0, y: 0.0, z: desired.z, vy: desired.vy };
    closed_loop_from(model, terrain, start, desired, start_control, steps, settings, on_apex)
}

/// As [`closed_loop`], from the apex `start` (the "fixed desired apex" reading of Table 7 starts
/// every run at its grid cell and tracks one desired apex).
#[allow(clippy::too_many_arguments)]
pub fn closed_loop_from<T: Terrain>(
    model: &Model,
    terrain: &T,
    start: Apex,
    desired: Target,
    start_control: &Control,
    steps: usize,
    settings: &Settings,
    mut on_apex: impl FnMut(&Apex, &Control),
) -> Result<ClosedLoop, DeadbeatError> {
    let mut db = Deadbeat::new(model, desired, *settings)?;
    let mut apex = start;
    let mut u = *start_control;
    let mut warm = WarmStart::default();
    let (mut sz, mut szg, mut sv, mut n) = (0.0, 0.0, 0.0, 0usize);
    let mut fall = None;
    for _ in 0..steps {
        u = db.control(apex, &u);
        match stride_warm(model, terrain, apex, &u, settings, &mut warm).next {
            Ok(a) => {
                apex = a;
                on_apex(&apex, &u);
                let ez = (a.z - desired.z) / desired.z; // paper 2, eq. 44
                let ezg = (a.z - terrain.height(a.y) - desired.z) / desired.z;
                let ev = (a.vy - desired.vy) / desired.vy; // eq. 45
                sz += ez * ez;
                szg += ezg * ezg;
                sv += ev * ev;
                n += 1;
            }
            Err(f) => {
                fall = Some(f.code());
                break;
            }
        }
    }
    let p = |s: f64| if n == 0 { f64::NAN } else { 100.0 * (s / n as f64).sqrt() };
    Ok(ClosedLoop {
        steps: n,
        fall,
        p_z: p(sz),
        p_vy: p(sv),
        p_a: p(sz + sv), // eq. 46
        p_z_ground: p(szg),
        p_a_ground: p(szg + sv),
        evaluations_per_step: db.evaluations as f64 / n.max(1) as f64,
    })
}

/// Mean and (population) standard deviation.
pub fn mean_std(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt())
}

/// Paper 2, Table 7: (mean, std) of P_z, P_ydot, P_a [%] for terrains 2-7; index
/// [model: SLIP, TD-SLIP, MD-SLIP][metric: z, ydot, a][terrain - 2].
pub const PAPER_TABLE_7: [[[(f64, f64); 6]; 3]; 3] = [
    [
        [(0.694, 0.923), (1.21, 1.58), (0.724, 0.932), (1.27, 1.58), (0.409, 0.551), (0.722, 0.965)],
        [(0.229, 0.125), (0.437, 0.224), (0.267, 0.135), (0.508, 0.246), (0.138, 0.0719), (0.256, 0.127)],
        [(0.771, 0.899), (1.37, 1.53), (0.826, 0.894), (1.47, 1.51), (0.460, 0.533), (0.820, 0.928)],
    ],
    [
        [(1.31, 0.948), (2.42, 1.60), (1.40, 0.921), (2.54, 1.53), (0.779, 0.551), (1.48, 0.967)],
        [(1.36, 1.36), (2.88, 2.75), (1.72, 2.13), (3.49, 4.23), (0.870, 1.04), (1.82, 2.11)],
        [(2.24, 1.12), (4.41, 2.20), (2.64, 1.82), (5.08, 3.63), (1.40, 0.894), (2.76, 1.80)],
    ],
    [
        [(0.107, 0.115), (0.200, 0.166), (0.122, 0.154), (0.193, 0.204), (0.0699, 0.0874), (0.132, 0.142)],
        [(0.171, 0.0861), (0.350, 0.168), (0.178, 0.0886), (0.361, 0.151), (0.0925, 0.0484), (0.187, 0.0838)],
        [(0.215, 0.122), (0.414, 0.217), (0.241, 0.143), (0.438, 0.200), (0.128, 0.0835), (0.246, 0.139)],
    ],
];

/// One closed-loop run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DeadbeatRow {
    pub model: ModelKind,
    pub terrain: usize,
    pub iz: usize,
    pub ivy: usize,
    /// The cell's apex: the desired apex (and the start) under the "initial" reading, the start
    /// only under the "fixed" one.
    pub z: f64,
    pub vy: f64,
    pub gait: bool,
    pub steps: usize,
    pub fall: Option<Failure>,
    pub p_z: Option<f64>,
    pub p_ydot: Option<f64>,
    pub p_a: Option<f64>,
    /// Eqs. 44 and 46 with the apex height measured from the ground below the apex.
    #[serde(default)]
    pub p_z_ground: Option<f64>,
    #[serde(default)]
    pub p_a_ground: Option<f64>,
    pub evaluations_per_step: Option<f64>,
}

/// Mean and standard deviation of a metric.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Stat {
    pub mean: f64,
    pub std: f64,
}

/// Where eq. 44 measures the apex height from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Height {
    /// The datum z = 0 of the terrain profile (hoplab's default).
    Datum,
    /// The terrain directly below the apex.
    Ground,
}

/// Tracking errors over a set of runs under one reading of Table 7.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Metrics {
    pub p_z: Stat,
    pub p_ydot: Stat,
    pub p_a: Stat,
    /// Runs the statistics are over.
    pub runs: usize,
}

/// The other readings of Table 7, measured on the same runs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Readings {
    /// Height from the ground below the apex, falls excluded.
    pub ground: Metrics,
    /// Height from the datum, fallen runs included over the apexes they reached.
    pub datum_with_falls: Metrics,
    /// Height from the ground below, fallen runs included.
    pub ground_with_falls: Metrics,
}

/// Table 7 for one model and terrain: hoplab's reading (height from the datum, over the runs
/// that finished all strides), the counts, and the other readings.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Tracking {
    pub p_z: Stat,
    pub p_ydot: Stat,
    pub p_a: Stat,
    pub runs: usize,
    pub falls: usize,
    pub no_gait: usize,
    pub readings: Readings,
}

pub type Summary = super::Summary<Tracking>;

/// Eqs. 44-46 over `rows` under one reading: apex height from `height`; fallen runs included
/// (over the apexes they reached) when `with_falls`.
pub fn metrics(rows: &[&DeadbeatRow], height: Height, with_falls: bool) -> Metrics {
    let sel: Vec<&&DeadbeatRow> =
        rows.iter().filter(|r| r.gait && r.p_a.is_some() && (with_falls || r.fall.is_none())).collect();
    let stat = |g: &dyn Fn(&DeadbeatRow) -> Option<f64>| {
        let v: Vec<f64> = sel.iter().filter_map(|r| g(r)).collect();
        let (mean, std) = mean_std(&v);
        Stat { mean, std }
    };
    let (p_z, p_a) = match height {
        Height::Datum => (stat(&|r| r.p_z), stat(&|r| r.p_a)),
        Height::Ground => (stat(&|r| r.p_z_ground), stat(&|r| r.p_a_ground)),
    };
    Metrics { p_z, p_ydot: stat(&|r| r.p_ydot), p_a, runs: sel.len() }
}

pub fn summarize(models: &[ModelKind], terrains: &[usize], rows: &[DeadbeatRow]) -> Summary {
    let mut out = Summary::default();
    for &kind in models {
        for &t in terrains {
            let sel: Vec<&DeadbeatRow> = rows.iter().filter(|r| r.model == kind && r.terrain == t).collect();
            let main = metrics(&sel, Height::Datum, false);
            out.insert(
                kind,
                t,
                Tracking {
                    p_z: main.p_z,
                    p_ydot: main.p_ydot,
                    p_a: main.p_a,
                    runs: main.runs,
                    falls: sel.iter().filter(|r| r.gait && r.fall.is_some()).count(),
                    no_gait: sel.iter().filter(|r| !r.gait).count(),
                    readings: Readings {
                        ground: metrics(&sel, Height::Ground, false),
                        datum_with_falls: metrics(&sel, Height::Datum, true),
                        ground_with_falls: metrics(&sel, Height::Ground, true),
                    },
                },
            );
        }
    }
    out
}

/// One cell of a Table 7 sweep: the closed loop on every terrain, one row each (a cell without a
/// gait has no run). With `fixed = None` (the "initial" reading, hoplab's default) the cell's
/// apex is both the start and the desired apex, and the run starts with the cell's flat-ground
/// gait; with `fixed = Some(w)` every run starts at its cell's apex and tracks the one desired
/// apex w, starting from w's gait control.
pub fn deadbeat_cell<T: Terrain>(
    kind: ModelKind,
    model: &Model,
    cell: Cell,
    terrains: &[(usize, T)],
    options: &Options,
    steps: usize,
    fixed: Option<Target>,
) -> Vec<DeadbeatRow> {
    let Cell { iz, ivy, target: apex } = cell;
    let desired = fixed.unwrap_or(apex);
    let gait = gait_for(model, desired, options);
    let start = Apex { t: 0.0, y: 0.0, z: apex.z, vy: apex.vy };
    terrains
        .iter()
        .map(|(id, terrain)| {
            let mut row = DeadbeatRow {
                model: kind,
                terrain: *id,
                iz,
                ivy,
                z: apex.z,
                vy: apex.vy,
                gait: gait.is_ok(),
                steps: 0,
                fall: Some(Failure::NoGait),
                p_z: None,
                p_ydot: None,
                p_a: None,
                p_z_ground: None,
                p_a_ground: None,
                evaluations_per_step: None,
            };
            if let Ok(g) = &gait {
                let run =
                    closed_loop_from(model, terrain, start, desired, &g.control, steps, &options.settings, |_, _| {});
                if let Ok(r) = run {
                    row.steps = r.steps;
                    row.fall = r.fall.map(Into::into);
                    let some = |v: f64| v.is_finite().then_some(v);
                    (row.p_z, row.p_ydot, row.p_a) = (some(r.p_z), some(r.p_vy), some(r.p_a));
                    (row.p_z_ground, row.p_a_ground) = (some(r.p_z_ground), some(r.p_a_ground));
                    row.evaluations_per_step = Some(r.evaluations_per_step);
                }
            }
            row
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::gaits::fixed_point::Options;
    use crate::analysis::terrain::rough_terrain::gait_for;
    use crate::ground::Profile;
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
            let r = db.residual(apex, &gait.control, &u).unwrap();
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-5 * (1.0 + b.abs());
            let exact = db.exact_state_jacobian(apex, &gait.control).unwrap();
            let fd = db.fd_state_jacobian(apex, &gait.control, &u, r).unwrap();
            for i in 0..2 {
                for k in 0..2 {
                    assert!(close(exact[i][k], fd[i][k]), "{kind:?} state J[{i}][{k}]: {exact:?} vs {fd:?}");
                }
            }
            match db.exact_control_jacobian(apex, &gait.control) {
                Some(exact) => {
                    let fd = db.fd_jacobian(apex, &gait.control, &u, r).unwrap();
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

    #[test]
    fn md_slip_tracks_better_than_slip_on_terrain_3() {
        let desired = Target { z: 1.5, vy: 3.2 };
        let terrain = Profile::paper(3).unwrap();
        let run = |kind, c| {
            let model = Model::new(kind, 36.0, c).unwrap();
            let gait = gait_for(&model, desired, &Options { settings: s(), ..Options::default() }).unwrap();
            closed_loop(&model, &terrain, desired, &gait.control, 40, &s(), |_, _| {}).unwrap()
        };
        let (slip, md) = (run(ModelKind::Slip, 0.0), run(ModelKind::MdSlip, 0.96));
        assert_eq!((slip.fall, md.fall), (None, None));
        assert!(md.p_a < slip.p_a, "MD {md:?} vs SLIP {slip:?}");
        assert!(md.p_a > 0.0 && md.p_a < 5.0);
    }

    /// Table 7's "fixed desired apex" reading: from another apex on flat ground the first stride
    /// lands on the desired apex, so the tracking errors over the run are those of the first
    /// apex only (tiny); on flat ground the height from the ground below is the height from the
    /// datum.
    #[test]
    fn a_fixed_desired_apex_is_reached_and_both_height_readings_agree_on_flat_ground() {
        let model = Model::new(ModelKind::MdSlip, 36.0, 0.96).unwrap();
        let desired = Target { z: 1.4, vy: 2.0 };
        let gait = gait_for(&model, desired, &Options { settings: s(), ..Options::default() }).unwrap();
        let start = Apex::new(1.36, 2.08).unwrap();
        let r = closed_loop_from(&model, &Flat, start, desired, &gait.control, 8, &s(), |_, _| {}).unwrap();
        assert_eq!((r.steps, r.fall), (8, None));
        assert!(r.p_a < 1e-4, "{r:?}");
        assert_eq!((r.p_z_ground, r.p_a_ground), (r.p_z, r.p_a));
        // On terrain 6 (mean -0.071) the ground reading differs by about the terrain's offset.
        let t6 = Profile::paper(6).unwrap();
        let r = closed_loop(&model, &t6, desired, &gait.control, 20, &s(), |_, _| {}).unwrap();
        assert!(r.fall.is_none() && r.p_z_ground > r.p_z && r.p_z_ground > 2.0, "{r:?}");
    }

    /// The readings' statistics: falls excluded or included over the apexes reached.
    #[test]
    fn table7_readings_select_their_runs() {
        let row = |fall: Option<FallCode>, p: f64| DeadbeatRow {
            model: ModelKind::Slip,
            terrain: 2,
            iz: 0,
            ivy: 0,
            z: 1.5,
            vy: 2.0,
            gait: true,
            steps: 3,
            fall: fall.map(Into::into),
            p_z: Some(p),
            p_ydot: Some(p),
            p_a: Some(p),
            p_z_ground: Some(10.0 * p),
            p_a_ground: Some(10.0 * p),
            evaluations_per_step: None,
        };
        let rows = [row(None, 1.0), row(None, 3.0), row(Some(FallCode::BodyHitsTerrain), 8.0)];
        let refs: Vec<&DeadbeatRow> = rows.iter().collect();
        let ex = metrics(&refs, Height::Datum, false);
        assert_eq!((ex.runs, ex.p_a.mean, ex.p_a.std), (2, 2.0, 1.0));
        let inc = metrics(&refs, Height::Ground, true);
        assert_eq!((inc.runs, inc.p_z.mean, inc.p_ydot.mean), (3, 40.0, 4.0));
    }

    #[test]
    fn mean_std_of_a_known_sample() {
        let (m, sd) = mean_std(&[1.0, 2.0, 3.0, 4.0]);
        assert!((m - 2.5).abs() < 1e-15 && (sd - 1.25f64.sqrt()).abs() < 1e-15);
    }
}

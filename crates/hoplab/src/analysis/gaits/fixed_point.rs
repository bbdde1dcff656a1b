//! Periodic gaits: fixed points w* = F_a^a(w*) of the apex map (paper 2, eq. 37) on flat ground,
//! for the control parameters each model leaves free, with their stability (eqs. 38-42).
//!
//! - Conservative SLIP: theta_td. Energy is conserved, so ydot_a1 = ydot* implies z_a1 = z*;
//!   hoplab solves the ydot equation (it is defined wherever the stride reaches an apex, and the z
//!   equation then holds to the integration error), then checks both.
//! - TD-SLIP: theta_td and alpha. For each theta, alpha restores the apex energy (a monotone 1-D
//!   problem); then theta solves the ydot equation.
//! - MD-SLIP symmetric (C0 = C1 = 0): theta_td from t_b = t_theta0 (eqs. 34-36), checked against
//!   the full map.
//! - MD-SLIP with theta_td given: C0 and C1 by damped Newton iteration (the paper's Sect. 4.2:
//!   "the touchdown angle is chosen appropriately by adjusting C0 and C1").
//!
//! One-dimensional unknowns are bracketed on a grid and refined with Brent's method, so that every
//! fixed point in the searched range is reported; none found is a typed outcome.

use crate::analysis::gaits::stability::{apex_jacobian, classify, eigenvalues, Difference, Stability};
use crate::ground::Flat;
use crate::hybrid::{root::brent, Settings};
use crate::models::apex_map::{stride, Apex, Stride, Target};
use crate::models::md_slip::symmetric_times;
use crate::models::sensitivity::{exact_apex_jacobian, Jacobian, JacobianMethod};
use crate::models::{Control, Fall, Model, Polar, Stance};
pub use crate::numerics::{newton2, newton2_with};
use crate::params::ParamError;

/// Which control parameters are solved for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Unknowns {
    /// Conservative SLIP: theta_td.
    Theta,
    /// TD-SLIP: theta_td and alpha.
    ThetaAlpha,
    /// MD-SLIP, C0 = C1 = 0: theta_td.
    MdSymmetric,
    /// MD-SLIP with the given theta_td: C0 and C1.
    MdC0C1 { theta: f64 },
}

impl Unknowns {
    /// The natural unknowns of a model (MD-SLIP: the symmetric gait).
    pub fn natural(model: &Model) -> Result<Self, FixedPointError> {
        match model {
            Model::Slip(s) if s.leg.c == 0.0 => Ok(Unknowns::Theta),
            Model::Slip(_) => Err(FixedPointError::NoFixedPoint(NoGait::Dissipative)),
            Model::ActiveSlip(_) => Err(FixedPointError::NoFixedPoint(NoGait::ActiveSymmetric)),
            Model::TdSlip(_) => Ok(Unknowns::ThetaAlpha),
            Model::MdSlip(_) => Ok(Unknowns::MdSymmetric),
        }
    }
}

/// A periodic gait and its stability.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FixedPoint {
    pub control: Control,
    /// One application of the map from the target.
    pub next: Apex,
    /// max(|z_a1 - z*|, |ydot_a1 - ydot*|).
    pub residual: f64,
    pub jacobian: [[f64; 2]; 2],
    pub jacobian_method: JacobianMethod,
    pub stability: Stability,
    pub stance_time: f64,
    pub theta_lo: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FixedPointError {
    #[error("no fixed point: {0}")]
    NoFixedPoint(NoGait),
    #[error("invalid target: {0}")]
    InvalidTarget(BadTarget),
}

impl FixedPointError {
    /// The reason alone, without the kind (the `reason` column of a stability map).
    pub fn reason(&self) -> String {
        match self {
            FixedPointError::NoFixedPoint(g) => g.to_string(),
            FixedPointError::InvalidTarget(b) => b.to_string(),
        }
    }
}

/// Why a model has no periodic gait through a target.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error, serde::Serialize)]
#[serde(tag = "code", rename_all = "snake_case")]
pub enum NoGait {
    #[error("the dissipative SLIP loses energy every stride and has no actuator to restore it: it has no periodic gait (use td-slip or md-slip)")]
    Dissipative,
    #[error("the active SLIP enforces a symmetric stance: every touchdown angle is periodic and the apex-map Jacobian is the identity, so the linearization is inconclusive (paper 2, Sect. 4.1)")]
    ActiveSymmetric,
    #[error("no control in the searched range makes (z = {z}, vy = {vy}) periodic")]
    NoControl { z: f64, vy: f64 },
    #[error("every control in the searched box falls within one stride from (z = {z}, vy = {vy})")]
    EveryControlFalls { z: f64, vy: f64 },
}

/// A target apex no periodic gait can have.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error, serde::Serialize)]
#[serde(tag = "code", rename_all = "snake_case")]
pub enum BadTarget {
    #[error("z = {z}: the apex height of a periodic gait must be at least the leg rest length 1")]
    ApexBelowRestLength { z: f64 },
    #[error("vy = {vy}: the apex speed must be finite and >= 0")]
    Speed { vy: f64 },
}

/// Search settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    pub settings: Settings,
    /// Finite-difference step of the Jacobian (paper: 1e-5).
    pub jacobian_step: f64,
    pub scheme: Difference,
    /// Touchdown angles searched, and grid points for bracketing.
    pub theta_min: f64,
    pub theta_max: f64,
    pub theta_samples: usize,
    /// A fixed point is accepted when one map application returns to within this.
    pub accept: f64,
    /// The Jacobian from the variational equations (exact; the default) where the model has
    /// them, else finite differences with `jacobian_step` and `scheme`.
    pub exact_jacobian: bool,
    /// Which MD-SLIP gait a sweep cell holds (`rough_terrain::gait_for`); the searches here
    /// ignore it.
    pub md_gait: MdGait,
    /// The control precision of a sweep cell's TD-SLIP gait (`rough_terrain::gait_for`): its
    /// (theta_td, alpha) rounded to the nearest multiple of this (0: as solved, to ~1e-12). The
    /// gait's `stable` and `max_eigenvalue` stay the solved gait's. The open-loop sweep holds the
    /// rounded control every stride; the deadbeat sweep uses it for the first stride only (its
    /// controller solves each later stride's control).
    pub td_precision: f64,
}

/// Which of a target's MD-SLIP gaits the robustness sweeps hold (paper 2, Sect. 5 does not say).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MdGait {
    /// C0 = C1 = 0 (Sect. 4.2's symmetric gait): a member of a one-parameter family with a unit
    /// eigenvalue.
    #[default]
    Symmetric,
    /// Eq. 43: the touchdown angle (C0, C1 solved) that minimizes max |lambda| between the
    /// symmetric gait and the largest stable one (as `hoplab optimize-gait`); the symmetric gait
    /// where the family has no stable member.
    Optimal,
}

impl std::str::FromStr for MdGait {
    type Err = ParamError;
    fn from_str(s: &str) -> Result<Self, ParamError> {
        match s.trim() {
            "symmetric" => Ok(MdGait::Symmetric),
            "optimal" => Ok(MdGait::Optimal),
            other => Err(ParamError::choice(
                "md_gait",
                format!("{other:?}: the MD-SLIP gait is `symmetric` (C0 = C1 = 0) or `optimal` (eq. 43)"),
            )),
        }
    }
}

impl Default for Options {
    fn default() -> Self {
        Self {
            settings: Settings::with_tolerance(1e-12, 1e-13),
            jacobian_step: 1e-5,
            scheme: Difference::Forward,
            theta_min: 0.002,
            theta_max: 1.0,
            theta_samples: 96,
            accept: 1e-9,
            exact_jacobian: true,
            md_gait: MdGait::Symmetric,
            td_precision: 0.0,
        }
    }
}

impl Options {
    /// The default search with `settings`, its acceptance at least ten times the integrator's
    /// tolerance (a map evaluated at rtol 1e-9 cannot return to 1e-9 reliably: at the old fixed
    /// 1e-9, 12 % of the SLIP gaits of a sweep at rtol 1e-9 were rejected).
    pub fn with_settings(settings: Settings) -> Self {
        Self { settings, accept: (10.0 * settings.rtol).max(1e-9), ..Self::default() }
    }
}

fn apex(t: &Target) -> Apex {
    Apex { t: 0.0, y: 0.0, z: t.z, vy: t.vy }
}

fn run(model: &Model, target: &Target, control: &Control, s: &Settings) -> Stride {
    stride(model, &Flat, apex(target), control, s, None)
}

/// Touchdown polar state on flat ground from the target apex.
pub fn touchdown_state(target: &Target, theta: f64) -> Option<Polar> {
    let drop = target.z - theta.cos();
    if drop <= 0.0 {
        return None;
    }
    Some(crate::models::flight::touchdown(theta, target.vy, -(2.0 * drop).sqrt()))
}

/// Brackets the sign changes of `g` on a grid of `n` points over [a, b] (NaN where undefined) and
/// refines each with Brent's method.
fn all_roots(g: &mut dyn FnMut(f64) -> f64, a: f64, b: f64, n: usize, xtol: f64) -> Vec<f64> {
    let mut roots = Vec::new();
    let mut prev: Option<(f64, f64)> = None;
    for i in 0..n {
        let x = a + (b - a) * i as f64 / (n - 1) as f64;
        let gx = g(x);
        if !gx.is_finite() {
            prev = None;
            continue;
        }
        if let Some((xp, gp)) = prev {
            if gp.signum() != gx.signum() || gx == 0.0 {
                if let Some(r) = brent(&mut *g, xp, x, gp, gx, xtol) {
                    if roots.last().is_none_or(|&l: &f64| (r - l).abs() > 1e-10) {
                        roots.push(r);
                    }
                }
            }
        }
        prev = Some((x, gx));
    }
    roots
}

/// The map's Jacobian at the target with `control`: exact where the model has it and `o` asks
/// for it, else finite differences.
pub fn jacobian_of(
    model: &Model,
    target: &Target,
    control: &Control,
    o: &Options,
) -> Result<(Jacobian, JacobianMethod), Fall> {
    if o.exact_jacobian {
        if let Some(exact) = exact_apex_jacobian(model, target.z, target.vy, control, &o.settings) {
            return exact;
        }
    }
    let j = apex_jacobian(model, target.z, target.vy, control, &o.settings, o.jacobian_step, o.scheme)?;
    let method = match o.scheme {
        Difference::Forward => JacobianMethod::ForwardDifference,
        Difference::Central => JacobianMethod::CentralDifference,
    };
    Ok((j, method))
}

/// Completes a candidate: one map application, residual, Jacobian and verdict.
pub fn assess(model: &Model, target: &Target, control: Control, family: bool, o: &Options) -> Result<FixedPoint, Fall> {
    let s = run(model, target, &control, &o.settings);
    let next = s.next.clone()?;
    let residual = (next.z - target.z).abs().max((next.vy - target.vy).abs());
    let (jacobian, jacobian_method) = jacobian_of(model, target, &control, o)?;
    let stability = classify(eigenvalues(&jacobian), family);
    Ok(FixedPoint {
        control,
        next,
        residual,
        jacobian,
        jacobian_method,
        stability,
        stance_time: s.stance_time().unwrap_or(f64::NAN),
        theta_lo: s.liftoff.map(|l| l.theta).unwrap_or(f64::NAN),
    })
}

/// The energy-restoring alpha of TD-SLIP for a touchdown angle (NaN when none). The apex energy
/// is nearly linear in alpha (the torque's work is), so a secant iteration converges in a few
/// strides, started from `guess` (the alpha of a nearby touchdown angle) or from alpha = 0;
/// Brent's method on the bracket takes over if it does not.
fn td_alpha(model: &Model, target: &Target, theta: f64, s: &Settings, guess: Option<f64>) -> (f64, f64) {
    let e_star = 0.5 * target.vy * target.vy + target.z;
    let mut probe = AlphaProbe { model, target, theta, s, e_star, last_alpha: f64::NAN, last_vy: f64::NAN };
    let alpha = td_alpha_root(&mut |a| probe.energy_error(a), e_star, guess);
    // The apex speed at alpha: from the last stride run when that was at alpha (no extra stride).
    if alpha.is_finite()
        && (probe.last_alpha == alpha || probe.energy_error(alpha).is_finite())
        && probe.last_vy.is_finite()
    {
        (alpha, probe.last_vy)
    } else if guess.is_some() {
        td_alpha(model, target, theta, s, None)
    } else {
        (f64::NAN, f64::NAN)
    }
}

/// The apex energy error of TD-SLIP strides at one touchdown angle as a function of alpha,
/// remembering the last stride's alpha and apex speed.
struct AlphaProbe<'a> {
    model: &'a Model,
    target: &'a Target,
    theta: f64,
    s: &'a Settings,
    e_star: f64,
    last_alpha: f64,
    last_vy: f64,
}

impl AlphaProbe<'_> {
    fn energy_error(&mut self, alpha: f64) -> f64 {
        self.last_alpha = alpha;
        let control = Control { theta_td: self.theta, alpha, ..Control::default() };
        match run(self.model, self.target, &control, self.s).next {
            Ok(a) => {
                self.last_vy = a.vy;
                a.energy() - self.e_star
            }
            Err(_) => {
                self.last_vy = f64::NAN;
                f64::NAN
            }
        }
    }
}

fn td_alpha_root(e: &mut dyn FnMut(f64) -> f64, e_star: f64, guess: Option<f64>) -> f64 {
    let tol = 1e-12 * e_star;
    let (mut a0, mut a1) = match guess.filter(|g| g.is_finite() && *g > 0.0) {
        Some(g) => (g, 1.02 * g),
        None => (0.0, 0.25),
    };
    let mut e0 = e(a0);
    if !e0.is_finite() {
        // Without a neighbour's alpha the search starts unactuated; where that stride falls it
        // gives up (the warm start from a neighbouring touchdown angle follows a gait family into
        // such regions).
        return f64::NAN;
    }
    let mut e1 = e(a1);
    // The tightest bracket seen: e(lo) < 0 < e(hi).
    let mut br = Bracket::default();
    br.record(a0, e0);
    br.record(a1, e1);
    for _ in 0..30 {
        if e1.is_finite() && e1.abs() <= tol {
            return a1;
        }
        let next = if e0.is_finite() && e1.is_finite() && e1 != e0 {
            let n = a1 - e1 * (a1 - a0) / (e1 - e0); // secant
            if n.is_finite() && n >= 0.0 {
                n.min(4.0 * a1.max(0.25))
            } else {
                2.0 * a1.max(0.25)
            }
        } else if !e1.is_finite() {
            // The last trial fell: go back half way towards the last good point.
            let good = if e0.is_finite() {
                a0
            } else if br.lo.is_finite() {
                br.lo
            } else {
                0.0
            };
            0.5 * (good + a1)
        } else {
            2.0 * a1.max(0.25)
        };
        // Stay inside a known bracket.
        let next = if br.complete() && !(next > br.lo.min(br.hi) && next < br.lo.max(br.hi)) {
            0.5 * (br.lo + br.hi)
        } else {
            next
        };
        if e1.is_finite() {
            (a0, e0) = (a1, e1);
        }
        a1 = next;
        e1 = e(a1);
        br.record(a1, e1);
    }
    if br.complete() {
        return brent(e, br.lo, br.hi, br.e_lo, br.e_hi, 1e-14).unwrap_or(f64::NAN);
    }
    f64::NAN
}

/// The tightest sign bracket seen by an iteration: e(lo) < 0 < e(hi).
struct Bracket {
    lo: f64,
    e_lo: f64,
    hi: f64,
    e_hi: f64,
}

impl Default for Bracket {
    fn default() -> Self {
        Self { lo: f64::NAN, e_lo: f64::NAN, hi: f64::NAN, e_hi: f64::NAN }
    }
}

impl Bracket {
    fn record(&mut self, a: f64, ea: f64) {
        if ea.is_finite() && ea < 0.0 && (self.lo.is_nan() || a > self.lo) {
            (self.lo, self.e_lo) = (a, ea);
        }
        if ea.is_finite() && ea > 0.0 && (self.hi.is_nan() || a < self.hi) {
            (self.hi, self.e_hi) = (a, ea);
        }
    }
    fn complete(&self) -> bool {
        self.lo.is_finite() && self.hi.is_finite()
    }
}

/// TD-SLIP's alpha range of the complete gait search: |alpha| <= this.
pub const TD_ALPHA_MAX: f64 = 4.0;
/// Grid of the complete search over (theta_td, alpha) (every 0.09 rad by 0.67).
const TD_SCAN: (usize, usize) = (12, 13);

/// The residual (z_a1 - z*, ydot_a1 - ydot*) of one TD-SLIP stride, `None` after a fall.
fn td_residual(model: &Model, target: &Target, x: [f64; 2], s: &Settings) -> Option<[f64; 2]> {
    let c = Control { theta_td: x[0], alpha: x[1], ..Control::default() };
    c.validate().ok()?;
    let a = run(model, target, &c, s).next.ok()?;
    Some([a.z - target.z, a.vy - target.vy])
}

/// The complete TD-SLIP gait search: the residual over a grid of the box theta_td in
/// [theta_min, theta_max] x alpha in [-TD_ALPHA_MAX, TD_ALPHA_MAX], damped Newton (with the exact
/// (theta, alpha) Jacobian) from every local minimum of |residual|, the distinct solutions.
pub fn td_box_gaits(model: &Model, target: &Target, o: &Options) -> BoxSearch {
    let s = &o.settings;
    let (nt, na) = TD_SCAN;
    let at = |i: usize, j: usize| {
        [
            o.theta_min + (o.theta_max - o.theta_min) * i as f64 / (nt - 1) as f64,
            -TD_ALPHA_MAX + 2.0 * TD_ALPHA_MAX * j as f64 / (na - 1) as f64,
        ]
    };
    let norm = |r: Option<[f64; 2]>| r.map_or(f64::INFINITY, |r| r[0].abs().max(r[1].abs()));
    let grid: Vec<f64> = (0..nt * na).map(|k| norm(td_residual(model, target, at(k / na, k % na), s))).collect();
    let value = |i: isize, j: isize| {
        if i < 0 || j < 0 || i >= nt as isize || j >= na as isize {
            f64::INFINITY
        } else {
            grid[i as usize * na + j as usize]
        }
    };
    let mut seeds: Vec<(f64, [f64; 2])> = (0..nt * na)
        .filter_map(|k| {
            let (i, j) = ((k / na) as isize, (k % na) as isize);
            let v = grid[k];
            let minimum = v.is_finite()
                && (-1..=1).all(|di| (-1..=1).all(|dj| (di == 0 && dj == 0) || value(i + di, j + dj) >= v));
            minimum.then(|| (v, at(k / na, k % na)))
        })
        .collect();
    seeds.sort_by(|a, b| a.0.total_cmp(&b.0));
    let f = |x: [f64; 2]| td_residual(model, target, x, s);
    let jac = |x: [f64; 2], _: [f64; 2]| {
        let c = Control { theta_td: x[0], alpha: x[1], ..Control::default() };
        crate::models::sensitivity::td_control_jacobian(model, target.z, target.vy, &c, s).ok()
    };
    let mut out: Vec<[f64; 2]> = Vec::new();
    for (_, x0) in seeds.into_iter().take(12) {
        if let Some(x) = newton2_with(&f, &jac, x0, 0.1 * o.accept) {
            if out.iter().all(|y| (y[0] - x[0]).abs() > 1e-7 || (y[1] - x[1]).abs() > 1e-7) {
                out.push(x);
            }
        }
    }
    BoxSearch { gaits: out, falls: grid.iter().filter(|v| v.is_infinite()).count(), points: nt * na }
}

/// The outcome of `td_box_gaits`: the gaits found, and how many grid points fell.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxSearch {
    pub gaits: Vec<[f64; 2]>,
    pub falls: usize,
    pub points: usize,
}

/// MD-SLIP with the touchdown angle `theta` given: the (C0, C1) that make `target` periodic, by
/// damped Newton iteration from `guess` (paper 2, Sect. 4.2).
pub fn md_c0_c1(model: &Model, target: &Target, theta: f64, guess: [f64; 2], o: &Options) -> Option<Control> {
    let control = |c: [f64; 2]| Control { theta_td: theta, c0: c[0], c1: c[1], alpha: 0.0 };
    let f = |c: [f64; 2]| -> Option<[f64; 2]> {
        let a = run(model, target, &control(c), &o.settings).next.ok()?;
        Some([a.z - target.z, a.vy - target.vy])
    };
    newton2(&f, guess, 0.1 * o.accept).map(control)
}

/// All fixed points for `target` with the given unknowns, each checked to `o.accept`.
pub fn fixed_points(
    model: &Model,
    target: Target,
    unknowns: Unknowns,
    o: &Options,
) -> Result<Vec<FixedPoint>, FixedPointError> {
    if !(target.z.is_finite() && target.z >= 1.0) {
        return Err(FixedPointError::InvalidTarget(BadTarget::ApexBelowRestLength { z: target.z }));
    }
    if !(target.vy.is_finite() && target.vy >= 0.0) {
        return Err(FixedPointError::InvalidTarget(BadTarget::Speed { vy: target.vy }));
    }
    let s = &o.settings;
    let mut all_fall = false;
    let (candidates, family): (Vec<Control>, bool) = match unknowns {
        Unknowns::Theta => {
            let mut g = |th: f64| match run(model, &target, &Control::slip(th), s).next {
                Ok(a) => a.vy - target.vy,
                Err(_) => f64::NAN,
            };
            (
                all_roots(&mut g, o.theta_min, o.theta_max, o.theta_samples, 1e-14)
                    .into_iter()
                    .map(Control::slip)
                    .collect(),
                true,
            )
        }
        Unknowns::MdSymmetric => {
            let leg = model.leg();
            let mut g = |th: f64| match touchdown_state(&target, th).map(|x| symmetric_times(leg, &x)) {
                Some(Ok((t_b, t_th0))) => t_b - t_th0,
                _ => f64::NAN,
            };
            (
                all_roots(&mut g, o.theta_min, o.theta_max, o.theta_samples, 1e-14)
                    .into_iter()
                    .map(Control::slip)
                    .collect(),
                true,
            )
        }
        Unknowns::ThetaAlpha => {
            // alpha of the last evaluated touchdown angle warm-starts the next one; every
            // (theta, alpha) evaluated is kept, and each root takes the alpha of the evaluated
            // angle nearest to it (Brent returns an evaluated point, so that is the root itself).
            let mut evaluated = Vec::<(f64, f64)>::new();
            let mut g = |th: f64| {
                let guess = evaluated.last().map(|p| p.1).filter(|a| a.is_finite());
                let (alpha, vy1) = td_alpha(model, &target, th, s, guess);
                evaluated.push((th, alpha));
                vy1 - target.vy
            };
            // Each evaluation is a nested alpha solve: refine theta to 1e-12 only (ample for 1e-9).
            let roots = all_roots(&mut g, o.theta_min, o.theta_max, (o.theta_samples / 4).max(8), 1e-12);
            let ev = &evaluated;
            // Polish each (theta, alpha) on both equations with Newton's method: the nested
            // solve can leave residuals of a few 1e-9; Newton takes them below 1e-10.
            let residual = |x: [f64; 2]| -> Option<[f64; 2]> {
                let a =
                    run(model, &target, &Control { theta_td: x[0], alpha: x[1], ..Control::default() }, s).next.ok()?;
                Some([a.z - target.z, a.vy - target.vy])
            };
            let mut controls: Vec<Control> = roots
                .into_iter()
                .filter_map(|th| {
                    ev.iter().min_by(|a, b| (a.0 - th).abs().total_cmp(&(b.0 - th).abs())).map(|p| [th, p.1])
                })
                .map(|x| newton2(&residual, x, 0.1 * o.accept).unwrap_or(x))
                .map(|x| Control { theta_td: x[0], alpha: x[1], ..Control::default() })
                .collect();
            // The nested search follows one branch of alpha >= 0 from the unactuated stance; the
            // scan of the whole (theta, alpha) box finds the others (alpha of both signs).
            let scan = td_box_gaits(model, &target, o);
            all_fall = scan.falls == scan.points;
            for x in scan.gaits {
                let new = controls.iter().all(|c| (c.theta_td - x[0]).abs() > 1e-7 || (c.alpha - x[1]).abs() > 1e-7);
                if new {
                    controls.push(Control { theta_td: x[0], alpha: x[1], ..Control::default() });
                }
            }
            (controls, false)
        }
        Unknowns::MdC0C1 { theta } => {
            let controls: Vec<Control> = md_c0_c1(model, &target, theta, [0.0, 0.0], o).into_iter().collect();
            let family = controls.iter().all(|c| c.c0.abs() < 1e-9 && c.c1.abs() < 1e-9);
            (controls, family)
        }
    };
    let found: Vec<FixedPoint> = candidates
        .into_iter()
        .filter_map(|c| assess(model, &target, c, family, o).ok())
        .filter(|fp| fp.residual <= o.accept)
        .collect();
    if found.is_empty() {
        let (z, vy) = (target.z, target.vy);
        return Err(FixedPointError::NoFixedPoint(if all_fall {
            NoGait::EveryControlFalls { z, vy }
        } else {
            NoGait::NoControl { z, vy }
        }));
    }
    Ok(found)
}

/// The gait a map or a sweep uses for `target`, with the number of gaits found: the stable one
/// with the smallest decisive eigenvalue magnitude if any is stable, otherwise the one with the
/// smallest magnitude.
pub fn preferred_gait(
    model: &Model,
    target: Target,
    unknowns: Unknowns,
    o: &Options,
) -> (Result<FixedPoint, FixedPointError>, usize) {
    match fixed_points(model, target, unknowns, o) {
        Ok(fps) => {
            let n = fps.len();
            let best = fps
                .into_iter()
                .min_by(|a, b| {
                    (!a.stability.stable, a.stability.max_abs)
                        .partial_cmp(&(!b.stability.stable, b.stability.max_abs))
                        .unwrap_or(std::cmp::Ordering::Equal)
                })
                .ok_or(FixedPointError::NoFixedPoint(NoGait::NoControl { z: target.z, vy: target.vy }));
            (best, n)
        }
        Err(e) => (Err(e), 0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::ModelKind;

    fn reference() -> serde_json::Value {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/reference-values.json");
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
    }

    #[test]
    fn slip_fixed_points_match_reference_angles_and_eigenvalues() {
        let refv = reference();
        let model = Model::new(ModelKind::Slip, 36.0, 0.0).unwrap();
        for row in refv["slip_fixed_points"]["rows"].as_array().unwrap() {
            let f = |k: &str| row[k].as_f64().unwrap();
            let fps =
                fixed_points(&model, Target { z: f("za"), vy: f("yd") }, Unknowns::Theta, &Options::default()).unwrap();
            let fp = fps
                .iter()
                .min_by(|a, b| {
                    (a.control.theta_td - f("theta_td")).abs().total_cmp(&(b.control.theta_td - f("theta_td")).abs())
                })
                .unwrap();
            assert!((fp.control.theta_td - f("theta_td")).abs() < 1e-9, "{row}: {:?}", fp.control);
            assert!(fp.residual <= 1e-9);
            let i = 1 - fp.stability.trivial.unwrap();
            let lam = fp.stability.eigenvalues[i];
            // The exact (variational) Jacobian: the reference's own error (central differences,
            // h = 1e-4) is about 1e-8.
            assert_eq!(fp.jacobian_method, JacobianMethod::Variational);
            assert!((lam.re - f("nontrivial_eigenvalue")).abs() < 1e-7, "{row}: {lam:?}");
            assert_eq!(fp.stability.stable, row["stable"].as_bool().unwrap());
            // the trivial eigenvalue is 1 (the gait family)
            let t = fp.stability.eigenvalues[fp.stability.trivial.unwrap()];
            assert!((t.re - 1.0).abs() < 1e-9, "{t:?}");
        }
    }

    #[test]
    fn md_slip_symmetric_fixed_point_matches_reference() {
        let refv = reference();
        let row = &refv["md_slip_symmetric_fixed_points"]["rows"][0];
        let f = |k: &str| row[k].as_f64().unwrap();
        let model = Model::new(ModelKind::MdSlip, 36.0, 0.96).unwrap();
        let fps = fixed_points(&model, Target { z: f("za"), vy: f("yd") }, Unknowns::MdSymmetric, &Options::default())
            .unwrap();
        assert_eq!(fps.len(), 1);
        let fp = &fps[0];
        assert!((fp.control.theta_td - f("theta_td")).abs() < 1e-9);
        assert!(fp.residual < 1e-9);
        let i = 1 - fp.stability.trivial.unwrap();
        assert_eq!(fp.jacobian_method, JacobianMethod::VariationalClosedForm);
        let lam = fp.stability.eigenvalues[i].re;
        assert!((lam - f("nontrivial_eigenvalue")).abs() < 1e-7, "{lam} vs {}", f("nontrivial_eigenvalue"));
    }

    /// The complete TD-SLIP search finds every gait that an exhaustive scan finds: Newton (with
    /// difference Jacobians, independent of the search's) from every local minimum of the
    /// residual on an 8x finer grid of the same box, on sample cells, among them the issue's
    /// example (z = 2, vy = 0.512: theta 0.538474, alpha -1.69188, which the alpha >= 0 search missed).
    #[test]
    fn the_complete_td_slip_search_finds_every_gait_of_an_exhaustive_scan() {
        let model = Model::new(ModelKind::TdSlip, 36.0, 0.96).unwrap();
        let o = Options { settings: Settings::with_tolerance(1e-10, 1e-10), ..Options::default() };
        let (mut found_total, mut exhaustive_total) = (0, 0);
        for (z, vy) in [(2.0, 0.512), (1.3, 1.5), (1.6, 2.8), (1.05, 0.4), (1.9, 3.1)] {
            let target = Target { z, vy };
            let found: Vec<[f64; 2]> = fixed_points(&model, target, Unknowns::ThetaAlpha, &o)
                .map(|v| v.iter().map(|g| [g.control.theta_td, g.control.alpha]).collect())
                .unwrap_or_default();
            let (nt, na) = (96, 100); // 8x finer than the search's grid in each direction
            let at = |i: usize, j: usize| {
                [
                    o.theta_min + (o.theta_max - o.theta_min) * i as f64 / (nt - 1) as f64,
                    -TD_ALPHA_MAX + 2.0 * TD_ALPHA_MAX * j as f64 / (na - 1) as f64,
                ]
            };
            let norm = |r: Option<[f64; 2]>| r.map_or(f64::INFINITY, |r| r[0].abs().max(r[1].abs()));
            let g: Vec<f64> =
                (0..nt * na).map(|k| norm(td_residual(&model, &target, at(k / na, k % na), &o.settings))).collect();
            let f = |x: [f64; 2]| td_residual(&model, &target, x, &o.settings);
            let mut exhaustive: Vec<[f64; 2]> = Vec::new();
            for k in 0..nt * na {
                let (i, j) = (k / na, k % na);
                let nb = |di: isize, dj: isize| {
                    let (a, b) = (i as isize + di, j as isize + dj);
                    if a < 0 || b < 0 || a >= nt as isize || b >= na as isize {
                        f64::INFINITY
                    } else {
                        g[a as usize * na + b as usize]
                    }
                };
                if !(g[k].is_finite()
                    && (-1..=1).all(|di| (-1..=1).all(|dj| (di == 0 && dj == 0) || nb(di, dj) >= g[k])))
                {
                    continue;
                }
                if let Some(x) = newton2(&f, at(i, j), 1e-10) {
                    let inside = x[0] >= o.theta_min && x[0] <= o.theta_max && x[1].abs() <= TD_ALPHA_MAX;
                    if inside && exhaustive.iter().all(|y| (y[0] - x[0]).abs() > 1e-6 || (y[1] - x[1]).abs() > 1e-6) {
                        exhaustive.push(x);
                    }
                }
            }
            for x in &exhaustive {
                assert!(
                    found.iter().any(|y| (y[0] - x[0]).abs() < 1e-6 && (y[1] - x[1]).abs() < 1e-6),
                    "({z}, {vy}): the exhaustive scan's gait {x:?} is not among {found:?}"
                );
            }
            found_total += found.len();
            exhaustive_total += exhaustive.len();
            eprintln!("({z}, {vy}): {} gaits found, {} by the exhaustive scan", found.len(), exhaustive.len());
            if z == 2.0 {
                assert!(
                    found.iter().any(|y| (y[0] - 0.538474).abs() < 1e-5 && (y[1] + 1.69188).abs() < 1e-4),
                    "{found:?}"
                );
            }
        }
        assert!(found_total >= 5 && exhaustive_total >= 4, "{found_total} found, {exhaustive_total} by the scan");
    }

    #[test]
    fn td_slip_fixed_point_returns_to_the_target() {
        let model = Model::new(ModelKind::TdSlip, 36.0, 0.96).unwrap();
        let fps = fixed_points(&model, Target { z: 1.3, vy: 1.5 }, Unknowns::ThetaAlpha, &Options::default()).unwrap();
        for fp in &fps {
            assert!(fp.residual <= 1e-9 && fp.control.alpha > 0.0, "{fp:?}");
            assert!(fp.stability.trivial.is_none());
        }
    }

    #[test]
    fn md_slip_c0_c1_for_a_given_touchdown_angle() {
        let model = Model::new(ModelKind::MdSlip, 36.0, 0.96).unwrap();
        let t = Target { z: 1.02, vy: 2.3 };
        let fps = fixed_points(&model, t, Unknowns::MdC0C1 { theta: 0.52 }, &Options::default()).unwrap();
        let fp = &fps[0];
        assert!(fp.residual <= 1e-9);
        assert!(fp.control.c0.abs() + fp.control.c1.abs() > 1e-6, "asymmetric: {:?}", fp.control);
        // At the symmetric angle the solution is C0 = C1 = 0.
        let sym =
            fixed_points(&model, t, Unknowns::MdC0C1 { theta: 0.49531462848264696 }, &Options::default()).unwrap();
        assert!(sym[0].control.c0.abs() < 1e-7 && sym[0].control.c1.abs() < 1e-7, "{:?}", sym[0].control);
    }

    #[test]
    fn no_fixed_point_is_a_typed_outcome() {
        let d = Model::new(ModelKind::DissipativeSlip, 36.0, 0.96).unwrap();
        assert!(matches!(Unknowns::natural(&d), Err(FixedPointError::NoFixedPoint(_))));
        let slip = Model::new(ModelKind::Slip, 36.0, 0.0).unwrap();
        assert!(matches!(
            fixed_points(&slip, Target { z: 0.9, vy: 1.0 }, Unknowns::Theta, &Options::default()),
            Err(FixedPointError::InvalidTarget(_))
        ));
    }

    #[test]
    fn jacobian_step_and_scheme_do_not_change_eigenvalues_to_1e_4() {
        let model = Model::new(ModelKind::Slip, 36.0, 0.0).unwrap();
        let t = Target { z: 1.02, vy: 2.3 };
        let base = fixed_points(&model, t, Unknowns::Theta, &Options::default()).unwrap();
        let fp = base.iter().find(|f| (f.control.theta_td - 0.4349).abs() < 1e-3).unwrap();
        for (h, scheme) in [(1e-4, Difference::Forward), (1e-5, Difference::Central), (1e-6, Difference::Central)] {
            let o = Options { jacobian_step: h, scheme, exact_jacobian: false, ..Options::default() };
            let other = assess(&model, &t, fp.control, true, &o).unwrap();
            for i in 0..2 {
                let (a, b) = (fp.stability.eigenvalues[i], other.stability.eigenvalues[i]);
                assert!((a.re - b.re).abs() < 1e-4 && (a.im - b.im).abs() < 1e-4, "h {h} {scheme:?}: {a:?} vs {b:?}");
            }
        }
    }
}

#[cfg(test)]
mod closed_form_jacobian {
    use super::*;
    use crate::analysis::gaits::stability::{classify, eigenvalues};
    use crate::models::md_slip::{symmetric_apex_map, symmetric_jacobian};
    use crate::models::ModelKind;

    /// Paper 2, Sect. 4.1: closed-form and numerical Jacobians of the symmetric MD-SLIP gait give
    /// eigenvalues within 0.1% of each other.
    #[test]
    fn closed_form_and_numerical_eigenvalues_agree_to_0_1_percent() {
        let model = Model::new(ModelKind::MdSlip, 36.0, 0.96).unwrap();
        let leg = model.leg();
        let mut worst = 0.0f64;
        for (z, vy) in [(1.02, 2.3), (1.2, 1.0), (1.5, 2.0), (1.9, 3.0), (1.05, 0.6)] {
            let t = Target { z, vy };
            let fp = &fixed_points(&model, t, Unknowns::MdSymmetric, &Options::default()).unwrap()[0];
            let th = fp.control.theta_td;
            // The closed-form map returns the gait, as the full map does.
            let (z1, v1) = symmetric_apex_map(leg, th, z, vy).unwrap();
            assert!((z1 - z).abs() < 1e-9 && (v1 - vy).abs() < 1e-9);
            let closed = classify(eigenvalues(&symmetric_jacobian(leg, th, z, vy).unwrap()), true);
            for (a, b) in [
                (closed.eigenvalues[0], fp.stability.eigenvalues[0]),
                (closed.eigenvalues[1], fp.stability.eigenvalues[1]),
            ] {
                let rel = (a.re - b.re).hypot(a.im - b.im) / b.abs();
                worst = worst.max(rel);
                assert!(rel < 1e-3, "({z}, {vy}): closed {a:?} vs numerical {b:?}, {rel:e}");
            }
            assert_eq!(closed.stable, fp.stability.stable);
        }
        eprintln!(
            "MD-SLIP symmetric gait: closed-form vs numerical eigenvalues, worst relative difference {worst:.2e}"
        );
    }
}

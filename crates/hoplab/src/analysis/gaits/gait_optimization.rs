//! Asymmetric MD-SLIP gaits and the optimization of their stability (paper 2, Sect. 4.2,
//! eq. 43, Figs. 8-10). For a target apex w*, every touchdown angle theta_td near the symmetric
//! one has control parameters (C0, C1) that make w* periodic; the family is followed by
//! continuation in theta_td (Newton warm-started from the neighbour), and along it
//! - Fig. 8: the eigenvalue magnitudes against theta_td;
//! - Fig. 9: the largest theta_td whose gait is stable (both |lambda| < 1);
//! - Fig. 10: the angle bisector (theta_td + theta_lo)/2 of that gait;
//! - eq. 43: min over theta_td (C0, C1 solved) of max |lambda|, by Brent's method from `argmin`.

use crate::analysis::gaits::fixed_point::{assess, fixed_points, md_c0_c1, Options, Unknowns};

use crate::analysis::gaits::stability::Stability;
use crate::models::apex_map::Target;
use crate::models::{Control, Model};
use argmin::core::{CostFunction, Executor, State};
use argmin::solver::brent::BrentOpt;

/// One member of the gait family at a target apex.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FamilyGait {
    pub control: Control,
    pub stability: Stability,
    pub theta_lo: f64,
    /// (theta_td + theta_lo) / 2: zero for a symmetric gait (Fig. 10).
    pub bisector: f64,
}

fn solve(model: &Model, target: &Target, theta: f64, guess: [f64; 2], o: &Options) -> Option<FamilyGait> {
    let control = md_c0_c1(model, target, theta, guess, o)?;
    let fp = assess(model, target, control, false, o).ok()?;
    (fp.residual <= o.accept).then_some(FamilyGait {
        control: fp.control,
        stability: fp.stability,
        theta_lo: fp.theta_lo,
        bisector: 0.5 * (fp.control.theta_td + fp.theta_lo),
    })
}

/// The symmetric touchdown angle theta* (C0 = C1 = 0) of the target, if any.
pub fn symmetric_theta(model: &Model, target: Target, o: &Options) -> Option<f64> {
    fixed_points(model, target, Unknowns::MdSymmetric, o).ok()?.first().map(|f| f.control.theta_td)
}

/// The family at the touchdown angles `thetas` (ascending), by continuation outwards from the
/// symmetric gait; `None` where Newton's method lost the family.
pub fn family(model: &Model, target: Target, thetas: &[f64], o: &Options) -> Vec<Option<FamilyGait>> {
    let Some(th_sym) = symmetric_theta(model, target, o) else {
        return vec![None; thetas.len()];
    };
    let mut out = vec![None; thetas.len()];
    let split = thetas.partition_point(|&t| t < th_sym);
    // Upwards from theta*, then downwards.
    for range in [(split..thetas.len()).collect::<Vec<_>>(), (0..split).rev().collect()] {
        let mut guess = [0.0, 0.0];
        for i in range {
            match solve(model, &target, thetas[i], guess, o) {
                Some(g) => {
                    guess = [g.control.c0, g.control.c1];
                    out[i] = Some(g);
                }
                None => break,
            }
        }
    }
    out
}

/// The largest stable touchdown angle of the family (Fig. 9), marching up from theta* in steps of
/// `step` and bisecting the stability boundary to 1e-4 rad.
pub fn max_stable_theta(model: &Model, target: Target, step: f64, o: &Options) -> Option<FamilyGait> {
    let th_sym = symmetric_theta(model, target, o)?;
    let mut guess = [0.0, 0.0];
    let mut last_stable: Option<FamilyGait> = None;
    let mut th = th_sym + step;
    let mut first_bad = None;
    while th < 1.2 {
        match solve(model, &target, th, guess, o) {
            Some(g) if g.stability.stable => {
                guess = [g.control.c0, g.control.c1];
                last_stable = Some(g);
                th += step;
            }
            _ => {
                first_bad = Some(th);
                break;
            }
        }
    }
    // A stable band thinner than `step` above theta*: look closer before giving up.
    if last_stable.is_none() {
        let mut h = step;
        for _ in 0..6 {
            h *= 0.5;
            if let Some(g) = solve(model, &target, th_sym + h, [0.0, 0.0], o).filter(|g| g.stability.stable) {
                last_stable = Some(g);
                first_bad = Some(th_sym + 2.0 * h);
                break;
            }
        }
    }
    let mut good = last_stable?;
    if let Some(mut bad) = first_bad {
        while bad - good.control.theta_td > 1e-4 {
            let mid = 0.5 * (bad + good.control.theta_td);
            match solve(model, &target, mid, [good.control.c0, good.control.c1], o) {
                Some(g) if g.stability.stable => good = g,
                _ => bad = mid,
            }
        }
    }
    Some(good)
}

/// max |lambda| along the family, for argmin.
struct MaxEigen<'a> {
    model: &'a Model,
    target: Target,
    guess: [f64; 2],
    options: &'a Options,
}

impl CostFunction for MaxEigen<'_> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, theta: &f64) -> Result<f64, argmin::core::Error> {
        Ok(solve(self.model, &self.target, *theta, self.guess, self.options)
            .map(|g| g.stability.max_abs)
            .unwrap_or(10.0))
    }
}

/// Eq. 43 along the family: the touchdown angle in [lo, hi] minimizing max |lambda|, with C0, C1
/// solved (Newton warm-started from `guess`).
pub fn minimize_max_eigenvalue(
    model: &Model,
    target: Target,
    lo: f64,
    hi: f64,
    guess: [f64; 2],
    o: &Options,
) -> Option<FamilyGait> {
    let problem = MaxEigen { model, target, guess, options: o };
    let solver = BrentOpt::new(lo, hi).set_tolerance(1e-6, 1e-8);
    let res = Executor::new(problem, solver).configure(|s| s.max_iters(60)).run().ok()?;
    let theta = *res.state().get_best_param()?;
    solve(model, &target, theta, guess, o)
}

/// Eq. 43 at one apex: the gait that minimizes max |lambda| between the symmetric gait and the
/// largest stable one (Fig. 9's march in steps of `step`); `None` where the family has no stable
/// member.
pub fn optimal_gait(model: &Model, target: Target, step: f64, o: &Options) -> Option<FamilyGait> {
    let th_sym = symmetric_theta(model, target, o)?;
    let top = max_stable_theta(model, target, step, o)?;
    minimize_max_eigenvalue(model, target, th_sym, top.control.theta_td, [0.0, 0.0], o)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::ModelKind;

    #[test]
    fn family_members_are_fixed_points_and_asymmetric() {
        let model = Model::new(ModelKind::MdSlip, 36.0, 0.96).unwrap();
        let t = Target { z: 1.02, vy: 2.3 };
        let o = Options::default();
        let th_sym = symmetric_theta(&model, t, &o).unwrap();
        let thetas: Vec<f64> = (0..9).map(|i| th_sym - 0.02 + 0.01 * i as f64).collect();
        let fam = family(&model, t, &thetas, &o);
        let mut n = 0;
        for (th, g) in thetas.iter().zip(&fam) {
            let Some(g) = g else { continue };
            n += 1;
            assert_eq!(g.control.theta_td, *th);
            if (th - th_sym).abs() > 1e-3 {
                assert!(g.bisector.abs() > 1e-5, "asymmetric at theta {th}: {g:?}");
            }
        }
        assert!(n >= 7, "family lost too early: {n}");
    }

    #[test]
    fn stable_range_above_the_symmetric_angle_and_optimum_inside_it() {
        let model = Model::new(ModelKind::MdSlip, 36.0, 0.96).unwrap();
        let t = Target { z: 1.02, vy: 2.3 };
        let o = Options::default();
        let th_sym = symmetric_theta(&model, t, &o).unwrap();
        let top = max_stable_theta(&model, t, 0.01, &o).unwrap();
        assert!(top.control.theta_td > th_sym && top.stability.stable);
        let best = minimize_max_eigenvalue(&model, t, th_sym, top.control.theta_td, [0.0, 0.0], &o).unwrap();
        assert!(best.stability.max_abs < 1.0);
        assert!(best.control.theta_td >= th_sym - 1e-9 && best.control.theta_td <= top.control.theta_td + 1e-9);
    }
}

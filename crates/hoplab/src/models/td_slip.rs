//! TD-SLIP (paper 2, Sect. 2.3; Ankarali & Saranli): the dissipative SLIP with a hip torque
//! tau(t) = tau0 (1 - t/t_f) for t <= t_f, 0 after (eq. 10), tau0 = alpha / thetadot_td.
//! t_f is the stance's own liftoff time: the fixed point t_f = T_lo(t_f) is solved by secant
//! iteration (with plain iteration as fallback) to the integrator's tolerance, so that the
//! torque vanishes at liftoff. The iterations apply the linear law beyond t_f as well: at the
//! solution the stance never reaches t_f's far side, and without the kink of eq. 10 each
//! integration is 2.4x cheaper (docs/performance.md); a test checks the liftoff against eq. 10.

use super::slip::{integrate_stance, integrate_stance_on, SlipStance, StanceTorque};
use super::{Control, Fall, Leg, Liftoff, Polar, Stance, StanceEngine, StanceSamples, WarmStart};
use crate::hybrid::lanes::{block_on, Engine};
use crate::hybrid::Settings;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TdSlip {
    pub leg: Leg,
}

/// Tolerance on |T_lo(t_f) - t_f|: the integrator's own accuracy (the torque profile, and so the
/// stance, depends on t_f to first order), and at least 1e-14.
fn tf_tol(settings: &Settings) -> f64 {
    settings.rtol.max(1e-14)
}

/// The scout's tolerance relative to the solve's, and the loosest scout used (at rtol above
/// 1e-9 the scout would save too little to pay for a less accurate first secant point).
const SCOUT: f64 = 1e3;
const SCOUT_MAX_RTOL: f64 = 1e-6;
/// No scout when the previous solve's prediction missed its t_f by less than this many
/// tolerances: a full first stance then already lands within interpolation distance.
const SCOUT_MIN_MISS: f64 = 1e5;
/// Nor when the touchdown moved less than this from the previous solve's (the inverse map's
/// evaluations at nearby controls): the prediction is then far better than the last miss.
const SCOUT_MIN_MOVE: f64 = 1e-3;

/// How far below the t_f tolerance the secant's last step must be for its stance to be
/// interpolated rather than integrated (a margin for second derivatives up to 1e3; the test
/// `interpolated_liftoffs_agree_with_integrated_ones` measures them).
const INTERPOLATION_MARGIN: f64 = 1e-3;

/// a + w (b - a), componentwise: the liftoff at a t_f between (or just beyond) two solved ones.
fn interpolate(a: &Liftoff, b: &Liftoff, w: f64) -> Liftoff {
    Liftoff { t: a.t + w * (b.t - a.t), x: std::array::from_fn(|i| a.x[i] + w * (b.x[i] - a.x[i])) }
}

/// What the t_f predictor reads: (theta_td, rdot_td, thetadot_td, tau0).
fn predictor_inputs(x_td: &Polar, tau0: f64) -> [f64; 4] {
    [x_td[1], x_td[2], x_td[3], tau0]
}

/// The previous solve's t_f moved by the learned gradient; the previous t_f itself when the
/// prediction moves it by more than a tenth (a gradient not yet learned along that direction).
fn predicted_tf(warm: &WarmStart, t_f: f64, x: &[f64; 4]) -> f64 {
    let Some(p) = warm.inputs else { return t_f };
    let step: f64 = (0..4).map(|i| warm.gradient[i] * (x[i] - p[i])).sum();
    if step.is_finite() && step.abs() <= 0.1 * t_f {
        t_f + step
    } else {
        t_f
    }
}

/// Smallest input change that updates the gradient: below it the solves' own error (the
/// tolerance, 1e-10) would dominate the difference quotient.
const LEARN_MIN_STEP: f64 = 1e-6;

/// The warm start after a solve at inputs `x` that started from `t0`: t_f, slope, the
/// prediction's miss, and the gradient updated along the step from the previous inputs (Broyden:
/// the one change that makes it exact for that step).
fn learned(warm: &WarmStart, x: [f64; 4], t0: f64, t_f: f64, slope: Option<f64>) -> WarmStart {
    let mut gradient = warm.gradient;
    if let (Some(p), Some(t_prev)) = (warm.inputs, warm.t_f) {
        let dx: [f64; 4] = std::array::from_fn(|i| x[i] - p[i]);
        let ss: f64 = dx.iter().map(|v| v * v).sum();
        if ss >= LEARN_MIN_STEP * LEARN_MIN_STEP {
            let miss = t_f - t_prev - (0..4).map(|i| gradient[i] * dx[i]).sum::<f64>();
            for i in 0..4 {
                gradient[i] += miss * dx[i] / ss;
            }
            if !gradient.iter().all(|g| g.is_finite()) {
                gradient = [0.0; 4];
            }
        }
    }
    let miss = warm.t_f.map(|_| (t0 - t_f).abs());
    WarmStart { t_f: Some(t_f), slope, inputs: Some(x), gradient, miss }
}

impl TdSlip {
    /// Eq. 10 is zero after t_f; at the solution t_f = T_lo that part is never reached, so the
    /// iterations use the linear law throughout: the same root, without a kink to step over.
    fn torque(tau0: f64, t_f: f64) -> StanceTorque {
        StanceTorque::Linear { tau0, t_f }
    }

    fn liftoff_with(
        &self,
        x_td: Polar,
        tau0: f64,
        t_f: f64,
        settings: &Settings,
        samples: Option<&mut StanceSamples>,
    ) -> Result<Liftoff, Fall> {
        let phase = SlipStance { k: self.leg.k, c: self.leg.c, torque: Self::torque(tau0, t_f) };
        integrate_stance(&phase, x_td, settings, samples)
    }

    async fn liftoff_on(
        &self,
        engine: StanceEngine<'_>,
        x_td: Polar,
        tau0: f64,
        t_f: f64,
        settings: &Settings,
    ) -> Result<Liftoff, Fall> {
        integrate_stance_on(engine, self.leg, Self::torque(tau0, t_f), x_td, settings).await
    }

    /// Solves t_f = T_lo(t_f) by secant iteration on h(t_f) = T_lo(t_f) - t_f, starting from
    /// `warm` (the previous stance's t_f and slope dh/dt_f, for a Newton first step) or else from
    /// the unactuated stance time and a plain iteration. Returns t_f, the warm start for the next
    /// solve and the liftoff of that stance.
    pub fn consistent_tf(
        &self,
        x_td: Polar,
        tau0: f64,
        settings: &Settings,
        warm: WarmStart,
    ) -> Result<(f64, WarmStart, Liftoff), Fall> {
        block_on(self.consistent_tf_on(Engine::Scalar, x_td, tau0, settings, warm))
    }

    /// [`TdSlip::consistent_tf`] with its stances on `engine`.
    pub async fn consistent_tf_on(
        &self,
        engine: StanceEngine<'_>,
        x_td: Polar,
        tau0: f64,
        settings: &Settings,
        warm: WarmStart,
    ) -> Result<(f64, WarmStart, Liftoff), Fall> {
        let x = predictor_inputs(&x_td, tau0);
        let t0 = match warm.t_f.filter(|g| g.is_finite() && *g > 0.0) {
            Some(g) => predicted_tf(&warm, g, &x),
            None => self.liftoff_on(engine, x_td, 0.0, 1.0, settings).await?.t,
        };
        let eval = async |tf: f64| -> Result<(f64, Liftoff), Fall> {
            let lo = self.liftoff_on(engine, x_td, tau0, tf, settings).await?;
            Ok((lo.t - tf, lo))
        };
        let tol = tf_tol(settings);
        let done = |t_f: f64, slope: Option<f64>| learned(&warm, x, t0, t_f, slope);
        // The first step: Newton with the previous solve's slope, or a plain iteration.
        let first = |a: f64, ha: f64| {
            let f = match warm.slope.filter(|s| s.is_finite() && *s != 0.0) {
                Some(slope) => a - ha / slope,
                None => a + ha,
            };
            if f.is_finite() && f > 0.0 {
                f
            } else {
                a + ha
            }
        };
        // A scout: the first stance only positions the secant, so it is integrated at SCOUT x the
        // tolerance (2.4x fewer DOP853 steps); it is never returned nor interpolated from. When it
        // lands within its own accuracy of the root, or falls, the stance is integrated in full.
        let scout_settings = Settings { rtol: settings.rtol * SCOUT, atol: settings.atol * SCOUT, ..*settings };
        let moved = warm.inputs.is_none_or(|p| (0..4).any(|i| (x[i] - p[i]).abs() > SCOUT_MIN_MOVE));
        let far = moved && warm.miss.is_none_or(|m| m > SCOUT_MIN_MISS * tol);
        let scout = if far && settings.rtol * SCOUT <= SCOUT_MAX_RTOL {
            self.liftoff_on(engine, x_td, tau0, t0, &scout_settings).await.ok()
        } else {
            None
        }
        .filter(|lo| (lo.t - t0).abs() > SCOUT * tol);
        let (mut a, mut ha, mut lo_a, mut a_exact) = match scout {
            Some(lo) => (t0, lo.t - t0, lo, false),
            None => {
                let (h, lo) = eval(t0).await?;
                if h.abs() <= tol {
                    return Ok((t0, done(t0, warm.slope), lo));
                }
                (t0, h, lo, true)
            }
        };
        let mut b = first(a, ha);
        let (mut hb, mut lo) = eval(b).await?;
        let mut slope = warm.slope;
        for _ in 0..30 {
            if hb.abs() <= tol {
                return Ok((b, done(b, slope), lo));
            }
            let denom = hb - ha;
            if denom != 0.0 && b != a {
                slope = Some(denom / (b - a));
            }
            let next = if denom != 0.0 { b - hb * (b - a) / denom } else { b + hb };
            let next = if next.is_finite() && next > 0.0 { next } else { b + hb };
            // The secant step's error and the error of the liftoff interpolated linearly in t_f
            // between the last two stances are both of order |next - a| |next - b| (times the
            // second derivatives, O(1) here): far below the tolerance, that stance needs no
            // integration (docs/sensitivities.md, "TD-SLIP's t_f").
            if a_exact && denom != 0.0 && (next - a).abs() * (next - b).abs() <= INTERPOLATION_MARGIN * tol {
                return Ok((next, done(next, slope), interpolate(&lo_a, &lo, (next - a) / (b - a))));
            }
            a = b;
            ha = hb;
            b = next;
            lo_a = lo;
            a_exact = true;
            (hb, lo) = eval(b).await?;
        }
        Err(Fall::SingularControl { why: "TD-SLIP: t_f = liftoff time did not converge" })
    }
}

impl TdSlip {
    /// tau0, the consistent t_f, the liftoff of a stance and the next warm start (no torque:
    /// tau0 = 0, t_f = 1, no warm start).
    async fn solve(
        &self,
        engine: StanceEngine<'_>,
        x_td: Polar,
        control: &Control,
        settings: &Settings,
        warm: WarmStart,
    ) -> Result<(f64, f64, Liftoff, Option<WarmStart>), Fall> {
        let thd_td = x_td[3];
        if thd_td == 0.0 {
            return Err(Fall::SingularControl { why: "TD-SLIP: tau0 = alpha / thetadot_td with thetadot_td = 0" });
        }
        let tau0 = control.alpha / thd_td;
        if tau0 == 0.0 {
            return Ok((0.0, 1.0, self.liftoff_on(engine, x_td, 0.0, 1.0, settings).await?, None));
        }
        let (t_f, next, lo) = self.consistent_tf_on(engine, x_td, tau0, settings, warm).await?;
        Ok((tau0, t_f, lo, Some(next)))
    }
}

impl Stance for TdSlip {
    fn leg(&self) -> Leg {
        self.leg
    }
    fn stance(
        &self,
        x_td: Polar,
        control: &Control,
        settings: &Settings,
        samples: Option<&mut StanceSamples>,
    ) -> Result<Liftoff, Fall> {
        let (tau0, t_f, lo, _) = block_on(self.solve(Engine::Scalar, x_td, control, settings, WarmStart::default()))?;
        match samples {
            None => Ok(lo),
            Some(out) => self.liftoff_with(x_td, tau0, t_f, settings, Some(out)),
        }
    }
    fn stance_warm(
        &self,
        x_td: Polar,
        control: &Control,
        settings: &Settings,
        warm: &mut WarmStart,
    ) -> Result<Liftoff, Fall> {
        block_on(self.stance_on(Engine::Scalar, x_td, control, settings, warm))
    }
    fn integrated(&self) -> bool {
        true
    }
    async fn stance_on(
        &self,
        engine: StanceEngine<'_>,
        x_td: Polar,
        control: &Control,
        settings: &Settings,
        warm: &mut WarmStart,
    ) -> Result<Liftoff, Fall> {
        let (_, _, lo, next) = self.solve(engine, x_td, control, settings, *warm).await?;
        if let Some(next) = next {
            *warm = next;
        }
        Ok(lo)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ground::Profile;
    use crate::models::apex_map::{run_strides, stride_warm, Apex};
    use crate::models::{Model, ModelKind};

    fn tight() -> Settings {
        Settings::with_tolerance(1e-12, 1e-12)
    }

    /// The solved stance, integrated again with eq. 10 as written (zero torque after t_f), lifts
    /// off at the same time and state.
    #[test]
    fn liftoff_agrees_with_eq_10_as_written() {
        let m = TdSlip { leg: Leg::new(36.0, 0.96).unwrap() };
        let x_td = [1.0, 0.45, -1.2, -2.4];
        let tau0 = 0.6 / x_td[3];
        let (t_f, _, lo) = m.consistent_tf(x_td, tau0, &tight(), WarmStart::default()).unwrap();
        let eq10 =
            SlipStance { k: 36.0, c: 0.96, torque: move |t: f64| if t <= t_f { tau0 * (1.0 - t / t_f) } else { 0.0 } };
        let lo10 = integrate_stance(&eq10, x_td, &tight(), None).unwrap();
        assert!((lo.t - t_f).abs() < 1e-11, "t_f {t_f} vs liftoff {}", lo.t);
        assert!((lo10.t - lo.t).abs() < 1e-10);
        for i in 0..4 {
            assert!((lo10.x[i] - lo.x[i]).abs() < 1e-9, "{:?} vs {:?}", lo10.x, lo.x);
        }
    }

    /// A warm-started sequence of touchdowns like those of a run on rough ground (the leg angle
    /// held, the touchdown speeds varying by up to 30 %): every t_f solves t_f = T_lo(t_f) to the
    /// tolerance, and every liftoff, interpolated or integrated, agrees with the stance integrated
    /// at that t_f to 1e-12 (rtol 1e-10); a quarter or more end on an interpolated stance; the
    /// learned predictor starts closer to t_f than the previous solve's t_f.
    #[test]
    fn interpolated_liftoffs_agree_with_integrated_ones() {
        let m = TdSlip { leg: Leg::new(36.0, 0.96).unwrap() };
        let s = Settings::with_tolerance(1e-10, 1e-10);
        let mut warm = WarmStart::default();
        let (mut interpolated, mut worst) = (0, 0.0f64);
        let (mut naive, mut predictor) = (0.0, 0.0);
        for i in 0..40 {
            let w = (i as f64 * 2.399).sin(); // a deterministic scatter in [-1, 1]
            let x_td = [1.0, 0.431, -1.45 - 0.25 * w, -0.97 + 0.08 * (1.7 * i as f64).cos()];
            let tau0 = 1.12 / x_td[3];
            let (t_f, next, lo) = m.consistent_tf(x_td, tau0, &s, warm).unwrap();
            if let Some(previous) = warm.t_f {
                let predicted = predicted_tf(&warm, previous, &predictor_inputs(&x_td, tau0));
                (naive, predictor) = (naive + (previous - t_f).abs(), predictor + (predicted - t_f).abs());
            }
            warm = next;
            let direct = m.liftoff_with(x_td, tau0, t_f, &s, None).unwrap();
            assert!((direct.t - t_f).abs() <= tf_tol(&s) * 1.01, "{i}: T_lo {} vs t_f {t_f}", direct.t);
            let err = (0..4).map(|k| (lo.x[k] - direct.x[k]).abs()).fold((lo.t - direct.t).abs(), f64::max);
            worst = worst.max(err);
            interpolated += usize::from(lo != direct);
        }
        assert!(worst < 1e-12, "worst {worst:e}");
        assert!(interpolated >= 10, "{interpolated} of 40 interpolated");
        // The learned gradient predicts t_f better than the previous t_f does.
        assert!(predictor < 0.5 * naive, "predictor off by {predictor:e} in all, previous t_f by {naive:e}");
    }

    /// Warm-started strides agree with cold ones to the iteration tolerance.
    #[test]
    fn warm_start_agrees_with_cold_start() {
        let model = Model::new(ModelKind::TdSlip, 36.0, 0.96).unwrap();
        let terrain = Profile::paper(2).unwrap();
        let control = Control { theta_td: 0.431014488625, alpha: 1.120682074711, ..Control::default() };
        let start = Apex::new(1.3, 1.5).unwrap();
        let cold = run_strides(&model, &terrain, start, &control, 30, &tight());
        let mut warm = WarmStart::default();
        let mut apex = start;
        let mut worst: f64 = 0.0;
        for s in &cold {
            let Ok(c) = s.next.clone() else { break };
            let w = stride_warm(&model, &terrain, apex, &control, &tight(), &mut warm).next.unwrap();
            worst = worst.max((w.z - c.z).abs()).max((w.vy - c.vy).abs());
            apex = c;
        }
        assert!(cold.len() > 5 && worst < 1e-9, "{} strides, worst {worst:e}", cold.len());
    }
}

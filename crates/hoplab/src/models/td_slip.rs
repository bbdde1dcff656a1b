//! TD-SLIP (paper 2, Sect. 2.3; Ankarali & Saranli): the dissipative SLIP with a hip torque
//! tau(t) = tau0 (1 - t/t_f) for t <= t_f, 0 after (eq. 10), tau0 = alpha / thetadot_td.
//! t_f is the stance's own liftoff time: the fixed point t_f = T_lo(t_f) is solved by secant
//! iteration (with plain iteration as fallback) to the integrator's tolerance, so that the
//! torque vanishes at liftoff.

use super::slip::{integrate_stance, SlipStance};
use super::{Control, Fall, Leg, Liftoff, Polar, Stance, StanceSamples, WarmStart};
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

impl TdSlip {
    fn liftoff_with(
        &self,
        x_td: Polar,
        tau0: f64,
        t_f: f64,
        settings: &Settings,
        samples: Option<&mut StanceSamples>,
    ) -> Result<Liftoff, Fall> {
        let phase = SlipStance {
            k: self.leg.k,
            c: self.leg.c,
            torque: move |t: f64| {
                if t <= t_f {
                    tau0 * (1.0 - t / t_f)
                } else {
                    0.0
                }
            },
        };
        integrate_stance(&phase, x_td, settings, samples)
    }

    /// Solves t_f = T_lo(t_f), starting from `guess` (or else the unactuated stance time); returns
    /// t_f and the liftoff of that stance.
    pub fn consistent_tf(
        &self,
        x_td: Polar,
        tau0: f64,
        settings: &Settings,
        guess: Option<f64>,
    ) -> Result<(f64, Liftoff), Fall> {
        // Secant on h(t_f) = T_lo(t_f) - t_f.
        let t0 = match guess.filter(|g| g.is_finite() && *g > 0.0) {
            Some(g) => g,
            None => self.liftoff_with(x_td, 0.0, 1.0, settings, None)?.t,
        };
        let eval = |tf: f64| -> Result<(f64, Liftoff), Fall> {
            let lo = self.liftoff_with(x_td, tau0, tf, settings, None)?;
            Ok((lo.t - tf, lo))
        };
        let tol = tf_tol(settings);
        let (mut a, (mut ha, lo)) = (t0, eval(t0)?);
        if ha.abs() <= tol {
            return Ok((a, lo));
        }
        let mut b = a + ha; // one plain iteration
        let (mut hb, mut lo) = eval(b)?;
        for _ in 0..30 {
            if hb.abs() <= tol {
                return Ok((b, lo));
            }
            let denom = hb - ha;
            let next = if denom != 0.0 { b - hb * (b - a) / denom } else { b + hb };
            let next = if next.is_finite() && next > 0.0 { next } else { b + hb };
            a = b;
            ha = hb;
            b = next;
            (hb, lo) = eval(b)?;
        }
        Err(Fall::SingularControl { why: "TD-SLIP: t_f = liftoff time did not converge" })
    }
}

impl TdSlip {
    /// tau0, the consistent t_f and the liftoff of a stance (no torque: tau0 = 0, t_f = 1).
    fn solve(
        &self,
        x_td: Polar,
        control: &Control,
        settings: &Settings,
        guess: Option<f64>,
    ) -> Result<(f64, f64, Liftoff), Fall> {
        let thd_td = x_td[3];
        if thd_td == 0.0 {
            return Err(Fall::SingularControl { why: "TD-SLIP: tau0 = alpha / thetadot_td with thetadot_td = 0" });
        }
        let tau0 = control.alpha / thd_td;
        if tau0 == 0.0 {
            return Ok((0.0, 1.0, self.liftoff_with(x_td, 0.0, 1.0, settings, None)?));
        }
        let (t_f, lo) = self.consistent_tf(x_td, tau0, settings, guess)?;
        Ok((tau0, t_f, lo))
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
        let (tau0, t_f, lo) = self.solve(x_td, control, settings, None)?;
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
        let (tau0, t_f, lo) = self.solve(x_td, control, settings, warm.t_f)?;
        if tau0 != 0.0 {
            warm.t_f = Some(t_f);
        }
        Ok(lo)
    }
}

//! Active SLIP (paper 2, Sect. 2.2; Piovan & Byl): a linear actuator in series with the spring
//! enforces the angular law thetadot = A cos(theta) + c1 (eq. 9); there is no hip torque, so
//! eq. 6 must hold. Derivation (docs/paper-deviations.md, "Active SLIP"):
//! - eq. 6 with thetaddot = -A sin(theta) thetadot gives the radial velocity the law requires,
//!   rdot = sin(theta) (1 + A r thetadot) / (2 thetadot);
//! - at touchdown (r = 1) this fixes A = (2 rdot_td thetadot_td - sin theta_td) /
//!   (sin theta_td thetadot_td) (the same expression as B0 in eq. 22 with C1 = 0), and eq. 9
//!   fixes c1 = thetadot_td - A cos(theta_td);
//! - with s = -thetadot(theta) > 0, d(r sqrt(s))/dtheta integrates in closed form:
//!   r(theta) = K / sqrt(s) - 1 / (A s), K = sqrt(s_td) (1 + 1 / (A s_td)); r(theta) is even
//!   in theta, so the stance is symmetric and lifts off at theta = -theta_td with r = 1;
//! - the actuator displacement follows from eq. 8 (non-dimensional, damping added so that the
//!   law also holds for c > 0): Delta r_act = (rddot + cos(theta) - r thetadot^2 + c rdot)/k + r - 1.
//!
//! theta(t) uses the exact flow of `angular_law` (B0 = A, B1 = c1, C1 = 0).

use super::angular_law::AngularLaw;
use super::{
    sample_closed_form, Control, Fall, Leg, Liftoff, Polar, Stance, StanceSample, StanceSamples, T_STANCE_MAX,
};
use crate::hybrid::{root::brent, Settings};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActiveSlip {
    pub leg: Leg,
}

/// The closed-form active-SLIP stance of one touchdown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActiveStance {
    pub leg: Leg,
    pub law: AngularLaw,
    /// K of r(theta) = K / sqrt(s) - 1/(A s).
    kk: f64,
}

impl ActiveStance {
    pub fn new(leg: Leg, x_td: &Polar) -> Result<Self, Fall> {
        let [_r, th, rd, thd] = *x_td;
        if thd >= 0.0 {
            return Err(Fall::StanceReversed);
        }
        let den = th.sin() * thd;
        if den == 0.0 {
            return Err(Fall::SingularControl {
                why: "active SLIP: A divides by sin(theta_td) thetadot_td = 0 (hopping in place)",
            });
        }
        let a = (2.0 * rd * thd - th.sin()) / den;
        if a == 0.0 {
            return Err(Fall::SingularControl { why: "active SLIP: A = 0 makes r(theta) degenerate" });
        }
        let law = AngularLaw::through(th, thd, a, 0.0);
        let s_td = -thd;
        Ok(Self { leg, law, kk: s_td.sqrt() * (1.0 + 1.0 / (a * s_td)) })
    }

    /// r(theta) on the enforced law.
    pub fn r_of_theta(&self, theta: f64) -> f64 {
        let s = -self.law.thetadot_at(theta);
        self.kk / s.sqrt() - 1.0 / (self.law.b0 * s)
    }

    /// The radial velocity the law requires, from eq. 6.
    pub fn required_rdot(&self, theta: f64, r: f64, thetadot: f64) -> f64 {
        theta.sin() * (1.0 + self.law.b0 * r * thetadot) / (2.0 * thetadot)
    }

    /// Polar state at time t after touchdown.
    pub fn state(&self, t: f64) -> Polar {
        let th = self.law.theta(t);
        let thd = self.law.thetadot_at(th);
        let r = self.r_of_theta(th);
        [r, th, self.required_rdot(th, r, thd), thd]
    }

    /// rddot along the law: the time derivative of `required_rdot` with thetaddot from eq. 6.
    pub fn rddot(&self, x: &Polar) -> f64 {
        let [r, th, rd, thd] = *x;
        let a = self.law.b0;
        let (s, c) = th.sin_cos();
        let thdd = (s - 2.0 * rd * thd) / r; // eq. 6
        let d_th = c / (2.0 * thd) + 0.5 * a * r * c;
        let d_r = 0.5 * a * s;
        let d_thd = -s / (2.0 * thd * thd);
        d_th * thd + d_r * rd + d_thd * thdd
    }

    /// Actuator displacement, eq. 8 (non-dimensional, with the damping term).
    pub fn dr_act(&self, x: &Polar) -> f64 {
        let [r, th, rd, thd] = *x;
        (self.rddot(x) + th.cos() - r * thd * thd + self.leg.c * rd) / self.leg.k + r - 1.0
    }

    /// Leg force required along the leg: rddot + cos(theta) - r thetadot^2 (>= 0 on the ground).
    pub fn leg_force(&self, x: &Polar) -> f64 {
        self.rddot(x) + x[1].cos() - x[0] * x[3] * x[3]
    }
}

impl Stance for ActiveSlip {
    fn leg(&self) -> Leg {
        self.leg
    }
    fn stance(
        &self,
        x_td: Polar,
        _control: &Control,
        _settings: &Settings,
        samples: Option<&mut StanceSamples>,
    ) -> Result<Liftoff, Fall> {
        let st = ActiveStance::new(self.leg, &x_td)?;
        let th_td = x_td[1];
        // The law keeps thetadot < 0 over [-theta_td, theta_td] iff it does at theta = 0.
        if st.law.thetadot_at(0.0) >= 0.0 {
            return Err(Fall::StanceReversed);
        }
        let g = |t: f64| st.law.theta(t) + th_td;
        let mut hi = 0.1;
        while g(hi) > 0.0 {
            hi *= 2.0;
            if hi > T_STANCE_MAX {
                return Err(Fall::NoLiftoff { t_max: T_STANCE_MAX });
            }
        }
        let t_lo = brent(g, 0.0, hi, g(0.0), g(hi), 1e-15).ok_or(Fall::StanceReversed)?;
        // Check the stance stays above ground and the leg never pulls on it.
        for i in 1..64 {
            let x = st.state(t_lo * i as f64 / 64.0);
            if x[0] <= 0.0 || !x[0].is_finite() {
                return Err(Fall::FallGround);
            }
            if st.leg_force(&x) < 0.0 {
                return Err(Fall::LegPullsGround);
            }
        }
        if let Some(out) = samples {
            sample_closed_form(out, t_lo, |t| {
                let x = st.state(t);
                StanceSample { t, x, torque: 0.0, dr_act: st.dr_act(&x) }
            });
        }
        // Symmetric liftoff at theta = -theta_td, where r(theta) = 1 again.
        Ok(Liftoff { t: t_lo, x: st.state(t_lo) })
    }
}

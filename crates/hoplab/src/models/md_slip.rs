//! MD-SLIP (paper 2, Sect. 3): dissipative SLIP with a linear actuator in series with the leg
//! spring and a hip torque, both by partial feedback linearization, so that the stance has a
//! closed form:
//! - radial: Delta r_act = (cos(theta) - r thetadot^2 + c rdot)/k - A0 + C0 t (eq. 13) gives
//!   r(t) = 1 - A0 + A0 cos(w t) + A1 sin(w t) + C0 t, w = sqrt(k) (eq. 19), with
//!   A0 = (cos(theta_td) - thetadot_td^2)/k (eq. 14), A1 = (rdot_td - C0)/w (eq. 18);
//! - angular: tau = 2 r rdot thetadot - r sin(theta) - B0 r^2 sin(theta + C1) thetadot (eq. 21,
//!   corrected) enforces thetadot = B0 cos(theta + C1) + B1 (eq. 20) with B0 from tau(0) = 0
//!   (eq. 22) and B1 from eq. 23; theta(t) from the exact flow in `angular_law`.
//! - liftoff (eq. 33): the leg force F = k (1 + Delta r_act - r) - c rdot reaches zero; with
//!   eq. 13 the damping cancels: F(t) = cos(theta) - r thetadot^2 + k (1 - A0 + C0 t - r).
//!   F(0) = 0; liftoff is the first downward zero crossing after F became positive, bracketed on
//!   a grid of w t steps of pi/20 (20 samples per half-period of the leg spring) and refined with
//!   Brent's method to 1e-14; falls and reversals are checked at the same samples, the liftoff
//!   first when both fall in one interval.

use super::angular_law::AngularLaw;
use super::flight::{liftoff_velocity, touchdown_rates};
use super::{
    sample_closed_form, stance_fall, Control, Fall, Leg, Liftoff, Polar, Stance, StanceSample, StanceSamples,
    T_STANCE_MAX,
};
use crate::hybrid::{root::brent, Settings};
use crate::real::Real;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MdSlip {
    pub leg: Leg,
}

/// The closed-form stance of one touchdown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MdStance<R: Real = f64> {
    pub k: f64,
    pub c: f64,
    pub w: f64,
    pub a0: R,
    pub a1: R,
    pub c0: f64,
    pub angular: AngularLaw<R>,
}

impl<R: Real> MdStance<R> {
    /// The closed form from the touchdown angle and rates (r_td = 1); generic so that dual numbers
    /// carry derivatives through it.
    pub fn from_touchdown(leg: Leg, theta_td: f64, rd: R, thd: R, control: &Control) -> Result<Self, Fall> {
        let k = leg.k;
        let w = k.sqrt();
        let a0 = (R::constant(theta_td.cos()) - thd * thd).scale(1.0 / k); // eq. 14 with r_td = 1
        let a1 = (rd - R::constant(control.c0)).scale(1.0 / w); // eq. 18
        let den = thd.scale((theta_td + control.c1).sin());
        if den.value() == 0.0 || !den.value().is_finite() {
            return Err(Fall::SingularControl {
                why: "MD-SLIP: B0 of eq. 22 divides by sin(theta_td + C1) thetadot_td = 0",
            });
        }
        let b0 = ((rd * thd).scale(2.0) - R::constant(theta_td.sin())) / den; // eq. 22
        Ok(Self { k, c: leg.c, w, a0, a1, c0: control.c0, angular: AngularLaw::through(theta_td, thd, b0, control.c1) })
    }

    /// Polar state at time t after touchdown (eqs. 17, 19, 20, 24/27).
    pub fn state_at(&self, t: R) -> [R; 4] {
        let (s, c) = t.scale(self.w).sin_cos();
        let one = R::constant(1.0);
        let r = one - self.a0 + self.a0 * c + self.a1 * s + t.scale(self.c0);
        let rd = (self.a1 * c - self.a0 * s).scale(self.w) + R::constant(self.c0);
        let th = self.angular.theta(t);
        [r, th, rd, self.angular.thetadot_at(th)]
    }

    /// Leg force along the leg at time t and state x, eq. 33 rearranged (damping cancels).
    pub fn force(&self, t: R, x: &[R; 4]) -> R {
        let [r, th, _, thd] = *x;
        th.cos() - r * thd * thd + (R::constant(1.0) - self.a0 + t.scale(self.c0) - r).scale(self.k)
    }

    /// Bottom time of the symmetric gait, eq. 34.
    pub fn bottom_time(&self) -> R {
        let ratio = self.a0 / (self.a0 * self.a0 + self.a1 * self.a1).sqrt();
        (R::constant(std::f64::consts::PI) - ratio.acos()).scale(1.0 / self.w)
    }
}

impl MdStance {
    pub fn new(leg: Leg, x_td: &Polar, control: &Control) -> Result<Self, Fall> {
        Self::from_touchdown(leg, x_td[1], x_td[2], x_td[3], control)
    }

    /// Polar state at time t after touchdown.
    pub fn state(&self, t: f64) -> Polar {
        self.state_at(t)
    }

    /// Leg force along the leg, eq. 33 rearranged (damping cancels).
    pub fn leg_force(&self, t: f64) -> f64 {
        self.leg_force_at(t, &self.state(t))
    }

    fn leg_force_at(&self, t: f64, x: &Polar) -> f64 {
        self.force(t, x)
    }

    /// Linear actuator displacement, eq. 13.
    pub fn dr_act(&self, t: f64, x: &Polar) -> f64 {
        let [r, th, rd, thd] = *x;
        (th.cos() - r * thd * thd + self.c * rd) / self.k - self.a0 + self.c0 * t
    }

    /// Hip torque, eq. 21 (corrected: 2 r rdot thetadot).
    pub fn torque(&self, x: &Polar) -> f64 {
        let [r, th, rd, thd] = *x;
        2.0 * r * rd * thd - r * th.sin() - self.angular.b0 * r * r * (th + self.angular.c1).sin() * thd
    }

    fn sample(&self, t: f64) -> StanceSample {
        let x = self.state(t);
        StanceSample { t, x, torque: self.torque(&x), dr_act: self.dr_act(t, &x) }
    }

    /// First liftoff time (eq. 33), or a fall.
    pub fn liftoff_time(&self) -> Result<f64, Fall> {
        let dt = std::f64::consts::PI / (20.0 * self.w);
        let mut t = 0.0;
        let mut f = 0.0;
        let mut loaded = false;
        loop {
            let t_next = t + dt;
            if t_next > T_STANCE_MAX {
                return Err(Fall::NoLiftoff { t_max: T_STANCE_MAX });
            }
            let x = self.state(t_next);
            if !x.iter().all(|v| v.is_finite()) {
                return Err(Fall::SingularControl { why: "MD-SLIP: the closed form left its domain" });
            }
            let f_next = self.leg_force_at(t_next, &x);
            // The liftoff first: once the leg force has fallen through zero inside this sample
            // interval, the stance ended there, and what the state does after it (a fall, a
            // reversal) belongs to the flight (the caller's checks at liftoff).
            if loaded && f_next <= 0.0 {
                return brent(|s| self.leg_force(s), t, t_next, f, f_next, 1e-14)
                    .ok_or(Fall::SingularControl { why: "MD-SLIP: liftoff root not bracketed" });
            }
            if x[0] * x[1].cos() <= 0.0 || x[0] <= 0.0 {
                return Err(stance_fall(&x));
            }
            if x[3] >= 0.0 {
                return Err(Fall::StanceReversed);
            }
            if !loaded {
                if f_next < 0.0 {
                    return Err(Fall::LegPullsGround);
                }
                loaded = f_next > 0.0;
            }
            t = t_next;
            f = f_next;
        }
    }
}

impl Stance for MdSlip {
    fn leg(&self) -> Leg {
        self.leg
    }
    fn stance(
        &self,
        x_td: Polar,
        control: &Control,
        _settings: &Settings,
        samples: Option<&mut StanceSamples>,
    ) -> Result<Liftoff, Fall> {
        let st = MdStance::new(self.leg, &x_td, control)?;
        let t_lo = st.liftoff_time()?;
        if let Some(out) = samples {
            sample_closed_form(out, t_lo, |t| st.sample(t));
        }
        Ok(Liftoff { t: t_lo, x: st.state(t_lo) })
    }
}

/// Symmetric MD-SLIP gait (C0 = C1 = 0): bottom time t_b (eq. 34) and the time t_theta0 at
/// which theta = 0 (eq. 35, from the exact flow); a symmetric periodic gait has t_b = t_theta0
/// and stance time 2 t_b (eq. 36).
pub fn symmetric_times(leg: Leg, x_td: &Polar) -> Result<(f64, f64), Fall> {
    let st = MdStance::new(leg, x_td, &Control { theta_td: x_td[1], ..Control::default() })?;
    let t_b = st.bottom_time(); // eq. 34
                                // theta(t) is monotone (thetadot < 0): bracket its zero.
    let th = |t: f64| st.angular.theta(t);
    let mut hi = t_b.max(1e-3);
    while th(hi) > 0.0 {
        hi *= 2.0;
        if hi > T_STANCE_MAX {
            return Err(Fall::NoLiftoff { t_max: T_STANCE_MAX });
        }
    }
    let t_th0 = brent(th, 0.0, hi, th(0.0), th(hi), 1e-15).ok_or(Fall::StanceReversed)?;
    Ok((t_b, t_th0))
}

/// The symmetric MD-SLIP apex map (C0 = C1 = 0) entirely in closed form, with the stance time
/// t_s = 2 t_b of eqs. 34 and 36 in place of the liftoff root of eq. 33: the map the paper
/// differentiates symbolically for its analytic Jacobian (Sect. 4.1). Generic over the scalar:
/// with dual numbers it returns exact derivatives. At a symmetric periodic gait it agrees with
/// the full map; away from one it is the paper's approximation.
pub fn symmetric_apex_map<R: Real>(leg: Leg, theta_td: f64, z: R, vy: R) -> Result<(R, R), Fall> {
    let c = theta_td.cos();
    let drop = z - R::constant(c);
    if drop.value() <= 0.0 {
        return Err(Fall::NoTouchdown);
    }
    let zd = -drop.scale(2.0).sqrt(); // F_a^td, eq. 28
    let (rd, thd) = touchdown_rates(theta_td, vy, zd); // R_td
    let st = MdStance::from_touchdown(leg, theta_td, rd, thd, &Control::slip(theta_td))?;
    let x_lo = st.state_at(st.bottom_time().scale(2.0)); // eqs. 19, 27, 36
    let (ydot, zdot) = liftoff_velocity(x_lo); // R_lo
    Ok((x_lo[0] * x_lo[1].cos() + (zdot * zdot).scale(0.5), ydot)) // F_lo^a, eq. 30
}

/// The Jacobian d(z_a1, ydot_a1)/d(z_a0, ydot_a0) of `symmetric_apex_map`, exact (dual numbers).
pub fn symmetric_jacobian(leg: Leg, theta_td: f64, z: f64, vy: f64) -> Result<[[f64; 2]; 2], Fall> {
    use crate::real::Dual;
    let (z1, v1) = symmetric_apex_map(leg, theta_td, Dual::<2>::variable(z, 0), Dual::<2>::variable(vy, 1))?;
    Ok([[z1.d[0], z1.d[1]], [v1.d[0], v1.d[1]]])
}

/// The exact Jacobian d(z_a1, ydot_a1)/d(z_a0, ydot_a0) of the full MD-SLIP apex map on flat
/// ground (eqs. 28-33, the liftoff root of eq. 33 included): the closed form on dual numbers in
/// (z_a0, ydot_a0, t), and the liftoff time's dependence by implicit differentiation of
/// F(t_lo) = 0: dt_lo/dp = -(dF/dp)/(dF/dt).
pub fn apex_jacobian(leg: Leg, control: &Control, z: f64, vy: f64) -> Result<[[f64; 2]; 2], Fall> {
    use crate::real::Dual;
    let th = control.theta_td;
    let drop = Dual::<3>::variable(z, 0) - Dual::constant(th.cos());
    if drop.v <= 0.0 {
        return Err(Fall::NoTouchdown);
    }
    let zd = -drop.scale(2.0).sqrt(); // eq. 28
    let (rd, thd) = touchdown_rates(th, Dual::variable(vy, 1), zd); // R_td
    let plain = MdStance::from_touchdown(leg, th, rd.v, thd.v, control)?;
    let t_lo = plain.liftoff_time()?;
    let st = MdStance::from_touchdown(leg, th, rd, thd, control)?;
    let t = Dual::variable(t_lo, 2);
    let x = st.state_at(t);
    let f = st.force(t, &x);
    let (ydot, zdot) = liftoff_velocity(x); // R_lo
    let apex = [x[0] * x[1].cos() + (zdot * zdot).scale(0.5), ydot]; // F_lo^a, eq. 30
    let dt = [-f.d[0] / f.d[2], -f.d[1] / f.d[2]];
    Ok(std::array::from_fn(|i| std::array::from_fn(|j| apex[i].d[j] + apex[i].d[2] * dt[j])))
}

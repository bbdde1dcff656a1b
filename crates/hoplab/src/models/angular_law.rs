//! The enforced angular velocity law thetadot = B0 cos(theta + C1) + B1 (paper 2, eq. 20; with
//! C1 = 0 it is the active SLIP law of eq. 9, thetadot = A cos(theta) + c1) and its exact flow.
//!
//! With phi = theta + C1 and u = tan(phi/2) the law is the Riccati equation
//! udot = a + b u^2, a = (B0 + B1)/2, b = (B1 - B0)/2, whose flow is linear-fractional:
//! u(t) = p/q, p = u0 C(t) + a S(t), q = C(t) - b u0 S(t), with C = cos(w t), S = sin(w t)/w,
//! w^2 = a b (cosh/sinh when a b < 0). phi = 2 atan2(p, q) is continuous through q = 0, so this
//! form covers both cases of eq. 27 (coth for B0^2 > B1^2, cot for B0^2 < B1^2) without branch
//! cuts. It is checked against eq. 27 (as corrected in docs/paper-deviations.md) and against
//! numerical integration in the tests.

use crate::real::Real;

/// thetadot = b0 cos(theta + c1) + b1, started at theta_td at t = 0. Generic over the scalar so
/// that the same formulas give exact derivatives with dual numbers (`crate::real`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngularLaw<R: Real = f64> {
    pub b0: R,
    pub b1: R,
    pub c1: f64,
    pub theta_td: f64,
    // Riccati flow constants: a, b, u0 = tan((theta_td + c1)/2), w^2 = |a b|.
    a: R,
    b: R,
    u0: f64,
    lam: R,
    w: R,
}

impl<R: Real> AngularLaw<R> {
    /// The law through (theta_td, thetadot_td) with the touchdown slope fixed by b0.
    pub fn through(theta_td: f64, thetadot_td: R, b0: R, c1: f64) -> Self {
        let b1 = thetadot_td - b0.scale((theta_td + c1).cos()); // eq. 23
        let (a, b) = ((b0 + b1).scale(0.5), (b1 - b0).scale(0.5));
        let lam = a * b;
        let w = if lam.value() < 0.0 { (-lam).sqrt() } else { lam.sqrt() };
        Self { b0, b1, c1, theta_td, a, b, u0: (0.5 * (theta_td + c1)).tan(), lam, w }
    }

    pub fn thetadot_at(&self, theta: R) -> R {
        self.b0 * (theta + R::constant(self.c1)).cos() + self.b1
    }

    /// theta(t), exact.
    pub fn theta(&self, t: R) -> R {
        let w = self.w;
        let one = R::constant(1.0);
        let (cc, ss) = if self.lam.value() > 0.0 {
            let (s, c) = (w * t).sin_cos();
            (c, s / w)
        } else if self.lam.value() < 0.0 {
            // cosh and sinh from one exponential
            let e = (w * t).exp();
            let ei = one / e;
            ((e + ei).scale(0.5), (e - ei).scale(0.5) / w)
        } else {
            (one, t)
        };
        let p = cc.scale(self.u0) + self.a * ss;
        let q = cc - (self.b * ss).scale(self.u0);
        p.atan2(q).scale(2.0) - R::constant(self.c1)
    }

    /// thetaddot on the law: -B0 sin(theta + C1) thetadot.
    pub fn thetaddot_at(&self, theta: R) -> R {
        -(self.b0 * (theta + R::constant(self.c1)).sin() * self.thetadot_at(theta))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hybrid::{solve, GuardSpec, NoObserver, Phase, PhaseEnd, Settings};

    struct Law(AngularLaw);
    impl Phase<1, 0> for Law {
        type Guard = usize;
        const GUARDS: [usize; 0] = crate::hybrid::indices();
        fn derivative(&self, _t: f64, x: &[f64; 1]) -> [f64; 1] {
            [self.0.thetadot_at(x[0])]
        }
        fn guards(&self, _t: f64, _x: &[f64; 1]) -> [f64; 0] {
            []
        }
        fn guard_specs(&self) -> [GuardSpec; 0] {
            []
        }
    }

    fn integrated(law: AngularLaw, t: f64) -> f64 {
        let s = Settings::with_tolerance(1e-13, 1e-14);
        match solve(&Law(law), 0.0, [law.theta_td], t, &s, &mut NoObserver).unwrap() {
            PhaseEnd::TimeLimit { x, .. } => x[0],
            _ => unreachable!(),
        }
    }

    #[test]
    fn exact_flow_matches_integration_in_all_three_regimes() {
        // B0^2 > B1^2 (tanh), B0^2 < B1^2 (tan), and the C1 != 0 case.
        for (b0, c1, thd) in [(-3.0, 0.0, -1.2), (0.4, 0.0, -2.0), (-2.0, 0.15, -1.5), (1.0, -0.1, -0.8)] {
            let law = AngularLaw::through(0.4, thd, b0, c1);
            for t in [0.05, 0.2, 0.45] {
                let (a, b) = (law.theta(t), integrated(law, t));
                assert!((a - b).abs() < 1e-11, "b0 {b0} c1 {c1} t {t}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn agrees_with_corrected_eq_27() {
        // Eq. 27 with C1 = 0 and B0^2 > B1^2:
        // theta = theta_td + 2 acot((B2 thd coth(B2 t/2) + 2 rd thd - sin th) / thd^2).
        let (th, rd, thd) = (0.45f64, -1.1f64, -1.3f64);
        let b0 = (2.0 * rd * thd - th.sin()) / (th.sin() * thd); // eq. 22, C1 = 0
        let law = AngularLaw::through(th, thd, b0, 0.0);
        let b2 = (law.b0 * law.b0 - law.b1 * law.b1).sqrt();
        assert!(b2.is_finite());
        for t in [0.05, 0.1, 0.3] {
            let arg = (b2 * thd / (b2 * t / 2.0).tanh() + 2.0 * rd * thd - th.sin()) / (thd * thd);
            let acot = (1.0 / arg).atan(); // principal branch on (-pi/2, pi/2)
            let eq27 = th + 2.0 * acot;
            assert!((eq27 - law.theta(t)).abs() < 1e-13, "t {t}: {eq27} vs {}", law.theta(t));
        }
    }
}

//! The Detailed Model (DM) of paper 1 (Sect. 4, Fig. 8, Appendix A), SI units: a body M on a leg
//! rod of mass m_l and inertia I_l whose centre is at half the leg length, a leg spring k of rest
//! length L with damping b_l, hip damping b_h and a hip torque tau; q = [l, gamma, x_ft, y_ft],
//! body at (x_ft - l sin gamma, y_ft + l cos gamma) (eqs. 24-25), gamma from the vertical,
//! positive when the foot is ahead of the body.
//!
//! H(q) qddot + V(q, qdot) = T (eq. 26). H is eq. A.1 as printed; V is derived from the
//! Lagrangian: the printed eq. A.2 lacks ldot in the Coriolis terms (shared notes' errata 2;
//! docs/derivations/dm_lagrangian.py checks it symbolically). T = [0, tau, F_t, F_g].
//!
//! State [l, gamma, x_ft, y_ft, ldot, gammadot, xdot_ft, ydot_ft].

use crate::params::{non_negative, positive, ParamError};
use nalgebra::{Matrix2, Matrix3, Matrix4, Vector2, Vector3, Vector4};

pub type DmState = [f64; 8];

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DetailedMonopod {
    /// Body mass M [kg] (Table 4: 4).
    pub body_mass: f64,
    /// Leg mass m_l [kg] (0.5) and inertia about its centre I_l [kg m^2] (0.00325).
    pub leg_mass: f64,
    pub leg_inertia: f64,
    /// Leg rest length L [m] (0.3) and spring stiffness k [N/m] (12,000).
    pub length: f64,
    pub k: f64,
    /// Leg damping b_l [N s/m] (3) and hip damping b_h [N m s] (0.2).
    pub leg_damping: f64,
    pub hip_damping: f64,
    /// Torque saturation tau_max [N m] (4).
    pub tau_max: f64,
    pub gravity: f64,
}

impl Default for DetailedMonopod {
    /// Paper 1, Table 4.
    fn default() -> Self {
        Self {
            body_mass: 4.0,
            leg_mass: 0.5,
            leg_inertia: 0.00325,
            length: 0.3,
            k: 12_000.0,
            leg_damping: 3.0,
            hip_damping: 0.2,
            tau_max: 4.0,
            gravity: 9.81,
        }
    }
}

impl DetailedMonopod {
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("body_mass", self.body_mass)?;
        positive("leg_mass", self.leg_mass)?;
        non_negative("leg_inertia", self.leg_inertia)?;
        positive("length", self.length)?;
        positive("k", self.k)?;
        non_negative("leg_damping", self.leg_damping)?;
        non_negative("hip_damping", self.hip_damping)?;
        positive("tau_max", self.tau_max)?;
        non_negative("gravity", self.gravity)?;
        Ok(())
    }

    /// M_a = M + m_l / 4, M_b = M + m_l / 2 (Appendix A).
    fn ma_mb(&self) -> (f64, f64) {
        (self.body_mass + self.leg_mass / 4.0, self.body_mass + self.leg_mass / 2.0)
    }

    /// Eq. A.1.
    pub fn mass_matrix(&self, x: &DmState) -> Matrix4<f64> {
        let (l, (s, c)) = (x[0], x[1].sin_cos());
        let (ma, mb) = self.ma_mb();
        let mt = self.body_mass + self.leg_mass;
        Matrix4::new(
            ma,
            0.0,
            -mb * s,
            mb * c,
            0.0,
            ma * l * l + self.leg_inertia,
            -mb * l * c,
            -mb * l * s,
            -mb * s,
            -mb * l * c,
            mt,
            0.0,
            mb * c,
            -mb * l * s,
            0.0,
            mt,
        )
    }

    /// V(q, qdot) derived from the Lagrangian, with the spring, gravity and both dampers
    /// (eq. A.2 with the errata's ldot in the Coriolis terms).
    pub fn bias(&self, x: &DmState) -> Vector4<f64> {
        let [l, g_, _, _, ld, gd, _, _] = *x;
        let (s, c) = g_.sin_cos();
        let (ma, mb) = self.ma_mb();
        let g = self.gravity;
        Vector4::new(
            self.leg_damping * ld - self.k * (self.length - l) + mb * g * c - ma * l * gd * gd,
            self.hip_damping * gd - mb * g * l * s + 2.0 * ma * l * ld * gd,
            mb * l * gd * gd * s - 2.0 * mb * ld * gd * c,
            (self.body_mass + self.leg_mass) * g - mb * l * gd * gd * c - 2.0 * mb * ld * gd * s,
        )
    }

    /// Kinetic + gravitational + spring energy.
    pub fn energy(&self, x: &DmState) -> f64 {
        let [l, g_, _, y, ld, gd, xd, yd] = *x;
        let (s, c) = g_.sin_cos();
        let (m, ml) = (self.body_mass, self.leg_mass);
        // Body and leg-centre velocities (the centre at half the leg length).
        let body = (xd - ld * s - l * gd * c, yd + ld * c - l * gd * s);
        let leg = (xd - 0.5 * (ld * s + l * gd * c), yd + 0.5 * (ld * c - l * gd * s));
        let kin = 0.5 * m * (body.0 * body.0 + body.1 * body.1)
            + 0.5 * ml * (leg.0 * leg.0 + leg.1 * leg.1)
            + 0.5 * self.leg_inertia * gd * gd;
        let pot = self.gravity * (m * (y + l * c) + ml * (y + 0.5 * l * c));
        kin + pot + 0.5 * self.k * (self.length - l).powi(2)
    }

    /// Free foot (flight or slip): qddot from H qddot = T - V.
    pub fn accel_free(&self, x: &DmState, tau: f64, f_t: f64, f_g: f64) -> [f64; 4] {
        let rhs = Vector4::new(0.0, tau, f_t, f_g) - self.bias(x);
        // A singular mass matrix (a non-physical state) gives NaN, which the engine reports as
        // `EngineError::NonFinite` at that time: never a plausible number.
        let qdd = self.mass_matrix(x).cholesky().map(|c| c.solve(&rhs)).unwrap_or_else(|| Vector4::repeat(f64::NAN));
        [qdd[0], qdd[1], qdd[2], qdd[3]]
    }

    /// Foot held horizontally (stick on compliant ground): xddot_ft = 0, normal force f_g given;
    /// returns [lddot, gammaddot, yddot_ft] and the tangential force the ground must supply.
    pub fn accel_stick(&self, x: &DmState, tau: f64, f_g: f64) -> ([f64; 3], f64) {
        let h = self.mass_matrix(x);
        let v = self.bias(x);
        let idx = [0usize, 1, 3];
        let hr = Matrix3::from_fn(|i, j| h[(idx[i], idx[j])]);
        let rhs = Vector3::new(-v[0], tau - v[1], f_g - v[3]);
        let a = hr.cholesky().map(|c| c.solve(&rhs)).unwrap_or_else(|| Vector3::repeat(f64::NAN)); // as above
        let f_t = h[(2, 0)] * a[0] + h[(2, 1)] * a[1] + h[(2, 3)] * a[2] + v[2];
        ([a[0], a[1], a[2]], f_t)
    }

    /// Foot pinned (rigid ground, the revolute joint): [lddot, gammaddot] and the ground forces
    /// (F_t, F_g) that hold the foot.
    pub fn accel_pinned(&self, x: &DmState, tau: f64) -> ([f64; 2], f64, f64) {
        let h = self.mass_matrix(x);
        let v = self.bias(x);
        let hr = Matrix2::new(h[(0, 0)], h[(0, 1)], h[(1, 0)], h[(1, 1)]);
        let a = hr
            .cholesky()
            .map(|c| c.solve(&Vector2::new(-v[0], tau - v[1])))
            .unwrap_or_else(|| Vector2::repeat(f64::NAN)); // as in accel_free
        let f_t = h[(2, 0)] * a[0] + h[(2, 1)] * a[1] + v[2];
        let f_g = h[(3, 0)] * a[0] + h[(3, 1)] * a[1] + v[3];
        ([a[0], a[1]], f_t, f_g)
    }

    /// Body position and velocity (eqs. 24-25).
    pub fn body(&self, x: &DmState) -> [f64; 4] {
        let [l, g_, xf, yf, ld, gd, xd, yd] = *x;
        let (s, c) = g_.sin_cos();
        [xf - l * s, yf + l * c, xd - ld * s - l * gd * c, yd + ld * c - l * gd * s]
    }

    /// The leg's state when the body is at (x, y) with velocity (xd, yd), the leg at angle gamma
    /// and length l, not rotating or extending relative to the body.
    pub fn from_body(&self, body: [f64; 4], l: f64, gamma: f64) -> DmState {
        let (s, c) = gamma.sin_cos();
        [l, gamma, body[0] + l * s, body[1] - l * c, 0.0, 0.0, body[2], body[3]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hybrid::{solve, GuardSpec, NoObserver, Phase, PhaseEnd, Settings};

    fn conservative() -> DetailedMonopod {
        DetailedMonopod { leg_damping: 0.0, hip_damping: 0.0, ..DetailedMonopod::default() }
    }

    struct Free(DetailedMonopod);
    impl Phase<8, 1> for Free {
        type Guard = usize;
        const GUARDS: [usize; 1] = crate::hybrid::indices();
        fn derivative(&self, _t: f64, x: &DmState) -> DmState {
            let a = self.0.accel_free(x, 0.0, 0.0, 0.0);
            [x[4], x[5], x[6], x[7], a[0], a[1], a[2], a[3]]
        }
        fn guards(&self, _t: f64, _x: &DmState) -> [f64; 1] {
            [1.0]
        }
        fn guard_specs(&self) -> [GuardSpec; 1] {
            [GuardSpec::terminal(crate::hybrid::Direction::Falling)]
        }
    }

    struct Pinned(DetailedMonopod);
    impl Phase<8, 1> for Pinned {
        type Guard = usize;
        const GUARDS: [usize; 1] = crate::hybrid::indices();
        fn derivative(&self, _t: f64, x: &DmState) -> DmState {
            let (a, _, _) = self.0.accel_pinned(x, 0.0);
            [x[4], x[5], 0.0, 0.0, a[0], a[1], 0.0, 0.0]
        }
        fn guards(&self, _t: f64, _x: &DmState) -> [f64; 1] {
            [1.0]
        }
        fn guard_specs(&self) -> [GuardSpec; 1] {
            [GuardSpec::terminal(crate::hybrid::Direction::Falling)]
        }
    }

    /// With dampers, torque and ground removed the derived equations conserve energy: 5 s of free
    /// flight (spinning, bouncing leg) and 5 s with the foot pinned (the leg falling over and
    /// swinging round as a spring pendulum), to 1e-8 relative.
    /// A state whose mass matrix is singular (a zero-mass robot) gives NaN accelerations, never
    /// zeros that would look like a valid motion.
    #[test]
    fn a_singular_mass_matrix_is_not_a_plausible_number() {
        let m = DetailedMonopod { body_mass: 0.0, leg_mass: 0.0, leg_inertia: 0.0, ..DetailedMonopod::default() };
        let x = [0.3, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert!(m.accel_free(&x, 0.0, 0.0, 0.0).iter().all(|a| a.is_nan()));
        assert!(m.accel_stick(&x, 0.0, 0.0).0.iter().all(|a| a.is_nan()));
        assert!(m.accel_pinned(&x, 0.0).0.iter().all(|a| a.is_nan()));
    }

    #[test]
    fn dm_conserves_energy_without_dampers_torque_or_ground() {
        let m = conservative();
        let s = Settings::with_tolerance(1e-12, 1e-12);
        let x0: DmState = [0.28, 0.3, 0.0, 0.5, 0.4, 2.0, 1.0, 0.5];
        let e0 = m.energy(&x0);
        let PhaseEnd::TimeLimit { x, .. } = solve(&Free(m), 0.0, x0, 5.0, &s, &mut NoObserver).unwrap() else {
            panic!("no event expected")
        };
        let rel = ((m.energy(&x) - e0) / e0).abs();
        eprintln!("free flight, 5 s: relative energy drift {rel:.1e}");
        assert!(rel < 1e-8, "{rel}");
        // Pinned foot: a small swing about the upright leg with a bouncing spring.
        let x0: DmState = [0.29, 0.05, 0.0, 0.0, 0.1, 0.2, 0.0, 0.0];
        let e0 = m.energy(&x0);
        let PhaseEnd::TimeLimit { x, .. } = solve(&Pinned(m), 0.0, x0, 5.0, &s, &mut NoObserver).unwrap() else {
            panic!("no event expected")
        };
        let rel = ((m.energy(&x) - e0) / e0).abs();
        eprintln!("pinned foot: relative energy drift {rel:.1e}");
        assert!(rel < 1e-8, "{rel}");
    }

    /// The pinned-foot forces are the free equations' T: feeding them back gives zero foot
    /// acceleration.
    #[test]
    fn pinned_and_stick_forces_hold_the_foot() {
        let m = DetailedMonopod::default();
        let x: DmState = [0.27, -0.2, 0.1, 0.0, -0.3, 1.5, 0.0, 0.0];
        let (a, f_t, f_g) = m.accel_pinned(&x, 1.2);
        let free = m.accel_free(&x, 1.2, f_t, f_g);
        assert!((free[0] - a[0]).abs() < 1e-9 && (free[1] - a[1]).abs() < 1e-9);
        assert!(free[2].abs() < 1e-9 && free[3].abs() < 1e-9, "{free:?}");
        let (b, f_t2) = m.accel_stick(&x, 1.2, f_g);
        assert!((b[2]).abs() < 1e-9 && (f_t2 - f_t).abs() < 1e-9);
        assert!(DetailedMonopod { leg_mass: -1.0, ..m }.validate().unwrap_err().field == "leg_mass");
    }
}

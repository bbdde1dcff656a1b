//! Ballistic flight (paper 2, eq. 1) in closed form, and the reset maps R_td, R_lo between the
//! Cartesian flight state and the polar stance state (eq. 31).

use super::Polar;
use crate::real::Real;

/// Cartesian body state in flight: position (y, z) and velocity (ydot, zdot).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Cartesian {
    pub y: f64,
    pub z: f64,
    pub ydot: f64,
    pub zdot: f64,
}

impl Cartesian {
    /// The state `t` time units later under yddot = 0, zddot = -1.
    pub fn ballistic(&self, t: f64) -> Self {
        Self {
            y: self.y + self.ydot * t,
            z: self.z + self.zdot * t - 0.5 * t * t,
            ydot: self.ydot,
            zdot: self.zdot - t,
        }
    }
    /// Flight energy: kinetic plus potential above the datum z = 0.
    pub fn energy(&self) -> f64 {
        0.5 * (self.ydot * self.ydot + self.zdot * self.zdot) + self.z
    }
}

/// R_td: polar state of the leg from the body state and the toe position (y_toe, z_toe).
/// rdot = -ydot sin(theta) + zdot cos(theta); thetadot = -(ydot cos(theta) + zdot sin(theta)) / r.
pub fn to_polar(b: &Cartesian, y_toe: f64, z_toe: f64) -> Polar {
    let dy = y_toe - b.y; // = r sin(theta)
    let dz = b.z - z_toe; // = r cos(theta)
    let r = dy.hypot(dz);
    let th = dy.atan2(dz);
    let (s, c) = th.sin_cos();
    [r, th, -b.ydot * s + b.zdot * c, -(b.ydot * c + b.zdot * s) / r]
}

/// R_td at touchdown (eq. 31), the leg at its rest length r = 1 and angle `theta`: the leg's
/// rates (rdot, thetadot) from the body velocity (ydot, zdot). Generic so that dual numbers carry
/// derivatives through it (MD-SLIP's exact Jacobian).
#[inline]
pub fn touchdown_rates<R: Real>(theta: f64, ydot: R, zdot: R) -> (R, R) {
    let (s, c) = theta.sin_cos();
    (zdot.scale(c) - ydot.scale(s), -(ydot.scale(c) + zdot.scale(s)))
}

/// R_td at touchdown with the leg at rest length: the polar state [1, theta, rdot, thetadot].
#[inline]
pub fn touchdown(theta: f64, ydot: f64, zdot: f64) -> Polar {
    let (rd, thd) = touchdown_rates(theta, ydot, zdot);
    [1.0, theta, rd, thd]
}

/// R_lo (eq. 31): the body velocity (ydot, zdot) from the polar state [r, theta, rdot, thetadot].
#[inline]
pub fn liftoff_velocity<R: Real>([r, th, rd, thd]: [R; 4]) -> (R, R) {
    let (s, c) = th.sin_cos();
    (-(rd * s) - r * c * thd, rd * c - r * s * thd)
}

/// R_lo: body state from the polar state about the toe at (y_toe, z_toe).
pub fn to_cartesian(x: &Polar, y_toe: f64, z_toe: f64) -> Cartesian {
    let [r, th, _, _] = *x;
    let (s, c) = th.sin_cos();
    let (ydot, zdot) = liftoff_velocity(*x);
    Cartesian { y: y_toe - r * s, z: z_toe + r * c, ydot, zdot }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resets_are_inverse_of_each_other() {
        let b = Cartesian { y: 0.3, z: 0.95, ydot: 1.7, zdot: -0.8 };
        let x = to_polar(&b, 0.6, 0.1);
        let back = to_cartesian(&x, 0.6, 0.1);
        for (a, c) in [(b.y, back.y), (b.z, back.z), (b.ydot, back.ydot), (b.zdot, back.zdot)] {
            assert!((a - c).abs() < 1e-14);
        }
        // toe ahead of the hip: theta > 0
        assert!(x[1] > 0.0);
        // kinetic energy is the same in both coordinates
        let ke_polar = 0.5 * (x[2] * x[2] + x[0] * x[0] * x[3] * x[3]);
        assert!((ke_polar - 0.5 * (b.ydot.powi(2) + b.zdot.powi(2))).abs() < 1e-14);
    }

    #[test]
    fn ballistic_conserves_energy_and_reaches_apex() {
        let b = Cartesian { y: 0.0, z: 1.0, ydot: 2.0, zdot: 1.5 };
        let apex = b.ballistic(1.5);
        assert!(apex.zdot.abs() < 1e-15);
        assert!((apex.z - (1.0 + 1.5 * 1.5 / 2.0)).abs() < 1e-15);
        assert!((apex.energy() - b.energy()).abs() < 1e-15);
    }
}

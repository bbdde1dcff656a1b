//! Non-dimensional scaling of paper 2, Sect. 2.1, Table 1: lengths by the leg rest length r0,
//! time by sqrt(r0/g), velocities by sqrt(g r0), energy and torque by m g r0, stiffness
//! k = k_phys r0 / (m g), damping c = c_phys sqrt(r0/g) / m. Angles are unchanged.

use crate::params::{positive, ParamError};

/// Physical constants that fix the scaling: body mass m [kg], leg rest length r0 [m], gravity g [m/s^2].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Scaling {
    pub m: f64,
    pub r0: f64,
    pub g: f64,
}

/// A physical spring-mass hopper: m [kg], r0 [m], k [N/m], c [N s/m], g [m/s^2].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PhysicalLeg {
    pub m: f64,
    pub r0: f64,
    pub k: f64,
    pub c: f64,
    pub g: f64,
}

/// The non-dimensional leg parameters (k, c) of paper 2.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DimensionlessLeg {
    pub k: f64,
    pub c: f64,
}

impl Scaling {
    pub fn new(m: f64, r0: f64, g: f64) -> Result<Self, ParamError> {
        Ok(Self { m: positive("m", m)?, r0: positive("r0", r0)?, g: positive("g", g)? })
    }
    /// Earth gravity, 9.81 m/s^2.
    pub fn earth(m: f64, r0: f64) -> Result<Self, ParamError> {
        Self::new(m, r0, 9.81)
    }
    fn time_unit(&self) -> f64 {
        (self.r0 / self.g).sqrt()
    }
    pub fn time(&self, t_phys: f64) -> f64 {
        t_phys / self.time_unit()
    }
    pub fn time_phys(&self, t: f64) -> f64 {
        t * self.time_unit()
    }
    pub fn length(&self, y_phys: f64) -> f64 {
        y_phys / self.r0
    }
    pub fn length_phys(&self, y: f64) -> f64 {
        y * self.r0
    }
    pub fn velocity(&self, v_phys: f64) -> f64 {
        v_phys / (self.g * self.r0).sqrt()
    }
    pub fn velocity_phys(&self, v: f64) -> f64 {
        v * (self.g * self.r0).sqrt()
    }
    pub fn acceleration(&self, a_phys: f64) -> f64 {
        a_phys / self.g
    }
    pub fn acceleration_phys(&self, a: f64) -> f64 {
        a * self.g
    }
    pub fn angular_velocity(&self, w_phys: f64) -> f64 {
        w_phys * self.time_unit()
    }
    pub fn angular_velocity_phys(&self, w: f64) -> f64 {
        w / self.time_unit()
    }
    pub fn angular_acceleration(&self, a_phys: f64) -> f64 {
        a_phys * self.r0 / self.g
    }
    pub fn angular_acceleration_phys(&self, a: f64) -> f64 {
        a * self.g / self.r0
    }
    pub fn energy(&self, e_phys: f64) -> f64 {
        e_phys / (self.m * self.g * self.r0)
    }
    pub fn energy_phys(&self, e: f64) -> f64 {
        e * self.m * self.g * self.r0
    }
    pub fn torque(&self, tau_phys: f64) -> f64 {
        tau_phys / (self.m * self.g * self.r0)
    }
    pub fn torque_phys(&self, tau: f64) -> f64 {
        tau * self.m * self.g * self.r0
    }
    pub fn stiffness(&self, k_phys: f64) -> f64 {
        k_phys * self.r0 / (self.m * self.g)
    }
    pub fn stiffness_phys(&self, k: f64) -> f64 {
        k * self.m * self.g / self.r0
    }
    pub fn damping(&self, c_phys: f64) -> f64 {
        c_phys * self.time_unit() / self.m
    }
    pub fn damping_phys(&self, c: f64) -> f64 {
        c * self.m / self.time_unit()
    }
}

impl PhysicalLeg {
    pub fn scaling(&self) -> Result<Scaling, ParamError> {
        Scaling::new(self.m, self.r0, self.g)
    }
    pub fn to_dimensionless(&self) -> Result<DimensionlessLeg, ParamError> {
        let s = self.scaling()?;
        positive("k", self.k)?;
        crate::params::non_negative("c", self.c)?;
        Ok(DimensionlessLeg { k: s.stiffness(self.k), c: s.damping(self.c) })
    }
}

impl DimensionlessLeg {
    pub fn to_physical(&self, s: &Scaling) -> PhysicalLeg {
        PhysicalLeg { m: s.m, r0: s.r0, k: s.stiffness_phys(self.k), c: s.damping_phys(self.c), g: s.g }
    }
    /// Damping ratio zeta = c / (2 sqrt(k)) (paper 2, Sect. 4.1: k = 36, c = 0.96 gives 0.08).
    pub fn damping_ratio(&self) -> f64 {
        self.c / (2.0 * self.k.sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(1e-300)
    }

    #[test]
    fn round_trips_every_quantity() {
        let s = Scaling::earth(80.0, 1.0).unwrap();
        type Pair = (fn(&Scaling, f64) -> f64, fn(&Scaling, f64) -> f64);
        let pairs: [Pair; 9] = [
            (Scaling::time, Scaling::time_phys),
            (Scaling::length, Scaling::length_phys),
            (Scaling::velocity, Scaling::velocity_phys),
            (Scaling::acceleration, Scaling::acceleration_phys),
            (Scaling::angular_velocity, Scaling::angular_velocity_phys),
            (Scaling::angular_acceleration, Scaling::angular_acceleration_phys),
            (Scaling::energy, Scaling::energy_phys),
            (Scaling::torque, Scaling::torque_phys),
            (Scaling::stiffness, Scaling::stiffness_phys),
        ];
        for (to_nd, to_phys) in pairs {
            for v in [0.37, 2.0, 1234.5] {
                assert!(rel(to_phys(&s, to_nd(&s, v)), v) < 1e-15);
                assert!(rel(to_nd(&s, to_phys(&s, v)), v) < 1e-15);
            }
        }
        assert!(rel(s.damping_phys(s.damping(3.0)), 3.0) < 1e-15);
    }

    #[test]
    fn matches_table_1_by_hand() {
        // m = 4 kg, r0 = 0.3 m, g = 9.81: k = 12000 N/m -> 12000*0.3/(4*9.81) = 91.7431...
        let leg = PhysicalLeg { m: 4.0, r0: 0.3, k: 12000.0, c: 3.0, g: 9.81 };
        let nd = leg.to_dimensionless().unwrap();
        assert!(rel(nd.k, 12000.0 * 0.3 / (4.0 * 9.81)) < 1e-15);
        assert!(rel(nd.c, 3.0 * (0.3f64 / 9.81).sqrt() / 4.0) < 1e-15);
        let back = nd.to_physical(&leg.scaling().unwrap());
        assert!(rel(back.k, 12000.0) < 1e-14 && rel(back.c, 3.0) < 1e-14);
        // A stance time of 0.44 non-dimensional on a 0.3 m leg is 0.44*sqrt(0.3/9.81) s.
        let s = leg.scaling().unwrap();
        assert!(rel(s.time_phys(0.44), 0.44 * (0.3f64 / 9.81).sqrt()) < 1e-15);
        // Free fall: an apex 0.5 r0 above touchdown reached in sqrt(2*0.5) time units.
        assert!(rel(s.velocity_phys(1.0), (9.81f64 * 0.3).sqrt()) < 1e-15);
    }

    #[test]
    fn paper_damping_ratio() {
        let leg = DimensionlessLeg { k: 36.0, c: 0.96 };
        assert!((leg.damping_ratio() - 0.08).abs() < 1e-15);
    }

    #[test]
    fn rejects_non_physical_constants() {
        assert_eq!(Scaling::new(-1.0, 1.0, 9.81).unwrap_err().field, "m");
        assert_eq!(Scaling::new(1.0, 0.0, 9.81).unwrap_err().field, "r0");
        assert_eq!(Scaling::new(1.0, 1.0, f64::NAN).unwrap_err().field, "g");
        let leg = PhysicalLeg { m: 1.0, r0: 1.0, k: 0.0, c: 0.0, g: 9.81 };
        assert_eq!(leg.to_dimensionless().unwrap_err().field, "k");
    }
}

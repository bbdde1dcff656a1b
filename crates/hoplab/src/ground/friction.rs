//! Static-plus-Coulomb friction (paper 1, eq. 23) with stick and slip as phases of the hybrid
//! system, not a velocity threshold.
//!
//! In slip the tangential force is -mu_c F_g sgn(v), with the slip direction fixed for the phase;
//! the phase ends when v crosses zero (an event). There the required (stick) force decides: if
//! the other tangential forces F_par stay inside the static cone, |F_par| <= mu_s F_g, the contact
//! sticks, else it slips on in the direction of F_par. In stick the tangential force is whatever
//! holds v = 0 (-F_par; eq. 23 writes it -|F_par| sgn F_par), and the phase ends when
//! mu_s F_g - |F_par| falls through zero (an event). No regularisation is involved.

use crate::hybrid::{Direction, GuardSpec};
use crate::params::{finite, ParamError};

/// Friction coefficients of a ground (paper 1, Table 3).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Friction {
    /// Static coefficient mu_s.
    pub mu_s: f64,
    /// Coulomb (kinetic) coefficient mu_c <= mu_s.
    pub mu_c: f64,
}

/// The friction guard of a contact phase: the end of a slip (velocity through zero) or of a
/// stick (the holding force leaving the static cone), by the state it ends (eq. 23).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrictionGuard {
    Switch,
}

/// The tangential contact state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Tangential {
    Stick,
    /// Slipping with velocity of this sign (+1 or -1).
    Slip(i8),
}

impl Friction {
    pub fn new(mu_s: f64, mu_c: f64) -> Result<Self, ParamError> {
        let f = Self { mu_s, mu_c };
        f.validate()?;
        Ok(f)
    }

    pub fn validate(&self) -> Result<(), ParamError> {
        finite("mu_s", self.mu_s)?;
        finite("mu_c", self.mu_c)?;
        if self.mu_c < 0.0 {
            return Err(ParamError::new("mu_c", self.mu_c, "friction coefficients must not be negative"));
        }
        if self.mu_c > self.mu_s {
            return Err(ParamError::new(
                "mu_c",
                self.mu_c,
                format!("the Coulomb coefficient must not exceed the static one (mu_s = {})", self.mu_s),
            ));
        }
        Ok(())
    }

    /// The state a contact takes when its tangential velocity is `v` (zero: at rest) under the
    /// normal force `f_n` and the other tangential forces `f_par`.
    pub fn state(&self, v: f64, f_n: f64, f_par: f64) -> Tangential {
        if v != 0.0 {
            Tangential::Slip(sign(v))
        } else if f_par.abs() <= self.mu_s * f_n {
            Tangential::Stick
        } else {
            Tangential::Slip(sign(f_par))
        }
    }

    /// The tangential friction force in a slip phase (eq. 23, first case).
    #[inline]
    pub fn slip_force(&self, direction: i8, f_n: f64) -> f64 {
        -self.mu_c * f_n * direction as f64
    }

    /// The guard that ends the phase: the velocity in slip, the static margin mu_s F_g - |F_par| in stick.
    #[inline]
    pub fn guard(&self, state: Tangential, v: f64, f_n: f64, f_par: f64) -> f64 {
        match state {
            Tangential::Slip(_) => v,
            Tangential::Stick => self.mu_s * f_n - f_par.abs(),
        }
    }

    /// The friction guard's spec: velocity through zero in slip, the margin through zero in stick.
    pub fn guard_spec(state: Tangential) -> GuardSpec {
        match state {
            Tangential::Slip(d) if d > 0 => GuardSpec::terminal(Direction::Falling),
            Tangential::Slip(_) => GuardSpec::terminal(Direction::Rising),
            Tangential::Stick => GuardSpec::terminal(Direction::Falling),
        }
    }

    /// The state after the guard fired (velocity zero in either case).
    pub fn switch(&self, state: Tangential, f_n: f64, f_par: f64) -> Tangential {
        match state {
            Tangential::Slip(_) => self.state(0.0, f_n, f_par),
            Tangential::Stick => Tangential::Slip(sign(f_par)),
        }
    }
}

fn sign(v: f64) -> i8 {
    if v > 0.0 {
        1
    } else {
        -1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_coulomb_coefficient_may_not_exceed_the_static_one() {
        let e = Friction::new(0.4, 0.5).unwrap_err();
        assert_eq!(e.field, "mu_c");
        assert!(e.to_string().contains("mu_s = 0.4"), "{e}");
        assert_eq!(Friction::new(0.5, -0.1).unwrap_err().field, "mu_c");
        assert_eq!(Friction::new(f64::NAN, 0.1).unwrap_err().field, "mu_s");
        assert!(Friction::new(0.5, 0.5).is_ok());
    }

    #[test]
    fn stick_inside_the_static_cone_slip_outside() {
        let f = Friction::new(0.6, 0.5).unwrap();
        assert_eq!(f.state(0.0, 10.0, 5.9), Tangential::Stick);
        assert_eq!(f.state(0.0, 10.0, -6.1), Tangential::Slip(-1));
        assert_eq!(f.state(0.2, 10.0, -100.0), Tangential::Slip(1));
        assert_eq!(f.slip_force(1, 10.0), -5.0);
        assert_eq!(f.switch(Tangential::Stick, 10.0, 7.0), Tangential::Slip(1));
    }
}

//! Normal contact with compliant ground (paper 1, Sect. 3), SI units: penetration p >= 0 into the
//! ground, force F >= 0 on the body (never adhesive).
//!
//! The viscoplastic model (eqs. 18-22) is Hunt-Crossley with a stiffness factor lambda and a
//! moving free level: instance i compresses with F_c = (lambda_c k_g + b_g pdot) (p - y_e^(i-1))^n
//! while pdot >= 0, and restitutes with F_r = (lambda_r k_g + b_g pdot) (p - y_e^i)^n, where the
//! new free level y_e^i (eq. 22) keeps the force continuous at the deepest point. lambda_c of
//! instance i is 1 for the first and lambda_r of the previous one after (eq. 19); lambda_r grows
//! with the instances (eq. 20) or is fixed. Hunt-Crossley is lambda_c = lambda_r = 1 (then
//! y_e stays 0). The damping term is b_g pdot p^n as eq. 18 writes it (eq. 16 misprints it,
//! shared notes' errata).

use crate::params::{finite, non_negative, positive, ParamError};

/// How lambda_r of impact instance i is set.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Lambda {
    /// lambda_c of the first instance and lambda_r of every instance, fixed (paper 1, Fig. 4).
    Fixed { compression: f64, restitution: f64 },
    /// Eq. 20: lambda_r^i = 1 + a (1 - exp(-i beta)).
    Growth { a: f64, beta: f64 },
}

impl Lambda {
    /// lambda_c = lambda_r = 1: no permanent deformation.
    pub const ELASTIC: Lambda = Lambda::Fixed { compression: 1.0, restitution: 1.0 };
}

/// Where the damping acts: b_g pdot p^n (Hunt-Crossley, eq. 18) or b_g pdot (Kelvin-Voigt, a
/// linear spring-damper, whose force jumps at contact and would pull at the end of restitution
/// without the F >= 0 clamp).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Damping {
    #[default]
    HuntCrossley,
    KelvinVoigt,
}

/// A compliant ground's normal law.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Viscoplastic {
    /// Stiffness k_g [N/m^n].
    pub k_g: f64,
    /// Damping b_g [N s/m^(n+1)] (eq. 17: b_g = 1.5 c_a k_g).
    pub b_g: f64,
    /// Exponent n (1.5 for Hertzian contact).
    pub n: f64,
    pub lambda: Lambda,
    #[serde(default)]
    pub damping: Damping,
}

impl Viscoplastic {
    /// Hunt-Crossley (lambda = 1) with b_g = 1.5 c_a k_g (eq. 17).
    pub fn hunt_crossley(k_g: f64, c_a: f64, n: f64) -> Result<Self, ParamError> {
        let g = Self { k_g, b_g: 1.5 * c_a * k_g, n, lambda: Lambda::ELASTIC, damping: Damping::HuntCrossley };
        g.validate()?;
        Ok(g)
    }

    /// Kelvin-Voigt: F = k_g p + b_g pdot, clamped at F >= 0, no permanent deformation.
    pub fn kelvin_voigt(k_g: f64, b_g: f64) -> Result<Self, ParamError> {
        let g = Self { k_g, b_g, n: 1.0, lambda: Lambda::ELASTIC, damping: Damping::KelvinVoigt };
        g.validate()?;
        Ok(g)
    }

    pub fn validate(&self) -> Result<(), ParamError> {
        positive("kg", self.k_g)?;
        non_negative("bg", self.b_g)?;
        positive("n", self.n)?;
        match self.lambda {
            Lambda::Fixed { compression, restitution } => {
                if !(compression.is_finite() && compression >= 1.0) {
                    return Err(ParamError::new("lambda_c", compression, "lambda_c must be at least 1 (eq. 19)"));
                }
                if !(restitution.is_finite() && restitution >= compression) {
                    return Err(ParamError::new(
                        "lambda",
                        restitution,
                        "lambda_r must be at least lambda_c: the ground is stiffer in restitution (paper 1, after eq. 19)",
                    ));
                }
            }
            Lambda::Growth { a, beta } => {
                non_negative("a", a)?;
                non_negative("beta", beta)?;
                finite("a", a)?;
            }
        }
        Ok(())
    }

    /// lambda_r of instance i >= 1 (eq. 20, or fixed).
    pub fn lambda_r(&self, i: u32) -> f64 {
        match self.lambda {
            Lambda::Fixed { restitution, .. } => restitution,
            Lambda::Growth { a, beta } => 1.0 + a * (1.0 - (-(i as f64) * beta).exp()),
        }
    }

    /// lambda_c of instance i >= 1 (eq. 19).
    pub fn lambda_c(&self, i: u32) -> f64 {
        match (i, self.lambda) {
            (1, Lambda::Fixed { compression, .. }) => compression,
            (1, Lambda::Growth { .. }) => 1.0,
            _ => self.lambda_r(i - 1),
        }
    }

    /// The free level after instance i (eq. 22): force continuity at the deepest point y_cmax
    /// between lambda_c k_g (y_cmax - y_e^(i-1))^n and lambda_r k_g (y_cmax - y_e^i)^n.
    pub fn free_level(&self, y_cmax: f64, y_e_prev: f64, lambda_c: f64, lambda_r: f64) -> f64 {
        let q = (lambda_c / lambda_r).powf(1.0 / self.n);
        y_cmax * (1.0 - q) + y_e_prev * q
    }

    /// The force (lambda k_g + b_g pdot) (p - y_ref)^n, zero out of contact and never negative.
    #[inline]
    pub fn force(&self, lambda: f64, y_ref: f64, p: f64, pdot: f64) -> f64 {
        let s = p - y_ref;
        // At s = 0 the Kelvin-Voigt force is its limit from inside, b_g pdot: the contact phase
        // starts there, and a jump at its first point would collapse the step size.
        if s < 0.0 {
            return 0.0;
        }
        let sn = s.powf(self.n);
        match self.damping {
            Damping::HuntCrossley => (lambda * self.k_g + self.b_g * pdot) * sn,
            Damping::KelvinVoigt => lambda * self.k_g * sn + self.b_g * pdot,
        }
        .max(0.0)
    }
}

/// The memory of one struck spot: its permanent depth and how many impact instances it has had.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Spot {
    pub y_e: f64,
    pub impacts: u32,
}

/// The impact instance in progress at a spot (the state of Table 1's algorithm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Instance {
    /// Instance number i at this spot (1 for its first impact).
    pub i: u32,
    /// lambda_c^i in compression, lambda_r^i in restitution.
    pub lambda: f64,
    /// y_e^(i-1) in compression, y_e^i in restitution.
    pub y_ref: f64,
    pub restitution: bool,
}

impl Instance {
    /// A new impact on `spot`: instance impacts + 1, compressing from its free level (eq. 19).
    pub fn strike(ground: &Viscoplastic, spot: &Spot) -> Self {
        let i = spot.impacts + 1;
        Self { i, lambda: ground.lambda_c(i), y_ref: spot.y_e, restitution: false }
    }
    /// Compression ended at depth `y_cmax` (eq. 21): restitution with lambda_r and the new free
    /// level (eq. 22).
    pub fn restitute(&mut self, ground: &Viscoplastic, y_cmax: f64) {
        let lr = ground.lambda_r(self.i);
        self.y_ref = ground.free_level(y_cmax, self.y_ref, self.lambda, lr);
        (self.lambda, self.restitution) = (lr, true);
    }
    /// The body turned back down with the force still on: instance i + 1 at the same spot.
    pub fn recompress(&mut self, ground: &Viscoplastic) {
        self.i += 1;
        (self.lambda, self.restitution) = (ground.lambda_c(self.i), false);
    }
    /// The spot's memory once the force has reached zero in restitution.
    pub fn spot(&self) -> Spot {
        Spot { y_e: self.y_ref, impacts: self.i }
    }
    #[inline]
    pub fn force(&self, ground: &Viscoplastic, p: f64, pdot: f64) -> f64 {
        ground.force(self.lambda, self.y_ref, p, pdot)
    }
    /// Guards of a contact phase from the penetration, its rate and acceleration: [pdot (end of
    /// compression, or recompression), p - y_e (free level reached), the force's sign factor
    /// (lambda k_g + b_g pdot for Hunt-Crossley, the force itself for Kelvin-Voigt: force zero by
    /// the rate term), dF/dt (force peak)]; the restitution-only ones are constant in compression.
    pub fn guards(&self, ground: &Viscoplastic, p: f64, pdot: f64, pddot: f64) -> [f64; 4] {
        let s = (p - self.y_ref).max(0.0);
        let (n, k) = (ground.n, self.lambda * ground.k_g);
        let (rate, df) = match ground.damping {
            Damping::HuntCrossley => {
                let rate = k + ground.b_g * pdot;
                (rate, ground.b_g * pddot * s.powf(n) + rate * n * s.powf(n - 1.0) * pdot)
            }
            Damping::KelvinVoigt => {
                (k * s.powf(n) + ground.b_g * pdot, k * n * s.powf(n - 1.0) * pdot + ground.b_g * pddot)
            }
        };
        if self.restitution {
            [pdot, p - self.y_ref, rate, df]
        } else {
            [pdot, 1.0, 1.0, df]
        }
    }
    pub fn guard_specs(&self) -> [crate::hybrid::GuardSpec; 4] {
        use crate::hybrid::{Direction, GuardSpec};
        let pdot = if self.restitution { Direction::Rising } else { Direction::Falling };
        [
            GuardSpec::terminal(pdot),
            GuardSpec::terminal(Direction::Falling),
            GuardSpec::terminal(Direction::Falling),
            GuardSpec::observe(Direction::Falling),
        ]
    }
}

/// The four guards of an impact instance, in the order of [`Instance::guards`] (Table 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactGuard {
    /// pdot through 0: the deepest point in compression, a recompression in restitution.
    Turn,
    /// p reaches the free level y_e (restitution).
    FreeLevel,
    /// The force's rate factor reaches 0 (restitution): the ground would pull.
    RateZero,
    /// dF/dt through 0: a force peak (observed).
    ForcePeak,
}

impl ContactGuard {
    pub const ALL: [ContactGuard; 4] =
        [ContactGuard::Turn, ContactGuard::FreeLevel, ContactGuard::RateZero, ContactGuard::ForcePeak];
}

/// What a terminal contact guard means (Table 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Switch {
    /// Compression ended at its deepest point; restitution begins.
    Restitution,
    /// The body turned back down with the force on: the next instance at the same spot.
    Recompression,
    /// The force reached zero: the impact (or this contact) is over.
    ForceZero,
}

impl Instance {
    /// Applies the switch of terminal guard `guard` fired at penetration `p`.
    pub fn switch(&mut self, ground: &Viscoplastic, guard: ContactGuard, p: f64) -> Switch {
        match (self.restitution, guard) {
            (false, ContactGuard::Turn) => {
                self.restitute(ground, p);
                Switch::Restitution
            }
            (true, ContactGuard::Turn) => {
                self.recompress(ground);
                Switch::Recompression
            }
            _ => Switch::ForceZero,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lambda_laws_follow_eqs_19_20_and_22() {
        let g = Viscoplastic {
            k_g: 1e6,
            b_g: 3e5,
            n: 1.5,
            lambda: Lambda::Growth { a: 0.5, beta: 1.0 },
            damping: Damping::HuntCrossley,
        };
        assert_eq!(g.lambda_c(1), 1.0);
        assert!((g.lambda_r(1) - (1.0 + 0.5 * (1.0 - (-1.0f64).exp()))).abs() < 1e-15);
        assert_eq!(g.lambda_c(3), g.lambda_r(2));
        // Force continuity at the deepest point defines the new free level.
        let (ym, ye0, lc, lr) = (2e-3, 5e-4, g.lambda_c(2), g.lambda_r(2));
        let ye = g.free_level(ym, ye0, lc, lr);
        let (fc, fr) = (g.force(lc, ye0, ym, 0.0), g.force(lr, ye, ym, 0.0));
        assert!((fc - fr).abs() < 1e-9 * fc && ye > ye0 && ye < ym);
        // Hunt-Crossley keeps the free level.
        let hc = Viscoplastic::hunt_crossley(8e4, 0.2, 1.5).unwrap();
        assert_eq!(hc.free_level(0.02, 0.0, 1.0, 1.0), 0.0);
        assert_eq!(hc.force(1.0, 0.0, 0.01, -100.0), 0.0, "never adhesive");
    }

    #[test]
    fn non_physical_grounds_are_refused() {
        assert_eq!(Viscoplastic::hunt_crossley(0.0, 0.2, 1.5).unwrap_err().field, "kg");
        assert_eq!(Viscoplastic::hunt_crossley(1e5, 0.2, 0.0).unwrap_err().field, "n");
        assert_eq!(Viscoplastic::hunt_crossley(f64::NAN, 0.2, 1.5).unwrap_err().field, "kg");
        let bad = Viscoplastic {
            k_g: 1e5,
            b_g: 1.0,
            n: 1.5,
            lambda: Lambda::Fixed { compression: 1.0, restitution: 0.5 },
            damping: Damping::HuntCrossley,
        };
        assert_eq!(bad.validate().unwrap_err().field, "lambda");
    }
}

/// Ground memory along the terrain (paper 1, Sect. 3, "repetitive loading"): the struck spots,
/// each with its permanent depth and impact count. A foot landing within `footprint` of a struck
/// spot continues that spot's history; elsewhere it strikes fresh ground.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GroundMemory {
    /// Footprint radius [m]: landings closer than this to a spot are on that spot.
    pub footprint: f64,
    /// (x, spot), in the order struck.
    pub spots: Vec<(f64, Spot)>,
}

impl GroundMemory {
    pub fn new(footprint: f64) -> Result<Self, ParamError> {
        Ok(Self { footprint: non_negative("footprint", footprint)?, spots: Vec::new() })
    }
    /// The index of the struck spot nearest to x within the footprint, if any.
    pub fn find(&self, x: f64) -> Option<usize> {
        self.spots
            .iter()
            .enumerate()
            .filter(|(_, (xs, _))| (xs - x).abs() <= self.footprint)
            .min_by(|a, b| (a.1 .0 - x).abs().total_cmp(&(b.1 .0 - x).abs()))
            .map(|(i, _)| i)
    }
    /// The spot under a foot landing at x (a fresh one if none is within the footprint).
    pub fn spot_at(&self, x: f64) -> Spot {
        self.find(x).map(|i| self.spots[i].1).unwrap_or_default()
    }
    /// Records the spot's state after an impact at x.
    pub fn record(&mut self, x: f64, spot: Spot) {
        match self.find(x) {
            Some(i) => self.spots[i].1 = spot,
            None => self.spots.push((x, spot)),
        }
    }
    /// The crater profile: (x, permanent depth) of every struck spot, sorted by x.
    pub fn profile(&self) -> Vec<(f64, f64)> {
        let mut v: Vec<(f64, f64)> = self.spots.iter().map(|(x, s)| (*x, s.y_e)).collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v
    }
}

#[cfg(test)]
mod memory_tests {
    use super::*;

    #[test]
    fn landings_within_the_footprint_continue_a_spot() {
        let mut m = GroundMemory::new(0.01).unwrap();
        assert_eq!(m.spot_at(0.5), Spot::default());
        m.record(0.5, Spot { y_e: 1e-3, impacts: 2 });
        assert_eq!(m.spot_at(0.505).impacts, 2);
        assert_eq!(m.spot_at(0.52), Spot::default());
        m.record(0.507, Spot { y_e: 1.5e-3, impacts: 3 });
        assert_eq!(m.spots.len(), 1);
        m.record(0.1, Spot { y_e: 2e-4, impacts: 1 });
        assert_eq!(m.profile(), vec![(0.1, 2e-4), (0.5, 1.5e-3)]);
        assert_eq!(GroundMemory::new(-1.0).unwrap_err().field, "footprint");
    }

    /// A second drop on the same spot continues its history: it starts from the first drop's free
    /// level with lambda_c = lambda_r of the first instance (eq. 19), and deepens the crater.
    #[test]
    fn a_second_impact_on_a_spot_starts_from_its_memory() {
        let g = Viscoplastic {
            k_g: 1e6,
            b_g: 3e5,
            n: 1.5,
            lambda: Lambda::Growth { a: 0.5, beta: 1.0 },
            damping: Damping::HuntCrossley,
        };
        let spot = Spot { y_e: 2e-4, impacts: 3 };
        let inst = Instance::strike(&g, &spot);
        assert_eq!(inst.i, 4);
        assert_eq!(inst.lambda, g.lambda_r(3));
        assert_eq!(inst.y_ref, 2e-4);
    }
}

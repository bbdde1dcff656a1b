//! The ground under the foot: terrain height profiles z = h(y) (non-dimensional for the SLIP
//! family), and where a falling foot first meets them.
//!
//! Compliant contact laws and ground memory (paper 1, Sect. 3) live beside this module in later
//! work; the apex map only needs the height profile.

pub mod profiles;
pub mod spectrum;

use crate::hybrid::root::brent;

pub use profiles::Profile;

/// A height profile under the foot. Apex heights are measured from the flat datum z = 0.
pub trait Terrain: Sync {
    fn height(&self, y: f64) -> f64;

    /// The shortest horizontal length over which the profile changes shape (a bump width, a
    /// step): touchdown search samples the foot path at least this finely.
    fn feature_length(&self) -> f64;

    /// Touchdown from an apex: body at (y0, z0) moving with (vy, 0), leg held at angle
    /// `theta` (foot ahead of the hip by sin(theta), below it by cos(theta)). Returns the first
    /// time the foot meets the ground, or `None` if the foot never reaches it (it is at or
    /// below the ground already).
    fn touchdown_time(&self, y0: f64, z0: f64, vy: f64, theta: f64) -> Option<f64> {
        scan_touchdown(self, y0, z0, vy, theta)
    }
}

/// The first time the falling foot meets the terrain, by a scan finer than both a terrain feature
/// and a tenth of the remaining clearance, refined with Brent's method.
pub fn scan_touchdown<T: Terrain + ?Sized>(terrain: &T, y0: f64, z0: f64, vy: f64, theta: f64) -> Option<f64> {
    let (s, c) = theta.sin_cos();
    let clearance = |t: f64| z0 - 0.5 * t * t - c - terrain.height(y0 + vy * t + s);
    let g0 = clearance(0.0);
    if g0 <= 0.0 {
        return None;
    }
    let mut t = 0.0;
    let mut g = g0;
    loop {
        let dt_feature = 0.25 * terrain.feature_length() / vy.abs().max(1e-12);
        let dt_fall = if t > 0.0 { (0.1 * g / t).max(1e-9) } else { (0.2 * g).sqrt() };
        let dt = dt_feature.min(dt_fall).max(1e-9);
        let t_next = t + dt;
        let g_next = clearance(t_next);
        if g_next <= 0.0 {
            return brent(clearance, t, t_next, g, g_next, 1e-15);
        }
        if t_next > 1e6 {
            return None;
        }
        t = t_next;
        g = g_next;
    }
}

/// Flat ground at height 0: touchdown in closed form.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Flat;

impl Terrain for Flat {
    fn height(&self, _y: f64) -> f64 {
        0.0
    }
    fn feature_length(&self) -> f64 {
        f64::INFINITY
    }
    fn touchdown_time(&self, _y0: f64, z0: f64, _vy: f64, theta: f64) -> Option<f64> {
        let drop = z0 - theta.cos();
        (drop > 0.0).then(|| (2.0 * drop).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sinusoidal profile, to check the generic search against brute force.
    struct Waves {
        amp: f64,
        wavelength: f64,
    }
    impl Terrain for Waves {
        fn height(&self, y: f64) -> f64 {
            self.amp * (2.0 * std::f64::consts::PI * y / self.wavelength).sin()
        }
        fn feature_length(&self) -> f64 {
            self.wavelength / 4.0
        }
    }

    #[test]
    fn flat_touchdown_is_the_free_fall_time() {
        let t = Flat.touchdown_time(0.0, 1.5, 2.0, 0.3).unwrap();
        assert!((t - (2.0 * (1.5 - 0.3f64.cos())).sqrt()).abs() < 1e-15);
        assert!(Flat.touchdown_time(0.0, 0.9, 2.0, 0.3).is_none());
    }

    #[test]
    fn generic_search_agrees_with_the_closed_form_on_flat_ground() {
        struct FlatByScan;
        impl Terrain for FlatByScan {
            fn height(&self, _y: f64) -> f64 {
                0.0
            }
            fn feature_length(&self) -> f64 {
                0.1
            }
        }
        for (z, th) in [(1.1, 0.1), (2.0, 0.5), (1.0001, 0.0)] {
            let a = FlatByScan.touchdown_time(0.0, z, 1.0, th).unwrap();
            let b = Flat.touchdown_time(0.0, z, 1.0, th).unwrap();
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
    }

    #[test]
    fn narrow_bumps_are_not_missed() {
        // Wavelength 0.05 with amplitude 0.02: compare with a brute-force scan at 1e-6.
        let w = Waves { amp: 0.02, wavelength: 0.05 };
        let (y0, z0, vy, th) = (0.0, 1.3, 3.0, 0.4);
        let t = w.touchdown_time(y0, z0, vy, th).unwrap();
        let clearance = |t: f64| z0 - 0.5 * t * t - th.cos() - w.height(y0 + vy * t + th.sin());
        let first = (0..2_000_000).map(|i| i as f64 * 1e-6).find(|&t| clearance(t) <= 0.0).unwrap();
        assert!((t - first).abs() < 2e-6, "{t} vs brute force {first}");
        assert!(clearance(t).abs() < 1e-12);
    }
}

//! The ground under the foot: terrain height profiles z = h(y) (non-dimensional for the SLIP
//! family), and where a falling foot first meets them.
//!
//! `contact`: compliant normal contact (paper 1, Sect. 3: Hunt-Crossley and the viscoplastic
//! model with its memory of struck spots), in SI units.

pub mod compliant;
pub mod contact;
pub mod friction;
pub mod profiles;
pub mod spectral;
pub mod spectrum;

use crate::hybrid::root::brent;

pub use profiles::Profile;

/// Global bounds of a profile, over all y: what a contact search and the body-clearance checks
/// may rely on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// max h(y).
    pub max_height: f64,
    /// max |h'(y)| (a Lipschitz constant).
    pub max_slope: f64,
    /// max |h''(y)|; infinite for profiles with kinks (tables).
    pub max_curvature: f64,
}

impl Bounds {
    /// The leg angle below which the body cannot meet the ground while its foot is on it: the body
    /// is r cos(theta) above the foot and r |sin(theta)| beside it, where the ground rises at most
    /// max_slope r |sin(theta)|, so |theta| < atan(1 / max_slope) keeps the body clear.
    pub fn safe_leg_angle(&self) -> f64 {
        (1.0 / self.max_slope).atan()
    }
}

/// A height profile under the foot. Apex heights are measured from the flat datum z = 0.
pub trait Terrain: Sync {
    fn height(&self, y: f64) -> f64;

    /// h(y) and h'(y).
    fn height_slope(&self, y: f64) -> (f64, f64);

    fn bounds(&self) -> Bounds;

    /// The first time t in (0, t_max] at which a point in free fall from (y0, z0) with velocity
    /// (vy, vz) meets the ground, or `None` if it does not (or starts on or below it).
    fn first_contact(&self, y0: f64, z0: f64, vy: f64, vz: f64, t_max: f64) -> Option<f64> {
        bounded_first_contact(self, y0, z0, vy, vz, t_max)
    }

    /// Touchdown from an apex: body at (y0, z0) moving with (vy, 0), leg held at angle `theta`
    /// (foot ahead of the hip by sin(theta), below it by cos(theta)): the first time the foot meets
    /// the ground, or `None` if it is on or below the ground already.
    fn touchdown_time(&self, y0: f64, z0: f64, vy: f64, theta: f64) -> Option<f64> {
        let (s, c) = theta.sin_cos();
        self.first_contact(y0 + s, z0 - c, vy, 0.0, f64::INFINITY)
    }
}

/// Iterations after which a grazing approach (clearance and its rate both vanishing) is taken as
/// the contact. Near a tangential touch g = a d^2 (d the time to it) the safe step is a fixed
/// fraction rho = (sqrt(4a^2 + 2Ka) - 2a)/K of d, so the steps converge only linearly when the
/// approach's curvature a is far below the bound K; the budget then ends the search at the last
/// safe time, where the clearance is a d^2 (test `a_grazing_touch_exhausts_the_budget_where_derived`).
const MAX_CONTACT_STEPS: usize = 400;

/// First contact of a ballistic point with the profile, without missed crossings: the clearance
/// g(t) = z0 + vz t - t^2/2 - h(y0 + vy t) has |g''| <= K = 1 + vy^2 max|h''|, so from any t the
/// quadratic g + g' tau - K tau^2/2 is a lower bound and its positive root is a step that cannot
/// cross the ground. The steps converge quadratically on a transversal crossing. Profiles with
/// kinks (infinite curvature bound) use the slope bound instead, with a Newton probe that is
/// refined by Brent's method once it lands below the ground.
pub fn bounded_first_contact<T: Terrain + ?Sized>(
    terrain: &T,
    y0: f64,
    z0: f64,
    vy: f64,
    vz: f64,
    t_max: f64,
) -> Option<f64> {
    let b = terrain.bounds();
    let clearance = |t: f64| {
        let (h, dh) = terrain.height_slope(y0 + vy * t);
        (z0 + vz * t - 0.5 * t * t - h, vz - t - vy * dh)
    };
    let (mut g, mut gp) = clearance(0.0);
    if g <= 0.0 {
        return None;
    }
    // Quit once the point is this close above the ground (a few ulps of the height).
    let eps = 4.0 * f64::EPSILON * (1.0 + z0.abs() + b.max_height.abs());
    let smooth = b.max_curvature.is_finite();
    let k = 1.0 + vy * vy * if smooth { b.max_curvature } else { 0.0 };
    let mut t = 0.0;
    for _ in 0..MAX_CONTACT_STEPS {
        if g <= eps {
            return Some(t);
        }
        let tau = if smooth {
            (gp + (gp * gp + 2.0 * k * g).sqrt()) / k
        } else {
            let a = vz - t - vy.abs() * b.max_slope;
            a + (a * a + 2.0 * g).sqrt()
        };
        if !smooth && gp < 0.0 {
            // Newton probe past the linearised crossing (the slope bound alone converges slowly).
            let probe = (t + 2.0 * g / -gp).min(t_max);
            let (g_probe, _) = clearance(probe);
            if g_probe <= 0.0 {
                return brent(|s| clearance(s).0, t, probe, g, g_probe, 1e-15);
            }
        }
        // Safe: no crossing in (t, t + tau).
        let t_next = (t + tau).min(t_max);
        let (g_next, gp_next) = clearance(t_next);
        if g_next <= 0.0 {
            return brent(|s| clearance(s).0, t, t_next, g, g_next, 1e-15);
        }
        if t_next >= t_max {
            return None;
        }
        (t, g, gp) = (t_next, g_next, gp_next);
    }
    // A grazing approach: the point is within the bound's resolution of the ground.
    Some(t)
}

/// Flat ground at height 0: touchdown in closed form.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Flat;

impl Terrain for Flat {
    fn height(&self, _y: f64) -> f64 {
        0.0
    }
    fn height_slope(&self, _y: f64) -> (f64, f64) {
        (0.0, 0.0)
    }
    fn bounds(&self) -> Bounds {
        Bounds { max_height: 0.0, max_slope: 0.0, max_curvature: 0.0 }
    }
    fn first_contact(&self, _y0: f64, z0: f64, _vy: f64, vz: f64, t_max: f64) -> Option<f64> {
        // z0 + vz t - t^2/2 = 0, positive root.
        if z0 <= 0.0 {
            return None;
        }
        let t = vz + (vz * vz + 2.0 * z0).sqrt();
        (t <= t_max).then_some(t)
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
            self.height_slope(y).0
        }
        fn height_slope(&self, y: f64) -> (f64, f64) {
            let k = std::f64::consts::TAU / self.wavelength;
            let (s, c) = (k * y).sin_cos();
            (self.amp * s, self.amp * k * c)
        }
        fn bounds(&self) -> Bounds {
            let k = std::f64::consts::TAU / self.wavelength;
            Bounds { max_height: self.amp, max_slope: self.amp * k, max_curvature: self.amp * k * k }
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
            fn height_slope(&self, _y: f64) -> (f64, f64) {
                (0.0, 0.0)
            }
            fn bounds(&self) -> Bounds {
                Bounds { max_height: 0.0, max_slope: 0.0, max_curvature: 0.0 }
            }
        }
        for (z, th) in [(1.1, 0.1), (2.0, 0.5), (1.0001, 0.0)] {
            let a = FlatByScan.touchdown_time(0.0, z, 1.0, th).unwrap();
            let b = Flat.touchdown_time(0.0, z, 1.0, th).unwrap();
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
    }

    /// The first time the clearance of a ballistic point is <= 0, by brute force at step `dt`.
    fn brute_force<T: Terrain>(t: &T, y0: f64, z0: f64, vy: f64, vz: f64, dt: f64) -> f64 {
        (0..).map(|i| i as f64 * dt).find(|&s| z0 + vz * s - 0.5 * s * s - t.height(y0 + vy * s) <= 0.0).unwrap()
    }

    #[test]
    fn paper_and_table_terrains_contact_agrees_with_brute_force() {
        let table = Profile::Table(profiles::Table {
            y: vec![0.0, 0.3, 0.35, 0.4, 1.0, 2.0],
            height: vec![0.0, 0.05, 0.4, 0.05, -0.1, 0.0],
            periodic: true,
        });
        let mut worst: f64 = 0.0;
        for terrain in [Profile::paper(3).unwrap(), Profile::paper(5).unwrap(), Profile::paper(6).unwrap(), table] {
            for (k, &(y0, z0, vy, vz)) in
                [(0.0, 0.9, 3.0, 0.0), (1.3, 0.6, 0.5, 0.8), (4.1, 0.5, -1.0, 0.2), (7.7, 0.45, 2.2, 1.5)]
                    .iter()
                    .enumerate()
            {
                let t = terrain.first_contact(y0, z0, vy, vz, f64::INFINITY).unwrap();
                let dt = 1e-6;
                let first = brute_force(&terrain, y0, z0, vy, vz, dt);
                assert!(t <= first + 1e-12 && t > first - dt - 1e-12, "case {k}: {t} vs brute force {first}");
                worst = worst.max((t - first).abs());
                // Bounded horizon: nothing before t/2.
                assert_eq!(terrain.first_contact(y0, z0, vy, vz, 0.5 * t), None);
            }
        }
        println!("worst first-contact difference vs a 1e-6 brute-force scan: {worst:.2e}");
    }

    #[test]
    fn narrow_bumps_are_not_missed() {
        // Wavelength 0.05 with amplitude 0.02: compare with a brute-force scan at 1e-6.
        let w = Waves { amp: 0.02, wavelength: 0.05 };
        let (y0, z0, vy, th) = (0.0, 1.3, 3.0, 0.4);
        let t = w.touchdown_time(y0, z0, vy, th).unwrap();
        let clearance = |t: f64| z0 - 0.5 * t * t - th.cos() - w.height(y0 + vy * t + th.sin());
        let first = brute_force(&w, y0 + th.sin(), z0 - th.cos(), vy, 0.0, 1e-6);
        assert!((t - first).abs() < 2e-6, "{t} vs brute force {first}");
        assert!(clearance(t).abs() < 1e-12);
    }

    /// A profile the point in free fall from (0, z0) with speed (vy, 0) touches tangentially at
    /// t = 1: h(y) = z0 - y^2/(2 vy^2) - c (y - vy)^2, so the clearance is c vy^2 (t - 1)^2.
    struct Grazing {
        z0: f64,
        vy: f64,
        c: f64,
    }
    impl Terrain for Grazing {
        fn height(&self, y: f64) -> f64 {
            self.height_slope(y).0
        }
        fn height_slope(&self, y: f64) -> (f64, f64) {
            let (v2, d) = (self.vy * self.vy, y - self.vy);
            (self.z0 - y * y / (2.0 * v2) - self.c * d * d, -y / v2 - 2.0 * self.c * d)
        }
        fn bounds(&self) -> Bounds {
            let v2 = self.vy * self.vy;
            let y_top = 2.0 * self.c * self.vy / (1.0 / v2 + 2.0 * self.c);
            Bounds { max_height: self.height(y_top), max_slope: f64::INFINITY, max_curvature: 1.0 / v2 + 2.0 * self.c }
        }
    }

    /// The MAX_CONTACT_STEPS fallback, derived by hand: with a = c vy^2 the bound is K = 2 + 2a,
    /// every safe step is rho = (sqrt(4a^2 + 2Ka) - 2a)/K of the time d left to the touch, so after
    /// the 400 steps d = (1 - rho)^400 and the contact is taken there, the point a d^2 above the
    /// ground. (With a = 1e-6 that is t = 0.330, clearance 4.5e-7: a grazing approach within 0.5 um.)
    #[test]
    fn a_grazing_touch_exhausts_the_budget_where_derived() {
        let g = Grazing { z0: 1.0, vy: 1.0, c: 1e-6 };
        let a = g.c * g.vy * g.vy;
        let k = 2.0 + 2.0 * a;
        let rho = ((4.0 * a * a + 2.0 * k * a).sqrt() - 2.0 * a) / k;
        let d = (1.0 - rho).powi(MAX_CONTACT_STEPS as i32);
        let t = g.first_contact(0.0, g.z0, g.vy, 0.0, f64::INFINITY).unwrap();
        assert!((t - (1.0 - d)).abs() < 1e-9, "t = {t}, derived {}", 1.0 - d);
        let clearance = g.z0 - 0.5 * t * t - g.height(g.vy * t);
        assert!((clearance - a * d * d).abs() < 1e-12 && clearance > 0.0, "{clearance} vs {}", a * d * d);
        // A sharper approach (a = 1e-2) converges well inside the budget, to the touch itself.
        let g = Grazing { c: 1e-2, ..g };
        let t = g.first_contact(0.0, g.z0, g.vy, 0.0, f64::INFINITY).unwrap();
        assert!((t - 1.0).abs() < 1e-6, "{t}");
    }
}

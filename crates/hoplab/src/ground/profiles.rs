//! Rough terrains under the foot (paper 2, Sect. 5.1, Fig. 11, Table 3), as values: a flat
//! ground, a periodic sum of sinusoids, or a table of (y, height) with linear interpolation.
//!
//! The paper gives only the statistics of its terrains (Table 3: mean, variance, average power
//! over a period; average power = mean^2 + variance). hoplab's terrains 2, 4 and 6 are fixed sums of
//! sinusoids over a period of 10 leg lengths whose mean and variance equal the table's exactly;
//! terrains 3, 5 and 7 are terrains 2, 4 and 6 scaled by two, as the table shows them to be
//! (docs/paper-deviations.md, "Terrains").

use super::spectral::Spectral;
use super::{Bounds, Flat, Terrain};
use crate::params::ParamError;
use std::f64::consts::TAU;

/// A periodic profile mean + sum_i A_i sin(2 pi n_i y / period + phase_i).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Harmonics {
    pub mean: f64,
    pub period: f64,
    /// (harmonic number n, amplitude A, phase [rad])
    pub terms: Vec<(u32, f64, f64)>,
}

/// A table of heights at increasing y, linearly interpolated; repeated with its own length when
/// `periodic`, held constant beyond its ends otherwise.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Table {
    pub y: Vec<f64>,
    pub height: Vec<f64>,
    pub periodic: bool,
}

/// A terrain as data.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Profile {
    Flat,
    Harmonics(Harmonics),
    Table(Table),
    /// A random-phase profile of a Gaussian spectrum with Table 3's moments (`ground::spectral`).
    Spectral(Spectral),
}

/// Relative amplitudes and phases of the three terrain shapes (harmonics of the period).
const SHAPES: [[(u32, f64, f64); 4]; 3] = [
    [(1, 1.0, 0.0), (3, 0.6, 1.1), (7, 0.35, 2.3), (13, 0.2, 0.4)],
    [(2, 1.0, 0.7), (5, 0.8, 0.0), (11, 0.5, 1.9), (17, 0.25, 2.8)],
    [(1, 0.5, 1.5), (4, 1.0, 0.3), (9, 0.7, 2.2), (19, 0.3, 1.0)],
];

/// Paper 2, Table 3: (mean, variance, average power) of terrains 1-7.
pub const TABLE_3: [(f64, f64, f64); 7] = [
    (0.0, 0.0, 0.0),
    (-0.01719, 0.00552, 0.00581),
    (-0.03438, 0.02207, 0.02322),
    (0.06568, 0.00228, 0.00659),
    (0.13136, 0.00911, 0.02636),
    (-0.07099, 0.00112, 0.00616),
    (-0.14199, 0.00449, 0.02465),
];

/// Mean and variance of the base terrains 2, 4, 6, chosen so that they and their doubles
/// (terrains 3, 5, 7: mean x 2, variance x 4) all round to Table 3's four digits (for example
/// 0.0055175: 0.00552 for terrain 2 and 4 x 0.0055175 = 0.02207 for terrain 3).
const BASE_STATISTICS: [(f64, f64); 3] = [(-0.01719, 0.0055175), (0.06568, 0.002277), (-0.070994, 0.0011225)];

/// Mean and variance of base terrain 2, 4 or 6 (its double is 3, 5 or 7).
pub(crate) fn base_statistics(base: usize) -> (f64, f64) {
    BASE_STATISTICS[(base - 2) / 2]
}

/// Paper 2, Table 3: terrain i's (mean, variance) of height, i in 2..=7 (3, 5, 7: twice 2, 4, 6,
/// so mean x 2 and variance x 4).
pub fn paper_statistics(i: usize) -> Result<(f64, f64), ParamError> {
    if !(2..=7).contains(&i) {
        return Err(ParamError::new("terrains", i as f64, "paper 2's rough terrains are 2 to 7"));
    }
    let (mean, var) = base_statistics(2 * ((i - 2) / 2) + 2);
    Ok(if i % 2 == 1 { (2.0 * mean, 4.0 * var) } else { (mean, var) })
}

/// Period of the paper terrains, in leg rest lengths.
pub const PAPER_PERIOD: f64 = 10.0;

impl Harmonics {
    /// A profile with the given mean and variance over its period, of shape `shape`.
    fn with_statistics(mean: f64, variance: f64, shape: &[(u32, f64, f64)]) -> Self {
        let norm: f64 = shape.iter().map(|t| t.1 * t.1 / 2.0).sum();
        let scale = (variance / norm).sqrt();
        Self { mean, period: PAPER_PERIOD, terms: shape.iter().map(|&(n, a, p)| (n, a * scale, p)).collect() }
    }
}

impl Profile {
    /// Terrain `i` (1-7) of paper 2.
    pub fn paper(i: usize) -> Result<Self, ParamError> {
        if !(1..=7).contains(&i) {
            return Err(ParamError::new("terrain", i as f64, "paper 2 has terrains 1 to 7"));
        }
        if i == 1 {
            return Ok(Profile::Flat);
        }
        // 2, 4, 6 have their own shapes; 3, 5, 7 are them scaled by two.
        let base = 2 * ((i - 2) / 2) + 2;
        let (mean, var) = BASE_STATISTICS[(base - 2) / 2];
        let h = Harmonics::with_statistics(mean, var, &SHAPES[(base - 2) / 2]);
        Ok(Profile::Harmonics(if i == base { h } else { h.scaled(2.0) }))
    }

    /// Member `member` of an ensemble of terrain `i` (seed `seed`): the paper terrain's harmonics
    /// and amplitudes (its spectrum, Fig. 12) with phases drawn uniformly in [0, 2 pi). Mean,
    /// variance and average power are Table 3's exactly (distinct harmonics over a period:
    /// variance = sum A^2/2 whatever the phases), and terrains 3, 5, 7 are 2, 4, 6 of the same
    /// draw scaled by two. The same (i, seed, member) gives the same terrain on every machine.
    pub fn paper_ensemble(i: usize, seed: u64, member: u64) -> Result<Self, ParamError> {
        match Self::paper(i)? {
            Profile::Harmonics(h) => {
                let base = 2 * ((i - 2) / 2) + 2; // 3 shares 2's draw, 5 4's, 7 6's
                                                  // The ensembles' reproducibility rests on this draw (crate::random).
                let mut draw = crate::random::SplitMix64(
                    seed ^ (base as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)
                        ^ member.wrapping_mul(0xbf58_476d_1ce4_e5b9),
                );
                let terms = h.terms.iter().map(|&(n, a, _)| (n, a, TAU * draw.unit())).collect();
                Ok(Profile::Harmonics(Harmonics { terms, ..h }))
            }
            flat => Ok(flat),
        }
    }

    /// Validates a user profile: finite numbers, increasing table abscissae.
    pub fn validate(&self) -> Result<(), ParamError> {
        match self {
            Profile::Flat => Ok(()),
            Profile::Harmonics(h) => {
                crate::params::positive("period", h.period)?;
                crate::params::finite("mean", h.mean)?;
                for &(n, a, p) in &h.terms {
                    if n == 0 {
                        return Err(ParamError::new(
                            "terms.n",
                            0.0,
                            "harmonic numbers start at 1 (the mean is given apart)",
                        ));
                    }
                    crate::params::finite("terms.amplitude", a)?;
                    crate::params::finite("terms.phase", p)?;
                }
                Ok(())
            }
            Profile::Table(t) => {
                if t.y.len() < 2 || t.y.len() != t.height.len() {
                    return Err(ParamError::new(
                        "y",
                        t.y.len() as f64,
                        "a terrain table needs at least two (y, height) rows of equal length",
                    ));
                }
                for w in t.y.windows(2) {
                    if w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater) {
                        return Err(ParamError::new("y", w[1], "table abscissae must increase strictly"));
                    }
                }
                t.height.iter().try_for_each(|&h| crate::params::finite("height", h).map(|_| ()))
            }
            Profile::Spectral(p) => p.spec.validate(),
        }
    }

    /// Mean, variance and average power over one period (or the table's span), by the
    /// trapezoidal rule on `n` points.
    pub fn statistics(&self, n: usize) -> (f64, f64, f64) {
        let (a, b) = match self {
            Profile::Flat => (0.0, 1.0),
            Profile::Harmonics(h) => (0.0, h.period),
            Profile::Table(t) => (t.y[0], t.y[t.y.len() - 1]),
            Profile::Spectral(p) => (0.0, p.period()),
        };
        let (mut s1, mut s2) = (0.0, 0.0);
        for i in 0..n {
            let y = a + (b - a) * i as f64 / n as f64; // periodic: n equal panels
            let h = self.height(y);
            s1 += h;
            s2 += h * h;
        }
        let mean = s1 / n as f64;
        let power = s2 / n as f64;
        (mean, power - mean * mean, power)
    }

    /// [`Profile::statistics`] on the sample count every report uses: 20,000 points, or 200
    /// per r0 over longer records (a spectral terrain's thousands of harmonics).
    pub fn moments(&self) -> (f64, f64, f64) {
        let span = match self {
            Profile::Harmonics(h) => h.period,
            Profile::Table(t) => t.y[t.y.len() - 1] - t.y[0],
            Profile::Spectral(p) => p.period(),
            Profile::Flat => 1.0,
        };
        self.statistics(20_000.max((200.0 * span) as usize))
    }
}

impl Harmonics {
    /// The profile scaled by `f` (mean and amplitudes).
    pub fn scaled(&self, f: f64) -> Self {
        Self {
            mean: self.mean * f,
            period: self.period,
            terms: self.terms.iter().map(|&(n, a, p)| (n, a * f, p)).collect(),
        }
    }
}

impl Terrain for Profile {
    fn height(&self, y: f64) -> f64 {
        match self {
            Profile::Flat => 0.0,
            Profile::Harmonics(h) => {
                let x = TAU * y / h.period;
                h.mean + h.terms.iter().map(|&(n, a, p)| a * (n as f64 * x + p).sin()).sum::<f64>()
            }
            Profile::Table(_) | Profile::Spectral(_) => self.height_slope(y).0,
        }
    }
    fn height_slope(&self, y: f64) -> (f64, f64) {
        match self {
            Profile::Flat => (0.0, 0.0),
            Profile::Harmonics(h) => {
                let w = TAU / h.period;
                let x = w * y;
                h.terms.iter().fold((h.mean, 0.0), |(v, d), &(n, a, p)| {
                    let (s, c) = (n as f64 * x + p).sin_cos();
                    (v + a * s, d + a * n as f64 * w * c)
                })
            }
            Profile::Table(t) => {
                let (y0, y1) = (t.y[0], t.y[t.y.len() - 1]);
                let inside = t.periodic || (y0..=y1).contains(&y);
                let y = if t.periodic { y0 + (y - y0).rem_euclid(y1 - y0) } else { y.clamp(y0, y1) };
                let i = t.y.partition_point(|&v| v <= y).clamp(1, t.y.len() - 1);
                let (xa, xb, ha, hb) = (t.y[i - 1], t.y[i], t.height[i - 1], t.height[i]);
                let m = (hb - ha) / (xb - xa);
                (ha + m * (y - xa), if inside { m } else { 0.0 })
            }
            Profile::Spectral(p) => p.height_slope(y),
        }
    }
    fn bounds(&self) -> Bounds {
        match self {
            Profile::Flat => Flat.bounds(),
            Profile::Harmonics(h) => {
                let w = TAU / h.period;
                let sum = |p: i32| h.terms.iter().map(|&(n, a, _)| a.abs() * (n as f64 * w).powi(p)).sum::<f64>();
                Bounds { max_height: h.mean + sum(0), max_slope: sum(1), max_curvature: sum(2) }
            }
            Profile::Table(t) => Bounds {
                max_height: t.height.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                max_slope: t
                    .y
                    .windows(2)
                    .zip(t.height.windows(2))
                    .map(|(y, h)| ((h[1] - h[0]) / (y[1] - y[0])).abs())
                    .fold(0.0, f64::max),
                // Piecewise linear: kinks at the rows.
                max_curvature: f64::INFINITY,
            },
            Profile::Spectral(p) => p.bounds(),
        }
    }
    fn first_contact(&self, y0: f64, z0: f64, vy: f64, vz: f64, t_max: f64) -> Option<f64> {
        match self {
            Profile::Flat => Flat.first_contact(y0, z0, vy, vz, t_max),
            _ => super::bounded_first_contact(self, y0, z0, vy, vz, t_max),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The ground law of the MFPT chain on paper terrains is the profile's own mean and variance.
    #[test]
    fn paper_statistics_are_the_profiles_moments() {
        for i in 2..=7 {
            let (mean, var) = paper_statistics(i).unwrap();
            let (m, v, _) = Profile::paper(i).unwrap().statistics(20_000);
            assert!((mean - m).abs() < 1e-12 && (var - v).abs() < 1e-9, "terrain {i}: {mean} {var} vs {m} {v}");
        }
        assert!(paper_statistics(1).is_err() && paper_statistics(8).is_err());
    }

    /// Table 3 to its five printed decimals, and terrains 3, 5, 7 = 2 x terrains 2, 4, 6.
    /// Ensemble members keep Table 3's statistics and the 2x relation, differ in shape, and are
    /// reproducible from their seed.
    #[test]
    fn ensemble_terrains_keep_the_statistics_and_vary_the_shape() {
        for i in 2..=7 {
            let paper = Profile::paper(i).unwrap().statistics(20_000);
            for member in 0..3 {
                let e = Profile::paper_ensemble(i, 7, member).unwrap();
                let (m, v, p) = e.statistics(20_000);
                assert!((m - paper.0).abs() < 1e-12 && (v - paper.1).abs() < 1e-9 && (p - paper.2).abs() < 1e-9, "{i}");
                assert_ne!(e, Profile::paper(i).unwrap());
                assert_eq!(e, Profile::paper_ensemble(i, 7, member).unwrap());
                assert_ne!(e, Profile::paper_ensemble(i, 7, member + 1).unwrap());
            }
            if i % 2 == 1 {
                let (Profile::Harmonics(a), Profile::Harmonics(b)) =
                    (Profile::paper_ensemble(i - 1, 7, 1).unwrap(), Profile::paper_ensemble(i, 7, 1).unwrap())
                else {
                    panic!("harmonics")
                };
                assert_eq!(a.scaled(2.0), b, "terrain {i} is terrain {} of the same draw, doubled", i - 1);
            }
        }
        assert_eq!(Profile::paper_ensemble(1, 7, 0).unwrap(), Profile::Flat);
    }

    #[test]
    fn paper_terrains_have_the_statistics_of_table_3() {
        for i in 1..=7 {
            let p = Profile::paper(i).unwrap();
            let (m, v, pw) = p.statistics(20_000);
            let (rm, rv, rp) = TABLE_3[i - 1];
            // To the table's printed precision (five decimals): the table's value is ours rounded.
            let rounds_to = |ours: f64, table: f64| (ours - table).abs() <= 0.5e-5 + 1e-12;
            assert!(rounds_to(m, rm) && rounds_to(v, rv), "terrain {i}: mean {m} var {v} vs {rm} {rv}");
            assert!((pw - (m * m + v)).abs() < 1e-12);
            // Average power = mean^2 + variance; Table 3's terrain 3 power (0.02322) disagrees with its
            // own mean and variance (0.03438^2 + 0.02207 = 0.02325): a typo in the paper.
            if i != 3 {
                assert!(rounds_to(pw, rp), "terrain {i}: power {pw} vs {rp}");
            } else {
                assert!((pw - 0.02325).abs() < 5e-6);
            }
        }
        for (a, b) in [(2, 3), (4, 5), (6, 7)] {
            let (pa, pb) = (Profile::paper(a).unwrap(), Profile::paper(b).unwrap());
            for k in 0..50 {
                let y = 0.37 * k as f64;
                assert!((2.0 * pa.height(y) - pb.height(y)).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn table_terrain_interpolates_and_repeats() {
        let t = Profile::Table(Table { y: vec![0.0, 1.0, 2.0], height: vec![0.0, 0.1, 0.0], periodic: true });
        t.validate().unwrap();
        assert!((t.height(0.5) - 0.05).abs() < 1e-15);
        assert!((t.height(2.5) - 0.05).abs() < 1e-15);
        assert!((t.height(-0.5) - 0.05).abs() < 1e-15);
        let bad = Profile::Table(Table { y: vec![0.0, 0.0], height: vec![0.0, 0.1], periodic: false });
        assert_eq!(bad.validate().unwrap_err().field, "y");
        assert_eq!(Profile::paper(8).unwrap_err().field, "terrain");
    }
}

#[cfg(test)]
mod stride_tests {
    use super::*;
    use crate::hybrid::Settings;
    use crate::models::apex_map::{run_strides, stride, Apex};
    use crate::models::{Control, Model, ModelKind};

    #[test]
    fn strides_land_on_the_terrain_surface() {
        let model = Model::new(ModelKind::MdSlip, 36.0, 0.96).unwrap();
        let terrain = Profile::paper(2).unwrap();
        let control = Control::slip(0.49531462848264696);
        let strides = run_strides(&model, &terrain, Apex::new(1.02, 2.3).unwrap(), &control, 20, &Settings::default());
        assert!(strides.len() >= 3);
        for s in &strides {
            if let Some((y, z)) = s.toe {
                assert!((z - terrain.height(y)).abs() < 1e-12, "toe {z} vs ground {}", terrain.height(y));
            }
        }
        // The flat profile is the flat ground.
        let a = stride(
            &model,
            &Profile::Flat,
            Apex::new(1.3, 1.5).unwrap(),
            &Control::slip(0.4),
            &Settings::default(),
            None,
        );
        let b = stride(
            &model,
            &crate::ground::Flat,
            Apex::new(1.3, 1.5).unwrap(),
            &Control::slip(0.4),
            &Settings::default(),
            None,
        );
        assert_eq!(a.next, b.next);
    }
}

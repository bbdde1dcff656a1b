//! Spectral families of rough terrains with Table 3's moments (paper 2, Sect. 5.1;
//! issue 25's terrain hypothesis). Table 3 fixes each terrain's mean, variance and power; Fig. 12
//! shows its spectrum only as a picture. A `Spectral` profile is a random-phase sum of the
//! harmonics of its record length L (its period) with amplitudes from a Gaussian spectrum in
//! wavenumber, centred at 1 / `wavelength` with standard deviation `bandwidth` / `wavelength`:
//!
//! h(y) = mean + sum_n A_n sin(2 pi n y / L + phi_n),  A_n ~ exp(-(k_n - k_c)^2 / (4 sigma^2)),
//!
//! scaled so that sum A_n^2 / 2 is Table 3's variance (distinct harmonics over a period: the
//! variance does not depend on the phases). The sum's mean, variance and power are Table 3's to
//! rounding; the interpolated profile's, to ~1e-5 of them (the table below). Terrains 3, 5 and 7 are 2, 4 and 6 of the same
//! draw doubled, as Table 3 shows them to be. The record runs from one stride's length to
//! aperiodic over a whole run (L of thousands of leg lengths, thousands of harmonics), so the
//! profile is evaluated from a table: heights and slopes of the sum at M nodes per period,
//! interpolated by cubic Hermite polynomials (C1, with exact bounds on its height, slope and
//! curvature for the touchdown search, `ground::bounded_first_contact`). The table is built once
//! when the profile is made or read (deserialised) and shared by its clones.

use super::Bounds;
use crate::params::ParamError;
use crate::random::SplitMix64;
use std::f64::consts::TAU;
use std::sync::Arc;

/// The recipe of a spectral terrain: what a profile file holds (`{"kind": "spectral", ...}`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpectralSpec {
    /// Paper 2's terrain (2-7) whose Table 3 mean and variance the profile has.
    pub terrain: usize,
    /// Centre wavelength of the Gaussian spectrum [r0].
    pub wavelength: f64,
    /// Relative bandwidth: the spectrum's standard deviation in wavenumber over its centre.
    pub bandwidth: f64,
    /// Record length = period [r0].
    pub record: f64,
    pub seed: u64,
    #[serde(default)]
    pub member: u64,
}

/// Table nodes per shortest wavelength of the spectrum (interpolation error ~ (pi/16)^4 / 384
/// of the amplitude, below 1e-5 of it).
const NODES_PER_WAVELENGTH: f64 = 32.0;
/// Spectral standard deviations kept on each side of the centre (the edge harmonics' amplitude
/// is e^-4 of the centre's, their power e^-8).
const BAND_SIGMAS: f64 = 4.0;
/// Most table nodes (memory: 16 bytes each).
const MAX_NODES: usize = 1 << 22;
/// Most harmonic x node products in building the table (a few seconds).
const MAX_WORK: f64 = 4e9;

impl SpectralSpec {
    pub fn validate(&self) -> Result<(), ParamError> {
        if !(2..=7).contains(&self.terrain) {
            return Err(ParamError::new(
                "terrain",
                self.terrain as f64,
                "a spectral terrain takes the moments of paper 2's terrain 2-7",
            ));
        }
        crate::params::positive("wavelength", self.wavelength)?;
        if !(self.bandwidth.is_finite() && self.bandwidth > 0.0 && self.bandwidth <= 2.0) {
            return Err(ParamError::new("bandwidth", self.bandwidth, "give a relative bandwidth in (0, 2]"));
        }
        if !(self.record.is_finite() && self.record >= self.wavelength) {
            return Err(ParamError::new("record", self.record, "the record length must be at least one wavelength"));
        }
        let nodes = self.nodes();
        if nodes > MAX_NODES as f64 {
            return Err(ParamError::new(
                "record",
                self.record,
                format!("the table would need {nodes:.0} nodes; give a shorter record or a longer wavelength"),
            ));
        }
        let (_, _, lo, hi) = self.band();
        let work = nodes * (hi - lo + 1) as f64;
        if work > MAX_WORK {
            return Err(ParamError::new(
                "record",
                self.record,
                format!(
                    "{} harmonics over {nodes:.0} nodes would take minutes to tabulate; give a shorter record or a narrower bandwidth",
                    hi - lo + 1
                ),
            ));
        }
        Ok(())
    }

    /// The spectrum's centre and standard deviation in wavenumber [1/r0] and its band's lowest
    /// and highest harmonics of the record.
    fn band(&self) -> (f64, f64, u64, u64) {
        let (kc, sigma) = (1.0 / self.wavelength, self.bandwidth / self.wavelength);
        let n_of = |k: f64| (k * self.record).round().max(1.0) as u64;
        (kc, sigma, n_of((kc - BAND_SIGMAS * sigma).max(0.0)), n_of(kc + BAND_SIGMAS * sigma))
    }
    /// The table's node count.
    fn nodes(&self) -> f64 {
        (NODES_PER_WAVELENGTH * self.band().3 as f64).ceil().max(64.0)
    }

    /// The harmonics (n, A_n, phi_n) of the base terrain of the pair (2, 4 or 6), amplitudes
    /// scaled to its Table 3 variance, and the profile's mean and scale (2 for 3, 5, 7).
    fn harmonics(&self) -> (Vec<(u64, f64, f64)>, f64, f64) {
        let base = 2 * ((self.terrain - 2) / 2) + 2;
        let (mean, variance) = super::profiles::base_statistics(base);
        let (kc, sigma, lo, hi) = self.band();
        let mut draw = SplitMix64::stream(self.seed ^ (base as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15), self.member);
        let mut terms: Vec<(u64, f64, f64)> = (lo..=hi)
            .map(|n| {
                let k = n as f64 / self.record;
                let a = (-(k - kc) * (k - kc) / (4.0 * sigma * sigma)).exp();
                (n, a, TAU * draw.unit()) // a phase per harmonic, drawn in order: reproducible
            })
            .collect();
        let norm: f64 = terms.iter().map(|t| t.1 * t.1 / 2.0).sum();
        let scale = (variance / norm).sqrt();
        for t in &mut terms {
            t.1 *= scale;
        }
        let f = if self.terrain == base { 1.0 } else { 2.0 };
        (terms, mean * f, f)
    }
}

/// A spectral terrain: its recipe and the table it is evaluated from.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "SpectralSpec", into = "SpectralSpec")]
pub struct Spectral {
    pub spec: SpectralSpec,
    table: Arc<HermiteTable>,
}

impl std::fmt::Debug for Spectral {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Spectral({:?}, {} nodes)", self.spec, self.table.height.len())
    }
}

impl PartialEq for Spectral {
    fn eq(&self, o: &Self) -> bool {
        self.spec == o.spec
    }
}

impl From<Spectral> for SpectralSpec {
    fn from(s: Spectral) -> Self {
        s.spec
    }
}

impl TryFrom<SpectralSpec> for Spectral {
    type Error = ParamError;
    fn try_from(spec: SpectralSpec) -> Result<Self, ParamError> {
        Spectral::new(spec)
    }
}

impl Spectral {
    /// Builds the profile's table (once; clones share it).
    pub fn new(spec: SpectralSpec) -> Result<Self, ParamError> {
        spec.validate()?;
        let (terms, mean, f) = spec.harmonics();
        let table = HermiteTable::of_harmonics(&terms, mean, f, spec.record, spec.nodes() as usize);
        Ok(Self { spec, table: Arc::new(table) })
    }
    pub fn period(&self) -> f64 {
        self.spec.record
    }
    #[inline]
    pub fn height_slope(&self, y: f64) -> (f64, f64) {
        self.table.eval(y)
    }
    pub fn bounds(&self) -> Bounds {
        self.table.bounds
    }
    /// The harmonics' count (for reports).
    pub fn harmonics(&self) -> usize {
        self.spec.harmonics().0.len()
    }
}

/// A periodic C1 profile from heights and slopes at M equally spaced nodes, cubic Hermite in
/// between.
struct HermiteTable {
    dy: f64,
    height: Vec<f64>,
    slope: Vec<f64>,
    bounds: Bounds,
}

impl HermiteTable {
    /// The table of mean + f sum A sin(2 pi n y / L + phi) and its slope at `m` nodes over L.
    /// Each harmonic advances by a rotation from node to node, restarted from sin_cos every
    /// 256 nodes (rounding stays at a few ulps); plain scalar arithmetic, so the same bits on
    /// every machine.
    fn of_harmonics(terms: &[(u64, f64, f64)], mean: f64, f: f64, period: f64, m: usize) -> Self {
        let dy = period / m as f64;
        let (mut height, mut slope) = (vec![mean; m], vec![0.0; m]);
        for &(n, a, phi) in terms {
            let (amp, w) = (f * a, TAU * n as f64 / period);
            let step = TAU * n as f64 / m as f64;
            let (sd, cd) = step.sin_cos();
            let (mut s, mut c) = (0.0, 1.0);
            for j in 0..m {
                if j % 256 == 0 {
                    (s, c) = (((j as f64) * step) % TAU + phi).sin_cos();
                }
                height[j] += amp * s;
                slope[j] += amp * w * c;
                (s, c) = (s * cd + c * sd, c * cd - s * sd);
            }
        }
        let bounds = Self::bounds_of(&height, &slope, dy);
        Self { dy, height, slope, bounds }
    }

    /// Exact bounds of the interpolant cell by cell: |h10|, |h11| <= 4/27 bound the height; the
    /// slope's basis functions are bounded by 3/2 and 1; the curvature is linear in each cell.
    fn bounds_of(h: &[f64], s: &[f64], dy: f64) -> Bounds {
        let m = h.len();
        let (mut max_height, mut max_slope, mut max_curvature) = (f64::NEG_INFINITY, 0.0f64, 0.0f64);
        for j in 0..m {
            let k = (j + 1) % m;
            let (p0, p1, m0, m1) = (h[j], h[k], s[j] * dy, s[k] * dy);
            max_height = max_height.max(p0.max(p1) + 4.0 / 27.0 * (m0.abs() + m1.abs()));
            max_slope = max_slope.max((1.5 * (p1 - p0).abs() + m0.abs() + m1.abs()) / dy);
            let c0 = (6.0 * (p1 - p0) - 4.0 * m0 - 2.0 * m1).abs();
            let c1 = (-6.0 * (p1 - p0) + 2.0 * m0 + 4.0 * m1).abs();
            max_curvature = max_curvature.max(c0.max(c1) / (dy * dy));
        }
        Bounds { max_height, max_slope, max_curvature }
    }

    #[inline]
    fn eval(&self, y: f64) -> (f64, f64) {
        let m = self.height.len();
        let u = (y / self.dy).rem_euclid(m as f64);
        let j = (u as usize).min(m - 1);
        let t = u - j as f64;
        let k = if j + 1 == m { 0 } else { j + 1 };
        let (p0, p1, m0, m1) = (self.height[j], self.height[k], self.slope[j] * self.dy, self.slope[k] * self.dy);
        let (t2, t3) = (t * t, t * t * t);
        let h =
            (2.0 * t3 - 3.0 * t2 + 1.0) * p0 + (t3 - 2.0 * t2 + t) * m0 + (-2.0 * t3 + 3.0 * t2) * p1 + (t3 - t2) * m1;
        let d = (6.0 * t2 - 6.0 * t) * p0
            + (3.0 * t2 - 4.0 * t + 1.0) * m0
            + (-6.0 * t2 + 6.0 * t) * p1
            + (3.0 * t2 - 2.0 * t) * m1;
        (h, d / self.dy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ground::profiles::{Profile, TABLE_3};
    use crate::ground::Terrain;

    fn spec(terrain: usize, record: f64) -> SpectralSpec {
        SpectralSpec { terrain, wavelength: 2.0, bandwidth: 0.3, record, seed: 3, member: 0 }
    }

    /// Mean and variance to Table 3's printed digits on every terrain, short and long records;
    /// 3, 5, 7 are 2, 4, 6 of the same draw doubled; the draw is reproducible and the member
    /// changes it.
    #[test]
    fn spectral_terrains_have_table_3s_moments() {
        for record in [10.0, 400.0] {
            for i in 2..=7 {
                let p = Profile::Spectral(Spectral::new(spec(i, record)).unwrap());
                let (m, v, pw) = p.statistics(200_000);
                let (rm, rv, _) = TABLE_3[i - 1];
                let rounds_to = |ours: f64, table: f64| (ours - table).abs() <= 0.5e-5 + 1e-9;
                assert!(rounds_to(m, rm) && rounds_to(v, rv), "terrain {i}, L {record}: mean {m} var {v}");
                assert!((pw - (m * m + v)).abs() < 1e-12);
                if i % 2 == 1 {
                    let q = Profile::Spectral(Spectral::new(spec(i - 1, record)).unwrap());
                    for k in 0..40 {
                        let y = 0.731 * k as f64;
                        assert!((2.0 * q.height(y) - p.height(y)).abs() < 1e-14);
                    }
                }
            }
        }
        let a = Spectral::new(spec(2, 50.0)).unwrap();
        let b = Spectral::new(SpectralSpec { member: 1, ..spec(2, 50.0) }).unwrap();
        assert_eq!(a.height_slope(1.234), Spectral::new(spec(2, 50.0)).unwrap().height_slope(1.234));
        assert_ne!(a.height_slope(1.234), b.height_slope(1.234));
    }

    /// The table is the harmonic sum to 1e-5 of the amplitude; its slope is the derivative of
    /// its height; its bounds hold on a fine scan; it repeats with its record length.
    #[test]
    fn the_table_interpolates_the_sum_within_its_bounds() {
        let s = Spectral::new(spec(3, 30.0)).unwrap();
        let (terms, mean, f) = s.spec.harmonics();
        let exact =
            |y: f64| mean + terms.iter().map(|&(n, a, p)| f * a * (TAU * n as f64 * y / 30.0 + p).sin()).sum::<f64>();
        let amp = terms.iter().map(|t| f * t.1).sum::<f64>();
        let b = s.bounds();
        let (mut max_h, mut max_s, mut max_c) = (f64::NEG_INFINITY, 0.0f64, 0.0f64);
        let dy = 1e-3;
        for k in 0..30_000 {
            let y = k as f64 * dy;
            let (h, d) = s.height_slope(y);
            assert!((h - exact(y)).abs() < 1e-5 * amp, "y {y}: {h} vs {}", exact(y));
            let (hp, _) = s.height_slope(y + 1e-6);
            let (hm, _) = s.height_slope(y - 1e-6);
            assert!(((hp - hm) / 2e-6 - d).abs() < 1e-5 * (1.0 + d.abs()), "slope at {y}");
            let (_, dp) = s.height_slope(y + dy);
            (max_h, max_s, max_c) = (max_h.max(h), max_s.max(d.abs()), max_c.max(((dp - d) / dy).abs()));
            assert!((s.height_slope(y + 30.0).0 - h).abs() < 1e-12, "periodic at {y}");
        }
        assert!(max_h <= b.max_height && max_s <= b.max_slope && max_c <= b.max_curvature * 1.0001, "{b:?}");
        assert!(b.max_curvature < 1.5 * max_c, "the curvature bound is tight: {} vs {max_c}", b.max_curvature);
    }

    #[test]
    fn bad_recipes_name_their_field() {
        let bad = |s: SpectralSpec| Spectral::new(s).unwrap_err().field;
        assert_eq!(bad(SpectralSpec { terrain: 1, ..spec(2, 10.0) }), "terrain");
        assert_eq!(bad(SpectralSpec { wavelength: 0.0, ..spec(2, 10.0) }), "wavelength");
        assert_eq!(bad(SpectralSpec { bandwidth: f64::NAN, ..spec(2, 10.0) }), "bandwidth");
        assert_eq!(bad(SpectralSpec { record: 1.0, ..spec(2, 10.0) }), "record");
        assert_eq!(bad(SpectralSpec { wavelength: 1e-3, record: 1e6, ..spec(2, 10.0) }), "record");
        // Few enough nodes, but 126,000 harmonics over them: the build cost is refused.
        let wide = SpectralSpec { wavelength: 1.0, bandwidth: 2.0, record: 14_000.0, ..spec(2, 10.0) };
        let e = Spectral::new(wide).unwrap_err();
        assert!(e.field == "record" && e.why.contains("harmonics"), "{e}");
    }
}

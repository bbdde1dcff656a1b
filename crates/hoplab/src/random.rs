//! Seeded random draws: SplitMix64 (Steele, Lea and Flood 2014). A few lines, no dependency, the
//! same sequence on every platform and thread count: the terrain ensembles and the Monte-Carlo
//! runs are reproducible from their seeds alone.

/// A SplitMix64 generator; its state is the whole of it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The stream numbered `stream` of `seed` (independent streams for runs, members, levels).
    pub fn stream(seed: u64, stream: u64) -> Self {
        Self(seed ^ stream.wrapping_mul(0xd1b5_4a32_d192_ed03))
    }
    /// A uniform draw in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// A standard normal draw (Box-Muller, its cosine branch: two uniforms per draw).
    pub fn gaussian(&mut self) -> f64 {
        let u1 = 1.0 - self.unit(); // (0, 1]
        let u2 = self.unit();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SplitMix64's published first outputs for seed 0 (the reference implementation's
    /// 0xe220a8397b1dcdaf...), and Gaussian draws with mean 0 and variance 1 to within their
    /// sampling error over 200,000 draws.
    #[test]
    fn draws_match_the_reference_and_have_the_right_moments() {
        let mut r = SplitMix64(0);
        let first = r.unit();
        assert_eq!(first, (0xe220_a839_7b1d_cdaf_u64 >> 11) as f64 / (1u64 << 53) as f64);
        let mut g = SplitMix64::stream(7, 3);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| g.gaussian()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 5.0 / (n as f64).sqrt() && (var - 1.0).abs() < 0.02, "{mean} {var}");
        assert_ne!(SplitMix64::stream(7, 3), SplitMix64::stream(7, 4));
    }
}

//! Statistics for a census over a grid of cells (paper 2's 100 x 100 initial conditions), where
//! neighbouring cells are not independent samples: the AUC (Mann-Whitney) of a score for a 0/1
//! outcome, Spearman's partial correlation controlling a third variable, and intervals by a spatial
//! block bootstrap (whole blocks of neighbouring cells resampled with replacement, so the interval
//! widens with the census's spatial correlation instead of pretending 10,000 independent draws).

use super::basins::{midranks, spearman};
use crate::random::SplitMix64;

/// The probability that a random positive cell scores above a random negative one, ties counting
/// one half (Mann-Whitney's U over n_pos n_neg, from midranks); NaN without both classes.
pub fn auc(score: &[f64], positive: &[bool]) -> f64 {
    let r = midranks(score);
    let n_pos = positive.iter().filter(|&&p| p).count() as f64;
    let n_neg = positive.len() as f64 - n_pos;
    if n_pos == 0.0 || n_neg == 0.0 {
        return f64::NAN;
    }
    let rank_sum: f64 = r.iter().zip(positive).filter(|(_, &p)| p).map(|(r, _)| r).sum();
    (rank_sum - n_pos * (n_pos + 1.0) / 2.0) / (n_pos * n_neg)
}

/// Spearman's partial correlation of `x` and `y` given `z` (Pearson's partial formula on the
/// rank correlations); NaN when a correlation is undefined or |rho_xz| or |rho_yz| is 1.
pub fn partial_spearman(x: &[f64], y: &[f64], z: &[f64]) -> f64 {
    let (rxy, rxz, ryz) = (spearman(x, y).rho, spearman(x, z).rho, spearman(y, z).rho);
    let d = ((1.0 - rxz * rxz) * (1.0 - ryz * ryz)).sqrt();
    if d > 0.0 {
        (rxy - rxz * ryz) / d
    } else {
        f64::NAN
    }
}

/// A statistic with its block-bootstrap percentile interval.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Estimate {
    pub value: f64,
    /// 2.5 and 97.5 percentiles over the resamples (NaN resamples dropped).
    pub low: f64,
    pub high: f64,
}

/// How a census is resampled: square blocks of `block` x `block` grid cells, `resamples` times,
/// from `seed`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BlockBootstrap {
    pub block: usize,
    pub resamples: usize,
    pub seed: u64,
}

impl BlockBootstrap {
    /// Blocks of a tenth of the grid's side (100 blocks), 1000 resamples, seed 1.
    pub fn for_grid(n: usize) -> Self {
        Self { block: (n / 10).max(1), resamples: 1000, seed: 1 }
    }

    /// `stat` over the cells (`cells[i]` = grid position (iz, ivy) of sample i) and its interval:
    /// each resample draws as many blocks as the census has, with replacement, and takes every
    /// sample of each drawn block. The same numbers for a seed, on any machine.
    pub fn estimate(&self, cells: &[(usize, usize)], stat: impl Fn(&[usize]) -> f64) -> Estimate {
        let all: Vec<usize> = (0..cells.len()).collect();
        let value = stat(&all);
        let mut blocks: std::collections::BTreeMap<(usize, usize), Vec<usize>> = Default::default();
        for (i, &(iz, ivy)) in cells.iter().enumerate() {
            blocks.entry((iz / self.block, ivy / self.block)).or_default().push(i);
        }
        let blocks: Vec<Vec<usize>> = blocks.into_values().collect();
        let mut rng = SplitMix64::stream(self.seed, 0x6c6f_636b);
        let mut values = Vec::with_capacity(self.resamples);
        let mut pick = Vec::with_capacity(cells.len() * 2);
        for _ in 0..self.resamples {
            pick.clear();
            for _ in 0..blocks.len() {
                let b = ((rng.unit() * blocks.len() as f64) as usize).min(blocks.len() - 1);
                pick.extend_from_slice(&blocks[b]);
            }
            let v = stat(&pick);
            if v.is_finite() {
                values.push(v);
            }
        }
        values.sort_by(f64::total_cmp);
        let q = |p: f64| {
            if values.is_empty() {
                return f64::NAN;
            }
            values[((p * (values.len() - 1) as f64).round() as usize).min(values.len() - 1)]
        };
        Estimate { value, low: q(0.025), high: q(0.975) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auc_matches_hand_values() {
        // Perfect separation, reversed, and a worked case with a tie: positives score 3 and 2,
        // negatives 2 and 1; of the four pairs, (3,2) (3,1) (2,1) win and (2,2) ties: 3.5 / 4.
        assert_eq!(auc(&[3.0, 4.0, 1.0, 2.0], &[true, true, false, false]), 1.0);
        assert_eq!(auc(&[3.0, 4.0, 1.0, 2.0], &[false, false, true, true]), 0.0);
        assert_eq!(auc(&[3.0, 2.0, 2.0, 1.0], &[true, true, false, false]), 0.875);
        assert!(auc(&[1.0, 2.0], &[true, true]).is_nan());
    }

    #[test]
    fn partial_correlation_removes_a_common_cause() {
        // x and y both follow z, with independent wiggles: their rank correlation is high, their
        // partial one on z near 0; with y following x itself it stays high.
        let mut rng = SplitMix64(3);
        let z: Vec<f64> = (0..2000).map(|i| i as f64).collect();
        let x: Vec<f64> = z.iter().map(|v| v + 200.0 * rng.gaussian()).collect();
        let y: Vec<f64> = z.iter().map(|v| v + 200.0 * rng.gaussian()).collect();
        assert!(spearman(&x, &y).rho > 0.8);
        assert!(partial_spearman(&x, &y, &z).abs() < 0.1, "{}", partial_spearman(&x, &y, &z));
        let y2: Vec<f64> = x.iter().map(|v| v + 50.0 * rng.gaussian()).collect();
        assert!(partial_spearman(&x, &y2, &z) > 0.5);
    }

    /// On a smooth census (a score and an outcome that vary slowly over the grid) the block
    /// bootstrap's interval is wider than on the same values shuffled over the grid, and a
    /// seed gives the same interval.
    #[test]
    fn block_intervals_widen_with_spatial_correlation() {
        let n = 40;
        let mut rng = SplitMix64(9);
        let cells: Vec<(usize, usize)> = (0..n * n).map(|i| (i / n, i % n)).collect();
        let field = |iz: usize, ivy: usize| ((iz as f64) / 6.0).sin() + ((ivy as f64) / 7.0).cos();
        let score: Vec<f64> = cells.iter().map(|&(a, b)| field(a, b) + 0.3 * rng.gaussian()).collect();
        let outcome: Vec<bool> = cells.iter().map(|&(a, b)| field(a, b) + 0.8 * rng.gaussian() > 0.0).collect();
        fn stat<'a>(score: &'a [f64], out: &'a [bool]) -> impl Fn(&[usize]) -> f64 + 'a {
            move |idx: &[usize]| {
                let s: Vec<f64> = idx.iter().map(|&i| score[i]).collect();
                let o: Vec<bool> = idx.iter().map(|&i| out[i]).collect();
                auc(&s, &o)
            }
        }
        let boot = BlockBootstrap { block: 8, resamples: 400, seed: 1 };
        let smooth = boot.estimate(&cells, stat(&score, &outcome));
        assert!(smooth.low < smooth.value && smooth.value < smooth.high, "{smooth:?}");
        assert_eq!(smooth, boot.estimate(&cells, stat(&score, &outcome)));
        // The same pairs placed on the grid at random: no spatial correlation left.
        let mut order: Vec<usize> = (0..cells.len()).collect();
        for i in (1..order.len()).rev() {
            order.swap(i, ((rng.unit() * (i + 1) as f64) as usize).min(i));
        }
        let (s2, o2): (Vec<f64>, Vec<bool>) = order.iter().map(|&i| (score[i], outcome[i])).unzip();
        let shuffled = boot.estimate(&cells, stat(&s2, &o2));
        assert!(
            smooth.high - smooth.low > 1.5 * (shuffled.high - shuffled.low),
            "smooth {smooth:?}, shuffled {shuffled:?}"
        );
    }
}

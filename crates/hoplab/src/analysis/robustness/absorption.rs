//! Absorption of a sparse sub-stochastic chain without a factorisation: the survival curves
//! S_n = Q^n 1 (P(T > n) from every node, T the strides up to and including the fall), the
//! quasi-stationary distribution by the left power iteration, 1 - lambda_2 as its fall mass, and
//! the MFPT m = sum_n S_n with the geometric tail S_k / (1 - lambda_2) once S_k lies along the
//! dominant eigenvector (docs/robustness.md, "The 2-D chain's solve").
//!
//! Why not the dense GTH of the 1-D chain: a (z, ydot) mesh of 120 x 120 nodes would hold a
//! 14,400^2 matrix (1.7 GB, 1e12 operations). Why not a Krylov solve of (I - Q) m = 1: its
//! residual m - Q m cancels to the digits of 1 / MFPT. Here every step multiplies and adds
//! non-negative numbers only, and the gap comes from the fall masses (subtraction-free), so the
//! MFPT keeps its relative accuracy however large it is; the price is k sweeps, k set by how
//! fast the transients die (|lambda_3 / lambda_2|^k), a few hundred for stable gaits.
//! Each sweep is row-parallel and sums each row in a fixed order: bit-identical for any thread
//! count.

use super::metastability::MfptError;
use crate::parallel::Parallel;

/// Q's rows in compressed form and each row's fall mass (1 - its row sum, known without
/// subtraction: the fall outcomes' own probability).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Transitions {
    pub row_start: Vec<usize>,
    pub col: Vec<usize>,
    pub value: Vec<f64>,
    pub fall: Vec<f64>,
}

/// What the power iterations give.
#[derive(Debug, Clone, PartialEq)]
pub struct Absorption {
    /// MFPT from every node (strides, the falling one counted).
    pub mfpt: Vec<f64>,
    /// 1 - lambda_2, the quasi-stationary distribution's fall mass.
    pub gap: f64,
    /// The quasi-stationary distribution (sums to 1).
    pub qsd: Vec<f64>,
    /// Sweeps to convergence.
    pub iterations: usize,
    /// Per start row: P(T > n) for n = 0, 1, ... up to the last sweep (beyond: `survival_at`).
    pub survival: Vec<Vec<f64>>,
    /// Per start row: its MFPT (1 + row . m).
    pub start_mfpt: Vec<f64>,
}

impl Absorption {
    /// P(T > n) from start `j`: the computed curve, then its geometric tail lambda_2^(n - k)
    /// (from ln(1 - gap) without forming 1 - gap: a gap of 1e-40 still counts).
    pub fn survival_at(&self, j: usize, n: usize) -> f64 {
        let s = &self.survival[j];
        match s.get(n) {
            Some(v) => *v,
            None => {
                let last = s.len() - 1;
                s[last] * ((n - last) as f64 * (-self.gap).ln_1p()).exp()
            }
        }
    }
    /// The smallest n with P(T > n) <= 1 - q from start `j` (the q-quantile of T).
    pub fn quantile(&self, j: usize, q: f64) -> f64 {
        let s = &self.survival[j];
        let target = 1.0 - q;
        if let Some(n) = s.iter().position(|&v| v <= target) {
            return n as f64;
        }
        let last = s.len() - 1;
        let extra = (target / s[last]).ln() / (-self.gap).ln_1p();
        (last as f64 + extra.max(0.0)).ceil()
    }
}

/// Settings of the iterations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Iterations {
    /// Relative change of every node's MFPT estimate (and of the gap) between sweeps.
    pub tol: f64,
    /// The survival curves are kept at least this far (P(T > 1000) for Tables 4-6).
    pub horizon: usize,
    /// A cap that refuses (`MfptError::SurvivalUnsettled`) rather than returns silently.
    pub max_sweeps: usize,
}

impl Default for Iterations {
    fn default() -> Self {
        Self { tol: 1e-10, horizon: 1000, max_sweeps: 100_000 }
    }
}

/// Rows per parallel block of a sweep.
const BLOCK: usize = 1024;

impl Transitions {
    /// From (sparse row, fall mass) per node; each row's entries in column order, merged.
    pub fn from_rows(rows: impl IntoIterator<Item = (Vec<(usize, f64)>, f64)>) -> Self {
        let mut t = Transitions { row_start: vec![0], ..Default::default() };
        for (row, fall) in rows {
            for (k, v) in row {
                t.col.push(k);
                t.value.push(v);
            }
            t.row_start.push(t.col.len());
            t.fall.push(fall.clamp(0.0, 1.0));
        }
        t
    }
    pub fn nodes(&self) -> usize {
        self.fall.len()
    }
    pub fn row(&self, i: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        (self.row_start[i]..self.row_start[i + 1]).map(|e| (self.col[e], self.value[e]))
    }
    /// Q's transpose (its rows are Q's columns, in row order; falls not carried).
    fn transpose(&self) -> Transitions {
        let n = self.nodes();
        let mut count = vec![0usize; n + 1];
        for &k in &self.col {
            count[k + 1] += 1;
        }
        for k in 0..n {
            count[k + 1] += count[k];
        }
        let mut next = count.clone();
        let (mut col, mut value) = (vec![0; self.col.len()], vec![0.0; self.col.len()]);
        for i in 0..n {
            for (k, v) in self.row(i) {
                col[next[k]] = i;
                value[next[k]] = v;
                next[k] += 1;
            }
        }
        Transitions { row_start: count, col, value, fall: Vec::new() }
    }
    /// Q x, row-parallel (each row summed in column order).
    fn apply(&self, x: &[f64], runner: &impl Parallel) -> Vec<f64> {
        runner.map_blocks(self.row_start.len() - 1, BLOCK, |r| {
            r.map(|i| self.row(i).map(|(k, v)| v * x[k]).sum::<f64>()).collect()
        })
    }
    /// The survival curves, the quasi-stationary distribution, lambda_2 and the MFPT (module
    /// doc). `starts`: sparse rows of first strides from states off the mesh (their curves are
    /// kept; an empty list keeps none).
    pub fn absorption(
        &self,
        starts: &[Vec<(usize, f64)>],
        it: &Iterations,
        runner: &impl Parallel,
    ) -> Result<Absorption, MfptError> {
        let n = self.nodes();
        let qt = self.transpose();
        let mut s = vec![1.0; n];
        let mut sum = vec![0.0; n];
        let mut pi = vec![1.0 / n as f64; n];
        let mut survival: Vec<Vec<f64>> = starts.iter().map(|_| vec![1.0]).collect();
        let mut estimate = vec![f64::INFINITY; n];
        let mut settled = 0;
        for sweep in 1..=it.max_sweeps {
            // S_k joins the sum; the start curves take their next point P(T > k + 1) = row . S_k.
            for (i, v) in s.iter().enumerate() {
                sum[i] += v;
            }
            for (curve, row) in survival.iter_mut().zip(starts) {
                curve.push(row.iter().map(|&(k, w)| w * s[k]).sum());
            }
            s = self.apply(&s, runner);
            let next = qt.apply(&pi, runner);
            let total: f64 = next.iter().sum();
            let gap: f64 = if !(total.is_finite() && total > 0.0) {
                // Nothing survives a stride from the distribution: every node falls at once.
                1.0
            } else {
                pi = next;
                pi.iter_mut().for_each(|v| *v /= total);
                pi.iter().zip(&self.fall).map(|(p, f)| p * f).sum()
            };
            if gap <= 0.0 {
                return Err(MfptError::NeverFalls);
            }
            // m = sum_(n < k) S_n + S_k / (1 - lambda_2).
            let mut worst: f64 = 0.0;
            for i in 0..n {
                let e = sum[i] + s[i] / gap;
                worst = worst.max(((e - estimate[i]) / e).abs());
                estimate[i] = e;
            }
            settled = if worst <= it.tol { settled + 1 } else { 0 };
            if settled >= 3 && sweep >= it.horizon {
                let start_mfpt =
                    starts.iter().map(|row| 1.0 + row.iter().map(|&(k, w)| w * estimate[k]).sum::<f64>()).collect();
                return Ok(Absorption { mfpt: estimate, gap, qsd: pi, iterations: sweep, survival, start_mfpt });
            }
        }
        Err(MfptError::SurvivalUnsettled { sweeps: it.max_sweeps })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parallel::Serial;

    /// The median of a chain that falls with probability 1e-30 per stride is ln 2 / 1e-30
    /// strides: the tail does not round 1 - gap to 1.
    #[test]
    fn a_rare_fall_has_its_median_far_out() {
        let p = 1e-30;
        let t = Transitions::from_rows(vec![(vec![(0, 1.0 - p)], p)]);
        let r = t.absorption(&[vec![(0, 1.0)]], &Iterations { horizon: 10, ..Default::default() }, &Serial).unwrap();
        assert!((r.mfpt[0] * p - 1.0).abs() < 1e-12);
        let median = r.quantile(0, 0.5);
        assert!((median * p / std::f64::consts::LN_2 - 1.0).abs() < 1e-9, "{median}");
        let r18 = Transitions::from_rows(vec![(vec![(0, 1.0 - 1e-18)], 1e-18)]);
        let r18 =
            r18.absorption(&[vec![(0, 1.0)]], &Iterations { horizon: 10, ..Default::default() }, &Serial).unwrap();
        assert!((r18.survival_at(0, 1_000_000_000_000_000_000) - (-1.0f64).exp()).abs() < 1e-9);
    }

    /// A two-node chain in closed form: from node 0 stay with a, move with b; from node 1 stay
    /// with c; m = (I - Q)^-1 1, and lambda_2 = max(a, c).
    #[test]
    fn a_two_node_chain_matches_its_closed_form() {
        let (a, b, c) = (0.9, 0.05, 0.5);
        let t = Transitions::from_rows(vec![(vec![(0, a), (1, b)], 1.0 - a - b), (vec![(1, c)], 1.0 - c)]);
        let r = t.absorption(&[vec![(0, 1.0)]], &Iterations { horizon: 50, ..Default::default() }, &Serial).unwrap();
        let m1 = 1.0 / (1.0 - c);
        let m0 = (1.0 + b * m1) / (1.0 - a);
        assert!((r.mfpt[0] / m0 - 1.0).abs() < 1e-9, "{} vs {m0}", r.mfpt[0]);
        assert!((r.mfpt[1] / m1 - 1.0).abs() < 1e-9);
        assert!((r.gap / (1.0 - a) - 1.0).abs() < 1e-9, "{}", r.gap);
        assert!((r.start_mfpt[0] - (1.0 + m0)).abs() < 1e-8 * m0);
        // P(T > n) from node 0 after its first stride: a^n + b (a^n - c^n) / (a - c).
        let exact = |n: i32| a.powi(n) + b * (a.powi(n) - c.powi(n)) / (a - c);
        // On the computed curve to rounding; on its geometric tail the gap's 1e-10 compounds.
        for (n, tol) in [(1usize, 1e-12), (5, 1e-12), (40, 1e-12), (3000, 1e-6)] {
            assert!(r.survival[0].len() > 50 && r.survival[0].len() < 3000, "{}", r.survival[0].len());
            let got = r.survival_at(0, n);
            assert!((got / exact(n as i32 - 1) - 1.0).abs() < tol, "n {n}: {got} vs {}", exact(n as i32 - 1));
        }
    }
}

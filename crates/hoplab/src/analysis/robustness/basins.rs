//! Basins of attraction of a periodic gait under its fixed control (paper 2, Remark 3: "the
//! domain of attraction ... requires mainly large amount of simulations ... beyond the scope of
//! present work"): the apex states of a grid from which the flat-ground runs with the gait's
//! control come to within a tolerance of the gait's apex within N strides, and the basin's share
//! of the grid.
//!
//! States: an (z_a, ydot_a) grid for the dissipative models (TD-SLIP, MD-SLIP); for the
//! conservative SLIP, whose energy every stride keeps, the apex states of the gait's own energy
//! over vibly's normalised height s = z / E (a grid in (z, ydot) would meet that energy level
//! nowhere). Convergence: ||w_k - w*|| < `tolerance` (Euclidean in (z_a, ydot_a), Table 6's
//! measure) at some stride k <= N after which the run is deep inside it (below 1e-2 of the
//! tolerance, where a strictly stable gait's linearisation keeps it), or at stride N.

use super::return_maps::normalised_height;
use crate::ground::Flat;
use crate::hybrid::lanes::{block_on, Batch, Engine};
use crate::hybrid::Settings;
use crate::models::apex_map::Target;
use crate::models::apex_map::{stride_on, Apex};
use crate::models::slip::SlipFamily;
use crate::models::{Control, Model, WarmStart};
use crate::models::{Stance, StanceEngine};
use crate::params::{positive, ParamError};

/// How a basin is measured.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BasinRule {
    /// N: strides run from every state.
    pub strides: usize,
    /// Distance from the gait's apex that counts as arrived (Table 6's 1e-4 by default).
    pub tolerance: f64,
}

impl Default for BasinRule {
    fn default() -> Self {
        Self { strides: 100, tolerance: crate::analysis::terrain::rough_terrain::RETURN_TOLERANCE }
    }
}

impl BasinRule {
    pub fn validate(&self) -> Result<(), ParamError> {
        if self.strides == 0 || self.strides > 1_000_000 {
            return Err(ParamError::new("strides", self.strides as f64, "must be between 1 and 1e6"));
        }
        positive("tolerance", self.tolerance)?;
        Ok(())
    }
}

/// The initial states of a basin study.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub enum BasinStates {
    /// (z_a, ydot_a) on an nz x nvy grid over [z_min, z_max] x [vy_min, vy_max].
    Apex { z: Vec<f64>, vy: Vec<f64> },
    /// The conservative SLIP: normalised heights s at the gait's energy.
    Energy { s: Vec<f64> },
}

impl BasinStates {
    pub fn len(&self) -> usize {
        match self {
            BasinStates::Apex { z, vy } => z.len() * vy.len(),
            BasinStates::Energy { s } => s.len(),
        }
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// State `i` as an apex, for a gait with apex `gait` (the energy level of `Energy`).
    pub fn apex(&self, i: usize, gait: Target) -> (f64, f64) {
        match self {
            BasinStates::Apex { z, vy } => (z[i / vy.len()], vy[i % vy.len()]),
            BasinStates::Energy { s } => {
                let e = gait.z + 0.5 * gait.vy * gait.vy;
                (e * s[i], (2.0 * e * (1.0 - s[i])).max(0.0).sqrt())
            }
        }
    }
}

/// Evenly spaced values from `a` to `b` (n >= 2), or `a` alone.
pub fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![a];
    }
    (0..n).map(|i| a + (b - a) * i as f64 / (n - 1) as f64).collect()
}

/// Where one run from a state ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Arrival {
    /// Came to the gait's apex.
    Converged,
    /// Ran N strides and ended on another periodic gait (||w_N - w_(N-1)|| < tolerance: a
    /// neighbouring member of a gait family, or another gait).
    Settled,
    /// Ran N strides elsewhere (a slow approach, wandering).
    Elsewhere,
    /// Fell (or started infeasibly: the foot below the ground at the apex).
    Fell,
}

/// A run of up to `rule.strides` strides from (z, vy) with `control`: where it ended, and after
/// how many strides.
#[allow(clippy::too_many_arguments)]
pub fn arrival(
    model: &Model,
    gait: Target,
    control: &Control,
    strictly_stable: bool,
    z: f64,
    vy: f64,
    rule: &BasinRule,
    settings: &Settings,
) -> (Arrival, usize) {
    block_on(arrival_on(Engine::Scalar, model, gait, control, strictly_stable, z, vy, rule, settings))
}

/// [`arrival`] with its stances on `engine`.
#[allow(clippy::too_many_arguments)]
pub async fn arrival_on(
    engine: StanceEngine<'_>,
    model: &Model,
    gait: Target,
    control: &Control,
    strictly_stable: bool,
    z: f64,
    vy: f64,
    rule: &BasinRule,
    settings: &Settings,
) -> (Arrival, usize) {
    if z.is_nan() || z <= 0.0 || z < control.theta_td.cos() {
        return (Arrival::Fell, 0);
    }
    let dist = |a: &Apex| (a.z - gait.z).hypot(a.vy - gait.vy);
    let mut apex = Apex { t: 0.0, y: 0.0, z, vy };
    let mut previous = apex;
    let mut warm = WarmStart::default();
    for k in 0..rule.strides {
        if strictly_stable && dist(&apex) < 1e-2 * rule.tolerance {
            return (Arrival::Converged, k);
        }
        match stride_on(engine, model, &Flat, apex, control, settings, &mut warm).await.next {
            Ok(a) if a.vy > 0.0 => (previous, apex) = (apex, a),
            _ => return (Arrival::Fell, k),
        }
    }
    let end = if dist(&apex) < rule.tolerance {
        Arrival::Converged
    } else if (apex.z - previous.z).hypot(apex.vy - previous.vy) < rule.tolerance {
        Arrival::Settled
    } else {
        Arrival::Elsewhere
    };
    (end, rule.strides)
}

/// The basin of one gait over `states`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Basin {
    pub arrivals: Vec<Arrival>,
    /// Strides run from each state.
    pub strides: Vec<usize>,
    /// Share of the states that converged.
    pub share: f64,
    /// Share that ended on a periodic gait, this one or another (converged or settled).
    pub settled_share: f64,
    /// Share that fell.
    pub fell_share: f64,
}

/// The basin of the gait with apex `gait` and `control` (its largest eigenvalue magnitude
/// `max_eigenvalue` decides whether early arrival is allowed: only strictly stable gaits).
pub fn basin(
    model: &Model,
    gait: Target,
    control: &Control,
    max_eigenvalue: f64,
    states: &BasinStates,
    rule: &BasinRule,
    settings: &Settings,
) -> Basin {
    let strictly_stable = max_eigenvalue < 1.0 - 1e-6;
    // Every state's run in a lane of one batch (`hybrid::lanes`).
    let batch = Batch::with_mode(SlipFamily::of(model.leg()), model.lane_mode());
    let (runs, _) = batch.run(states.len(), |i, engine| {
        let (z, vy) = states.apex(i, gait);
        arrival_on(engine, model, gait, control, strictly_stable, z, vy, rule, settings)
    });
    let (arrivals, strides): (Vec<Arrival>, Vec<usize>) = runs.into_iter().unzip();
    let n = arrivals.len().max(1) as f64;
    let share = arrivals.iter().filter(|a| **a == Arrival::Converged).count() as f64 / n;
    let fell_share = arrivals.iter().filter(|a| **a == Arrival::Fell).count() as f64 / n;
    let settled_share = share + arrivals.iter().filter(|a| **a == Arrival::Settled).count() as f64 / n;
    Basin { arrivals, strides, share, settled_share, fell_share }
}

/// The normalised height of a gait's own apex (where a conservative SLIP basin is centred).
pub fn gait_s(gait: Target) -> f64 {
    normalised_height(gait.z, gait.vy)
}

/// Ranks with ties given their mean rank (1-based).
pub fn midranks(x: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..x.len()).collect();
    idx.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let mut r = vec![0.0; x.len()];
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && x[idx[j + 1]] == x[idx[i]] {
            j += 1;
        }
        let mean = (i + j) as f64 / 2.0 + 1.0;
        for &k in &idx[i..=j] {
            r[k] = mean;
        }
        i = j + 1;
    }
    r
}

/// Spearman's rank correlation with its 95 % interval.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RankCorrelation {
    pub rho: f64,
    pub n: usize,
    /// 95 % interval by Fisher's z with Fieller, Hartley & Pearson's variance 1.06 / (n - 3).
    pub low: f64,
    pub high: f64,
}

/// Spearman's rho of `x` and `y` (Pearson's on midranks, so ties and 0/1 outcomes are handled);
/// NaN when either is constant or n < 4.
pub fn spearman(x: &[f64], y: &[f64]) -> RankCorrelation {
    let n = x.len().min(y.len());
    let (rx, ry) = (midranks(&x[..n]), midranks(&y[..n]));
    let mean = (n as f64 + 1.0) / 2.0;
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let (a, b) = (rx[i] - mean, ry[i] - mean);
        sxy += a * b;
        sxx += a * a;
        syy += b * b;
    }
    let rho = if sxx > 0.0 && syy > 0.0 && n >= 4 { sxy / (sxx * syy).sqrt() } else { f64::NAN };
    let se = (1.06 / (n as f64 - 3.0)).sqrt();
    let z = rho.clamp(-0.999_999_999, 0.999_999_999).atanh();
    RankCorrelation { rho, n, low: (z - 1.96 * se).tanh(), high: (z + 1.96 * se).tanh() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::gaits::fixed_point::{fixed_points, Options, Unknowns};
    use crate::models::ModelKind;

    #[test]
    fn spearman_matches_hand_values() {
        // Perfect monotone, reversed, and a worked example with ties.
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert!((spearman(&x, &[2.0, 4.0, 8.0, 16.0, 32.0]).rho - 1.0).abs() < 1e-15);
        assert!((spearman(&x, &[5.0, 4.0, 3.0, 2.0, 1.0]).rho + 1.0).abs() < 1e-15);
        // Ties by hand: y's midranks are (4.5, 1.5, 1.5, 4.5, 4.5, 4.5), so rho = 6 / sqrt(17.5 * 12).
        let r = spearman(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0], &[1.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
        assert!((r.rho - 6.0 / 210f64.sqrt()).abs() < 1e-14, "{}", r.rho);
        assert!(r.low < r.rho && r.rho < r.high);
        assert!(spearman(&x, &[1.0; 5]).rho.is_nan());
    }

    /// The conservative SLIP's stable gait at (1.02, 2.3): nearby apex states of its energy
    /// converge (self-stability within an energy level), the gait's own state at once; states
    /// with the foot below the ground fall.
    #[test]
    fn slip_basin_holds_its_neighbourhood() {
        let model = Model::new(ModelKind::Slip, 36.0, 0.0).unwrap();
        let target = Target { z: 1.02, vy: 2.3 };
        let o = Options::default();
        let gaits = fixed_points(&model, target, Unknowns::Theta, &o).unwrap();
        let g = gaits.iter().find(|g| g.stability.stable).expect("a stable gait");
        let s0 = gait_s(target);
        let states = BasinStates::Energy { s: vec![s0 - 0.02, s0, s0 + 0.02, 0.05] };
        let rule = BasinRule { strides: 400, tolerance: 1e-4 };
        let b = basin(&model, target, &g.control, g.stability.max_abs, &states, &rule, &o.settings);
        assert_eq!(b.arrivals[..3], [Arrival::Converged; 3], "{:?}", b);
        assert_eq!(b.arrivals[3], Arrival::Fell);
        assert_eq!(b.strides[1], 0);
    }
}

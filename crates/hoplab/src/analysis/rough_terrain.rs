//! Open-loop robustness on rough terrain (paper 2, Sect. 5.1, Tables 4-6): a model starts at the
//! apex of one of its flat-ground periodic gaits, with that gait's control held fixed, runs up to
//! `steps` strides on a terrain (Table 4: did it finish?), then up to `flat_steps` more on flat
//! ground (Table 5), and its final apex is compared with the initial one (Table 6:
//! ||w_i - w_f|| < 1e-4).

use super::apex_map::{stride_warm, Apex};
use super::fixed_point::{preferred_gait, FixedPoint, FixedPointError, Options, Target, Unknowns};
use super::stability_map::Grid;
use crate::ground::{Flat, Terrain};
use crate::hybrid::Settings;
use crate::models::{Control, Model, WarmStart};

/// Paper 2, Sect. 5.1: 100 z_a in [1.01, 2] x 100 ydot_a in [0.032, 3.2].
pub fn paper_grid(nz: usize, nvy: usize) -> Grid {
    Grid { z_min: 1.01, z_max: 2.0, nz, vy_min: 0.032, vy_max: 3.2, nvy }
}

/// Table 6's closeness threshold on ||w_i - w_f||.
pub const RETURN_TOLERANCE: f64 = 1e-4;

/// How a run of up to `n` strides with a fixed control ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Run {
    /// Strides completed (an apex reached).
    pub steps: usize,
    /// The fall that ended it early, if any.
    pub fall: Option<&'static str>,
    /// The last apex reached, and the one before it (equal to `last` after fewer than 2 strides).
    pub last: Apex,
    pub previous: Apex,
}

impl Run {
    /// ||w_n - w_(n-1)||: how far the run is from a periodic gait at its end.
    pub fn last_step(&self) -> f64 {
        (self.last.z - self.previous.z).hypot(self.last.vy - self.previous.vy)
    }
}

/// Up to `n` strides on `terrain` from `start` with a fixed control, without storing them.
pub fn run_fixed<T: Terrain>(
    model: &Model,
    terrain: &T,
    start: Apex,
    control: &Control,
    n: usize,
    settings: &Settings,
) -> Run {
    let mut warm = WarmStart::default();
    let (mut apex, mut previous) = (start, start);
    for i in 0..n {
        match stride_warm(model, terrain, apex, control, settings, &mut warm).next {
            Ok(a) => (previous, apex) = (apex, a),
            Err(f) => return Run { steps: i, fall: Some(f.code()), last: apex, previous },
        }
    }
    Run { steps: n, fall: None, last: apex, previous }
}

/// One initial condition on one terrain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OpenLoop {
    pub rough: Run,
    /// The flat-ground continuation; `None` when the rough part fell.
    pub flat: Option<Run>,
    /// ||w_i - w_f|| (Euclidean, in (z_a, ydot_a)) after both parts; `None` after a fall.
    pub distance: Option<f64>,
}

impl OpenLoop {
    /// Table 4: failed to finish the rough part.
    pub fn failed_rough(&self) -> bool {
        self.rough.fall.is_some()
    }
    /// Table 5: failed the rough part or the flat continuation.
    pub fn failed_after_flat(&self) -> bool {
        self.failed_rough() || self.flat.is_none_or(|f| f.fall.is_some())
    }
    /// Table 6 as its text defines it: returned to the initial apex.
    pub fn returned(&self) -> bool {
        self.distance.is_some_and(|d| d < RETURN_TOLERANCE)
    }
    /// Table 6 as its title reads ("accepted as fixed point periodic gaits"): the last two apexes
    /// of the flat continuation agree to the same threshold.
    pub fn periodic(&self) -> bool {
        self.flat.is_some_and(|f| f.fall.is_none() && f.last_step() < RETURN_TOLERANCE)
    }
}

/// Runs `steps` strides on `terrain`, then `flat_steps` on flat ground, from the apex `target`.
pub fn open_loop<T: Terrain>(
    model: &Model,
    terrain: &T,
    target: Target,
    control: &Control,
    steps: usize,
    flat_steps: usize,
    settings: &Settings,
) -> OpenLoop {
    let start = Apex { t: 0.0, y: 0.0, z: target.z, vy: target.vy };
    let rough = run_fixed(model, terrain, start, control, steps, settings);
    if rough.fall.is_some() {
        return OpenLoop { rough, flat: None, distance: None };
    }
    let flat = run_fixed(model, &Flat, rough.last, control, flat_steps, settings);
    let distance = flat.fall.is_none().then(|| (flat.last.z - target.z).hypot(flat.last.vy - target.vy));
    OpenLoop { rough, flat: Some(flat), distance }
}

/// The flat-ground gait whose control a sweep cell holds: the model's natural unknowns
/// (`Unknowns::natural`), the preferred gait among several (`preferred_gait`). An error when the
/// cell has none: the paper counts it as a failure.
pub fn gait_for(model: &Model, target: Target, options: &Options) -> Result<FixedPoint, FixedPointError> {
    let unknowns = Unknowns::natural(model)?;
    preferred_gait(model, target, unknowns, options).0
}

/// Paper 2, Tables 4-6 (percent; rows terrains 1-7, columns SLIP, TD-SLIP, MD-SLIP).
pub const PAPER_TABLE_4: [[f64; 3]; 7] = [
    [77.67, 35.29, 2.74],
    [83.35, 64.40, 21.20],
    [90.58, 71.20, 37.50],
    [90.99, 56.67, 20.50],
    [95.81, 68.37, 36.21],
    [65.44, 40.15, 10.95],
    [77.24, 48.19, 20.03],
];
pub const PAPER_TABLE_5: [[f64; 3]; 7] = [
    [78.38, 35.37, 2.79],
    [85.96, 64.54, 21.26],
    [91.70, 71.28, 37.58],
    [90.99, 56.67, 20.50],
    [95.81, 68.41, 36.21],
    [70.78, 41.76, 15.84],
    [82.69, 50.11, 26.00],
];
pub const PAPER_TABLE_6: [[f64; 3]; 7] = [
    [22.08, 17.80, 95.18],
    [14.52, 16.69, 78.74],
    [8.86, 15.16, 62.42],
    [9.07, 17.16, 79.50],
    [4.20, 16.21, 63.79],
    [15.85, 17.09, 84.16],
    [10.21, 16.16, 74.00],
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ground::Profile;
    use crate::models::ModelKind;

    fn md() -> Model {
        Model::new(ModelKind::MdSlip, 36.0, 0.96).unwrap()
    }

    #[test]
    fn a_stable_gait_on_flat_ground_stays_at_its_apex() {
        let s = Settings::with_tolerance(1e-10, 1e-10);
        let target = Target { z: 1.3, vy: 1.5 };
        let gait = gait_for(&md(), target, &Options { settings: s, ..Options::default() }).unwrap();
        assert!(gait.stability.stable);
        let r = open_loop(&md(), &Flat, target, &gait.control, 200, 200, &s);
        assert!(!r.failed_after_flat() && r.returned());
        assert!(r.distance.unwrap() < 1e-8, "{:?}", r.distance);
    }

    /// The symmetric MD-SLIP gaits form a family (a unit eigenvalue, paper 2 Sect. 4.1): after
    /// the terrain's perturbation, flat ground settles the hopper on a periodic gait of the
    /// family, near but not at the initial apex.
    #[test]
    fn rough_ground_perturbs_and_flat_ground_settles_a_stable_gait() {
        let s = Settings::with_tolerance(1e-10, 1e-10);
        let target = Target { z: 1.3, vy: 1.5 };
        let gait = gait_for(&md(), target, &Options { settings: s, ..Options::default() }).unwrap();
        let terrain = Profile::paper(2).unwrap();
        let rough = run_fixed(&md(), &terrain, Apex::new(target.z, target.vy).unwrap(), &gait.control, 100, &s);
        assert!(rough.fall.is_none());
        let off = (rough.last.z - target.z).hypot(rough.last.vy - target.vy);
        assert!(off > 1e-3, "terrain 2 should perturb the apex, off by {off}");
        let r = open_loop(&md(), &terrain, target, &gait.control, 100, 300, &s);
        assert!(!r.failed_after_flat());
        let last = r.flat.unwrap().last;
        let again = run_fixed(&md(), &Flat, last, &gait.control, 1, &s).last;
        assert!((again.z - last.z).abs() < 1e-8 && (again.vy - last.vy).abs() < 1e-8, "{last:?} -> {again:?}");
    }

    #[test]
    fn an_unstable_slip_gait_falls_on_flat_ground() {
        let slip = Model::new(ModelKind::Slip, 36.0, 0.0).unwrap();
        let s = Settings::with_tolerance(1e-10, 1e-10);
        let target = Target { z: 1.3, vy: 1.5 };
        let gait = gait_for(&slip, target, &Options { settings: s, ..Options::default() }).unwrap();
        assert!(!gait.stability.stable);
        let r = open_loop(&slip, &Flat, target, &gait.control, 1000, 1000, &s);
        assert!(r.failed_rough() && r.rough.steps < 1000, "{r:?}");
    }
}

//! Open-loop robustness on rough terrain (paper 2, Sect. 5.1, Tables 4-6): a model starts at the
//! apex of one of its flat-ground periodic gaits, with that gait's control held fixed, runs up to
//! `steps` strides on a terrain (Table 4: did it finish?), then up to `flat_steps` more on flat
//! ground (Table 5), and its final apex is compared with the initial one (Table 6:
//! ||w_i - w_f|| < 1e-4).

use super::{Failure, Height};
use crate::analysis::gaits::fixed_point::{
    assess, preferred_gait, FixedPoint, FixedPointError, MdGait, Options, Unknowns,
};
use crate::analysis::gaits::gait_optimization::optimal_gait;
use crate::analysis::gaits::stability_map::Grid;
use crate::ground::{Flat, Terrain};
use crate::hybrid::lanes::{block_on, Engine};
use crate::hybrid::Settings;
use crate::models::apex_map::Target;
use crate::models::apex_map::{stride_on, Apex};
use crate::models::{Control, FallCode, Model, ModelKind, StanceEngine, WarmStart};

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
    pub fall: Option<FallCode>,
    /// The last apex reached, and the one before it (equal to `last` after fewer than 2 strides).
    pub last: Apex,
    pub previous: Apex,
    /// Strides after which the state repeated bit for bit (flat ground): the rest were not run.
    pub cycle_from: Option<usize>,
    /// The lowest apex height reached (the start included), from the datum or, under the
    /// rest-length rule from the ground below (`Height::Ground`), above the terrain there.
    pub min_z: f64,
}

impl Run {
    /// ||w_n - w_(n-1)||: how far the run is from a periodic gait at its end.
    pub fn last_step(&self) -> f64 {
        (self.last.z - self.previous.z).hypot(self.last.vy - self.previous.vy)
    }
}

/// Up to `n` strides on `terrain` from `start` with a fixed control, without storing them.
///
/// On ground of constant height a stride is a function of (z_a, ydot_a) and the warm start
/// alone, so once that state repeats bit for bit after p <= `CYCLE` strides, every later stride
/// repeats the cycle: the run ends there with the apex the remaining strides would reach, the same
/// bits (the cycle's t and y advanced by whole cycles, to rounding). Stable gaits settle on such a
/// cycle within a few hundred strides, so most flat-ground strides of a sweep are never run.
pub fn run_fixed<T: Terrain>(
    model: &Model,
    terrain: &T,
    start: Apex,
    control: &Control,
    n: usize,
    settings: &Settings,
) -> Run {
    block_on(run_fixed_on(Engine::Scalar, model, terrain, start, control, n, settings))
}

/// [`run_fixed`] with its stances on `engine`.
pub async fn run_fixed_on<T: Terrain>(
    engine: StanceEngine<'_>,
    model: &Model,
    terrain: &T,
    start: Apex,
    control: &Control,
    n: usize,
    settings: &Settings,
) -> Run {
    run_fixed_with(engine, model, terrain, start, control, n, settings, repeats(terrain), Height::Datum).await
}

/// Flat ground: a state that repeats bit for bit repeats forever, so a run may stop at its cycle.
fn repeats<T: Terrain>(terrain: &T) -> bool {
    terrain.bounds().max_slope == 0.0
}

#[allow(clippy::too_many_arguments)]
async fn run_fixed_with<T: Terrain>(
    engine: StanceEngine<'_>,
    model: &Model,
    terrain: &T,
    start: Apex,
    control: &Control,
    n: usize,
    settings: &Settings,
    flat: bool,
    rest: Height,
) -> Run {
    let mut warm = WarmStart::default();
    let (mut apex, mut previous) = (start, start);
    let mut seen = Cycles::default();
    let mut min_z = rest.above(terrain, start.y, start.z);
    for i in 0..n {
        if flat {
            if let Some(run) = seen.record(i, apex, &warm, n) {
                return Run { min_z, ..run };
            }
        }
        match stride_on(engine, model, terrain, apex, control, settings, &mut warm).await.next {
            Ok(a) => {
                (previous, apex) = (apex, a);
                min_z = min_z.min(rest.above(terrain, a.y, a.z));
            }
            Err(f) => return Run { steps: i, fall: Some(f.code()), last: apex, previous, cycle_from: None, min_z },
        }
    }
    Run { steps: n, fall: None, last: apex, previous, cycle_from: None, min_z }
}

/// Longest cycle `run_fixed` detects (strides).
const CYCLE: usize = 15;

/// The last CYCLE + 1 states of a run on flat ground (a fixed ring: no allocation).
#[derive(Default)]
struct Cycles {
    states: [Option<(Apex, [u64; 13])>; CYCLE + 1],
}

impl Cycles {
    /// Records the state after `i` strides; if it equals the one p strides earlier, the run of
    /// `n` strides is decided: its end.
    fn record(&mut self, i: usize, apex: Apex, warm: &WarmStart, n: usize) -> Option<Run> {
        let mut key = [apex.z.to_bits(), apex.vy.to_bits(), 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0];
        key[2..].copy_from_slice(&warm.key());
        let slot = |s: usize| s % (CYCLE + 1);
        let found = (1..=CYCLE.min(i)).find(|&p| self.states[slot(i - p)].is_some_and(|(_, k)| k == key));
        self.states[slot(i)] = Some((apex, key));
        let p = found?;
        let first = i - p; // states first..i-1 repeat for ever
        let at = |m: usize| {
            // The state after m >= first strides: the cycle's, advanced by whole cycles.
            let j = first + (m - first) % p;
            let (a, _) = self.states[slot(j)].expect("in the ring");
            let (cycles, (base, _)) = (((m - j) / p) as f64, self.states[slot(first)].expect("in the ring"));
            let (dt, dy) = (apex.t - base.t, apex.y - base.y);
            Apex { t: a.t + cycles * dt, y: a.y + cycles * dy, ..a }
        };
        Some(Run { steps: n, fall: None, last: at(n), previous: at(n - 1), cycle_from: Some(i), min_z: f64::NAN })
    }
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
    block_on(open_loop_on(Engine::Scalar, model, terrain, target, control, steps, flat_steps, settings, Height::Datum))
}

/// [`open_loop`] with its stances on `engine`, the rough part's lowest apex measured from `rest`.
#[allow(clippy::too_many_arguments)]
pub async fn open_loop_on<T: Terrain>(
    engine: StanceEngine<'_>,
    model: &Model,
    terrain: &T,
    target: Target,
    control: &Control,
    steps: usize,
    flat_steps: usize,
    settings: &Settings,
    rest: Height,
) -> OpenLoop {
    let start = Apex { t: 0.0, y: 0.0, z: target.z, vy: target.vy };
    let rough = run_fixed_with(engine, model, terrain, start, control, steps, settings, repeats(terrain), rest).await;
    if rough.fall.is_some() {
        return OpenLoop { rough, flat: None, distance: None };
    }
    let flat = run_fixed_on(engine, model, &Flat, rough.last, control, flat_steps, settings).await;
    let distance = flat.fall.is_none().then(|| (flat.last.z - target.z).hypot(flat.last.vy - target.vy));
    OpenLoop { rough, flat: Some(flat), distance }
}

/// The flat-ground gait whose control a sweep cell holds: the model's natural unknowns
/// (`Unknowns::natural`), the preferred gait among several (`preferred_gait`); for MD-SLIP with
/// `options.md_gait = Optimal`, eq. 43's gait (`gait_optimization::optimal_gait`, the symmetric
/// gait where the family has no stable member); for TD-SLIP with `options.td_precision > 0`, the
/// gait's control rounded to that precision. An error when the cell has none: the paper counts
/// it as a failure.
pub fn gait_for(model: &Model, target: Target, options: &Options) -> Result<FixedPoint, FixedPointError> {
    let unknowns = Unknowns::natural(model)?;
    if unknowns == Unknowns::MdSymmetric && options.md_gait == MdGait::Optimal {
        let optimum = optimal_gait(model, target, OPTIMAL_GAIT_STEP, options);
        if let Some(fp) = optimum.and_then(|g| assess(model, &target, g.control, false, options).ok()) {
            if fp.residual <= options.accept {
                return Ok(fp);
            }
        }
    }
    let gait = preferred_gait(model, target, unknowns, options).0;
    match gait {
        Ok(mut fp) if unknowns == Unknowns::ThetaAlpha && options.td_precision > 0.0 => {
            let p = options.td_precision;
            fp.control.theta_td = (fp.control.theta_td / p).round() * p;
            fp.control.alpha = (fp.control.alpha / p).round() * p;
            Ok(fp) // the gait's stability is the solved one's; its start is now off by the rounding
        }
        other => other,
    }
}

/// The touchdown-angle step of the march to the largest stable MD-SLIP gait behind eq. 43's
/// optimum (`hoplab optimize-gait`'s default).
pub const OPTIMAL_GAIT_STEP: f64 = 0.01;

/// One initial condition of one model on one terrain.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RoughRow {
    pub model: ModelKind,
    pub terrain: usize,
    pub iz: usize,
    pub ivy: usize,
    pub z: f64,
    pub vy: f64,
    /// Whether the cell has a flat-ground periodic gait (else it counts as failed).
    pub gait: bool,
    pub stable: Option<bool>,
    pub max_eigenvalue: Option<f64>,
    pub theta_td: Option<f64>,
    pub alpha: Option<f64>,
    pub c0: Option<f64>,
    pub c1: Option<f64>,
    pub steps_rough: usize,
    pub fall_rough: Option<Failure>,
    pub steps_flat: Option<usize>,
    pub fall_flat: Option<Failure>,
    pub z_final: Option<f64>,
    pub vy_final: Option<f64>,
    pub distance: Option<f64>,
    /// ||w_2000 - w_1999||: distance from a periodic gait at the end of the flat continuation.
    pub last_step: Option<f64>,
    /// The plain run reached an apex below the leg's rest length (z_a < 1, where the leg cannot
    /// swing through), on the terrain / on the flat continuation.
    pub below_rest: Option<bool>,
    pub below_rest_flat: Option<bool>,
    /// Of the four runs from the gait's apex perturbed by +-eps in z_a and in ydot_a: how many
    /// fell on the terrain, fell or went below rest length there, did so on the terrain or the
    /// flat continuation, returned to the initial apex, ended periodic. `None` without
    /// perturbed runs (no gait, eps = 0, or the plain run fell: every reading is then a failure).
    pub perturbed_falls: Option<u8>,
    pub perturbed_low: Option<u8>,
    pub perturbed_low_after_flat: Option<u8>,
    pub perturbed_returned: Option<u8>,
    pub perturbed_periodic: Option<u8>,
}

impl RoughRow {
    /// A cell's row before its runs: no gait, failed (`Failure::NoGait`), nothing measured.
    pub fn failed(model: ModelKind, terrain: usize, iz: usize, ivy: usize, target: Target) -> Self {
        RoughRow {
            model,
            terrain,
            iz,
            ivy,
            z: target.z,
            vy: target.vy,
            gait: false,
            stable: None,
            max_eigenvalue: None,
            theta_td: None,
            alpha: None,
            c0: None,
            c1: None,
            steps_rough: 0,
            fall_rough: Some(Failure::NoGait),
            steps_flat: None,
            fall_flat: None,
            z_final: None,
            vy_final: None,
            distance: None,
            last_step: None,
            below_rest: None,
            below_rest_flat: None,
            perturbed_falls: None,
            perturbed_low: None,
            perturbed_low_after_flat: None,
            perturbed_returned: None,
            perturbed_periodic: None,
        }
    }
    pub fn failed_rough(&self) -> bool {
        self.fall_rough.is_some()
    }
    pub fn failed_after_flat(&self) -> bool {
        self.failed_rough() || self.fall_flat.is_some() || self.steps_flat.is_none()
    }
    pub fn returned(&self) -> bool {
        self.distance.is_some_and(|d| d < RETURN_TOLERANCE)
    }
    pub fn periodic(&self) -> bool {
        self.last_step.is_some_and(|d| d < RETURN_TOLERANCE)
    }
    /// Table 4, reading "below rest length is a fall": the plain run fell or its apex went below 1.
    pub fn failed_below_rest(&self) -> bool {
        self.failed_rough() || self.below_rest == Some(true)
    }
    /// Table 4, reading "perturbed": the plain run or one of the four perturbed runs fell.
    pub fn failed_perturbed(&self) -> bool {
        self.failed_rough() || self.perturbed_falls.is_some_and(|n| n > 0)
    }
    /// Table 4, hoplab's reading (docs/paper-deviations.md): the plain run or a perturbed one fell,
    /// or went below rest length. It does not depend on rounding.
    pub fn failed_robust(&self) -> bool {
        self.failed_below_rest() || self.perturbed_low.is_some_and(|n| n > 0)
    }
    /// Table 5 under the same reading, the flat continuation included.
    pub fn failed_after_flat_robust(&self) -> bool {
        self.failed_robust()
            || self.failed_after_flat()
            || self.below_rest_flat == Some(true)
            || self.perturbed_low_after_flat.is_some_and(|n| n > 0)
    }
    /// Table 6 under the same reading: every run (plain and perturbed) returned / ended periodic.
    pub fn returned_robust(&self) -> bool {
        !self.failed_after_flat_robust() && self.returned() && self.perturbed_returned.is_none_or(|n| n == 4)
    }
    pub fn periodic_robust(&self) -> bool {
        !self.failed_after_flat_robust() && self.periodic() && self.perturbed_periodic.is_none_or(|n| n == 4)
    }
}

/// What each cell of a sweep runs: strides on the terrain, on flat ground after it, and the
/// perturbation of the runs that make the robust verdict (0: none) and where they run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OpenLoopSpec {
    pub steps: usize,
    pub flat_steps: usize,
    pub perturb: f64,
    pub perturb_on: PerturbOn,
    /// Where the rest-length rule measures an apex from: the datum (z_a < 1, the default) or the
    /// ground below it (z_a - h(y_a) < 1).
    pub rest_from: Height,
}

/// On which terrains the robust verdict runs its four perturbed runs (docs/paper-deviations.md,
/// "The robust reading without waste").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PerturbOn {
    /// Only where the plain run starts on a fixed point of the map it runs: flat ground (terrain
    /// 1). On rough ground the first touchdown already moves the state by the terrain, so the
    /// plain run's fate on the terrain does not hang on rounding there (the default).
    #[default]
    Flat,
    /// Flat ground, and every terrain for a gait of a neutral family (a trivial eigenvalue 1:
    /// the conservative SLIP, the symmetric MD-SLIP). Such a run drifts along its family by
    /// whatever perturbs it, so its fate on the flat continuation (Tables 5-6) hangs on the
    /// perturbation; those models' rows are `All`'s, TD-SLIP's `Flat`'s, at about 60 % of
    /// `All`'s work (docs/paper-deviations.md).
    Family,
    /// On every terrain (the reading before issue 24, about 3x `Flat`'s work).
    All,
}

impl PerturbOn {
    /// Whether the perturbed runs run for gait `g` on `terrain`.
    fn runs<T: Terrain>(self, terrain: &T, g: &FixedPoint) -> bool {
        let on_fixed_point = repeats(terrain);
        match self {
            PerturbOn::Flat => on_fixed_point,
            PerturbOn::Family => on_fixed_point || g.stability.trivial.is_some(),
            PerturbOn::All => true,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            PerturbOn::Flat => "flat",
            PerturbOn::Family => "family",
            PerturbOn::All => "all",
        }
    }
}

impl std::str::FromStr for PerturbOn {
    type Err = crate::params::ParamError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "flat" => Ok(PerturbOn::Flat),
            "family" => Ok(PerturbOn::Family),
            "all" => Ok(PerturbOn::All),
            other => Err(crate::params::ParamError::choice(
                "perturb_on",
                format!("{other:?} is not one of flat, family, all (where the robust verdict runs its perturbed runs)"),
            )),
        }
    }
}

/// Leg rest length (non-dimensional): an apex below it cannot swing the leg through.
const REST_LENGTH: f64 = 1.0;

/// One cell of a sweep's grid: its indices and apex.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    pub iz: usize,
    pub ivy: usize,
    pub target: Target,
}

/// One initial condition of a sweep (Tables 4-6): the cell's flat-ground gait, then its open-loop
/// run on every terrain, one row each (a cell without a gait fails on every terrain).
pub fn sweep_cell<T: Terrain>(
    kind: ModelKind,
    model: &Model,
    cell: Cell,
    terrains: &[(usize, T)],
    options: &Options,
    spec: &OpenLoopSpec,
) -> Vec<RoughRow> {
    block_on(sweep_cell_on(Engine::Scalar, kind, model, cell, terrains, options, spec))
}

/// [`sweep_cell`] with its stances on `engine`: the gait's search at once, the runs in lanes.
pub async fn sweep_cell_on<T: Terrain>(
    engine: StanceEngine<'_>,
    kind: ModelKind,
    model: &Model,
    cell: Cell,
    terrains: &[(usize, T)],
    options: &Options,
    spec: &OpenLoopSpec,
) -> Vec<RoughRow> {
    let gait = gait_for(model, cell.target, options);
    let mut rows = Vec::with_capacity(terrains.len());
    for (id, terrain) in terrains {
        rows.push(terrain_row_on(engine, kind, model, cell, &gait, (*id, terrain), options, spec).await);
    }
    rows
}

/// One row of [`sweep_cell`]: the cell's runs (plain and perturbed) on one terrain, from the
/// cell's gait (an error: no gait, the row fails).
#[allow(clippy::too_many_arguments)]
pub async fn terrain_row_on<T: Terrain>(
    engine: StanceEngine<'_>,
    kind: ModelKind,
    model: &Model,
    cell: Cell,
    gait: &Result<FixedPoint, FixedPointError>,
    (id, terrain): (usize, &T),
    options: &Options,
    spec: &OpenLoopSpec,
) -> RoughRow {
    let OpenLoopSpec { steps, flat_steps, perturb, perturb_on, rest_from } = *spec;
    let Cell { iz, ivy, target } = cell;
    {
        {
            let mut row = RoughRow::failed(kind, id, iz, ivy, target);
            row.gait = gait.is_ok();
            if let Ok(g) = &gait {
                let c = g.control;
                row.stable = Some(g.stability.stable);
                row.max_eigenvalue = Some(g.stability.max_abs);
                (row.theta_td, row.alpha, row.c0, row.c1) = (Some(c.theta_td), Some(c.alpha), Some(c.c0), Some(c.c1));
                let s = &options.settings;
                let r = open_loop_on(engine, model, terrain, target, &c, steps, flat_steps, s, rest_from).await;
                row.steps_rough = r.rough.steps;
                row.fall_rough = r.rough.fall.map(Into::into);
                if let Some(f) = r.flat {
                    row.steps_flat = Some(f.steps);
                    row.fall_flat = f.fall.map(Into::into);
                    if f.fall.is_none() {
                        (row.z_final, row.vy_final) = (Some(f.last.z), Some(f.last.vy));
                        row.last_step = Some(f.last_step());
                    }
                }
                row.distance = r.distance;
                row.below_rest = Some(r.rough.min_z < REST_LENGTH);
                row.below_rest_flat = r.flat.map(|f| f.min_z < REST_LENGTH);
                if perturb > 0.0 && !r.failed_rough() && perturb_on.runs(terrain, g) {
                    let (mut falls, mut low, mut low_flat, mut returned, mut periodic) = (0, 0, 0, 0, 0);
                    for (dz, dv) in [(perturb, 0.0), (-perturb, 0.0), (0.0, perturb), (0.0, -perturb)] {
                        let start = Target { z: target.z + dz, vy: target.vy + dv };
                        let p = open_loop_on(engine, model, terrain, start, &c, steps, flat_steps, s, rest_from).await;
                        let low_rough = p.failed_rough() || p.rough.min_z < REST_LENGTH;
                        falls += u8::from(p.failed_rough());
                        low += u8::from(low_rough);
                        low_flat += u8::from(
                            low_rough || p.failed_after_flat() || p.flat.is_some_and(|f| f.min_z < REST_LENGTH),
                        );
                        // Returned to the cell's apex (not the perturbed one), as the plain run.
                        let back = p
                            .flat
                            .filter(|f| f.fall.is_none())
                            .map(|f| (f.last.z - target.z).hypot(f.last.vy - target.vy));
                        returned += u8::from(back.is_some_and(|d| d < RETURN_TOLERANCE));
                        periodic += u8::from(p.periodic());
                    }
                    row.perturbed_falls = Some(falls);
                    row.perturbed_low = Some(low);
                    row.perturbed_low_after_flat = Some(low_flat);
                    row.perturbed_returned = Some(returned);
                    row.perturbed_periodic = Some(periodic);
                }
            }
            row
        }
    }
}

/// The percentages of Tables 4-6 for one model and terrain.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Rates {
    pub fail_pct: f64,
    pub fail_after_flat_pct: f64,
    pub returned_pct: f64,
    /// Table 6 by its title: ended on a periodic gait (any), ||w_n - w_(n-1)|| < 1e-4.
    pub periodic_pct: f64,
    /// hoplab's reading of Tables 4-6 (docs/paper-deviations.md): a cell fails when its plain
    /// run or one of four runs from its apex perturbed by +-eps falls or reaches an apex below the
    /// leg's rest length; it returned / is periodic when all five did. Independent of rounding.
    pub fail_pct_robust: f64,
    pub fail_after_flat_pct_robust: f64,
    pub returned_pct_robust: f64,
    pub periodic_pct_robust: f64,
    /// The other readings of Table 4: plain fall or apex below rest length; plain or perturbed fall.
    pub fail_pct_below_rest: f64,
    pub fail_pct_perturbed: f64,
    /// Cells whose flat-ground gait is not stable (or that have none): what the paper's
    /// flat-ground failures of Table 4 track (docs/paper-deviations.md).
    pub not_stable_pct: f64,
    pub cells: usize,
    pub no_gait: usize,
}

pub fn rates(rows: &[&RoughRow]) -> Rates {
    let n = rows.len().max(1) as f64;
    let pct = |f: &dyn Fn(&RoughRow) -> bool| 100.0 * rows.iter().filter(|r| f(r)).count() as f64 / n;
    Rates {
        fail_pct: pct(&|r| r.failed_rough()),
        fail_after_flat_pct: pct(&|r| r.failed_after_flat()),
        returned_pct: pct(&|r| r.returned()),
        periodic_pct: pct(&|r| r.periodic()),
        fail_pct_robust: pct(&|r| r.failed_robust()),
        fail_after_flat_pct_robust: pct(&|r| r.failed_after_flat_robust()),
        returned_pct_robust: pct(&|r| r.returned_robust()),
        periodic_pct_robust: pct(&|r| r.periodic_robust()),
        fail_pct_below_rest: pct(&|r| r.failed_below_rest()),
        fail_pct_perturbed: pct(&|r| r.failed_perturbed()),
        not_stable_pct: pct(&|r| r.stable != Some(true)),
        cells: rows.len(),
        no_gait: rows.iter().filter(|r| !r.gait).count(),
    }
}

/// Tables 4-6 by model and terrain.
pub type Summary = super::Summary<Rates>;

/// The rates of every model and terrain of a sweep's rows.
pub fn summarize(models: &[ModelKind], terrains: &[usize], rows: &[RoughRow]) -> Summary {
    let mut out = Summary::default();
    for &kind in models {
        for &t in terrains {
            let sel: Vec<&RoughRow> = rows.iter().filter(|r| r.model == kind && r.terrain == t).collect();
            out.insert(kind, t, rates(&sel));
        }
    }
    out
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

    /// Ending a flat-ground run at its first bit-exact cycle gives the bits of running every
    /// stride: each model, after a rough start, from 1 to 1000 strides (the cycle's phase at the
    /// end included), and a run that falls.
    #[test]
    fn cycle_detection_gives_the_bits_of_the_full_run() {
        let s = Settings::with_tolerance(1e-10, 1e-10);
        let mut skipped = 0;
        for kind in [ModelKind::Slip, ModelKind::TdSlip, ModelKind::MdSlip] {
            let m = Model::new(kind, 36.0, if kind == ModelKind::Slip { 0.0 } else { 0.96 }).unwrap();
            for target in [Target { z: 1.3, vy: 1.5 }, Target { z: 1.8, vy: 0.9 }, Target { z: 1.1, vy: 2.6 }] {
                let Ok(gait) = gait_for(&m, target, &Options { settings: s, ..Options::default() }) else { continue };
                let rough = run_fixed(
                    &m,
                    &Profile::paper(3).unwrap(),
                    Apex::new(target.z, target.vy).unwrap(),
                    &gait.control,
                    20,
                    &s,
                );
                for n in [1, 2, 7, 50, 333, 1000] {
                    let run = |flat: bool| {
                        block_on(run_fixed_with(
                            Engine::Scalar,
                            &m,
                            &Flat,
                            rough.last,
                            &gait.control,
                            n,
                            &s,
                            flat,
                            Height::Datum,
                        ))
                    };
                    let (fast, full) = (run(true), run(false));
                    assert_eq!((fast.steps, fast.fall), (full.steps, full.fall), "{kind:?} {target:?} n = {n}");
                    assert!(full.cycle_from.is_none());
                    for (a, b) in [(fast.last, full.last), (fast.previous, full.previous)] {
                        assert_eq!(
                            (a.z.to_bits(), a.vy.to_bits()),
                            (b.z.to_bits(), b.vy.to_bits()),
                            "{kind:?} {target:?} n = {n}"
                        );
                        assert!(
                            (a.t - b.t).abs() < 1e-9 * b.t.abs().max(1.0)
                                && (a.y - b.y).abs() < 1e-9 * b.y.abs().max(1.0)
                        );
                    }
                    skipped += usize::from(fast.cycle_from.is_some());
                }
            }
        }
        assert!(skipped >= 6, "runs long enough settle on a bit-exact cycle: {skipped}");
    }

    /// The robust verdict does not depend on rounding: SLIP cells on flat ground, whose plain
    /// runs start on gaits that are often unstable (their fate then set by the integrator's
    /// rounding), give the same robust verdict cell by cell at rtol 1e-9 and 1e-12; and a cell
    /// whose gait is unstable fails it.
    #[test]
    fn the_robust_verdict_does_not_move_with_the_tolerance() {
        let m = Model::new(ModelKind::Slip, 36.0, 0.0).unwrap();
        let grid = paper_grid(4, 4);
        let verdicts = |rtol: f64| -> Vec<(bool, Option<bool>)> {
            let o = Options::with_settings(Settings::with_tolerance(rtol, rtol));
            let spec = OpenLoopSpec {
                steps: 300,
                flat_steps: 10,
                perturb: 1e-6,
                perturb_on: PerturbOn::Flat,
                rest_from: Height::Datum,
            };
            (0..16)
                .map(|k| {
                    let target = Target { z: grid.z(k / 4), vy: grid.vy(k % 4) };
                    let row = sweep_cell(
                        ModelKind::Slip,
                        &m,
                        Cell { iz: k / 4, ivy: k % 4, target },
                        &[(1, Flat)],
                        &o,
                        &spec,
                    );
                    (row[0].failed_robust(), row[0].stable)
                })
                .collect()
        };
        let (a, b) = (verdicts(1e-9), verdicts(1e-12));
        assert_eq!(a, b);
        assert!(a.iter().all(|&(fail, stable)| stable == Some(true) || fail), "{a:?}");
        assert!(a.iter().any(|v| v.0) && a.iter().any(|v| !v.0), "{a:?}");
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

    /// Eq. 43's MD-SLIP gait (`md_gait = Optimal`) is an isolated, strictly stable fixed point
    /// (C0, C1 != 0, max |lambda| < 1 and no larger than its neighbours' along the family), so
    /// after the terrain's perturbation flat ground brings the hopper back to its initial apex,
    /// which the symmetric gait of the same cell does not.
    #[test]
    fn the_optimal_md_slip_gait_is_isolated_and_brings_the_hopper_back() {
        use crate::analysis::gaits::gait_optimization::family;
        let s = Settings::with_tolerance(1e-10, 1e-10);
        let target = Target { z: 1.3, vy: 1.5 };
        let o = Options { settings: s, md_gait: MdGait::Optimal, ..Options::default() };
        let gait = gait_for(&md(), target, &o).unwrap();
        let symmetric = gait_for(&md(), target, &Options { md_gait: MdGait::Symmetric, ..o }).unwrap();
        assert!(gait.residual <= o.accept && gait.stability.stable && gait.stability.max_abs < 0.999, "{gait:?}");
        assert!(gait.control.c0 != 0.0 && gait.control.c1 != 0.0);
        let th = gait.control.theta_td;
        for member in family(&md(), target, &[th - 2e-3, th + 2e-3], &o).into_iter().flatten() {
            assert!(member.stability.max_abs >= gait.stability.max_abs - 1e-9, "{member:?}");
        }
        let terrain = Profile::paper(3).unwrap();
        let optimal = open_loop(&md(), &terrain, target, &gait.control, 300, 300, &s);
        let sym = open_loop(&md(), &terrain, target, &symmetric.control, 300, 300, &s);
        assert!(optimal.returned(), "{:?}", optimal.distance);
        assert!(!sym.returned(), "{:?}", sym.distance);
    }

    /// The rest-length rule's height: from the datum, the lowest apex z_a of the rough part;
    /// from the ground below, the lowest z_a - h(y_a) (the start included), as a stride-by-stride
    /// run shows them.
    #[test]
    fn the_rest_rule_measures_the_lowest_apex_from_its_reference() {
        use crate::models::apex_map::run_strides;
        let s = Settings::with_tolerance(1e-10, 1e-10);
        let target = Target { z: 1.3, vy: 1.5 };
        let gait = gait_for(&md(), target, &Options { settings: s, ..Options::default() }).unwrap();
        let terrain = Profile::paper(7).unwrap();
        let start = Apex::new(target.z, target.vy).unwrap();
        let strides = run_strides(&md(), &terrain, start, &gait.control, 60, &s);
        let apexes: Vec<Apex> =
            std::iter::once(start).chain(strides.iter().filter_map(|st| st.next.clone().ok())).collect();
        assert!(apexes.len() > 50);
        let low = |f: &dyn Fn(&Apex) -> f64| apexes.iter().map(f).fold(f64::INFINITY, f64::min);
        for (rest, want) in [(Height::Datum, low(&|a| a.z)), (Height::Ground, low(&|a| a.z - terrain.height(a.y)))] {
            let e = Engine::Scalar;
            let r = block_on(open_loop_on(e, &md(), &terrain, target, &gait.control, 60, 5, &s, rest));
            assert_eq!(r.rough.min_z, want, "{rest:?}");
        }
        assert!(low(&|a| a.z - terrain.height(a.y)) != low(&|a| a.z));
    }

    /// A stated control precision rounds the TD-SLIP gait's (theta_td, alpha) to its multiples.
    #[test]
    fn td_slip_controls_are_rounded_to_the_stated_precision() {
        let td = Model::new(ModelKind::TdSlip, 36.0, 0.96).unwrap();
        let s = Settings::with_tolerance(1e-10, 1e-10);
        let target = Target { z: 1.3, vy: 1.5 };
        let o = Options { settings: s, ..Options::default() };
        let exact = gait_for(&td, target, &o).unwrap().control;
        let p = 1e-5;
        let rounded = gait_for(&td, target, &Options { td_precision: p, ..o }).unwrap().control;
        for (a, b) in [(exact.theta_td, rounded.theta_td), (exact.alpha, rounded.alpha)] {
            assert!((a - b).abs() <= 0.5 * p && a != b);
            assert!(((b / p).round() - b / p).abs() < 1e-6);
        }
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

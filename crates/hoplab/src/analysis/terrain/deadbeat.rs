//! Deadbeat control on rough terrain (paper 2, Sect. 5.2, Fig. 13, Table 7): the closed-loop
//! runs of an [`ApexController`] (the deadbeat controller of `controllers::deadbeat` by default)
//! and their tracking errors P_z, P_ydot, P_a (eqs. 44-46).

use super::Failure;
pub use super::Height;
use crate::analysis::gaits::fixed_point::{FixedPoint, FixedPointError, Options};
use crate::analysis::terrain::rough_terrain::{gait_for, Cell};
pub use crate::controllers::deadbeat::{Deadbeat, DeadbeatError, SOLVE_TOLERANCE};
use crate::controllers::ApexController;
use crate::ground::Terrain;
use crate::hybrid::lanes::{block_on, Engine};
use crate::hybrid::Settings;
use crate::models::apex_map::Target;
use crate::models::apex_map::{stride_on, Apex};
use crate::models::{Control, FallCode, Model, ModelKind, StanceEngine, WarmStart};

/// A closed-loop run and its tracking errors (eqs. 44-46, in percent, over the apexes reached).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosedLoop {
    pub steps: usize,
    pub fall: Option<FallCode>,
    /// Apex height measured from the datum z = 0 (the reading of eq. 44 hoplab uses by default).
    pub p_z: f64,
    pub p_vy: f64,
    pub p_a: f64,
    /// The "ground" reading of eq. 44: apex height measured from the terrain directly below the
    /// apex, z_ai - h(y_ai) (the controller is the same; only the measurement differs).
    pub p_z_ground: f64,
    pub p_a_ground: f64,
    /// Inverse-map evaluations per stride.
    pub evaluations_per_step: f64,
}

/// Up to `steps` strides on `terrain` under deadbeat control towards `desired`, starting at the
/// desired apex with the flat-ground gait's control `start_control`.
pub fn closed_loop<T: Terrain>(
    model: &Model,
    terrain: &T,
    desired: Target,
    start_control: &Control,
    steps: usize,
    settings: &Settings,
    on_apex: impl FnMut(&Apex, &Control),
) -> Result<ClosedLoop, DeadbeatError> {
    let start = Apex { t: 0.0, y: 0.0, z: desired.z, vy: desired.vy };
    closed_loop_from(model, terrain, start, desired, start_control, steps, settings, on_apex)
}

/// As [`closed_loop`], from the apex `start` (the "fixed desired apex" reading of Table 7 starts
/// every run at its grid cell and tracks one desired apex).
#[allow(clippy::too_many_arguments)]
pub fn closed_loop_from<T: Terrain>(
    model: &Model,
    terrain: &T,
    start: Apex,
    desired: Target,
    start_control: &Control,
    steps: usize,
    settings: &Settings,
    on_apex: impl FnMut(&Apex, &Control),
) -> Result<ClosedLoop, DeadbeatError> {
    let db = Deadbeat::new(model, desired, *settings)?;
    Ok(run_controller(db, model, terrain, start, desired, start_control, steps, settings, on_apex))
}

/// Up to `steps` strides on `terrain` from `start` under any apex controller towards `desired`
/// (the tracking errors measured against it), starting with `start_control`.
#[allow(clippy::too_many_arguments)]
pub fn run_controller<T: Terrain>(
    db: impl ApexController,
    model: &Model,
    terrain: &T,
    start: Apex,
    desired: Target,
    start_control: &Control,
    steps: usize,
    settings: &Settings,
    on_apex: impl FnMut(&Apex, &Control),
) -> ClosedLoop {
    block_on(run_controller_on(
        Engine::Scalar,
        db,
        model,
        terrain,
        start,
        desired,
        start_control,
        steps,
        settings,
        Height::Datum,
        on_apex,
    ))
}

/// [`run_controller`] with the run's and the controller's strides on `engine`; the controller
/// sees each apex height from `sense` (the datum: terrain-blind, as the paper's; the ground
/// below: terrain-aware, its state and its target heights above the ground there).
#[allow(clippy::too_many_arguments)]
pub async fn run_controller_on<T: Terrain>(
    engine: StanceEngine<'_>,
    mut db: impl ApexController,
    model: &Model,
    terrain: &T,
    start: Apex,
    desired: Target,
    start_control: &Control,
    steps: usize,
    settings: &Settings,
    sense: Height,
    mut on_apex: impl FnMut(&Apex, &Control),
) -> ClosedLoop {
    let mut apex = start;
    let mut u = *start_control;
    let mut warm = WarmStart::default();
    let (mut sz, mut szg, mut sv, mut n) = (0.0, 0.0, 0.0, 0usize);
    let mut fall = None;
    for _ in 0..steps {
        let seen = Apex { z: sense.above(terrain, apex.y, apex.z), ..apex };
        u = db.control_on(engine, seen, &u).await;
        match stride_on(engine, model, terrain, apex, &u, settings, &mut warm).await.next {
            Ok(a) => {
                apex = a;
                on_apex(&apex, &u);
                let ez = (a.z - desired.z) / desired.z; // paper 2, eq. 44
                let ezg = (a.z - terrain.height(a.y) - desired.z) / desired.z;
                let ev = (a.vy - desired.vy) / desired.vy; // eq. 45
                sz += ez * ez;
                szg += ezg * ezg;
                sv += ev * ev;
                n += 1;
            }
            Err(f) => {
                fall = Some(f.code());
                break;
            }
        }
    }
    let p = |s: f64| if n == 0 { f64::NAN } else { 100.0 * (s / n as f64).sqrt() };
    ClosedLoop {
        steps: n,
        fall,
        p_z: p(sz),
        p_vy: p(sv),
        p_a: p(sz + sv), // eq. 46
        p_z_ground: p(szg),
        p_a_ground: p(szg + sv),
        evaluations_per_step: db.evaluations() as f64 / n.max(1) as f64,
    }
}

/// Mean and (population) standard deviation.
pub fn mean_std(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt())
}

/// Paper 2, Table 7: (mean, std) of P_z, P_ydot, P_a [%] for terrains 2-7; index
/// [model: SLIP, TD-SLIP, MD-SLIP][metric: z, ydot, a][terrain - 2].
pub const PAPER_TABLE_7: [[[(f64, f64); 6]; 3]; 3] = [
    [
        [(0.694, 0.923), (1.21, 1.58), (0.724, 0.932), (1.27, 1.58), (0.409, 0.551), (0.722, 0.965)],
        [(0.229, 0.125), (0.437, 0.224), (0.267, 0.135), (0.508, 0.246), (0.138, 0.0719), (0.256, 0.127)],
        [(0.771, 0.899), (1.37, 1.53), (0.826, 0.894), (1.47, 1.51), (0.460, 0.533), (0.820, 0.928)],
    ],
    [
        [(1.31, 0.948), (2.42, 1.60), (1.40, 0.921), (2.54, 1.53), (0.779, 0.551), (1.48, 0.967)],
        [(1.36, 1.36), (2.88, 2.75), (1.72, 2.13), (3.49, 4.23), (0.870, 1.04), (1.82, 2.11)],
        [(2.24, 1.12), (4.41, 2.20), (2.64, 1.82), (5.08, 3.63), (1.40, 0.894), (2.76, 1.80)],
    ],
    [
        [(0.107, 0.115), (0.200, 0.166), (0.122, 0.154), (0.193, 0.204), (0.0699, 0.0874), (0.132, 0.142)],
        [(0.171, 0.0861), (0.350, 0.168), (0.178, 0.0886), (0.361, 0.151), (0.0925, 0.0484), (0.187, 0.0838)],
        [(0.215, 0.122), (0.414, 0.217), (0.241, 0.143), (0.438, 0.200), (0.128, 0.0835), (0.246, 0.139)],
    ],
];

/// One closed-loop run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DeadbeatRow {
    pub model: ModelKind,
    pub terrain: usize,
    pub iz: usize,
    pub ivy: usize,
    /// The cell's apex: the desired apex (and the start) under the "initial" reading, the start
    /// only under the "fixed" one.
    pub z: f64,
    pub vy: f64,
    pub gait: bool,
    pub steps: usize,
    pub fall: Option<Failure>,
    pub p_z: Option<f64>,
    pub p_ydot: Option<f64>,
    pub p_a: Option<f64>,
    /// Eqs. 44 and 46 with the apex height measured from the ground below the apex.
    #[serde(default)]
    pub p_z_ground: Option<f64>,
    #[serde(default)]
    pub p_a_ground: Option<f64>,
    pub evaluations_per_step: Option<f64>,
}

/// Mean and standard deviation of a metric.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Stat {
    pub mean: f64,
    pub std: f64,
}

/// Tracking errors over a set of runs under one reading of Table 7.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Metrics {
    pub p_z: Stat,
    pub p_ydot: Stat,
    pub p_a: Stat,
    /// Runs the statistics are over.
    pub runs: usize,
}

/// The other readings of Table 7, measured on the same runs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Readings {
    /// Height from the datum, falls excluded: only when the main entries are not (a
    /// terrain-aware controller's sweep, `Height::Ground`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub datum: Option<Metrics>,
    /// Height from the ground below the apex, falls excluded.
    pub ground: Metrics,
    /// Height from the datum, fallen runs included over the apexes they reached.
    pub datum_with_falls: Metrics,
    /// Height from the ground below, fallen runs included.
    pub ground_with_falls: Metrics,
}

/// Table 7 for one model and terrain: hoplab's reading (height from the datum, or from the
/// ground below under a terrain-aware controller; over the runs that finished all strides), the
/// counts, and the other readings.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Tracking {
    pub p_z: Stat,
    pub p_ydot: Stat,
    pub p_a: Stat,
    pub runs: usize,
    pub falls: usize,
    pub no_gait: usize,
    pub readings: Readings,
}

pub type Summary = super::Summary<Tracking>;

/// Eqs. 44-46 over `rows` under one reading: apex height from `height`; fallen runs included
/// (over the apexes they reached) when `with_falls`.
pub fn metrics(rows: &[&DeadbeatRow], height: Height, with_falls: bool) -> Metrics {
    let sel: Vec<&&DeadbeatRow> =
        rows.iter().filter(|r| r.gait && r.p_a.is_some() && (with_falls || r.fall.is_none())).collect();
    let stat = |g: &dyn Fn(&DeadbeatRow) -> Option<f64>| {
        let v: Vec<f64> = sel.iter().filter_map(|r| g(r)).collect();
        let (mean, std) = mean_std(&v);
        Stat { mean, std }
    };
    let (p_z, p_a) = match height {
        Height::Datum => (stat(&|r| r.p_z), stat(&|r| r.p_a)),
        Height::Ground => (stat(&|r| r.p_z_ground), stat(&|r| r.p_a_ground)),
    };
    Metrics { p_z, p_ydot: stat(&|r| r.p_ydot), p_a, runs: sel.len() }
}

/// Table 7 by model and terrain, its main entries with the apex height from `height` (the
/// reference of the controller's state: the datum by default).
pub fn summarize(models: &[ModelKind], terrains: &[usize], rows: &[DeadbeatRow], height: Height) -> Summary {
    let mut out = Summary::default();
    for &kind in models {
        for &t in terrains {
            let sel: Vec<&DeadbeatRow> = rows.iter().filter(|r| r.model == kind && r.terrain == t).collect();
            let main = metrics(&sel, height, false);
            out.insert(
                kind,
                t,
                Tracking {
                    p_z: main.p_z,
                    p_ydot: main.p_ydot,
                    p_a: main.p_a,
                    runs: main.runs,
                    falls: sel.iter().filter(|r| r.gait && r.fall.is_some()).count(),
                    no_gait: sel.iter().filter(|r| !r.gait).count(),
                    readings: Readings {
                        datum: (height != Height::Datum).then(|| metrics(&sel, Height::Datum, false)),
                        ground: metrics(&sel, Height::Ground, false),
                        datum_with_falls: metrics(&sel, Height::Datum, true),
                        ground_with_falls: metrics(&sel, Height::Ground, true),
                    },
                },
            );
        }
    }
    out
}

/// One cell of a Table 7 sweep: the closed loop on every terrain, one row each (a cell without a
/// gait has no run). With `fixed = None` (the "initial" reading, hoplab's default) the cell's
/// apex is both the start and the desired apex, and the run starts with the cell's flat-ground
/// gait; with `fixed = Some(w)` every run starts at its cell's apex and tracks the one desired
/// apex w, starting from w's gait control.
pub fn deadbeat_cell<T: Terrain>(
    kind: ModelKind,
    model: &Model,
    cell: Cell,
    terrains: &[(usize, T)],
    options: &Options,
    steps: usize,
    fixed: Option<Target>,
) -> Vec<DeadbeatRow> {
    block_on(deadbeat_cell_on(Engine::Scalar, kind, model, cell, terrains, options, steps, fixed, Height::Datum))
}

/// [`deadbeat_cell`] with its strides on `engine`: the gait's search at once, the runs in lanes.
#[allow(clippy::too_many_arguments)]
pub async fn deadbeat_cell_on<T: Terrain>(
    engine: StanceEngine<'_>,
    kind: ModelKind,
    model: &Model,
    cell: Cell,
    terrains: &[(usize, T)],
    options: &Options,
    steps: usize,
    fixed: Option<Target>,
    sense: Height,
) -> Vec<DeadbeatRow> {
    let gait = gait_for(model, fixed.unwrap_or(cell.target), options);
    let mut rows = Vec::with_capacity(terrains.len());
    for (id, terrain) in terrains {
        rows.push(
            deadbeat_row_on(engine, kind, model, cell, &gait, (*id, terrain), options, steps, fixed, sense).await,
        );
    }
    rows
}

/// One row of [`deadbeat_cell`]: the closed loop on one terrain, from the gait of the desired
/// apex (`gait_for(model, fixed.unwrap_or(cell.target), options)`; an error: no run).
#[allow(clippy::too_many_arguments)]
pub async fn deadbeat_row_on<T: Terrain>(
    engine: StanceEngine<'_>,
    kind: ModelKind,
    model: &Model,
    cell: Cell,
    gait: &Result<FixedPoint, FixedPointError>,
    (id, terrain): (usize, &T),
    options: &Options,
    steps: usize,
    fixed: Option<Target>,
    sense: Height,
) -> DeadbeatRow {
    let Cell { iz, ivy, target: apex } = cell;
    let desired = fixed.unwrap_or(apex);
    let start = Apex { t: 0.0, y: 0.0, z: apex.z, vy: apex.vy };
    let mut row = DeadbeatRow {
        model: kind,
        terrain: id,
        iz,
        ivy,
        z: apex.z,
        vy: apex.vy,
        gait: gait.is_ok(),
        steps: 0,
        fall: Some(Failure::NoGait),
        p_z: None,
        p_ydot: None,
        p_a: None,
        p_z_ground: None,
        p_a_ground: None,
        evaluations_per_step: None,
    };
    if let Ok(g) = gait {
        let run = match Deadbeat::new(model, desired, options.settings) {
            Ok(db) => Ok(run_controller_on(
                engine,
                db,
                model,
                terrain,
                start,
                desired,
                &g.control,
                steps,
                &options.settings,
                sense,
                |_, _| {},
            )
            .await),
            Err(e) => Err(e),
        };
        if let Ok(r) = run {
            row.steps = r.steps;
            row.fall = r.fall.map(Into::into);
            let some = |v: f64| v.is_finite().then_some(v);
            (row.p_z, row.p_ydot, row.p_a) = (some(r.p_z), some(r.p_vy), some(r.p_a));
            (row.p_z_ground, row.p_a_ground) = (some(r.p_z_ground), some(r.p_a_ground));
            row.evaluations_per_step = Some(r.evaluations_per_step);
        }
    }
    row
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::gaits::fixed_point::Options;
    use crate::analysis::terrain::rough_terrain::gait_for;
    use crate::ground::{Flat, Profile};
    use crate::models::ModelKind;

    fn s() -> Settings {
        Settings::with_tolerance(1e-10, 1e-10)
    }

    /// The terrain-aware controller (apex heights above the ground below) on a ground raised by
    /// a constant: the dynamics are flat ground's shifted, so its deadbeat step lands on the
    /// desired height above the ground (errors at the solve's tolerance), which the
    /// terrain-blind controller, planning from the datum, cannot do; on flat ground the two are
    /// the same run, bit for bit.
    #[test]
    fn the_terrain_aware_controller_tracks_heights_above_the_ground() {
        use crate::ground::profiles::Table;
        let model = Model::new(ModelKind::TdSlip, 36.0, 0.96).unwrap();
        let desired = Target { z: 1.4, vy: 2.0 };
        let gait = gait_for(&model, desired, &Options { settings: s(), ..Options::default() }).unwrap();
        let raised = Profile::Table(Table { y: vec![0.0, 1.0], height: vec![0.05, 0.05], periodic: true });
        let start = Apex { t: 0.0, y: 0.0, z: desired.z + 0.05, vy: desired.vy };
        let run = |terrain: &Profile, sense: Height| {
            let db = Deadbeat::new(&model, desired, s()).unwrap();
            let e = Engine::Scalar;
            block_on(run_controller_on(
                e,
                db,
                &model,
                terrain,
                start,
                desired,
                &gait.control,
                20,
                &s(),
                sense,
                |_, _| {},
            ))
        };
        let (aware, blind) = (run(&raised, Height::Ground), run(&raised, Height::Datum));
        assert_eq!((aware.fall, blind.fall), (None, None));
        assert!(aware.p_a_ground < 1e-3, "aware: {aware:?}");
        assert!(blind.p_a_ground > 100.0 * aware.p_a_ground, "blind {blind:?} vs aware {aware:?}");
        let flat = Profile::Flat;
        assert_eq!(format!("{:?}", run(&flat, Height::Ground)), format!("{:?}", run(&flat, Height::Datum)));
    }

    #[test]
    fn md_slip_tracks_better_than_slip_on_terrain_3() {
        let desired = Target { z: 1.5, vy: 3.2 };
        let terrain = Profile::paper(3).unwrap();
        let run = |kind, c| {
            let model = Model::new(kind, 36.0, c).unwrap();
            let gait = gait_for(&model, desired, &Options { settings: s(), ..Options::default() }).unwrap();
            closed_loop(&model, &terrain, desired, &gait.control, 40, &s(), |_, _| {}).unwrap()
        };
        let (slip, md) = (run(ModelKind::Slip, 0.0), run(ModelKind::MdSlip, 0.96));
        assert_eq!((slip.fall, md.fall), (None, None));
        assert!(md.p_a < slip.p_a, "MD {md:?} vs SLIP {slip:?}");
        assert!(md.p_a > 0.0 && md.p_a < 5.0);
    }

    /// Table 7's "fixed desired apex" reading: from another apex on flat ground the first stride
    /// lands on the desired apex, so the tracking errors over the run are those of the first
    /// apex only (tiny); on flat ground the height from the ground below is the height from the
    /// datum.
    #[test]
    fn a_fixed_desired_apex_is_reached_and_both_height_readings_agree_on_flat_ground() {
        let model = Model::new(ModelKind::MdSlip, 36.0, 0.96).unwrap();
        let desired = Target { z: 1.4, vy: 2.0 };
        let gait = gait_for(&model, desired, &Options { settings: s(), ..Options::default() }).unwrap();
        let start = Apex::new(1.36, 2.08).unwrap();
        let r = closed_loop_from(&model, &Flat, start, desired, &gait.control, 8, &s(), |_, _| {}).unwrap();
        assert_eq!((r.steps, r.fall), (8, None));
        assert!(r.p_a < 1e-4, "{r:?}");
        assert_eq!((r.p_z_ground, r.p_a_ground), (r.p_z, r.p_a));
        // On terrain 6 (mean -0.071) the ground reading differs by about the terrain's offset.
        let t6 = Profile::paper(6).unwrap();
        let r = closed_loop(&model, &t6, desired, &gait.control, 20, &s(), |_, _| {}).unwrap();
        assert!(r.fall.is_none() && r.p_z_ground > r.p_z && r.p_z_ground > 2.0, "{r:?}");
    }

    /// The readings' statistics: falls excluded or included over the apexes reached.
    #[test]
    fn table7_readings_select_their_runs() {
        let row = |fall: Option<FallCode>, p: f64| DeadbeatRow {
            model: ModelKind::Slip,
            terrain: 2,
            iz: 0,
            ivy: 0,
            z: 1.5,
            vy: 2.0,
            gait: true,
            steps: 3,
            fall: fall.map(Into::into),
            p_z: Some(p),
            p_ydot: Some(p),
            p_a: Some(p),
            p_z_ground: Some(10.0 * p),
            p_a_ground: Some(10.0 * p),
            evaluations_per_step: None,
        };
        let rows = [row(None, 1.0), row(None, 3.0), row(Some(FallCode::BodyHitsTerrain), 8.0)];
        let refs: Vec<&DeadbeatRow> = rows.iter().collect();
        let ex = metrics(&refs, Height::Datum, false);
        assert_eq!((ex.runs, ex.p_a.mean, ex.p_a.std), (2, 2.0, 1.0));
        let inc = metrics(&refs, Height::Ground, true);
        assert_eq!((inc.runs, inc.p_z.mean, inc.p_ydot.mean), (3, 40.0, 4.0));
    }

    #[test]
    fn mean_std_of_a_known_sample() {
        let (m, sd) = mean_std(&[1.0, 2.0, 3.0, 4.0]);
        assert!((m - 2.5).abs() < 1e-15 && (sd - 1.25f64.sqrt()).abs() < 1e-15);
    }
}

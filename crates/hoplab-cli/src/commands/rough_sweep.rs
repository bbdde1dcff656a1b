//! `hoplab rough-sweep`: open-loop robustness on the seven terrains (paper 2, Sect. 5.1,
//! Tables 4-6). Every initial apex runs with the control of its own flat-ground gait.

use crate::args::{SweepArgs, SweepSetup};
use crate::plot::{self, ColorBar, Heatmap};
use crate::sweep_store::{self, Outcome};
use crate::table::{Column, Table};
use anyhow::Result;
use clap::Args;
use hoplab::analysis::fixed_point::Options;
use hoplab::analysis::rough_terrain::{
    gait_for, open_loop, PAPER_TABLE_4, PAPER_TABLE_5, PAPER_TABLE_6, RETURN_TOLERANCE,
};
use hoplab::analysis::stability_map::Grid;
use hoplab::ground::Profile;
use hoplab::models::{Model, ModelKind};
use plotters::style::RGBColor;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Debug, Args)]
pub struct RoughSweepArgs {
    #[command(flatten)]
    pub sweep: SweepArgs,
    /// Strides on flat ground after the terrain (Table 5; default: --steps).
    #[arg(long)]
    pub flat_steps: Option<usize>,
}

/// One initial condition of one model on one terrain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoughRow {
    pub model: String,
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
    pub fall_rough: Option<String>,
    pub steps_flat: Option<usize>,
    pub fall_flat: Option<String>,
    pub z_final: Option<f64>,
    pub vy_final: Option<f64>,
    pub distance: Option<f64>,
    /// ||w_2000 - w_1999||: distance from a periodic gait at the end of the flat continuation.
    pub last_step: Option<f64>,
}

impl RoughRow {
    fn failed_rough(&self) -> bool {
        self.fall_rough.is_some()
    }
    fn failed_after_flat(&self) -> bool {
        self.failed_rough() || self.fall_flat.is_some() || self.steps_flat.is_none()
    }
    fn returned(&self) -> bool {
        self.distance.is_some_and(|d| d < RETURN_TOLERANCE)
    }
    fn periodic(&self) -> bool {
        self.last_step.is_some_and(|d| d < RETURN_TOLERANCE)
    }
}

/// Column of a model in the paper's tables.
pub fn paper_column(kind: ModelKind) -> Option<usize> {
    match kind {
        ModelKind::Slip => Some(0),
        ModelKind::TdSlip => Some(1),
        ModelKind::MdSlip => Some(2),
        _ => None,
    }
}

/// The percentages of Tables 4-6 for one model and terrain.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Rates {
    pub fail_pct: f64,
    pub fail_after_flat_pct: f64,
    pub returned_pct: f64,
    /// Table 6 by its title: ended on a periodic gait (any), ||w_n - w_(n-1)|| < 1e-4.
    pub periodic_pct: f64,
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
        not_stable_pct: pct(&|r| r.stable != Some(true)),
        cells: rows.len(),
        no_gait: rows.iter().filter(|r| !r.gait).count(),
    }
}

fn compute_unit(
    setup: &SweepSetup,
    terrains: &[(usize, Profile)],
    options: &Options,
    steps: usize,
    flat_steps: usize,
    unit: usize,
) -> Vec<RoughRow> {
    let ((kind, model), iz, ivy, target) = setup.unit(unit);
    let gait = gait_for(model, target, options);
    terrains
        .iter()
        .map(|(id, terrain)| {
            let mut row = RoughRow {
                model: kind.name().into(),
                terrain: *id,
                iz,
                ivy,
                z: target.z,
                vy: target.vy,
                gait: gait.is_ok(),
                stable: None,
                max_eigenvalue: None,
                theta_td: None,
                alpha: None,
                c0: None,
                c1: None,
                steps_rough: 0,
                fall_rough: Some("no_gait".into()),
                steps_flat: None,
                fall_flat: None,
                z_final: None,
                vy_final: None,
                distance: None,
                last_step: None,
            };
            if let Ok(g) = &gait {
                let c = g.control;
                row.stable = Some(g.stability.stable);
                row.max_eigenvalue = Some(g.stability.max_abs);
                (row.theta_td, row.alpha, row.c0, row.c1) = (Some(c.theta_td), Some(c.alpha), Some(c.c0), Some(c.c1));
                let r = open_loop(model, terrain, target, &c, steps, flat_steps, &options.settings);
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
            }
            row
        })
        .collect()
}

/// A finished sweep: its summary (Tables 4-6), the files written, and what it took.
pub struct Finished {
    pub summary: Summary,
    pub models: Vec<(ModelKind, Model)>,
    pub terrains: Vec<usize>,
    pub files: Vec<PathBuf>,
    pub seconds: f64,
    pub strides: usize,
}

/// Runs (or resumes, or merges) the sweep; `None` when this shard is done but others are missing.
pub fn execute(args: &RoughSweepArgs) -> Result<Option<Finished>> {
    let a = &args.sweep;
    let setup = a.setup("1-7")?;
    let flat_steps = args.flat_steps.unwrap_or(a.steps);
    let terrains = setup.profiles()?;
    let options = Options { settings: setup.settings, ..Options::default() };
    let grid = setup.grid;
    let spec = setup.spec(a, "rough-sweep", serde_json::json!({"flat_steps": flat_steps}));
    let t0 = Instant::now();
    let outcome = sweep_store::run_with_progress(&spec, a.threads, "rough-sweep", |u| {
        compute_unit(&setup, &terrains, &options, a.steps, flat_steps, u)
    })?;
    let seconds = t0.elapsed().as_secs_f64();
    let rows: Vec<RoughRow> = match outcome {
        Outcome::Complete(rows) => rows,
        Outcome::Partial { present, total } => {
            sweep_store::partial_note(&spec, seconds, present, total);
            return Ok(None);
        }
    };
    let strides: usize = rows.iter().map(|r| r.steps_rough + r.steps_flat.unwrap_or(0)).sum();
    let summary = summarize(&setup.models, &setup.terrains, &rows);
    let files = write_outputs(&a.out, &setup.models, &setup.terrains, &grid, &rows, &summary, seconds, strides)?;
    Ok(Some(Finished { summary, models: setup.models, terrains: setup.terrains, files, seconds, strides }))
}

pub fn run(args: &RoughSweepArgs) -> Result<()> {
    let Some(f) = execute(args)? else {
        return Ok(());
    };
    if args.sweep.json {
        outln!("{}", serde_json::to_string_pretty(&f.summary)?);
    } else {
        outln!("{}", tables_markdown(&f.models, &f.terrains, &f.summary));
        outln!("{} strides in {:.1} s (this run); files:", f.strides, f.seconds);
        for p in f.files {
            outln!("  {}", p.display());
        }
    }
    Ok(())
}

pub type Summary = BTreeMap<String, BTreeMap<String, Rates>>;

pub fn summarize(models: &[(ModelKind, Model)], terrains: &[usize], rows: &[RoughRow]) -> Summary {
    let mut out = Summary::new();
    for (kind, _) in models {
        let per: BTreeMap<String, Rates> = terrains
            .iter()
            .map(|&t| {
                let sel: Vec<&RoughRow> = rows.iter().filter(|r| r.model == kind.name() && r.terrain == t).collect();
                (t.to_string(), rates(&sel))
            })
            .collect();
        out.insert(kind.name().to_string(), per);
    }
    out
}

/// Tables 4-6 as markdown, ours beside the paper's.
pub fn tables_markdown(models: &[(ModelKind, Model)], terrains: &[usize], s: &Summary) -> String {
    let mut md = String::new();
    type Column<'a> = (&'a str, &'a [[f64; 3]; 7], fn(&Rates) -> f64);
    let tables: [Column; 4] = [
        ("Table 4: % of initial conditions that failed to finish the strides on the terrain", &PAPER_TABLE_4, |r| {
            r.fail_pct
        }),
        ("Table 5: % that failed on the terrain or on the flat ground after it", &PAPER_TABLE_5, |r| {
            r.fail_after_flat_pct
        }),
        ("Table 6 (its text): % that returned to their initial apex, ||w_i - w_f|| < 1e-4", &PAPER_TABLE_6, |r| {
            r.returned_pct
        }),
        (
            "Table 6 (its title, \"accepted as fixed point periodic gaits\"): % that ended on a periodic gait, ||w_2000 - w_1999|| < 1e-4",
            &PAPER_TABLE_6,
            |r| r.periodic_pct,
        ),
    ];
    for (title, paper, get) in tables {
        let _ = writeln!(md, "**{title}** (hoplab / paper)\n");
        let _ = write!(md, "| terrain |");
        for (k, _) in models {
            let _ = write!(md, " {} |", k.name());
        }
        let _ = write!(md, "\n|---|");
        for _ in models {
            let _ = write!(md, "---|");
        }
        md.push('\n');
        for &t in terrains {
            let _ = write!(md, "| {t} |");
            for (k, _) in models {
                let ours = s[k.name()][&t.to_string()];
                let theirs = paper_column(*k).map(|c| paper[t - 1][c]);
                let _ = write!(md, " {:.2} / {} |", get(&ours), theirs.map_or("-".into(), |v| format!("{v:.2}")));
            }
            md.push('\n');
        }
        md.push('\n');
    }
    if terrains.contains(&1) {
        md.push_str("**Table 4 on flat ground, explained**: a run fails only by falling. A run from an unstable gait leaves it, but on flat ground it mostly settles on another periodic gait instead of falling; the paper's flat-ground failures track the share of cells whose gait is not stable.\n\n| model | failed (hoplab) | failed (paper) | gait not stable or none (hoplab) |\n|---|---|---|---|\n");
        for (k, _) in models {
            let r = s[k.name()]["1"];
            let paper = paper_column(*k).map_or("-".into(), |c| format!("{:.2}", PAPER_TABLE_4[0][c]));
            let _ = writeln!(md, "| {} | {:.2} | {paper} | {:.2} |", k.name(), r.fail_pct, r.not_stable_pct);
        }
        md.push('\n');
    }
    md
}

/// Colour of a cell in the failure maps: terrains failed out of those run.
fn failure_map(kind: ModelKind, grid: &Grid, terrains: &[usize], rows: &[RoughRow]) -> Heatmap {
    let (dz, dv) = (
        (grid.z_max - grid.z_min) / (grid.nz.max(2) - 1) as f64,
        (grid.vy_max - grid.vy_min) / (grid.nvy.max(2) - 1) as f64,
    );
    let n = terrains.len() as f64;
    // (gait, terrains failed) per cell of this model.
    let mut per_cell = vec![(true, 0usize); grid.cells()];
    for r in rows.iter().filter(|r| r.model == kind.name()) {
        let c = &mut per_cell[r.iz * grid.nvy + r.ivy];
        c.0 &= r.gait;
        c.1 += usize::from(r.failed_rough());
    }
    let mut cells = Vec::new();
    for iz in 0..grid.nz {
        for ivy in 0..grid.nvy {
            let (z, v) = (grid.z(iz), grid.vy(ivy));
            let (gait, failed) = per_cell[iz * grid.nvy + ivy];
            let colour = if gait { plot::viridis(1.0 - failed as f64 / n) } else { RGBColor(200, 200, 200) };
            cells.push((v - dv / 2.0, v + dv / 2.0, z - dz / 2.0, z + dz / 2.0, colour));
        }
    }
    Heatmap {
        title: format!("{}: terrains survived (of {})", kind.name(), terrains.len()),
        x_label: "apex speed ydot_a".into(),
        y_label: "apex height z_a".into(),
        x_range: (grid.vy_min - dv / 2.0, grid.vy_max + dv / 2.0),
        y_range: (grid.z_min - dz / 2.0, grid.z_max + dz / 2.0),
        cells,
        legend: vec![("no flat-ground gait".into(), RGBColor(200, 200, 200))],
        colorbar: Some(ColorBar { min: 0.0, max: n, label: "terrains finished".into() }),
    }
}

#[allow(clippy::too_many_arguments)]
fn write_outputs(
    dir: &Path,
    models: &[(ModelKind, Model)],
    terrains: &[usize],
    grid: &Grid,
    rows: &[RoughRow],
    summary: &Summary,
    seconds: f64,
    strides: usize,
) -> Result<Vec<PathBuf>> {
    let mut t = Table::default();
    let f = |g: &dyn Fn(&RoughRow) -> Option<f64>| Column::F64(rows.iter().map(|r| g(r).unwrap_or(f64::NAN)).collect());
    let u = |g: &dyn Fn(&RoughRow) -> usize| Column::U64(rows.iter().map(|r| g(r) as u64).collect());
    let s = |g: &dyn Fn(&RoughRow) -> Option<String>| Column::Str(rows.iter().map(g).collect());
    t.push("model", s(&|r| Some(r.model.clone())));
    t.push("terrain", u(&|r| r.terrain));
    t.push("iz", u(&|r| r.iz));
    t.push("ivy", u(&|r| r.ivy));
    t.push("z", f(&|r| Some(r.z)));
    t.push("vy", f(&|r| Some(r.vy)));
    t.push("gait", Column::Bool(rows.iter().map(|r| r.gait).collect()));
    t.push("stable", Column::OptBool(rows.iter().map(|r| r.stable).collect()));
    t.push("max_eigenvalue", f(&|r| r.max_eigenvalue));
    t.push("theta_td", f(&|r| r.theta_td));
    t.push("alpha", f(&|r| r.alpha));
    t.push("c0", f(&|r| r.c0));
    t.push("c1", f(&|r| r.c1));
    t.push("steps_rough", u(&|r| r.steps_rough));
    t.push("fall_rough", s(&|r| r.fall_rough.clone()));
    t.push("steps_flat", f(&|r| r.steps_flat.map(|v| v as f64)));
    t.push("fall_flat", s(&|r| r.fall_flat.clone()));
    t.push("z_final", f(&|r| r.z_final));
    t.push("vy_final", f(&|r| r.vy_final));
    t.push("distance", f(&|r| r.distance));
    t.push("last_step", f(&|r| r.last_step));
    let csv = dir.join("rough-sweep.csv");
    let parquet = dir.join("rough-sweep.parquet");
    t.write_csv(&csv)?;
    t.write_parquet(&parquet)?;
    let mut md = format!(
        "# Rough-terrain sweep (paper 2, Sect. 5.1)\n\n{} x {} initial conditions, {} strides; the run that wrote this file took {seconds:.1} s (chunks already on disk are merged, not recomputed).\n\n",
        grid.nz,
        grid.nvy,
        strides
    );
    md.push_str(&tables_markdown(models, terrains, summary));
    let tables = dir.join("tables.md");
    sweep_store::write_atomic(&tables, md.as_bytes())?;
    let json = dir.join("summary.json");
    sweep_store::write_atomic(&json, serde_json::to_string_pretty(summary)?.as_bytes())?;
    let mut files = vec![csv, parquet, tables, json];
    for (kind, _) in models {
        let stem = format!("failure-map-{}", kind.name());
        files.extend(plot::save_heatmap(dir, &stem, &failure_map(*kind, grid, terrains, rows), (900, 650))?);
    }
    Ok(files)
}

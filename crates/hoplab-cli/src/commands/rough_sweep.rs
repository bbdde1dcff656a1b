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
    summarize, sweep_cell, Cell, OpenLoopSpec, Rates, RoughRow, Summary, PAPER_TABLE_4, PAPER_TABLE_5, PAPER_TABLE_6,
};
use hoplab::analysis::stability_map::Grid;
use hoplab::ground::Profile;
use hoplab::models::{Model, ModelKind};
use plotters::style::RGBColor;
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
    /// Perturbation of the four extra runs per cell (+-EPS in z_a and in ydot_a) that make the
    /// robust verdict `fail_pct_robust` (hoplab's reading of Tables 4-6, independent of rounding);
    /// 0 runs none (the robust columns then read the plain run and the rest-length rule only).
    #[arg(long, default_value_t = 1e-6)]
    pub perturb: f64,
    /// Also run the sweep on N terrains drawn per paper terrain (Table 3's mean, variance and
    /// power, the 2x relation of 3, 5, 7, random phases of the same spectrum), and report each
    /// percentage's `ensemble: {mean, std, min, max}` and whether the paper's value is inside.
    #[arg(long, default_value_t = 0)]
    pub ensemble: u64,
    /// Seed of the ensemble's terrains: the same seed, the same numbers.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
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

fn compute_unit(
    setup: &SweepSetup,
    terrains: &[(usize, Profile)],
    options: &Options,
    spec: &OpenLoopSpec,
    unit: usize,
) -> Vec<RoughRow> {
    let ((kind, model), iz, ivy, target) = setup.unit(unit);
    sweep_cell(*kind, model, Cell { iz, ivy, target }, terrains, options, spec)
}

/// A finished sweep: its summary (Tables 4-6), the files written, and what it took.
pub struct Finished {
    pub summary: Summary,
    pub models: Vec<(ModelKind, Model)>,
    pub terrains: Vec<usize>,
    pub files: Vec<PathBuf>,
    pub seconds: f64,
    pub strides: usize,
    /// The summary as JSON, with the ensemble statistics when asked for.
    pub json: serde_json::Value,
    /// The ensemble table (empty without `--ensemble`).
    pub ensemble_markdown: String,
}

/// Runs (or resumes, or merges) the sweep; `None` when this shard is done but others are missing.
pub fn execute(args: &RoughSweepArgs) -> Result<Option<Finished>> {
    let a = &args.sweep;
    let setup = a.setup("1-7")?;
    let flat_steps = args.flat_steps.unwrap_or(a.steps);
    if !(args.perturb.is_finite() && (0.0..=1e-2).contains(&args.perturb)) {
        anyhow::bail!("--perturb = {}: give a perturbation in [0, 1e-2] (default 1e-6; 0 runs none)", args.perturb);
    }
    let terrains = setup.profiles()?;
    let options = Options::with_settings(setup.settings);
    let grid = setup.grid;
    let extra = serde_json::json!({"flat_steps": flat_steps, "perturb": args.perturb});
    let spec = setup.spec(a, "rough-sweep", extra);
    let run = OpenLoopSpec { steps: a.steps, flat_steps, perturb: args.perturb };
    let t0 = Instant::now();
    let outcome = sweep_store::run_with_progress(&spec, a.threads, "rough-sweep", |u| {
        compute_unit(&setup, &terrains, &options, &run, u)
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
    let kinds: Vec<ModelKind> = setup.models.iter().map(|m| m.0).collect();
    let summary = summarize(&kinds, &setup.terrains, &rows);
    let files = write_outputs(&a.out, &setup.models, &setup.terrains, &grid, &rows, &summary, seconds, strides)?;
    let mut json = serde_json::to_value(&summary)?;
    let mut ensemble_markdown = String::new();
    if args.ensemble > 0 {
        ensemble(&setup, &spec, &options, &run, args, &mut json)?;
        sweep_store::write_atomic(&a.out.join("summary.json"), serde_json::to_string_pretty(&json)?.as_bytes())?;
        let fields = [
            ("Table 4 (robust)", "fail_pct_robust"),
            ("Table 5 (robust)", "fail_after_flat_pct_robust"),
            ("Table 6 returned (robust)", "returned_pct_robust"),
        ];
        ensemble_markdown = crate::ensemble::markdown(&setup, &json, &fields, |cell, f| cell[f].as_f64());
        let tables = a.out.join("tables.md");
        let mut md = std::fs::read_to_string(&tables).unwrap_or_default();
        md.push_str(&ensemble_markdown);
        sweep_store::write_atomic(&tables, md.as_bytes())?;
    }
    Ok(Some(Finished {
        summary,
        models: setup.models,
        terrains: setup.terrains,
        files,
        seconds,
        strides,
        json,
        ensemble_markdown,
    }))
}

/// The sweep on `args.ensemble` terrains drawn per paper terrain: each percentage's spread,
/// beside the paper's value, put into `json` under model -> terrain -> "ensemble".
fn ensemble(
    setup: &SweepSetup,
    spec: &sweep_store::Spec,
    options: &Options,
    run: &OpenLoopSpec,
    args: &RoughSweepArgs,
    json: &mut serde_json::Value,
) -> Result<()> {
    let kinds: Vec<ModelKind> = setup.models.iter().map(|m| m.0).collect();
    let members = crate::ensemble::members(
        setup,
        spec,
        args.ensemble,
        args.seed,
        args.sweep.threads,
        |profiles, u| compute_unit(setup, profiles, options, run, u),
        |rows| Ok(serde_json::to_value(summarize(&kinds, &setup.terrains, rows))?),
    )?;
    crate::ensemble::statistics(setup, &members, args.seed, |k| k.contains("_pct"), paper_value, json);
    Ok(())
}

/// The paper's value of a percentage field (Tables 4-6), if it has one.
fn paper_value(kind: ModelKind, terrain: usize, field: &str) -> Option<f64> {
    let table = if field.starts_with("fail_after_flat") {
        &PAPER_TABLE_5
    } else if field.starts_with("fail") {
        &PAPER_TABLE_4
    } else if field.starts_with("returned") || field.starts_with("periodic") {
        &PAPER_TABLE_6
    } else {
        return None;
    };
    Some(table.get(terrain.checked_sub(1)?)?[paper_column(kind)?])
}

pub fn run(args: &RoughSweepArgs) -> Result<()> {
    let Some(f) = execute(args)? else {
        if args.sweep.json {
            sweep_store::partial_json(&args.sweep.out)?;
        }
        return Ok(());
    };
    if args.sweep.json {
        outln!("{}", serde_json::to_string_pretty(&f.json)?);
    } else {
        outln!("{}", tables_markdown(&f.models, &f.terrains, &f.summary));
        outln!("{}", f.ensemble_markdown);
        outln!("{} strides in {:.1} s (this run); files:", f.strides, f.seconds);
        for p in f.files {
            outln!("  {}", p.display());
        }
    }
    Ok(())
}

/// Tables 4-6 as markdown: hoplab's robust reading, the plain run in brackets, the paper's;
/// then every reading of Table 4 side by side.
pub fn tables_markdown(models: &[(ModelKind, Model)], terrains: &[usize], s: &Summary) -> String {
    let mut md = String::from("Each entry: **hoplab's reading** (the plain run) / paper. hoplab's reading (docs/paper-deviations.md): a cell fails when its plain run or one of the four runs from its apex perturbed by +-eps falls or reaches an apex below the leg's rest length (it does not depend on rounding); the plain run is the one run from the gait's apex.\n\n");
    type Column<'a> = (&'a str, &'a [[f64; 3]; 7], fn(&Rates) -> (f64, f64));
    let tables: [Column; 4] = [
        ("Table 4: % of initial conditions that failed to finish the strides on the terrain", &PAPER_TABLE_4, |r| {
            (r.fail_pct_robust, r.fail_pct)
        }),
        ("Table 5: % that failed on the terrain or on the flat ground after it", &PAPER_TABLE_5, |r| {
            (r.fail_after_flat_pct_robust, r.fail_after_flat_pct)
        }),
        ("Table 6 (its text): % that returned to their initial apex, ||w_i - w_f|| < 1e-4", &PAPER_TABLE_6, |r| {
            (r.returned_pct_robust, r.returned_pct)
        }),
        (
            "Table 6 (its title, \"accepted as fixed point periodic gaits\"): % that ended on a periodic gait, ||w_2000 - w_1999|| < 1e-4",
            &PAPER_TABLE_6,
            |r| (r.periodic_pct_robust, r.periodic_pct),
        ),
    ];
    let header = |md: &mut String, first: &str| {
        let _ = write!(md, "| {first} |");
        for (k, _) in models {
            let _ = write!(md, " {} |", k.name());
        }
        let _ = write!(md, "\n|---|");
        for _ in models {
            let _ = write!(md, "---|");
        }
        md.push('\n');
    };
    for (title, paper, get) in tables {
        let _ = writeln!(md, "**{title}** (hoplab's reading (plain run) / paper)\n");
        header(&mut md, "terrain");
        for &t in terrains {
            let _ = write!(md, "| {t} |");
            for (k, _) in models {
                let (robust, plain) = get(&s[k.name()][&t.to_string()]);
                let theirs = paper_column(*k).map(|c| paper[t - 1][c]);
                let _ = write!(
                    md,
                    " **{robust:.2}** ({plain:.2}) / {} |",
                    theirs.map_or("-".into(), |v| format!("{v:.2}"))
                );
            }
            md.push('\n');
        }
        md.push('\n');
    }
    md.push_str("**Readings of Table 4** (% failed): plain fall / plain fall or apex below rest length / plain or perturbed fall / **hoplab's reading** (any of the five runs falls or goes below rest length)\n\n");
    header(&mut md, "terrain");
    for &t in terrains {
        let _ = write!(md, "| {t} |");
        for (k, _) in models {
            let r = s[k.name()][&t.to_string()];
            let _ = write!(
                md,
                " {:.2} / {:.2} / {:.2} / **{:.2}** |",
                r.fail_pct, r.fail_pct_below_rest, r.fail_pct_perturbed, r.fail_pct_robust
            );
        }
        md.push('\n');
    }
    md.push('\n');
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
        x_label: "apex speed ydot_a [sqrt(g r0)]".into(),
        y_label: "apex height z_a [r0]".into(),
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
    t.push("below_rest", Column::OptBool(rows.iter().map(|r| r.below_rest).collect()));
    t.push("below_rest_flat", Column::OptBool(rows.iter().map(|r| r.below_rest_flat).collect()));
    let count = |g: &dyn Fn(&RoughRow) -> Option<u8>| f(&|r| g(r).map(f64::from));
    t.push("perturbed_falls", count(&|r| r.perturbed_falls));
    t.push("perturbed_low", count(&|r| r.perturbed_low));
    t.push("perturbed_low_after_flat", count(&|r| r.perturbed_low_after_flat));
    t.push("perturbed_returned", count(&|r| r.perturbed_returned));
    t.push("perturbed_periodic", count(&|r| r.perturbed_periodic));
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

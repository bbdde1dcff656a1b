//! `hoplab deadbeat`: closed-loop apex tracking on rough terrain with the deadbeat controller of
//! paper 2, Sect. 5.2 (Fig. 13, Table 7). Every initial apex of the grid is also the desired apex
//! of its run; the controller inverts the flat-ground apex map at every apex.

use crate::args::SweepArgs;
use crate::sweep_store::{self, Outcome};
use crate::table::{Column, Table};
use anyhow::Result;
use clap::Args;
use hoplab::analysis::deadbeat::{
    deadbeat_cell, summarize, DeadbeatRow, Metrics, Stat, Summary, Tracking, PAPER_TABLE_7,
};
use hoplab::analysis::fixed_point::{Options, Target};
use hoplab::analysis::rough_terrain::Cell;
use hoplab::models::{Model, ModelKind};
use std::fmt::Write as _;
use std::time::Instant;

#[derive(Debug, Args)]
pub struct DeadbeatArgs {
    #[command(flatten)]
    pub sweep: SweepArgs,
    /// Which apex each run tracks: `initial` (every cell's apex is its run's start and desired
    /// apex; hoplab's reading of Table 7) or `Z,VY` (every run starts at its cell and tracks this
    /// one apex, e.g. Fig. 14's `1.5,3.2`).
    #[arg(long, default_value = "initial", value_parser = parse_desired)]
    pub desired: Desired,
    /// Also run the sweep on N terrains drawn per paper terrain (as `rough-sweep --ensemble`) and
    /// report each mean and std of Table 7 as `ensemble: {mean, std, min, max}` over the members.
    #[arg(long, default_value_t = 0)]
    pub ensemble: u64,
    /// Seed of the ensemble's terrains: the same seed, the same numbers.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// One member's Table 7 flattened for the ensemble statistics: `p_z_mean`, `p_z_std`, ... per
/// model and terrain.
fn flat_table7(s: &Summary) -> serde_json::Value {
    let mut out = serde_json::Map::new();
    for (model, per) in s {
        let mut m = serde_json::Map::new();
        for (t, r) in per {
            let mut o = serde_json::Map::new();
            for (name, st) in [("p_z", r.p_z), ("p_ydot", r.p_ydot), ("p_a", r.p_a)] {
                o.insert(format!("{name}_mean"), st.mean.into());
                o.insert(format!("{name}_std"), st.std.into());
            }
            o.insert("runs".into(), r.runs.into());
            o.insert("falls".into(), r.falls.into());
            m.insert(t.clone(), o.into());
        }
        out.insert(model.clone(), m.into());
    }
    out.into()
}

/// The paper's Table 7 value of a flattened field (`p_a_mean`, ...).
fn paper_value(kind: ModelKind, terrain: usize, field: &str) -> Option<f64> {
    let metric = ["p_z", "p_ydot", "p_a"]
        .iter()
        .position(|m| field.strip_prefix(m).is_some_and(|r| r == "_mean" || r == "_std"))?;
    let (mean, std) =
        PAPER_TABLE_7[crate::commands::rough_sweep::paper_column(kind)?][metric].get(terrain.checked_sub(2)?)?;
    Some(if field.ends_with("_mean") { *mean } else { *std })
}

/// The desired-apex reading of Table 7.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Desired {
    Initial,
    Fixed(Target),
}

impl Desired {
    pub fn fixed(self) -> Option<Target> {
        match self {
            Desired::Initial => None,
            Desired::Fixed(t) => Some(t),
        }
    }
    pub fn label(self) -> String {
        match self {
            Desired::Initial => "initial".into(),
            Desired::Fixed(t) => format!("{},{}", t.z, t.vy),
        }
    }
}

fn parse_desired(s: &str) -> Result<Desired, String> {
    match hoplab::scenario::paper2::desired(s).map_err(|e| e.to_string())? {
        None => Ok(Desired::Initial),
        Some((z, vy)) => Ok(Desired::Fixed(Target { z, vy })),
    }
}

/// A markdown table's head: the `lead` columns, one per terrain, then the `extra` columns.
fn terrain_head(lead: &[&str], terrains: &[usize], extra: &[&str]) -> String {
    let names: Vec<String> = lead
        .iter()
        .map(|s| s.to_string())
        .chain(terrains.iter().map(|t| format!("terrain {t}")))
        .chain(extra.iter().map(|s| s.to_string()))
        .collect();
    format!("| {} |\n|{}\n", names.join(" | "), "---|".repeat(names.len()))
}

/// Table 7 as markdown: "ours mean ± std / paper mean ± std" per model, metric and terrain.
pub fn table7_markdown(models: &[(ModelKind, Model)], terrains: &[usize], s: &Summary) -> String {
    let mut md = String::from("**Table 7: tracking error [%] of the apex states, mean ± std (hoplab / paper)**\n\n");
    md.push_str(&terrain_head(&["model", "metric"], terrains, &[]));
    let g3 = |v: f64| format!("{v:.3}");
    for (kind, _) in models {
        let col = crate::commands::rough_sweep::paper_column(*kind);
        for (mi, (name, get)) in [
            ("P_z", (|t: &Tracking| t.p_z) as fn(&Tracking) -> Stat),
            ("P_ydot", |t: &Tracking| t.p_ydot),
            ("P_a", |t: &Tracking| t.p_a),
        ]
        .into_iter()
        .enumerate()
        {
            let _ = write!(md, "| {} | {name} |", kind.name());
            for &t in terrains {
                let ours = get(&s[kind.name()][&t.to_string()]);
                let paper = match (col, t) {
                    (Some(c), 2..=7) => {
                        let (m, sd) = PAPER_TABLE_7[c][mi][t - 2];
                        format!("{m} ± {sd}")
                    }
                    _ => "-".into(),
                };
                let _ = write!(md, " {} ± {} / {paper} |", g3(ours.mean), g3(ours.std));
            }
            md.push('\n');
        }
    }
    md.push_str(&readings_markdown(models, terrains, s));
    md.push_str("\nRuns per cell: those with a flat-ground gait that finished every stride; falls and cells without a gait are counted apart:\n\n| model | terrain | runs | falls | no gait |\n|---|---|---|---|---|\n");
    for (kind, _) in models {
        for &t in terrains {
            let r = &s[kind.name()][&t.to_string()];
            let _ = writeln!(md, "| {} | {t} | {} | {} | {} |", kind.name(), r.runs, r.falls, r.no_gait);
        }
    }
    md
}

/// Mean P_z and P_a under each reading of eq. 44 (apex height from the datum or from the ground
/// below; fallen runs excluded or included), with the terrain of the lowest error: the paper's
/// Table 7 has terrain 6 lowest for every model and metric.
pub fn readings_markdown(models: &[(ModelKind, Model)], terrains: &[usize], s: &Summary) -> String {
    let mut md = String::from("\n**Readings of Table 7: mean P_z / mean P_a [%] per terrain, and the terrain where P_a is lowest (paper: terrain 6 for every model)**\n\n");
    md.push_str(&terrain_head(&["model", "reading"], terrains, &["lowest P_a"]));
    type Pick = fn(&Tracking) -> Metrics;
    let readings: [(&str, Pick); 4] = [
        ("datum, falls excluded (default)", |t| Metrics { p_z: t.p_z, p_ydot: t.p_ydot, p_a: t.p_a, runs: t.runs }),
        ("ground below, falls excluded", |t| t.readings.ground),
        ("datum, falls included", |t| t.readings.datum_with_falls),
        ("ground below, falls included", |t| t.readings.ground_with_falls),
    ];
    let lowest = |vals: &[(usize, f64)]| {
        vals.iter()
            .filter(|v| v.1.is_finite())
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or("-".into(), |v| v.0.to_string())
    };
    for (kind, _) in models {
        if let Some(c) = crate::commands::rough_sweep::paper_column(*kind) {
            let _ = write!(md, "| {} | paper |", kind.name());
            let vals: Vec<(usize, f64)> =
                terrains.iter().filter(|t| (2..=7).contains(*t)).map(|&t| (t, PAPER_TABLE_7[c][2][t - 2].0)).collect();
            for &t in terrains {
                match t {
                    2..=7 => {
                        let _ = write!(md, " {} / {} |", PAPER_TABLE_7[c][0][t - 2].0, PAPER_TABLE_7[c][2][t - 2].0);
                    }
                    _ => md.push_str(" - |"),
                }
            }
            let _ = writeln!(md, " {} |", lowest(&vals));
        }
        for (name, pick) in readings {
            let _ = write!(md, "| {} | {name} |", kind.name());
            let mut vals = Vec::new();
            for &t in terrains {
                let m = pick(&s[kind.name()][&t.to_string()]);
                vals.push((t, m.p_a.mean));
                let _ = write!(md, " {:.3} / {:.3} |", m.p_z.mean, m.p_a.mean);
            }
            let _ = writeln!(md, " {} |", lowest(&vals));
        }
    }
    md
}

/// A finished deadbeat sweep.
pub struct Finished {
    pub summary: Summary,
    /// The summary as JSON, with the ensemble statistics when asked for.
    pub json: serde_json::Value,
    pub terrains: Vec<usize>,
    pub markdown: String,
    pub files: Vec<std::path::PathBuf>,
}

pub fn run(args: &DeadbeatArgs) -> Result<()> {
    let Some(f) = execute(args)? else {
        if args.sweep.json {
            sweep_store::partial_json(&args.sweep.out)?;
        }
        return Ok(());
    };
    if args.sweep.json {
        outln!("{}", serde_json::to_string_pretty(&f.json)?);
    } else {
        outln!("{}", f.markdown);
        for p in f.files {
            outln!("  {}", p.display());
        }
    }
    Ok(())
}

/// Runs (or resumes, or merges) the sweep; `None` when this shard is done but others are missing.
pub fn execute(args: &DeadbeatArgs) -> Result<Option<Finished>> {
    let a = &args.sweep;
    let setup = a.setup("2-7")?;
    let terrains = setup.profiles()?;
    let options = Options::with_settings(setup.settings);
    let grid = setup.grid;
    let spec = setup.spec(a, "deadbeat", serde_json::json!({ "desired": args.desired.label() }));
    let t0 = Instant::now();
    let cell_rows = |profiles: &[(usize, hoplab::ground::Profile)], u: usize| {
        let ((kind, model), iz, ivy, target) = setup.unit(u);
        deadbeat_cell(*kind, model, Cell { iz, ivy, target }, profiles, &options, a.steps, args.desired.fixed())
    };
    let outcome = sweep_store::run_with_progress(&spec, a.threads, "deadbeat", |u| cell_rows(&terrains, u))?;
    let seconds = t0.elapsed().as_secs_f64();
    let rows: Vec<DeadbeatRow> = match outcome {
        Outcome::Complete(rows) => rows,
        Outcome::Partial { present, total } => {
            sweep_store::partial_note(&spec, seconds, present, total);
            return Ok(None);
        }
    };
    let kinds: Vec<ModelKind> = setup.models.iter().map(|m| m.0).collect();
    let summary = summarize(&kinds, &setup.terrains, &rows);
    let mut t = Table::default();
    let f =
        |g: &dyn Fn(&DeadbeatRow) -> Option<f64>| Column::F64(rows.iter().map(|r| g(r).unwrap_or(f64::NAN)).collect());
    let u = |g: &dyn Fn(&DeadbeatRow) -> usize| Column::U64(rows.iter().map(|r| g(r) as u64).collect());
    t.push("model", Column::Str(rows.iter().map(|r| Some(r.model.clone())).collect()));
    t.push("terrain", u(&|r| r.terrain));
    t.push("iz", u(&|r| r.iz));
    t.push("ivy", u(&|r| r.ivy));
    t.push("z", f(&|r| Some(r.z)));
    t.push("vy", f(&|r| Some(r.vy)));
    t.push("gait", Column::Bool(rows.iter().map(|r| r.gait).collect()));
    t.push("steps", u(&|r| r.steps));
    t.push("fall", Column::Str(rows.iter().map(|r| r.fall.clone()).collect()));
    t.push("p_z", f(&|r| r.p_z));
    t.push("p_ydot", f(&|r| r.p_ydot));
    t.push("p_a", f(&|r| r.p_a));
    t.push("p_z_ground", f(&|r| r.p_z_ground));
    t.push("p_a_ground", f(&|r| r.p_a_ground));
    t.push("evaluations_per_step", f(&|r| r.evaluations_per_step));
    let csv = a.out.join("deadbeat.csv");
    let parquet = a.out.join("deadbeat.parquet");
    t.write_csv(&csv)?;
    t.write_parquet(&parquet)?;
    let mut json = serde_json::to_value(&summary)?;
    if args.ensemble > 0 {
        let members =
            crate::ensemble::members(&setup, &spec, args.ensemble, args.seed, a.threads, cell_rows, |rows| {
                Ok(flat_table7(&summarize(&kinds, &setup.terrains, rows)))
            })?;
        crate::ensemble::statistics(&setup, &members, args.seed, |k| k.starts_with("p_"), paper_value, &mut json);
    }
    let mut md = format!(
        "# Deadbeat control on rough terrain (paper 2, Sect. 5.2)\n\n{} x {} cells, {} strides per run, desired apex: {}; the run that wrote this file took {seconds:.1} s (chunks already on disk are merged, not recomputed).\n\n{}",
        grid.nz,
        grid.nvy,
        a.steps,
        match args.desired {
            Desired::Initial => "each cell's own (the run starts on its flat-ground gait)".to_string(),
            Desired::Fixed(t) => format!("z_a = {}, ydot_a = {} for every cell (each run starts at its cell)", t.z, t.vy),
        },
        table7_markdown(&setup.models, &setup.terrains, &summary)
    );
    if args.ensemble > 0 {
        let fields = [("P_z mean", "p_z_mean"), ("P_ydot mean", "p_ydot_mean"), ("P_a mean", "p_a_mean")];
        md.push_str(&crate::ensemble::markdown(&setup, &json, &fields, |cell, f| {
            let (metric, _) = f.rsplit_once('_')?;
            cell[metric]["mean"].as_f64()
        }));
    }
    let tables = a.out.join("table7.md");
    sweep_store::write_atomic(&tables, md.as_bytes())?;
    let path = a.out.join("summary.json");
    sweep_store::write_atomic(&path, serde_json::to_string_pretty(&json)?.as_bytes())?;
    Ok(Some(Finished {
        summary,
        json,
        terrains: setup.terrains,
        markdown: md,
        files: vec![csv, parquet, tables, path],
    }))
}

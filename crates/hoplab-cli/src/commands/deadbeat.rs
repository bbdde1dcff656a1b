//! `hoplab deadbeat`: closed-loop apex tracking on rough terrain with the deadbeat controller of
//! paper 2, Sect. 5.2 (Fig. 13, Table 7). Every initial apex of the grid is also the desired apex
//! of its run; the controller inverts the flat-ground apex map at every apex.

use crate::args::SweepArgs;
use crate::sweep_store::{self, Outcome};
use crate::table::{Column, Table};
use anyhow::Result;
use clap::Args;
use hoplab::analysis::deadbeat::{deadbeat_cell, summarize, DeadbeatRow, Stat, Summary, Tracking, PAPER_TABLE_7};
use hoplab::analysis::fixed_point::Options;
use hoplab::analysis::rough_terrain::Cell;
use hoplab::models::{Model, ModelKind};
use std::fmt::Write as _;
use std::time::Instant;

#[derive(Debug, Args)]
pub struct DeadbeatArgs {
    #[command(flatten)]
    pub sweep: SweepArgs,
}

/// Table 7 as markdown: "ours mean ± std / paper mean ± std" per model, metric and terrain.
pub fn table7_markdown(models: &[(ModelKind, Model)], terrains: &[usize], s: &Summary) -> String {
    let mut md = String::from(
        "**Table 7: tracking error [%] of the apex states, mean ± std (hoplab / paper)**\n\n| model | metric |",
    );
    for t in terrains {
        let _ = write!(md, " terrain {t} |");
    }
    md.push_str("\n|---|---|");
    for _ in terrains {
        md.push_str("---|");
    }
    md.push('\n');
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
    md.push_str("\nRuns per cell: those with a flat-ground gait that finished every stride; falls and cells without a gait are counted apart:\n\n| model | terrain | runs | falls | no gait |\n|---|---|---|---|---|\n");
    for (kind, _) in models {
        for &t in terrains {
            let r = &s[kind.name()][&t.to_string()];
            let _ = writeln!(md, "| {} | {t} | {} | {} | {} |", kind.name(), r.runs, r.falls, r.no_gait);
        }
    }
    md
}

/// A finished deadbeat sweep.
pub struct Finished {
    pub summary: Summary,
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
        outln!("{}", serde_json::to_string_pretty(&f.summary)?);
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
    let spec = setup.spec(a, "deadbeat", serde_json::json!({}));
    let t0 = Instant::now();
    let outcome = sweep_store::run_with_progress(&spec, a.threads, "deadbeat", |u| {
        let ((kind, model), iz, ivy, desired) = setup.unit(u);
        deadbeat_cell(*kind, model, Cell { iz, ivy, target: desired }, &terrains, &options, a.steps)
    })?;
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
    t.push("evaluations_per_step", f(&|r| r.evaluations_per_step));
    let csv = a.out.join("deadbeat.csv");
    let parquet = a.out.join("deadbeat.parquet");
    t.write_csv(&csv)?;
    t.write_parquet(&parquet)?;
    let md = format!(
        "# Deadbeat control on rough terrain (paper 2, Sect. 5.2)\n\n{} x {} desired apexes, {} strides per run; the run that wrote this file took {seconds:.1} s (chunks already on disk are merged, not recomputed).\n\n{}",
        grid.nz,
        grid.nvy,
        a.steps,
        table7_markdown(&setup.models, &setup.terrains, &summary)
    );
    let tables = a.out.join("table7.md");
    sweep_store::write_atomic(&tables, md.as_bytes())?;
    let json = a.out.join("summary.json");
    sweep_store::write_atomic(&json, serde_json::to_string_pretty(&summary)?.as_bytes())?;
    Ok(Some(Finished { summary, terrains: setup.terrains, markdown: md, files: vec![csv, parquet, tables, json] }))
}

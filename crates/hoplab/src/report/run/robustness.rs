//! The robustness studies run into a folder (docs/robustness.md): viability (chunked over
//! states), basins (one gait, or every cell's gait chunked over cells, with paper 2's Remark 3)
//! and the MFPT.

use super::{chunked, finish, list, names, records, sorted, Front, Ran};
use crate::report::robustness::*;
use crate::study::executor::Outcome;
use crate::study::kinds::Kind;
use crate::study::robustness::{BasinsConfig, BasinsStudy, GaitBasin, MfptConfig, MfptCurve, MfptRow, ViabilityConfig};
use anyhow::{anyhow, bail, Result};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A viability chunk row: one state's next bins ("f" for a failed pair), space-separated in
/// action order.
#[derive(Debug, Serialize, Deserialize)]
struct StateRow {
    state: usize,
    bins: String,
}

/// The viable set, the kernel and the measure over the config's grids (chunked over states).
pub fn viability(config: &ViabilityConfig, dir: &Path, front: &Front) -> Result<Outcome<Ran>> {
    super::folder(dir)?;
    let study = config.build()?;
    let started = Instant::now();
    let chunk = front.chunk.unwrap_or(20);
    let manifest = serde_json::json!({ "command": Kind::Viability.name(), "hoplab": env!("CARGO_PKG_VERSION"), "config": config, "chunk": chunk });
    let dims = study.grids.states.len();
    let rows = |states: std::ops::Range<usize>, progress: &dyn Fn(usize)| {
        let rows: Vec<StateRow> = study
            .state_rows(states.clone())
            .into_iter()
            .zip(states)
            .map(|(row, s)| {
                let bins: Vec<String> = row
                    .into_iter()
                    .map(|t| t.next.map_or_else(|| "f".to_string(), |x| study.grids.bin(&x[..dims]).to_string()))
                    .collect();
                StateRow { state: s, bins: bins.join(" ") }
            })
            .collect();
        progress(rows.len());
        rows
    };
    let units = study.grids.n_states();
    let rows = complete!(chunked(front, dir, Kind::Viability, units, chunk, "states", |e, s| {
        e.run_blocks(s, &manifest, units, rows)
    })?);
    let mut bins = Vec::with_capacity(study.grids.n_pairs());
    for r in &rows {
        for b in r.bins.split(' ') {
            bins.push(if b == "f" {
                None
            } else {
                Some(b.parse::<u32>().map_err(|_| anyhow!("chunk row {}: {b:?} is not a bin", r.state))?)
            });
        }
    }
    if bins.len() != study.grids.n_pairs() {
        bail!(
            "{}: the chunks hold {} pairs, the grid {}: remove the folder and run again",
            dir.display(),
            bins.len(),
            study.grids.n_pairs()
        );
    }
    let report = study.finish_bins(config.model, bins);
    let seconds = started.elapsed().as_secs_f64();
    let files = write_viability(front.output, &report, dir)?;
    #[derive(Serialize)]
    struct Summary<'a, S> {
        config: &'a ViabilityConfig,
        files: Vec<PathBuf>,
        seconds: f64,
        summary: &'a S,
    }
    let summary = Summary { config, files: names(dir, &files), seconds, summary: &report.summary };
    let s = &report.summary;
    let mut text = format!(
        "{} pairs ({} states x {} actions) in {seconds:.1} s: failed {:.2} %, viable {:.2} %, kernel {:.2} % of the states (mean S_M there {:.3})\n",
        s.pairs,
        s.states,
        s.actions,
        100.0 * s.failed_share,
        100.0 * s.viable_share,
        100.0 * s.kernel_share,
        s.kernel_mean_measure
    );
    list(&mut text, &files);
    finish(dir, sorted(&summary)?, text)
}

/// Basins of attraction: of one gait (no `cells` grid), or of every cell's gait of the grid
/// (chunked over cells), with Remark 3 against a rough sweep's rows when `rough` names its
/// folder or table.
pub fn basins(config: &BasinsConfig, rough: Option<&Path>, dir: &Path, front: &Front) -> Result<Outcome<Ran>> {
    super::folder(dir)?;
    let study = config.build()?;
    let started = Instant::now();
    if config.cells.is_none() {
        if rough.is_some() {
            bail!("rough-sweep needs cells (the grid of the sweep)");
        }
        return single(&study, dir, front, started);
    }
    let (gaits, rows) = match rough {
        Some(p) => {
            let (g, r) = read_rough(p, study.kind)?;
            (Some(g), r)
        }
        None => (None, Vec::new()),
    };
    if let Some(g) = &gaits {
        if let Some(&(iz, ivy, _)) = study.gaits.iter().find(|(iz, ivy, _)| !g.contains_key(&(*iz, *ivy))) {
            bail!("the rough sweep has no row for cell ({iz}, {ivy}): give the sweep of the same cells grid");
        }
    }
    let chunk = front.chunk.unwrap_or(50);
    let manifest = serde_json::json!({ "command": Kind::Basins.name(), "hoplab": env!("CARGO_PKG_VERSION"), "config": config, "gaits_from": rough.map(|p| p.display().to_string()), "chunk": chunk });
    let cell = |i: usize| {
        let (iz, ivy, _) = study.gaits[i];
        let row = match gaits.as_ref().map(|g| g[&(iz, ivy)]) {
            Some(None) => study.no_gait(i),
            Some(given) => study.basin_of(i, given).0,
            None => study.basin_of(i, None).0,
        };
        vec![CellRow::from(&row)]
    };
    let units = study.gaits.len();
    let cell_rows =
        complete!(chunked(front, dir, Kind::Basins, units, chunk, "cells", |e, s| e.run(s, &manifest, units, cell))?);
    let cells: Vec<GaitBasin> = cell_rows.into_iter().map(CellRow::into_basin).collect();
    let mut files = write_map(front.output, &study, &cells, dir)?;
    let with_gait: Vec<&GaitBasin> = cells.iter().filter(|c| c.control.is_some()).collect();
    let mean_share = with_gait.iter().map(|c| c.share).sum::<f64>() / with_gait.len().max(1) as f64;
    let correlations = (!rows.is_empty()).then(|| remark3(study.kind, &cells, &rows));
    if let Some(c) = &correlations {
        files.extend(write_remark3(study.kind, c, dir)?);
    }
    let seconds = started.elapsed().as_secs_f64();
    #[derive(Serialize)]
    struct Summary<'a> {
        cells: usize,
        cells_with_gait: usize,
        files: Vec<PathBuf>,
        mean_share: f64,
        model: &'a str,
        remark3: &'a Option<Vec<Remark3>>,
        rule: &'a crate::analysis::robustness::basins::BasinRule,
        seconds: f64,
        states_per_gait: usize,
    }
    let summary = Summary {
        cells: cells.len(),
        cells_with_gait: with_gait.len(),
        files: names(dir, &files),
        mean_share,
        model: study.kind.name(),
        remark3: &correlations,
        rule: &study.rule,
        seconds,
        states_per_gait: study.states.len(),
    };
    let mut text = String::new();
    writeln!(text, "{}: {} cells, {} with a gait, mean basin share {:.4} ({} initial states each, {} strides, tolerance {}); {seconds:.1} s", study.kind.name(), cells.len(), with_gait.len(), mean_share, study.states.len(), study.rule.strides, study.rule.tolerance)?;
    for l in correlations.iter().flatten() {
        writeln!(
            text,
            "  Remark 3, basin of {}, terrain {}: rho {:.3} [{:.3}, {:.3}] over {} cells",
            l.basin,
            l.terrain.map_or("all (count)".into(), |t| t.to_string()),
            l.correlation.rho,
            l.correlation.low,
            l.correlation.high,
            l.correlation.n
        )?;
    }
    list(&mut text, &files);
    finish(dir, sorted(&summary)?, text)
}

/// Remark 3's correlations as remark3.json and a markdown table.
fn write_remark3(kind: crate::models::ModelKind, c: &[Remark3], dir: &Path) -> Result<Vec<PathBuf>> {
    let json = dir.join("remark3.json");
    crate::report::output::text(&json, &serde_json::to_string_pretty(c)?)?;
    let md = crate::report::robustness::remark3_markdown(kind, c);
    let md_path = dir.join("remark3.md");
    crate::report::output::text(&md_path, &md)?;
    Ok(vec![json, md_path])
}

/// One gait's basin: per initial state, where it went; a picture of the basin.
fn single(study: &BasinsStudy, dir: &Path, front: &Front, started: Instant) -> Result<Outcome<Ran>> {
    let (row, basin) = front.exec.install(|| study.basin_of(0, None))?;
    let (_, _, target) = study.gaits[0];
    let Some(basin) = basin else {
        bail!("no flat-ground gait of {} through (z = {}, vy = {}): choose another apex (hoplab fixed-point lists the gaits)", study.kind.name(), target.z, target.vy);
    };
    let files = write_single(front.output, study, &basin, dir)?;
    let n = study.states.len();
    let seconds = started.elapsed().as_secs_f64();
    #[derive(Serialize)]
    struct Summary<'a> {
        fell_share: f64,
        files: Vec<PathBuf>,
        gait: &'a GaitBasin,
        model: &'a str,
        rule: &'a crate::analysis::robustness::basins::BasinRule,
        seconds: f64,
        share: f64,
        states: usize,
    }
    let summary = Summary {
        fell_share: basin.fell_share,
        files: names(dir, &files),
        gait: &row,
        model: study.kind.name(),
        rule: &study.rule,
        seconds,
        share: basin.share,
        states: n,
    };
    let mut text = format!(
        "{}: basin of the gait at (z {}, vy {}) holds {:.2} % of {n} initial states ({:.2} % fell); {seconds:.1} s\n",
        study.kind.name(),
        target.z,
        target.vy,
        100.0 * basin.share,
        100.0 * basin.fell_share
    );
    list(&mut text, &files);
    finish(dir, sorted(&summary)?, text)
}

/// An MFPT unit's record: its row and its curves over the mesh.
#[derive(Debug, Serialize, Deserialize)]
struct MfptUnit {
    row: MfptRow,
    curve: MfptCurve,
}

/// The mean first-passage time of the conservative SLIP under ground noise: chain, lambda_2 and
/// Monte Carlo per noise level and policy, chunked over (sigma, policy) units.
pub fn mfpt(config: &MfptConfig, dir: &Path, front: &Front) -> Result<Outcome<Ran>> {
    super::folder(dir)?;
    let setup = config.setup()?;
    let started = Instant::now();
    let units = complete!(records(front, dir, Kind::Mfpt, config, config.units(), "policies", |u| {
        let (row, curve) = config.unit(&setup, u, &|stage| front.progress.message(stage))?;
        Ok(vec![MfptUnit { row, curve }])
    })?);
    let (rows, curves): (Vec<MfptRow>, Vec<MfptCurve>) = units.into_iter().map(|u| (u.row, u.curve)).unzip();
    let report = setup.report(rows, curves);
    let seconds = started.elapsed().as_secs_f64();
    let files = write_mfpt(front.output, &report, dir)?;
    #[derive(Serialize)]
    struct Summary<'a, R: Serialize> {
        config: &'a MfptConfig,
        energy: f64,
        files: Vec<PathBuf>,
        mesh: &'a R,
        rows: &'a [crate::study::robustness::MfptRow],
        seconds: f64,
        theta_fixed: f64,
    }
    let summary = Summary {
        config,
        energy: report.energy,
        files: names(dir, &files),
        mesh: &report.mesh,
        rows: &report.rows,
        seconds,
        theta_fixed: report.theta_fixed,
    };
    let mut text = String::new();
    writeln!(text, "conservative SLIP at E = {:.4}, start apex ({}, {}), fixed theta {:.6} rad; mesh {} nodes x {} ground cells; {seconds:.1} s", report.energy, config.z, config.vy, report.theta_fixed, report.mesh.nodes, report.mesh.cells)?;
    writeln!(
        text,
        "| sigma | policy | MFPT (chain) | 1/(1-lambda_2) | MFPT (2x span) | Monte Carlo mean [95 % interval] | agrees | log10 change (2x mesh) |"
    )?;
    writeln!(text, "|---|---|---|---|---|---|---|---|")?;
    let short = |v: f64| if v < 1e6 { format!("{v:.4}") } else { format!("{v:.4e}") };
    for r in &report.rows {
        let mc = r.monte_carlo.map_or("-".into(), |m| {
            format!(
                "{:.4} [{:.4}, {:.4}]{}",
                m.mean,
                m.low,
                m.high,
                if m.censored > 0 { format!(" ({} censored)", m.censored) } else { String::new() }
            )
        });
        writeln!(
            text,
            "| {} | {} | {} | {} | {} | {mc} | {} | {} |",
            r.sigma,
            r.policy.name(),
            match r.unresolved {
                None => short(r.mfpt),
                Some(why) => format!("{:.4e} (unresolved: {})", r.mfpt, why.describe()),
            },
            short(r.mfpt_from_lambda2),
            short(r.mfpt_span2),
            r.agrees.map_or("-".into(), |a| a.to_string()),
            r.log10_change.map_or("-".into(), |c| format!("{c:.4}"))
        )?;
    }
    list(&mut text, &files);
    finish(dir, sorted(&summary)?, text)
}

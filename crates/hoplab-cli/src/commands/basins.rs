//! `hoplab basins`: basins of attraction of paper 2's gaits under their fixed control, for one
//! gait (its basin over a grid of initial apex states) or for every cell's gait of the Fig. 6/7
//! grid (the basin share as a map, chunked and resumable like the sweeps), and paper 2's Remark 3
//! tested on its own data: the rank correlation between a cell's basin share and its survival of
//! Table 4's rough terrains (robust reading) from a rough-sweep's rows.

use crate::table::Files;
use anyhow::{anyhow, bail, Result};
use clap::Args;
use hoplab::analysis::robustness::basins::BasinRule;
use hoplab::models::ModelKind;
use hoplab::report::robustness::*;
use hoplab::study::grid::AxisSpec;
use hoplab::study::kinds::Kind;
use hoplab::study::robustness::{BasinsConfig, BasinsStudy, GaitBasin};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Debug, Args)]
pub struct BasinsArgs {
    /// Model: slip (basins on the gait's energy level), td-slip or md-slip (damping --c).
    #[arg(long, value_parser = crate::args::model_parser(), default_value = "td-slip")]
    pub model: ModelKind,
    #[arg(long, default_value_t = 36.0)]
    pub k: f64,
    #[arg(long, allow_negative_numbers = true)]
    pub c: Option<f64>,
    #[arg(long, default_value_t = 1e-10)]
    pub rtol: f64,
    /// The gait's apex (one gait). Default 1.8, 1.0 (a stable TD-SLIP gait) unless --cells is given.
    #[arg(long)]
    pub z: Option<f64>,
    #[arg(long)]
    pub vy: Option<f64>,
    /// Every cell's gait of the Fig. 6/7 grid, as NZxNVY over z in [1.01, 2], ydot in [0.032, 3.2].
    #[arg(long)]
    pub cells: Option<String>,
    /// Initial states (FROM:TO:N or a list): z_a and ydot_a for td-slip and md-slip (default 10 x
    /// 10 over the paper's domain), normalised heights s for slip (default 40 over [0.1, 0.99]).
    #[arg(long)]
    pub states_z: Option<String>,
    #[arg(long)]
    pub states_vy: Option<String>,
    #[arg(long)]
    pub states_s: Option<String>,
    /// N: strides from every state.
    #[arg(long, default_value_t = 100)]
    pub strides: usize,
    /// Distance from the gait's apex that counts as arrived (Table 6's threshold).
    #[arg(long, default_value_t = 1e-4)]
    pub tolerance: f64,
    /// With --cells: a rough-sweep.csv of the same grid. Its gaits are used (no new search), and
    /// the Remark 3 correlations are written to remark3.{json,md}.
    #[arg(long)]
    pub rough_sweep: Option<PathBuf>,
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long)]
    pub resume: bool,
    #[arg(long)]
    pub shard: Option<String>,
    /// Cells per chunk file (with --cells).
    #[arg(long, default_value_t = 50)]
    pub chunk: usize,
    #[arg(long)]
    pub threads: Option<usize>,
    #[arg(long)]
    pub json: bool,
}

impl BasinsArgs {
    pub fn config(&self) -> Result<BasinsConfig> {
        let axis = |name: &'static str, s: &Option<String>| {
            s.as_deref().map(|t| AxisSpec::parse(name, t).map_err(|e| anyhow!("--{e}"))).transpose()
        };
        let cells = self.cells.as_deref().map(crate::args::parse_grid).transpose()?.map(|g| (g.nz, g.nvy));
        let (z, vy) = match (self.z, self.vy, cells) {
            (None, None, None) => (Some(1.8), Some(1.0)),
            (z, vy, _) => (z, vy),
        };
        Ok(BasinsConfig {
            kind: None,
            title: None,
            model: self.model,
            k: self.k,
            c: self.c,
            rtol: self.rtol,
            z,
            vy,
            cells,
            states_z: axis("states-z", &self.states_z)?,
            states_vy: axis("states-vy", &self.states_vy)?,
            states_s: axis("states-s", &self.states_s)?,
            rule: BasinRule { strides: self.strides, tolerance: self.tolerance },
        })
    }
}

pub fn run(a: &BasinsArgs) -> Result<()> {
    let config = a.config()?;
    run_config(&config, &a.out, a.rough_sweep.as_deref(), a.resume, a.shard.as_deref(), a.chunk, a.threads, a.json)
}

#[allow(clippy::too_many_arguments)]
pub fn run_config(
    config: &BasinsConfig,
    out: &Path,
    rough: Option<&Path>,
    resume: bool,
    shard: Option<&str>,
    chunk: usize,
    threads: Option<usize>,
    json: bool,
) -> Result<()> {
    let study = config.build().map_err(|e| anyhow!("--{e}"))?;
    std::fs::create_dir_all(out)?;
    let started = Instant::now();
    if config.cells.is_none() {
        if rough.is_some() {
            bail!("--rough-sweep needs --cells (the grid of the sweep)");
        }
        return single(&study, out, threads, json, started);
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
            bail!("--rough-sweep has no row for cell ({iz}, {ivy}): give the sweep of the same --cells grid");
        }
    }
    let run = crate::sweep_store::Run {
        name: Kind::Basins.name(),
        out,
        resume,
        shard: shard.map(crate::sweep_store::parse_shard).transpose()?,
        threads,
    };
    let manifest = serde_json::json!({ "command": Kind::Basins.name(), "hoplab": env!("CARGO_PKG_VERSION"), "config": config, "gaits_from": rough.map(|p| p.display().to_string()), "chunk": chunk });
    let outcome = run.units(&manifest, study.gaits.len(), chunk, |i| {
        let (iz, ivy, _) = study.gaits[i];
        let row = match gaits.as_ref().map(|g| g[&(iz, ivy)]) {
            Some(None) => study.no_gait(i),
            Some(given) => study.basin_of(i, given).0,
            None => study.basin_of(i, None).0,
        };
        vec![CellRow::from(&row)]
    })?;
    let Some(cell_rows) = outcome else {
        return if json { crate::sweep_store::partial_json(out) } else { Ok(()) };
    };
    let cells: Vec<GaitBasin> = cell_rows.into_iter().map(CellRow::into_basin).collect();
    let mut files = write_map(&Files, &study, &cells, out)?;
    let with_gait: Vec<&GaitBasin> = cells.iter().filter(|c| c.control.is_some()).collect();
    let mean_share = with_gait.iter().map(|c| c.share).sum::<f64>() / with_gait.len().max(1) as f64;
    let correlations = (!rows.is_empty()).then(|| remark3(study.kind, &cells, &rows));
    if let Some(c) = &correlations {
        let p = out.join("remark3.json");
        std::fs::write(&p, serde_json::to_string_pretty(c)?)?;
        files.push(p);
        let mut md = format!("**Paper 2, Remark 3, on its own data: basin share of each cell's gait against surviving Table 4's rough terrains (robust reading), {}**\n\nSpearman's rho over the cells with a gait, 95 % interval (Fisher's z, variance 1.06 / (n - 3)).\n\nBasin of the gait: initial states that come to the gait's apex (to the tolerance); of any periodic gait: those that end on one (the gait's family, for MD-SLIP's symmetric gaits).\n\n| basin | terrain | n | rho | 95 % interval | survived [%] | mean share, survivors | mean share, fallen |\n|---|---|---|---|---|---|---|---|\n", study.kind.name());
        for l in c {
            md.push_str(&format!(
                "| {} | {} | {} | {:.3} | [{:.3}, {:.3}] | {:.2} | {:.3} | {:.3} |\n",
                l.basin,
                l.terrain.map_or("terrains survived (0-6)".into(), |t| t.to_string()),
                l.correlation.n,
                l.correlation.rho,
                l.correlation.low,
                l.correlation.high,
                l.survived_pct,
                l.mean_share_survivors,
                l.mean_share_fallen
            ));
        }
        let p = out.join("remark3.md");
        std::fs::write(&p, md)?;
        files.push(p);
    }
    let seconds = started.elapsed().as_secs_f64();
    let summary = serde_json::json!({
        "model": study.kind.name(), "cells": cells.len(), "cells_with_gait": with_gait.len(), "mean_share": mean_share,
        "states_per_gait": study.states.len(), "rule": study.rule, "remark3": correlations, "seconds": seconds, "files": files,
    });
    std::fs::write(out.join("summary.json"), serde_json::to_string_pretty(&summary)?)?;
    if json {
        outln!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        outln!("{}: {} cells, {} with a gait, mean basin share {:.4} ({} initial states each, {} strides, tolerance {}); {seconds:.1} s", study.kind.name(), cells.len(), with_gait.len(), mean_share, study.states.len(), study.rule.strides, study.rule.tolerance);
        if let Some(c) = &correlations {
            for l in c {
                outln!(
                    "  Remark 3, basin of {}, terrain {}: rho {:.3} [{:.3}, {:.3}] over {} cells",
                    l.basin,
                    l.terrain.map_or("all (count)".into(), |t| t.to_string()),
                    l.correlation.rho,
                    l.correlation.low,
                    l.correlation.high,
                    l.correlation.n
                );
            }
        }
        for f in &files {
            outln!("  {}", f.display());
        }
    }
    Ok(())
}

/// One gait's basin: per initial state, where it went; a picture of the basin.
fn single(study: &BasinsStudy, out: &Path, threads: Option<usize>, json: bool, started: Instant) -> Result<()> {
    let exec = hoplab::study::Executor { threads, ..Default::default() };
    let (row, basin) = exec.install(|| study.basin_of(0, None))?;
    let (_, _, target) = study.gaits[0];
    let Some(basin) = basin else {
        bail!("no flat-ground gait of {} through (z = {}, vy = {}): choose another apex (hoplab fixed-point lists the gaits)", study.kind.name(), target.z, target.vy);
    };
    let files = write_single(&Files, study, &basin, out)?;
    let n = study.states.len();
    let seconds = started.elapsed().as_secs_f64();
    let summary = serde_json::json!({ "model": study.kind.name(), "gait": row, "share": basin.share, "fell_share": basin.fell_share, "states": n, "rule": study.rule, "seconds": seconds, "files": files });
    std::fs::write(out.join("summary.json"), serde_json::to_string_pretty(&summary)?)?;
    if json {
        outln!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        outln!(
            "{}: basin of the gait at (z {}, vy {}) holds {:.2} % of {n} initial states ({:.2} % fell); {seconds:.1} s",
            study.kind.name(),
            target.z,
            target.vy,
            100.0 * basin.share,
            100.0 * basin.fell_share
        );
        for f in &files {
            outln!("  {}", f.display());
        }
    }
    Ok(())
}

//! `hoplab stability-map`: periodic gaits and their stability over a grid of apex states
//! (paper 2, Figs. 5-7), as CSV/Parquet tables and PNG/SVG maps.

use crate::args::LegArgs;
use crate::plot;
use crate::table::Files;
use anyhow::{Context, Result};
use clap::Args;
use hoplab::analysis::gaits::fixed_point::Options;
use hoplab::analysis::gaits::stability_map::stable_share;
use hoplab::models::{Model, ModelKind};
use hoplab::report::maps::{compute, versus_heatmap, write, ModelMap};
use hoplab::study::gaits::StabilityMapConfig;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct StabilityMapArgs {
    #[command(flatten)]
    pub leg: LegArgs,
    /// A second model to compare with, cell by cell (paper 2, Fig. 6: slip vs md-slip; Fig. 7:
    /// td-slip vs md-slip). It uses the same k, and its own default damping unless --c is given.
    #[arg(long, value_parser = crate::args::model_parser())]
    pub versus: Option<ModelKind>,
    /// Grid as NZxNVY: NZ apex heights in [z-min, z-max] by NVY apex speeds in [vy-min, vy-max].
    #[arg(long, default_value = "100x100")]
    pub grid: String,
    /// Lowest apex height z_a of the grid, in leg rest lengths (at least 1; paper 2 uses [1, 2]).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub z_min: f64,
    /// Highest apex height z_a of the grid.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub z_max: f64,
    /// Lowest apex speed ydot_a of the grid, in sqrt(g r0) (paper 2 uses [0, 3.2]).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub vy_min: f64,
    /// Highest apex speed ydot_a of the grid.
    #[arg(long, default_value_t = 3.2, allow_negative_numbers = true)]
    pub vy_max: f64,
    /// Worker threads (default: all cores). The result does not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Print one JSON object (each model's cells, stable share and files) instead of text; it is
    /// also written to OUT/summary.json.
    #[arg(long)]
    pub json: bool,
}

/// One model's line of the summary.
#[derive(Debug, serde::Serialize)]
struct MapSummary {
    model: &'static str,
    c: f64,
    cells: usize,
    stable_pct: f64,
    seconds: f64,
}

impl StabilityMapArgs {
    /// The study the flags describe.
    pub fn config(&self) -> Result<StabilityMapConfig> {
        Ok(StabilityMapConfig {
            kind: None,
            title: None,
            description: None,
            model: self.leg.model,
            versus: self.versus,
            k: self.leg.k,
            c: self.leg.c,
            rtol: self.leg.rtol,
            grid: self.grid.parse().map_err(|e: hoplab::params::ParamError| anyhow::anyhow!("--{e}"))?,
            z_min: self.z_min,
            z_max: self.z_max,
            vy_min: self.vy_min,
            vy_max: self.vy_max,
        })
    }
}

pub fn run(args: &StabilityMapArgs) -> Result<()> {
    run_config(&args.config()?, &args.out, args.threads, args.json)
}

/// The command's work for a config (flags or a scenario file).
pub fn run_config(config: &StabilityMapConfig, out: &Path, threads: Option<usize>, json: bool) -> Result<()> {
    config.validate().map_err(crate::args::flag_error)?;
    let grid = config.grid().map_err(crate::args::flag_error)?;
    let (model, c, settings) =
        hoplab::study::gaits::leg(config.model, config.k, config.c, config.rtol).map_err(crate::args::flag_error)?;
    let kind = config.model;
    // Fail on an unwritable folder before the long computation.
    std::fs::create_dir_all(out).with_context(|| format!("--out {}: cannot create the folder", out.display()))?;
    let probe = out.join(".hoplab-write-test");
    std::fs::write(&probe, b"").with_context(|| format!("--out {}: the folder is not writable", out.display()))?;
    let _ = std::fs::remove_file(&probe);
    let options = Options::with_settings(settings);
    let exec = hoplab::study::Executor { threads, ..Default::default() };
    let versus = match config.versus {
        Some(vk) => {
            let vc = hoplab::experiment::versus_c(vk, config.c);
            Some((vk, Model::new(vk, config.k, vc).map_err(|e| anyhow::anyhow!("--versus: {e}"))?, vc))
        }
        None => None,
    };
    let mut files = Vec::new();
    let mut maps = Vec::new();
    // Compute, write and report one model's map.
    let mut map_of = |kind: ModelKind, model: &Model, c: f64| -> Result<ModelMap> {
        let bar = crate::output::progress_bar(grid.cells() as u64, kind.name(), "cells");
        let m = exec.install(|| compute(kind, model, c, &grid, &options, &|| bar.inc(1)))??;
        bar.finish_and_clear();
        errln!(
            "{}: {} cells in {:.2} s ({:.3} ms per cell)",
            kind,
            m.cells.len(),
            m.seconds,
            m.seconds * 1e3 / m.cells.len() as f64
        );
        files.extend(write(&Files, out, &grid, &m)?);
        let (share, n) = (100.0 * stable_share(&m.cells), m.cells.len());
        if !json {
            outln!("{}: {share:.1}% of {n} cells stable ({:.2} s)", kind.name(), m.seconds);
        }
        maps.push(MapSummary { model: kind.name(), c, cells: n, stable_pct: share, seconds: m.seconds });
        Ok(m)
    };
    let first = map_of(kind, &model, c)?;
    if let Some((vk, vm, vc)) = versus {
        let second = map_of(vk, &vm, vc)?;
        let stem = format!("{}-vs-{}", kind.name(), vk.name());
        files.extend(plot::save_heatmap(out, &stem, &versus_heatmap(&grid, &first, &second), (1000, 650))?);
    }
    let summary = serde_json::json!({ "grid": grid, "maps": maps, "files": files });
    let text = serde_json::to_string_pretty(&summary)?;
    crate::sweep_store::write_atomic(&out.join("summary.json"), text.as_bytes())?;
    if json {
        outln!("{text}");
    } else {
        for f in files {
            outln!("  {}", f.display());
        }
    }
    Ok(())
}

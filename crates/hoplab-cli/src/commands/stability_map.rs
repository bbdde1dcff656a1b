//! `hoplab stability-map`: periodic gaits and their stability over a grid of apex states
//! (paper 2, Figs. 5-7), as CSV/Parquet tables and PNG/SVG maps; chunked over cells, resumable
//! and shardable.

use crate::args::LegArgs;
use anyhow::{Context, Result};
use clap::Args;
use hoplab::models::ModelKind;
use hoplab::study::gaits::StabilityMapConfig;
use std::path::PathBuf;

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
    /// Output folder (tables, maps, summary.json, chunks/).
    #[arg(long)]
    pub out: PathBuf,
    /// Continue an interrupted map in --out (or merge the chunks of finished shards).
    #[arg(long)]
    pub resume: bool,
    /// Compute only shard i of N (0 <= i < N).
    #[arg(long)]
    pub shard: Option<String>,
    /// Cells per chunk file.
    #[arg(long, default_value_t = 100)]
    pub chunk: usize,
    /// Print one JSON object (each model's cells, stable share and files) instead of text; it is
    /// also written to OUT/summary.json.
    #[arg(long)]
    pub json: bool,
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
    let config = args.config()?;
    config.validate().map_err(crate::args::flag_error)?;
    config.grid().map_err(crate::args::flag_error)?;
    let run = crate::sweep_store::Run::flags(&args.out, args.resume, args.shard.as_deref(), args.threads)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("--out {}: cannot create the folder", args.out.display()))?;
    run.report(Some(args.chunk), args.json, |f| hoplab::report::run::stability_map(&config, &args.out, f))
}

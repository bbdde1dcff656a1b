//! `hoplab basins`: basins of attraction of paper 2's gaits under their fixed control, for one
//! gait (its basin over a grid of initial apex states) or for every cell's gait of the Fig. 6/7
//! grid (the basin share as a map, chunked and resumable like the sweeps), and paper 2's Remark 3
//! tested on its own data: the rank correlation between a cell's basin share and its survival of
//! Table 4's rough terrains (robust reading) from a rough-sweep's rows.

use anyhow::{anyhow, Result};
use clap::Args;
use hoplab::analysis::robustness::basins::BasinRule;
use hoplab::models::ModelKind;
use hoplab::study::grid::AxisSpec;
use hoplab::study::robustness::BasinsConfig;
use std::path::PathBuf;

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
    config.build().map_err(|e| anyhow!("--{e}"))?;
    let run = crate::sweep_store::Run::flags(&a.out, a.resume, a.shard.as_deref(), a.threads)?;
    let rough = a.rough_sweep.as_deref();
    run.report(Some(a.chunk), a.json, |f| hoplab::report::run::basins(&config, rough, &a.out, f))
}

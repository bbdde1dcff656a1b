//! `hoplab viability`: the viable set Q_V, the viability kernel S_V and the measure S_M of a
//! SLIP-family return map over a state x action grid (vibly's definitions; docs/robustness.md).
//! Chunked over states like the sweeps: resumable and shardable.

use anyhow::{anyhow, Result};
use clap::Args;
use hoplab::models::ModelKind;
use hoplab::study::grid::AxisSpec;
use hoplab::study::robustness::ViabilityConfig;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct ViabilityArgs {
    /// Model (slip: the conservative SLIP on vibly's normalised height when --energy is given).
    #[arg(long, value_parser = crate::args::model_parser(), default_value = "slip")]
    pub model: ModelKind,
    /// Leg stiffness k (non-dimensional). Default: vibly's 8200 / (80 * 9.81) with the default
    /// SLIP set-up, else paper 2's 36.
    #[arg(long, allow_negative_numbers = true)]
    pub k: Option<f64>,
    /// Leg damping c (the model's default when absent).
    #[arg(long, allow_negative_numbers = true)]
    pub c: Option<f64>,
    /// Integrator tolerance.
    #[arg(long, default_value_t = 1e-12)]
    pub rtol: f64,
    /// The conservative SLIP's energy E = z + ydot^2 / 2 (states: s = z / E). Without any state
    /// axis, the slip model runs vibly's regression set-up (E = 0.85 + 5.5^2 / 19.62).
    #[arg(long)]
    pub energy: Option<f64>,
    /// Normalised heights s as FROM:TO:N or a list (with --energy).
    #[arg(long)]
    pub s: Option<String>,
    /// Apex heights z_a (FROM:TO:N or a list), with --vy: the (z, ydot) state grid.
    #[arg(long)]
    pub z: Option<String>,
    /// Apex speeds ydot_a.
    #[arg(long)]
    pub vy: Option<String>,
    /// Touchdown angles [rad] (default: vibly's -10 to 70 degrees, 161 values).
    #[arg(long, allow_hyphen_values = true)]
    pub theta: Option<String>,
    /// TD-SLIP's torque parameter alpha as an action axis.
    #[arg(long, allow_hyphen_values = true)]
    pub alpha: Option<String>,
    /// MD-SLIP's C0 and C1 as action axes.
    #[arg(long, allow_hyphen_values = true)]
    pub c0: Option<String>,
    #[arg(long, allow_hyphen_values = true)]
    pub c1: Option<String>,
    /// Output folder (summary.json, states.csv/.parquet, pairs.parquet, plots, chunks/).
    #[arg(long)]
    pub out: PathBuf,
    /// Continue an interrupted study in --out.
    #[arg(long)]
    pub resume: bool,
    /// Compute only shard i of N (0 <= i < N).
    #[arg(long)]
    pub shard: Option<String>,
    /// States per chunk file.
    #[arg(long, default_value_t = 20)]
    pub chunk: usize,
    /// Worker threads (default: all cores). The result does not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

fn axis(name: &'static str, s: &Option<String>) -> Result<Option<AxisSpec>> {
    s.as_deref().map(|t| AxisSpec::parse(name, t).map_err(|e| anyhow!("--{e}"))).transpose()
}

impl ViabilityArgs {
    /// The config these flags describe.
    pub fn config(&self) -> Result<ViabilityConfig> {
        let kind = self.model;
        let no_states = self.energy.is_none() && self.s.is_none() && self.z.is_none() && self.vy.is_none();
        if kind == ModelKind::Slip && no_states {
            let mut c = ViabilityConfig::vibly_slip();
            c.rtol = self.rtol;
            if let Some(k) = self.k {
                c.k = k;
            }
            if let Some(t) = axis("theta", &self.theta)? {
                c.theta = t;
            }
            return Ok(c);
        }
        Ok(ViabilityConfig {
            kind: None,
            title: None,
            model: kind,
            k: self.k.unwrap_or(hoplab::experiment::DEFAULT_K),
            c: self.c,
            rtol: self.rtol,
            energy: self.energy,
            s: axis("s", &self.s)?,
            z: axis("z", &self.z)?,
            vy: axis("vy", &self.vy)?,
            theta: axis("theta", &self.theta)?
                .ok_or_else(|| anyhow!("--theta: give the touchdown angles, e.g. 0.1:0.8:40"))?,
            alpha: axis("alpha", &self.alpha)?,
            c0: axis("c0", &self.c0)?,
            c1: axis("c1", &self.c1)?,
        })
    }
}

pub fn run(a: &ViabilityArgs) -> Result<()> {
    let config = a.config()?;
    config.build().map_err(|e| anyhow!("--{e}"))?;
    let run = crate::sweep_store::Run::flags(&a.out, a.resume, a.shard.as_deref(), a.threads)?;
    run.report(Some(a.chunk), a.json, |f| hoplab::report::run::viability(&config, &a.out, f))
}

//! `hoplab viability`: the viable set Q_V, the viability kernel S_V and the measure S_M of a
//! SLIP-family return map over a state x action grid (vibly's definitions; docs/robustness.md).
//! Chunked over states like the sweeps: resumable and shardable.

use crate::table::Files;
use anyhow::{anyhow, Result};
use clap::Args;
use hoplab::models::ModelKind;
use hoplab::report::robustness::*;
use hoplab::study::grid::AxisSpec;
use hoplab::study::kinds::Kind;
use hoplab::study::robustness::ViabilityConfig;
use std::path::{Path, PathBuf};
use std::time::Instant;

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

/// A chunk row: one state's next bins ("f" for a failed pair), space-separated in action order.
#[derive(Debug, serde::Serialize, serde::Deserialize)]
struct StateRow {
    state: usize,
    bins: String,
}

pub fn run(a: &ViabilityArgs) -> Result<()> {
    let config = a.config()?;
    run_config(&config, &a.out, a.resume, a.shard.as_deref(), a.chunk, a.threads, a.json)
}

/// Runs a viability config into `out` (also `hoplab run` of a `kind = "viability"` file).
pub fn run_config(
    config: &ViabilityConfig,
    out: &Path,
    resume: bool,
    shard: Option<&str>,
    chunk: usize,
    threads: Option<usize>,
    json: bool,
) -> Result<()> {
    let study = config.build().map_err(|e| anyhow!("--{e}"))?;
    if chunk == 0 {
        anyhow::bail!("--chunk 0: give at least one state per chunk");
    }
    let started = Instant::now();
    let run = crate::sweep_store::Run {
        name: Kind::Viability.name(),
        out,
        resume,
        shard: shard.map(crate::sweep_store::parse_shard).transpose()?,
        threads,
    };
    let manifest = serde_json::json!({ "command": Kind::Viability.name(), "hoplab": env!("CARGO_PKG_VERSION"), "config": config, "chunk": chunk });
    let outcome = run.blocks(&manifest, study.grids.n_states(), chunk, |states, progress| {
        let dims = study.grids.states.len();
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
    })?;
    let Some(rows) = outcome else {
        return if json { crate::sweep_store::partial_json(out) } else { Ok(()) };
    };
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
        anyhow::bail!(
            "{}: the chunks hold {} pairs, the grid {}: remove the folder and run again",
            out.display(),
            bins.len(),
            study.grids.n_pairs()
        );
    }
    let report = study.finish_bins(config.model, bins);
    let seconds = started.elapsed().as_secs_f64();
    let files = write_viability(&Files, &report, out)?;
    let summary =
        serde_json::json!({ "summary": report.summary, "seconds": seconds, "config": config, "files": files });
    std::fs::write(out.join("summary.json"), serde_json::to_string_pretty(&summary)?)?;
    if json {
        outln!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        let s = &report.summary;
        outln!(
            "{} pairs ({} states x {} actions) in {seconds:.1} s: failed {:.2} %, viable {:.2} %, kernel {:.2} % of the states (mean S_M there {:.3})",
            s.pairs,
            s.states,
            s.actions,
            100.0 * s.failed_share,
            100.0 * s.viable_share,
            100.0 * s.kernel_share,
            s.kernel_mean_measure
        );
        for f in &files {
            outln!("  {}", f.display());
        }
    }
    Ok(())
}

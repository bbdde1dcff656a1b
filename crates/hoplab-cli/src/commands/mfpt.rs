//! `hoplab mfpt`: metastability of the conservative SLIP on ground whose height is drawn per
//! stride from N(0, sigma^2): the mean first-passage time to a fall from a Markov chain over the
//! apex height (Byl & Tedrake 2009), lambda_2, the quasi-stationary distribution, the
//! MFPT-optimal touchdown-angle policy, and the Monte Carlo of the same runs beside it.

use crate::table::Files;
use anyhow::{anyhow, Result};
use clap::Args;
use hoplab::report::robustness::*;
use hoplab::study::kinds::Kind;
use hoplab::study::robustness::{MfptConfig, PolicyKind};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Debug, Args)]
pub struct MfptArgs {
    /// Leg stiffness k (non-dimensional).
    #[arg(long, default_value_t = 36.0)]
    pub k: f64,
    /// Integrator tolerance.
    #[arg(long, default_value_t = 1e-10)]
    pub rtol: f64,
    /// Start apex height z_a (also the deadbeat's desired apex; its energy is the chain's).
    #[arg(long, default_value_t = 1.02)]
    pub z: f64,
    /// Start apex speed ydot_a.
    #[arg(long, default_value_t = 2.3)]
    pub vy: f64,
    /// The fixed policy's touchdown angle [rad] (default: the stable flat-ground gait's at z, vy).
    #[arg(long)]
    pub theta: Option<f64>,
    /// Ground-height standard deviations, comma-separated [r0].
    #[arg(long, default_value = "0.035,0.04,0.06", allow_hyphen_values = true)]
    pub sigmas: String,
    /// Policies, comma-separated: fixed, deadbeat, optimal.
    #[arg(long, default_value = "fixed,deadbeat")]
    pub policies: String,
    /// Mesh nodes over the apex height.
    #[arg(long, default_value_t = 1000)]
    pub nodes: usize,
    /// Ground-height cells per stride.
    #[arg(long, default_value_t = 200)]
    pub cells: usize,
    /// Mesh range (default: 0.05 E to 0.995 E; next states beyond it count as falls).
    #[arg(long)]
    pub z_min: Option<f64>,
    #[arg(long)]
    pub z_max: Option<f64>,
    /// Also solve on a mesh twice as fine and report the change of log10 MFPT.
    #[arg(long)]
    pub refine: bool,
    /// Monte Carlo episodes (0: none).
    #[arg(long, default_value_t = 10_000)]
    pub episodes: usize,
    /// Longest Monte Carlo episode (strides).
    #[arg(long, default_value_t = 100_000)]
    pub max_strides: usize,
    /// Seed of the Monte Carlo's ground heights.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Monte Carlo only where the chain's MFPT is at most this many strides.
    #[arg(long, default_value_t = 2000.0)]
    pub mc_max_mfpt: f64,
    /// Touchdown angles the optimal policy chooses from (evenly over theta +- 0.15 rad).
    #[arg(long, default_value_t = 41)]
    pub actions: usize,
    /// Worker threads (default: all cores). The result does not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output folder (summary.json, mfpt.csv, curves.csv, plots).
    #[arg(long)]
    pub out: PathBuf,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

impl MfptArgs {
    pub fn config(&self) -> Result<MfptConfig> {
        let sigmas = self
            .sigmas
            .split(',')
            .map(|s| s.trim().parse::<f64>().map_err(|_| anyhow!("--sigmas: {s:?} is not a number (write 0.02,0.03)")))
            .collect::<Result<Vec<_>>>()?;
        let policies = self
            .policies
            .split(',')
            .map(|p| PolicyKind::parse(p).map_err(|e| anyhow!("--{e}")))
            .collect::<Result<Vec<_>>>()?;
        Ok(MfptConfig {
            kind: None,
            title: None,
            k: self.k,
            rtol: self.rtol,
            z: self.z,
            vy: self.vy,
            theta: self.theta,
            sigmas,
            policies,
            nodes: self.nodes,
            cells: self.cells,
            z_min: self.z_min,
            z_max: self.z_max,
            refine: self.refine,
            episodes: self.episodes,
            max_strides: self.max_strides,
            seed: self.seed,
            mc_max_mfpt: self.mc_max_mfpt,
            actions: self.actions,
        })
    }
}

pub fn run(a: &MfptArgs) -> Result<()> {
    let config = a.config()?;
    run_config(&config, &a.out, a.threads, a.json)
}

/// Runs an MFPT config into `out` (also `hoplab run` of a `kind = "mfpt"` file).
pub fn run_config(config: &MfptConfig, out: &Path, threads: Option<usize>, json: bool) -> Result<()> {
    config.validate().map_err(|e| anyhow!("--{e}"))?;
    std::fs::create_dir_all(out)?;
    let started = Instant::now();
    let exec = hoplab::study::Executor { threads, ..Default::default() };
    let stages = (config.sigmas.len() * config.policies.len() * (2 + config.refine as usize)) as u64;
    let bar = crate::output::progress_bar(stages, Kind::Mfpt.name(), "stages");
    let report = exec.install(|| {
        config.run(&|stage| {
            bar.set_message(stage.to_string());
            bar.inc(1);
        })
    })?;
    bar.finish_and_clear();
    let report = report?;
    let seconds = started.elapsed().as_secs_f64();
    let files = write_mfpt(&Files, &report, out)?;
    let summary = serde_json::json!({
        "energy": report.energy, "theta_fixed": report.theta_fixed, "mesh": report.mesh,
        "rows": report.rows, "seconds": seconds, "config": config, "files": files,
    });
    std::fs::write(out.join("summary.json"), serde_json::to_string_pretty(&summary)?)?;
    if json {
        outln!("{}", serde_json::to_string_pretty(&summary)?);
        return Ok(());
    }
    outln!("conservative SLIP at E = {:.4}, start apex ({}, {}), fixed theta {:.6} rad; mesh {} nodes x {} ground cells; {seconds:.1} s", report.energy, config.z, config.vy, report.theta_fixed, report.mesh.nodes, report.mesh.cells);
    outln!("| sigma | policy | MFPT (chain) | 1/(1-lambda_2) | Monte Carlo mean [95 % interval] | agrees | log10 change (2x mesh) |");
    outln!("|---|---|---|---|---|---|---|");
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
        outln!(
            "| {} | {} | {} | {} | {mc} | {} | {} |",
            r.sigma,
            r.policy.name(),
            if r.resolved {
                format!("{:.4}", r.mfpt)
            } else {
                format!("> {:.0e} (no fall within +-6 sigma)", hoplab::study::robustness::MFPT_RESOLVED)
            },
            if r.resolved { format!("{:.4}", r.mfpt_from_lambda2) } else { "-".into() },
            r.agrees.map_or("-".into(), |a| a.to_string()),
            r.log10_change.map_or("-".into(), |c| format!("{c:.4}"))
        );
    }
    for f in &files {
        outln!("  {}", f.display());
    }
    Ok(())
}

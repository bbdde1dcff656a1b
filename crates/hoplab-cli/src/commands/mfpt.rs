//! `hoplab mfpt`: metastability of the conservative SLIP on ground whose height is drawn per
//! stride from N(0, sigma^2): the mean first-passage time to a fall from a Markov chain over the
//! apex height (Byl & Tedrake 2009), lambda_2, the quasi-stationary distribution, the
//! MFPT-optimal touchdown-angle policy, and the Monte Carlo of the same runs beside it.

use anyhow::{anyhow, Result};
use clap::Args;
use hoplab::study::robustness::{MfptConfig, PolicyKind};
use std::path::PathBuf;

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
    /// The ground's mean height per sigma, comma-separated [r0] (default: 0 for every sigma).
    #[arg(long, allow_hyphen_values = true)]
    pub ground_means: Option<String>,
    /// Paper 2's terrains (Table 3): "2-7", "2,4,6" or one number; each gives the ground's mean
    /// and standard deviation, replacing --sigmas.
    #[arg(long)]
    pub terrains: Option<String>,
    /// Policies, comma-separated: fixed, deadbeat, optimal, safest (vibly's largest Q_M).
    #[arg(long, default_value = "fixed,deadbeat")]
    pub policies: String,
    /// Mesh nodes over the apex height.
    #[arg(long, default_value_t = 1000)]
    pub nodes: usize,
    /// Ground-height cells per stride.
    #[arg(long, default_value_t = 200)]
    pub cells: usize,
    /// The ground cells cover +-SPAN sigma; each tail beyond is resolved to its first failing
    /// height.
    #[arg(long, default_value_t = hoplab::analysis::robustness::metastability::H_SPAN)]
    pub span: f64,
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
    /// Continue an interrupted study in --out (or merge the chunks of finished shards).
    #[arg(long)]
    pub resume: bool,
    /// Compute only shard i of N (0 <= i < N).
    #[arg(long)]
    pub shard: Option<String>,
    /// (sigma, policy) units per chunk file.
    #[arg(long, default_value_t = 1)]
    pub chunk: usize,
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
        let ground_means = match &self.ground_means {
            None => Vec::new(),
            Some(text) => text
                .split(',')
                .map(|s| {
                    s.trim()
                        .parse::<f64>()
                        .map_err(|_| anyhow!("--ground-means: {s:?} is not a number (write 0,-0.02)"))
                })
                .collect::<Result<Vec<_>>>()?,
        };
        let terrains = match &self.terrains {
            None => Vec::new(),
            Some(t) => t.parse::<hoplab::study::sweep::TerrainSet>().map_err(|e| anyhow!("--terrains: {e}"))?.0,
        };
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
            ground_means,
            terrains,
            policies,
            nodes: self.nodes,
            cells: self.cells,
            span: self.span,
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
    config.validate().map_err(|e| anyhow!("--{e}"))?;
    let run = crate::sweep_store::Run::flags(&a.out, a.resume, a.shard.as_deref(), a.threads)?;
    run.report(Some(a.chunk), a.json, |f| hoplab::report::run::mfpt(&config, &a.out, f))
}

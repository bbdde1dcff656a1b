//! `hoplab deadbeat`: closed-loop apex tracking on rough terrain with the deadbeat controller of
//! paper 2, Sect. 5.2 (Fig. 13, Table 7). The flags fill
//! `hoplab::study::deadbeat::DeadbeatConfig`; the library runs it into the folder
//! (`hoplab::report::run::deadbeat`).

use crate::args::{flag_error, SweepArgs};
use anyhow::Result;
use clap::Args;
use hoplab::study::deadbeat::{DeadbeatConfig, Desired};

#[derive(Debug, Args)]
pub struct DeadbeatArgs {
    #[command(flatten)]
    pub sweep: SweepArgs,
    /// Which apex each run tracks: `initial` (every cell's apex is its run's start and desired
    /// apex; hoplab's reading of Table 7) or `Z,VY` (every run starts at its cell and tracks this
    /// one apex, e.g. Fig. 14's `1.5,3.2`).
    #[arg(long, default_value = "initial", value_parser = |s: &str| s.parse::<Desired>().map_err(|e| e.to_string()))]
    pub desired: Desired,
    /// Where the controller measures its state's and target's apex heights from, and Table 7's
    /// main entries with it: `datum` (terrain-blind, the paper's controller) or `ground`
    /// (terrain-aware: heights above the ground below the apex).
    #[arg(long, default_value = "datum", value_name = "datum|ground")]
    pub apex_height: hoplab::analysis::terrain::Height,
    /// Also run the sweep on N terrains drawn per paper terrain (as `rough-sweep --ensemble`) and
    /// report each mean and std of Table 7 as `ensemble: {mean, std, min, max}` over the members.
    #[arg(long, default_value_t = 0)]
    pub ensemble: u64,
    /// Seed of the ensemble's terrains: the same seed, the same numbers.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

impl DeadbeatArgs {
    /// The study the flags describe.
    pub fn config(&self) -> Result<DeadbeatConfig> {
        let a = &self.sweep;
        let mut c = DeadbeatConfig {
            models: a.models()?,
            grid: a.grid()?,
            steps: a.steps,
            k: a.k,
            c: a.c,
            rtol: a.rtol,
            desired: self.desired,
            apex_height: self.apex_height,
            ensemble: self.ensemble,
            seed: self.seed,
            chunk: a.chunk,
            md_gait: a.md_gait,
            td_precision: a.td_precision,
            terrain_profiles: a.terrain_profiles()?,
            ..Default::default()
        };
        if let Some(t) = a.terrains()? {
            c.terrains = t;
        }
        Ok(c)
    }
}

pub fn run(args: &DeadbeatArgs) -> Result<()> {
    let config = args.config()?;
    config.units().map_err(flag_error)?;
    let out = &args.sweep.out;
    args.sweep.run()?.report(None, args.sweep.json, |f| hoplab::report::run::deadbeat(&config, out, f))
}

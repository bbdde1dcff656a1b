//! `hoplab deadbeat`: closed-loop apex tracking on rough terrain with the deadbeat controller of
//! paper 2, Sect. 5.2 (Fig. 13, Table 7). The flags fill
//! `hoplab::study::deadbeat::DeadbeatConfig`; the library runs it and writes its files; this file
//! adds the Parquet table.

use crate::args::{flag_error, SweepArgs};
use anyhow::Result;
use clap::Args;
use hoplab::study::deadbeat::{DeadbeatConfig, DeadbeatReport, Desired};
use hoplab::study::kinds::Kind;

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

/// A finished deadbeat sweep and the files written.
pub struct Finished {
    pub report: DeadbeatReport,
    pub files: Vec<std::path::PathBuf>,
}

pub fn run(args: &DeadbeatArgs) -> Result<()> {
    run_config(&args.config()?, &args.sweep.run(Kind::Deadbeat.name())?, args.sweep.json)
}

/// The command's work for a config (flags or a scenario file).
pub fn run_config(config: &DeadbeatConfig, run: &crate::sweep_store::Run, json: bool) -> Result<()> {
    let Some(f) = execute(config, run)? else {
        if json {
            crate::sweep_store::partial_json(run.out)?;
        }
        return Ok(());
    };
    if json {
        outln!("{}", f.report.summary_json());
    } else {
        outln!("{}", f.report.markdown());
        outln!("{}; files:", crate::sweep_store::lane_report());
        crate::sweep_store::print_files(&f.files);
    }
    Ok(())
}

/// Runs (or resumes, or merges) the sweep; `None` when this shard is done but others are missing.
pub fn execute(config: &DeadbeatConfig, run: &crate::sweep_store::Run) -> Result<Option<Finished>> {
    let units = config.units().map_err(flag_error)?;
    let Some(report) = run.study(units, config.chunk, |exec, store| config.run(exec, store))? else {
        return Ok(None);
    };
    let files = hoplab::report::sweeps::write_deadbeat(&crate::table::Files, &report, run.out)?;
    Ok(Some(Finished { report, files }))
}

//! `hoplab run FILE --out DIR [--json]`: runs a scenario file (scenarios/*.toml, schema in
//! docs/scenarios.md) and writes DIR/summary.json, one CSV time series per run and the plots.

use crate::sweep_store::Run;
use anyhow::{Context, Result};
use clap::Args;
use hoplab::scenario::Scenario;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct RunArgs {
    /// The scenario file (TOML), e.g. scenarios/paper1-fig5-6.toml.
    pub file: PathBuf,
    /// Output folder (created).
    #[arg(long)]
    pub out: PathBuf,
    /// Print the summary as one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &RunArgs) -> Result<()> {
    let text = std::fs::read_to_string(&args.file).with_context(|| format!("reading {}", args.file.display()))?;
    let scenario = Scenario::parse(&text).map_err(|e| anyhow::anyhow!("{}: {e}", args.file.display()))?;
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    // Every kind through the library's route; a chunked study resumes the finished chunks of an
    // interrupted run of the same file in `out`.
    let name = args.file.display().to_string();
    let run = Run { out: &args.out, resume: true, shard: None, threads: None };
    run.report(None, args.json, |f| hoplab::report::run::run(&scenario, &name, &args.out, f))
}

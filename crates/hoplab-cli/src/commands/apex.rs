//! `hoplab apex`: the apex-to-apex return map applied N times.

use crate::args::{flag_error, ModelArgs};
use anyhow::Result;
use clap::Args;

#[derive(Debug, Args)]
pub struct ApexArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Number of strides (apex to apex) to run (1 to 1,000,000).
    #[arg(long, default_value_t = 1)]
    pub strides: usize,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &ApexArgs) -> Result<()> {
    let config = args.model.config(args.strides);
    hoplab::experiment::strides(config.strides, hoplab::experiment::MAX_STRIDES).map_err(flag_error)?;
    config.setup().map_err(flag_error)?;
    crate::output::print_report(&hoplab::report::run::apex_report(&config)?, hoplab::report::run::apex_text, args.json)
}

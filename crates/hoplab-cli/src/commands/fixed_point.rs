//! `hoplab fixed-point`: the periodic gaits through an apex state, with their stability.

use crate::args::LegArgs;
use anyhow::Result;
use clap::Args;
use hoplab::study::gaits::FixedPointConfig;

#[derive(Debug, Args)]
pub struct FixedPointArgs {
    #[command(flatten)]
    pub leg: LegArgs,
    /// Apex height z* of the periodic gait (at least the leg rest length 1).
    #[arg(long, allow_negative_numbers = true)]
    pub z: f64,
    /// Apex horizontal speed ydot* of the periodic gait.
    #[arg(long, allow_negative_numbers = true)]
    pub vy: f64,
    /// MD-SLIP only: fix the touchdown angle and solve for C0 and C1 (an asymmetric gait, paper 2
    /// Sect. 4.2). Without it MD-SLIP solves the symmetric gait (C0 = C1 = 0, eqs. 34-36).
    #[arg(long, allow_negative_numbers = true)]
    pub theta: Option<f64>,
    /// The Jacobian by finite differences of the map (eq. 39, the paper's method) instead of the
    /// exact one from the variational equations (the default; docs/sensitivities.md).
    #[arg(long)]
    pub fd: bool,
    /// With --fd: the difference step (the paper uses 1e-5).
    #[arg(long, default_value_t = 1e-5)]
    pub step: f64,
    /// With --fd: central instead of forward differences.
    #[arg(long)]
    pub central: bool,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &FixedPointArgs) -> Result<()> {
    let config = args.config();
    config.validate().map_err(crate::args::flag_error)?;
    crate::output::print_report(
        &hoplab::report::run::fixed_point_report(&config)?,
        hoplab::report::run::fixed_point_text,
        args.json,
    )
}

impl FixedPointArgs {
    /// The study the flags describe.
    pub fn config(&self) -> FixedPointConfig {
        FixedPointConfig {
            kind: None,
            title: None,
            description: None,
            model: self.leg.model,
            k: self.leg.k,
            c: self.leg.c,
            rtol: self.leg.rtol,
            z: self.z,
            vy: self.vy,
            theta: self.theta,
            fd: self.fd,
            step: self.step,
            central: self.central,
        }
    }
}

//! `hoplab rough-sweep`: open-loop robustness on the seven terrains (paper 2, Sect. 5.1,
//! Tables 4-6). The flags fill `hoplab::study::rough_sweep::RoughSweepConfig`; the library runs
//! it into the folder (`hoplab::report::run::rough_sweep`: tables, failure maps, summary).

use crate::args::{flag_error, SweepArgs};
use anyhow::Result;
use clap::Args;
use hoplab::study::rough_sweep::RoughSweepConfig;

#[derive(Debug, Args)]
pub struct RoughSweepArgs {
    #[command(flatten)]
    pub sweep: SweepArgs,
    /// Strides on flat ground after the terrain (Table 5; default: --steps).
    #[arg(long)]
    pub flat_steps: Option<usize>,
    /// Perturbation of the four extra runs per cell (+-EPS in z_a and in ydot_a) that make the
    /// robust verdict `fail_pct_robust` (hoplab's reading of Tables 4-6, independent of rounding);
    /// 0 runs none (the robust columns then read the plain run and the rest-length rule only).
    #[arg(long, default_value_t = 1e-6)]
    pub perturb: f64,
    /// Where the perturbed runs run: `flat` (the default: terrain 1 only, where the plain run
    /// starts on a fixed point of its own map; on rough ground the terrain perturbs every run at
    /// its first touchdown), `family` (flat ground, and every terrain for the gaits of a neutral
    /// family: the conservative SLIP and the symmetric MD-SLIP, whose runs drift along their
    /// family; about 2x the work) or `all` (every terrain: the reading before, about 3x).
    #[arg(long, default_value = "flat", value_name = "flat|family|all")]
    pub perturb_on: hoplab::analysis::terrain::rough_terrain::PerturbOn,
    /// Where the robust reading's rest-length rule measures an apex from: `datum` (z_a < 1) or
    /// `ground` (z_a - h(y_a) < 1: the height above the ground below the apex).
    #[arg(long, default_value = "datum", value_name = "datum|ground")]
    pub rest_from: hoplab::analysis::terrain::Height,
    /// Also run the sweep on N terrains drawn per paper terrain (Table 3's mean, variance and
    /// power, the 2x relation of 3, 5, 7, random phases of the same spectrum), and report each
    /// percentage's `ensemble: {mean, std, min, max}` and whether the paper's value is inside.
    #[arg(long, default_value_t = 0)]
    pub ensemble: u64,
    /// Seed of the ensemble's terrains: the same seed, the same numbers.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

impl RoughSweepArgs {
    /// The study the flags describe.
    pub fn config(&self) -> Result<RoughSweepConfig> {
        let a = &self.sweep;
        let mut c = RoughSweepConfig {
            models: a.models()?,
            grid: a.grid()?,
            steps: a.steps,
            k: a.k,
            c: a.c,
            rtol: a.rtol,
            flat_steps: self.flat_steps,
            perturb: self.perturb,
            perturb_on: self.perturb_on,
            rest_from: self.rest_from,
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

pub fn run(args: &RoughSweepArgs) -> Result<()> {
    let config = args.config()?;
    config.units().map_err(flag_error)?;
    let out = &args.sweep.out;
    args.sweep.run()?.report(None, args.sweep.json, |f| hoplab::report::run::rough_sweep(&config, out, f))
}

//! `hoplab optimize-gait`: asymmetric MD-SLIP gaits (paper 2, Sect. 4.2): at one apex the
//! eigenvalues along the family of gaits against the touchdown angle and the optimum of eq. 43
//! (Fig. 8); over a grid the largest stable touchdown angle (Fig. 9) and the angle bisector of
//! that gait (Fig. 10).

use crate::args::parse_grid;
use crate::args::LegArgs;
use crate::plot;
use crate::table::Files;
use anyhow::{bail, Context, Result};
use clap::Args;
use hoplab::analysis::gaits::fixed_point::Options;
use hoplab::analysis::gaits::stability_map::Grid;
use hoplab::models::apex_map::Target;
use hoplab::models::ModelKind;
use hoplab::report::gait_figures::*;
use hoplab::report::output::Output;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct OptimizeGaitArgs {
    #[command(flatten)]
    pub leg: LegArgs,
    /// Target apex height z* (one-apex mode, Fig. 8).
    #[arg(long, allow_negative_numbers = true, requires = "vy", conflicts_with = "grid")]
    pub z: Option<f64>,
    /// Target apex speed ydot* (one-apex mode, Fig. 8).
    #[arg(long, allow_negative_numbers = true, requires = "z")]
    pub vy: Option<f64>,
    /// Grid mode (Figs. 9-10): NZxNVY over z_a in [1, 2], ydot_a in [0, 3.2].
    #[arg(long)]
    pub grid: Option<String>,
    /// Step of the march in touchdown angle [rad].
    #[arg(long, default_value_t = 0.01)]
    pub step: f64,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(args: &OptimizeGaitArgs) -> Result<()> {
    let (kind, model, _c, settings) = args.leg.build()?;
    if kind != ModelKind::MdSlip {
        bail!("--model {}: eq. 43 optimizes the MD-SLIP control parameters C0, C1; use --model md-slip", kind.name());
    }
    if !(args.step.is_finite() && args.step > 0.0 && args.step < 0.2) {
        bail!("--step = {}: the touchdown-angle step must be in (0, 0.2) rad", args.step);
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("--out {}: cannot create the folder", args.out.display()))?;
    let o = Options::with_settings(settings);
    let mut files = Vec::new();
    match (&args.grid, args.z, args.vy) {
        (Some(g), None, None) => {
            let g = parse_grid(g)?;
            let grid = Grid::paper(g.nz, g.nvy);
            let bar = crate::output::progress_bar(grid.cells() as u64, "optimize-gait", "cells");
            let r = optimize_grid(&model, grid, args.step, &o, &|| bar.inc(1))?;
            bar.finish_and_clear();
            files.extend(Files.table(&args.out.join("md-slip-optimized"), &grid_table(&r))?);
            files.extend(plot::save_heatmap(&args.out, "md-slip-max-stable-theta", &fig9_heatmap(&r), (1000, 650))?);
            files.extend(plot::save_heatmap(&args.out, "md-slip-bisector", &fig10_heatmap(&r), (1000, 650))?);
            if let Some((gain, z, vy)) = max_gain_deg(&r) {
                outln!("largest gain of the stable touchdown angle over the symmetric gait: {gain:.2} deg (z_a = {z:.3}, ydot_a = {vy:.3}); {:.2} s", r.seconds);
            }
        }
        (None, Some(z), Some(vy)) => {
            if !(z.is_finite() && z >= 1.0 && vy.is_finite() && vy > 0.0) {
                bail!("--z {z} --vy {vy}: the target apex needs z >= 1 (the leg rest length) and ydot > 0");
            }
            let t = Target { z, vy };
            let s = sweep(&model, t, args.step, &o)?;
            files.extend(Files.table(&args.out.join("md-slip-family"), &sweep_table(&s))?);
            files.extend(plot::save(&args.out, "md-slip-family", &[sweep_panel(&s, t)], 1, (1000, 600))?);
            outln!("symmetric gait: theta_td = {:.6}", s.theta_sym);
            if let Some(top) = s.top {
                outln!(
                    "largest stable theta_td = {:.6} (C0 = {:.6}, C1 = {:.6}), {:.2} deg above the symmetric one",
                    top.control.theta_td,
                    top.control.c0,
                    top.control.c1,
                    (top.control.theta_td - s.theta_sym).to_degrees()
                );
            }
            if let Some(b) = s.best {
                outln!(
                    "eq. 43 optimum: theta_td = {:.6}, C0 = {:.6}, C1 = {:.6}, max |lambda| = {:.6}",
                    b.control.theta_td,
                    b.control.c0,
                    b.control.c1,
                    b.stability.max_abs
                );
            }
        }
        _ => bail!("give either --z and --vy (one apex, Fig. 8) or --grid NZxNVY (Figs. 9-10)"),
    }
    for f in files {
        outln!("  {}", f.display());
    }
    Ok(())
}

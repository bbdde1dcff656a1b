//! `hoplab trajectory`: a sampled multi-stride run, as CSV and a plot of the body path with the
//! leg drawn at touchdown and liftoff (paper 2, Figs. 2-3).

use crate::args::ModelArgs;
use crate::output::write_trajectory;
use crate::plot::{self};
use anyhow::Result;
use clap::Args;
use hoplab::analysis::gaits::trajectory::{simulate, Trajectory};
use hoplab::experiment;
use hoplab::ground::Terrain;
use hoplab::report::slip_figures::path_panel;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct TrajectoryArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Number of strides (apex to apex).
    #[arg(long, default_value_t = 3)]
    pub strides: usize,
    /// Sampling interval (non-dimensional time).
    #[arg(long, default_value_t = 0.005)]
    pub dt: f64,
    /// Output folder for trajectory.csv, strides.csv, trajectory.png and trajectory.svg.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn write_plot(
    dir: &Path,
    stem: &str,
    title: &str,
    traj: &Trajectory,
    ground: &dyn Terrain,
) -> Result<Vec<PathBuf>> {
    plot::save(dir, stem, &[path_panel(title, traj, plot::BLUE, ground)], 1, (1000, 500))
}

pub fn run(args: &TrajectoryArgs) -> Result<()> {
    let s = args.model.config(args.strides).setup().map_err(crate::args::flag_error)?;
    if !(args.dt.is_finite() && args.dt > 0.0) {
        anyhow::bail!("--dt = {}: the sampling interval must be a positive number (for example 0.005)", args.dt);
    }
    experiment::strides(args.strides, experiment::MAX_TRAJECTORY_STRIDES).map_err(|e| anyhow::anyhow!("--{e}"))?;
    let duration = experiment::strides_duration(&s.model, &s.terrain, s.apex, &s.control, args.strides, &s.settings);
    experiment::sample_dt(args.dt, duration, args.strides).map_err(|e| anyhow::anyhow!("--{e}"))?;
    let traj = simulate(&s.model, &s.terrain, s.apex, &s.control, args.strides, args.dt, &s.settings);
    write_trajectory(&args.out, &traj.samples, &traj.strides)?;
    let title = s.title();
    let mut files = write_plot(&args.out, "trajectory", &title, &traj, &s.terrain)?;
    let page = hoplab::report::animation::slip_page(&title, &traj, s.k, s.c, s.control.theta_td, &s.terrain);
    files.push(hoplab::report::animation::write(&args.out, &page)?);
    let done = traj.strides.iter().filter(|x| x.next.is_ok()).count();
    outln!("{done} of {} strides completed; wrote {} samples", args.strides, traj.samples.len());
    if let Some(Err(f)) = traj.strides.last().map(|x| &x.next) {
        outln!("fall: {f}");
    }
    for f in files.iter().chain([&args.out.join("trajectory.csv"), &args.out.join("strides.csv")]) {
        outln!("  {}", f.display());
    }
    Ok(())
}

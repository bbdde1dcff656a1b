//! The `hoplab` command line. It parses flags, runs the library, writes files and plots; it never
//! integrates anything itself.

/// Prints a line to stdout. A closed pipe (`hoplab ... | head`) silences further output but does
/// not stop the command, so files it is writing are still finished.
macro_rules! outln {
    ($($t:tt)*) => {
        $crate::emit(&format!($($t)*))
    };
}

/// Prints a line to stderr (progress notes, errors); a closed stderr is ignored.
macro_rules! errln {
    ($($t:tt)*) => {{
        use std::io::Write;
        let _ = writeln!(std::io::stderr().lock(), $($t)*);
    }};
}

static STDOUT_CLOSED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

pub(crate) fn emit(line: &str) {
    use std::io::Write;
    use std::sync::atomic::Ordering;
    if STDOUT_CLOSED.load(Ordering::Relaxed) {
        return;
    }
    let mut out = std::io::stdout().lock();
    if writeln!(out, "{line}").is_err() {
        STDOUT_CLOSED.store(true, Ordering::Relaxed);
    }
}

mod args;
mod commands;
mod output;
use hoplab_files::plot;
mod sweep_store;
use hoplab_files::table;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// hoplab: spring-mass hopping robots on rough and compliant terrain. All SLIP-family
/// quantities are non-dimensional (paper 2, Table 1): lengths in leg rest lengths r0, time in
/// sqrt(r0/g), speeds in sqrt(g r0). Angles in radians, theta from the vertical, positive when
/// the foot is ahead of the hip.
#[derive(Debug, Parser)]
#[command(name = "hoplab", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Debug, Subcommand)]
enum Cmd {
    /// Apex-to-apex return map (paper 2, eqs. 28-32): the apex after N strides, with the
    /// touchdown and liftoff states of the last stride, or why it fell.
    Apex(commands::apex::ApexArgs),
    /// Sampled multi-stride trajectory as CSV, and a plot of the body path with the leg at
    /// touchdown and liftoff (paper 2, Figs. 2-3).
    Trajectory(commands::trajectory::TrajectoryArgs),
    /// Periodic gaits through an apex state (fixed points of the apex map, paper 2, eq. 37) with
    /// the eigenvalues of the map's Jacobian and the stability verdict (eqs. 38-42).
    FixedPoint(commands::fixed_point::FixedPointArgs),
    /// Stability of the periodic gaits over a grid of apex states (paper 2, Figs. 5-7), optionally
    /// against a second model: CSV and Parquet per cell, PNG and SVG maps.
    StabilityMap(commands::stability_map::StabilityMapArgs),
    /// Asymmetric MD-SLIP gaits (paper 2, Sect. 4.2, eq. 43): eigenvalues against the touchdown
    /// angle at one apex (Fig. 8), or the largest stable touchdown angle and its angle bisector
    /// over a grid (Figs. 9-10).
    OptimizeGait(commands::optimize_gait::OptimizeGaitArgs),
    /// Open-loop robustness on the seven terrains of paper 2 (Sect. 5.1, Tables 4-6): every
    /// initial apex runs with its flat-ground gait's control on each terrain, then on flat ground.
    /// Chunked, resumable (--resume) and shardable (--shard i/N).
    RoughSweep(commands::rough_sweep::RoughSweepArgs),
    /// Closed-loop apex tracking on the terrains of paper 2 with the deadbeat controller (Sect.
    /// 5.2, Fig. 13, Table 7): P_z, P_ydot, P_a (eqs. 44-46) per initial apex, mean and std.
    Deadbeat(commands::deadbeat::DeadbeatArgs),
    /// Viability (Heim & Sproewitz 2019, vibly's definitions): the viable set Q_V, the kernel S_V
    /// and the measure S_M of a return map over a state x action grid. Chunked and resumable.
    Viability(commands::viability::ViabilityArgs),
    /// Basins of attraction of gaits under their fixed control: one gait's over a grid of apex
    /// states, or every cell's of the Fig. 6/7 grid (with paper 2's Remark 3 tested on a
    /// rough sweep's rows).
    Basins(commands::basins::BasinsArgs),
    /// Metastability on stochastic ground (Byl & Tedrake 2009): the mean first-passage time to a
    /// fall, lambda_2 and the quasi-stationary distribution, against Monte Carlo; the MFPT-optimal
    /// touchdown-angle policy.
    Mfpt(commands::mfpt::MfptArgs),
    /// Statistics (Table 3), profile (Fig. 11) and Welch PSD (Fig. 12) of a terrain of paper 2.
    Terrain(commands::terrain::TerrainArgs),
    /// A body dropped onto compliant ground (paper 1, Sect. 3, Fig. 4): viscoplastic impact with
    /// permanent deformation; SI units.
    Drop(commands::drop::DropArgs),
    /// Run a scenario file (scenarios/*.toml; paper 1's drops and hoppers): summary JSON, CSV time
    /// series and plots into --out.
    Run(commands::run::RunArgs),
    /// Reproduce the papers' figures and tables into DIR/report.md (quick by default).
    Reproduce(commands::reproduce::ReproduceArgs),
    /// Strides per second of every model, against SciPy's solve_ivp in the same run.
    Bench(commands::bench::BenchArgs),
    /// Rebuild DIR/animation.html (a self-contained page that plays the run) from the
    /// animation.json that `trajectory` and `run` write beside it.
    Animate(AnimateArgs),
}

#[derive(Debug, clap::Args)]
struct AnimateArgs {
    /// A folder written by `hoplab trajectory` or `hoplab run`.
    dir: std::path::PathBuf,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Cmd::Apex(a) => commands::apex::run(a),
        Cmd::Trajectory(a) => commands::trajectory::run(a),
        Cmd::FixedPoint(a) => commands::fixed_point::run(a),
        Cmd::StabilityMap(a) => commands::stability_map::run(a),
        Cmd::OptimizeGait(a) => commands::optimize_gait::run(a),
        Cmd::Reproduce(a) => commands::reproduce::run(a),
        Cmd::RoughSweep(a) => commands::rough_sweep::run(a),
        Cmd::Deadbeat(a) => commands::deadbeat::run(a),
        Cmd::Drop(a) => commands::drop::run(a),
        Cmd::Terrain(a) => commands::terrain::run(a),
        Cmd::Viability(a) => commands::viability::run(a),
        Cmd::Basins(a) => commands::basins::run(a),
        Cmd::Mfpt(a) => commands::mfpt::run(a),
        Cmd::Bench(a) => commands::bench::run(a),
        Cmd::Run(a) => commands::run::run(a),
        Cmd::Animate(a) => {
            hoplab::report::animation::rebuild(&a.dir).map(|p| outln!("  {}", p.display())).map_err(Into::into)
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            errln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

//! `hoplab drop`: a body dropped onto compliant ground (paper 1, Sect. 3). SI units.
//! `--ball M --height H --kg K --lambda L`: one mass, viscoplastic ground with lambda_c = 1 and
//! lambda_r = L fixed (Fig. 4). `--upper M --lower m --k K --length L --height H --kg K --a A
//! --beta B [--leg-damping B]`: the falling two-body system of Figs. 5-6.

use crate::plot;
use anyhow::{bail, Result};
use clap::Args;
use hoplab::analysis::contact::drop::BallDrop;
use hoplab::ground::contact::Viscoplastic;
use hoplab::hybrid::Settings;
use hoplab::report::paper1::{force_depth, DropRow};
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct DropArgs {
    /// Mass of the dropped ball [kg] (paper 1, Fig. 4: 1).
    #[arg(long, allow_negative_numbers = true)]
    pub ball: Option<f64>,
    /// Drop height above the ground surface [m] (Fig. 4: 0.5).
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    pub height: f64,
    /// Ground stiffness k_g [N/m^1.5] (Fig. 4: 8e4).
    #[arg(long, default_value_t = 8e4, allow_negative_numbers = true)]
    pub kg: f64,
    /// Ground damping factor c_a of eq. 17, b_g = 1.5 c_a k_g [s/m].
    #[arg(long, default_value_t = 0.2, allow_negative_numbers = true)]
    pub ca: f64,
    /// Exponent n of the contact law.
    #[arg(long, default_value_t = 1.5, allow_negative_numbers = true)]
    pub n: f64,
    /// lambda_r, fixed (lambda_c = 1): 1 is Hunt-Crossley; larger leaves a permanent depth.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub lambda: f64,
    /// Gravity [m/s^2].
    #[arg(long, default_value_t = 9.81, allow_negative_numbers = true)]
    pub gravity: f64,
    /// Integrator tolerance (relative; absolute is 1e-2 of it, in metres and m/s).
    #[arg(long, default_value_t = 1e-12)]
    pub rtol: f64,
    /// The two-body drop (Figs. 5-6): upper mass [kg] (paper: 4).
    #[arg(long, allow_negative_numbers = true)]
    pub upper: Option<f64>,
    /// The two-body drop: lower mass, the foot [kg] (paper: 0.1).
    #[arg(long, allow_negative_numbers = true)]
    pub lower: Option<f64>,
    /// Two-body drop: leg spring stiffness [N/m].
    #[arg(long, default_value_t = 12_000.0, allow_negative_numbers = true)]
    pub k: f64,
    /// Two-body drop: leg rest length [m].
    #[arg(long, default_value_t = 0.30, allow_negative_numbers = true)]
    pub length: f64,
    /// Two-body drop: leg damping B [N s/m] (the paper does not state it; 3 is its simple model's b).
    #[arg(long, default_value_t = 3.0, allow_negative_numbers = true)]
    pub leg_damping: f64,
    /// Ground: the viscoplastic growth law of eq. 20, lambda_r^i = 1 + a (1 - exp(-i beta)); with
    /// --a the fixed --lambda is not used.
    #[arg(long, allow_negative_numbers = true)]
    pub a: Option<f64>,
    /// Eq. 20's beta.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub beta: f64,
    /// Ground law: viscoplastic, hunt-crossley (--lambda 1), kelvin-voigt (F = kg p + bg pdot).
    #[arg(long, default_value = "viscoplastic")]
    pub ground: String,
    /// Kelvin-Voigt damping b_g [N s/m] (only with --ground kelvin-voigt).
    #[arg(long, default_value_t = 100.0, allow_negative_numbers = true)]
    pub bg: f64,
    /// Write the force-depth curve (CSV, PNG, SVG) into this folder.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Print the outcome as one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// The Fig. 4 set-up with the given lambda_r.
pub fn ball(args: &DropArgs, mass: f64, lambda: f64) -> Result<BallDrop> {
    hoplab::params::positive("ball", mass).map_err(|e| anyhow::anyhow!("--{e}"))?;
    let d = BallDrop { mass, height: args.height, gravity: args.gravity, ground: ground(args, lambda)? };
    d.validate().map_err(|e| anyhow::anyhow!("--{e}"))?;
    Ok(d)
}

pub fn settings(rtol: f64) -> Result<Settings> {
    hoplab::experiment::drop_settings(rtol).map_err(|e| anyhow::anyhow!("--{e}"))
}

fn ground(args: &DropArgs, lambda: f64) -> Result<Viscoplastic> {
    let (kg, ca, n, bg) = (args.kg, args.ca, args.n, args.bg);
    hoplab::experiment::drop_ground(&args.ground, kg, ca, n, lambda, args.a, args.beta, bg)
        .map_err(|e| anyhow::anyhow!("--{e}"))
}

fn two_body(args: &DropArgs, upper: f64, lower: f64) -> Result<()> {
    use hoplab::analysis::contact::two_body_drop::TwoBodyDrop;
    let d = TwoBodyDrop {
        upper,
        lower,
        k: args.k,
        length: args.length,
        damping: args.leg_damping,
        height: args.height,
        gravity: args.gravity,
        ground: ground(args, args.lambda)?,
    };
    d.validate().map_err(|e| anyhow::anyhow!("--{e}"))?;
    let dt = if args.plot.is_some() { 1e-5 } else { 0.0 };
    let out = d.run(&settings(args.rtol)?, dt)?;
    if let Some(dir) = &args.plot {
        std::fs::create_dir_all(dir)?;
        let title =
            format!("Two-body drop: {upper} kg on {lower} kg, k_g = {}: force against the foot's depth", args.kg);
        let panel = force_depth(&title, &[DropRow::two_body("ground force", out.clone(), Default::default())]);
        plot::save(dir, "two-body-drop", &[panel], 1, (900, 600))?;
    }
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        outln!(
            "{} recompressions, {} rebounds; max depth {:.4} mm, remaining compression {:.4} mm, max force {:.2} N; ground absorbed {:.6} J, leg damper {:.6} J; stance {:.5} s",
            out.recompressions, out.rebounds, 1e3 * out.max_depth, 1e3 * out.residual_depth, out.max_force, out.energy_lost, out.damper_loss, out.impact_duration
        );
    }
    Ok(())
}

pub fn run(args: &DropArgs) -> Result<()> {
    match (args.upper, args.lower, args.ball) {
        (Some(u), Some(l), None) => return two_body(args, u, l),
        (Some(_), _, _) | (_, Some(_), _) => {
            bail!("the two-body drop needs both --upper and --lower (and no --ball); the single-body drop needs --ball")
        }
        _ => {}
    }
    let Some(mass) = args.ball else {
        bail!("give --ball M (the dropped mass in kg; paper 1 Fig. 4 uses 1)");
    };
    let drop = ball(args, mass, args.lambda)?;
    let s = settings(args.rtol)?;
    let dt = if args.plot.is_some() { 1e-5 } else { 0.0 };
    let out = drop.run(&s, dt).map_err(|e| match e {
        hoplab::analysis::contact::drop::DropError::Param(p) => anyhow::anyhow!("--{p}"),
        other => anyhow::anyhow!("{other}"),
    })?;
    if let Some(dir) = &args.plot {
        std::fs::create_dir_all(dir)?;
        let mut csv = String::from("t_s,depth_m,velocity_mps,force_N\n");
        for p in &out.samples {
            csv += &format!("{},{},{},{}\n", p.t, p.depth, p.velocity, p.force);
        }
        crate::sweep_store::write_atomic(&dir.join("drop.csv"), csv.as_bytes())?;
        let title = format!("{mass} kg from {} m on k_g = {}: force against depth", args.height, args.kg);
        let panel = force_depth(
            &title,
            &[DropRow::ball(&format!("lambda = {}", args.lambda), out.clone(), Default::default())],
        );
        plot::save(dir, "drop", &[panel], 1, (900, 600))?;
    }
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        outln!(
            "impact at {:.6} m/s; max depth {:.6} mm, permanent depth {:.6} mm, max force {:.3} N, energy lost {:.6} J, rebound {:.6} m/s after {:.6} s; {} recompressions",
            out.impact_velocity,
            1e3 * out.max_depth,
            1e3 * out.residual_depth,
            out.max_force,
            out.energy_lost,
            out.rebound_velocity,
            out.impact_duration,
            out.recompressions
        );
    }
    Ok(())
}

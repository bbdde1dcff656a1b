//! `hoplab fixed-point`: the periodic gaits through an apex state, with their stability.

use crate::args::LegArgs;
use anyhow::{bail, Result};
use clap::Args;
use hoplab::analysis::gaits::fixed_point::{fixed_points, FixedPoint, FixedPointError, Options, Unknowns};
use hoplab::analysis::gaits::stability::Difference;
use hoplab::models::ModelKind;
use hoplab::study::gaits::FixedPointConfig;
use serde::Serialize;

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

#[derive(Debug, Serialize)]
pub struct Gait {
    theta: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    alpha: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    c0: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    c1: Option<f64>,
    /// [[re, im], [re, im]]
    eigenvalues: [[f64; 2]; 2],
    /// Index of the trivial eigenvalue 1 of a gait family, ignored by the verdict.
    trivial_eigenvalue: Option<usize>,
    max_abs_eigenvalue: f64,
    stable: bool,
    /// One map application from (z*, ydot*): max(|dz|, |dvy|).
    residual: f64,
    stance_time: f64,
    theta_lo: f64,
    jacobian: [[f64; 2]; 2],
    /// How the Jacobian was obtained ("variational (...)" or a finite difference).
    jacobian_method: &'static str,
}

#[derive(Debug, Serialize)]
pub struct Report {
    model: &'static str,
    k: f64,
    c: f64,
    z: f64,
    vy: f64,
    fixed_points: Vec<Gait>,
    #[serde(skip_serializing_if = "Option::is_none")]
    reason: Option<String>,
}

fn gait(kind: ModelKind, fp: &FixedPoint) -> Gait {
    let e = fp.stability.eigenvalues;
    let c = fp.control;
    Gait {
        theta: c.theta_td,
        alpha: (kind == ModelKind::TdSlip).then_some(c.alpha),
        c0: (kind == ModelKind::MdSlip).then_some(c.c0),
        c1: (kind == ModelKind::MdSlip).then_some(c.c1),
        eigenvalues: [[e[0].re, e[0].im], [e[1].re, e[1].im]],
        trivial_eigenvalue: fp.stability.trivial,
        max_abs_eigenvalue: fp.stability.max_abs,
        stable: fp.stability.stable,
        residual: fp.residual,
        stance_time: fp.stance_time,
        theta_lo: fp.theta_lo,
        jacobian: fp.jacobian,
        jacobian_method: fp.jacobian_method.label(),
    }
}

pub fn run(args: &FixedPointArgs) -> Result<()> {
    print(&report(&args.config())?, args.json)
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

/// The gaits the command finds (or why there are none).
pub fn report(args: &FixedPointConfig) -> Result<Report> {
    args.validate().map_err(crate::args::flag_error)?;
    let (model, c, settings) =
        hoplab::study::gaits::leg(args.model, args.k, args.c, args.rtol).map_err(crate::args::flag_error)?;
    let kind = args.model;
    let unknowns = match (kind, args.theta) {
        (ModelKind::MdSlip, Some(theta)) => {
            hoplab::models::Control::slip(theta).validate().map_err(|e| anyhow::anyhow!("--{e}"))?;
            Unknowns::MdC0C1 { theta }
        }
        (_, Some(_)) => bail!("--theta is solved for, not given, except for md-slip (where it fixes the touchdown angle and C0, C1 are solved)"),
        _ => match Unknowns::natural(&model) {
            Ok(u) => u,
            Err(e) => return answer(args, kind, c, Vec::new(), Some(e.to_string())),
        },
    };
    let o = Options {
        jacobian_step: args.step,
        scheme: if args.central { Difference::Central } else { Difference::Forward },
        exact_jacobian: !args.fd,
        ..Options::with_settings(settings)
    };
    match fixed_points(&model, args.target(), unknowns, &o) {
        Ok(fps) => answer(args, kind, c, fps.iter().map(|f| gait(kind, f)).collect(), None),
        Err(FixedPointError::InvalidTarget(why)) => bail!("--{why}"),
        Err(e @ FixedPointError::NoFixedPoint(_)) => answer(args, kind, c, Vec::new(), Some(e.to_string())),
    }
}

fn answer(
    args: &FixedPointConfig,
    kind: ModelKind,
    c: f64,
    gaits: Vec<Gait>,
    reason: Option<String>,
) -> Result<Report> {
    Ok(Report { model: kind.name(), k: args.k, c, z: args.z, vy: args.vy, fixed_points: gaits, reason })
}

/// Prints the report as the command does: JSON, or the text summary.
pub fn print(r: &Report, json: bool) -> Result<()> {
    if json {
        outln!("{}", serde_json::to_string_pretty(r)?);
        return Ok(());
    }
    outln!("{} (k = {}, c = {}): periodic gaits through z* = {}, ydot* = {}", r.model, r.k, r.c, r.z, r.vy);
    if let Some(why) = &r.reason {
        outln!("{why}");
    }
    for (i, g) in r.fixed_points.iter().enumerate() {
        let mut ctl = format!("theta_td = {:.12}", g.theta);
        if let Some(a) = g.alpha {
            ctl += &format!(", alpha = {a:.12}");
        }
        if let (Some(c0), Some(c1)) = (g.c0, g.c1) {
            ctl += &format!(", C0 = {c0:.12}, C1 = {c1:.12}");
        }
        let eig = |e: [f64; 2]| if e[1] == 0.0 { format!("{:.6}", e[0]) } else { format!("{:.6} {:+.6}i", e[0], e[1]) };
        outln!(
            "  #{}: {ctl}\n      eigenvalues {}, {}{}; {} (max |lambda| = {:.6}); residual {:.1e}",
            i + 1,
            eig(g.eigenvalues[0]),
            eig(g.eigenvalues[1]),
            g.trivial_eigenvalue
                .map(|t| format!(" (#{} is the trivial 1 of the gait family)", t + 1))
                .unwrap_or_default(),
            if g.stable { "stable" } else { "unstable" },
            g.max_abs_eigenvalue,
            g.residual
        );
    }
    Ok(())
}

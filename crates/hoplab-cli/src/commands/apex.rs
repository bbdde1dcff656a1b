//! `hoplab apex`: the apex-to-apex return map applied N times.

use crate::args::{flag_error, ModelArgs};
use anyhow::Result;
use clap::Args;
use hoplab::models::apex_map::{stride, LegEvent};
use hoplab::study::gaits::ApexConfig;
use serde::Serialize;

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

/// The JSON answer of `hoplab apex` (all quantities non-dimensional).
#[derive(Debug, Serialize)]
pub struct ApexReport {
    pub model: &'static str,
    pub k: f64,
    pub c: f64,
    pub theta: f64,
    pub alpha: f64,
    pub c0: f64,
    pub c1: f64,
    /// "apex" when the last stride reached an apex, "fall" otherwise.
    pub outcome: &'static str,
    pub strides_requested: usize,
    pub strides_completed: usize,
    /// Apex after the last completed stride.
    pub z: f64,
    pub vy: f64,
    /// Horizontal distance travelled from the initial apex.
    pub y: f64,
    pub t: f64,
    /// Stance time of the last stride.
    pub stance_time: Option<f64>,
    pub touchdown: Option<LegEvent>,
    pub liftoff: Option<LegEvent>,
    pub fall_reason: Option<String>,
    pub fall_code: Option<&'static str>,
}

/// The report of an apex study (flags or a scenario file).
pub fn report(config: &ApexConfig) -> Result<ApexReport> {
    hoplab::experiment::strides(config.strides, hoplab::experiment::MAX_STRIDES).map_err(flag_error)?;
    let s = config.setup().map_err(flag_error)?;
    // Only the last stride is reported: keep it alone, not all of them.
    let mut last = stride(&s.model, &s.terrain, s.apex, &s.control, &s.settings, None);
    let mut completed = usize::from(last.next.is_ok());
    while completed < config.strides {
        let Ok(a) = &last.next else { break };
        last = stride(&s.model, &s.terrain, *a, &s.control, &s.settings, None);
        completed += usize::from(last.next.is_ok());
    }
    let end = match &last.next {
        Ok(a) => *a,
        Err(_) => last.start,
    };
    Ok(ApexReport {
        model: s.kind.name(),
        k: s.k,
        c: s.c,
        theta: s.control.theta_td,
        alpha: s.control.alpha,
        c0: s.control.c0,
        c1: s.control.c1,
        outcome: if last.next.is_ok() { "apex" } else { "fall" },
        strides_requested: config.strides,
        strides_completed: completed,
        z: end.z,
        vy: end.vy,
        y: end.y,
        t: end.t,
        stance_time: last.stance_time(),
        touchdown: last.touchdown,
        liftoff: last.liftoff,
        fall_reason: last.next.as_ref().err().map(|f| f.to_string()),
        fall_code: last.next.as_ref().err().map(|f| f.code().as_str()),
    })
}

fn event_line(name: &str, e: &LegEvent) -> String {
    format!(
        "  {name:<9} t = {:.10}  y = {:.10}  z = {:.10}  ydot = {:.10}  zdot = {:.10}\n            r = {:.10}  theta = {:.10}  rdot = {:.10}  thetadot = {:.10}",
        e.t, e.y, e.z, e.ydot, e.zdot, e.r, e.theta, e.rdot, e.thetadot
    )
}

pub fn run(args: &ApexArgs) -> Result<()> {
    print(&report(&args.model.config(args.strides))?, args.json)
}

/// Prints the report as the command does: JSON, or the text summary.
pub fn print(r: &ApexReport, json: bool) -> Result<()> {
    if json {
        outln!("{}", serde_json::to_string_pretty(r)?);
        return Ok(());
    }
    outln!(
        "{} (k = {}, c = {}), theta_td = {}, {} of {} strides completed",
        r.model,
        r.k,
        r.c,
        r.theta,
        r.strides_completed,
        r.strides_requested
    );
    match &r.fall_reason {
        None => outln!("apex: z = {:.12}  vy = {:.12}  y = {:.12}  t = {:.12}", r.z, r.vy, r.y, r.t),
        Some(why) => {
            outln!("fall in stride {}: {why}\nlast apex: z = {:.12}  vy = {:.12}", r.strides_completed + 1, r.z, r.vy)
        }
    }
    if let Some(ts) = r.stance_time {
        outln!("stance time of the last stride: {ts:.12}");
    }
    if let Some(e) = &r.touchdown {
        outln!("{}", event_line("touchdown", e));
    }
    if let Some(e) = &r.liftoff {
        outln!("{}", event_line("liftoff", e));
    }
    Ok(())
}

//! Paper 2's single runs (Sects. 2-4): the apex map applied N times, the periodic gaits through
//! an apex state with their stability, and the stability maps over a grid of apex states
//! (Figs. 5-7). Each as a report (what `--json` prints), its text, and a run into a folder.

use super::{chunked, finish, list, names, sorted, Front, Ran};
use crate::analysis::gaits::fixed_point::{fixed_points, FixedPoint, FixedPointError, Options, Unknowns};
use crate::analysis::gaits::stability::Difference;
use crate::analysis::gaits::trajectory::simulate;
use crate::models::apex_map::{stride, LegEvent};
use crate::models::{Model, ModelKind};
use crate::report::animation;
use crate::report::maps::{stable_share, versus_heatmap, write, MapRow, ModelMap};
use crate::study::executor::Outcome;
use crate::study::gaits::{ApexConfig, FixedPointConfig, Setup, StabilityMapConfig};
use crate::study::kinds::Kind;
use anyhow::{bail, Result};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// `writeln!` into a String (which cannot fail).
macro_rules! wl {
    ($text:expr, $($t:tt)*) => {{
        let _ = writeln!($text, $($t)*);
    }};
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
pub fn apex_report(config: &ApexConfig) -> Result<ApexReport> {
    apex_report_on(config, &config.setup()?)
}

fn apex_report_on(config: &ApexConfig, s: &Setup) -> Result<ApexReport> {
    crate::experiment::strides(config.strides, crate::experiment::MAX_STRIDES)?;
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

/// The report as text (what the CLI prints).
pub fn apex_text(r: &ApexReport) -> String {
    let mut text = String::new();
    wl!(
        text,
        "{} (k = {}, c = {}), theta_td = {}, {} of {} strides completed",
        r.model,
        r.k,
        r.c,
        r.theta,
        r.strides_completed,
        r.strides_requested
    );
    match &r.fall_reason {
        None => wl!(text, "apex: z = {:.12}  vy = {:.12}  y = {:.12}  t = {:.12}", r.z, r.vy, r.y, r.t),
        Some(why) => {
            wl!(
                text,
                "fall in stride {}: {why}\nlast apex: z = {:.12}  vy = {:.12}",
                r.strides_completed + 1,
                r.z,
                r.vy
            )
        }
    }
    if let Some(ts) = r.stance_time {
        wl!(text, "stance time of the last stride: {ts:.12}");
    }
    if let Some(e) = &r.touchdown {
        wl!(text, "{}", event_line("touchdown", e));
    }
    if let Some(e) = &r.liftoff {
        wl!(text, "{}", event_line("liftoff", e));
    }
    text
}

/// `kind = "apex"`: the report as summary.json and the trajectory's animation page.
pub fn apex(config: &ApexConfig, dir: &Path) -> Result<Outcome<Ran>> {
    super::folder(dir)?;
    let s = config.setup()?;
    let r = apex_report_on(config, &s)?;
    // The animation page of up to 50 strides from the apex (without the CSVs and plots).
    let traj = simulate(&s.model, &s.terrain, s.apex, &s.control, config.strides.clamp(1, 50), 0.005, &s.settings);
    animation::write(dir, &animation::slip_page(&s.title(), &traj, s.k, s.c, s.control.theta_td, &s.terrain))?;
    finish(dir, serde_json::to_string_pretty(&r)?, apex_text(&r))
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
pub struct FixedPointReport {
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

/// The gaits the command finds (or why there are none).
pub fn fixed_point_report(args: &FixedPointConfig) -> Result<FixedPointReport> {
    args.validate()?;
    let (model, c, settings) = crate::study::gaits::leg(args.model, args.k, args.c, args.rtol)?;
    let kind = args.model;
    let unknowns = match args.theta {
        // validate(): a given theta is md-slip's, and C0, C1 are solved for.
        Some(theta) => Unknowns::MdC0C1 { theta },
        None => match Unknowns::natural(&model) {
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
        Err(FixedPointError::InvalidTarget(why)) => bail!("{why}"),
        Err(e @ FixedPointError::NoFixedPoint(_)) => answer(args, kind, c, Vec::new(), Some(e.to_string())),
    }
}

fn answer(
    args: &FixedPointConfig,
    kind: ModelKind,
    c: f64,
    gaits: Vec<Gait>,
    reason: Option<String>,
) -> Result<FixedPointReport> {
    Ok(FixedPointReport { model: kind.name(), k: args.k, c, z: args.z, vy: args.vy, fixed_points: gaits, reason })
}

/// The report as text (what the CLI prints).
pub fn fixed_point_text(r: &FixedPointReport) -> String {
    let mut text = String::new();
    wl!(text, "{} (k = {}, c = {}): periodic gaits through z* = {}, ydot* = {}", r.model, r.k, r.c, r.z, r.vy);
    if let Some(why) = &r.reason {
        wl!(text, "{why}");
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
        wl!(
            text,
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
    text
}

/// `kind = "fixed-point"`: the report as summary.json.
pub fn fixed_point(config: &FixedPointConfig, dir: &Path) -> Result<Outcome<Ran>> {
    super::folder(dir)?;
    let r = fixed_point_report(config)?;
    finish(dir, serde_json::to_string_pretty(&r)?, fixed_point_text(&r))
}

/// One model's line of a stability map's summary.
#[derive(Debug, Serialize)]
struct MapSummary {
    model: &'static str,
    c: f64,
    cells: usize,
    stable_pct: f64,
    /// The study's wall time (the maps of both models are one batch of cells).
    seconds: f64,
}

/// `kind = "stability-map"` (Figs. 5-7): every cell's gait and stability, per model (and the
/// `versus` model, with the cell-by-cell comparison), as tables and maps. The cells of both
/// models are one batch (the model's cells, then the versus model's), chunked: resumable and
/// shardable.
pub fn stability_map(config: &StabilityMapConfig, dir: &Path, front: &Front) -> Result<Outcome<Ran>> {
    super::folder(dir)?;
    config.validate()?;
    let grid = config.grid()?;
    let (model, c, settings) = crate::study::gaits::leg(config.model, config.k, config.c, config.rtol)?;
    let options = Options::with_settings(settings);
    let mut models = vec![(config.model, model, c)];
    if let Some(vk) = config.versus {
        let vc = crate::experiment::versus_c(vk, config.c);
        models.push((vk, Model::new(vk, config.k, vc).map_err(|e| anyhow::anyhow!("versus: {e}"))?, vc));
    }
    let unknowns = models
        .iter()
        .map(|(kind, m, _)| Unknowns::natural(m).map_err(|e| anyhow::anyhow!("model {}: {e}", kind.name())))
        .collect::<Result<Vec<_>>>()?;
    let started = std::time::Instant::now();
    let chunk = front.chunk.unwrap_or(100);
    let manifest = serde_json::json!({ "command": Kind::StabilityMap.name(), "hoplab": env!("CARGO_PKG_VERSION"), "config": config, "chunk": chunk });
    let cells = grid.cells();
    let units = cells * models.len();
    let cell = |u: usize| {
        let i = u / cells;
        vec![MapRow::from(&crate::analysis::gaits::stability_map::cell(
            &models[i].1,
            unknowns[i],
            &grid,
            &options,
            u % cells,
        ))]
    };
    let mut rows = complete!(chunked(front, dir, Kind::StabilityMap, units, chunk, "cells", |e, s| {
        e.run(s, &manifest, units, cell)
    })?)
    .into_iter();
    let seconds = started.elapsed().as_secs_f64();
    let maps: Vec<ModelMap> = models
        .iter()
        .map(|&(kind, _, c)| ModelMap { kind, c, rows: rows.by_ref().take(cells).collect(), seconds })
        .collect();
    let (mut files, mut lines, mut text) = (Vec::new(), Vec::new(), String::new());
    for m in &maps {
        files.extend(write(front.output, dir, &grid, m)?);
        let (share, n) = (100.0 * stable_share(&m.rows), m.rows.len());
        wl!(text, "{}: {share:.1}% of {n} cells stable", m.kind.name());
        lines.push(MapSummary { model: m.kind.name(), c: m.c, cells: n, stable_pct: share, seconds });
    }
    wl!(text, "{units} cells in {seconds:.2} s");
    if let [first, second] = &maps[..] {
        let stem = format!("{}-vs-{}", first.kind.name(), second.kind.name());
        files.extend(front.output.heatmap(dir, &stem, &versus_heatmap(&grid, first, second), (1000, 650))?);
    }
    #[derive(Serialize)]
    struct Summary<'a, G> {
        files: Vec<PathBuf>,
        grid: &'a G,
        maps: &'a [MapSummary],
    }
    list(&mut text, &files);
    let summary = Summary { files: names(dir, &files), grid: &grid, maps: &lines };
    finish(dir, sorted(&summary)?, text)
}

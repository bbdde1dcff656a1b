//! Paper 1's scenario runs as tables, figures and animation pages: drops on compliant ground
//! (Figs. 4-7), the vertical hopper, the monopod's runs with their per-stride records (Figs. 9-12),
//! set-point maps and the Monte Carlo levels' figure.

use super::animation;
use super::figure::*;
use super::output::{rows_csv as write_csv, Output};
use crate::analysis::contact::drop::{DropError, DropOutcome, ImpactSample};
use crate::analysis::contact::two_body_drop::TwoBodyOutcome;
use crate::analysis::monopod::monopod_run::{MonopodRun, StrideRow};
use crate::controllers::ControllerRecord;
use crate::ground::contact::{GroundMemory, Spot};
use crate::scenario::{ControllerName, Drop, DropsScenario, HopperScenario, MonopodScenario, Plot};
use crate::study::columns::Table;
use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One drop's outcome, for the summary and the report.
/// One drop of a scenario: its label, the body (`ball` or `two-body`), the outcome (a ball drop
/// as the one-body case of the two-body outcome: no rebounds, no leg damper), the paper's numbers.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DropRow {
    pub label: String,
    pub body: Body,
    #[serde(flatten)]
    pub outcome: TwoBodyOutcome,
    /// The paper's numbers, by field.
    pub paper: BTreeMap<String, f64>,
}

/// What was dropped: a ball (Sect. 3's single body) or the two-body system (Fig. 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Body {
    Ball,
    TwoBody,
}

impl std::ops::Deref for DropRow {
    type Target = TwoBodyOutcome;
    fn deref(&self) -> &TwoBodyOutcome {
        &self.outcome
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct HopperRow {
    pub label: String,
    #[serde(flatten)]
    pub outcome: crate::analysis::contact::vertical_hopper::HopperOutcome,
    pub duration: f64,
}

impl DropRow {
    pub fn ball(label: &str, o: DropOutcome, paper: BTreeMap<String, f64>) -> Self {
        Self { label: label.into(), body: Body::Ball, outcome: o.into(), paper }
    }
    pub fn two_body(label: &str, outcome: TwoBodyOutcome, paper: BTreeMap<String, f64>) -> Self {
        Self { label: label.into(), body: Body::TwoBody, outcome, paper }
    }
}

/// Runs every drop of a scenario, in order; with a footprint they share one ground memory,
/// returned after the run.
pub fn drops(s: &DropsScenario) -> Result<(Vec<DropRow>, Option<GroundMemory>)> {
    let mut memory = s.footprint.map(GroundMemory::new).transpose()?;
    let mut rows = Vec::new();
    for (i, spec) in s.drop.iter().enumerate() {
        let spot = memory.as_ref().map(|m| m.spot_at(spec.x)).unwrap_or_default();
        let row = drop_on(s, i, spot)?;
        if let Some(m) = memory.as_mut() {
            m.record(spec.x, Spot { y_e: row.residual_depth, impacts: row.spot.impacts });
        }
        rows.push(row);
    }
    Ok((rows, memory))
}

/// Drop `i` of a scenario on a spot with the given memory (fresh ground: `Spot::default()`).
pub fn drop_on(s: &DropsScenario, i: usize, spot: Spot) -> Result<DropRow> {
    let (settings, dt) = (s.solver.settings(), s.solver.impact_sample_dt());
    let spec = &s.drop[i];
    let fail = |e: DropError| anyhow::anyhow!("drop[{i}] ({}): {e}", spec.label);
    let paper = spec.paper.clone();
    Ok(match spec.build(i)? {
        Drop::Ball(d) => DropRow::ball(&spec.label, d.run_on(spot, &settings, dt).map_err(fail)?, paper),
        Drop::TwoBody(d) => DropRow::two_body(&spec.label, d.run_on(spot, &settings, dt).map_err(fail)?, paper),
    })
}

pub fn slug(i: usize, label: &str) -> String {
    let s: String =
        label.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '-' }).collect();
    let s = s.split('-').filter(|p| !p.is_empty()).collect::<Vec<_>>().join("-");
    format!("{i}-{}", &s[..s.len().min(40)])
}

const COLOURS: [Rgb; 5] = [BLUE, ORANGE, GREEN, RED, GRAY];

/// Force against depth for every drop (Figs. 4, 6).
pub fn force_depth(title: &str, rows: &[DropRow]) -> Panel {
    Panel {
        title: title.into(),
        x_label: "penetration depth [mm]".into(),
        y_label: "ground force [N]".into(),
        series: rows
            .iter()
            .enumerate()
            .map(|(k, r)| {
                Series::line(
                    &r.label,
                    COLOURS[k % COLOURS.len()],
                    r.samples.iter().map(|s| (1e3 * s.depth, s.force)).collect(),
                )
            })
            .collect(),
        equal_aspect: false,
    }
}

/// Force against time from first contact, one panel per drop, the rebounds (lower body in the
/// air, force zero) marked in red along the axis (Fig. 7).
pub fn force_time(rows: &[DropRow]) -> Vec<Panel> {
    rows.iter()
        .map(|r| {
            let t0 = r.samples.first().map(|s| s.t).unwrap_or(0.0);
            let mut series = vec![Series::line(
                "ground force",
                BLUE,
                r.samples.iter().map(|s| (1e3 * (s.t - t0), s.force)).collect(),
            )];
            for (k, [a, b]) in r.rebound_intervals.iter().enumerate() {
                let mut s =
                    Series::line("rebound (foot in the air)", RED, vec![(1e3 * (a - t0), 0.0), (1e3 * (b - t0), 0.0)]);
                s.width = 6;
                if k > 0 {
                    s.label = None;
                }
                series.push(s);
            }
            Panel {
                title: format!("{}: {} recompressions, {} rebounds", r.label, r.recompressions, r.rebounds),
                x_label: "time from first contact [ms]".into(),
                y_label: "ground force [N]".into(),
                series,
                equal_aspect: false,
            }
        })
        .collect()
}

pub fn write_drops(
    out: &dyn Output,
    s: &DropsScenario,
    rows: &[DropRow],
    memory: Option<&GroundMemory>,
    dir: &Path,
) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    if let Some(m) = memory {
        // The crater profile: permanent depth of every struck spot, drawn as pits of the footprint's width.
        let mut pts = Vec::new();
        for (x, y) in m.profile() {
            let w = m.footprint.max(1e-4);
            pts.extend([(x - w, 0.0), (x - w, -1e3 * y), (x + w, -1e3 * y), (x + w, 0.0)]);
        }
        let panel = Panel {
            title: format!("{}: crater profile after the run", s.title),
            x_label: "x along the ground [m]".into(),
            y_label: "surface [mm] (permanent depth below 0)".into(),
            series: vec![Series::line("ground surface", GRAY, pts)],
            equal_aspect: false,
        };
        files.extend(out.figure(dir, "crater-profile", &[panel], 1, (900, 400))?);
    }
    for (i, r) in rows.iter().enumerate() {
        let path = dir.join(format!("{}.csv", slug(i, &r.label)));
        write_csv(&path, &r.samples)?;
        files.push(path);
    }
    if s.plots.contains(&Plot::ForceDepth) {
        files.extend(out.figure(dir, "force-depth", &[force_depth(&s.title, rows)], 1, (900, 600))?);
    }
    if s.plots.contains(&Plot::ForceTime) {
        let panels = force_time(rows);
        files.extend(out.figure(dir, "force-time", &panels, 1, (900, 400 * panels.len() as u32))?);
    }
    Ok(files)
}

/// Hopper `i` of a scenario: its row (the series taken out), its ground-force series and its
/// page's view.
pub fn hopper(s: &HopperScenario, i: usize) -> Result<(HopperRow, Vec<ImpactSample>, animation::RunView)> {
    let spec = &s.hopper[i];
    let h = spec.build(i)?;
    let mut o = h
        .run(&s.solver.settings(), s.solver.impact_sample_dt())
        .map_err(|e| anyhow::anyhow!("hopper[{i}] ({}): {e}", spec.label))?;
    let view = animation::hopper_view(&spec.label, &h, &o);
    o.motion = Vec::new();
    let samples = std::mem::take(&mut o.samples);
    Ok((HopperRow { label: spec.label.clone(), outcome: o, duration: h.duration }, samples, view))
}

/// Per-stride table of one controller run: CSV and Parquet.
pub fn stride_table(r: &[StrideRow]) -> Table {
    use crate::study::columns::Column::{F64, U64};
    let f = |g: fn(&StrideRow) -> f64| F64(r.iter().map(g).collect());
    let mut t = Table::default();
    t.push("stride", U64(r.iter().map(|s| s.stride as u64).collect()));
    t.push("region", U64(r.iter().map(|s| s.segment as u64).collect()));
    t.push("t_apex_s", f(|s| s.t_apex));
    t.push("apex_height_m", f(|s| s.apex_height));
    t.push("forward_speed_mps", f(|s| s.forward_speed));
    t.push("h_des_m", f(|s| s.h_des));
    t.push("xdot_des_mps", f(|s| s.xdot_des));
    t.push("gamma_td_cmd_rad", f(|s| s.stance.gamma_cmd));
    t.push("gamma_td_rad", f(|s| s.stance.gamma_td));
    t.push("gamma_lo_rad", f(|s| s.stance.gamma_lo));
    t.push("gamma_next_eq41_rad", f(|s| s.gamma_next));
    t.push(
        "gamma_next_eq42_rad",
        f(|s| match s.plan {
            ControllerRecord::XMp2(p) => p.gamma_eq42,
            ControllerRecord::None => f64::NAN,
        }),
    );
    t.push("stance_torque_Nm", f(|s| s.stance.torque));
    t.push("stance_s", f(|s| s.stance.t_liftoff - s.stance.t_touchdown));
    t.push("slip_s", f(|s| s.stance.slip_time));
    t.push("slip_after_touchdown_s", f(|s| s.stance.slip_start));
    t.push("instances", U64(r.iter().map(|s| s.stance.instances as u64).collect()));
    t.push("recompressions", U64(r.iter().map(|s| s.stance.recompressions as u64).collect()));
    t.push("ground_work_J", f(|s| s.stance.ground_work));
    t.push("friction_work_J", f(|s| s.stance.friction_work));
    t.push("stance_damper_work_J", f(|s| s.stance.damper_work));
    t.push("stance_actuator_work_J", f(|s| s.stance.actuator_work));
    t.push("flight_damper_work_J", f(|s| s.stance.flight_damper_work));
    t.push("flight_actuator_work_J", f(|s| s.stance.flight_actuator_work));
    t.push("y_min_m", f(|s| s.stance.y_min));
    t
}

/// One controller run's per-stride table as CSV and Parquet.
pub fn write_strides(out: &dyn Output, dir: &Path, name: &str, strides: &[StrideRow]) -> Result<()> {
    let t = stride_table(strides);
    out.table(&dir.join(format!("{name}-strides")), &t).map(|_| ())
}

/// Apex height and forward speed by stride for every run, with the commanded values of the
/// longest run (paper 1, Figs. 2, 10, 12).
pub fn apex_plot(
    out: &dyn Output,
    dir: &Path,
    stem: &str,
    title: &str,
    runs: &[(&str, &[StrideRow])],
) -> Result<Vec<PathBuf>> {
    let colours = [RED, ORANGE, BLUE, GREEN, GRAY];
    let (mut hs, mut vs) = (Vec::new(), Vec::new());
    for (k, (name, strides)) in runs.iter().enumerate() {
        let col = colours[k % colours.len()];
        hs.push(Series::line(name, col, strides.iter().map(|r| (r.stride as f64, r.apex_height)).collect()));
        vs.push(Series::line(name, col, strides.iter().map(|r| (r.stride as f64, r.forward_speed)).collect()));
    }
    // The commanded line and the region boundaries follow the first of the longest runs (the
    // runs cross the boundaries at their own strides).
    let longest = runs.iter().map(|r| r.1).rev().max_by_key(|s| s.len()).unwrap_or(&[]);
    let mut hd = Series::line("commanded", GRAY, longest.iter().map(|r| (r.stride as f64, r.h_des)).collect());
    let mut vd = Series::line("commanded", GRAY, longest.iter().map(|r| (r.stride as f64, r.xdot_des)).collect());
    hd.style = Style::Dashed;
    vd.style = Style::Dashed;
    hs.push(hd);
    vs.push(vd);
    // Region boundaries (the ground changes) as dotted verticals across each panel.
    for series in [&mut hs, &mut vs] {
        let ys = series.iter().flat_map(|s| s.points.iter().map(|p| p.1)).filter(|y| y.is_finite());
        let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |a, y| (a.0.min(y), a.1.max(y)));
        for w in longest.windows(2).filter(|w| w[1].segment != w[0].segment) {
            let x = w[0].stride as f64 + 0.5;
            series.push(Series::unlabelled(GRAY, Style::Dashed, vec![(x, lo), (x, hi)]));
        }
    }
    let panels = [
        Panel {
            title: format!("{title}: (a) apex height"),
            x_label: "stride".into(),
            y_label: "apex height [m]".into(),
            series: hs,
            equal_aspect: false,
        },
        Panel {
            title: "(b) forward speed at apex".into(),
            x_label: "stride".into(),
            y_label: "forward speed [m/s]".into(),
            series: vs,
            equal_aspect: false,
        },
    ];
    out.figure(dir, stem, &panels, 1, (1000, 800))
}

/// Success, on-target share and steady speed error (mean +- std) against the noise level, one
/// line per controller.
pub fn noise_figure(
    out: &dyn Output,
    s: &MonopodScenario,
    levels: &[crate::scenario::LevelOutcome],
    dir: &Path,
    stem: &str,
) -> Result<Vec<PathBuf>> {
    let colours = [BLUE, ORANGE, GREEN, RED];
    let mut names: Vec<&str> = Vec::new();
    for l in levels {
        if !names.contains(&l.controller.as_str()) {
            names.push(&l.controller);
        }
    }
    let (mut ok, mut speed, mut height) = (Vec::new(), Vec::new(), Vec::new());
    for (k, c) in names.iter().enumerate() {
        let mine: Vec<_> = levels.iter().filter(|l| l.controller == *c).collect();
        let col = colours[k % colours.len()];
        ok.push(Series::line(
            &format!("{c}: not fallen"),
            col,
            mine.iter().map(|l| (l.level as f64, l.success_pct)).collect(),
        ));
        let mut on = Series::line(
            &format!("{c}: within 1 % / 2 %"),
            col,
            mine.iter().map(|l| (l.level as f64, l.on_target_pct)).collect(),
        );
        on.style = Style::Dashed;
        ok.push(on);
        type Pick = fn(&crate::scenario::LevelOutcome) -> crate::scenario::Stat;
        let picks: [(&mut Vec<Series>, Pick); 2] = [(&mut speed, |l| l.xdot_err_pct), (&mut height, |l| l.h_err_pct)];
        for (panel, f) in picks {
            panel.push(Series::line(
                &format!("{c}: mean"),
                col,
                mine.iter().map(|l| (l.level as f64, f(l).mean)).collect(),
            ));
            let mut band = Series::line(
                &format!("{c}: mean +- std"),
                col,
                mine.iter().map(|l| (l.level as f64, f(l).mean + f(l).std)).collect(),
            );
            band.style = Style::Dashed;
            panel.push(band);
            panel.push(Series::unlabelled(
                col,
                Style::Dashed,
                mine.iter().map(|l| (l.level as f64, f(l).mean - f(l).std)).collect(),
            ));
        }
    }
    let names_of_levels = s
        .monte_carlo
        .as_ref()
        .map(|m| m.level.iter().enumerate().map(|(i, l)| format!("{i} {}", l.name)).collect::<Vec<_>>().join(", "))
        .unwrap_or_default();
    let x_label = format!("noise level ({names_of_levels})");
    let panels = [
        Panel {
            title: format!("{}: runs that kept hopping", s.title),
            x_label: x_label.clone(),
            y_label: "runs [%]".into(),
            series: ok,
            equal_aspect: false,
        },
        Panel {
            title: "steady forward-speed error".into(),
            x_label: x_label.clone(),
            y_label: "xdot error [%]".into(),
            series: speed,
            equal_aspect: false,
        },
        Panel {
            title: "steady apex-height error".into(),
            x_label,
            y_label: "h error [%]".into(),
            series: height,
            equal_aspect: false,
        },
    ];
    out.figure(dir, stem, &panels, 1, (1000, 1100))
}

/// The (controller, ground) pairs of a map's cells, in their order.
pub fn map_keys(cells: &[crate::scenario::MapCell]) -> Vec<(&'static str, &str)> {
    let mut keys: Vec<(&str, &str)> = Vec::new();
    for c in cells {
        if !keys.contains(&(c.controller, c.ground.as_str())) {
            keys.push((c.controller, c.ground.as_str()));
        }
    }
    keys
}

/// The number of cells of a setpoint-map (for a progress bar).
pub fn map_size(s: &MonopodScenario) -> Result<usize> {
    let m = s.map.as_ref().context("a [map] table")?;
    let grounds = if m.grounds.is_empty() { 1 } else { m.grounds.len() };
    Ok(s.controllers.len() * grounds * m.x.n * m.y.n)
}

/// Runs a setpoint-map's cells, `tick()` once per cell; returns them and the wall time [s].
pub fn run_map(s: &MonopodScenario, tick: &(dyn Fn() + Sync)) -> Result<(Vec<crate::scenario::MapCell>, f64)> {
    let t0 = std::time::Instant::now();
    let cells = s.run_map(tick)?;
    Ok((cells, t0.elapsed().as_secs_f64()))
}

/// One heat map per controller and ground (`PREFIX-K-CONTROLLER-GROUND.png/svg`): where the
/// robot fell (on a course, in which region), hopped off target, or met 1 % / 2 %.
pub fn map_figures(
    out: &dyn Output,
    s: &MonopodScenario,
    cells: &[crate::scenario::MapCell],
    dir: &Path,
    prefix: &str,
) -> Result<Vec<PathBuf>> {
    use crate::scenario::MapCell;
    let m = s.map.as_ref().context("a [map] table")?;
    let mut files = Vec::new();
    let keys = map_keys(cells);
    let (hx, hy) = (m.x.half_step(), m.y.half_step());
    let (miss_c, ok_c) = (ORANGE, GREEN);
    // On a course of several regions, where it fell (Okabe-Ito vermillion, reddish purple, grey).
    let fell_c = [RED, Rgb(204, 121, 167), GRAY];
    let course = m.grounds.is_empty() && s.region.len() > 1;
    let fell_legend: Vec<(String, Rgb)> = if course {
        s.region
            .iter()
            .enumerate()
            .map(|(i, r)| (format!("fell in region {i} ({})", r.ground.label()), fell_c[i % fell_c.len()]))
            .collect()
    } else {
        vec![("fell".into(), fell_c[0])]
    };
    for (k, (c, g)) in keys.iter().enumerate() {
        let mine: Vec<&MapCell> = cells.iter().filter(|x| x.controller == *c && x.ground == *g).collect();
        let heat = Heatmap {
            title: if course || m.grounds.is_empty() {
                format!("{}: {c}", s.title)
            } else {
                format!("{}: {c} on {g} ground", s.title)
            },
            x_label: m.x.param.label().into(),
            y_label: m.y.param.label().into(),
            x_range: (m.x.from.min(m.x.to) - hx, m.x.from.max(m.x.to) + hx),
            y_range: (m.y.from.min(m.y.to) - hy, m.y.from.max(m.y.to) + hy),
            cells: mine
                .iter()
                .map(|x| {
                    let col = match x.fell_region {
                        Some(r) if course => fell_c[r % fell_c.len()],
                        Some(_) => fell_c[0],
                        None if x.on_target() => ok_c,
                        None => miss_c,
                    };
                    (x.x - hx, x.x + hx, x.y - hy, x.y + hy, col)
                })
                .collect(),
            legend: fell_legend
                .iter()
                .cloned()
                .chain([("hops, misses 1 % / 2 %".into(), miss_c), ("on target (1 % / 2 %)".into(), ok_c)])
                .collect(),
            colorbar: None,
        };
        files.extend(out.heatmap(dir, &format!("{prefix}-{}", slug(k, &format!("{c} {g}"))), &heat, (900, 650))?);
    }
    Ok(files)
}

/// The animation view of one controller's run, the scenario's ground regions marked.
pub fn monopod_view(s: &MonopodScenario, c: ControllerName, run: &MonopodRun) -> animation::RunView {
    let r = &s.robot;
    let mut view = animation::monopod_view(c.as_str(), run, r.length, r.body_mass, r.gravity, s.footprint);
    view.regions = s
        .region
        .iter()
        .map(|g| (g.x_start, format!("{} ground: h_des {} m, xdot_des {} m/s", g.ground.label(), g.h_des, g.xdot_des)))
        .collect();
    if let Some(f) = &run.fell {
        view.legend = format!("{}. This run fell: {f}", view.legend);
    }
    view
}

/// The animation page of a monopod scenario: one view per controller.
pub fn monopod_page(s: &MonopodScenario, views: Vec<animation::RunView>) -> animation::Page {
    animation::Page {
        title: s.title.clone(),
        meta: "Detailed Model (paper 1, Sect. 4); SI units: metres, seconds, newtons. Choose the controller above."
            .into(),
        length_unit: "m".into(),
        time_unit: "s".into(),
        runs: views,
    }
}

/// The animation page of a drops scenario: one view per drop.
pub fn drops_page(s: &DropsScenario, rows: &[DropRow]) -> animation::Page {
    let runs = rows
        .iter()
        .filter(|r| !r.samples.is_empty())
        .map(|r| animation::drop_view(&r.label, &r.samples, &r.rebound_intervals))
        .collect();
    animation::Page {
        title: s.title.clone(),
        meta: "Paper 1, Sect. 3: the impact, from first contact; depth in mm (positive into the ground), time in s, played slowed down. Choose the drop above.".into(),
        length_unit: "mm".into(),
        time_unit: "s".into(),
        runs,
    }
}

/// Paper 1, Figs. 11 and 13 for one controller run: the hip torque over the run and, over one
/// gait (apex to apex, stride 10 or the last), the torque, the friction force and the leg angle.
pub fn files_gait(out: &dyn Output, dir: &Path, name: &str, run: &MonopodRun) -> Result<()> {
    if run.samples.is_empty() || run.strides.len() < 2 {
        return Ok(());
    }
    let k = run.strides.len().min(10) - 1;
    let (t0, t1) = (run.strides[k - 1.min(k)].t_apex, run.strides[k].t_apex);
    let gait: Vec<_> = run.samples.iter().filter(|x| x.t >= t0 && x.t <= t1).collect();
    let line = |label: &str, col, pts: Vec<(f64, f64)>| Series::line(label, col, pts);
    let panels = [
        Panel {
            title: format!("{name}: hip torque over the run (paper 1, Fig. 13)"),
            x_label: "time [s]".into(),
            y_label: "torque [N m]".into(),
            series: vec![line("torque", BLUE, run.samples.iter().map(|x| (x.t, x.torque)).collect())],
            equal_aspect: false,
        },
        Panel {
            title: format!(
                "{name}: one gait (stride {}): torque (flight PD, slip compensation, stance)",
                run.strides[k].stride
            ),
            x_label: "time [s]".into(),
            y_label: "torque [N m]".into(),
            series: vec![line("torque", BLUE, gait.iter().map(|x| (x.t, x.torque)).collect())],
            equal_aspect: false,
        },
        Panel {
            title: "the same gait: friction force (paper 1, Fig. 11a)".into(),
            x_label: "time [s]".into(),
            y_label: "tangential ground force [N]".into(),
            series: vec![line(
                "friction",
                RED,
                gait.iter().filter(|x| x.stance).map(|x| (x.t, x.f_tangential)).collect(),
            )],
            equal_aspect: false,
        },
        Panel {
            title: "the same gait: leg angle (paper 1, Fig. 11b)".into(),
            x_label: "time [s]".into(),
            y_label: "leg angle gamma [rad]".into(),
            series: vec![line("gamma", GREEN, gait.iter().map(|x| (x.t, x.gamma)).collect())],
            equal_aspect: false,
        },
    ];
    out.figure(dir, &format!("{name}-gait"), &panels, 1, (1000, 1400))?;
    Ok(())
}

/// Paper 1, Fig. 9 (`MonopodRun::prediction_check`): the plot and its JSON, for a run whose
/// controller keeps a plan (x-MP-II, MP); None otherwise.
pub fn fig9(
    out: &dyn Output,
    dir: &Path,
    robot: &crate::models::detailed_monopod::DetailedMonopod,
    run: &MonopodRun,
) -> Result<Option<serde_json::Value>> {
    let Some(c) = run.prediction_check(robot) else { return Ok(None) };
    let mut pred = Series::line("predicted (eq. 38)", ORANGE, c.predicted.clone());
    pred.style = Style::Dashed;
    let panel = Panel {
        title: format!(
            "{}, stride {}: liftoff height {:.4} m predicted (eq. 39) / {:.4} actual; velocity {:.3} m/s (eq. 40) / {:.3} actual",
            if run.controller == "x-mp-ii" { "x-MP-II" } else { "MP" },
            c.stride, c.liftoff_height_predicted, c.liftoff_height_actual, c.liftoff_velocity_predicted, c.liftoff_velocity_actual
        ),
        x_label: "time from touchdown [s]".into(),
        y_label: "body height [m]".into(),
        series: vec![Series::line("simulated", BLUE, c.simulated.clone()), pred],
        equal_aspect: false,
    };
    let name = format!("{}-prediction", run.controller);
    out.figure(dir, &name, &[panel], 1, (1000, 500))?;
    let row = serde_json::to_value(&c)?;
    crate::study::executor::write_atomic(
        &dir.join(format!("{name}.json")),
        serde_json::to_string_pretty(&row)?.as_bytes(),
    )?;
    Ok(Some(row))
}

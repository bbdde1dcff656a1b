//! Paper 1's kinds run into a folder: drops, hopper, slide, monopod, simple-monopod,
//! setpoint-map and monte-carlo (the summary, the CSV tables, the figures and the page).

use super::{chunked, records, Front, Ran};
use crate::analysis::contact::drop::ImpactSample;
use crate::analysis::monopod::monopod_run::{MonopodRun, Sample, StrideRow};
use crate::ground::contact::{GroundMemory, Spot};
use crate::ground::friction::Tangential;
use crate::report::animation::{self, Page};
use crate::report::figure::{self, Panel, Series, Style};
use crate::report::output::{rows_csv as write_csv, Output};
use crate::report::paper1::*;
use crate::scenario::monte_carlo::levels_markdown;
use crate::scenario::{
    ControllerName, LevelOutcome, MapAxis, MapCell, MonopodScenario, RegionSummary, Scenario, SimpleScenario,
    SlideScenario,
};
use crate::study::executor::Outcome;
use crate::study::kinds::Kind;
use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// A drop's record as a chunk holds it: the row, its spot's whole memory and its series (the
/// row's own serialisation, the summary's, leaves both out).
#[derive(Debug, Serialize, Deserialize)]
struct DropRecord {
    row: DropRow,
    spot: Spot,
    samples: Vec<ImpactSample>,
}

/// A unit of a drops scenario: every drop in order with the ground memory they leave (with a
/// footprint: one unit), or one drop on fresh ground.
#[derive(Debug, Serialize, Deserialize)]
struct DropsUnit {
    drops: Vec<DropRecord>,
    memory: Option<GroundMemory>,
}

impl DropsUnit {
    fn new(rows: Vec<DropRow>, memory: Option<GroundMemory>) -> Self {
        let drops = rows
            .into_iter()
            .map(|mut row| {
                let samples = std::mem::take(&mut row.outcome.samples);
                DropRecord { spot: row.outcome.spot, row, samples }
            })
            .collect();
        Self { drops, memory }
    }
    /// The rows in drop order and the last memory.
    fn join(units: Vec<DropsUnit>) -> (Vec<DropRow>, Option<GroundMemory>) {
        let (mut rows, mut memory) = (Vec::new(), None);
        for u in units {
            rows.extend(u.drops.into_iter().map(|DropRecord { mut row, spot, samples }| {
                (row.outcome.spot, row.outcome.samples) = (spot, samples);
                row
            }));
            memory = u.memory.or(memory);
        }
        (rows, memory)
    }
}

/// A hopper's record: its row, its ground-force series and its page's view.
#[derive(Debug, Serialize, Deserialize)]
struct HopperUnit {
    row: HopperRow,
    samples: Vec<ImpactSample>,
    view: animation::RunView,
}

/// A paper-1 kind (but the set-point maps and Monte Carlo) into `dir`: its runs as one batch
/// of records (resumable, shardable), then its files, summary and text.
pub(super) fn run(scenario: &Scenario, name: &str, dir: &Path, front: &Front) -> Result<Outcome<Ran>> {
    super::folder(dir)?;
    let (out, mut text) = (front.output, String::new());
    let text = &mut text;
    let summary = match scenario {
        Scenario::Drops(s) => {
            let shared = s.footprint.is_some();
            let units = if shared { 1 } else { s.drop.len() };
            let recs = complete!(records(front, dir, Kind::Drops, s, units, "drops", |u| {
                Ok(vec![if shared {
                    let (rows, memory) = drops(s)?;
                    DropsUnit::new(rows, memory)
                } else {
                    DropsUnit::new(vec![drop_on(s, u, Spot::default())?], None)
                }])
            })?);
            let (rows, memory) = DropsUnit::join(recs);
            let files = write_drops(out, s, &rows, memory.as_ref(), dir)?;
            animation::write(dir, &drops_page(s, &rows))?;
            writeln!(text, "{}", s.title)?;
            drops_text(text, &rows)?;
            writeln!(text, "wrote {} files into {}", files.len() + 1, dir.display())?;
            summary(&s.title, Kind::Drops, name, &rows, memory.as_ref())?
        }
        Scenario::Slide(s) => slide(s, name, dir, out, text)?,
        Scenario::Hopper(s) => {
            let units = complete!(records(front, dir, Kind::Hopper, s, s.hopper.len(), "hoppers", |i| {
                let (row, samples, view) = hopper(s, i)?;
                Ok(vec![HopperUnit { row, samples, view }])
            })?);
            let mut rows = Vec::new();
            let mut views = Vec::new();
            for (i, HopperUnit { row, samples, view }) in units.into_iter().enumerate() {
                views.push(view);
                write_csv(&dir.join(format!("{}.csv", slug(i, &row.label))), &samples)?;
                let t0 = samples.first().map(|x| x.t).unwrap_or(0.0);
                let force = Panel {
                    title: format!("{}: ground force", row.label),
                    x_label: "time [s]".into(),
                    y_label: "ground force [N]".into(),
                    series: vec![Series::line(
                        "ground force",
                        figure::BLUE,
                        samples.iter().map(|x| (x.t - t0, x.force)).collect(),
                    )],
                    equal_aspect: false,
                };
                let apex = Panel {
                    title: format!("{}: apex heights of the upper mass", row.label),
                    x_label: "hop".into(),
                    y_label: "apex height [m]".into(),
                    series: vec![Series::line(
                        "apex",
                        figure::ORANGE,
                        row.outcome.apex_heights.iter().enumerate().map(|(k, a)| ((k + 1) as f64, *a)).collect(),
                    )],
                    equal_aspect: false,
                };
                out.figure(dir, &slug(i, &row.label), &[force, apex], 1, (900, 800))?;
                let o = &row.outcome;
                writeln!(
                    text,
                    "{}: {} hops, {} contacts ({} rebounds), {} recompressions, crater {:.4} mm after {} impacts, max force {:.1} N, energy balance {:.1e}",
                    row.label, o.hops, o.contacts, o.rebounds, o.recompressions, 1e3 * o.crater_depth, o.impacts, o.max_force, o.energy_balance_error
                )?;
                rows.push(row);
            }
            let page = Page {
                title: s.title.clone(),
                meta: "Vertical hopper on one spot of viscoplastic ground (paper 1, Sects. 3-4: the Fig. 6 two-body system with a leg thrust); SI units (m, s, N). Choose the hopper above.".into(),
                length_unit: "m".into(),
                time_unit: "s".into(),
                runs: views,
            };
            animation::write(dir, &page)?;
            summary(&s.title, Kind::Hopper, name, &rows, None)?
        }
        Scenario::Monopod(s) => complete!(monopod(s, name, dir, front, text)?),
        Scenario::SimpleMonopod(s) => complete!(simple_monopod(s, name, dir, front, text)?),
        Scenario::Paper2(_) | Scenario::Robustness(_) => {
            anyhow::bail!("kind = {}: not a paper-1 kind", scenario.kind().name())
        }
    };
    super::finish(dir, summary, std::mem::take(text))
}

#[derive(Debug, Serialize)]
struct Summary<'a, T> {
    title: &'a str,
    kind: &'a str,
    scenario: &'a str,
    runs: &'a [T],
    /// The ground memory after the run (drops with a footprint): every struck spot.
    #[serde(skip_serializing_if = "Option::is_none")]
    ground_memory: Option<&'a GroundMemory>,
}

fn summary<T: Serialize>(
    title: &str,
    kind: Kind,
    scenario: &str,
    runs: &[T],
    ground_memory: Option<&GroundMemory>,
) -> Result<String> {
    Ok(serde_json::to_string_pretty(&Summary { title, kind: kind.name(), scenario, runs, ground_memory })?)
}

fn drops_text(text: &mut String, rows: &[DropRow]) -> std::fmt::Result {
    writeln!(
        text,
        "{:<52} {:>6} {:>6} {:>10} {:>10} {:>9} {:>10} {:>9} {:>8}",
        "drop", "recomp", "rebnd", "resid [mm]", "depth [mm]", "force [N]", "lost [mJ]", "time [ms]", "balance"
    )?;
    for r in rows {
        writeln!(
            text,
            "{:<52} {:>6} {:>6} {:>10.4} {:>10.4} {:>9.2} {:>10.3} {:>9.3} {:>8.1e}",
            r.label,
            r.recompressions,
            r.rebounds,
            1e3 * r.residual_depth,
            1e3 * r.max_depth,
            r.max_force,
            1e3 * r.energy_lost,
            1e3 * r.impact_duration,
            r.energy_balance_error
        )?;
        for (k, v) in &r.paper {
            writeln!(text, "{:<52} paper: {k} = {v}", "")?;
        }
    }
    Ok(())
}

#[derive(Debug, Serialize)]
struct SwitchRow {
    t: f64,
    x: f64,
    state: &'static str,
}

/// `kind = "slide"` (paper 1, eq. 23): motion.csv, switches.csv, the friction figure, the page.
fn slide(s: &SlideScenario, name: &str, dir: &Path, out: &dyn Output, text: &mut String) -> Result<String> {
    let block = s.block()?;
    let (switches, samples) = block.run_sampled(s.duration, &s.solver.settings(), s.sample_dt())?;
    write_csv(&dir.join("motion.csv"), &samples)?;
    let page = Page {
        title: s.title.clone(),
        meta: format!(
            "Paper 1, eq. 23: static-plus-Coulomb friction, mu_s = {}, mu_c = {}; SI units (m, s, N), x along the plane (incline {} rad)",
            s.friction.mu_s, s.friction.mu_c, s.incline
        ),
        length_unit: "m".into(),
        time_unit: "s".into(),
        runs: vec![animation::slide_view(&s.title, &samples)],
    };
    animation::write(dir, &page)?;
    let rows: Vec<SwitchRow> = switches
        .iter()
        .map(|w| SwitchRow {
            t: w.t,
            x: w.x,
            state: match w.state {
                Tangential::Stick => "stick",
                Tangential::Slip(d) if d > 0 => "slip+",
                Tangential::Slip(_) => "slip-",
            },
        })
        .collect();
    write_csv(&dir.join("switches.csv"), &rows)?;
    let drive = |t: f64| block.drive(t);
    let n = 600;
    let push: Vec<(f64, f64)> = (0..=n)
        .map(|k| {
            let t = s.duration * k as f64 / n as f64;
            (t, drive(t))
        })
        .collect();
    let cone = s.friction.mu_s * block.normal();
    let mut marks =
        Series::line("switch (stick/slip)", figure::RED, rows.iter().skip(1).map(|r| (r.t, drive(r.t))).collect());
    marks.style = Style::Points;
    let panel = Panel {
        title: format!("{}: driving force and the static cone", s.title),
        x_label: "time [s]".into(),
        y_label: "tangential force [N]".into(),
        series: vec![
            Series::line("push - m g sin(incline)", figure::BLUE, push),
            Series::line("+mu_s N", figure::GRAY, vec![(0.0, cone), (s.duration, cone)]),
            Series::line("-mu_s N", figure::GRAY, vec![(0.0, -cone), (s.duration, -cone)]),
            marks,
        ],
        equal_aspect: false,
    };
    out.figure(dir, "friction", &[panel], 1, (900, 500))?;
    writeln!(text, "{}", s.title)?;
    for r in &rows {
        writeln!(text, "t = {:>12.9} s  x = {:>10.6} m  -> {}", r.t, r.x, r.state)?;
    }
    summary(&s.title, Kind::Slide, name, &rows, None)
}

/// `kind = "setpoint-map"`: every cell run in parallel; cells.csv, one map per controller and
/// ground (fell / misses / on target) and the summary with the `cells`.
pub(super) fn setpoint_map(s: &MonopodScenario, name: &str, dir: &Path, front: &Front) -> Result<Outcome<Ran>> {
    super::folder(dir)?;
    let m = s.map.as_ref().context("a [map] table")?;
    let t0 = std::time::Instant::now();
    let chunk = front.chunk.unwrap_or(20);
    let units = map_size(s)?;
    let cells = complete!(chunked(front, dir, Kind::SetpointMap, units, chunk, "cells", |e, st| s.run_map_in(e, st))?);
    let seconds = t0.elapsed().as_secs_f64();
    let (out, mut text) = (front.output, String::new());
    write_csv(&dir.join("cells.csv"), &cells)?;
    map_figures(out, s, &cells, dir, "map")?;
    writeln!(text, "{}", s.title)?;
    writeln!(text, "{:<10} {:<28} {:>6} {:>10} {:>10}", "controller", "ground", "cells", "fell", "on target")?;
    for (c, g) in map_keys(&cells) {
        let mine: Vec<&MapCell> = cells.iter().filter(|x| x.controller == c && x.ground == g).collect();
        let fell = mine.iter().filter(|x| x.fell).count();
        let ok = mine.iter().filter(|x| x.on_target()).count();
        writeln!(text, "{c:<10} {g:<28} {:>6} {fell:>10} {ok:>10}", mine.len())?;
    }
    writeln!(
        text,
        "{} cells in {seconds:.1} s; cells.csv, map-*.png/svg and summary.json in {}",
        cells.len(),
        dir.display()
    )?;
    #[derive(Serialize)]
    struct MapSummary<'a> {
        title: &'a str,
        kind: &'a str,
        scenario: &'a str,
        x: &'a MapAxis,
        y: &'a MapAxis,
        strides: u32,
        seconds: f64,
        cells: &'a [MapCell],
    }
    let summary = serde_json::to_string_pretty(&MapSummary {
        title: &s.title,
        kind: Kind::SetpointMap.name(),
        scenario: name,
        x: &m.x,
        y: &m.y,
        strides: s.strides,
        seconds,
        cells: &cells,
    })?;
    super::finish(dir, summary, text)
}

/// `kind = "monte-carlo"`: the runs in parallel; levels.csv, success and errors against the noise
/// level (noise.png/svg) and the summary with the `levels`.
pub(super) fn monte_carlo(s: &MonopodScenario, name: &str, dir: &Path, front: &Front) -> Result<Outcome<Ran>> {
    super::folder(dir)?;
    let mc = s.monte_carlo.as_ref().context("a [monte_carlo] table")?;
    let per_level =
        s.controllers.iter().map(|c| if *c == ControllerName::XMpIi { mc.variants.len() } else { 1 }).sum::<usize>();
    let units = mc.level.len() * per_level * mc.runs;
    let t0 = std::time::Instant::now();
    let chunk = front.chunk.unwrap_or(20);
    let levels =
        complete!(chunked(front, dir, Kind::MonteCarlo, units, chunk, "runs", |e, st| s.run_monte_carlo_in(e, st))?);
    let (out, mut text) = (front.output, String::new());
    let seconds = t0.elapsed().as_secs_f64();
    #[derive(Serialize)]
    struct Row<'a> {
        level: usize,
        name: &'a str,
        controller: &'a str,
        runs: usize,
        success_pct: f64,
        on_target_pct: f64,
        h_err_mean_pct: f64,
        h_err_std_pct: f64,
        xdot_err_mean_pct: f64,
        xdot_err_std_pct: f64,
    }
    let rows: Vec<Row> = levels
        .iter()
        .map(|l| Row {
            level: l.level,
            name: &l.name,
            controller: &l.controller,
            runs: l.runs,
            success_pct: l.success_pct,
            on_target_pct: l.on_target_pct,
            h_err_mean_pct: l.h_err_pct.mean,
            h_err_std_pct: l.h_err_pct.std,
            xdot_err_mean_pct: l.xdot_err_pct.mean,
            xdot_err_std_pct: l.xdot_err_pct.std,
        })
        .collect();
    write_csv(&dir.join("levels.csv"), &rows)?;
    noise_figure(out, s, &levels, dir, "noise")?;
    writeln!(text, "{}", s.title)?;
    writeln!(text, "{}", levels_markdown(&levels))?;
    writeln!(
        text,
        "{} runs in {seconds:.1} s; levels.csv, noise.png/svg and summary.json in {}",
        levels.iter().map(|l| l.runs).sum::<usize>(),
        dir.display()
    )?;
    #[derive(Serialize)]
    struct McSummary<'a> {
        title: &'a str,
        kind: &'a str,
        scenario: &'a str,
        runs: usize,
        seed: u64,
        strides: u32,
        seconds: f64,
        levels: &'a [LevelOutcome],
    }
    let summary = serde_json::to_string_pretty(&McSummary {
        title: &s.title,
        kind: Kind::MonteCarlo.name(),
        scenario: name,
        runs: mc.runs,
        seed: mc.seed,
        strides: s.strides,
        seconds,
        levels: &levels,
    })?;
    super::finish(dir, summary, text)
}

#[derive(Debug, Serialize)]
struct ControllerSummary {
    controller: String,
    strides: usize,
    fell: Option<String>,
    max_torque: f64,
    energy_balance_error: f64,
}

/// A monopod run's record: the run and its series (the run's own serialisation, the
/// summary's, leaves the series out).
#[derive(Debug, Serialize, Deserialize)]
struct MonopodUnit {
    run: MonopodRun,
    samples: Vec<Sample>,
}

/// `kind = "monopod"` (Figs. 9-12): per controller the stride tables, the series, the gait and
/// Fig. 9 figures; the apex plot, the animation page and the per-region summary.
fn monopod(s: &MonopodScenario, name: &str, dir: &Path, front: &Front, text: &mut String) -> Result<Outcome<String>> {
    let out = front.output;
    let units = complete!(records(front, dir, Kind::Monopod, s, s.controllers.len(), "runs", |u| {
        let mut run = s.run(s.controllers[u])?;
        let samples = std::mem::take(&mut run.samples);
        Ok(vec![MonopodUnit { run, samples }])
    })?);
    let (mut regions, mut controllers, mut runs) = (Vec::new(), Vec::new(), Vec::new());
    let mut animations = Vec::new();
    for (&c, MonopodUnit { mut run, samples }) in s.controllers.iter().zip(units) {
        run.samples = samples;
        write_strides(out, dir, c.as_str(), &run.strides)?;
        if !run.samples.is_empty() {
            write_csv(&dir.join(format!("{}-series.csv", c.as_str())), &run.samples)?;
            animations.push(monopod_view(s, c, &run));
        }
        files_gait(out, dir, c.as_str(), &run)?;
        fig9(out, dir, &s.robot, &run)?;
        regions.extend(s.regions(&run));
        controllers.push(ControllerSummary {
            controller: run.controller.clone(),
            strides: run.strides.len(),
            fell: run.fell.map(|f| f.to_string()),
            max_torque: run.max_torque,
            energy_balance_error: run.energy_balance_error,
        });
        runs.push((c.as_str(), run.strides));
    }
    if !animations.is_empty() {
        animation::write(dir, &monopod_page(s, animations))?;
    }
    let views: Vec<(&str, &[StrideRow])> = runs.iter().map(|(n, r)| (*n, r.as_slice())).collect();
    apex_plot(out, dir, "apex", &s.title, &views)?;
    writeln!(text, "{}", s.title)?;
    writeln!(
        text,
        "{:<10} {:>6} {:<10} {:>7} {:>8} {:>7} {:>6} {:>9} {:>9}",
        "controller", "region", "ground", "h_des", "xdot_des", "strides", "fell", "h_mean", "xdot_mean"
    )?;
    for r in &regions {
        if !r.reached {
            writeln!(
                text,
                "{:<10} {:>6} {:<10} {:>7.3} {:>8.3}   not reached (the run ended before)",
                r.controller, r.region, r.ground, r.h_des, r.xdot_des
            )?;
            continue;
        }
        writeln!(
            text,
            "{:<10} {:>6} {:<10} {:>7.3} {:>8.3} {:>7} {:>6} {:>9.4} {:>9.4}",
            r.controller, r.region, r.ground, r.h_des, r.xdot_des, r.strides, r.fell, r.h_mean, r.xdot_mean
        )?;
    }
    for c in &controllers {
        writeln!(
            text,
            "{}: {} strides{}, max |torque| {:.2} N m, energy balance {:.1e}",
            c.controller,
            c.strides,
            c.fell.as_ref().map(|f| format!(", fell: {f}")).unwrap_or_default(),
            c.max_torque,
            c.energy_balance_error
        )?;
    }
    #[derive(Debug, Serialize)]
    struct MonopodSummary<'a> {
        title: &'a str,
        kind: &'a str,
        scenario: &'a str,
        /// One entry per controller and region of the course.
        regions: Vec<RegionSummary>,
        controllers: Vec<ControllerSummary>,
    }
    Ok(Outcome::Complete(serde_json::to_string_pretty(&MonopodSummary {
        title: &s.title,
        kind: Kind::Monopod.name(),
        scenario: name,
        regions,
        controllers,
    })?))
}

/// One controller's run of the Simple Model: the last five strides' mean apex height and speed.
/// Fields in name order: the summary's bytes as before the summary had a type.
#[derive(Debug, Serialize)]
struct SimpleRow {
    controller: String,
    fell: bool,
    ground: &'static str,
    h_des: f64,
    h_mean: f64,
    strides: usize,
    xdot_des: f64,
    xdot_mean: f64,
}

/// `kind = "simple-monopod"`: the Simple Model on rigid ground (Fig. 2): per-stride CSV and
/// Parquet, the apex plot and the summary.
fn simple_monopod(
    s: &SimpleScenario,
    name: &str,
    dir: &Path,
    front: &Front,
    text: &mut String,
) -> Result<Outcome<String>> {
    let out = front.output;
    let units = complete!(records(front, dir, Kind::SimpleMonopod, s, s.controllers.len(), "runs", |u| {
        Ok(vec![s.run(s.controllers[u])?])
    })?);
    let (mut rows, mut runs) = (Vec::new(), Vec::new());
    for (&c, run) in s.controllers.iter().zip(units) {
        write_strides(out, dir, c.as_str(), &run.strides)?;
        let tail = &run.strides[run.strides.len().saturating_sub(5)..];
        let n = tail.len().max(1) as f64;
        rows.push(SimpleRow {
            controller: run.controller.clone(),
            fell: run.fell.is_some(),
            ground: "rigid",
            h_des: s.h_des,
            h_mean: tail.iter().map(|r| r.apex_height).sum::<f64>() / n,
            strides: run.strides.len(),
            xdot_des: s.xdot_des,
            xdot_mean: tail.iter().map(|r| r.forward_speed).sum::<f64>() / n,
        });
        runs.push((c.as_str(), run.strides));
    }
    let views: Vec<(&str, &[StrideRow])> = runs.iter().map(|(n, r)| (*n, r.as_slice())).collect();
    apex_plot(out, dir, "apex", &s.title, &views)?;
    writeln!(text, "{}", s.title)?;
    for r in &rows {
        writeln!(
            text,
            "{}: {} strides, fell {}, apex {:.4} m (h_des {}), speed {:.4} m/s (xdot_des {})",
            r.controller, r.strides, r.fell, r.h_mean, s.h_des, r.xdot_mean, s.xdot_des
        )?;
    }
    #[derive(Serialize)]
    struct SimpleSummary<'a> {
        kind: &'a str,
        regions: &'a [SimpleRow],
        scenario: &'a str,
        title: &'a str,
    }
    Ok(Outcome::Complete(serde_json::to_string_pretty(&SimpleSummary {
        kind: Kind::SimpleMonopod.name(),
        regions: &rows,
        scenario: name,
        title: &s.title,
    })?))
}

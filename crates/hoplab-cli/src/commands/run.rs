//! `hoplab run FILE --out DIR [--json]`: runs a scenario file (scenarios/*.toml, schema in
//! docs/scenarios.md) and writes DIR/summary.json, one CSV time series per run and the plots.

use crate::output::write_csv;
use crate::plot::{self, Panel, Series};
use anyhow::{Context, Result};
use clap::Args;
use hoplab::analysis::drop::{DropError, DropOutcome, ImpactSample};
use hoplab::analysis::two_body_drop::TwoBodyOutcome;
use hoplab::ground::contact::{GroundMemory, Spot};
use hoplab::ground::friction::Tangential;
use hoplab::scenario::{Drop, DropsScenario, HopperScenario, Plot, Scenario};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct RunArgs {
    /// The scenario file (TOML), e.g. scenarios/paper1-fig5-6.toml.
    pub file: PathBuf,
    /// Output folder (created).
    #[arg(long)]
    pub out: PathBuf,
    /// Print the summary as one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// One drop's outcome, for the summary and the report.
#[derive(Debug, Clone, Serialize)]
pub struct DropRow {
    pub label: String,
    pub body: &'static str,
    pub recompressions: u32,
    pub rebounds: u32,
    /// [start, end] of each rebound of the lower body [s from release].
    pub rebound_intervals: Vec<[f64; 2]>,
    pub residual_depth: f64,
    pub max_depth: f64,
    pub max_force: f64,
    pub energy_lost: f64,
    pub damper_loss: f64,
    pub energy_balance_error: f64,
    pub impact_duration: f64,
    /// Impact instances the spot has had after this drop.
    pub impacts: u32,
    /// The paper's numbers, by field.
    pub paper: BTreeMap<String, f64>,
    #[serde(skip)]
    pub samples: Vec<ImpactSample>,
}

#[derive(Debug, Clone, Serialize)]
pub struct HopperRow {
    pub label: String,
    #[serde(flatten)]
    pub outcome: hoplab::analysis::vertical_hopper::HopperOutcome,
    pub duration: f64,
}

#[derive(Debug, Serialize)]
struct SwitchRow {
    t: f64,
    x: f64,
    state: &'static str,
}

#[derive(Debug, Serialize)]
struct Summary<'a, T> {
    title: &'a str,
    kind: &'a str,
    scenario: String,
    runs: &'a [T],
    /// The ground memory after the run (drops with a footprint): every struck spot.
    #[serde(skip_serializing_if = "Option::is_none")]
    ground_memory: Option<&'a GroundMemory>,
}

impl DropRow {
    pub fn ball(label: &str, o: DropOutcome, paper: BTreeMap<String, f64>) -> Self {
        Self {
            label: label.into(),
            body: "ball",
            recompressions: o.recompressions,
            rebounds: 0,
            rebound_intervals: Vec::new(),
            residual_depth: o.residual_depth,
            max_depth: o.max_depth,
            max_force: o.max_force,
            energy_lost: o.energy_lost,
            damper_loss: 0.0,
            energy_balance_error: o.energy_balance_error,
            impact_duration: o.impact_duration,
            impacts: o.spot.impacts,
            paper,
            samples: o.samples,
        }
    }
    pub fn two_body(label: &str, o: TwoBodyOutcome, paper: BTreeMap<String, f64>) -> Self {
        Self {
            label: label.into(),
            body: "two-body",
            recompressions: o.recompressions,
            rebounds: o.rebounds,
            rebound_intervals: o.rebound_intervals,
            residual_depth: o.residual_depth,
            max_depth: o.max_depth,
            max_force: o.max_force,
            energy_lost: o.energy_lost,
            damper_loss: o.damper_loss,
            energy_balance_error: o.energy_balance_error,
            impact_duration: o.impact_duration,
            impacts: o.spot.impacts,
            paper,
            samples: o.samples,
        }
    }
}

/// Runs every drop of a scenario, in order; with a footprint they share one ground memory,
/// returned after the run.
pub fn drops(s: &DropsScenario) -> Result<(Vec<DropRow>, Option<GroundMemory>)> {
    let settings = s.solver.settings();
    let dt = s.solver.sample_dt;
    let mut memory = s.footprint.map(GroundMemory::new).transpose()?;
    let mut rows = Vec::new();
    for (i, spec) in s.drop.iter().enumerate() {
        let fail = |e: DropError| anyhow::anyhow!("drop[{i}] ({}): {e}", spec.label);
        let paper = spec.paper.clone();
        let spot = memory.as_ref().map(|m| m.spot_at(spec.x)).unwrap_or_default();
        let row = match spec.build(i)? {
            Drop::Ball(d) => DropRow::ball(&spec.label, d.run_on(spot, &settings, dt).map_err(fail)?, paper),
            Drop::TwoBody(d) => DropRow::two_body(&spec.label, d.run_on(spot, &settings, dt).map_err(fail)?, paper),
        };
        if let Some(m) = memory.as_mut() {
            m.record(spec.x, Spot { y_e: row.residual_depth, impacts: row.impacts });
        }
        rows.push(row);
    }
    Ok((rows, memory))
}

fn slug(i: usize, label: &str) -> String {
    let s: String =
        label.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '-' }).collect();
    let s = s.split('-').filter(|p| !p.is_empty()).collect::<Vec<_>>().join("-");
    format!("{i}-{}", &s[..s.len().min(40)])
}

const COLOURS: [plotters::style::RGBColor; 5] = [plot::BLUE, plot::ORANGE, plot::GREEN, plot::RED, plot::GRAY];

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
                plot::BLUE,
                r.samples.iter().map(|s| (1e3 * (s.t - t0), s.force)).collect(),
            )];
            for (k, [a, b]) in r.rebound_intervals.iter().enumerate() {
                let mut s = Series::line(
                    "rebound (foot in the air)",
                    plot::RED,
                    vec![(1e3 * (a - t0), 0.0), (1e3 * (b - t0), 0.0)],
                );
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

fn write_drops(s: &DropsScenario, rows: &[DropRow], memory: Option<&GroundMemory>, dir: &Path) -> Result<Vec<PathBuf>> {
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
            series: vec![Series::line("ground surface", plot::GRAY, pts)],
            equal_aspect: false,
        };
        files.extend(plot::save(dir, "crater-profile", &[panel], 1, (900, 400))?);
    }
    for (i, r) in rows.iter().enumerate() {
        let path = dir.join(format!("{}.csv", slug(i, &r.label)));
        write_csv(&path, &r.samples)?;
        files.push(path);
    }
    if s.plots.contains(&Plot::ForceDepth) {
        files.extend(plot::save(dir, "force-depth", &[force_depth(&s.title, rows)], 1, (900, 600))?);
    }
    if s.plots.contains(&Plot::ForceTime) {
        let panels = force_time(rows);
        files.extend(plot::save(dir, "force-time", &panels, 1, (900, 400 * panels.len() as u32))?);
    }
    Ok(files)
}

fn print_drops(rows: &[DropRow]) {
    outln!(
        "{:<52} {:>6} {:>6} {:>10} {:>10} {:>9} {:>10} {:>9} {:>8}",
        "drop",
        "recomp",
        "rebnd",
        "resid [mm]",
        "depth [mm]",
        "force [N]",
        "lost [mJ]",
        "time [ms]",
        "balance"
    );
    for r in rows {
        outln!(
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
        );
        for (k, v) in &r.paper {
            outln!("{:<52} paper: {k} = {v}", "");
        }
    }
}

pub fn hoppers(s: &HopperScenario) -> Result<Vec<(HopperRow, Vec<ImpactSample>)>> {
    let settings = s.solver.settings();
    let mut rows = Vec::new();
    for (i, spec) in s.hopper.iter().enumerate() {
        let h = spec.build(i)?;
        let mut o =
            h.run(&settings, s.solver.sample_dt).map_err(|e| anyhow::anyhow!("hopper[{i}] ({}): {e}", spec.label))?;
        let samples = std::mem::take(&mut o.samples);
        rows.push((HopperRow { label: spec.label.clone(), outcome: o, duration: h.duration }, samples));
    }
    Ok(rows)
}

pub fn run(args: &RunArgs) -> Result<()> {
    let text = std::fs::read_to_string(&args.file).with_context(|| format!("reading {}", args.file.display()))?;
    let scenario = Scenario::parse(&text).map_err(|e| anyhow::anyhow!("{}: {e}", args.file.display()))?;
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let name = args.file.display().to_string();
    let summary = match &scenario {
        Scenario::Drops(s) => {
            let (rows, memory) = drops(s)?;
            let files = write_drops(s, &rows, memory.as_ref(), &args.out)?;
            if !args.json {
                outln!("{}", s.title);
                print_drops(&rows);
                outln!("wrote {} files into {}", files.len() + 1, args.out.display());
            }
            serde_json::to_string_pretty(&Summary {
                title: &s.title,
                kind: "drops",
                scenario: name,
                runs: &rows,
                ground_memory: memory.as_ref(),
            })?
        }
        Scenario::Slide(s) => {
            let block = s.block()?;
            let switches = block.run(s.duration, &s.solver.settings()).map_err(|e| anyhow::anyhow!("{e}"))?;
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
            write_csv(&args.out.join("switches.csv"), &rows)?;
            let drive = |t: f64| s.push_amplitude * (s.push_omega * t).sin() - s.mass * s.gravity * s.incline.sin();
            let n = 600;
            let push: Vec<(f64, f64)> = (0..=n)
                .map(|k| {
                    let t = s.duration * k as f64 / n as f64;
                    (t, drive(t))
                })
                .collect();
            let cone = s.friction.mu_s * s.mass * s.gravity * s.incline.cos();
            let mut marks = Series::line(
                "switch (stick/slip)",
                plot::RED,
                rows.iter().skip(1).map(|r| (r.t, drive(r.t))).collect(),
            );
            marks.style = plot::Style::Points;
            let panel = Panel {
                title: format!("{}: driving force and the static cone", s.title),
                x_label: "time [s]".into(),
                y_label: "tangential force [N]".into(),
                series: vec![
                    Series::line("push - m g sin(incline)", plot::BLUE, push),
                    Series::line("+mu_s N", plot::GRAY, vec![(0.0, cone), (s.duration, cone)]),
                    Series::line("-mu_s N", plot::GRAY, vec![(0.0, -cone), (s.duration, -cone)]),
                    marks,
                ],
                equal_aspect: false,
            };
            plot::save(&args.out, "friction", &[panel], 1, (900, 500))?;
            if !args.json {
                outln!("{}", s.title);
                for r in &rows {
                    outln!("t = {:>12.9} s  x = {:>10.6} m  -> {}", r.t, r.x, r.state);
                }
            }
            serde_json::to_string_pretty(&Summary {
                title: &s.title,
                kind: "slide",
                scenario: name,
                runs: &rows,
                ground_memory: None,
            })?
        }
        Scenario::Hopper(s) => {
            let runs = hoppers(s)?;
            let mut rows = Vec::new();
            for (i, (row, samples)) in runs.into_iter().enumerate() {
                write_csv(&args.out.join(format!("{}.csv", slug(i, &row.label))), &samples)?;
                let t0 = samples.first().map(|x| x.t).unwrap_or(0.0);
                let panel = Panel {
                    title: format!("{}: ground force", row.label),
                    x_label: "time [s]".into(),
                    y_label: "ground force [N]".into(),
                    series: vec![Series::line(
                        "ground force",
                        plot::BLUE,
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
                        plot::ORANGE,
                        row.outcome.apex_heights.iter().enumerate().map(|(k, a)| ((k + 1) as f64, *a)).collect(),
                    )],
                    equal_aspect: false,
                };
                plot::save(&args.out, &slug(i, &row.label), &[panel, apex], 1, (900, 800))?;
                if !args.json {
                    let o = &row.outcome;
                    outln!(
                        "{}: {} hops, {} contacts ({} rebounds), {} recompressions, crater {:.4} mm after {} impacts, max force {:.1} N, energy balance {:.1e}",
                        row.label, o.hops, o.contacts, o.rebounds, o.recompressions, 1e3 * o.crater_depth, o.impacts, o.max_force, o.energy_balance_error
                    );
                }
                rows.push(row);
            }
            serde_json::to_string_pretty(&Summary {
                title: &s.title,
                kind: "hopper",
                scenario: name,
                runs: &rows,
                ground_memory: None,
            })?
        }
    };
    crate::sweep_store::write_atomic(&args.out.join("summary.json"), summary.as_bytes())?;
    if args.json {
        outln!("{summary}");
    }
    Ok(())
}

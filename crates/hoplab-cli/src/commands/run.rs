//! `hoplab run FILE --out DIR [--json]`: runs a scenario file (scenarios/*.toml, schema in
//! docs/scenarios.md) and writes DIR/summary.json, one CSV time series per run and the plots.

use crate::output::write_csv;
use crate::plot::{self, Panel, Series};
use crate::table::{Table, TableFiles};
use anyhow::{Context, Result};
use clap::Args;
use hoplab::analysis::contact::drop::{DropError, DropOutcome, ImpactSample};
use hoplab::analysis::contact::two_body_drop::TwoBodyOutcome;
use hoplab::analysis::monopod::monopod_run::{MonopodRun, StrideRow};
use hoplab::controllers::ControllerRecord;
use hoplab::ground::contact::{GroundMemory, Spot};
use hoplab::ground::friction::Tangential;
use hoplab::scenario::{
    ControllerName, Drop, DropsScenario, HopperScenario, MonopodScenario, Paper2Scenario, Plot, RegionSummary, Scenario,
};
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
    pub outcome: hoplab::analysis::contact::vertical_hopper::HopperOutcome,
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
    let dt = s.solver.impact_sample_dt();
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

const COLOURS: [crate::plot::Rgb; 5] = [plot::BLUE, plot::ORANGE, plot::GREEN, plot::RED, plot::GRAY];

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

/// Runs each hopper: its summary row, contact samples and animation view.
pub fn hoppers(s: &HopperScenario) -> Result<Vec<(HopperRow, Vec<ImpactSample>, hoplab::report::animation::RunView)>> {
    let settings = s.solver.settings();
    let mut rows = Vec::new();
    for (i, spec) in s.hopper.iter().enumerate() {
        let h = spec.build(i)?;
        let mut o = h
            .run(&settings, s.solver.impact_sample_dt())
            .map_err(|e| anyhow::anyhow!("hopper[{i}] ({}): {e}", spec.label))?;
        let view = hoplab::report::animation::hopper_view(&spec.label, &h, &o);
        o.motion = Vec::new();
        let samples = std::mem::take(&mut o.samples);
        rows.push((HopperRow { label: spec.label.clone(), outcome: o, duration: h.duration }, samples, view));
    }
    Ok(rows)
}

/// Runs a paper-2 scenario: its config is the one its command builds from flags, so the two give
/// the same numbers. Returns the summary to write (apex, fixed-point), or None when the study
/// writes its own outputs into `out` (the maps and sweeps).
fn paper2(s: &Paper2Scenario, out: &Path, json: bool) -> Result<Option<String>> {
    use crate::commands::{apex, deadbeat, fixed_point, rough_sweep, stability_map};
    // Sweeps resume the finished chunks of an interrupted run of the same scenario in `out`.
    let sweep = |name| crate::sweep_store::Run { name, out, resume: true, shard: None, threads: None };
    Ok(match s {
        Paper2Scenario::Apex(c) => {
            let r = apex::report(c)?;
            crate::commands::trajectory::animation_for(c, out)?;
            if !json {
                apex::print(&r, false)?; // with --json, `run` prints the summary: this report
            }
            Some(serde_json::to_string_pretty(&r)?)
        }
        Paper2Scenario::FixedPoint(c) => {
            let r = fixed_point::report(c)?;
            if !json {
                fixed_point::print(&r, false)?;
            }
            Some(serde_json::to_string_pretty(&r)?)
        }
        Paper2Scenario::StabilityMap(c) => {
            stability_map::run_config(c, out, None, json)?;
            None
        }
        Paper2Scenario::RoughSweep(c) => {
            rough_sweep::run_config(c, &sweep("rough-sweep"), json)?;
            None
        }
        Paper2Scenario::Deadbeat(c) => {
            deadbeat::run_config(c, &sweep("deadbeat"), json)?;
            None
        }
    })
}

pub fn run(args: &RunArgs) -> Result<()> {
    let text = std::fs::read_to_string(&args.file).with_context(|| format!("reading {}", args.file.display()))?;
    let scenario = Scenario::parse(&text).map_err(|e| anyhow::anyhow!("{}: {e}", args.file.display()))?;
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let name = args.file.display().to_string();
    let summary = match &scenario {
        Scenario::Robustness(s) => {
            use hoplab::scenario::RobustnessScenario as R;
            return match s {
                R::Viability(c) => {
                    crate::commands::viability::run_config(c, &args.out, true, None, 20, None, args.json)
                }
                R::Basins(c) => {
                    crate::commands::basins::run_config(c, &args.out, None, true, None, 50, None, args.json)
                }
                R::Mfpt(c) => crate::commands::mfpt::run_config(c, &args.out, None, args.json),
            };
        }
        Scenario::Paper2(s) => match paper2(s, &args.out, args.json)? {
            Some(summary) => summary,
            None => return Ok(()),
        },
        Scenario::Drops(s) => {
            let (rows, memory) = drops(s)?;
            let files = write_drops(s, &rows, memory.as_ref(), &args.out)?;
            hoplab::report::animation::write(&args.out, &drops_page(s, &rows))?;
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
        Scenario::Monopod(s) if s.map.is_some() => setpoint_map(s, &args.out, args.json, name)?,
        Scenario::Monopod(s) if s.monte_carlo.is_some() => monte_carlo(s, &args.out, args.json, name)?,
        Scenario::Monopod(s) => monopod(s, &args.out, args.json, name)?,
        Scenario::SimpleMonopod(s) => simple_monopod(s, &args.out, args.json, name)?,
        Scenario::Slide(s) => {
            let block = s.block()?;
            let (switches, samples) = block
                .run_sampled(s.duration, &s.solver.settings(), s.solver.sample_dt.unwrap_or(1e-3))
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            write_csv(&args.out.join("motion.csv"), &samples)?;
            let page = hoplab::report::animation::Page {
                title: s.title.clone(),
                meta: format!(
                    "Paper 1, eq. 23: static-plus-Coulomb friction, mu_s = {}, mu_c = {}; SI units (m, s, N), x along the plane (incline {} rad)",
                    s.friction.mu_s, s.friction.mu_c, s.incline
                ),
                length_unit: "m".into(),
                time_unit: "s".into(),
                runs: vec![hoplab::report::animation::slide_view(&s.title, &samples)],
            };
            hoplab::report::animation::write(&args.out, &page)?;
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
            let drive = |t: f64| block.drive(t);
            let n = 600;
            let push: Vec<(f64, f64)> = (0..=n)
                .map(|k| {
                    let t = s.duration * k as f64 / n as f64;
                    (t, drive(t))
                })
                .collect();
            let cone = s.friction.mu_s * block.normal();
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
            let mut views = Vec::new();
            for (i, (row, samples, view)) in runs.into_iter().enumerate() {
                views.push(view);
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
            let page = hoplab::report::animation::Page {
                title: s.title.clone(),
                meta: "Vertical hopper on one spot of viscoplastic ground (paper 1, Sects. 3-4: the Fig. 6 two-body system with a leg thrust); SI units (m, s, N). Choose the hopper above.".into(),
                length_unit: "m".into(),
                time_unit: "s".into(),
                runs: views,
            };
            hoplab::report::animation::write(&args.out, &page)?;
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

/// Per-stride table of one controller run: CSV and Parquet.
fn stride_table(r: &[StrideRow]) -> Table {
    use crate::table::Column::{F64, U64};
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

#[derive(Debug, Serialize)]
struct ControllerSummary {
    controller: &'static str,
    strides: usize,
    fell: Option<String>,
    max_torque: f64,
    energy_balance_error: f64,
}

#[derive(Debug, Serialize)]
struct MonopodSummary<'a> {
    title: &'a str,
    kind: &'a str,
    scenario: String,
    /// One entry per controller and region of the course.
    regions: Vec<RegionSummary>,
    controllers: Vec<ControllerSummary>,
}

/// One controller run's per-stride table as CSV and Parquet.
fn write_strides(dir: &Path, name: &str, strides: &[StrideRow]) -> Result<()> {
    let t = stride_table(strides);
    t.write_csv(&dir.join(format!("{name}-strides.csv")))?;
    t.write_parquet(&dir.join(format!("{name}-strides.parquet")))
}

/// Apex height and forward speed by stride for every run, with the commanded values of the
/// longest run (paper 1, Figs. 2, 10, 12).
pub fn apex_plot(dir: &Path, stem: &str, title: &str, runs: &[(&str, &[StrideRow])]) -> Result<Vec<PathBuf>> {
    let colours = [plot::RED, plot::ORANGE, plot::BLUE, plot::GREEN, plot::GRAY];
    let (mut hs, mut vs) = (Vec::new(), Vec::new());
    for (k, (name, strides)) in runs.iter().enumerate() {
        let col = colours[k % colours.len()];
        hs.push(Series::line(name, col, strides.iter().map(|r| (r.stride as f64, r.apex_height)).collect()));
        vs.push(Series::line(name, col, strides.iter().map(|r| (r.stride as f64, r.forward_speed)).collect()));
    }
    // The commanded line and the region boundaries follow the first of the longest runs (the
    // runs cross the boundaries at their own strides).
    let longest = runs.iter().map(|r| r.1).rev().max_by_key(|s| s.len()).unwrap_or(&[]);
    let mut hd = Series::line("commanded", plot::GRAY, longest.iter().map(|r| (r.stride as f64, r.h_des)).collect());
    let mut vd = Series::line("commanded", plot::GRAY, longest.iter().map(|r| (r.stride as f64, r.xdot_des)).collect());
    hd.style = plot::Style::Dashed;
    vd.style = plot::Style::Dashed;
    hs.push(hd);
    vs.push(vd);
    // Region boundaries (the ground changes) as dotted verticals across each panel.
    for series in [&mut hs, &mut vs] {
        let ys = series.iter().flat_map(|s| s.points.iter().map(|p| p.1)).filter(|y| y.is_finite());
        let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |a, y| (a.0.min(y), a.1.max(y)));
        for w in longest.windows(2).filter(|w| w[1].segment != w[0].segment) {
            let x = w[0].stride as f64 + 0.5;
            series.push(Series::unlabelled(plot::GRAY, plot::Style::Dashed, vec![(x, lo), (x, hi)]));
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
    plot::save(dir, stem, &panels, 1, (1000, 800))
}

/// `kind = "setpoint-map"`: every cell run in parallel with a progress bar; summary.json with
/// the `cells`, cells.csv, and one map per controller and ground (fell / misses / on target).
fn setpoint_map(s: &MonopodScenario, dir: &Path, json: bool, name: String) -> Result<String> {
    use hoplab::scenario::MapCell;
    let m = s.map.as_ref().context("a [map] table")?;
    let (cells, seconds) = run_map(s)?;
    write_csv(&dir.join("cells.csv"), &cells)?;
    map_figures(s, &cells, dir, "map")?;
    let keys = map_keys(&cells);
    #[derive(Serialize)]
    struct MapSummary<'a> {
        title: &'a str,
        kind: &'a str,
        scenario: String,
        x: &'a hoplab::scenario::MapAxis,
        y: &'a hoplab::scenario::MapAxis,
        strides: u32,
        seconds: f64,
        cells: &'a [MapCell],
    }
    if !json {
        outln!("{}", s.title);
        outln!("{:<10} {:<28} {:>6} {:>10} {:>10}", "controller", "ground", "cells", "fell", "on target");
        for (c, g) in &keys {
            let mine: Vec<&MapCell> = cells.iter().filter(|x| x.controller == *c && x.ground == *g).collect();
            let fell = mine.iter().filter(|x| x.fell).count();
            let ok = mine.iter().filter(|x| x.on_target()).count();
            outln!("{c:<10} {g:<28} {:>6} {fell:>10} {ok:>10}", mine.len());
        }
        outln!(
            "{} cells in {seconds:.1} s; cells.csv, map-*.png/svg and summary.json in {}",
            cells.len(),
            dir.display()
        );
    }
    Ok(serde_json::to_string_pretty(&MapSummary {
        title: &s.title,
        kind: "setpoint-map",
        scenario: name,
        x: &m.x,
        y: &m.y,
        strides: s.strides,
        seconds,
        cells: &cells,
    })?)
}

/// `kind = "monte-carlo"`: the runs in parallel with a progress bar; summary.json with the
/// `levels`, levels.csv, and success and errors against the noise level (noise.png/svg).
fn monte_carlo(s: &MonopodScenario, dir: &Path, json: bool, name: String) -> Result<String> {
    use hoplab::scenario::LevelOutcome;
    let mc = s.monte_carlo.as_ref().context("a [monte_carlo] table")?;
    let per_level =
        s.controllers.iter().map(|c| if *c == ControllerName::XMpIi { mc.variants.len() } else { 1 }).sum::<usize>();
    let bar = crate::output::progress_bar((mc.level.len() * per_level * mc.runs) as u64, "monte-carlo", "runs");
    let t0 = std::time::Instant::now();
    let levels = s.run_monte_carlo(&|| bar.inc(1)).map_err(|e| anyhow::anyhow!("{e}"))?;
    bar.finish_and_clear();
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
            controller: l.controller,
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
    noise_figure(s, &levels, dir, "noise")?;
    if !json {
        outln!("{}", s.title);
        outln!("{}", hoplab::scenario::monte_carlo::levels_markdown(&levels));
        outln!(
            "{} runs in {seconds:.1} s; levels.csv, noise.png/svg and summary.json in {}",
            levels.iter().map(|l| l.runs).sum::<usize>(),
            dir.display()
        );
    }
    #[derive(Serialize)]
    struct McSummary<'a> {
        title: &'a str,
        kind: &'a str,
        scenario: String,
        runs: usize,
        seed: u64,
        strides: u32,
        seconds: f64,
        levels: &'a [LevelOutcome],
    }
    Ok(serde_json::to_string_pretty(&McSummary {
        title: &s.title,
        kind: "monte-carlo",
        scenario: name,
        runs: mc.runs,
        seed: mc.seed,
        strides: s.strides,
        seconds,
        levels: &levels,
    })?)
}

/// Success, on-target share and steady speed error (mean +- std) against the noise level, one
/// line per controller.
pub fn noise_figure(
    s: &MonopodScenario,
    levels: &[hoplab::scenario::LevelOutcome],
    dir: &Path,
    stem: &str,
) -> Result<Vec<PathBuf>> {
    let colours = [plot::BLUE, plot::ORANGE, plot::GREEN, plot::RED];
    let mut names: Vec<&str> = Vec::new();
    for l in levels {
        if !names.contains(&l.controller) {
            names.push(l.controller);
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
        on.style = plot::Style::Dashed;
        ok.push(on);
        type Pick = fn(&hoplab::scenario::LevelOutcome) -> hoplab::scenario::Stat;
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
            band.style = plot::Style::Dashed;
            panel.push(band);
            panel.push(Series::unlabelled(
                col,
                plot::Style::Dashed,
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
    plot::save(dir, stem, &panels, 1, (1000, 1100))
}

/// The (controller, ground) pairs of a map's cells, in their order.
pub fn map_keys(cells: &[hoplab::scenario::MapCell]) -> Vec<(&'static str, &str)> {
    let mut keys: Vec<(&str, &str)> = Vec::new();
    for c in cells {
        if !keys.contains(&(c.controller, c.ground.as_str())) {
            keys.push((c.controller, c.ground.as_str()));
        }
    }
    keys
}

/// Runs a setpoint-map's cells with a progress bar; returns them and the wall time [s].
pub fn run_map(s: &MonopodScenario) -> Result<(Vec<hoplab::scenario::MapCell>, f64)> {
    let m = s.map.as_ref().context("a [map] table")?;
    let grounds = if m.grounds.is_empty() { 1 } else { m.grounds.len() };
    let total = s.controllers.len() * grounds * m.x.n * m.y.n;
    let bar = crate::output::progress_bar(total as u64, "setpoint-map", "cells");
    let t0 = std::time::Instant::now();
    let cells = s.run_map(&|| bar.inc(1)).map_err(|e| anyhow::anyhow!("{e}"))?;
    bar.finish_and_clear();
    Ok((cells, t0.elapsed().as_secs_f64()))
}

/// One heat map per controller and ground (`PREFIX-K-CONTROLLER-GROUND.png/svg`): where the
/// robot fell (on a course, in which region), hopped off target, or met 1 % / 2 %.
pub fn map_figures(
    s: &MonopodScenario,
    cells: &[hoplab::scenario::MapCell],
    dir: &Path,
    prefix: &str,
) -> Result<Vec<PathBuf>> {
    use hoplab::scenario::MapCell;
    let m = s.map.as_ref().context("a [map] table")?;
    let mut files = Vec::new();
    let keys = map_keys(cells);
    let (hx, hy) = (m.x.half_step(), m.y.half_step());
    let (miss_c, ok_c) = (plot::ORANGE, plot::GREEN);
    // On a course of several regions, where it fell (Okabe-Ito vermillion, reddish purple, grey).
    let fell_c = [plot::RED, crate::plot::Rgb(204, 121, 167), plot::GRAY];
    let course = m.grounds.is_empty() && s.region.len() > 1;
    let fell_legend: Vec<(String, crate::plot::Rgb)> = if course {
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
        let heat = plot::Heatmap {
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
        files.extend(plot::save_heatmap(
            dir,
            &format!("{prefix}-{}", slug(k, &format!("{c} {g}"))),
            &heat,
            (900, 650),
        )?);
    }
    Ok(files)
}

/// The animation view of one controller's run, the scenario's ground regions marked.
pub fn monopod_view(s: &MonopodScenario, c: ControllerName, run: &MonopodRun) -> hoplab::report::animation::RunView {
    let r = &s.robot;
    let mut view = hoplab::report::animation::monopod_view(c.as_str(), run, r.length, r.body_mass, r.gravity, s.footprint);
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
pub fn monopod_page(s: &MonopodScenario, views: Vec<hoplab::report::animation::RunView>) -> hoplab::report::animation::Page {
    hoplab::report::animation::Page {
        title: s.title.clone(),
        meta: "Detailed Model (paper 1, Sect. 4); SI units: metres, seconds, newtons. Choose the controller above."
            .into(),
        length_unit: "m".into(),
        time_unit: "s".into(),
        runs: views,
    }
}

/// The animation page of a drops scenario: one view per drop.
pub fn drops_page(s: &DropsScenario, rows: &[DropRow]) -> hoplab::report::animation::Page {
    let runs = rows
        .iter()
        .filter(|r| !r.samples.is_empty())
        .map(|r| hoplab::report::animation::drop_view(&r.label, &r.samples, &r.rebound_intervals))
        .collect();
    hoplab::report::animation::Page {
        title: s.title.clone(),
        meta: "Paper 1, Sect. 3: the impact, from first contact; depth in mm (positive into the ground), time in s, played slowed down. Choose the drop above.".into(),
        length_unit: "mm".into(),
        time_unit: "s".into(),
        runs,
    }
}

fn monopod(s: &MonopodScenario, dir: &Path, json: bool, name: String) -> Result<String> {
    let (mut regions, mut controllers, mut runs) = (Vec::new(), Vec::new(), Vec::new());
    let mut animations = Vec::new();
    for &c in &s.controllers {
        let run = s.run(c)?;
        write_strides(dir, c.as_str(), &run.strides)?;
        if !run.samples.is_empty() {
            write_csv(&dir.join(format!("{}-series.csv", c.as_str())), &run.samples)?;
            animations.push(monopod_view(s, c, &run));
        }
        files_gait(dir, c.as_str(), &run)?;
        fig9(dir, &s.robot, &run)?;
        regions.extend(s.regions(&run));
        controllers.push(ControllerSummary {
            controller: run.controller,
            strides: run.strides.len(),
            fell: run.fell.map(|f| f.to_string()),
            max_torque: run.max_torque,
            energy_balance_error: run.energy_balance_error,
        });
        runs.push((c.as_str(), run.strides));
    }
    if !animations.is_empty() {
        hoplab::report::animation::write(dir, &monopod_page(s, animations))?;
    }
    let views: Vec<(&str, &[StrideRow])> = runs.iter().map(|(n, r)| (*n, r.as_slice())).collect();
    apex_plot(dir, "apex", &s.title, &views)?;
    if !json {
        outln!("{}", s.title);
        outln!(
            "{:<10} {:>6} {:<10} {:>7} {:>8} {:>7} {:>6} {:>9} {:>9}",
            "controller",
            "region",
            "ground",
            "h_des",
            "xdot_des",
            "strides",
            "fell",
            "h_mean",
            "xdot_mean"
        );
        for r in &regions {
            if !r.reached {
                outln!(
                    "{:<10} {:>6} {:<10} {:>7.3} {:>8.3}   not reached (the run ended before)",
                    r.controller,
                    r.region,
                    r.ground,
                    r.h_des,
                    r.xdot_des
                );
                continue;
            }
            outln!(
                "{:<10} {:>6} {:<10} {:>7.3} {:>8.3} {:>7} {:>6} {:>9.4} {:>9.4}",
                r.controller,
                r.region,
                r.ground,
                r.h_des,
                r.xdot_des,
                r.strides,
                r.fell,
                r.h_mean,
                r.xdot_mean
            );
        }
        for c in &controllers {
            outln!(
                "{}: {} strides{}, max |torque| {:.2} N m, energy balance {:.1e}",
                c.controller,
                c.strides,
                c.fell.as_ref().map(|f| format!(", fell: {f}")).unwrap_or_default(),
                c.max_torque,
                c.energy_balance_error
            );
        }
    }
    Ok(serde_json::to_string_pretty(&MonopodSummary {
        title: &s.title,
        kind: "monopod",
        scenario: name,
        regions,
        controllers,
    })?)
}

/// Paper 1, Figs. 11 and 13 for one controller run: the hip torque over the run and, over one
/// gait (apex to apex, stride 10 or the last), the torque, the friction force and the leg angle.
pub fn files_gait(dir: &Path, name: &str, run: &MonopodRun) -> Result<()> {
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
            series: vec![line("torque", plot::BLUE, run.samples.iter().map(|x| (x.t, x.torque)).collect())],
            equal_aspect: false,
        },
        Panel {
            title: format!(
                "{name}: one gait (stride {}): torque (flight PD, slip compensation, stance)",
                run.strides[k].stride
            ),
            x_label: "time [s]".into(),
            y_label: "torque [N m]".into(),
            series: vec![line("torque", plot::BLUE, gait.iter().map(|x| (x.t, x.torque)).collect())],
            equal_aspect: false,
        },
        Panel {
            title: "the same gait: friction force (paper 1, Fig. 11a)".into(),
            x_label: "time [s]".into(),
            y_label: "tangential ground force [N]".into(),
            series: vec![line(
                "friction",
                plot::RED,
                gait.iter().filter(|x| x.stance).map(|x| (x.t, x.f_tangential)).collect(),
            )],
            equal_aspect: false,
        },
        Panel {
            title: "the same gait: leg angle (paper 1, Fig. 11b)".into(),
            x_label: "time [s]".into(),
            y_label: "leg angle gamma [rad]".into(),
            series: vec![line("gamma", plot::GREEN, gait.iter().map(|x| (x.t, x.gamma)).collect())],
            equal_aspect: false,
        },
    ];
    plot::save(dir, &format!("{name}-gait"), &panels, 1, (1000, 1400))?;
    Ok(())
}

/// The Simple Model on rigid ground (Fig. 2): per-stride CSV and Parquet, apex plots, and the
/// summary (per controller: strides, fell, the last five strides' mean apex height and speed).
fn simple_monopod(s: &hoplab::scenario::SimpleScenario, dir: &Path, json: bool, name: String) -> Result<String> {
    let (mut rows, mut runs) = (Vec::new(), Vec::new());
    for &c in &s.controllers {
        let run = s.run(c)?;
        write_strides(dir, c.as_str(), &run.strides)?;
        let tail = &run.strides[run.strides.len().saturating_sub(5)..];
        let n = tail.len().max(1) as f64;
        rows.push(serde_json::json!({
            "controller": run.controller,
            "ground": "rigid",
            "h_des": s.h_des,
            "xdot_des": s.xdot_des,
            "strides": run.strides.len(),
            "fell": run.fell.is_some(),
            "h_mean": tail.iter().map(|r| r.apex_height).sum::<f64>() / n,
            "xdot_mean": tail.iter().map(|r| r.forward_speed).sum::<f64>() / n,
        }));
        runs.push((c.as_str(), run.strides));
    }
    let views: Vec<(&str, &[StrideRow])> = runs.iter().map(|(n, r)| (*n, r.as_slice())).collect();
    apex_plot(dir, "apex", &s.title, &views)?;
    if !json {
        outln!("{}", s.title);
        for r in &rows {
            outln!(
                "{}: {} strides, fell {}, apex {:.4} m (h_des {}), speed {:.4} m/s (xdot_des {})",
                r["controller"],
                r["strides"],
                r["fell"],
                r["h_mean"].as_f64().unwrap_or(f64::NAN),
                s.h_des,
                r["xdot_mean"].as_f64().unwrap_or(f64::NAN),
                s.xdot_des
            );
        }
    }
    Ok(serde_json::to_string_pretty(
        &serde_json::json!({ "title": s.title, "kind": "simple-monopod", "scenario": name, "regions": rows }),
    )?)
}

/// Paper 1, Fig. 9 (`MonopodRun::prediction_check`): the plot and its JSON, for a run whose
/// controller keeps a plan (x-MP-II, MP); None otherwise.
pub fn fig9(
    dir: &Path,
    robot: &hoplab::models::detailed_monopod::DetailedMonopod,
    run: &MonopodRun,
) -> Result<Option<serde_json::Value>> {
    let Some(c) = run.prediction_check(robot) else { return Ok(None) };
    let mut pred = Series::line("predicted (eq. 38)", plot::ORANGE, c.predicted.clone());
    pred.style = plot::Style::Dashed;
    let panel = Panel {
        title: format!(
            "{}, stride {}: liftoff height {:.4} m predicted (eq. 39) / {:.4} actual; velocity {:.3} m/s (eq. 40) / {:.3} actual",
            if run.controller == "x-mp-ii" { "x-MP-II" } else { "MP" },
            c.stride, c.liftoff_height_predicted, c.liftoff_height_actual, c.liftoff_velocity_predicted, c.liftoff_velocity_actual
        ),
        x_label: "time from touchdown [s]".into(),
        y_label: "body height [m]".into(),
        series: vec![Series::line("simulated", plot::BLUE, c.simulated.clone()), pred],
        equal_aspect: false,
    };
    let name = format!("{}-prediction", run.controller);
    plot::save(dir, &name, &[panel], 1, (1000, 500))?;
    let row = serde_json::to_value(&c)?;
    crate::sweep_store::write_atomic(
        &dir.join(format!("{name}.json")),
        serde_json::to_string_pretty(&row)?.as_bytes(),
    )?;
    Ok(Some(row))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scenario's config without the file's own fields (kind, title, description).
    fn bare(s: &Paper2Scenario) -> Paper2Scenario {
        let mut s = s.clone();
        match &mut s {
            Paper2Scenario::Apex(c) => (c.kind, c.title, c.description) = (None, None, None),
            Paper2Scenario::FixedPoint(c) => (c.kind, c.title, c.description) = (None, None, None),
            Paper2Scenario::StabilityMap(c) => (c.kind, c.title, c.description) = (None, None, None),
            Paper2Scenario::RoughSweep(c) => (c.kind, c.title, c.description) = (None, None, None),
            Paper2Scenario::Deadbeat(c) => (c.kind, c.title, c.description) = (None, None, None),
        }
        s
    }

    /// Every scenarios/paper2-*.toml states the command it stands for ("# Same as: hoplab ...");
    /// that command line's flags build exactly the scenario's config (defaults included), so that
    /// `hoplab run` on the file and the command give the same numbers.
    #[test]
    fn paper2_scenarios_are_their_documented_commands() {
        use crate::{Cli, Cmd};
        use clap::Parser;
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios");
        let mut n = 0;
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if !path.file_name().unwrap().to_string_lossy().starts_with("paper2-") {
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            let Scenario::Paper2(s) = Scenario::parse(&text).unwrap() else { panic!("{}", path.display()) };
            let line = text.lines().find_map(|l| l.strip_prefix("# Same as: hoplab ")).expect("a 'Same as' line");
            let words = std::iter::once("hoplab").chain(line.split_whitespace());
            let cli = Cli::try_parse_from(words).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let documented = match cli.command {
                Cmd::Apex(a) => Paper2Scenario::Apex(a.model.config(a.strides)),
                Cmd::FixedPoint(a) => Paper2Scenario::FixedPoint(a.config()),
                Cmd::StabilityMap(a) => Paper2Scenario::StabilityMap(a.config().unwrap()),
                Cmd::RoughSweep(a) => Paper2Scenario::RoughSweep(a.config().unwrap()),
                Cmd::Deadbeat(a) => Paper2Scenario::Deadbeat(a.config().unwrap()),
                _ => panic!("{}: not a paper-2 command", path.display()),
            };
            assert_eq!(bare(&s), documented, "{}", path.display());
            n += 1;
        }
        assert!(n >= 10);
    }
}

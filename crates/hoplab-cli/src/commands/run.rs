//! `hoplab run FILE --out DIR [--json]`: runs a scenario file (scenarios/*.toml, schema in
//! docs/scenarios.md) and writes DIR/summary.json, one CSV time series per run and the plots.

use crate::output::write_csv;
use crate::plot::{self, Panel, Series};
use crate::table::Files;
use anyhow::{Context, Result};
use clap::Args;
use hoplab::analysis::monopod::monopod_run::StrideRow;
use hoplab::ground::contact::GroundMemory;
use hoplab::ground::friction::Tangential;
use hoplab::report::paper1::*;
use hoplab::scenario::{ControllerName, MonopodScenario, Paper2Scenario, RegionSummary, Scenario};
use hoplab::study::kinds::Kind;
use serde::Serialize;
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
            rough_sweep::run_config(c, &sweep(Kind::RoughSweep.name()), json)?;
            None
        }
        Paper2Scenario::Deadbeat(c) => {
            deadbeat::run_config(c, &sweep(Kind::Deadbeat.name()), json)?;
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
            let files = write_drops(&Files, s, &rows, memory.as_ref(), &args.out)?;
            hoplab::report::animation::write(&args.out, &drops_page(s, &rows))?;
            if !args.json {
                outln!("{}", s.title);
                print_drops(&rows);
                outln!("wrote {} files into {}", files.len() + 1, args.out.display());
            }
            serde_json::to_string_pretty(&Summary {
                title: &s.title,
                kind: Kind::Drops.name(),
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
                .run_sampled(s.duration, &s.solver.settings(), s.sample_dt())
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
                kind: Kind::Slide.name(),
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
                kind: Kind::Hopper.name(),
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

/// `kind = "setpoint-map"`: every cell run in parallel with a progress bar; summary.json with
/// the `cells`, cells.csv, and one map per controller and ground (fell / misses / on target).
fn setpoint_map(s: &MonopodScenario, dir: &Path, json: bool, name: String) -> Result<String> {
    use hoplab::scenario::MapCell;
    let m = s.map.as_ref().context("a [map] table")?;
    let bar = crate::output::progress_bar(map_size(s)? as u64, Kind::SetpointMap.name(), "cells");
    let (cells, seconds) = run_map(s, &|| bar.inc(1))?;
    bar.finish_and_clear();
    write_csv(&dir.join("cells.csv"), &cells)?;
    map_figures(&Files, s, &cells, dir, "map")?;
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
        kind: Kind::SetpointMap.name(),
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
    let bar =
        crate::output::progress_bar((mc.level.len() * per_level * mc.runs) as u64, Kind::MonteCarlo.name(), "runs");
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
    noise_figure(&Files, s, &levels, dir, "noise")?;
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
        kind: Kind::MonteCarlo.name(),
        scenario: name,
        runs: mc.runs,
        seed: mc.seed,
        strides: s.strides,
        seconds,
        levels: &levels,
    })?)
}

fn monopod(s: &MonopodScenario, dir: &Path, json: bool, name: String) -> Result<String> {
    let (mut regions, mut controllers, mut runs) = (Vec::new(), Vec::new(), Vec::new());
    let mut animations = Vec::new();
    for &c in &s.controllers {
        let run = s.run(c)?;
        write_strides(&Files, dir, c.as_str(), &run.strides)?;
        if !run.samples.is_empty() {
            write_csv(&dir.join(format!("{}-series.csv", c.as_str())), &run.samples)?;
            animations.push(monopod_view(s, c, &run));
        }
        files_gait(&Files, dir, c.as_str(), &run)?;
        fig9(&Files, dir, &s.robot, &run)?;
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
    apex_plot(&Files, dir, "apex", &s.title, &views)?;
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
        kind: Kind::Monopod.name(),
        scenario: name,
        regions,
        controllers,
    })?)
}

/// The Simple Model on rigid ground (Fig. 2): per-stride CSV and Parquet, apex plots, and the
/// summary (per controller: strides, fell, the last five strides' mean apex height and speed).
fn simple_monopod(s: &hoplab::scenario::SimpleScenario, dir: &Path, json: bool, name: String) -> Result<String> {
    let (mut rows, mut runs) = (Vec::new(), Vec::new());
    for &c in &s.controllers {
        let run = s.run(c)?;
        write_strides(&Files, dir, c.as_str(), &run.strides)?;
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
    apex_plot(&Files, dir, "apex", &s.title, &views)?;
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
        &serde_json::json!({ "title": s.title, "kind": Kind::SimpleMonopod.name(), "scenario": name, "regions": rows }),
    )?)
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

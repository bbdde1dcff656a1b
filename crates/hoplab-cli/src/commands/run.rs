//! `hoplab run FILE --out DIR [--json]`: runs a scenario file (scenarios/*.toml, schema in
//! docs/scenarios.md) and writes DIR/summary.json, one CSV time series per run and the plots.

use crate::output::Bar;
use crate::table::Files;
use anyhow::{Context, Result};
use clap::Args;
use hoplab::scenario::{Paper2Scenario, Scenario};
use hoplab::study::kinds::Kind;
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
            Some(summary) => {
                crate::sweep_store::write_atomic(&args.out.join("summary.json"), summary.as_bytes())?;
                summary
            }
            None => return Ok(()),
        },
        _ => {
            let name = args.file.display().to_string();
            let ran = hoplab::report::run::run(&scenario, &name, &args.out, &Files, &Bar::default())?;
            if !args.json {
                crate::emit(ran.text.trim_end_matches('\n'));
            }
            ran.summary
        }
    };
    if args.json {
        outln!("{summary}");
    }
    Ok(())
}

//! Paper 2's sweeps run into a folder (Sect. 5): the rough-terrain sweep (Tables 4-6) and the
//! deadbeat sweep (Table 7), chunked, resumable and shardable.

use super::{chunked, list, Front, Ran};
use crate::hybrid::lanes::lane_report;
use crate::report::sweeps::{write_deadbeat, write_rough_sweep};
use crate::study::deadbeat::DeadbeatConfig;
use crate::study::executor::Outcome;
use crate::study::kinds::Kind;
use crate::study::rough_sweep::{tables_markdown, RoughSweepConfig};
use anyhow::Result;
use std::path::Path;

/// Runs (or resumes, or merges) a rough sweep into `dir` and writes its files.
pub fn rough_sweep(c: &RoughSweepConfig, dir: &Path, front: &Front) -> Result<Outcome<Ran>> {
    super::folder(dir)?;
    let chunk = c.chunk; // the manifest records it
    let r =
        complete!(chunked(front, dir, Kind::RoughSweep, c.units()?, chunk, "initial conditions", |e, s| c.run(e, s))?);
    let files = write_rough_sweep(front.output, &r, dir)?;
    let mut text =
        format!("{}\n{}\n", tables_markdown(&r.models(), &r.setup.terrains, &r.summary), r.ensemble_markdown);
    text.push_str(&format!("{} strides in {:.1} s (this run); {}; files:\n", r.strides, r.seconds, lane_report()));
    list(&mut text, &files);
    Ok(Outcome::Complete(Ran { summary: r.summary_json(), text }))
}

/// Runs (or resumes, or merges) a deadbeat sweep into `dir` and writes its files.
pub fn deadbeat(c: &DeadbeatConfig, dir: &Path, front: &Front) -> Result<Outcome<Ran>> {
    super::folder(dir)?;
    let chunk = c.chunk; // the manifest records it
    let r =
        complete!(chunked(front, dir, Kind::Deadbeat, c.units()?, chunk, "initial conditions", |e, s| c.run(e, s))?);
    let files = write_deadbeat(front.output, &r, dir)?;
    let mut text = format!("{}\n{}; files:\n", r.markdown(), lane_report());
    list(&mut text, &files);
    Ok(Outcome::Complete(Ran { summary: r.summary_json(), text }))
}

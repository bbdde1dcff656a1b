//! Files: CSV tables of trajectories and strides.

use anyhow::{Context, Result};
use hoplab::analysis::gaits::trajectory::PathSample;
use hoplab::models::apex_map::Stride;
use serde::Serialize;
use std::path::Path;

/// A progress bar on stderr: `msg [=====>   ] pos/len unit, elapsed, ETA` (the one style of
/// every long run).
pub fn progress_bar(len: u64, msg: impl Into<std::borrow::Cow<'static, str>>, unit: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{msg:>12}} [{{bar:40}}] {{pos}}/{{len}} {unit}, {{elapsed}} elapsed, ETA {{eta}}"
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar.set_message(msg);
    bar
}

/// The library's [`Progress`](hoplab::study::executor::Progress) as a bar on stderr.
#[derive(Default)]
pub struct Bar(std::sync::OnceLock<indicatif::ProgressBar>);

impl hoplab::study::executor::Progress for Bar {
    fn start(&self, what: &str, total: u64, unit: &str) {
        let _ = self.0.set(progress_bar(total, what.to_string(), unit));
    }
    fn advance(&self, n: usize) {
        if let Some(b) = self.0.get() {
            b.inc(n as u64);
        }
    }
    fn message(&self, what: &str) {
        if let Some(b) = self.0.get() {
            b.set_message(what.to_string());
        }
    }
    fn finish(&self) {
        if let Some(b) = self.0.get() {
            b.finish_and_clear();
        }
    }
}

pub use hoplab::report::output::rows_csv as write_csv;

/// Prints a report as one JSON object (`--json`) or as its text.
pub fn print_report<T: Serialize>(r: &T, text: impl FnOnce(&T) -> String, json: bool) -> Result<()> {
    if json {
        outln!("{}", serde_json::to_string_pretty(r)?);
    } else {
        crate::emit(text(r).trim_end_matches('\n'));
    }
    Ok(())
}

/// One row per stride.
#[derive(Debug, Serialize)]
pub struct StrideRow {
    pub stride: usize,
    pub apex_t: f64,
    pub apex_y: f64,
    pub apex_z: f64,
    pub apex_vy: f64,
    pub touchdown_t: Option<f64>,
    pub touchdown_y: Option<f64>,
    pub toe_y: Option<f64>,
    pub rdot_td: Option<f64>,
    pub thetadot_td: Option<f64>,
    pub liftoff_t: Option<f64>,
    pub theta_lo: Option<f64>,
    pub r_lo: Option<f64>,
    pub stance_time: Option<f64>,
    pub next_z: Option<f64>,
    pub next_vy: Option<f64>,
    pub fall: Option<&'static str>,
}

pub fn stride_rows(strides: &[Stride]) -> Vec<StrideRow> {
    strides
        .iter()
        .enumerate()
        .map(|(i, s)| StrideRow {
            stride: i,
            apex_t: s.start.t,
            apex_y: s.start.y,
            apex_z: s.start.z,
            apex_vy: s.start.vy,
            touchdown_t: s.touchdown.map(|e| e.t),
            touchdown_y: s.touchdown.map(|e| e.y),
            toe_y: s.toe.map(|t| t.0),
            rdot_td: s.touchdown.map(|e| e.rdot),
            thetadot_td: s.touchdown.map(|e| e.thetadot),
            liftoff_t: s.liftoff.map(|e| e.t),
            theta_lo: s.liftoff.map(|e| e.theta),
            r_lo: s.liftoff.map(|e| e.r),
            stance_time: s.stance_time(),
            next_z: s.next.as_ref().ok().map(|a| a.z),
            next_vy: s.next.as_ref().ok().map(|a| a.vy),
            fall: s.next.as_ref().err().map(|f| f.code().as_str()),
        })
        .collect()
}

pub fn write_trajectory(dir: &Path, samples: &[PathSample], strides: &[Stride]) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    write_csv(&dir.join("trajectory.csv"), samples)?;
    write_csv(&dir.join("strides.csv"), &stride_rows(strides))?;
    Ok(())
}

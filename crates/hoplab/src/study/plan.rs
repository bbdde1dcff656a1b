//! The first step of every study: its plan. Before anything runs, a study's config says how
//! many units of work it has and bounds the work (in strides, integrator samples or transition
//! evaluations) and the memory it will take; a config past a documented limit is refused here,
//! naming the field to change, instead of running without end or exhausting memory.
//!
//! The limits are deliberately far above every committed scenario and the papers' full
//! resolutions (the full Tables 4-6 plan about 1.3e9 strides; the 4-D TD-SLIP viability study
//! 5.8e6 pairs), so they refuse only what could not finish on a workstation:
//! - [`MAX_WORK`]: 1e11 elementary steps (a stride is 3-10 microseconds here: days of 2 cores);
//! - [`MAX_MEMORY`]: 4 GiB held at once (a sixth of this project's 24 GiB machines);
//! - [`MAX_SAMPLES`]: 2e7 time-series samples written by one scenario (about 3 GB of CSV).

use crate::params::ParamError;
use serde::Serialize;

/// The most elementary steps (strides, samples, transition evaluations) one study may plan.
pub const MAX_WORK: f64 = 1e11;
/// The most bytes one study may hold at once.
pub const MAX_MEMORY: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;
/// The most time-series samples one scenario may write.
pub const MAX_SAMPLES: f64 = 2e7;

/// Strides of one periodic-gait search: an upper estimate (a theta scan, Newton iterations
/// with their Jacobians, TD-SLIP's box search, eq. 43's Brent search over C0/C1 solves), for the
/// plans of the studies that search gaits.
pub const GAIT_SEARCH: f64 = 5000.0;
/// Bytes of one result row held in memory (a sweep's run, a grid cell): an upper estimate.
pub const ROW_BYTES: f64 = 512.0;
/// Bytes of one time-series sample held in memory before it is written: an upper estimate.
pub const SAMPLE_BYTES: f64 = 128.0;

/// A study's bound, before it runs: units of work (what the executor chunks), elementary
/// steps, bytes held at once, and time-series samples written. Every number is an upper bound
/// (a run stops at its budgets: stride counts, simulated time limits).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Plan {
    pub units: usize,
    pub work: f64,
    pub memory: f64,
    pub samples: f64,
}

/// Whether `value` is a number at most `limit` (NaN never is).
pub fn within(value: f64, limit: f64) -> bool {
    value <= limit
}

/// A large count as a message shows it: three significant digits (1.28e10, 1e303).
pub fn approx(v: f64) -> String {
    format!("{v:.2e}").replace(".00e", "e")
}

/// `fix`: which way the field goes to shrink the plan ("smaller" counts, "larger" intervals).
fn over(field: &'static str, value: f64, what: &str, amount: f64, unit: &str, limit: f64, fix: &str) -> ParamError {
    ParamError::new(
        field,
        value,
        format!(
            "{what} would take about {} {unit}, over the limit of {} (docs/scenarios.md, \"Limits\"); give a {fix} `{field}`",
            approx(amount),
            approx(limit)
        ),
    )
}

impl Plan {
    /// A plan of `units` units with nothing counted yet.
    pub fn units(units: usize) -> Self {
        Self { units, ..Self::default() }
    }

    /// Adds `steps` elementary steps of `what`; refuses, naming `field` (= `value`), when the
    /// plan's total passes [`MAX_WORK`] (or is not a number).
    pub fn work(self, field: &'static str, value: f64, steps: f64, what: &str) -> Result<Self, ParamError> {
        self.add_work(field, value, steps, what, "smaller")
    }
    fn add_work(
        mut self,
        field: &'static str,
        value: f64,
        steps: f64,
        what: &str,
        fix: &str,
    ) -> Result<Self, ParamError> {
        self.work += steps;
        if !within(self.work, MAX_WORK) {
            return Err(over(field, value, what, self.work, "steps", MAX_WORK, fix));
        }
        Ok(self)
    }

    /// Adds `bytes` held at once by `what`; refuses past [`MAX_MEMORY`].
    pub fn memory(self, field: &'static str, value: f64, bytes: f64, what: &str) -> Result<Self, ParamError> {
        self.add_memory(field, value, bytes, what, "smaller")
    }
    fn add_memory(
        mut self,
        field: &'static str,
        value: f64,
        bytes: f64,
        what: &str,
        fix: &str,
    ) -> Result<Self, ParamError> {
        self.memory += bytes;
        if !within(self.memory, MAX_MEMORY) {
            return Err(over(field, value, what, self.memory, "bytes", MAX_MEMORY, fix));
        }
        Ok(self)
    }

    /// Adds the samples of a time series taken every `dt` over at most `duration` (both in the
    /// same time unit), each of `bytes` bytes held in memory; refuses past [`MAX_SAMPLES`] (and
    /// past the work and memory limits), naming `field` (= `dt`).
    pub fn samples(
        mut self,
        field: &'static str,
        dt: f64,
        duration: f64,
        bytes: f64,
        what: &str,
    ) -> Result<Self, ParamError> {
        let n = (duration / dt).floor() + 1.0;
        self.samples += n;
        if !within(self.samples, MAX_SAMPLES) {
            return Err(over(field, dt, what, self.samples, "samples", MAX_SAMPLES, "larger"));
        }
        // A sampling interval's work and memory shrink as it grows.
        self.add_work(field, dt, n, what, "larger")?.add_memory(field, dt, n * bytes, what, "larger")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plans_add_up_and_refuse_past_their_limits_naming_the_field() {
        let p = Plan::units(3).work("strides", 10.0, 1e3, "the run").unwrap();
        assert_eq!((p.units, p.work), (3, 1e3));
        let e = p.work("strides", 1e12, 1e12, "the run").unwrap_err();
        assert_eq!(e.field, "strides");
        assert!(e.to_string().contains("1e12 steps") && e.to_string().contains("1e11"), "{e}");
        // NaN work is refused, not let through by a comparison that is false.
        assert!(Plan::default().work("steps", f64::NAN, f64::NAN, "x").is_err());
        // Samples: 1 s every 1e-3 s is 1001 samples of 100 bytes.
        let s = Plan::default().samples("sample_dt", 1e-3, 1.0, 100.0, "the series").unwrap();
        assert_eq!((s.samples, s.work, s.memory), (1001.0, 1001.0, 100_100.0));
        let e = Plan::default().samples("sample_dt", 1e-300, 1.0, 100.0, "the series").unwrap_err();
        assert_eq!((e.field, e.value), ("sample_dt", Some(1e-300)));
        assert!(e.to_string().ends_with("give a larger `sample_dt`"), "{e}");
        assert!(Plan::default().samples("sample_dt", 0.0, 1.0, 100.0, "x").is_err());
        let e = Plan::default().memory("nodes", 2e4, 3.2e9 * 4.0, "the dense solve").unwrap_err();
        assert!(e.to_string().starts_with("nodes = 20000: the dense solve would take about 1.28e10 bytes"), "{e}");
    }
}

//! The plans of paper 1's scenario kinds (`study::Study`): each run's time series is bounded by
//! the longest simulated time the run can take (an impact, a two-body drop, a monopod run, a
//! hopper's or a slide's duration) over the sampling interval, and each run's work by its
//! stride count. A file past the limits of `study::plan` is refused at parse time, naming the
//! field and its line.

use super::{at, DropsScenario, HopperScenario, MonopodScenario, ScenarioError, SimpleScenario, SlideScenario};
use crate::analysis::contact::drop::MAX_IMPACT_TIME;
use crate::analysis::contact::two_body_drop::MAX_TIME;
use crate::analysis::monopod::monopod_run::T_END;
use crate::params::ParamError;
use crate::study::plan::{Plan, ROW_BYTES, SAMPLE_BYTES};
use crate::study::Study;

/// The longest simulated time a hopper or a slide may ask for [s] (paper 1's runs take 10 s).
pub const MAX_DURATION: f64 = 1e4;

/// Refuses a `duration` past [`MAX_DURATION`], naming `prefix.duration`.
fn duration(prefix: &str, d: f64) -> Result<f64, ScenarioError> {
    if !crate::study::plan::within(d, MAX_DURATION) {
        let why = format!("simulate at most {MAX_DURATION:e} s in one run");
        return Err(at(prefix, ParamError::new("duration", d, why)));
    }
    Ok(d)
}

impl Study for DropsScenario {
    type Error = ScenarioError;
    /// A ball's series covers its impact (at most `MAX_IMPACT_TIME`), a two-body drop's its
    /// whole run (at most `MAX_TIME`). With a `footprint` the drops are one unit: each strikes
    /// the ground the ones before left (`report::paper1::drops`).
    fn plan(&self) -> Result<Plan, ScenarioError> {
        let dt = self.solver.impact_sample_dt();
        let mut p = Plan::units(if self.footprint.is_some() { 1 } else { self.drop.len() });
        for d in &self.drop {
            let t = if d.ball.is_some() { MAX_IMPACT_TIME } else { MAX_TIME };
            p = p.samples("sample_dt", dt, t, SAMPLE_BYTES, "the drops' series").map_err(|e| at("solver", e))?;
        }
        Ok(p)
    }
}

impl Study for HopperScenario {
    type Error = ScenarioError;
    fn plan(&self) -> Result<Plan, ScenarioError> {
        let dt = self.solver.impact_sample_dt();
        let mut p = Plan::units(self.hopper.len());
        for (i, h) in self.hopper.iter().enumerate() {
            let t = duration(&format!("hopper[{i}]"), h.duration)?;
            // Two series a hopper: its motion over the whole run, its ground force in contact.
            for _ in 0..2 {
                p = p.samples("sample_dt", dt, t, SAMPLE_BYTES, "the hoppers' series").map_err(|e| at("solver", e))?;
            }
        }
        Ok(p)
    }
}

impl Study for SlideScenario {
    type Error = ScenarioError;
    fn plan(&self) -> Result<Plan, ScenarioError> {
        let t = duration("slide", self.duration)?;
        Plan::units(1)
            .samples("sample_dt", self.sample_dt(), t, SAMPLE_BYTES, "the slide's series")
            .map_err(|e| at("solver", e))
    }
}

/// `kind = "setpoint-map"`'s study: the map of a monopod scenario (`MonopodScenario::map`).
pub struct SetpointMapStudy<'a>(pub &'a MonopodScenario);

/// `kind = "monte-carlo"`'s study: the noise levels of a monopod scenario
/// (`MonopodScenario::monte_carlo`).
pub struct MonteCarloStudy<'a>(pub &'a MonopodScenario);

/// A count as a number (no product can wrap), at least 1.
fn count(k: usize) -> f64 {
    k.max(1) as f64
}

/// `runs` runs of at most `strides` strides each, their stride rows held.
fn monopod_runs(s: &MonopodScenario, runs: f64) -> Result<Plan, ScenarioError> {
    let strides = s.strides as f64;
    Plan::units(runs.min(usize::MAX as f64) as usize)
        .work("strides", strides, runs * strides, "the monopod runs")
        .and_then(|p| p.memory("strides", strides, runs * strides * ROW_BYTES, "the stride rows"))
        .map_err(|e| at("scenario", e))
}

impl Study for SetpointMapStudy<'_> {
    type Error = ScenarioError;
    /// Every controller at every cell of every ground (no series: map runs clear `sample_dt`).
    fn plan(&self) -> Result<Plan, ScenarioError> {
        let (s, m) =
            (self.0, self.0.map.as_ref().ok_or_else(|| at("map", ParamError::choice("map", "a [map] table")))?);
        monopod_runs(s, count(s.controllers.len()) * count(m.x.n) * count(m.y.n) * count(m.grounds.len()))
    }
}

impl Study for MonteCarloStudy<'_> {
    type Error = ScenarioError;
    /// Every run of every noise level and x-MP-II variant, per controller (no series).
    fn plan(&self) -> Result<Plan, ScenarioError> {
        let s = self.0;
        let mc = s
            .monte_carlo
            .as_ref()
            .ok_or_else(|| at("monte_carlo", ParamError::choice("monte_carlo", "a [monte_carlo] table")))?;
        monopod_runs(s, count(s.controllers.len()) * count(mc.runs) * count(mc.level.len()) * count(mc.variants.len()))
    }
}

impl Study for MonopodScenario {
    type Error = ScenarioError;
    /// Every controller over the course, each run at most `strides` strides and `T_END`
    /// seconds, its series (if asked) sampled every `sample_dt`; a file with a `[map]` or a
    /// `[monte_carlo]` table is the set-point map's or the Monte Carlo's study.
    fn plan(&self) -> Result<Plan, ScenarioError> {
        if self.map.is_some() {
            return SetpointMapStudy(self).plan();
        }
        if self.monte_carlo.is_some() {
            return MonteCarloStudy(self).plan();
        }
        let mut p = monopod_runs(self, count(self.controllers.len()))?;
        if let Some(dt) = self.solver.sample_dt {
            for _ in 0..self.controllers.len() {
                p = p.samples("sample_dt", dt, T_END, SAMPLE_BYTES, "the runs' series").map_err(|e| at("solver", e))?;
            }
        }
        Ok(p)
    }
}

impl Study for SimpleScenario {
    type Error = ScenarioError;
    fn plan(&self) -> Result<Plan, ScenarioError> {
        let (runs, strides) = (self.controllers.len() as f64, self.strides as f64);
        Plan::units(self.controllers.len())
            .work("strides", strides, runs * strides, "the Simple Model's runs")
            .map_err(|e| at("scenario", e))
    }
}

#[cfg(test)]
mod tests {
    use super::super::Scenario;

    fn refusal(path: &str, from: &str, to: &str) -> String {
        let text = std::fs::read_to_string(format!("{}/../../scenarios/{path}", env!("CARGO_MANIFEST_DIR"))).unwrap();
        assert!(text.contains(from), "{path} has no {from:?}");
        Scenario::parse(&text.replacen(from, to, 1)).unwrap_err().to_string()
    }

    /// Issue 33: a sampling interval of 1e-300 s ran without end; it is refused at parse time
    /// with the field and its line.
    #[test]
    fn a_vanishing_sampling_interval_is_refused_at_plan_time_with_its_line() {
        let e = refusal("paper1-fig12.toml", "sample_dt = 1e-3", "sample_dt = 1e-300");
        assert!(e.starts_with("line 19: solver.sample_dt = 1e-300: the runs' series would take about"), "{e}");
        assert!(e.contains("samples, over the limit of 2e7"), "{e}");
        for (file, from) in [
            ("paper1-fig4.toml", "sample_dt = 1e-5"),
            ("hopper-10s.toml", "sample_dt = 1e-4"),
            ("friction-block.toml", "sample_dt = 1e-3"),
            ("paper1-fig10.toml", "sample_dt = 1e-3"),
        ] {
            let e = refusal(file, from, "sample_dt = 1e-300");
            assert!(e.contains("solver.sample_dt = 1e-300") && e.starts_with("line "), "{file}: {e}");
        }
        let e = refusal("hopper-10s.toml", "duration = 10.0", "duration = 1e300");
        assert!(e.contains("hopper[0].duration = 1e300: simulate at most 1e4 s"), "{e}");
    }

    /// The papers' full resolutions plan well inside the limits; a thousand times the strides
    /// (or an ensemble of 1e6 terrains) does not, and the field named is the one to change.
    #[test]
    fn the_full_sweeps_plan_inside_the_limits_and_their_multiples_do_not() {
        let dir = format!("{}/../../scenarios", env!("CARGO_MANIFEST_DIR"));
        for file in ["paper2-tables4-6.toml", "paper2-table7.toml", "robustness-viability-td-slip.toml"] {
            let p =
                Scenario::parse(&std::fs::read_to_string(format!("{dir}/{file}")).unwrap()).unwrap().plan().unwrap();
            assert!(p.work > 1e6 && p.work * 4.0 < crate::study::plan::MAX_WORK, "{file}: {p:?}");
            assert!(p.memory * 4.0 < crate::study::plan::MAX_MEMORY, "{file}: {p:?}");
        }
        let e = refusal("paper2-tables4-6.toml", "steps = 1000", "steps = 1000000");
        assert!(e.starts_with("line 11: scenario.steps = 1e6: the sweep would take about 2.10e12 steps"), "{e}");
        let e = refusal("paper2-tables4-6.toml", "steps = 1000", "steps = 1000\nensemble = 1000000");
        assert!(e.contains("scenario.ensemble = "), "{e}");
    }
}

//! `kind = "monte-carlo"`: robustness of paper 1's controllers to measurement noise and model
//! error (the paper expects x-MP-II to be robust, Sect. 4, Discussion, and shows no test). A
//! monopod scenario with a `[monte_carlo]` table: noise levels, each run `runs` times with its own
//! draws of
//! - Gaussian noise on every sensed quantity (controllers::noisy::SensorNoise),
//! - the ground: each region's k_g, and lambda (viscoplastic ground), off by a log-normal factor
//!   exp(ground_sd N(0, 1)) that the controller does not know,
//! - the robot: the body mass off by exp(mass_sd N(0, 1)), the controller knowing the nominal one.
//!
//! Run k of level l draws from SplitMix64 stream (seed, l * 2^32 + k): the same numbers for every
//! controller and x-MP-II variant (common random numbers) and for any thread count.

use super::monopod_map::{on_target, steady_errors};
use super::{at, ControllerName, MonopodScenario, ScenarioError, XMpIiVariant};
use crate::controllers::noisy::SensorNoise;
use crate::ground::compliant::NormalContact;
use crate::ground::contact::Lambda;
use crate::random::SplitMix64;
use crate::study::executor::{ChunkStore, Executor, Outcome};
use crate::study::kinds::Kind;

/// One noise level: the sensor noise (its fields `length_sd`, `angle_sd`, `speed_sd` written in
/// the level's table) and the spread of the ground and the body mass.
#[derive(Debug, Clone, PartialEq, Default, serde::Deserialize, serde::Serialize)]
pub struct NoiseLevel {
    #[serde(default)]
    pub name: String,
    /// Leg length, body and foot heights [m]; leg angles [rad]; velocities [m/s].
    #[serde(flatten)]
    pub sensor: SensorNoise,
    /// Relative spread of the ground's k_g and lambda, and of the body mass (log-normal).
    #[serde(default)]
    pub ground_sd: f64,
    #[serde(default)]
    pub mass_sd: f64,
    /// Fields the level does not have (refused by validation, naming them): `flatten` cannot
    /// combine with serde's own `deny_unknown_fields`.
    #[serde(flatten, skip_serializing)]
    pub unknown: std::collections::BTreeMap<String, toml::Value>,
}

/// The `[monte_carlo]` table.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonteCarlo {
    /// Runs per level (and controller).
    pub runs: usize,
    pub seed: u64,
    /// x-MP-II variants to run when x-mp-ii is a controller (default: both).
    #[serde(default = "both_variants")]
    pub variants: Vec<XMpIiVariant>,
    pub level: Vec<NoiseLevel>,
}

fn both_variants() -> Vec<XMpIiVariant> {
    vec![XMpIiVariant::EnergyBalanced, XMpIiVariant::AsPrinted]
}

/// Mean and standard deviation (NaN when there are no values).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Stat {
    pub mean: f64,
    pub std: f64,
}

impl Stat {
    fn of(v: &[f64]) -> Self {
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let std = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
        Self { mean, std: if v.len() > 1 { std } else { f64::NAN } }
    }
}

/// One level's outcome for one controller.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LevelOutcome {
    pub level: usize,
    pub name: String,
    pub controller: String,
    pub noise: NoiseLevel,
    pub runs: usize,
    /// Runs that hopped all their strides [%], and of them those within 1 % / 2 % [%].
    pub success_pct: f64,
    pub on_target_pct: f64,
    /// Steady errors over the runs that did not fall [%].
    pub h_err_pct: Stat,
    pub xdot_err_pct: Stat,
}

/// The levels as a markdown table (the report's and `hoplab run`'s).
pub fn levels_markdown(levels: &[LevelOutcome]) -> String {
    use std::fmt::Write as _;
    let mut md = String::from("| level | controller | runs | not fallen | within 1 % / 2 % | h_err [%] mean +- std | xdot_err [%] mean +- std |\n|---|---|---|---|---|---|---|\n");
    for l in levels {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.1}% | {:.1}% | {:+.2} +- {:.2} | {:+.2} +- {:.2} |",
            l.name,
            l.controller,
            l.runs,
            l.success_pct,
            l.on_target_pct,
            l.h_err_pct.mean,
            l.h_err_pct.std,
            l.xdot_err_pct.mean,
            l.xdot_err_pct.std
        );
    }
    md
}

impl MonopodScenario {
    pub(super) fn validate_monte_carlo(&self) -> Result<(), ScenarioError> {
        let Some(mc) = &self.monte_carlo else {
            return Err(ScenarioError::Structure {
                at: "monte_carlo".into(),
                why: "a monte-carlo scenario needs a [monte_carlo] table (runs, seed, [[monte_carlo.level]])".into(),
            });
        };
        if !(1..=100_000).contains(&mc.runs) {
            return Err(ScenarioError::Structure {
                at: "monte_carlo.runs".into(),
                why: format!("{}: give 1 to 100000 runs per level", mc.runs),
            });
        }
        if mc.level.is_empty() || mc.variants.is_empty() {
            return Err(ScenarioError::Structure {
                at: "monte_carlo.level".into(),
                why: "give at least one [[monte_carlo.level]] and one variant".into(),
            });
        }
        for (i, l) in mc.level.iter().enumerate() {
            let p = format!("monte_carlo.level[{i}]");
            if let Some(k) = l.unknown.keys().next() {
                return Err(ScenarioError::Structure {
                    at: p,
                    why: format!(
                        "unknown field `{k}`: a level has name, length_sd, angle_sd, speed_sd, ground_sd, mass_sd"
                    ),
                });
            }
            for (name, v) in [
                ("length_sd", l.sensor.length_sd),
                ("angle_sd", l.sensor.angle_sd),
                ("speed_sd", l.sensor.speed_sd),
                ("ground_sd", l.ground_sd),
                ("mass_sd", l.mass_sd),
            ] {
                crate::params::non_negative(name, v).map_err(|e| at(&p, e))?;
            }
        }
        Ok(())
    }

    /// The controllers run: x-mp-ii once per variant.
    fn monte_carlo_controllers(&self, mc: &MonteCarlo) -> Vec<(ControllerName, XMpIiVariant)> {
        let mut out = Vec::new();
        for &c in &self.controllers {
            match c {
                ControllerName::XMpIi => out.extend(mc.variants.iter().map(|&v| (c, v))),
                _ => out.push((c, XMpIiVariant::EnergyBalanced)),
            }
        }
        out
    }

    /// The scenario of run `k` of a level: the ground and robot drawn, the sensor stream after.
    fn drawn(&self, level: &NoiseLevel, draw: &mut SplitMix64) -> MonopodScenario {
        let mut s = self.clone();
        (s.monte_carlo, s.kind) = (None, Kind::Monopod.name().into());
        s.solver.sample_dt = None;
        let factor = |sd: f64, d: &mut SplitMix64| if sd > 0.0 { (sd * d.gaussian()).exp() } else { 1.0 };
        for r in &mut s.region {
            let Ok(mut g) = r.ground.ground() else { continue };
            let (fk, fl) = (factor(level.ground_sd, draw), factor(level.ground_sd, draw));
            match &mut g.normal {
                NormalContact::KelvinVoigt { k_g, b_g } => (*k_g, *b_g) = (*k_g * fk, *b_g * fk),
                NormalContact::HuntCrossley { k_g, .. } => *k_g *= fk,
                NormalContact::Viscoplastic { k_g, lambda, .. } => {
                    *k_g *= fk;
                    // lambda >= 1: its excess over 1 (the permanent part) scales.
                    match lambda {
                        Lambda::Fixed { compression, restitution } => {
                            (*compression, *restitution) =
                                (1.0 + (*compression - 1.0) * fl, 1.0 + (*restitution - 1.0) * fl)
                        }
                        Lambda::Growth { a, .. } => *a *= fl,
                    }
                }
                NormalContact::Rigid {} => {}
            }
            r.ground = super::GroundSpec::Custom(g);
        }
        s.robot.body_mass *= factor(level.mass_sd, draw);
        s
    }

    /// The runs as jobs (level, controller, run), level by level, controller by controller.
    fn mc_jobs(&self) -> Result<Vec<McJob>, ScenarioError> {
        self.validate_monte_carlo()?;
        let mc = self.monte_carlo.as_ref().expect("validated");
        let controllers = self.monte_carlo_controllers(mc);
        Ok((0..mc.level.len())
            .flat_map(|l| controllers.iter().flat_map(move |&c| (0..mc.runs).map(move |k| (l, c, k))))
            .collect())
    }

    /// One run: its controller's name, whether it fell, its steady errors [%].
    fn mc_run(&self, (l, (name, variant), k): McJob) -> Result<RunRow, ScenarioError> {
        let mc = self.monte_carlo.as_ref().expect("validated");
        let level = &mc.level[l];
        let mut draw = SplitMix64::stream(mc.seed, ((l as u64) << 32) + k as u64);
        let mut s = self.drawn(level, &mut draw);
        s.x_mp_ii.variant = variant;
        let run = s.run_sensing(name, &self.robot, Some((level.sensor, draw)))?;
        let (h, v) = steady_errors(&run);
        Ok(RunRow { controller: run.controller, fell: run.fell.is_some(), h_err_pct: h, xdot_err_pct: v, error: None })
    }

    /// Runs every level, controller and run in parallel; the outcome is the same for any number
    /// of threads. `tick` is called per finished run.
    pub fn run_monte_carlo(&self, tick: &(dyn Fn() + Sync)) -> Result<Vec<LevelOutcome>, ScenarioError> {
        let jobs = self.mc_jobs()?;
        let exec = crate::study::Executor { progress: Some(&|_| tick()), ..Default::default() };
        let rows = exec.map(jobs.len(), |j| self.mc_run(jobs[j]))?.unwrap_or_default();
        Ok(self.levels(&rows))
    }

    /// The runs as a chunked batch in `store` on `exec` (resumable, shardable): the same levels
    /// as [`MonopodScenario::run_monte_carlo`]. A failed run is reported after the merge.
    pub fn run_monte_carlo_in(
        &self,
        exec: &Executor,
        store: &dyn ChunkStore,
    ) -> Result<Outcome<Vec<LevelOutcome>>, ScenarioError> {
        let jobs = self.mc_jobs()?;
        // The scenario as read (every field, defaults applied) identifies the batch.
        let manifest = serde_json::json!({ "command": Kind::MonteCarlo.name(), "hoplab": env!("CARGO_PKG_VERSION"), "scenario": format!("{self:?}"), "chunk": exec.chunk });
        let row = |j: usize| {
            vec![self.mc_run(jobs[j]).unwrap_or_else(|e| RunRow {
                controller: String::new(),
                fell: true,
                h_err_pct: f64::NAN,
                xdot_err_pct: f64::NAN,
                error: Some(e.to_string()),
            })]
        };
        let rows: Vec<RunRow> = match exec.run(store, &manifest, jobs.len(), row)? {
            Outcome::Complete(rows) => rows,
            Outcome::Partial { present, total, stop } => return Ok(Outcome::Partial { present, total, stop }),
        };
        if let Some(why) = rows.iter().find_map(|r| r.error.clone()) {
            return Err(ScenarioError::Structure { at: "monte_carlo".into(), why });
        }
        Ok(Outcome::Complete(self.levels(&rows)))
    }

    /// The runs (in job order) summarised per level and controller.
    fn levels(&self, results: &[RunRow]) -> Vec<LevelOutcome> {
        let mc = self.monte_carlo.as_ref().expect("validated");
        let controllers = self.monte_carlo_controllers(mc).len();
        // Jobs run level by level, controller by controller, `runs` at a time.
        results
            .chunks(mc.runs)
            .enumerate()
            .map(|(i, mine)| {
                let l = i / controllers;
                let up: Vec<_> = mine.iter().filter(|r| !r.fell).collect();
                let on = up.iter().filter(|r| on_target(r.h_err_pct, r.xdot_err_pct)).count();
                let n = mine.len() as f64;
                LevelOutcome {
                    level: l,
                    name: mc.level[l].name.clone(),
                    controller: mine[0].controller.clone(),
                    noise: mc.level[l].clone(),
                    runs: mine.len(),
                    success_pct: 100.0 * up.len() as f64 / n,
                    on_target_pct: 100.0 * on as f64 / n,
                    h_err_pct: Stat::of(&up.iter().map(|r| r.h_err_pct).collect::<Vec<_>>()),
                    xdot_err_pct: Stat::of(&up.iter().map(|r| r.xdot_err_pct).collect::<Vec<_>>()),
                }
            })
            .collect()
    }
}

/// A run: its level, controller (and x-MP-II variant) and index.
type McJob = (usize, (ControllerName, XMpIiVariant), usize);

/// One Monte Carlo run as a chunk row (and a failed run's message).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct RunRow {
    controller: String,
    fell: bool,
    h_err_pct: f64,
    xdot_err_pct: f64,
    error: Option<String>,
}

#[cfg(test)]
mod tests {
    use super::super::{ControllerName, Scenario};

    fn noise(runs: &str) -> super::MonopodScenario {
        let text = include_str!("../../../../scenarios/paper1-noise.toml").replace("runs = 40", runs);
        let Scenario::Monopod(s) = Scenario::parse(&text).unwrap() else { panic!("monopod") };
        s
    }

    /// The same seed gives the same levels on 1 and 2 threads; the noiseless level is the plain
    /// Fig. 10 run (zero spread, its errors); every level reports each variant.
    #[test]
    fn monte_carlo_is_reproducible_and_its_noiseless_level_is_the_plain_run() {
        let s = noise("runs = 3");
        let pool = |n| rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
        let one = pool(1).install(|| s.run_monte_carlo(&|| {}).unwrap());
        let two = pool(2).install(|| s.run_monte_carlo(&|| {}).unwrap());
        assert_eq!(format!("{one:?}"), format!("{two:?}"));
        assert_eq!(one.len(), 4 * 2);
        let mut plain = s.clone();
        (plain.monte_carlo, plain.kind) = (None, "monopod".into());
        let (h, v) = super::steady_errors(&plain.run(ControllerName::XMpIi).unwrap());
        let quiet = &one[0];
        assert_eq!((quiet.controller.as_str(), quiet.success_pct, quiet.runs), ("x-mp-ii", 100.0, 3));
        assert!((quiet.h_err_pct.mean - h).abs() < 1e-12 && (quiet.xdot_err_pct.mean - v).abs() < 1e-12);
        assert!(quiet.h_err_pct.std == 0.0 && quiet.xdot_err_pct.std == 0.0);
        assert_eq!(one[1].controller, "x-mp-ii-as-printed");
        // Noise spreads the outcomes.
        assert!(one[2].xdot_err_pct.std > 0.0);
    }

    /// A body mass off by 2 % (log-normal) from the one the controller believes: x-MP-II senses
    /// energies with its own model (the runner's are restated), and stays within 1 % / 2 % in
    /// every run, its speed spread below 1 % (with the simulated robot's energies handed over
    /// unrestated it was 12.7 %).
    /// A level's fields are SensorNoise's and its own; any other is refused, naming it.
    #[test]
    fn a_level_refuses_fields_it_does_not_have() {
        let text = include_str!("../../../../scenarios/paper1-noise.toml");
        let bad = text.replacen("length_sd =", "lenght_sd =", 1);
        let err = crate::scenario::Scenario::parse(&bad).unwrap_err().to_string();
        assert!(err.contains("lenght_sd") && err.contains("monte_carlo.level"), "{err}");
        let s = noise("runs = 2");
        let l = &s.monte_carlo.as_ref().unwrap().level[1];
        assert!(l.sensor.length_sd > 0.0 && l.unknown.is_empty(), "{l:?}");
    }

    #[test]
    fn a_mass_error_alone_keeps_x_mp_ii_on_target() {
        let mut s = noise("runs = 6");
        let mc = s.monte_carlo.as_mut().unwrap();
        mc.variants = vec![super::XMpIiVariant::EnergyBalanced];
        mc.level = vec![super::NoiseLevel { name: "mass".into(), mass_sd: 0.02, ..Default::default() }];
        let out = s.run_monte_carlo(&|| {}).unwrap();
        assert_eq!(out[0].on_target_pct, 100.0, "{:?}", out[0]);
        assert!(out[0].xdot_err_pct.std > 0.0 && out[0].xdot_err_pct.std < 1.0, "{:?}", out[0]);
    }

    /// Monte Carlo runs stopped after one chunk and resumed, or run as two shards and merged,
    /// give the levels of one uninterrupted run.
    #[test]
    fn a_chunked_monte_carlo_resumes_and_merges_to_one_run() {
        use crate::study::{Executor, MemoryStore, Outcome, Shard};
        let s = noise("runs = 2");
        let json = |l: &[super::LevelOutcome]| serde_json::to_string(l).unwrap();
        let whole = json(&s.run_monte_carlo(&|| {}).unwrap());
        let store = MemoryStore::new();
        let first = Executor { chunk: 3, stop_after_chunks: Some(1), ..Default::default() };
        assert!(matches!(s.run_monte_carlo_in(&first, &store).unwrap(), Outcome::Partial { present: 1, .. }));
        let rest = Executor { chunk: 3, resume: true, ..Default::default() };
        let Outcome::Complete(levels) = s.run_monte_carlo_in(&rest, &store).unwrap() else { panic!("complete") };
        assert_eq!(json(&levels), whole);
        let shards = MemoryStore::new();
        for index in 0..2 {
            let shard = Some(Shard { index, count: 2 });
            let _ = s.run_monte_carlo_in(&Executor { chunk: 3, shard, resume: true, ..Default::default() }, &shards);
        }
        let merge = Executor { chunk: 3, resume: true, ..Default::default() };
        let Outcome::Complete(merged) = s.run_monte_carlo_in(&merge, &shards).unwrap() else { panic!("merged") };
        assert_eq!(json(&merged), whole);
    }
}

//! Scenario files (TOML): the SI-unit experiments of paper 1 as data, run by `hoplab run FILE`.
//! Schema in docs/scenarios.md. Every field is checked: unknown fields are refused with their line
//! and column, and out-of-range values name the field (`drop[2].ground.k_g = -1: ...`).

use crate::analysis::contact::drop::BallDrop;
use crate::analysis::contact::sliding_block::SlidingBlock;
use crate::analysis::contact::two_body_drop::TwoBodyDrop;
use crate::analysis::contact::vertical_hopper::VerticalHopper;
use crate::analysis::monopod::monopod_run::{GroundSegment, Monopod, MonopodRun, RunError, StrideRow};
use crate::analysis::monopod::simple_run::{SimpleRun, SimpleRunError};
use crate::controllers::mp_simple::MpSimple;
use crate::controllers::noisy::{Noisy, SensorNoise};
use crate::controllers::raibert::{Raibert, RaibertGains};
use crate::controllers::xmp2::{Variant, XMp2};
use crate::controllers::{Controller, SetPoint};
use crate::ground::compliant::GroundType;
use crate::ground::compliant::NormalContact;
use crate::ground::friction::Friction;
use crate::hybrid::{MethodKind, Settings};
use crate::models::detailed_monopod::DetailedMonopod;
use crate::models::simple_monopod::SimpleMonopod;
use crate::params::{positive, ParamError};
use crate::random::SplitMix64;
use crate::study::kinds::Kind;
use std::collections::BTreeMap;

mod impact;
mod locate;
mod monopod;
mod monopod_map;
pub mod monte_carlo;
pub mod paper2;
pub mod plan;
pub use impact::*;
pub use monopod::*;
pub use monopod_map::{MapAxis, MapCell, MapParam, MonopodMap};
pub use monte_carlo::{LevelOutcome, MonteCarlo, NoiseLevel, Stat};
pub use paper2::Paper2Scenario;

/// A scenario file; its `kind` field says which.
#[derive(Debug, Clone, PartialEq)]
pub enum Scenario {
    /// Paper 2's experiments (apex, fixed-point, stability-map, rough-sweep, deadbeat).
    Paper2(Paper2Scenario),
    /// The robustness studies (viability, basins, mfpt): the file's fields are the study's
    /// config (`study::robustness`), beside `kind` and an optional `title`.
    Robustness(RobustnessScenario),
    SimpleMonopod(SimpleScenario),
    Drops(DropsScenario),
    Hopper(HopperScenario),
    Slide(SlideScenario),
    Monopod(MonopodScenario),
}

/// A robustness study from a scenario file.
#[derive(Debug, Clone, PartialEq)]
pub enum RobustnessScenario {
    Viability(crate::study::robustness::ViabilityConfig),
    Basins(crate::study::robustness::BasinsConfig),
    Mfpt(crate::study::robustness::MfptConfig),
}

impl RobustnessScenario {
    /// The study's config straight from the file (its `kind` and `title` are fields of the
    /// config that the study ignores; unknown fields are refused, with their line).
    fn parse(kind: Kind, text: &str) -> Result<Self, ScenarioError> {
        Ok(match kind {
            Kind::Viability => RobustnessScenario::Viability(toml::from_str(text)?),
            Kind::Basins => RobustnessScenario::Basins(toml::from_str(text)?),
            _ => RobustnessScenario::Mfpt(toml::from_str(text)?),
        })
    }
    pub fn validate(&self) -> Result<(), ParamError> {
        match self {
            RobustnessScenario::Viability(c) => c.validate(),
            RobustnessScenario::Basins(c) => c.validate(),
            RobustnessScenario::Mfpt(c) => c.validate(),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Plot {
    ForceDepth,
    ForceTime,
}

fn default_plots() -> Vec<Plot> {
    vec![Plot::ForceDepth, Plot::ForceTime]
}

/// Integrator settings: rtol (atol = 1e-2 rtol, in metres and m/s) and the sampling interval of
/// the written time series.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Solver {
    /// The integration method: "dop853" (default) or "dopri5".
    #[serde(default)]
    pub method: MethodKind,
    #[serde(default = "default_rtol")]
    pub rtol: f64,
    /// Time-series sampling interval [s]. Drops, hoppers and slides sample every 1e-5 s unless
    /// told otherwise (their plots need it); a monopod run writes its series only when given.
    pub sample_dt: Option<f64>,
}

fn default_rtol() -> f64 {
    1e-10
}
/// The drops' and hoppers' sampling interval when the file gives none [s].
const DEFAULT_SAMPLE_DT: f64 = 1e-5;

impl Default for Solver {
    fn default() -> Self {
        Self { method: MethodKind::default(), rtol: default_rtol(), sample_dt: None }
    }
}

impl Solver {
    pub fn settings(&self) -> Settings {
        Settings { method: self.method, ..Settings::with_tolerance(self.rtol, 1e-2 * self.rtol) }
    }
    /// The sampling interval of a drop, hopper or slide: the file's, or 1e-5 s.
    pub fn impact_sample_dt(&self) -> f64 {
        self.sample_dt.unwrap_or(DEFAULT_SAMPLE_DT)
    }
    fn validate(&self) -> Result<(), ParamError> {
        positive("rtol", self.rtol)?;
        if self.rtol >= 1e-2 {
            return Err(ParamError::new("rtol", self.rtol, "must be a tolerance below 1e-2 (for example 1e-10)"));
        }
        if let Some(dt) = self.sample_dt {
            positive("sample_dt", dt)?;
        }
        Ok(())
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("{0}")]
    Toml(#[from] toml::de::Error),
    #[error("{at}{}: {}", err.value.map(|v| format!(" = {}", crate::params::show(v))).unwrap_or_default(), err.why)]
    Invalid { at: String, err: ParamError },
    #[error("{at}: {why}")]
    Structure { at: String, why: String },
    /// A monopod run failed (a parameter the run checks, or a numerical failure).
    #[error("{at}: {source}")]
    Run { at: &'static str, source: RunError },
    #[error("{at}: {source}")]
    SimpleRun { at: &'static str, source: SimpleRunError },
    /// A checked field's error with the line of the file it comes from (`None`: the field or
    /// its table is not in the file).
    #[error("{}: {source}", line.map(|l| format!("line {l}")).unwrap_or_else(|| "not in the file".into()))]
    At { line: Option<usize>, source: Box<ScenarioError> },
    /// The executor could not run the batch (its thread pool).
    #[error(transparent)]
    Study(#[from] crate::study::StudyError),
}

impl ScenarioError {
    /// The field path the error names, if any.
    fn path(&self) -> Option<&str> {
        match self {
            ScenarioError::Invalid { at, .. } | ScenarioError::Structure { at, .. } => Some(at),
            ScenarioError::Run { at, .. } | ScenarioError::SimpleRun { at, .. } => Some(at),
            ScenarioError::Toml(_) | ScenarioError::At { .. } | ScenarioError::Study(_) => None,
        }
    }

    /// The error with the line of `text` its field is on (TOML errors carry theirs already).
    fn located(self, text: &str) -> Self {
        match self.path() {
            Some(p) => ScenarioError::At { line: locate::line_of(text, p), source: Box::new(self) },
            None => self,
        }
    }
}

fn at(prefix: &str, e: ParamError) -> ScenarioError {
    ScenarioError::Invalid { at: format!("{prefix}.{}", e.field), err: e }
}

impl Scenario {
    /// The scenario's kind (`study::kinds`).
    pub fn kind(&self) -> Kind {
        match self {
            Scenario::Paper2(Paper2Scenario::Apex(_)) => Kind::Apex,
            Scenario::Paper2(Paper2Scenario::FixedPoint(_)) => Kind::FixedPoint,
            Scenario::Paper2(Paper2Scenario::StabilityMap(_)) => Kind::StabilityMap,
            Scenario::Paper2(Paper2Scenario::RoughSweep(_)) => Kind::RoughSweep,
            Scenario::Paper2(Paper2Scenario::Deadbeat(_)) => Kind::Deadbeat,
            Scenario::SimpleMonopod(_) => Kind::SimpleMonopod,
            Scenario::Monopod(s) if s.map.is_some() => Kind::SetpointMap,
            Scenario::Monopod(s) if s.monte_carlo.is_some() => Kind::MonteCarlo,
            Scenario::Monopod(_) => Kind::Monopod,
            Scenario::Drops(_) => Kind::Drops,
            Scenario::Hopper(_) => Kind::Hopper,
            Scenario::Slide(_) => Kind::Slide,
            Scenario::Robustness(RobustnessScenario::Viability(_)) => Kind::Viability,
            Scenario::Robustness(RobustnessScenario::Basins(_)) => Kind::Basins,
            Scenario::Robustness(RobustnessScenario::Mfpt(_)) => Kind::Mfpt,
        }
    }

    /// Parses and validates a scenario (TOML errors carry their line and column).
    pub fn parse(text: &str) -> Result<Self, ScenarioError> {
        #[derive(serde::Deserialize)]
        struct Header {
            kind: Option<String>,
        }
        let header: Header = toml::from_str(text).or_else(|e| {
            // A file that fails before its kind is known still reports the TOML error.
            let table: Result<toml::Table, _> = toml::from_str(text);
            table.map(|t| Header { kind: t.get("kind").and_then(|k| k.as_str()).map(String::from) }).map_err(|_| e)
        })?;
        let kind: Kind = match header.kind.as_deref() {
            Some(k) => k
                .parse()
                .map_err(|e: ParamError| ScenarioError::Structure { at: "kind".into(), why: e.why }.located(text))?,
            None => {
                let why = format!("missing: give kind = one of {} at the top of the file", Kind::names());
                return Err(ScenarioError::Structure { at: "kind".into(), why }.located(text));
            }
        };
        let s = match kind {
            Kind::Drops => Scenario::Drops(toml::from_str(text)?),
            Kind::Hopper => Scenario::Hopper(toml::from_str(text)?),
            Kind::Slide => Scenario::Slide(toml::from_str(text)?),
            Kind::Monopod | Kind::SetpointMap | Kind::MonteCarlo => Scenario::Monopod(toml::from_str(text)?),
            Kind::SimpleMonopod => Scenario::SimpleMonopod(toml::from_str(text)?),
            Kind::Apex => Scenario::Paper2(Paper2Scenario::Apex(toml::from_str(text)?)),
            Kind::FixedPoint => Scenario::Paper2(Paper2Scenario::FixedPoint(toml::from_str(text)?)),
            Kind::StabilityMap => Scenario::Paper2(Paper2Scenario::StabilityMap(toml::from_str(text)?)),
            Kind::RoughSweep => Scenario::Paper2(Paper2Scenario::RoughSweep(toml::from_str(text)?)),
            Kind::Deadbeat => Scenario::Paper2(Paper2Scenario::Deadbeat(toml::from_str(text)?)),
            Kind::Viability | Kind::Basins | Kind::Mfpt => Scenario::Robustness(RobustnessScenario::parse(kind, text)?),
        };
        s.validate().map_err(|e| e.located(text))?;
        s.plan().map_err(|e| e.located(text))?;
        Ok(s)
    }

    /// The scenario's plan (`study::Study`): its units and the bound on its work, memory and
    /// samples; a scenario past the limits of `study::plan` is refused, naming the field.
    pub fn plan(&self) -> Result<crate::study::plan::Plan, ScenarioError> {
        use crate::study::Study;
        let p2 = |e: ParamError| at("scenario", e);
        match self {
            Scenario::Paper2(Paper2Scenario::Apex(c)) => c.plan().map_err(p2),
            Scenario::Paper2(Paper2Scenario::FixedPoint(c)) => c.plan().map_err(p2),
            Scenario::Paper2(Paper2Scenario::StabilityMap(c)) => c.plan().map_err(p2),
            Scenario::Paper2(Paper2Scenario::RoughSweep(c)) => c.plan().map_err(p2),
            Scenario::Paper2(Paper2Scenario::Deadbeat(c)) => c.plan().map_err(p2),
            Scenario::Robustness(RobustnessScenario::Viability(c)) => c.plan().map_err(p2),
            Scenario::Robustness(RobustnessScenario::Basins(c)) => c.plan().map_err(p2),
            Scenario::Robustness(RobustnessScenario::Mfpt(c)) => c.plan().map_err(p2),
            Scenario::Drops(s) => s.plan(),
            Scenario::Hopper(s) => s.plan(),
            Scenario::Slide(s) => s.plan(),
            Scenario::Monopod(s) => s.plan(),
            Scenario::SimpleMonopod(s) => s.plan(),
        }
    }

    pub fn validate(&self) -> Result<(), ScenarioError> {
        let solver =
            match self {
                Scenario::Paper2(p) => return p.validate().map_err(|e| at("scenario", e)),
                Scenario::Robustness(r) => return r.validate().map_err(|e| at("scenario", e)),
                Scenario::Drops(d) => {
                    if d.drop.is_empty() {
                        return Err(ScenarioError::Structure {
                            at: "drop".into(),
                            why: "give at least one [[drop]]".into(),
                        });
                    }
                    for (i, x) in d.drop.iter().enumerate() {
                        x.build(i)?;
                    }
                    if let Some(f) = d.footprint {
                        crate::params::non_negative("footprint", f).map_err(|e| at("scenario", e))?;
                    }
                    &d.solver
                }
                Scenario::Hopper(h) => {
                    if h.hopper.is_empty() {
                        return Err(ScenarioError::Structure {
                            at: "hopper".into(),
                            why: "give at least one [[hopper]]".into(),
                        });
                    }
                    for (i, x) in h.hopper.iter().enumerate() {
                        x.build(i)?;
                    }
                    &h.solver
                }
                Scenario::Slide(b) => {
                    b.block()?;
                    &b.solver
                }
                Scenario::Monopod(m) => {
                    m.validate()?;
                    match (m.kind.parse::<Kind>().ok(), &m.map, &m.monte_carlo) {
                        (Some(Kind::SetpointMap), _, None) => m.validate_map()?,
                        (Some(Kind::MonteCarlo), None, _) => m.validate_monte_carlo()?,
                        (_, Some(_), _) => return Err(ScenarioError::Structure {
                            at: "map".into(),
                            why:
                                "a [map] table needs kind = \"setpoint-map\" (kind = \"monopod\" runs the course once)"
                                    .into(),
                        }),
                        (_, _, Some(_)) => {
                            return Err(ScenarioError::Structure {
                                at: "monte_carlo".into(),
                                why: "a [monte_carlo] table needs kind = \"monte-carlo\"".into(),
                            })
                        }
                        _ => {}
                    }
                    &m.solver
                }
                Scenario::SimpleMonopod(m) => {
                    m.validate()?;
                    &m.solver
                }
            };
        solver.validate().map_err(|e| at("solver", e))
    }

    pub fn title(&self) -> &str {
        match self {
            Scenario::Paper2(p) => p.title(),
            Scenario::Robustness(_) => self.kind().name(),
            Scenario::Drops(d) => &d.title,
            Scenario::Hopper(h) => &h.title,
            Scenario::Slide(b) => &b.title,
            Scenario::Monopod(m) => &m.title,
            Scenario::SimpleMonopod(m) => &m.title,
        }
    }
}

#[cfg(test)]
mod tests;

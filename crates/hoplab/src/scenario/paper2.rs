//! Paper 2's experiments as data: the SLIP-family kinds of a scenario file, each with the fields
//! of the CLI command of the same name (`hoplab apex`, `fixed-point`, `stability-map`,
//! `rough-sweep`, `deadbeat`), the same defaults, validated by the same checks
//! (`crate::experiment`), unknown fields refused. `hoplab run` runs them through those commands,
//! so that a scenario and its command give the same numbers.

use crate::experiment;
use crate::models::ModelKind;
use crate::params::{finite, ParamError};

fn k36() -> f64 {
    experiment::DEFAULT_K
}
fn rtol12() -> f64 {
    experiment::DEFAULT_RTOL
}
fn rtol10() -> f64 {
    1e-10
}
fn c096() -> f64 {
    0.96
}
fn one() -> usize {
    1
}
fn step() -> f64 {
    1e-5
}
fn grid100() -> String {
    "100x100".into()
}
fn steps1000() -> usize {
    1000
}
fn z_max() -> f64 {
    2.0
}
fn z_min() -> f64 {
    1.0
}
fn vy_max() -> f64 {
    3.2
}
fn sweep_models() -> Vec<ModelKind> {
    vec![ModelKind::Slip, ModelKind::TdSlip, ModelKind::MdSlip]
}
fn flat() -> Terrain {
    Terrain::Name("flat".into())
}

/// A terrain: paper 2's 1-7, "flat", or a profile file (.json or .csv), as `--terrain`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(untagged)]
pub enum Terrain {
    Paper(usize),
    Name(String),
}

impl Terrain {
    /// The `--terrain` argument.
    pub fn arg(&self) -> String {
        match self {
            Terrain::Paper(i) => i.to_string(),
            Terrain::Name(s) => s.clone(),
        }
    }
}

/// `kind = "apex"`: the apex map applied `strides` times (`hoplab apex`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ApexScenario {
    pub kind: String,
    pub title: String,
    #[serde(default)]
    pub description: String,
    pub model: ModelKind,
    #[serde(default = "k36")]
    pub k: f64,
    pub c: Option<f64>,
    #[serde(default = "rtol12")]
    pub rtol: f64,
    pub z: f64,
    pub vy: f64,
    pub theta: f64,
    #[serde(default)]
    pub alpha: f64,
    #[serde(default)]
    pub c0: f64,
    #[serde(default)]
    pub c1: f64,
    #[serde(default = "one")]
    pub strides: usize,
    #[serde(default = "flat")]
    pub terrain: Terrain,
}

/// `kind = "fixed-point"`: the periodic gaits through an apex (`hoplab fixed-point`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixedPointScenario {
    pub kind: String,
    pub title: String,
    #[serde(default)]
    pub description: String,
    pub model: ModelKind,
    #[serde(default = "k36")]
    pub k: f64,
    pub c: Option<f64>,
    #[serde(default = "rtol12")]
    pub rtol: f64,
    pub z: f64,
    pub vy: f64,
    /// MD-SLIP only: the touchdown angle, with C0 and C1 solved.
    pub theta: Option<f64>,
    #[serde(default = "step")]
    pub step: f64,
    #[serde(default)]
    pub central: bool,
}

/// `kind = "stability-map"`: gaits and stability over an apex grid (`hoplab stability-map`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StabilityMapScenario {
    pub kind: String,
    pub title: String,
    #[serde(default)]
    pub description: String,
    pub model: ModelKind,
    pub versus: Option<ModelKind>,
    #[serde(default = "k36")]
    pub k: f64,
    pub c: Option<f64>,
    #[serde(default = "rtol12")]
    pub rtol: f64,
    #[serde(default = "grid100")]
    pub grid: String,
    #[serde(default = "z_min")]
    pub z_min: f64,
    #[serde(default = "z_max")]
    pub z_max: f64,
    #[serde(default)]
    pub vy_min: f64,
    #[serde(default = "vy_max")]
    pub vy_max: f64,
}

/// `kind = "rough-sweep"` (Tables 4-6) and `kind = "deadbeat"` (Table 7): the sweeps' fields.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepScenario {
    pub kind: String,
    pub title: String,
    #[serde(default)]
    pub description: String,
    #[serde(default = "sweep_models")]
    pub models: Vec<ModelKind>,
    /// Terrain ids, as `--terrains` ("1-7", "2,3"); the command's default when absent.
    pub terrains: Option<String>,
    #[serde(default = "grid100")]
    pub grid: String,
    #[serde(default = "steps1000")]
    pub steps: usize,
    #[serde(default = "k36")]
    pub k: f64,
    #[serde(default = "c096")]
    pub c: f64,
    #[serde(default = "rtol10")]
    pub rtol: f64,
    /// Rough sweep only: strides on flat ground after the terrain (the command's default: steps).
    pub flat_steps: Option<usize>,
    /// Rough sweep only: the apex perturbation of the robust verdict (`--perturb`, default 1e-6).
    pub perturb: Option<f64>,
    /// Terrains drawn per paper terrain (`--ensemble`, default 0: none).
    pub ensemble: Option<usize>,
    /// The ensemble's seed (`--seed`, default 1).
    pub seed: Option<u64>,
    /// Deadbeat only: `"initial"` (default) or `"Z,VY"` (`--desired`).
    pub desired: Option<String>,
}

/// The SLIP-family scenario kinds.
#[derive(Debug, Clone, PartialEq)]
pub enum Paper2Scenario {
    Apex(ApexScenario),
    FixedPoint(FixedPointScenario),
    StabilityMap(StabilityMapScenario),
    RoughSweep(SweepScenario),
    Deadbeat(SweepScenario),
}

/// The deadbeat sweep's desired apex: `"initial"`, or `"Z,VY"` with both positive and finite.
pub fn desired(text: &str) -> Result<Option<(f64, f64)>, ParamError> {
    if text == "initial" {
        return Ok(None);
    }
    let bad = || {
        ParamError::choice(
            "desired",
            format!("{text:?}: give \"initial\" or \"Z,VY\" with both positive and finite, for example \"1.5,3.2\""),
        )
    };
    let (z, vy) = text.split_once(',').ok_or_else(bad)?;
    let (z, vy): (f64, f64) = (z.trim().parse().map_err(|_| bad())?, vy.trim().parse().map_err(|_| bad())?);
    if !(z > 0.0 && vy > 0.0 && z.is_finite() && vy.is_finite()) {
        return Err(bad());
    }
    Ok(Some((z, vy)))
}

/// `"NZxNVY"` as the CLI's `--grid`: at least one cell.
pub fn grid(text: &str) -> Result<(usize, usize), ParamError> {
    let bad = || {
        ParamError::choice("grid", format!("{text:?}: write it as NZxNVY with whole numbers >= 1, for example 100x100"))
    };
    let (a, b) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let (nz, nvy) = (a.trim().parse::<usize>().map_err(|_| bad())?, b.trim().parse::<usize>().map_err(|_| bad())?);
    if nz == 0 || nvy == 0 {
        return Err(bad());
    }
    Ok((nz, nvy))
}

impl Paper2Scenario {
    pub fn title(&self) -> &str {
        match self {
            Paper2Scenario::Apex(s) => &s.title,
            Paper2Scenario::FixedPoint(s) => &s.title,
            Paper2Scenario::StabilityMap(s) => &s.title,
            Paper2Scenario::RoughSweep(s) | Paper2Scenario::Deadbeat(s) => &s.title,
        }
    }

    /// The same checks as the commands, naming the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        match self {
            Paper2Scenario::Apex(s) => {
                experiment::model(s.model, s.k, s.c)?;
                experiment::settings(s.rtol)?;
                experiment::control(s.model, s.theta, s.alpha, s.c0, s.c1)?;
                crate::analysis::Apex::new(s.z, s.vy)?;
                if s.strides == 0 {
                    return Err(ParamError::new("strides", 0.0, "give at least one stride"));
                }
            }
            Paper2Scenario::FixedPoint(s) => {
                experiment::model(s.model, s.k, s.c)?;
                experiment::settings(s.rtol)?;
                finite("z", s.z)?;
                finite("vy", s.vy)?;
            }
            Paper2Scenario::StabilityMap(s) => {
                experiment::model(s.model, s.k, s.c)?;
                experiment::settings(s.rtol)?;
                let (nz, nvy) = grid(&s.grid)?;
                crate::analysis::stability_map::Grid {
                    z_min: s.z_min,
                    z_max: s.z_max,
                    nz,
                    vy_min: s.vy_min,
                    vy_max: s.vy_max,
                    nvy,
                }
                .validate()?;
            }
            Paper2Scenario::RoughSweep(s) | Paper2Scenario::Deadbeat(s) => {
                if s.models.is_empty() {
                    return Err(ParamError::choice("models", "give at least one model"));
                }
                crate::models::Leg::new(s.k, s.c)?;
                experiment::settings(s.rtol)?;
                grid(&s.grid)?;
                if let Some(t) = &s.terrains {
                    experiment::terrains(t)?;
                }
                if s.steps == 0 {
                    return Err(ParamError::new("steps", 0.0, "give at least one stride"));
                }
                let rough = matches!(self, Paper2Scenario::RoughSweep(_));
                for (field, given, here) in [
                    ("flat_steps", s.flat_steps.is_some(), rough),
                    ("perturb", s.perturb.is_some(), rough),
                    ("desired", s.desired.is_some(), !rough),
                ] {
                    if given && !here {
                        let kind = if rough { "rough-sweep" } else { "deadbeat" };
                        return Err(ParamError::choice(field, format!("not a field of kind = \"{kind}\": remove it")));
                    }
                }
                if let Some(e) = s.perturb {
                    if !(e.is_finite() && (0.0..=1e-2).contains(&e)) {
                        return Err(ParamError::new(
                            "perturb",
                            e,
                            "give a perturbation in [0, 1e-2] (default 1e-6; 0 runs none)",
                        ));
                    }
                }
                if let Some(d) = &s.desired {
                    desired(d)?;
                }
            }
        }
        Ok(())
    }
}

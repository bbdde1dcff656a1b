//! Scenario files (TOML): the SI-unit experiments of paper 1 as data, run by `hoplab run FILE`.
//! Schema in docs/scenarios.md. Every field is checked: unknown fields are refused with their line
//! and column, and out-of-range values name the field (`drop[2].ground.k_g = -1: ...`).

use crate::analysis::drop::BallDrop;
use crate::analysis::sliding_block::SlidingBlock;
use crate::analysis::two_body_drop::TwoBodyDrop;
use crate::analysis::vertical_hopper::VerticalHopper;
use crate::ground::compliant::NormalContact;
use crate::ground::friction::Friction;
use crate::hybrid::Settings;
use crate::params::{positive, ParamError};
use std::collections::BTreeMap;

/// A scenario file; its `kind` field says which.
#[derive(Debug, Clone, PartialEq)]
pub enum Scenario {
    Drops(DropsScenario),
    Hopper(HopperScenario),
    Slide(SlideScenario),
}

/// `kind = "slide"`: a block on a plane with static-plus-Coulomb friction (eq. 23), its stick and
/// slip phases located as events.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlideScenario {
    pub kind: String,
    pub title: String,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub solver: Solver,
    /// [kg]
    pub mass: f64,
    #[serde(default = "default_gravity")]
    pub gravity: f64,
    /// Plane inclination [rad].
    #[serde(default)]
    pub incline: f64,
    pub friction: Friction,
    /// Push along the plane: amplitude [N] * sin(omega [rad/s] t).
    #[serde(default)]
    pub push_amplitude: f64,
    #[serde(default)]
    pub push_omega: f64,
    /// Initial velocity up the plane [m/s].
    #[serde(default)]
    pub v0: f64,
    /// Simulated time [s].
    pub duration: f64,
}

impl SlideScenario {
    pub fn block(&self) -> Result<SlidingBlock, ScenarioError> {
        let b = SlidingBlock {
            mass: self.mass,
            gravity: self.gravity,
            incline: self.incline,
            friction: self.friction,
            push_amplitude: self.push_amplitude,
            push_omega: self.push_omega,
            v0: self.v0,
        };
        b.validate().map_err(|e| at("slide", e))?;
        positive("duration", self.duration).map_err(|e| at("slide", e))?;
        Ok(b)
    }
}

/// `kind = "drops"`: bodies dropped on compliant ground (paper 1, Figs. 4-7).
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DropsScenario {
    pub kind: String,
    pub title: String,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub solver: Solver,
    /// Plots to write: "force-depth" (Figs. 4, 6) and/or "force-time" (Fig. 7).
    #[serde(default = "default_plots")]
    pub plots: Vec<Plot>,
    /// Ground memory: with a footprint radius [m], the drops strike one shared ground in file
    /// order, and a drop within `footprint` of a struck spot continues that spot's history
    /// (permanent depth, impact count). Without it every drop strikes fresh ground.
    pub footprint: Option<f64>,
    pub drop: Vec<DropSpec>,
}

/// `kind = "hopper"`: vertical hopping runs on compliant ground.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HopperScenario {
    pub kind: String,
    pub title: String,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub solver: Solver,
    pub hopper: Vec<HopperSpec>,
}

/// The scenario kinds.
pub const KINDS: [&str; 3] = ["drops", "hopper", "slide"];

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
    #[serde(default = "default_rtol")]
    pub rtol: f64,
    #[serde(default = "default_sample_dt")]
    pub sample_dt: f64,
}

fn default_rtol() -> f64 {
    1e-10
}
fn default_sample_dt() -> f64 {
    1e-5
}

impl Default for Solver {
    fn default() -> Self {
        Self { rtol: default_rtol(), sample_dt: default_sample_dt() }
    }
}

impl Solver {
    pub fn settings(&self) -> Settings {
        Settings::with_tolerance(self.rtol, 1e-2 * self.rtol)
    }
    fn validate(&self) -> Result<(), ParamError> {
        positive("rtol", self.rtol)?;
        if self.rtol >= 1e-2 {
            return Err(ParamError::new("rtol", self.rtol, "must be a tolerance below 1e-2 (for example 1e-10)"));
        }
        positive("sample_dt", self.sample_dt)?;
        Ok(())
    }
}

/// The dropped body: a ball, or the two-body system of Fig. 5.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallSpec {
    /// [kg]
    pub mass: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TwoBodySpec {
    /// Upper and lower (foot) masses [kg].
    pub upper: f64,
    pub lower: f64,
    /// Leg spring [N/m], rest length [m], damping [N s/m].
    pub k: f64,
    pub length: f64,
    pub damping: f64,
}

#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DropSpec {
    pub label: String,
    /// Where along the ground the body lands [m] (with a `footprint`: ground memory).
    #[serde(default)]
    pub x: f64,
    /// Release height of the (lowest) body above the ground, from rest [m].
    pub height: f64,
    #[serde(default = "default_gravity")]
    pub gravity: f64,
    pub ball: Option<BallSpec>,
    pub two_body: Option<TwoBodySpec>,
    pub ground: NormalContact,
    /// The paper's numbers for this drop, by outcome field (printed beside ours).
    #[serde(default)]
    pub paper: BTreeMap<String, f64>,
}

#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HopperSpec {
    pub label: String,
    pub height: f64,
    #[serde(default = "default_gravity")]
    pub gravity: f64,
    pub two_body: TwoBodySpec,
    pub ground: NormalContact,
    /// Thrust [N] over `stroke` [m] of leg extension after each deepest compression.
    pub thrust: f64,
    pub stroke: f64,
    /// Simulated time [s].
    pub duration: f64,
}

fn default_gravity() -> f64 {
    9.81
}

/// A drop ready to run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drop {
    Ball(BallDrop),
    TwoBody(TwoBodyDrop),
}

/// The outcome fields a drop's `paper` table may name.
pub const DROP_FIELDS: [&str; 7] =
    ["recompressions", "rebounds", "residual_depth", "max_depth", "max_force", "energy_lost", "impact_duration"];

#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("{0}")]
    Toml(#[from] toml::de::Error),
    #[error("{at}{}: {}", err.value.map(|v| format!(" = {v}")).unwrap_or_default(), err.why)]
    Invalid { at: String, err: ParamError },
    #[error("{at}: {why}")]
    Structure { at: String, why: String },
}

fn at(prefix: &str, e: ParamError) -> ScenarioError {
    ScenarioError::Invalid { at: format!("{prefix}.{}", e.field), err: e }
}

impl TwoBodySpec {
    fn drop(&self, height: f64, gravity: f64, ground: &NormalContact, what: &str) -> Result<TwoBodyDrop, ParamError> {
        let d = TwoBodyDrop {
            upper: self.upper,
            lower: self.lower,
            k: self.k,
            length: self.length,
            damping: self.damping,
            height,
            gravity,
            ground: ground.compliant(what)?,
        };
        d.validate()?;
        Ok(d)
    }
}

impl DropSpec {
    pub fn build(&self, index: usize) -> Result<Drop, ScenarioError> {
        let p = format!("drop[{index}]");
        for key in self.paper.keys() {
            if !DROP_FIELDS.contains(&key.as_str()) {
                return Err(ScenarioError::Structure {
                    at: format!("{p}.paper.{key}"),
                    why: format!("not an outcome field; use one of {}", DROP_FIELDS.join(", ")),
                });
            }
        }
        match (&self.ball, &self.two_body) {
            (Some(b), None) => {
                let d = BallDrop {
                    mass: b.mass,
                    height: self.height,
                    gravity: self.gravity,
                    ground: self.ground.compliant("a drop").map_err(|e| at(&p, e))?,
                };
                d.validate().map_err(|e| at(&p, e))?;
                Ok(Drop::Ball(d))
            }
            (None, Some(t)) => {
                Ok(Drop::TwoBody(t.drop(self.height, self.gravity, &self.ground, "a drop").map_err(|e| at(&p, e))?))
            }
            _ => Err(ScenarioError::Structure {
                at: p,
                why: "give exactly one of `ball = { mass = ... }` or `two_body = { upper, lower, k, length, damping }`"
                    .into(),
            }),
        }
    }
}

impl HopperSpec {
    pub fn build(&self, index: usize) -> Result<VerticalHopper, ScenarioError> {
        let p = format!("hopper[{index}]");
        let body = self.two_body.drop(self.height, self.gravity, &self.ground, "the hopper").map_err(|e| at(&p, e))?;
        let h = VerticalHopper { body, thrust: self.thrust, stroke: self.stroke, duration: self.duration };
        h.validate().map_err(|e| at(&p, e))?;
        Ok(h)
    }
}

impl Scenario {
    /// Parses and validates a scenario (TOML errors carry their line and column).
    pub fn parse(text: &str) -> Result<Self, ScenarioError> {
        #[derive(serde::Deserialize)]
        struct Kind {
            kind: Option<String>,
        }
        let kind: Kind = toml::from_str(text).or_else(|e| {
            // A file that fails before its kind is known still reports the TOML error.
            let table: Result<toml::Table, _> = toml::from_str(text);
            table.map(|t| Kind { kind: t.get("kind").and_then(|k| k.as_str()).map(String::from) }).map_err(|_| e)
        })?;
        let s = match kind.kind.as_deref() {
            Some("drops") => Scenario::Drops(toml::from_str(text)?),
            Some("hopper") => Scenario::Hopper(toml::from_str(text)?),
            Some("slide") => Scenario::Slide(toml::from_str(text)?),
            other => {
                return Err(ScenarioError::Structure {
                    at: "kind".into(),
                    why: format!("{other:?}: give kind = one of {}", KINDS.join(", ")),
                })
            }
        };
        s.validate()?;
        Ok(s)
    }

    pub fn validate(&self) -> Result<(), ScenarioError> {
        let solver = match self {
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
        };
        solver.validate().map_err(|e| at("solver", e))
    }

    pub fn title(&self) -> &str {
        match self {
            Scenario::Drops(d) => &d.title,
            Scenario::Hopper(h) => &h.title,
            Scenario::Slide(b) => &b.title,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FIG4: &str = include_str!("../../../scenarios/paper1-fig4.toml");

    #[test]
    fn the_committed_scenarios_parse() {
        for text in [
            FIG4,
            include_str!("../../../scenarios/paper1-fig5-6.toml"),
            include_str!("../../../scenarios/paper1-fig7.toml"),
            include_str!("../../../scenarios/hopper-10s.toml"),
            include_str!("../../../scenarios/ground-memory.toml"),
            include_str!("../../../scenarios/friction-block.toml"),
        ] {
            Scenario::parse(text).unwrap();
        }
    }

    #[test]
    fn malformed_scenarios_name_the_field() {
        let err = |t: &str| match Scenario::parse(t) {
            Ok(_) => panic!("accepted:\n{t}"),
            Err(e) => e.to_string(),
        };
        let e = err("kind = \"drops\"\ntitle = 3");
        assert!(e.contains("line"), "TOML errors carry their position: {e}");
        let e = err(&FIG4.replace("height = 0.5", "height = 0.5\nheigth = 1.0"));
        assert!(e.contains("heigth"), "{e}");
        let e = err(&FIG4.replacen("mass = 1.0", "mass = -1.0", 1));
        assert!(e.contains("drop[0].mass = -1"), "{e}");
        let e = err(&FIG4.replacen("model = \"viscoplastic\", k_g = 8e4", "model = \"viscoplastic\", k_g = 0.0", 1));
        assert!(e.contains("drop[0].kg = 0"), "{e}");
        let e = err(&FIG4.replacen("ball = { mass = 1.0 }", "", 1));
        assert!(e.contains("exactly one of"), "{e}");
        let e = err(&FIG4.replace("[solver]\nrtol = 1e-12", "[solver]\nrtol = 0.5"));
        assert!(e.contains("solver.rtol = 0.5"), "{e}");
    }

    #[test]
    fn friction_coefficients_are_checked() {
        let text = include_str!("../../../scenarios/friction-block.toml");
        let e = Scenario::parse(&text.replace("mu_c = 0.5", "mu_c = 0.8")).unwrap_err().to_string();
        assert!(e.contains("slide.mu_c = 0.8") && e.contains("must not exceed the static one"), "{e}");
    }
}

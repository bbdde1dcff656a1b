//! Paper 1's impact scenarios: drops on compliant ground (Figs. 4-7), the vertical hopper and the
//! block with stick-slip friction (eq. 23).

use super::*;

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
    /// The sampling interval of the written motion [s]: the file's, or 1e-3 s.
    pub fn sample_dt(&self) -> f64 {
        self.solver.sample_dt.unwrap_or(1e-3)
    }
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

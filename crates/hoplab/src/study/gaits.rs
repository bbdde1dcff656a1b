//! Paper 2's single-gait experiments as configs: `kind = "apex"` (the apex map applied N times,
//! `hoplab apex`, `hoplab trajectory`), `kind = "fixed-point"` (the periodic gaits through an
//! apex, `hoplab fixed-point`) and `kind = "stability-map"` (gaits and stability over an apex
//! grid, `hoplab stability-map`). Defaults are the commands'.

use super::grid::GridSize;
use super::plan::{self, Plan};
use crate::analysis::gaits::stability_map::Grid;
use crate::experiment;
use crate::ground::profiles::{Profile, Table};
use crate::hybrid::Settings;
use crate::models::apex_map::Apex;
use crate::models::apex_map::Target;
use crate::models::{Control, Model, ModelKind};
use crate::params::{finite, ParamError};
use serde::{Deserialize, Serialize};
use std::path::Path;

fn k36() -> f64 {
    experiment::DEFAULT_K
}
fn rtol12() -> f64 {
    experiment::DEFAULT_RTOL
}
fn one() -> usize {
    1
}
fn step() -> f64 {
    1e-5
}
fn z_min() -> f64 {
    1.0
}
fn z_max() -> f64 {
    2.0
}
fn vy_max() -> f64 {
    3.2
}

/// The ground under the foot: paper 2's terrain 1-7, `"flat"`, or a profile file: FILE.json
/// holding a `Profile` (`{"kind": "harmonics", ...}` or `{"kind": "table", ...}`), or FILE.csv with
/// columns y,height (linear interpolation, constant beyond its ends). Heights in leg rest lengths.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Terrain {
    Paper(usize),
    Name(String),
}

impl Default for Terrain {
    fn default() -> Self {
        Terrain::Name("flat".into())
    }
}

impl std::str::FromStr for Terrain {
    type Err = std::convert::Infallible;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let s = s.trim();
        Ok(s.parse::<usize>().map(Terrain::Paper).unwrap_or_else(|_| Terrain::Name(s.to_string())))
    }
}

impl std::fmt::Display for Terrain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Terrain::Paper(i) => write!(f, "{i}"),
            Terrain::Name(s) => f.write_str(s),
        }
    }
}

impl Terrain {
    /// The profile, read from its file when it names one.
    pub fn profile(&self) -> Result<Profile, ParamError> {
        let spec = match self {
            Terrain::Paper(i) => {
                return Profile::paper(*i).map_err(|e| ParamError::choice("terrain", format!("{i}: {}", e.why)))
            }
            Terrain::Name(s) if s == "flat" => return Ok(Profile::Flat),
            Terrain::Name(s) => s.as_str(),
        };
        let bad = |why: String| ParamError::choice("terrain", format!("{spec}: {why}"));
        let path = Path::new(spec);
        let text = std::fs::read_to_string(path).map_err(|e| bad(format!("not flat, 1-7 or a readable file ({e})")))?;
        let profile = match path.extension().and_then(|e| e.to_str()) {
            Some("json") => {
                serde_json::from_str::<Profile>(&text).map_err(|e| bad(format!("not a terrain profile: {e}")))?
            }
            Some("csv") => {
                let mut r = csv::Reader::from_reader(text.as_bytes());
                let (mut y, mut height) = (Vec::new(), Vec::new());
                for (i, rec) in r.deserialize::<(f64, f64)>().enumerate() {
                    let (a, b) =
                        rec.map_err(|e| bad(format!("row {}: {e} (expected a header, then y,height numbers)", i + 2)))?;
                    y.push(a);
                    height.push(b);
                }
                Profile::Table(Table { y, height, periodic: false })
            }
            _ => return Err(bad("give a .json profile or a .csv table of y,height".into())),
        };
        profile.validate().map_err(|e| bad(e.to_string()))?;
        Ok(profile)
    }
}

/// `kind = "apex"`: a model, its initial apex and control, on a terrain, for `strides` strides.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ApexConfig {
    /// A scenario file's `kind`, `title` and `description` (the study ignores them).
    #[serde(default, skip_serializing)]
    pub kind: Option<String>,
    #[serde(default, skip_serializing)]
    pub title: Option<String>,
    #[serde(default, skip_serializing)]
    pub description: Option<String>,
    pub model: ModelKind,
    #[serde(default = "k36")]
    pub k: f64,
    /// Leg damping; the model's default (0 for slip and active-slip, 0.96 otherwise) when absent.
    pub c: Option<f64>,
    #[serde(default = "rtol12")]
    pub rtol: f64,
    /// Initial apex height z_a above the ground and speed ydot_a.
    pub z: f64,
    pub vy: f64,
    /// Touchdown angle from the vertical [rad], in (-pi/2, pi/2).
    pub theta: f64,
    /// TD-SLIP's alpha (eq. 10); MD-SLIP's C0 and C1 (eqs. 13, 20).
    #[serde(default)]
    pub alpha: f64,
    #[serde(default)]
    pub c0: f64,
    #[serde(default)]
    pub c1: f64,
    #[serde(default = "one")]
    pub strides: usize,
    #[serde(default)]
    pub terrain: Terrain,
}

/// A validated run set-up.
#[derive(Debug, Clone)]
pub struct Setup {
    pub kind: ModelKind,
    pub model: Model,
    pub control: Control,
    pub apex: Apex,
    pub k: f64,
    pub c: f64,
    pub settings: Settings,
    pub terrain: Profile,
}

impl Setup {
    /// The run's title on its plot and page: model, k, c and the touchdown angle.
    pub fn title(&self) -> String {
        format!("{} k={} c={} theta_td={}", self.kind.name(), self.k, self.c, self.control.theta_td)
    }
}

/// The model, its damping and the integrator settings, validated.
pub fn leg(kind: ModelKind, k: f64, c: Option<f64>, rtol: f64) -> Result<(Model, f64, Settings), ParamError> {
    let (model, c) = experiment::model(kind, k, c)?;
    Ok((model, c, experiment::settings(rtol)?))
}

impl ApexConfig {
    pub fn setup(&self) -> Result<Setup, ParamError> {
        let (model, c, settings) = leg(self.model, self.k, self.c, self.rtol)?;
        let control = experiment::control(self.model, self.theta, self.alpha, self.c0, self.c1)?;
        let apex = Apex::new(self.z, self.vy)?;
        let reach = self.theta.cos();
        if self.z <= reach {
            return Err(ParamError::new(
                "z",
                self.z,
                format!("the apex is below the leg's reach (the foot touches the ground at z = cos(theta) = {reach:.6}); raise z above {reach:.6} or lean the leg more (theta)"),
            ));
        }
        let terrain = self.terrain.profile()?;
        Ok(Setup { kind: self.model, model, control, apex, k: self.k, c, settings, terrain })
    }
    pub fn validate(&self) -> Result<(), ParamError> {
        experiment::strides(self.strides, experiment::MAX_STRIDES)?;
        self.setup().map(|_| ())
    }
}

/// `kind = "fixed-point"`: the periodic gaits through an apex (z*, ydot*).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixedPointConfig {
    #[serde(default, skip_serializing)]
    pub kind: Option<String>,
    #[serde(default, skip_serializing)]
    pub title: Option<String>,
    #[serde(default, skip_serializing)]
    pub description: Option<String>,
    pub model: ModelKind,
    #[serde(default = "k36")]
    pub k: f64,
    pub c: Option<f64>,
    #[serde(default = "rtol12")]
    pub rtol: f64,
    pub z: f64,
    pub vy: f64,
    /// MD-SLIP only: the touchdown angle, with C0 and C1 solved (Sect. 4.2).
    pub theta: Option<f64>,
    /// The Jacobian by finite differences (eq. 39) instead of the exact one; its step and scheme.
    #[serde(default)]
    pub fd: bool,
    #[serde(default = "step")]
    pub step: f64,
    #[serde(default)]
    pub central: bool,
}

impl FixedPointConfig {
    pub fn validate(&self) -> Result<(), ParamError> {
        leg(self.model, self.k, self.c, self.rtol)?;
        finite("z", self.z)?;
        finite("vy", self.vy)?;
        if let Some(theta) = self.theta {
            if self.model != crate::models::ModelKind::MdSlip {
                return Err(ParamError::new(
                    "theta",
                    theta,
                    "is solved for, not given, except for md-slip (where it fixes the touchdown angle and C0, C1 are solved)",
                ));
            }
            crate::models::Control::slip(theta).validate()?;
        }
        if !(self.step.is_finite() && self.step > 0.0 && self.step < 0.1) {
            return Err(ParamError::new(
                "step",
                self.step,
                "the Jacobian step must be a small positive number (the paper uses 1e-5)",
            ));
        }
        Ok(())
    }
    pub fn target(&self) -> Target {
        Target { z: self.z, vy: self.vy }
    }
}

/// `kind = "stability-map"`: gaits and stability over an apex grid (Figs. 5-7).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StabilityMapConfig {
    #[serde(default, skip_serializing)]
    pub kind: Option<String>,
    #[serde(default, skip_serializing)]
    pub title: Option<String>,
    #[serde(default, skip_serializing)]
    pub description: Option<String>,
    pub model: ModelKind,
    /// A second model compared cell by cell (Fig. 6: slip vs md-slip; Fig. 7: td-slip vs md-slip).
    pub versus: Option<ModelKind>,
    #[serde(default = "k36")]
    pub k: f64,
    pub c: Option<f64>,
    #[serde(default = "rtol12")]
    pub rtol: f64,
    #[serde(default = "super::sweep::grid100")]
    pub grid: GridSize,
    #[serde(default = "z_min")]
    pub z_min: f64,
    #[serde(default = "z_max")]
    pub z_max: f64,
    #[serde(default)]
    pub vy_min: f64,
    #[serde(default = "vy_max")]
    pub vy_max: f64,
}

impl super::Study for ApexConfig {
    type Error = ParamError;
    fn plan(&self) -> Result<Plan, ParamError> {
        self.validate()?;
        Plan::units(1).work("strides", self.strides as f64, self.strides as f64, "the strides")
    }
}

impl super::Study for FixedPointConfig {
    type Error = ParamError;
    fn plan(&self) -> Result<Plan, ParamError> {
        self.validate()?;
        Ok(Plan { units: 1, work: plan::GAIT_SEARCH, ..Plan::default() })
    }
}

impl super::Study for StabilityMapConfig {
    type Error = ParamError;
    /// A gait search per cell and model.
    fn plan(&self) -> Result<Plan, ParamError> {
        leg(self.model, self.k, self.c, self.rtol)?;
        self.grid()?;
        let cells = self.grid.cells() as f64;
        let models = 1.0 + self.versus.is_some() as u8 as f64;
        Plan::units(self.grid.cells())
            .work("grid", cells, models * cells * plan::GAIT_SEARCH, "the gait searches")?
            .memory("grid", cells, models * cells * plan::ROW_BYTES, "the map's cells")
    }
}

impl StabilityMapConfig {
    pub fn grid(&self) -> Result<Grid, ParamError> {
        let g = Grid {
            z_min: self.z_min,
            z_max: self.z_max,
            nz: self.grid.nz,
            vy_min: self.vy_min,
            vy_max: self.vy_max,
            nvy: self.grid.nvy,
        };
        g.validate()?;
        Ok(g)
    }
    pub fn validate(&self) -> Result<(), ParamError> {
        super::Study::plan(self).map(|_| ())
    }
}

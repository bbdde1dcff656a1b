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

mod locate;
mod monopod_map;
pub mod monte_carlo;
pub mod paper2;
pub mod plan;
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

/// `kind = "simple-monopod"`: the Simple Model on rigid ground (paper 1, Sect. 2, Fig. 2) under
/// Raibert's controller and MP, at one set point.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimpleScenario {
    pub kind: String,
    pub title: String,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub solver: Solver,
    /// "raibert" and/or "mp".
    pub controllers: Vec<ControllerName>,
    pub strides: u32,
    #[serde(default)]
    pub robot: SimpleMonopod,
    pub initial: Initial,
    #[serde(default)]
    pub raibert: RaibertGains,
    pub h_des: f64,
    pub xdot_des: f64,
}

impl SimpleScenario {
    fn validate(&self) -> Result<(), ScenarioError> {
        self.robot.validate().map_err(|e| at("robot", e))?;
        if self.controllers.is_empty() || self.controllers.contains(&ControllerName::XMpIi) {
            return Err(ScenarioError::Structure {
                at: "controllers".into(),
                why: "the simple model runs \"raibert\" and/or \"mp\" (x-MP-II is the detailed model's)".into(),
            });
        }
        if self.strides == 0 {
            return Err(ScenarioError::Structure { at: "strides".into(), why: "must be at least 1".into() });
        }
        for (name, v) in [("h_des", self.h_des), ("h0", self.initial.h0)] {
            if !(v.is_finite() && v > self.robot.length) {
                return Err(ScenarioError::Invalid {
                    at: name.into(),
                    err: ParamError::new(
                        "h",
                        v,
                        format!("the apex must be above the leg length ({} m)", self.robot.length),
                    ),
                });
            }
        }
        positive("xdot_des", self.xdot_des).map_err(|e| at("scenario", e))?;
        crate::params::finite("xdot0", self.initial.xdot0).map_err(|e| at("initial", e))?;
        Ok(())
    }

    pub fn run(&self, controller: ControllerName) -> Result<SimpleRun, ScenarioError> {
        let set = SetPoint { h_des: self.h_des, xdot_des: self.xdot_des };
        let r = &self.robot;
        let (h0, v0) = (self.initial.h0, self.initial.xdot0);
        let mut c: Box<dyn Controller> = match controller {
            ControllerName::Raibert => Box::new(Raibert::new(self.raibert, r.length, r.body_mass, r.k, v0, set)),
            _ => Box::new(MpSimple::new(*r, v0, set)),
        };
        crate::analysis::monopod::simple_run::run(r, c.as_mut(), set, h0, v0, self.strides, &self.solver.settings())
            .map_err(|e| ScenarioError::SimpleRun { at: controller.as_str(), source: e })
    }
}

/// `kind = "monopod"`: the Detailed Model hopping over ground regions along x, each with its
/// ground and set point, under one or more controllers (paper 1, Sect. 5, Figs. 10-13).
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonopodScenario {
    pub kind: String,
    pub title: String,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub solver: Solver,
    /// Controllers to run, each over the whole course: "raibert", "mp", "x-mp-ii".
    pub controllers: Vec<ControllerName>,
    /// Strides per controller run.
    pub strides: u32,
    /// Ground memory footprint radius [m].
    #[serde(default = "default_footprint")]
    pub footprint: f64,
    /// Paper 1, Table 4 by default.
    #[serde(default)]
    pub robot: DetailedMonopod,
    pub initial: Initial,
    #[serde(default)]
    pub servo: Servo,
    #[serde(default)]
    pub raibert: RaibertGains,
    /// Which x-MP-II: hoplab's energy-balanced one (the default) or the paper's as printed.
    #[serde(default)]
    pub x_mp_ii: XMpIiOptions,
    /// The course: regions in order of x_start (the first from -infinity).
    pub region: Vec<RegionSpec>,
    /// `kind = "setpoint-map"` only: the axes and grounds of the map (scenario/monopod_map.rs).
    #[serde(default)]
    pub map: Option<MonopodMap>,
    /// `kind = "monte-carlo"` only: noise levels and runs (scenario/monte_carlo.rs).
    #[serde(default)]
    pub monte_carlo: Option<MonteCarlo>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerName {
    Raibert,
    Mp,
    XMpIi,
}

impl ControllerName {
    pub fn as_str(&self) -> &'static str {
        match self {
            ControllerName::Raibert => "raibert",
            ControllerName::Mp => "mp",
            ControllerName::XMpIi => "x-mp-ii",
        }
    }
}

/// `[x_mp_ii]`: the controller variant (controllers::xmp2::Variant, docs/paper-deviations.md).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct XMpIiOptions {
    #[serde(default)]
    pub variant: XMpIiVariant,
    /// Each of hoplab's departures from Table 2 (controllers::xmp2::Switches), on or off over the
    /// variant's; a run with any changed is named x-mp-ii-custom.
    pub eq41: Option<bool>,
    pub measured_leg_length: Option<bool>,
    pub full_energies: Option<bool>,
    pub ringing: Option<bool>,
    pub apex_to_apex: Option<bool>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum XMpIiVariant {
    /// hoplab's x-MP-II (eq. 41 solved, eqs. 43-44 in full, apex-to-apex energy balance).
    #[default]
    EnergyBalanced,
    /// Table 2 as printed: eq. 42, eqs. 45-47, with only the documented errata.
    AsPrinted,
}

/// The initial apex: body height [m] and forward speed [m/s].
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Initial {
    pub h0: f64,
    pub xdot0: f64,
}

/// The flight PD servo of eq. 5.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Servo {
    pub kp: f64,
    pub kd: f64,
}

impl Default for Servo {
    /// Paper 1, Sect. 2: k_p = 150, k_d = 2.4.
    fn default() -> Self {
        Self { kp: 150.0, kd: 2.4 }
    }
}

/// One region's verdict for one controller (the `--json` summary of `hoplab run`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RegionSummary {
    pub controller: &'static str,
    pub region: usize,
    pub ground: String,
    pub h_des: f64,
    pub xdot_des: f64,
    /// Whether the run got to this region (a fall ends it before the regions after).
    pub reached: bool,
    pub strides: usize,
    pub fell: bool,
    /// Means over the region's last five strides (NaN, written null, if it had none).
    pub h_mean: f64,
    pub xdot_mean: f64,
}

/// A region of the course.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionSpec {
    /// Where the region starts along x [m].
    pub x_start: f64,
    /// A Table 3 preset name ("soft", "moderate", "stiff") or { normal = ..., friction = ... }.
    pub ground: GroundSpec,
    /// The set point while the stance is in this region.
    pub h_des: f64,
    pub xdot_des: f64,
}

#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(untagged)]
pub enum GroundSpec {
    Preset(String),
    Custom(GroundType),
}

impl GroundSpec {
    /// A short name: the preset, or the custom ground's model with its stiffness and lambda law.
    pub fn label(&self) -> String {
        use crate::ground::compliant::NormalContact as N;
        use crate::ground::contact::Lambda;
        match self {
            GroundSpec::Preset(name) => name.clone(),
            GroundSpec::Custom(g) => match g.normal {
                N::Rigid {} => "rigid".into(),
                N::KelvinVoigt { k_g, .. } => format!("kelvin-voigt {k_g:e}"),
                N::HuntCrossley { k_g, .. } => format!("hunt-crossley {k_g:e}"),
                N::Viscoplastic { k_g, lambda: Lambda::Growth { a, .. }, .. } => format!("viscoplastic {k_g:e} a={a}"),
                N::Viscoplastic { k_g, lambda: Lambda::Fixed { restitution, .. }, .. } => {
                    format!("viscoplastic {k_g:e} lambda={restitution}")
                }
            },
        }
    }

    pub fn ground(&self) -> Result<GroundType, ParamError> {
        let g = match self {
            GroundSpec::Preset(name) => GroundType::preset(name)?,
            GroundSpec::Custom(g) => *g,
        };
        g.validate()?;
        Ok(g)
    }
}

fn default_footprint() -> f64 {
    0.01
}

impl MonopodScenario {
    /// The course as ground segments (validated).
    pub fn segments(&self) -> Result<Vec<GroundSegment>, ScenarioError> {
        let mut out = Vec::new();
        for (i, r) in self.region.iter().enumerate() {
            let p = format!("region[{i}]");
            crate::params::finite("x_start", r.x_start).map_err(|e| at(&p, e))?;
            if i > 0 && r.x_start <= self.region[i - 1].x_start {
                return Err(ScenarioError::Structure {
                    at: format!("{p}.x_start"),
                    why: format!("{}: regions must be in increasing x_start", r.x_start),
                });
            }
            let ground = r.ground.ground().map_err(|e| at(&p, e))?;
            if ground.normal.law().map_err(|e| at(&p, e))?.is_none() {
                return Err(ScenarioError::Structure {
                    at: format!("{p}.ground"),
                    why: "the detailed model needs compliant ground (rigid ground is the simple model's)".into(),
                });
            }
            positive("xdot_des", r.xdot_des).map_err(|e| at(&p, e))?;
            if !(r.h_des.is_finite() && r.h_des > self.robot.length) {
                return Err(ScenarioError::Invalid {
                    at: format!("{p}.h_des"),
                    err: ParamError::new(
                        "h_des",
                        r.h_des,
                        format!(
                            "the apex must be above the leg length ({} m): the foot would not clear the ground",
                            self.robot.length
                        ),
                    ),
                });
            }
            out.push(GroundSegment { x_start: if i == 0 { f64::NEG_INFINITY } else { r.x_start }, ground });
        }
        Ok(out)
    }

    /// Runs one controller over the course.
    pub fn run(&self, controller: ControllerName) -> Result<MonopodRun, ScenarioError> {
        self.run_sensing(controller, &self.robot, None)
    }

    /// Runs one controller over the course, the controller knowing the robot as `nominal` (the
    /// simulated one is `self.robot`) and sensing through `noise` if given.
    pub fn run_sensing(
        &self,
        controller: ControllerName,
        nominal: &DetailedMonopod,
        noise: Option<(SensorNoise, SplitMix64)>,
    ) -> Result<MonopodRun, ScenarioError> {
        let segments = self.segments()?;
        let m = Monopod {
            robot: self.robot,
            segments: &segments,
            kp: self.servo.kp,
            kd: self.servo.kd,
            footprint: self.footprint,
            sample_dt: self.solver.sample_dt.unwrap_or(0.0),
        };
        let set0 = self.set_point(m.segment_at(0.0));
        let (h0, v0) = (self.initial.h0, self.initial.xdot0);
        let r = nominal;
        let mut c: Box<dyn Controller> = match controller {
            ControllerName::Raibert => Box::new(Raibert::new(self.raibert, r.length, r.body_mass, r.k, v0, set0)),
            ControllerName::Mp => Box::new(XMp2::new(Variant::Mp, *r, v0, set0)),
            ControllerName::XMpIi => {
                let v = match self.x_mp_ii.variant {
                    XMpIiVariant::EnergyBalanced => Variant::XMp2,
                    XMpIiVariant::AsPrinted => Variant::XMp2AsPrinted,
                };
                let mut x = XMp2::new(v, *r, v0, set0);
                let o = &self.x_mp_ii;
                let sw = &mut x.switches;
                for (field, value) in [
                    (&mut sw.eq41, o.eq41),
                    (&mut sw.measured_leg_length, o.measured_leg_length),
                    (&mut sw.full_energies, o.full_energies),
                    (&mut sw.ringing, o.ringing),
                    (&mut sw.apex_to_apex, o.apex_to_apex),
                ] {
                    if let Some(v) = value {
                        *field = v;
                    }
                }
                Box::new(x)
            }
        };
        if let Some((noise, draw)) = noise {
            let (mass, true_mass, gravity, length) = (r.body_mass, self.robot.body_mass, r.gravity, r.length);
            c = Box::new(Noisy { inner: c, noise, draw, mass, true_mass, gravity, length });
        }
        let schedule = |seg: usize, _stride: u32| self.set_point(seg);
        m.run(c.as_mut(), &schedule, h0, v0, self.strides, &self.solver.settings())
            .map_err(|e| ScenarioError::Run { at: controller.as_str(), source: e })
    }

    /// Per region of the course: whether the run got there, strides whose stance was there,
    /// whether the run fell there (in the region of its last stride, or the first region when it
    /// fell before any), and the mean apex height and forward speed over its last five strides.
    pub fn regions(&self, run: &MonopodRun) -> Vec<RegionSummary> {
        let fell_in = run.fell_segment();
        (0..self.region.len())
            .map(|i| {
                let rows: Vec<&StrideRow> = run.strides.iter().filter(|s| s.segment == i).collect();
                let tail = &rows[rows.len().saturating_sub(5)..];
                let n = tail.len().max(1) as f64;
                let g = &self.region[i].ground;
                RegionSummary {
                    controller: run.controller,
                    region: i,
                    ground: g.label(),
                    h_des: self.region[i].h_des,
                    xdot_des: self.region[i].xdot_des,
                    reached: !rows.is_empty() || fell_in == Some(i) || i == 0,
                    strides: rows.len(),
                    fell: fell_in == Some(i),
                    h_mean: if tail.is_empty() {
                        f64::NAN
                    } else {
                        tail.iter().map(|s| s.apex_height).sum::<f64>() / n
                    },
                    xdot_mean: if tail.is_empty() {
                        f64::NAN
                    } else {
                        tail.iter().map(|s| s.forward_speed).sum::<f64>() / n
                    },
                }
            })
            .collect()
    }

    pub fn set_point(&self, segment: usize) -> SetPoint {
        let r = &self.region[segment.min(self.region.len() - 1)];
        SetPoint { h_des: r.h_des, xdot_des: r.xdot_des }
    }

    fn validate(&self) -> Result<(), ScenarioError> {
        self.robot.validate().map_err(|e| at("robot", e))?;
        if self.region.is_empty() {
            return Err(ScenarioError::Structure { at: "region".into(), why: "give at least one [[region]]".into() });
        }
        if self.controllers.is_empty() {
            return Err(ScenarioError::Structure {
                at: "controllers".into(),
                why: "name at least one controller".into(),
            });
        }
        if self.strides == 0 {
            return Err(ScenarioError::Structure { at: "strides".into(), why: "must be at least 1".into() });
        }
        self.segments()?;
        positive("kp", self.servo.kp).map_err(|e| at("servo", e))?;
        crate::params::non_negative("kd", self.servo.kd).map_err(|e| at("servo", e))?;
        crate::params::non_negative("footprint", self.footprint).map_err(|e| at("scenario", e))?;
        crate::params::finite("k_x", self.raibert.k_x).map_err(|e| at("raibert", e))?;
        crate::params::finite("stance_torque", self.raibert.stance_torque).map_err(|e| at("raibert", e))?;
        if !(self.initial.h0.is_finite() && self.initial.h0 > self.robot.length) {
            return Err(ScenarioError::Invalid {
                at: "initial.h0".into(),
                err: ParamError::new(
                    "h0",
                    self.initial.h0,
                    format!("the initial apex must be above the leg length ({} m)", self.robot.length),
                ),
            });
        }
        crate::params::finite("xdot0", self.initial.xdot0).map_err(|e| at("initial", e))?;
        Ok(())
    }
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
            include_str!("../../../scenarios/paper1-fig10.toml"),
            include_str!("../../../scenarios/paper1-fig12.toml"),
            include_str!("../../../scenarios/paper1-fig2.toml"),
        ] {
            Scenario::parse(text).unwrap();
        }
        // Every paper-2 scenario parses, whatever its kind.
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios");
        let mut n = 0;
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.file_name().unwrap().to_string_lossy().starts_with("paper2-") {
                let s = Scenario::parse(&std::fs::read_to_string(&path).unwrap());
                assert!(matches!(s, Ok(Scenario::Paper2(_))), "{}: {s:?}", path.display());
                n += 1;
            }
        }
        assert!(n >= 10, "{n} paper-2 scenarios");
    }

    /// Paper-2 kinds refuse unknown fields and bad values, naming the field.
    #[test]
    fn paper2_scenarios_name_the_field() {
        let base = include_str!("../../../scenarios/paper2-fig2.toml");
        let err = |t: &str| Scenario::parse(t).unwrap_err().to_string();
        assert!(err(&base.replace("theta = ", "theta_td = ")).contains("theta_td"));
        assert!(err(&base.replace("model = \"slip\"", "model = \"unicycle\"")).contains("unicycle"));
        assert!(err(&base.replace("z = 1.02", "z = 1.02\nk = -3")).contains("k = -3"));
        assert!(err(&base.replace("theta = 0.4349372362269446", "theta = 2.0")).contains("theta = 2"));
        let map = include_str!("../../../scenarios/paper2-fig5.toml");
        assert!(err(&map.replace("100x100", "100by100")).contains("grid"));
        let sweep = include_str!("../../../scenarios/paper2-tables4-6.toml");
        assert!(err(&sweep.replace("steps = 1000", "steps = 0")).contains("steps"));
        // The sweeps' own fields: each kind refuses the other's (its config has no such field,
        // so the TOML error names it with its line), and bad values name the field.
        let e = err(&sweep.replace("steps = 1000", "steps = 1000\ndesired = \"1.5,3.2\""));
        assert!(e.contains("unknown field `desired`") && e.contains("line"), "{e}");
        assert!(err(&sweep.replace("steps = 1000", "steps = 1000\nperturb = 0.5")).contains("perturb"));
        let table7 = include_str!("../../../scenarios/paper2-table7.toml");
        assert!(err(&table7.replace("steps = 1000", "steps = 1000\ndesired = \"1.5\"")).contains("desired"));
        assert!(err(&table7.replace("steps = 1000", "steps = 1000\nperturb = 1e-6")).contains("perturb"));
        let ok = table7.replace("steps = 1000", "steps = 1000\ndesired = \"1.5,3.2\"\nensemble = 2\nseed = 4");
        assert!(Scenario::parse(&ok).is_ok());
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
        assert!(e.starts_with("line 16: drop[0].mass = -1"), "the value's line: {e}");
        let e = err(&FIG4.replacen("model = \"viscoplastic\", k_g = 8e4", "model = \"viscoplastic\", k_g = 0.0", 1));
        assert!(e.contains("drop[0].kg = 0"), "{e}");
        let e = err(&FIG4.replacen("ball = { mass = 1.0 }", "", 1));
        assert!(e.contains("exactly one of"), "{e}");
        let e = err(&FIG4.replace("[solver]\nrtol = 1e-12", "[solver]\nrtol = 0.5"));
        assert!(e.starts_with("line 10: solver.rtol = 0.5"), "{e}");
    }

    /// A run that falls: the region where it fell says so, the regions after it are "not
    /// reached" (not fallen, no strides), and without `[solver] sample_dt` no series is sampled.
    #[test]
    fn a_fall_marks_its_region_and_leaves_the_rest_unreached() {
        let text = include_str!("../../../scenarios/paper1-fig10.toml")
            .replace("k_x = 0.05", "k_x = 0.15")
            .replace("stance_torque = -2.0", "stance_torque = -1.0")
            .replace("sample_dt = 1e-3\n", "");
        let Scenario::Monopod(s) = Scenario::parse(&text).unwrap() else { panic!("monopod") };
        let run = s.run(ControllerName::Raibert).unwrap();
        assert!(run.fell.is_some() && run.samples.is_empty());
        let r = s.regions(&run);
        assert!(r[0].reached && !r[0].fell && r[0].strides > 0);
        assert!(r[1].reached && r[1].fell, "{:?}", r[1]);
        assert!(!r[2].reached && !r[2].fell && r[2].strides == 0, "{:?}", r[2]);
    }

    /// `[solver] method` chooses the integrator: Fig. 2's MP run under DOPRI5 ends at the same
    /// apex as under DOP853 to the tolerance (and not bit for bit: the method really changed).
    #[test]
    fn the_solver_section_chooses_the_method() {
        let text = include_str!("../../../scenarios/paper1-fig2.toml");
        let run = |t: &str| {
            let Scenario::SimpleMonopod(s) = Scenario::parse(t).unwrap() else { panic!("simple-monopod") };
            let r = s.run(ControllerName::Mp).unwrap();
            let last = *r.strides.last().unwrap();
            (last.apex_height, last.forward_speed)
        };
        let a = run(text);
        let b = run(&text.replace("[solver]\nrtol = 1e-10", "[solver]\nmethod = \"dopri5\"\nrtol = 1e-10"));
        assert!(a != b, "the method did not change");
        assert!((a.0 - b.0).abs() < 1e-7 && (a.1 - b.1).abs() < 1e-7, "{a:?} vs {b:?}");
        let e = Scenario::parse(&text.replace("[solver]\nrtol = 1e-10", "[solver]\nmethod = \"euler\""));
        assert!(e.unwrap_err().to_string().contains("euler"));
    }

    #[test]
    fn friction_coefficients_are_checked() {
        let text = include_str!("../../../scenarios/friction-block.toml");
        let e = Scenario::parse(&text.replace("mu_c = 0.5", "mu_c = 0.8")).unwrap_err().to_string();
        assert!(e.contains("slide.mu_c = 0.8") && e.contains("must not exceed the static one"), "{e}");
    }

    /// hoplab's departures from Table 2 switched on one by one (eq. 41 solved numerically
    /// throughout): the worst steady speed error on the Fig. 10 course shrinks at every step, from
    /// about 12 % (eqs. 45-47 as printed) to within 2 % (docs/paper-deviations.md, "Energies"); the
    /// runs in between are named x-mp-ii-custom.
    #[test]
    fn xmp2_switches_close_the_speed_gap_step_by_step() {
        let Scenario::Monopod(mut s) =
            Scenario::parse(include_str!("../../../scenarios/paper1-fig10-as-printed.toml")).unwrap()
        else {
            panic!("monopod scenario")
        };
        s.solver.sample_dt = None;
        s.x_mp_ii.eq41 = Some(true);
        let mut worst = Vec::new();
        for step in 0..5 {
            let o = &mut s.x_mp_ii;
            o.full_energies = Some(step >= 1);
            o.ringing = Some(step >= 2);
            o.apex_to_apex = Some(step >= 3);
            o.measured_leg_length = Some(step >= 4);
            let run = s.run(ControllerName::XMpIi).unwrap();
            assert!(run.fell.is_none());
            assert_eq!(run.controller, "x-mp-ii-custom");
            let w = s.regions(&run).iter().map(|r| (r.xdot_mean / r.xdot_des - 1.0).abs()).fold(0.0, f64::max);
            worst.push(w);
        }
        eprintln!(
            "worst speed error by step: {:?}",
            worst.iter().map(|w| format!("{:.2}%", 100.0 * w)).collect::<Vec<_>>()
        );
        assert!(worst.windows(2).all(|w| w[1] < w[0]), "{worst:?}");
        assert!(worst[0] > 0.08 && worst[4] < 0.02, "{worst:?}");
    }

    /// x-MP-II as printed (Table 2, scenarios/paper1-fig10-as-printed.toml) on the Fig. 10 course:
    /// it hops through, its heights within 1 %, but its speed 8-15 % short on every ground (eqs.
    /// 45-46 leave out the leg, eq. 47 sets an apex energy against a liftoff one;
    /// docs/paper-deviations.md); the region summary names the variant.
    #[test]
    fn fig10_xmp2_as_printed_falls_short_in_speed() {
        let Scenario::Monopod(s) =
            Scenario::parse(include_str!("../../../scenarios/paper1-fig10-as-printed.toml")).unwrap()
        else {
            panic!("monopod scenario")
        };
        assert_eq!(s.x_mp_ii.variant, XMpIiVariant::AsPrinted);
        let run = s.run(ControllerName::XMpIi).unwrap();
        assert!(run.fell.is_none() && run.energy_balance_error < 1e-6);
        for r in s.regions(&run) {
            assert_eq!(r.controller, "x-mp-ii-as-printed");
            let (eh, ev) = (r.h_mean / r.h_des - 1.0, r.xdot_mean / r.xdot_des - 1.0);
            eprintln!("as printed, {}: height {:+.2}%, speed {:+.2}%", r.ground, 100.0 * eh, 100.0 * ev);
            assert!(eh.abs() < 0.01 && (-0.15..-0.08).contains(&ev), "{r:?}");
        }
        let bad =
            include_str!("../../../scenarios/paper1-fig10-as-printed.toml").replace("\"as-printed\"", "\"printed\"");
        assert!(Scenario::parse(&bad).unwrap_err().to_string().contains("as-printed"));
    }

    /// Paper 1, Fig. 10 (scenarios/paper1-fig10.toml): x-MP-II holds the commanded apex height
    /// within 1% and the speed within 2% on stiff, moderate and soft ground (last five strides of
    /// each region); MP's height error grows as the ground softens; Raibert's controller (with
    /// the gains chosen from scenarios/paper1-raibert-gains.toml) misses the speed on the stiff
    /// ground and falls on the moderate one; no run exceeds tau_max; every run closes its energy
    /// balance.
    #[test]
    fn fig10_xmp2_holds_the_apex_height_and_mp_drifts_as_the_ground_softens() {
        let Scenario::Monopod(s) = Scenario::parse(include_str!("../../../scenarios/paper1-fig10.toml")).unwrap()
        else {
            panic!("monopod scenario")
        };
        let mut mp_err = Vec::new();
        for c in [ControllerName::Raibert, ControllerName::Mp, ControllerName::XMpIi] {
            let run = s.run(c).unwrap();
            assert!(run.max_torque <= s.robot.tau_max + 1e-12, "{}: {}", c.as_str(), run.max_torque);
            assert!(run.strides.iter().all(|r| r.stance.torque.abs() <= s.robot.tau_max));
            assert!(run.energy_balance_error < 1e-6, "{}: {}", c.as_str(), run.energy_balance_error);
            for r in s.regions(&run) {
                eprintln!(
                    "{:8} {:9} h_mean {:.4} ({:+.2}%) xdot_mean {:.4} ({:+.2}%), {} strides",
                    r.controller,
                    r.ground,
                    r.h_mean,
                    100.0 * (r.h_mean / r.h_des - 1.0),
                    r.xdot_mean,
                    100.0 * (r.xdot_mean / r.xdot_des - 1.0),
                    r.strides
                );
                let h_err = (r.h_mean / r.h_des - 1.0).abs();
                if c == ControllerName::Raibert {
                    match r.region {
                        0 => assert!(!r.fell && r.xdot_mean < 0.9 * r.xdot_des, "Raibert on stiff ground: {r:?}"),
                        1 => assert!(r.fell, "Raibert falls on the moderate ground: {r:?}"),
                        _ => assert!(!r.reached, "{r:?}"),
                    }
                    continue;
                }
                assert!(r.strides >= 5 && !r.fell, "{} fell or too few strides on {}", r.controller, r.ground);
                match c {
                    ControllerName::XMpIi => {
                        assert!(h_err < 0.01, "x-MP-II height error {h_err} on {}", r.ground);
                        let v_err = (r.xdot_mean / r.xdot_des - 1.0).abs();
                        assert!(v_err < 0.02, "x-MP-II speed error {v_err} on {}", r.ground);
                    }
                    _ => mp_err.push(h_err),
                }
            }
        }
        assert!(mp_err.windows(2).all(|w| w[1] > w[0]), "MP's height error grows as the ground softens: {mp_err:?}");
    }
}

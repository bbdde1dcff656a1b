//! Paper 1's monopod scenarios: the Simple Model on rigid ground (Fig. 2) and the Detailed Model
//! on a course of compliant grounds under Raibert's, MP and x-MP-II (Figs. 9-12).

use super::*;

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
    pub(super) fn validate(&self) -> Result<(), ScenarioError> {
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
    pub controller: String,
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
                    controller: run.controller.clone(),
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

    pub(super) fn validate(&self) -> Result<(), ScenarioError> {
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

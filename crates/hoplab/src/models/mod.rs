//! The spring-mass templates of paper 2: point mass, massless leg of rest length 1, stance about
//! the foot, ballistic flight. Each file holds one stance model; the apex map
//! (`models::apex_map`) composes flight, resets and stance for all of them.
//!
//! Polar stance state `x = [r, theta, rdot, thetadot]`, time from touchdown. `theta` is measured
//! from the vertical, positive when the toe is ahead of the hip: body at
//! (y_toe - r sin theta, z_toe + r cos theta). Forward running: theta_td > 0, thetadot < 0.

pub mod active_slip;
pub mod angular_law;
pub mod apex_map;
pub mod detailed_monopod;
pub mod flight;
pub mod md_slip;
pub mod monopod_phases;
pub mod sensitivity;
pub mod simple_monopod;
pub mod slip;
pub mod td_slip;

use crate::hybrid::{EngineError, Settings};
use crate::params::{non_negative, positive, ParamError};

pub use active_slip::ActiveSlip;
pub use md_slip::MdSlip;
pub use slip::Slip;
pub use td_slip::TdSlip;

/// Polar stance state [r, theta, rdot, thetadot].
pub type Polar = [f64; 4];

/// Control parameters of one stride. Each model reads its own: all use `theta_td`; TD-SLIP
/// uses `alpha` (eq. 10); MD-SLIP uses `c0`, `c1` (eqs. 13, 20).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Control {
    /// Touchdown angle [rad], positive when the foot lands ahead of the hip.
    pub theta_td: f64,
    /// TD-SLIP touchdown torque parameter: tau0 = alpha / thetadot_td.
    pub alpha: f64,
    /// MD-SLIP radial control parameter (eq. 13).
    pub c0: f64,
    /// MD-SLIP angular control parameter (eq. 20).
    pub c1: f64,
}

impl Control {
    pub fn slip(theta_td: f64) -> Self {
        Self { theta_td, ..Self::default() }
    }
    pub fn validate(&self) -> Result<(), ParamError> {
        crate::params::finite("theta", self.theta_td)?;
        if self.theta_td.abs() >= std::f64::consts::FRAC_PI_2 {
            return Err(ParamError::new(
                "theta",
                self.theta_td,
                "the touchdown angle must lie strictly between -pi/2 and pi/2 rad (the leg would point above the horizontal)",
            ));
        }
        crate::params::finite("alpha", self.alpha)?;
        crate::params::finite("c0", self.c0)?;
        crate::params::finite("c1", self.c1)?;
        Ok(())
    }
}

/// Leg stiffness and damping, non-dimensional (paper 2, Table 1).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Leg {
    pub k: f64,
    pub c: f64,
}

impl Leg {
    /// Stiffness in (0, `K_MAX`], damping in [0, `C_MAX`]: beyond those the stance is so stiff
    /// (or so damped) that integrating it takes ever more steps for no physics (a hang, not an
    /// answer).
    pub fn new(k: f64, c: f64) -> Result<Self, ParamError> {
        let (k, c) = (positive("k", k)?, non_negative("c", c)?);
        if k > Self::K_MAX {
            return Err(ParamError::new(
                "k",
                k,
                "must be at most 1e5 (paper 2 uses k = 36; a stiffer leg is a rigid one)",
            ));
        }
        if c > Self::C_MAX {
            return Err(ParamError::new("c", c, "must be at most 1e3 (paper 2 uses c = 0.96)"));
        }
        Ok(Self { k, c })
    }
    /// The largest leg stiffness and damping accepted (non-dimensional, paper 2's Table 1 units).
    pub const K_MAX: f64 = 1e5;
    pub const C_MAX: f64 = 1e3;
}

/// Why a stride did not reach the next apex.
#[derive(Debug, Clone, PartialEq, thiserror::Error, serde::Serialize)]
#[serde(tag = "code", rename_all = "snake_case")]
pub enum Fall {
    #[error("no touchdown: the apex is at or below the leg's reach (z_a <= cos(theta_td) above the ground)")]
    NoTouchdown,
    #[error("no compression: the leg would extend at touchdown (rdot_td >= 0)")]
    NoCompression,
    #[error("the body reached the ground during stance")]
    FallGround,
    #[error("the body met the terrain (rough ground rising under it)")]
    BodyHitsTerrain,
    #[error("the leg swept past the horizontal during stance")]
    LegPastHorizontal,
    #[error("no liftoff before t = {t_max} after touchdown")]
    NoLiftoff { t_max: f64 },
    #[error("liftoff moving downward (zdot_lo <= 0): no ascent to an apex")]
    NoAscent,
    #[error("running backwards after liftoff (ydot_lo < 0)")]
    Backward,
    #[error("the stance reversed: the leg rotated back (thetadot reached 0)")]
    StanceReversed,
    #[error("the leg would have to pull on the ground (negative leg force)")]
    LegPullsGround,
    #[error("the control law is singular here: {why}")]
    SingularControl { why: &'static str },
    #[error("numerical failure: {0}")]
    Numerical(EngineError),
}

impl Fall {
    /// Short machine-readable code (as in `../shared/notes/conventions.md`).
    pub fn code(&self) -> FallCode {
        match self {
            Fall::NoTouchdown => FallCode::NoTouchdown,
            Fall::NoCompression => FallCode::NoCompression,
            Fall::FallGround => FallCode::FallGround,
            Fall::BodyHitsTerrain => FallCode::BodyHitsTerrain,
            Fall::LegPastHorizontal => FallCode::LegPastHorizontal,
            Fall::NoLiftoff { .. } => FallCode::NoLiftoff,
            Fall::NoAscent => FallCode::NoAscent,
            Fall::Backward => FallCode::Backward,
            Fall::StanceReversed => FallCode::StanceReversed,
            Fall::LegPullsGround => FallCode::LegPullsGround,
            Fall::SingularControl { .. } => FallCode::SingularControl,
            Fall::Numerical(_) => FallCode::Numerical,
        }
    }
}

/// A [`Fall`] without its details: what sweep rows hold (written as its snake_case name).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FallCode {
    NoTouchdown,
    NoCompression,
    FallGround,
    BodyHitsTerrain,
    LegPastHorizontal,
    NoLiftoff,
    NoAscent,
    Backward,
    StanceReversed,
    LegPullsGround,
    SingularControl,
    Numerical,
}

impl FallCode {
    pub const ALL: [FallCode; 12] = [
        FallCode::NoTouchdown,
        FallCode::NoCompression,
        FallCode::FallGround,
        FallCode::BodyHitsTerrain,
        FallCode::LegPastHorizontal,
        FallCode::NoLiftoff,
        FallCode::NoAscent,
        FallCode::Backward,
        FallCode::StanceReversed,
        FallCode::LegPullsGround,
        FallCode::SingularControl,
        FallCode::Numerical,
    ];
    pub fn as_str(self) -> &'static str {
        match self {
            FallCode::NoTouchdown => "no_touchdown",
            FallCode::NoCompression => "no_compression",
            FallCode::FallGround => "fall_ground",
            FallCode::BodyHitsTerrain => "body_hits_terrain",
            FallCode::LegPastHorizontal => "leg_past_horizontal",
            FallCode::NoLiftoff => "no_liftoff",
            FallCode::NoAscent => "no_ascent",
            FallCode::Backward => "backward",
            FallCode::StanceReversed => "stance_reversed",
            FallCode::LegPullsGround => "leg_pulls_ground",
            FallCode::SingularControl => "singular_control",
            FallCode::Numerical => "numerical",
        }
    }
}

impl std::fmt::Display for FallCode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl From<EngineError> for Fall {
    fn from(e: EngineError) -> Self {
        Fall::Numerical(e)
    }
}

/// One sample of a stance, for trajectories and plots.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StanceSample {
    pub t: f64,
    pub x: Polar,
    /// Hip torque tau (TD-SLIP eq. 10, MD-SLIP eq. 21), 0 where there is none.
    pub torque: f64,
    /// Linear actuator displacement Delta r_act (eqs. 8, 13), 0 where there is none.
    pub dr_act: f64,
}

/// Where a stance should record samples: every `dt` from touchdown, plus the liftoff point.
#[derive(Debug, Clone, Default)]
pub struct StanceSamples {
    pub dt: f64,
    pub samples: Vec<StanceSample>,
}

/// End of a stance at liftoff: time since touchdown and polar state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Liftoff {
    pub t: f64,
    pub x: Polar,
}

/// Longest stance the models integrate before reporting `NoLiftoff`.
pub const T_STANCE_MAX: f64 = 20.0;

/// What a stance passes on to the next stance of the same run, to start its iterations close to
/// the answer (TD-SLIP: the torque duration t_f of eq. 10). Results agree with a cold start to the
/// iteration's tolerance.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WarmStart {
    pub t_f: Option<f64>,
    /// d(T_lo(t_f) - t_f)/dt_f at the previous solution.
    pub slope: Option<f64>,
    /// The previous solve's (theta_td, rdot_td, thetadot_td, tau0), and the gradient of t_f in
    /// them learned from the solves so far (Broyden's rank-one update): the next solve starts
    /// from the prediction t_f + gradient . (x - inputs).
    pub inputs: Option<[f64; 4]>,
    pub gradient: [f64; 4],
    /// How far the previous solve's prediction was from its t_f.
    pub miss: Option<f64>,
}

impl WarmStart {
    /// Its bits, field by field (a missing value as u64::MAX): two equal keys start the next
    /// stance identically (the flat-ground cycle detection's state).
    pub fn key(&self) -> [u64; 11] {
        let bits = |x: Option<f64>| x.map_or(u64::MAX, f64::to_bits);
        let (i, g) = (self.inputs.map(|v| v.map(f64::to_bits)).unwrap_or([u64::MAX; 4]), self.gradient);
        [
            bits(self.t_f),
            bits(self.slope),
            i[0],
            i[1],
            i[2],
            i[3],
            g[0].to_bits(),
            g[1].to_bits(),
            g[2].to_bits(),
            g[3].to_bits(),
            bits(self.miss),
        ]
    }
}

/// The engine a stance integrates on: at once, or in a lane of a batch of SLIP-type stances
/// (`hybrid::lanes`).
pub type StanceEngine<'s> = crate::hybrid::lanes::Engine<'s, slip::SlipFamily, 4, 2>;

/// A stance model: from the touchdown state (r = 1) to liftoff, or a fall.
#[allow(async_fn_in_trait)]
pub trait Stance {
    fn leg(&self) -> Leg;
    fn stance(
        &self,
        x_td: Polar,
        control: &Control,
        settings: &Settings,
        samples: Option<&mut StanceSamples>,
    ) -> Result<Liftoff, Fall>;
    /// The stance started from (and updating) `warm`; models without iterations ignore it.
    fn stance_warm(
        &self,
        x_td: Polar,
        control: &Control,
        settings: &Settings,
        _warm: &mut WarmStart,
    ) -> Result<Liftoff, Fall> {
        self.stance(x_td, control, settings, None)
    }
    /// Whether the stance is integrated numerically (and so gains from lanes); closed forms
    /// are not.
    fn integrated(&self) -> bool {
        false
    }
    /// How a batch of this model's computations runs: in lanes when its stance is integrated,
    /// else one at a time (a closed form awaits nothing; lanes would only add their bookkeeping).
    fn lane_mode(&self) -> crate::hybrid::lanes::LaneMode {
        if self.integrated() {
            crate::hybrid::lanes::LaneMode::current()
        } else {
            crate::hybrid::lanes::LaneMode::Scalar
        }
    }
    /// [`Stance::stance_warm`] on a batch engine: the integrated stances in lanes; closed forms
    /// (which integrate nothing) at once.
    async fn stance_on(
        &self,
        _engine: StanceEngine<'_>,
        x_td: Polar,
        control: &Control,
        settings: &Settings,
        warm: &mut WarmStart,
    ) -> Result<Liftoff, Fall> {
        self.stance_warm(x_td, control, settings, warm)
    }
}

/// The five templates of paper 2 as one value, for the CLI and the analyses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Model {
    /// Conservative (c = 0) or dissipative (c > 0) SLIP, eqs. 5-6.
    Slip(Slip),
    ActiveSlip(ActiveSlip),
    TdSlip(TdSlip),
    MdSlip(MdSlip),
}

/// Model names as the CLI, scenario files and Python spell them (`FromStr` and `Display`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModelKind {
    Slip,
    DissipativeSlip,
    ActiveSlip,
    TdSlip,
    MdSlip,
}

impl ModelKind {
    pub const ALL: [ModelKind; 5] =
        [ModelKind::Slip, ModelKind::DissipativeSlip, ModelKind::ActiveSlip, ModelKind::TdSlip, ModelKind::MdSlip];
    pub fn name(&self) -> &'static str {
        match self {
            ModelKind::Slip => "slip",
            ModelKind::DissipativeSlip => "dissipative-slip",
            ModelKind::ActiveSlip => "active-slip",
            ModelKind::TdSlip => "td-slip",
            ModelKind::MdSlip => "md-slip",
        }
    }
}

impl std::fmt::Display for ModelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for ModelKind {
    type Err = ParamError;
    fn from_str(s: &str) -> Result<Self, ParamError> {
        let s = s.trim();
        ModelKind::ALL.into_iter().find(|k| k.name() == s).ok_or_else(|| {
            let names: Vec<&str> = ModelKind::ALL.iter().map(|k| k.name()).collect();
            ParamError::choice("model", format!("{s:?} is not one of {}", names.join(", ")))
        })
    }
}

impl Model {
    /// Builds a model from its name and leg parameters. `slip` is the conservative SLIP and
    /// requires c = 0; `dissipative-slip` requires c > 0.
    pub fn new(kind: ModelKind, k: f64, c: f64) -> Result<Self, ParamError> {
        let leg = Leg::new(k, c)?;
        Ok(match kind {
            ModelKind::Slip => {
                if c != 0.0 {
                    return Err(ParamError::new(
                        "c",
                        c,
                        "the conservative SLIP has no damping: use --c 0, or --model dissipative-slip",
                    ));
                }
                Model::Slip(Slip { leg })
            }
            ModelKind::DissipativeSlip => {
                if c == 0.0 {
                    return Err(ParamError::new(
                        "c",
                        c,
                        "the dissipative SLIP needs damping c > 0 (paper 2 uses 0.96); use --model slip for c = 0",
                    ));
                }
                Model::Slip(Slip { leg })
            }
            ModelKind::ActiveSlip => Model::ActiveSlip(ActiveSlip { leg }),
            ModelKind::TdSlip => Model::TdSlip(TdSlip { leg }),
            ModelKind::MdSlip => Model::MdSlip(MdSlip { leg }),
        })
    }
}

impl Stance for Model {
    fn leg(&self) -> Leg {
        match self {
            Model::Slip(m) => m.leg(),
            Model::ActiveSlip(m) => m.leg(),
            Model::TdSlip(m) => m.leg(),
            Model::MdSlip(m) => m.leg(),
        }
    }
    fn stance(
        &self,
        x_td: Polar,
        control: &Control,
        settings: &Settings,
        samples: Option<&mut StanceSamples>,
    ) -> Result<Liftoff, Fall> {
        match self {
            Model::Slip(m) => m.stance(x_td, control, settings, samples),
            Model::ActiveSlip(m) => m.stance(x_td, control, settings, samples),
            Model::TdSlip(m) => m.stance(x_td, control, settings, samples),
            Model::MdSlip(m) => m.stance(x_td, control, settings, samples),
        }
    }
    fn stance_warm(
        &self,
        x_td: Polar,
        control: &Control,
        settings: &Settings,
        warm: &mut WarmStart,
    ) -> Result<Liftoff, Fall> {
        match self {
            Model::TdSlip(m) => m.stance_warm(x_td, control, settings, warm),
            _ => self.stance(x_td, control, settings, None),
        }
    }
    fn integrated(&self) -> bool {
        matches!(self, Model::Slip(_) | Model::TdSlip(_))
    }
    async fn stance_on(
        &self,
        engine: StanceEngine<'_>,
        x_td: Polar,
        control: &Control,
        settings: &Settings,
        warm: &mut WarmStart,
    ) -> Result<Liftoff, Fall> {
        match self {
            Model::Slip(m) => m.stance_on(engine, x_td, control, settings, warm).await,
            Model::TdSlip(m) => m.stance_on(engine, x_td, control, settings, warm).await,
            _ => self.stance_warm(x_td, control, settings, warm),
        }
    }
}

/// Stance energy (kinetic + spring + gravity above the foot), non-dimensional, eq. 2.
pub fn stance_energy(x: &Polar, k: f64) -> f64 {
    let [r, th, rd, thd] = *x;
    0.5 * (rd * rd + r * r * thd * thd) + 0.5 * k * (1.0 - r).powi(2) + r * th.cos()
}

/// Classifies a stance state at which the body reached the toe's height (z = r cos(theta) = 0):
/// with the leg still long (r >= 1/2) the leg was swept past the horizontal; otherwise the leg
/// collapsed and the body fell onto the ground.
pub(crate) fn stance_fall(x: &Polar) -> Fall {
    if x[0] >= 0.5 {
        Fall::LegPastHorizontal
    } else {
        Fall::FallGround
    }
}

/// Samples a closed-form stance every `dt` up to `t_end` (inclusive of the end point).
pub(crate) fn sample_closed_form(out: &mut StanceSamples, t_end: f64, eval: impl Fn(f64) -> StanceSample) {
    if out.dt > 0.0 {
        let mut n = 0;
        while (n as f64) * out.dt < t_end {
            out.samples.push(eval(n as f64 * out.dt));
            n += 1;
        }
    }
    out.samples.push(eval(t_end));
}

//! Flags shared by every command that runs a SLIP-family model, in the papers' words.

use anyhow::{bail, Result};
use clap::{Args, ValueEnum};
use hoplab::analysis::Apex;
use hoplab::models::{Control, Model, ModelKind};

/// The spring-mass templates of paper 2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModelName {
    /// Conservative SLIP: point mass on a massless spring leg, no damping (c = 0).
    Slip,
    /// Dissipative SLIP (eqs. 5-6): leg spring with parallel damping c.
    DissipativeSlip,
    /// Active SLIP (Sect. 2.2): series leg actuator enforcing thetadot = A cos(theta) + c1 (eq. 9).
    ActiveSlip,
    /// TD-SLIP (Sect. 2.3): dissipative SLIP with hip torque tau0 (1 - t/t_f), tau0 = alpha/thetadot_td.
    TdSlip,
    /// MD-SLIP (Sect. 3): leg actuator (eq. 13) and hip torque (eq. 21), closed-form stance.
    MdSlip,
}

impl From<ModelName> for ModelKind {
    fn from(m: ModelName) -> Self {
        match m {
            ModelName::Slip => ModelKind::Slip,
            ModelName::DissipativeSlip => ModelKind::DissipativeSlip,
            ModelName::ActiveSlip => ModelKind::ActiveSlip,
            ModelName::TdSlip => ModelKind::TdSlip,
            ModelName::MdSlip => ModelKind::MdSlip,
        }
    }
}

/// The model and its leg: all quantities non-dimensional (paper 2, Table 1): lengths in leg rest
/// lengths r0, time in sqrt(r0/g), speeds in sqrt(g r0).
#[derive(Debug, Clone, Args)]
pub struct LegArgs {
    /// Spring-mass template.
    #[arg(long, value_enum)]
    pub model: ModelName,
    /// Leg stiffness k = k_phys r0 / (m g) (paper 2 uses 36).
    #[arg(long, default_value_t = 36.0, allow_negative_numbers = true)]
    pub k: f64,
    /// Leg damping c = c_phys sqrt(r0/g) / m. Default: 0 for slip and active-slip, 0.96 (damping
    /// ratio 0.08, as in paper 2 Sect. 4.1) for dissipative-slip, td-slip and md-slip.
    #[arg(long, allow_negative_numbers = true)]
    pub c: Option<f64>,
    /// Relative and absolute tolerance of the stance integrator.
    #[arg(long, default_value_t = 1e-12)]
    pub rtol: f64,
}

impl LegArgs {
    /// The model, its damping and the integrator settings, validated.
    pub fn build(&self) -> Result<(ModelKind, Model, f64, hoplab::hybrid::Settings)> {
        let kind: ModelKind = self.model.into();
        let c = self.c.unwrap_or(match kind {
            ModelKind::Slip | ModelKind::ActiveSlip => 0.0,
            _ => 0.96,
        });
        let model = Model::new(kind, self.k, c).map_err(|e| anyhow::anyhow!("--{e}"))?;
        if !(self.rtol.is_finite() && self.rtol > 0.0 && self.rtol < 1e-2) {
            bail!("--rtol = {}: must be a tolerance between 0 and 1e-2 (for example 1e-10)", self.rtol);
        }
        Ok((kind, model, c, hoplab::hybrid::Settings::with_tolerance(self.rtol, self.rtol)))
    }
}

/// Model, initial apex and control flags.
#[derive(Debug, Clone, Args)]
pub struct ModelArgs {
    #[command(flatten)]
    pub leg: LegArgs,
    /// Initial apex height z_a above the ground (leg rest length is 1).
    #[arg(long, allow_negative_numbers = true)]
    pub z: f64,
    /// Initial apex horizontal speed ydot_a (positive = forward).
    #[arg(long, allow_negative_numbers = true)]
    pub vy: f64,
    /// Touchdown angle theta_td [rad] from the vertical, positive when the foot lands ahead of the
    /// hip (by sin(theta_td)); must lie in (-pi/2, pi/2).
    #[arg(long, allow_negative_numbers = true)]
    pub theta: f64,
    /// TD-SLIP constant touchdown parameter alpha (eq. 10: tau0 = alpha / thetadot_td).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub alpha: f64,
    /// MD-SLIP radial control parameter C0 (eq. 13); 0 with C1 = 0 gives a symmetric gait.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub c0: f64,
    /// MD-SLIP angular control parameter C1 (eq. 20).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub c1: f64,
}

/// A validated run set-up.
pub struct Setup {
    pub kind: ModelKind,
    pub model: Model,
    pub control: Control,
    pub apex: Apex,
    pub k: f64,
    pub c: f64,
    pub settings: hoplab::hybrid::Settings,
}

impl ModelArgs {
    pub fn setup(&self) -> Result<Setup> {
        let (kind, model, c, settings) = self.leg.build()?;
        let control = Control { theta_td: self.theta, alpha: self.alpha, c0: self.c0, c1: self.c1 };
        control.validate().map_err(|e| anyhow::anyhow!("--{e}"))?;
        let apex = Apex::new(self.z, self.vy).map_err(|e| anyhow::anyhow!("--{e}"))?;
        if kind != ModelKind::TdSlip && self.alpha != 0.0 {
            bail!("--alpha is the TD-SLIP torque parameter; it has no effect on --model {}", kind.name());
        }
        if kind != ModelKind::MdSlip && (self.c0 != 0.0 || self.c1 != 0.0) {
            bail!("--c0/--c1 are MD-SLIP control parameters; they have no effect on --model {}", kind.name());
        }
        let reach = self.theta.cos();
        if self.z <= reach {
            bail!(
                "--z = {}: the apex is below the leg's reach (the foot touches the ground at z = cos(theta) = {reach:.6}); raise --z above {reach:.6} or lean the leg more (--theta)",
                self.z
            );
        }
        Ok(Setup { kind, model, control, apex, k: self.leg.k, c, settings })
    }
}

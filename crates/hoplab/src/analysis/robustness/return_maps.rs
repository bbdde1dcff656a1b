//! Paper 2's apex map (eqs. 28-32) on a grid's coordinates, for the viability and basin studies.
//!
//! - [`SlipAtEnergy`]: the conservative SLIP at a fixed non-dimensional energy E, its state
//!   vibly's normalised apex height s = z / (z + ydot^2 / 2) (so z = E s, ydot = sqrt(2 E (1 - s))),
//!   its action the touchdown angle.
//! - [`ApexStates`]: any SLIP-family model over (z_a, ydot_a), its actions any of theta, alpha
//!   (TD-SLIP) and c0, c1 (MD-SLIP), the other control parameters held at a base control.
//!
//! Failure (Q_F), as vibly's SLIP: an infeasible start (the foot below the ground at the apex,
//! z < cos(theta)), any fall of the stride, and a next apex at or below the ground or not moving
//! forward (ydot <= 0: vibly's direction reversal).

use super::viability::ReturnMap;
use crate::ground::Flat;
use crate::hybrid::Settings;
use crate::models::apex_map::{stride_on, Apex};
use crate::models::slip::SlipFamily;
use crate::models::{Control, Model, ModelKind, Stance, StanceEngine, WarmStart};
use crate::params::{positive, ParamError};

/// The next apex of one stride on flat ground, with vibly's failure conditions.
async fn next_apex(
    engine: StanceEngine<'_>,
    model: &Model,
    z: f64,
    vy: f64,
    control: &Control,
    settings: &Settings,
    warm: &mut WarmStart,
) -> Option<Apex> {
    if !(z > 0.0 && vy.is_finite()) || z < control.theta_td.cos() || control.validate().is_err() {
        return None;
    }
    let start = Apex { t: 0.0, y: 0.0, z, vy };
    let next = stride_on(engine, model, &Flat, start, control, settings, warm).await.next.ok()?;
    // vibly: a next apex with its height at (or within 1e-8 of) zero, or not moving forward, fails.
    (next.z > 1e-8 && next.vy > 0.0).then_some(next)
}

/// The conservative SLIP at energy E, state s (vibly's `xp2s`), action theta.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlipAtEnergy {
    pub model: Model,
    pub energy: f64,
    pub settings: Settings,
}

impl SlipAtEnergy {
    pub fn new(k: f64, energy: f64, settings: Settings) -> Result<Self, ParamError> {
        let model = Model::new(ModelKind::Slip, k, 0.0)?;
        Ok(Self { model, energy: positive("energy", energy)?, settings })
    }
    /// The apex (z, ydot) of normalised height s.
    pub fn apex_of(&self, s: f64) -> (f64, f64) {
        (self.energy * s, (2.0 * self.energy * (1.0 - s)).max(0.0).sqrt())
    }
}

/// s = z / (z + ydot^2 / 2) of an apex (vibly's `xp2s`: potential over total energy).
pub fn normalised_height(z: f64, vy: f64) -> f64 {
    z / (z + 0.5 * vy * vy)
}

impl ReturnMap for SlipAtEnergy {
    fn family(&self) -> SlipFamily {
        SlipFamily::of(self.model.leg())
    }
    async fn next_on(
        &self,
        engine: StanceEngine<'_>,
        s: &[f64],
        a: &[f64],
        warm: &mut WarmStart,
        next: &mut [f64],
    ) -> bool {
        let (z, vy) = self.apex_of(s[0]);
        match next_apex(engine, &self.model, z, vy, &Control::slip(a[0]), &self.settings, warm).await {
            Some(n) => {
                next[0] = normalised_height(n.z, n.vy);
                true
            }
            None => false,
        }
    }
}

/// A control parameter a grid's action axis sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionParam {
    Theta,
    Alpha,
    C0,
    C1,
}

impl ActionParam {
    pub fn name(self) -> &'static str {
        match self {
            ActionParam::Theta => "theta",
            ActionParam::Alpha => "alpha",
            ActionParam::C0 => "c0",
            ActionParam::C1 => "c1",
        }
    }
    fn set(self, c: &mut Control, v: f64) {
        match self {
            ActionParam::Theta => c.theta_td = v,
            ActionParam::Alpha => c.alpha = v,
            ActionParam::C0 => c.c0 = v,
            ActionParam::C1 => c.c1 = v,
        }
    }
}

/// Any SLIP-family model over apex states (z, ydot) with actions over some control parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct ApexStates {
    pub model: Model,
    pub kind: ModelKind,
    pub actions: Vec<ActionParam>,
    /// The control of the parameters no axis sets.
    pub base: Control,
    pub settings: Settings,
}

impl ApexStates {
    /// Refuses an action the model does not read (alpha is TD-SLIP's, c0 and c1 MD-SLIP's) and a
    /// parameter given twice.
    pub fn new(
        model: Model,
        kind: ModelKind,
        actions: Vec<ActionParam>,
        base: Control,
        settings: Settings,
    ) -> Result<Self, ParamError> {
        for (i, a) in actions.iter().enumerate() {
            let reads = match a {
                ActionParam::Theta => true,
                ActionParam::Alpha => kind == ModelKind::TdSlip,
                ActionParam::C0 | ActionParam::C1 => kind == ModelKind::MdSlip,
            };
            if !reads {
                return Err(ParamError::choice(
                    a.name(),
                    format!(
                        "model {} does not read {}: alpha is TD-SLIP's, c0 and c1 are MD-SLIP's",
                        kind.name(),
                        a.name()
                    ),
                ));
            }
            if actions[..i].contains(a) {
                return Err(ParamError::choice(a.name(), "each control parameter may have one action axis"));
            }
        }
        Ok(Self { model, kind, actions, base, settings })
    }
}

impl ReturnMap for ApexStates {
    fn family(&self) -> SlipFamily {
        SlipFamily::of(self.model.leg())
    }
    fn lane_mode(&self) -> crate::hybrid::lanes::LaneMode {
        self.model.lane_mode()
    }
    async fn next_on(
        &self,
        engine: StanceEngine<'_>,
        s: &[f64],
        a: &[f64],
        warm: &mut WarmStart,
        next: &mut [f64],
    ) -> bool {
        let mut control = self.base;
        for (p, &v) in self.actions.iter().zip(a) {
            p.set(&mut control, v);
        }
        match next_apex(engine, &self.model, s[0], s[1], &control, &self.settings, warm).await {
            Some(n) => {
                next[0] = n.z;
                next[1] = n.vy;
                true
            }
            None => false,
        }
    }
}

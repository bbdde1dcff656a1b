//! The apex-to-apex return map F_a^a = F_lo^a o R_lo o F_td^lo o R_td o F_a^td (paper 2,
//! eqs. 28-32): from an apex (z_a, ydot_a), through touchdown (closed-form flight against the
//! terrain), stance (the model) and liftoff, to the next apex z_a1 = z_lo + zdot_lo^2/2,
//! ydot_a1 = ydot_lo.

use crate::ground::Terrain;
use crate::hybrid::lanes::{block_on, Batch, Engine, LaneMode};
use crate::hybrid::Settings;
use crate::models::flight::{to_cartesian, touchdown, Cartesian};
use crate::models::slip::SlipFamily;
use crate::models::{Control, Fall, Polar, Stance, StanceEngine, StanceSamples, WarmStart};
use crate::params::{finite, positive, ParamError};

/// An apex: time, horizontal position, height above the datum z = 0, horizontal speed.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Apex {
    pub t: f64,
    pub y: f64,
    pub z: f64,
    pub vy: f64,
}

impl Apex {
    /// An apex at time 0 and y = 0, validated.
    /// An apex from user input: 0 < z <= `Z_MAX`, |vy| <= `VY_MAX` (leg lengths and
    /// sqrt(g r0); paper 2 works in z in [1, 2], ydot in [0, 3.2]).
    pub fn new(z: f64, vy: f64) -> Result<Self, ParamError> {
        let (z, vy) = (positive("z", z)?, finite("vy", vy)?);
        if z > Self::Z_MAX {
            return Err(ParamError::new("z", z, "must be at most 1e3 leg lengths (paper 2 uses 1 to 2)"));
        }
        if vy.abs() > Self::VY_MAX {
            return Err(ParamError::new("vy", vy, "must be at most 1e3 in magnitude (paper 2 uses 0 to 3.2)"));
        }
        Ok(Self { t: 0.0, y: 0.0, z, vy })
    }
    pub const Z_MAX: f64 = 1e3;
    pub const VY_MAX: f64 = 1e3;
    pub fn energy(&self) -> f64 {
        0.5 * self.vy * self.vy + self.z
    }
}

/// The apex state a periodic gait returns to, or a controller is asked to reach (height
/// above the datum, forward speed).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Target {
    pub z: f64,
    pub vy: f64,
}

/// The body and leg at touchdown or liftoff, in both coordinate sets.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LegEvent {
    pub t: f64,
    pub y: f64,
    pub z: f64,
    pub ydot: f64,
    pub zdot: f64,
    pub r: f64,
    pub theta: f64,
    pub rdot: f64,
    pub thetadot: f64,
}

impl LegEvent {
    fn new(t: f64, b: &Cartesian, x: &Polar) -> Self {
        Self { t, y: b.y, z: b.z, ydot: b.ydot, zdot: b.zdot, r: x[0], theta: x[1], rdot: x[2], thetadot: x[3] }
    }
    pub fn polar(&self) -> Polar {
        [self.r, self.theta, self.rdot, self.thetadot]
    }
}

/// One stride from an apex: what was reached, and the next apex or why there is none.
#[derive(Debug, Clone, PartialEq)]
pub struct Stride {
    pub start: Apex,
    pub touchdown: Option<LegEvent>,
    pub liftoff: Option<LegEvent>,
    /// Toe position during stance.
    pub toe: Option<(f64, f64)>,
    pub next: Result<Apex, Fall>,
}

impl Stride {
    pub fn stance_time(&self) -> Option<f64> {
        Some(self.liftoff?.t - self.touchdown?.t)
    }
}

/// One application of the apex map.
pub fn stride<S: Stance, T: Terrain>(
    model: &S,
    terrain: &T,
    start: Apex,
    control: &Control,
    settings: &Settings,
    samples: Option<&mut StanceSamples>,
) -> Stride {
    block_on(stride_with(model, terrain, start, control, settings, StanceCall::Cold(samples)))
}

/// One stride of a run, its stance warm-started from the previous one's (long sweeps).
pub fn stride_warm<S: Stance, T: Terrain>(
    model: &S,
    terrain: &T,
    start: Apex,
    control: &Control,
    settings: &Settings,
    warm: &mut WarmStart,
) -> Stride {
    block_on(stride_on(Engine::Scalar, model, terrain, start, control, settings, warm))
}

/// [`stride_warm`] with its stance on `engine` (in a lane of a batch, or at once).
pub async fn stride_on<S: Stance, T: Terrain>(
    engine: StanceEngine<'_>,
    model: &S,
    terrain: &T,
    start: Apex,
    control: &Control,
    settings: &Settings,
    warm: &mut WarmStart,
) -> Stride {
    stride_with(model, terrain, start, control, settings, StanceCall::Warm(engine, warm)).await
}

/// How a stride calls its stance: cold, optionally sampled, or warm-started on an engine (never
/// sampled).
enum StanceCall<'a, 's> {
    Cold(Option<&'a mut StanceSamples>),
    Warm(StanceEngine<'s>, &'a mut WarmStart),
}

async fn stride_with<S: Stance, T: Terrain>(
    model: &S,
    terrain: &T,
    start: Apex,
    control: &Control,
    settings: &Settings,
    call: StanceCall<'_, '_>,
) -> Stride {
    let mut out = Stride { start, touchdown: None, liftoff: None, toe: None, next: Err(Fall::NoTouchdown) };
    let th = control.theta_td;
    // F_a^td: ballistic descent to the first contact of the foot (eq. 28).
    let Some(t_desc) = terrain.touchdown_time(start.y, start.z, start.vy, th) else {
        return out;
    };
    let apex = Cartesian { y: start.y, z: start.z, ydot: start.vy, zdot: 0.0 };
    let b_td = apex.ballistic(t_desc);
    let (s, c) = th.sin_cos();
    let toe = (b_td.y + s, b_td.z - c);
    // R_td: the leg has its rest length and the commanded angle at touchdown.
    let x_td = touchdown(th, b_td.ydot, b_td.zdot);
    let t_td = start.t + t_desc;
    out.touchdown = Some(LegEvent::new(t_td, &b_td, &x_td));
    out.toe = Some(toe);
    if x_td[2] >= 0.0 {
        out.next = Err(Fall::NoCompression);
        return out;
    }
    // The body during the descent: it is above and behind the foot; only a steep rise can reach it.
    let bounds = terrain.bounds();
    let safe_angle = bounds.safe_leg_angle();
    if b_td.z <= bounds.max_height
        && th.abs() >= safe_angle
        && terrain.first_contact(start.y, start.z, start.vy, 0.0, t_desc).is_some()
    {
        out.next = Err(Fall::BodyHitsTerrain);
        return out;
    }
    // F_td^lo: the model's stance (eq. 29).
    let stance = match call {
        StanceCall::Warm(engine, w) => model.stance_on(engine, x_td, control, settings, w).await,
        StanceCall::Cold(samples) => model.stance(x_td, control, settings, samples),
    };
    let lo = match stance {
        Ok(lo) => lo,
        Err(f) => {
            out.next = Err(f);
            return out;
        }
    };
    // R_lo and F_lo^a (eq. 30).
    let b_lo = to_cartesian(&lo.x, toe.0, toe.1);
    let t_lo = t_td + lo.t;
    out.liftoff = Some(LegEvent::new(t_lo, &b_lo, &lo.x));
    out.next = if b_lo.ydot < 0.0 {
        Err(Fall::Backward)
    } else if b_lo.zdot <= 0.0 {
        Err(Fall::NoAscent)
    } else if lo.x[1].abs().max(th.abs()) >= safe_angle
        && body_meets_terrain_in_stance(model, terrain, x_td, control, settings, toe, lo.t)
        || b_lo.z <= bounds.max_height
            && terrain.first_contact(b_lo.y, b_lo.z, b_lo.ydot, b_lo.zdot, b_lo.zdot).is_some()
    {
        Err(Fall::BodyHitsTerrain)
    } else {
        let a = b_lo.ballistic(b_lo.zdot);
        Ok(Apex { t: t_lo + b_lo.zdot, y: a.y, z: a.z, vy: a.ydot })
    };
    out
}

/// Samples per stance for the body-clearance check on steep ground.
const CLEARANCE_SAMPLES: f64 = 64.0;

/// Whether the body meets the terrain during a stance whose leg swept beyond the safe angle of the
/// ground's slope bound: the stance is re-run with samples and the body checked at each.
fn body_meets_terrain_in_stance<S: Stance, T: Terrain>(
    model: &S,
    terrain: &T,
    x_td: Polar,
    control: &Control,
    settings: &Settings,
    toe: (f64, f64),
    t_stance: f64,
) -> bool {
    let mut rec = StanceSamples { dt: t_stance / CLEARANCE_SAMPLES, samples: Vec::new() };
    if model.stance(x_td, control, settings, Some(&mut rec)).is_err() {
        return false;
    }
    rec.samples.iter().any(|p| {
        let (s, c) = p.x[1].sin_cos();
        toe.1 + p.x[0] * c <= terrain.height(toe.0 - p.x[0] * s)
    })
}

/// Up to `n` strides, stopping at the first fall. The last stride holds the fall, if any.
pub fn run_strides<S: Stance, T: Terrain>(
    model: &S,
    terrain: &T,
    start: Apex,
    control: &Control,
    n: usize,
    settings: &Settings,
) -> Vec<Stride> {
    block_on(run_strides_on(Engine::Scalar, model, terrain, start, control, n, settings))
}

/// [`run_strides`] with its stances on `engine`; every stance cold-started, as [`stride`].
pub async fn run_strides_on<S: Stance, T: Terrain>(
    engine: StanceEngine<'_>,
    model: &S,
    terrain: &T,
    start: Apex,
    control: &Control,
    n: usize,
    settings: &Settings,
) -> Vec<Stride> {
    let mut strides = Vec::with_capacity(n.min(1024));
    let mut apex = start;
    for _ in 0..n {
        let s = stride_on(engine, model, terrain, apex, control, settings, &mut WarmStart::default()).await;
        let next = s.next.clone();
        strides.push(s);
        match next {
            Ok(a) => apex = a,
            Err(_) => break,
        }
    }
    strides
}

/// Initial conditions per lane batch of [`run_strides_batch`] (rayon splits the inputs into
/// blocks of this many; results do not depend on it).
pub const BATCH_BLOCK: usize = 512;

/// [`run_strides`] from every (apex, control) of `inputs`, the stances integrated in lanes of
/// `mode` (`hybrid::lanes`), blocks of inputs side by side on `runner` (`crate::parallel`). The
/// same bits as one [`run_strides`] per input, in input order, for any mode and thread count.
pub fn run_strides_batch<S: Stance + Sync, T: Terrain + Sync>(
    model: &S,
    terrain: &T,
    inputs: &[(Apex, Control)],
    n: usize,
    settings: &Settings,
    mode: LaneMode,
    runner: &impl crate::parallel::Parallel,
) -> Vec<Vec<Stride>> {
    runner.map_blocks(inputs.len(), BATCH_BLOCK, |range| {
        let block = &inputs[range];
        let mode = if model.integrated() { mode } else { LaneMode::Scalar };
        let batch = Batch::with_mode(SlipFamily::of(model.leg()), mode);
        let (out, _) = batch.run(block.len(), |i, engine| {
            let (apex, control) = block[i];
            async move { run_strides_on(engine, model, terrain, apex, &control, n, settings).await }
        });
        out
    })
}

#[cfg(test)]
mod tests;

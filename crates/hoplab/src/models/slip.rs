//! SLIP and dissipative SLIP stance (paper 2, eqs. 5-6).
//!
//! The paper writes the stance in polar coordinates:
//! `rddot = r thetadot^2 + k (1 - r) - cos(theta) - c rdot`,
//! `thetaddot = (sin(theta) - 2 rdot thetadot) / r`.
//! hoplab integrates the same dynamics in Cartesian coordinates of the body relative to the toe,
//! p = (p_y, p_z), which needs no trigonometric function per derivative evaluation
//! (docs/integrator.md):
//! `pddot = F p / r + (tau / r^2) (-p_z, p_y) + (0, -1)`, `F = k (1 - r) - c rdot`, `r = |p|`,
//! `rdot = p . pdot / r`; the hip torque tau (TD-SLIP) acts along e_theta = (-p_z, p_y) / r.
//!
//! The polar form is kept in the tests as a cross-check. Liftoff when the leg force F falls
//! through zero (for c = 0: r = 1 with rdot > 0); a fall when the body reaches the toe's height.

use super::flight::{to_cartesian, to_polar, Cartesian};
use super::{
    Control, Fall, Leg, Liftoff, Polar, Stance, StanceEngine, StanceSample, StanceSamples, WarmStart, T_STANCE_MAX,
};
use crate::hybrid::lanes::{LaneFamily, Lanes};
use crate::hybrid::{solve, Direction, GuardSpec, NoObserver, Phase, PhaseEnd, SampleEvery, Settings};
use crate::real::{Dual, Real};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slip {
    pub leg: Leg,
}

/// The stance phase of a SLIP leg with an optional hip torque tau(t), in Cartesian coordinates
/// relative to the toe: state [p_y, p_z, pdot_y, pdot_z].
pub struct SlipStance<T: TorqueLaw> {
    pub k: f64,
    pub c: f64,
    pub torque: T,
}

/// A hip torque tau(t) over the stance.
pub trait TorqueLaw {
    fn at(&self, t: f64) -> f64;
}

impl<F: Fn(f64) -> f64> TorqueLaw for F {
    fn at(&self, t: f64) -> f64 {
        self(t)
    }
}

/// The hip torques of the integrated stances: none (SLIP, dissipative SLIP) or TD-SLIP's
/// tau0 (1 - t/t_f), applied beyond t_f too (td_slip.rs says why).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum StanceTorque {
    #[default]
    None,
    Linear {
        tau0: f64,
        t_f: f64,
    },
}

impl TorqueLaw for StanceTorque {
    #[inline(always)]
    fn at(&self, t: f64) -> f64 {
        match *self {
            StanceTorque::None => 0.0,
            StanceTorque::Linear { tau0, t_f } => tau0 * (1.0 - t / t_f),
        }
    }
}

/// The SLIP-type stances of one leg (k, c) as a lane family: lanes differ in their torque.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlipFamily {
    pub k: f64,
    pub c: f64,
}

impl SlipFamily {
    pub fn of(leg: Leg) -> Self {
        Self { k: leg.k, c: leg.c }
    }
    /// The torque of every lane at its time t, as [`StanceTorque::at`] computes it.
    #[inline(always)]
    fn torques<const W: usize>(p: &[StanceTorque; W], t: Lanes<W>) -> Lanes<W> {
        let (mut tau0, mut t_f, mut on) = ([0.0; W], [1.0; W], [false; W]);
        for l in 0..W {
            if let StanceTorque::Linear { tau0: a, t_f: b } = p[l] {
                (tau0[l], t_f[l], on[l]) = (a, b, true);
            }
        }
        if !on.iter().any(|&o| o) {
            return Lanes::splat(0.0); // no torque in any lane: skip the division
        }
        let linear = Lanes(tau0) * (Lanes::splat(1.0) - t / Lanes(t_f));
        let mut tau = [0.0; W];
        for l in 0..W {
            tau[l] = if on[l] { linear.0[l] } else { 0.0 };
        }
        Lanes(tau)
    }
}

impl LaneFamily<4, 2> for SlipFamily {
    type Params = StanceTorque;
    type Phase = SlipStance<StanceTorque>;
    fn phase(&self, p: &StanceTorque) -> Self::Phase {
        SlipStance { k: self.k, c: self.c, torque: *p }
    }
    #[inline(always)]
    fn derivative<const W: usize>(&self, p: &[StanceTorque; W], t: Lanes<W>, x: &[Lanes<W>; 4]) -> [Lanes<W>; 4] {
        slip_rhs(self.k, self.c, Self::torques(p, t), x)
    }
    #[inline(always)]
    fn guards<const W: usize>(&self, _p: &[StanceTorque; W], _t: Lanes<W>, x: &[Lanes<W>; 4]) -> [Lanes<W>; 2] {
        [leg_force(self.k, self.c, x).0, x[1]]
    }
}

/// The stance's guards.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlipGuard {
    /// The leg force falls through zero.
    Liftoff,
    /// The body reaches the toe's height.
    Fall,
}

/// Leg force F = k (1 - r) - c rdot and 1/r (one square root, one division), generic over the
/// scalar so that dual numbers carry the variational equations through it.
#[inline(always)]
fn leg_force<R: Real>(k: f64, c: f64, x: &[R; 4]) -> (R, R) {
    let r = (x[0] * x[0] + x[1] * x[1]).sqrt();
    let inv_r = R::constant(1.0) / r;
    let rd = (x[0] * x[2] + x[1] * x[3]) * inv_r;
    ((R::constant(1.0) - r).scale(k) - rd.scale(c), inv_r)
}

/// The stance vector field (paper 2, eqs. 5-6 in Cartesian form) with hip torque `tau`.
#[inline(always)]
fn slip_rhs<R: Real>(k: f64, c: f64, tau: R, x: &[R; 4]) -> [R; 4] {
    let (f, inv_r) = leg_force(k, c, x);
    let radial = f * inv_r;
    let tangential = tau * inv_r * inv_r;
    [x[2], x[3], radial * x[0] - tangential * x[1], radial * x[1] + tangential * x[0] - R::constant(1.0)]
}

impl<T: TorqueLaw> Phase<4, 2> for SlipStance<T> {
    type Guard = SlipGuard;
    const GUARDS: [SlipGuard; 2] = [SlipGuard::Liftoff, SlipGuard::Fall];
    #[inline]
    fn derivative(&self, t: f64, x: &[f64; 4]) -> [f64; 4] {
        slip_rhs(self.k, self.c, self.torque.at(t), x)
    }
    #[inline]
    fn guards(&self, _t: f64, x: &[f64; 4]) -> [f64; 2] {
        [leg_force(self.k, self.c, x).0, x[1]]
    }
    fn guard_specs(&self) -> [GuardSpec; 2] {
        [GuardSpec::terminal(Direction::Falling), GuardSpec::terminal(Direction::Falling)]
    }
}

fn cartesian(x: &Polar) -> [f64; 4] {
    let b = to_cartesian(x, 0.0, 0.0);
    [b.y, b.z, b.ydot, b.zdot]
}

fn polar(x: &[f64; 4]) -> Polar {
    to_polar(&Cartesian { y: x[0], z: x[1], ydot: x[2], zdot: x[3] }, 0.0, 0.0)
}

/// Integrates a SLIP-type stance from touchdown to liftoff, sampled if asked.
pub(crate) fn integrate_stance<T: TorqueLaw>(
    phase: &SlipStance<T>,
    x_td: Polar,
    settings: &Settings,
    samples: Option<&mut StanceSamples>,
) -> Result<Liftoff, Fall> {
    let x0 = cartesian(&x_td);
    let end = match samples {
        None => solve(phase, 0.0, x0, T_STANCE_MAX, settings, &mut NoObserver)?,
        Some(out) => {
            let (dt, list) = (out.dt, &mut out.samples);
            let mut sampler = SampleEvery::new(0.0, dt, 0, |t, x: &[f64; 4]| {
                list.push(StanceSample { t, x: polar(x), torque: phase.torque.at(t), dr_act: 0.0 })
            });
            let end = solve(phase, 0.0, x0, T_STANCE_MAX, settings, &mut sampler)?;
            if let PhaseEnd::Event(e) = &end {
                out.samples.push(StanceSample { t: e.t, x: polar(&e.x), torque: phase.torque.at(e.t), dr_act: 0.0 });
            }
            end
        }
    };
    liftoff_of(end)
}

/// The same stance (unsampled) on a batch engine: in a lane, or at once.
pub(crate) async fn integrate_stance_on(
    engine: StanceEngine<'_>,
    leg: Leg,
    torque: StanceTorque,
    x_td: Polar,
    settings: &Settings,
) -> Result<Liftoff, Fall> {
    liftoff_of(engine.integrate(SlipFamily::of(leg), torque, 0.0, cartesian(&x_td), T_STANCE_MAX, settings).await?)
}

fn liftoff_of(end: PhaseEnd<4, SlipGuard>) -> Result<Liftoff, Fall> {
    match end {
        PhaseEnd::Event(e) => match e.guard {
            SlipGuard::Liftoff => Ok(Liftoff { t: e.t, x: polar(&e.x) }),
            SlipGuard::Fall => Err(super::stance_fall(&polar(&e.x))),
        },
        PhaseEnd::TimeLimit { .. } => Err(Fall::NoLiftoff { t_max: T_STANCE_MAX }),
    }
}

impl Stance for Slip {
    fn leg(&self) -> Leg {
        self.leg
    }
    fn stance(
        &self,
        x_td: Polar,
        _control: &Control,
        settings: &Settings,
        samples: Option<&mut StanceSamples>,
    ) -> Result<Liftoff, Fall> {
        let phase = SlipStance { k: self.leg.k, c: self.leg.c, torque: StanceTorque::None };
        integrate_stance(&phase, x_td, settings, samples)
    }
    fn integrated(&self) -> bool {
        true
    }
    async fn stance_on(
        &self,
        engine: StanceEngine<'_>,
        x_td: Polar,
        _control: &Control,
        settings: &Settings,
        _warm: &mut WarmStart,
    ) -> Result<Liftoff, Fall> {
        integrate_stance_on(engine, self.leg, StanceTorque::None, x_td, settings).await
    }
}

/// The SLIP stance with its variational equations (docs/sensitivities.md): the state x in
/// Cartesian coordinates about the toe and its sensitivity S = dx/dp to four parameters, stored
/// column by column after x: two directions of the touchdown state, the torque's tau0 and its
/// t_f, for the torque tau(t) = tau0 (1 - t/t_f) (tau0 = 0: SLIP and dissipative SLIP). The
/// products J S and df/dp come from one evaluation of the vector field on dual numbers. The
/// integrator's error control covers x and S alike.
pub(crate) struct SlipVariational {
    pub k: f64,
    pub c: f64,
    pub tau0: f64,
    pub t_f: f64,
}

/// Parameters of `SlipVariational`: two touchdown directions, tau0, t_f.
pub(crate) const P: usize = 4;
const NV: usize = 4 + 4 * P;

impl SlipVariational {
    fn duals(x: &[f64; NV]) -> [Dual<P>; 4] {
        std::array::from_fn(|i| Dual { v: x[i], d: std::array::from_fn(|j| x[4 + 4 * j + i]) })
    }
    fn torque(&self, t: f64) -> Dual<P> {
        Dual {
            v: self.tau0 * (1.0 - t / self.t_f),
            d: [0.0, 0.0, 1.0 - t / self.t_f, self.tau0 * t / (self.t_f * self.t_f)],
        }
    }
}

impl Phase<NV, 2> for SlipVariational {
    type Guard = SlipGuard;
    const GUARDS: [SlipGuard; 2] = [SlipGuard::Liftoff, SlipGuard::Fall];
    fn derivative(&self, t: f64, x: &[f64; NV]) -> [f64; NV] {
        let f = slip_rhs(self.k, self.c, self.torque(t), &Self::duals(x));
        std::array::from_fn(|n| if n < 4 { f[n].v } else { f[(n - 4) % 4].d[(n - 4) / 4] })
    }
    fn guards(&self, _t: f64, x: &[f64; NV]) -> [f64; 2] {
        let p = [x[0], x[1], x[2], x[3]];
        [leg_force(self.k, self.c, &p).0, x[1]]
    }
    fn guard_specs(&self) -> [GuardSpec; 2] {
        [GuardSpec::terminal(Direction::Falling), GuardSpec::terminal(Direction::Falling)]
    }
}

/// A liftoff with its first-order sensitivities to the parameters p of `SlipVariational`: the
/// Cartesian state about the toe, d(state)/dp_j and d(t_lo)/dp_j, the liftoff time's own
/// dependence included (the saltation of the liftoff guard).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiftoffSensitivity<const Q: usize> {
    pub t: f64,
    pub x: [f64; 4],
    /// dx[i]/dp_j.
    pub dx: [[f64; Q]; 4],
    pub dt: [f64; Q],
}

/// The state, d(state)/dp at fixed time and the rate d(state)/dt at an event with guard value
/// `g` (as a function of the state), to the total derivatives through the event time:
/// dt/dp = -(dg/dp) / (dg/dt), dx/dp = dx/dp|_t + xdot dt/dp.
pub fn through_event<const Q: usize>(
    t: f64,
    x: [f64; 4],
    dx: [[f64; Q]; 4],
    xdot: [f64; 4],
    guard: impl Fn(&[Dual<Q>; 4]) -> Dual<Q>,
    guard_rate: impl Fn(&[Dual<1>; 4]) -> Dual<1>,
) -> LiftoffSensitivity<Q> {
    let g_p = guard(&std::array::from_fn(|i| Dual { v: x[i], d: dx[i] }));
    let g_t = guard_rate(&std::array::from_fn(|i| Dual { v: x[i], d: [xdot[i]] })).d[0];
    let dt: [f64; Q] = std::array::from_fn(|j| -g_p.d[j] / g_t);
    let dx = std::array::from_fn(|i| std::array::from_fn(|j| dx[i][j] + xdot[i] * dt[j]));
    LiftoffSensitivity { t, x, dx, dt }
}

/// Integrates the stance with its variational equations from touchdown (`x_td` polar, r = 1)
/// with the initial sensitivities `s0` (Cartesian, columns: two touchdown directions; tau0 and
/// t_f start at zero), to liftoff with the sensitivities through the liftoff time.
pub(crate) fn stance_sensitivity(
    phase: &SlipVariational,
    x_td: Polar,
    s0: [[f64; 2]; 4],
    settings: &Settings,
) -> Result<LiftoffSensitivity<P>, Fall> {
    let c0 = cartesian(&x_td);
    let mut x0 = [0.0; NV];
    x0[..4].copy_from_slice(&c0);
    for (i, row) in s0.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            x0[4 + 4 * j + i] = *v;
        }
    }
    let e = match solve(phase, 0.0, x0, T_STANCE_MAX, settings, &mut NoObserver)? {
        PhaseEnd::Event(e) if e.guard == SlipGuard::Liftoff => e,
        PhaseEnd::Event(e) => return Err(super::stance_fall(&polar(&[e.x[0], e.x[1], e.x[2], e.x[3]]))),
        PhaseEnd::TimeLimit { .. } => return Err(Fall::NoLiftoff { t_max: T_STANCE_MAX }),
    };
    let x = [e.x[0], e.x[1], e.x[2], e.x[3]];
    let dx = std::array::from_fn(|i| std::array::from_fn(|j| e.x[4 + 4 * j + i]));
    let xdot = slip_rhs(phase.k, phase.c, phase.tau0 * (1.0 - e.t / phase.t_f), &x);
    let (k, c) = (phase.k, phase.c);
    Ok(through_event(e.t, x, dx, xdot, |y| leg_force(k, c, y).0, |y| leg_force(k, c, y).0))
}

//! The one hybrid driver (Drake's `Simulator` loop with witness functions and events, SciML's
//! condition + `affect!`): a system names its modes, integrates each mode's flow with
//! [`Flow::run`] (or in closed form), and says what each guard does when it fires: a reset of
//! the state and a switch to another mode ([`Jump::To`]), or a terminal outcome of its own
//! ([`Jump::Stop`]). [`simulate`] runs the loop: the budget in jumps and simulated time, the
//! chattering (Zeno) guard across switches, and a typed [`Return`].

use super::{dop853::Dop853Dense, dopri5::Dopri5Dense};
use super::{solve, ChatterMonitor, EngineError, Observer, Phase, PhaseEnd, Settings};

/// What a fired guard does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Jump<M, S> {
    /// The reset has been applied to the state: go on in mode `M`.
    To(M),
    /// The run is over with the system's outcome `S` (an apex reached, a fall, ...).
    Stop(S),
}

/// Why [`simulate`] returned (Drake's `ReturnReason`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Return<S, M, const N: usize> {
    /// A guard's effect stopped the run.
    Stopped { outcome: S, t: f64, x: [f64; N] },
    /// The simulated time ran out in mode `mode`.
    TimeLimit { mode: M, t: f64, x: [f64; N] },
    /// The budget of `max_jumps` mode switches ran out in mode `mode`.
    JumpLimit { mode: M, t: f64, x: [f64; N], jumps: usize },
}

/// A hybrid system over the state `[f64; N]`.
pub trait Hybrid<const N: usize> {
    /// The discrete mode, with whatever the flow depends on (an impact instance, a torque, ...).
    type Mode: Copy;
    /// The named guards of every mode (usually an enum wrapping each phase's own guard enum).
    type Guard: Copy + core::fmt::Debug;
    /// The system's terminal outcomes.
    type Outcome;
    /// The system's failures; engine failures convert into it.
    type Error: From<EngineError>;
    /// Integrates `mode`'s flow: builds its phase and observer and calls [`Flow::run`] (renaming
    /// the phase's guard into `Self::Guard`), or computes the crossing in closed form.
    fn flow(&mut self, mode: &Self::Mode, flow: Flow<'_, N>) -> Result<PhaseEnd<N, Self::Guard>, Self::Error>;
    /// The effect of `guard`, fired at `t` in `mode`: reset `x` in place and say what follows.
    fn jump(
        &mut self,
        mode: &Self::Mode,
        guard: Self::Guard,
        t: f64,
        x: &mut [f64; N],
    ) -> Result<Jump<Self::Mode, Self::Outcome>, Self::Error>;
}

/// One mode's integration from `(t, x)` until `t_end`, with the run's settings.
#[derive(Debug, Clone, Copy)]
pub struct Flow<'s, const N: usize> {
    pub t: f64,
    pub x: [f64; N],
    pub t_end: f64,
    pub settings: &'s Settings,
}

impl<const N: usize> Flow<'_, N> {
    /// Integrates `phase` with the method the settings name, watched by `observer`.
    pub fn run<P, O, const G: usize>(&self, phase: &P, observer: &mut O) -> Result<PhaseEnd<N, P::Guard>, EngineError>
    where
        P: Phase<N, G>,
        O: Observer<N, Dop853Dense<N>, P::Guard> + Observer<N, Dopri5Dense<N>, P::Guard>,
    {
        solve(phase, self.t, self.x, self.t_end, self.settings, observer)
    }
}

/// The limits of one simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Simulated time at which the run stops ([`Return::TimeLimit`]).
    pub t_end: f64,
    /// Mode switches before [`Return::JumpLimit`].
    pub max_jumps: usize,
}

/// Runs `system` from `(t0, x0)` in `mode`: flow, jump, flow, ... until a guard's effect stops
/// it or a limit is reached. More than `settings.chatter_events` switches within
/// `settings.chatter_window` is [`EngineError::Chattering`].
pub fn simulate<H: Hybrid<N>, const N: usize>(
    system: &mut H,
    mut mode: H::Mode,
    t0: f64,
    x0: [f64; N],
    limits: Limits,
    settings: &Settings,
) -> Result<Return<H::Outcome, H::Mode, N>, H::Error> {
    let mut chatter = ChatterMonitor::new(settings.chatter_events, settings.chatter_window);
    let (mut t, mut x) = (t0, x0);
    let mut jumps = 0usize;
    loop {
        if jumps >= limits.max_jumps {
            return Ok(Return::JumpLimit { mode, t, x, jumps });
        }
        let flow = Flow { t, x, t_end: limits.t_end, settings };
        match system.flow(&mode, flow)? {
            PhaseEnd::TimeLimit { t, x } => return Ok(Return::TimeLimit { mode, t, x }),
            PhaseEnd::Event(e) => {
                (t, x) = (e.t, e.x);
                chatter.record(t)?;
                jumps += 1;
                match system.jump(&mode, e.guard, t, &mut x)? {
                    Jump::To(next) => mode = next,
                    Jump::Stop(outcome) => return Ok(Return::Stopped { outcome, t, x }),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hybrid::{Direction, GuardSpec, MethodKind, NoObserver};

    /// A ball bouncing on the floor with restitution `e`: state [z, zdot], one mode, one guard
    /// (impact: z falling through 0) whose reset is zdot -> -e zdot.
    struct Ball {
        e: f64,
        impacts: Vec<f64>,
    }

    #[derive(Debug, Clone, Copy, PartialEq)]
    enum BallGuard {
        Impact,
    }

    struct Fall;
    impl Phase<2, 1> for Fall {
        type Guard = BallGuard;
        const GUARDS: [BallGuard; 1] = [BallGuard::Impact];
        fn derivative(&self, _t: f64, x: &[f64; 2]) -> [f64; 2] {
            [x[1], -1.0]
        }
        fn guards(&self, _t: f64, x: &[f64; 2]) -> [f64; 1] {
            [x[0]]
        }
        fn guard_specs(&self) -> [GuardSpec; 1] {
            [GuardSpec::terminal(Direction::Falling)]
        }
    }

    impl Hybrid<2> for Ball {
        type Mode = ();
        type Guard = BallGuard;
        type Outcome = ();
        type Error = EngineError;
        fn flow(&mut self, _: &(), flow: Flow<'_, 2>) -> Result<PhaseEnd<2, BallGuard>, EngineError> {
            flow.run(&Fall, &mut NoObserver)
        }
        fn jump(&mut self, _: &(), _: BallGuard, t: f64, x: &mut [f64; 2]) -> Result<Jump<(), ()>, EngineError> {
            self.impacts.push(t);
            (x[0], x[1]) = (0.0, -self.e * x[1]);
            Ok(Jump::To(()))
        }
    }

    /// Dropped from z = 1/2 (g = 1): first impact at t_1 = 1, then flights of 2 e^k, so
    /// t_n = 1 + 2 (e + ... + e^(n-1)).
    fn impact_time(e: f64, n: usize) -> f64 {
        1.0 + (1..n).map(|k| 2.0 * e.powi(k as i32)).sum::<f64>()
    }

    #[test]
    fn bouncing_ball_impacts_are_located_at_the_closed_form_times_by_either_method() {
        for method in [MethodKind::Dop853, MethodKind::Dopri5] {
            let s = Settings { method, ..Settings::with_tolerance(1e-12, 1e-12) };
            let mut ball = Ball { e: 0.8, impacts: Vec::new() };
            let r = simulate(&mut ball, (), 0.0, [0.5, 0.0], Limits { t_end: 6.0, max_jumps: 100 }, &s).unwrap();
            assert!(matches!(r, Return::TimeLimit { t, .. } if t == 6.0), "{r:?}");
            let worst =
                ball.impacts.iter().enumerate().map(|(i, t)| (t - impact_time(0.8, i + 1)).abs()).fold(0.0, f64::max);
            assert!(
                ball.impacts.len() >= 3 && worst < 1e-10,
                "{method:?}: {} impacts, worst {worst:e}",
                ball.impacts.len()
            );
        }
    }

    #[test]
    fn the_jump_budget_ends_in_a_typed_return() {
        let mut ball = Ball { e: 0.8, impacts: Vec::new() };
        let s = Settings::default();
        let r = simulate(&mut ball, (), 0.0, [0.5, 0.0], Limits { t_end: 100.0, max_jumps: 4 }, &s).unwrap();
        assert!(matches!(r, Return::JumpLimit { jumps: 4, .. }), "{r:?}");
        assert_eq!(ball.impacts.len(), 4);
    }

    /// With e = 1/2 the impacts accumulate at t = 3 (Zeno): the chatter guard across switches
    /// stops the run with a typed error before t = 3, never a hang.
    #[test]
    fn zeno_bouncing_is_a_chattering_error() {
        let mut ball = Ball { e: 0.5, impacts: Vec::new() };
        let s = Settings { chatter_events: 10, chatter_window: 1e-3, ..Settings::default() };
        let r = simulate(&mut ball, (), 0.0, [0.5, 0.0], Limits { t_end: 10.0, max_jumps: usize::MAX }, &s);
        match r {
            Err(EngineError::Chattering { t, .. }) => assert!(t < 3.0 && t > 2.99, "t = {t}"),
            other => panic!("expected chattering, got {other:?} after {} impacts", ball.impacts.len()),
        }
    }
}

//! The hybrid-dynamics engine: continuous phases with guards (witness functions with a crossing
//! direction), integrated by an adaptive method with dense output; every guard crossing is located
//! by root finding on the dense output.
//!
//! A model supplies a [`Phase`] (vector field and guards) per continuous mode, and composes
//! phases with its own reset maps (see `models`). Closed-form phases (ballistic flight, the
//! MD-SLIP stance) bypass the integrator and use [`root::brent`] directly on their formulas.
//! The integrator is generic over [`Method`], so a stiff method for compliant ground plugs in
//! beside [`dopri5::Dopri5`] without changing phases or event location.

pub mod dop853;
pub mod dopri5;
pub mod driver;
mod error;
pub mod lanes;
pub mod observe;
pub mod root;

pub use driver::{simulate, Flow, Hybrid, Jump, Return};
pub use error::EngineError;

/// The direction in which a guard must cross zero to fire.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// From negative to non-negative.
    Rising,
    /// From positive to non-positive.
    Falling,
    /// Either way.
    Either,
}

/// How a guard acts when it fires.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GuardSpec {
    pub direction: Direction,
    /// A terminal guard ends the phase; a non-terminal one is reported and integration goes on.
    pub terminal: bool,
}

impl GuardSpec {
    pub const fn terminal(direction: Direction) -> Self {
        Self { direction, terminal: true }
    }
    pub const fn observe(direction: Direction) -> Self {
        Self { direction, terminal: false }
    }
    /// Does the change from `a` to `b` cross zero in this guard's direction?
    #[inline]
    pub fn crosses(&self, a: f64, b: f64) -> bool {
        let rising = a < 0.0 && b >= 0.0;
        let falling = a > 0.0 && b <= 0.0;
        match self.direction {
            Direction::Rising => rising,
            Direction::Falling => falling,
            Direction::Either => rising || falling,
        }
    }
}

/// One continuous mode of a hybrid system with an `N`-dimensional state and `G` guards.
///
/// Each phase names its guards (`Guard`, usually an enum of the phase's own, in the papers'
/// words: touchdown, liftoff, apex, ...); `GUARDS[i]` is the name of the i-th witness value of
/// [`Phase::guards`]. Events carry the name, so no guard index leaves the phase.
pub trait Phase<const N: usize, const G: usize> {
    type Guard: Copy + core::fmt::Debug + PartialEq;
    /// The name of each guard, in the order of [`Phase::guards`].
    const GUARDS: [Self::Guard; G];
    fn derivative(&self, t: f64, x: &[f64; N]) -> [f64; N];
    fn guards(&self, t: f64, x: &[f64; N]) -> [f64; G];
    fn guard_specs(&self) -> [GuardSpec; G];
}

/// Dense output of one accepted step.
pub trait Dense<const N: usize>: Copy {
    fn t_start(&self) -> f64;
    fn t_end(&self) -> f64;
    fn eval(&self, t: f64) -> [f64; N];
}

/// The result of one attempted step.
#[derive(Debug, Clone, Copy)]
pub struct Trial<const N: usize> {
    pub x_new: [f64; N],
    /// Scaled error norm: accept when <= 1; infinite when the step produced non-finite values.
    pub err: f64,
}

/// A one-step method with error estimate and dense output. The method keeps the stages of its
/// last trial, so that dense output is built only for the steps that need it (an event inside
/// the step, or an observer that samples).
pub trait Method<const N: usize>: Default {
    type Dense: Dense<N>;
    /// Exponent of the error estimate in h (the controller uses err^(-1/ORDER)).
    const ORDER: f64;
    /// err^(-1/ORDER), the step-size factor before safety and limits.
    #[inline]
    fn err_power(err: f64) -> f64 {
        err.powf(-1.0 / Self::ORDER)
    }
    fn reset(&mut self);
    fn try_step<P: Phase<N, G>, const G: usize>(
        &mut self,
        phase: &P,
        t: f64,
        x: &[f64; N],
        h: f64,
        rtol: f64,
        atol: f64,
    ) -> Trial<N>;
    /// The derivatives at both ends of the last trial step (for cheap Hermite guard scans).
    fn end_slopes(&self) -> (&[f64; N], &[f64; N]);
    /// Dense output over the last trial step.
    fn dense<P: Phase<N, G>, const G: usize>(&mut self, phase: &P) -> Self::Dense;
}

/// The stages of an explicit Runge-Kutta method's last trial, kept for dense output, with the
/// first stage reused from the previous trial (first same as last) where possible.
#[derive(Debug, Clone)]
pub(crate) struct RkStages<const N: usize, const S: usize> {
    pub t: f64,
    pub h: f64,
    pub x: [f64; N],
    pub x_new: [f64; N],
    pub k: [[f64; N]; S],
    /// Whether k[last] = f(t + h, x_new) may serve as the first stage of the next trial.
    pub fsal: bool,
}

impl<const N: usize, const S: usize> Default for RkStages<N, S> {
    fn default() -> Self {
        Self { t: f64::NAN, h: 0.0, x: [0.0; N], x_new: [0.0; N], k: [[0.0; N]; S], fsal: false }
    }
}

impl<const N: usize, const S: usize> RkStages<N, S> {
    /// Starts a trial from (t, x) with step h: k[0] = f(t, x), taken from the end of the last
    /// accepted trial (stage `last`) or from the start of a rejected one when it is the same point.
    #[inline]
    pub fn begin<P: Phase<N, G>, const G: usize>(&mut self, phase: &P, t: f64, x: &[f64; N], h: f64, last: usize) {
        if self.fsal && self.t + self.h == t && self.x_new == *x {
            self.k[0] = self.k[last];
        } else if !(self.t == t && self.x == *x) {
            self.k[0] = phase.derivative(t, x);
        }
        self.t = t;
        self.h = h;
        self.x = *x;
    }
}

pub use observe::{EventLog, NoObserver, Observer, OnStep, SampleEvery};

/// Cubic Hermite interpolation between (x0, f0) and (x1, f1) over a step h, at fraction s;
/// generic over the scalar so that lanes ([`lanes::Lanes`]) interpolate with the same arithmetic.
#[inline(always)]
pub(crate) fn hermite<R: crate::real::Real, const N: usize>(
    x0: &[R; N],
    f0: &[R; N],
    x1: &[R; N],
    f1: &[R; N],
    h: R,
    s: f64,
) -> [R; N] {
    let (s2, s3) = (s * s, s * s * s);
    let (h00, h10, h01, h11) = (2.0 * s3 - 3.0 * s2 + 1.0, s3 - 2.0 * s2 + s, -2.0 * s3 + 3.0 * s2, s3 - s2);
    let c = R::constant;
    std::array::from_fn(|i| c(h00) * x0[i] + c(h10) * h * f0[i] + c(h01) * x1[i] + c(h11) * h * f1[i])
}

/// The integration method of every integrated phase (chosen per run, never per step).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MethodKind {
    /// Dormand-Prince 8(5,3) with 7th-order dense output: the default (docs/integrator.md).
    #[default]
    Dop853,
    /// Dormand-Prince 5(4) with 4th-order dense output.
    Dopri5,
}

/// Integration settings. Defaults: DOP853, rtol = atol = 1e-12, events located to 1e-14.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    pub method: MethodKind,
    pub rtol: f64,
    pub atol: f64,
    /// Initial step; `None` picks one from the vector field (Hairer's heuristic).
    pub h_initial: Option<f64>,
    /// Largest step allowed.
    pub h_max: f64,
    /// A step below `h_min_rel * max(1, |t|)` is a step-size collapse.
    pub h_min_rel: f64,
    pub max_steps: usize,
    /// Width of the final bracket around a located event.
    pub event_tol: f64,
    /// Guards are also checked at this many interior points of each step's dense output, so that
    /// a guard crossing twice inside one step is not missed.
    pub guard_samples: usize,
    /// Chattering: more than `chatter_events` events within `chatter_window` is an error.
    pub chatter_events: usize,
    pub chatter_window: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            method: MethodKind::Dop853,
            rtol: 1e-12,
            atol: 1e-12,
            h_initial: None,
            h_max: f64::INFINITY,
            h_min_rel: 1e-14,
            max_steps: 1_000_000,
            event_tol: 1e-14,
            guard_samples: 4,
            chatter_events: 100,
            chatter_window: 1e-6,
        }
    }
}

impl Settings {
    pub fn with_tolerance(rtol: f64, atol: f64) -> Self {
        Self { rtol, atol, ..Self::default() }
    }
}

/// Integrates `phase` with the method that `settings.method` names (see [`integrate`]). The one
/// place that turns the run-time choice into a concrete, statically dispatched method.
pub fn solve<P, O, const N: usize, const G: usize>(
    phase: &P,
    t0: f64,
    x0: [f64; N],
    t_end: f64,
    settings: &Settings,
    observer: &mut O,
) -> Result<PhaseEnd<N, P::Guard>, EngineError>
where
    P: Phase<N, G>,
    O: Observer<N, dop853::Dop853Dense<N>, P::Guard> + Observer<N, dopri5::Dopri5Dense<N>, P::Guard>,
{
    match settings.method {
        MethodKind::Dop853 => integrate::<dop853::Dop853<N>, P, O, N, G>(phase, t0, x0, t_end, settings, observer),
        MethodKind::Dopri5 => integrate::<dopri5::Dopri5<N>, P, O, N, G>(phase, t0, x0, t_end, settings, observer),
    }
}

/// A located guard crossing: the guard's name (see [`Phase::Guard`]), its time and the state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event<const N: usize, K> {
    pub guard: K,
    pub t: f64,
    pub x: [f64; N],
}

impl<const N: usize, K> Event<N, K> {
    /// The same crossing under another name (a phase's guard inside a system's event enum).
    pub fn named<L>(self, f: impl FnOnce(K) -> L) -> Event<N, L> {
        Event { guard: f(self.guard), t: self.t, x: self.x }
    }
}

/// How a phase ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PhaseEnd<const N: usize, K> {
    /// A terminal guard fired.
    Event(Event<N, K>),
    /// `t_end` was reached without a terminal event.
    TimeLimit { t: f64, x: [f64; N] },
}

impl<const N: usize, K> PhaseEnd<N, K> {
    /// The same end with the guard renamed (see [`Event::named`]).
    pub fn named<L>(self, f: impl FnOnce(K) -> L) -> PhaseEnd<N, L> {
        match self {
            PhaseEnd::Event(e) => PhaseEnd::Event(e.named(f)),
            PhaseEnd::TimeLimit { t, x } => PhaseEnd::TimeLimit { t, x },
        }
    }
}

/// Counts events in a sliding time window: more than `max` within `window` is chattering
/// (Zeno behaviour). Used inside a phase for its events and by [`simulate`] across phase
/// switches.
#[derive(Debug, Clone, Copy)]
pub struct ChatterMonitor {
    max: usize,
    window: f64,
    // Ring of the last `RING` event times (the window check needs only the oldest of `max`).
    times: [f64; Self::RING],
    count: usize,
}

impl ChatterMonitor {
    const RING: usize = 128;
    pub fn new(max: usize, window: f64) -> Self {
        Self { max: max.clamp(1, Self::RING - 1), window, times: [f64::NEG_INFINITY; Self::RING], count: 0 }
    }
    /// Records an event at `t`; errors when it is the `max + 1`-th within the window.
    pub fn record(&mut self, t: f64) -> Result<(), EngineError> {
        self.times[self.count % Self::RING] = t;
        self.count += 1;
        if self.count > self.max {
            let oldest = self.times[(self.count - 1 - self.max) % Self::RING];
            if t - oldest <= self.window {
                return Err(EngineError::Chattering { t, count: self.max + 1, window: self.window });
            }
        }
        Ok(())
    }
}

/// Integrates `phase` from `(t0, x0)` until a terminal guard fires or `t_end` is reached.
///
/// Guards are checked at the end of every accepted step and at `guard_samples - 1` interior
/// points of a cubic Hermite interpolant; where a guard crosses in its direction, the step's
/// dense output is built and the crossing located on it with Brent's method to `event_tol`.
/// Guards that are exactly zero at `t0` do not fire there. The step logic is [`Stepper`]'s, which
/// the lane-batched integrator ([`lanes`]) shares: both take bit-identical steps.
pub fn integrate<M, P, O, const N: usize, const G: usize>(
    phase: &P,
    t0: f64,
    x0: [f64; N],
    t_end: f64,
    settings: &Settings,
    observer: &mut O,
) -> Result<PhaseEnd<N, P::Guard>, EngineError>
where
    M: Method<N>,
    P: Phase<N, G>,
    O: Observer<N, M::Dense, P::Guard>,
{
    let mut method = M::default();
    let mut st = Stepper::start(phase, t0, x0, t_end, settings, M::ORDER)?;
    while let Some(h_try) = st.propose(settings)? {
        let trial = method.try_step(phase, st.t, &st.x, h_try, settings.rtol, settings.atol);
        let power = M::err_power(trial.err);
        if trial.err > 1.0 {
            st.reject(trial.err, power, settings)?;
            continue;
        }
        let t_new = st.t_new();
        let g_new = phase.guards(t_new, &trial.x_new);
        let (f0, f1) = method.end_slopes();
        let crossed = st.crosses(&g_new) || st.crosses_inside(phase, &trial.x_new, f0, f1, settings.guard_samples);
        let dense = || method.dense(phase);
        if let Some(end) = st.accept::<M, P, O>(phase, trial, power, g_new, crossed, dense, settings, observer)? {
            return Ok(end);
        }
    }
    Ok(st.time_limit())
}

/// The step-size control and event logic of [`integrate`] for one trajectory: the state, the
/// guards at it, the next step and the chatter monitor. The scalar integrator and every lane of
/// the lane-batched one ([`lanes::LaneIntegrator`]) drive the same `Stepper`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Stepper<const N: usize, const G: usize> {
    pub t: f64,
    pub x: [f64; N],
    pub g: [f64; G],
    specs: [GuardSpec; G],
    h: f64,
    h_try: f64,
    last: bool,
    steps: usize,
    t_end: f64,
    chatter: ChatterMonitor,
}

impl<const N: usize, const G: usize> Stepper<N, G> {
    pub fn start<P: Phase<N, G>>(
        phase: &P,
        t0: f64,
        x0: [f64; N],
        t_end: f64,
        settings: &Settings,
        order: f64,
    ) -> Result<Self, EngineError> {
        check_finite(t0, &x0)?;
        let h = match settings.h_initial {
            Some(h) => h,
            None => initial_step(phase, t0, &x0, settings, order),
        }
        .min(settings.h_max);
        Ok(Self {
            t: t0,
            x: x0,
            g: phase.guards(t0, &x0),
            specs: phase.guard_specs(),
            h,
            h_try: h,
            last: false,
            steps: 0,
            t_end,
            chatter: ChatterMonitor::new(settings.chatter_events, settings.chatter_window),
        })
    }

    /// The next trial step from (t, x), `None` once t_end is reached.
    #[inline]
    pub fn propose(&mut self, settings: &Settings) -> Result<Option<f64>, EngineError> {
        if self.t >= self.t_end {
            return Ok(None);
        }
        self.steps += 1;
        if self.steps > settings.max_steps {
            return Err(EngineError::TooManySteps { t: self.t, max_steps: settings.max_steps });
        }
        self.last = self.t + self.h >= self.t_end;
        self.h_try = if self.last { self.t_end - self.t } else { self.h };
        Ok(Some(self.h_try))
    }

    /// The trial failed its error test (err > 1): a smaller step, or a collapse. `power` is the
    /// method's `err_power(err)`.
    #[inline]
    pub fn reject(&mut self, err: f64, power: f64, settings: &Settings) -> Result<(), EngineError> {
        let h_min = settings.h_min_rel * self.t.abs().max(1.0);
        let fac = if err.is_finite() { (0.9 * power).clamp(0.1, 0.9) } else { 0.1 };
        self.h = self.h_try * fac;
        if self.h < h_min {
            if err.is_finite() {
                return Err(EngineError::StepSizeCollapse { t: self.t, h: self.h, h_min });
            }
            return Err(EngineError::NonFinite { t: self.t });
        }
        Ok(())
    }

    /// The end of the trial step.
    #[inline]
    pub fn t_new(&self) -> f64 {
        if self.last {
            self.t_end
        } else {
            self.t + self.h_try
        }
    }

    /// Does a guard cross in its direction between the step's start and `g_new`?
    #[inline]
    pub fn crosses(&self, g_new: &[f64; G]) -> bool {
        crosses_any(&self.specs, &self.g, g_new)
    }

    /// Does a guard cross in its direction between the values `a` and `b`?
    #[inline]
    pub fn crosses_between(&self, a: &[f64; G], b: &[f64; G]) -> bool {
        crosses_any(&self.specs, a, b)
    }

    /// The cheap scan inside the step: guards at `n_sub - 1` interior points of the cubic Hermite
    /// interpolant between (x, f0) and (x_new, f1).
    pub fn crosses_inside<P: Phase<N, G>>(
        &self,
        phase: &P,
        x_new: &[f64; N],
        f0: &[f64; N],
        f1: &[f64; N],
        n_sub: usize,
    ) -> bool {
        if G == 0 || n_sub <= 1 {
            return false;
        }
        let (t, h) = (self.t, self.t_new() - self.t);
        let mut ga = self.g;
        for j in 1..n_sub {
            let s = j as f64 / n_sub as f64;
            let xs = hermite(&self.x, f0, x_new, f1, h, s);
            let gb = phase.guards(t + s * h, &xs);
            if crosses_any(&self.specs, &ga, &gb) {
                return true;
            }
            ga = gb;
        }
        false
    }

    /// Takes an accepted trial: locates the crossings on the dense output when `crossed` (the
    /// first terminal one ends the phase), reports the step to the observer, and moves on.
    #[allow(clippy::too_many_arguments)]
    pub fn accept<M, P, O>(
        &mut self,
        phase: &P,
        trial: Trial<N>,
        power: f64,
        g_new: [f64; G],
        crossed: bool,
        dense: impl FnOnce() -> M::Dense,
        settings: &Settings,
        observer: &mut O,
    ) -> Result<Option<PhaseEnd<N, P::Guard>>, EngineError>
    where
        M: Method<N>,
        P: Phase<N, G>,
        O: Observer<N, M::Dense, P::Guard>,
    {
        let (t, t_new) = (self.t, self.t_new());
        let dense = if crossed || O::WANTS_DENSE { Some(dense()) } else { None };
        if let (true, Some(dense)) = (crossed, &dense) {
            if let Some(end) = self.locate::<M, P, O>(phase, &trial, &g_new, dense, settings, observer)? {
                return Ok(Some(end));
            }
        }
        if let Some(dense) = &dense {
            observer.step(dense, t, t_new);
        }
        self.t = t_new;
        self.x = trial.x_new;
        check_finite(self.t, &self.x)?;
        self.g = g_new;
        let fac = if trial.err > 0.0 { (0.9 * power).clamp(0.2, 5.0) } else { 5.0 };
        self.h = (self.h_try * fac).min(settings.h_max);
        Ok(None)
    }

    /// Locates the crossings of an accepted step on its dense output, sub-interval by
    /// sub-interval; the first terminal one ends the phase (out of line: once per phase).
    #[inline(never)]
    fn locate<M, P, O>(
        &mut self,
        phase: &P,
        trial: &Trial<N>,
        g_new: &[f64; G],
        dense: &M::Dense,
        settings: &Settings,
        observer: &mut O,
    ) -> Result<Option<PhaseEnd<N, P::Guard>>, EngineError>
    where
        M: Method<N>,
        P: Phase<N, G>,
        O: Observer<N, M::Dense, P::Guard>,
    {
        let (t, t_new) = (self.t, self.t_new());
        let n_sub = settings.guard_samples.max(1);
        // Locate every crossing on the dense output, sub-interval by sub-interval.
        let mut ta = t;
        let mut ga = self.g;
        for j in 1..=n_sub {
            let (tb, xb, gb) = if j == n_sub {
                (t_new, trial.x_new, *g_new)
            } else {
                let tb = t + (t_new - t) * (j as f64) / (n_sub as f64);
                let xb = dense.eval(tb);
                (tb, xb, phase.guards(tb, &xb))
            };
            let mut crossings: [(f64, usize); G] = [(f64::INFINITY, usize::MAX); G];
            let mut n_cross = 0;
            for i in 0..G {
                if self.specs[i].crosses(ga[i], gb[i]) {
                    let tc =
                        root::brent(|s| phase.guards(s, &dense.eval(s))[i], ta, tb, ga[i], gb[i], settings.event_tol)
                            .ok_or(EngineError::EventLocation {
                            t: ta,
                            why: "guard has no sign change on the dense output",
                        })?;
                    crossings[n_cross] = (tc, i);
                    n_cross += 1;
                }
            }
            let cr = &mut crossings[..n_cross];
            cr.sort_by(|a, b| a.0.total_cmp(&b.0));
            for &(tc, i) in cr.iter() {
                let xc = if tc == tb { xb } else { dense.eval(tc) };
                let ev = Event { guard: P::GUARDS[i], t: tc, x: xc };
                self.chatter.record(tc)?;
                if self.specs[i].terminal {
                    observer.step(dense, t, tc);
                    return Ok(Some(PhaseEnd::Event(ev)));
                }
                observer.event(&ev);
            }
            ta = tb;
            ga = gb;
        }
        Ok(None)
    }

    pub fn time_limit<K>(&self) -> PhaseEnd<N, K> {
        PhaseEnd::TimeLimit { t: self.t, x: self.x }
    }
}

#[inline]
fn crosses_any<const G: usize>(specs: &[GuardSpec; G], a: &[f64; G], b: &[f64; G]) -> bool {
    (0..G).any(|i| specs[i].crosses(a[i], b[i]))
}

fn check_finite<const N: usize>(t: f64, x: &[f64; N]) -> Result<(), EngineError> {
    if x.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(EngineError::NonFinite { t })
    }
}

/// Hairer, Norsett & Wanner, Sect. II.4: a starting step from the sizes of x and f.
fn initial_step<P: Phase<N, G>, const N: usize, const G: usize>(
    phase: &P,
    t: f64,
    x: &[f64; N],
    s: &Settings,
    order: f64,
) -> f64 {
    let f0 = phase.derivative(t, x);
    let norm = |v: &[f64; N]| {
        let mut acc = 0.0;
        for i in 0..N {
            let sc = s.atol + s.rtol * x[i].abs();
            acc += (v[i] / sc).powi(2);
        }
        (acc / N as f64).sqrt()
    };
    let (d0, d1) = (norm(x), norm(&f0));
    let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
    let mut x1 = *x;
    for i in 0..N {
        x1[i] += h0 * f0[i];
    }
    let f1 = phase.derivative(t + h0, &x1);
    let mut df = [0.0; N];
    for i in 0..N {
        df[i] = f1[i] - f0[i];
    }
    let d2 = norm(&df) / h0;
    let h1 = if d1.max(d2) <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / d1.max(d2)).powf(1.0 / order) };
    (100.0 * h0).min(h1)
}

#[cfg(test)]
mod edge_tests;
#[cfg(test)]
mod tests;

/// Guard names 0, 1, ..., G - 1, for phases whose guards need no names (tests, benches).
pub const fn indices<const G: usize>() -> [usize; G] {
    let mut a = [0; G];
    let mut i = 0;
    while i < G {
        a[i] = i;
        i += 1;
    }
    a
}

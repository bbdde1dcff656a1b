//! Lane-batched integration (docs/lanes.md): W trajectories of one phase family advance together,
//! their states and Runge-Kutta stages held as struct-of-arrays [`Lanes`], so that the stages,
//! the error estimate and the guard scan of all W run as W-wide vector arithmetic (AVX-512 or
//! AVX2, chosen at run time). Each lane keeps its own step size, error test, accept/reject and
//! event location: a [`Stepper`] per lane, the very logic of the scalar [`super::integrate`].
//! Every lane operation is the scalar one, element by element and in the same order (no FMA
//! contraction), so a lane's trajectory is bit-identical to the scalar integrator's.
//!
//! A [`Batch`] runs many independent computations (runs of a sweep, apex maps of a grid) written
//! as `async` code that awaits its integrations through an [`Engine`]: `Engine::Scalar`
//! integrates at once (the one-at-a-time path, [`block_on`]); `Engine::Lane` parks the request in
//! its lane's slot until the lanes have integrated it. When a computation ends, its lane takes the
//! next from the queue, so no lane idles while the batch has work.

use std::cell::Cell;
use std::future::Future;
use std::pin::Pin;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;
use std::task::{Context, Poll, Waker};

use super::dop853::{checked_error, eighth_root_inverse, error_sums, raw_error, stages, Dop853, Field};
use super::{hermite, solve, EngineError, Method, MethodKind, NoObserver, Phase, PhaseEnd, Settings, Stepper, Trial};
use crate::real::{Norm, Real};

/// W numbers, one per lane; arithmetic is element-wise.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(transparent)]
pub struct Lanes<const W: usize>(pub [f64; W]);

impl<const W: usize> Lanes<W> {
    #[inline(always)]
    pub fn splat(v: f64) -> Self {
        Self([v; W])
    }
    #[inline(always)]
    pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut r = self.0;
        for v in r.iter_mut() {
            *v = f(*v);
        }
        Self(r)
    }
    #[inline(always)]
    fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut r = self.0;
        for i in 0..W {
            r[i] = f(r[i], o.0[i]);
        }
        Self(r)
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const W: usize> std::ops::$tr for Lanes<W> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                self.zip(o, |a, b| a $op b)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl<const W: usize> std::ops::Neg for Lanes<W> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|a| -a)
    }
}

impl<const W: usize> Real for Lanes<W> {
    #[inline(always)]
    fn constant(v: f64) -> Self {
        Self::splat(v)
    }
    /// Lane 0 (lanes take no branches on values).
    fn value(self) -> f64 {
        self.0[0]
    }
    fn sin(self) -> Self {
        self.map(f64::sin)
    }
    fn cos(self) -> Self {
        self.map(f64::cos)
    }
    fn tan(self) -> Self {
        self.map(f64::tan)
    }
    fn exp(self) -> Self {
        self.map(f64::exp)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }
    fn acos(self) -> Self {
        self.map(f64::acos)
    }
    fn atan2(self, x: Self) -> Self {
        self.zip(x, f64::atan2)
    }
    #[inline(always)]
    fn scale(self, c: f64) -> Self {
        self * Self::splat(c)
    }
}

impl<const W: usize> Norm for Lanes<W> {
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(f64::abs)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        self.zip(o, f64::max)
    }
}

/// A family of phases that differ per lane only in `Params` (e.g. the SLIP stance with its hip
/// torque's parameters), with the family's own constants shared by a batch (e.g. k and c).
/// `derivative` and `guards` on lanes must compute, lane by lane, exactly what the scalar
/// `phase(p)` computes (write both through one generic function over [`Real`]).
pub trait LaneFamily<const N: usize, const G: usize>: Copy + PartialEq {
    type Params: Copy + Default;
    type Phase: Phase<N, G>;
    fn phase(&self, p: &Self::Params) -> Self::Phase;
    fn derivative<const W: usize>(&self, p: &[Self::Params; W], t: Lanes<W>, x: &[Lanes<W>; N]) -> [Lanes<W>; N];
    fn guards<const W: usize>(&self, p: &[Self::Params; W], t: Lanes<W>, x: &[Lanes<W>; N]) -> [Lanes<W>; G];
}

/// How a phase of family `F` ended (the scalar integrator's result type).
pub type PhaseResult<F, const N: usize, const G: usize> =
    Result<PhaseEnd<N, <<F as LaneFamily<N, G>>::Phase as Phase<N, G>>::Guard>, EngineError>;

/// The guard samples per step of the lanes' scan (the default of [`Settings`]); a request with
/// another count, or another method than DOP853, is integrated by the scalar path.
pub const LANE_GUARD_SAMPLES: usize = 4;

/// One integration a computation asks of its lane.
#[derive(Debug, Clone, Copy)]
pub struct Request<P, const N: usize> {
    pub params: P,
    pub t0: f64,
    pub x0: [f64; N],
    pub t_end: f64,
    pub settings: Settings,
}

struct Lane<P, const N: usize, const G: usize> {
    st: Stepper<N, G>,
    settings: Settings,
    params: P,
}

/// The family's vector field on W lanes with their parameters.
struct LaneField<'a, F, P, const G: usize, const W: usize> {
    family: &'a F,
    params: &'a [P; W],
}

impl<F: LaneFamily<N, G>, const N: usize, const G: usize, const W: usize> Field<Lanes<W>, N>
    for LaneField<'_, F, F::Params, G, W>
{
    #[inline(always)]
    fn f(&self, t: Lanes<W>, x: &[Lanes<W>; N]) -> [Lanes<W>; N] {
        self.family.derivative(self.params, t, x)
    }
}

/// W lanes of DOP853 on one phase family.
struct LaneIntegrator<F: LaneFamily<N, G>, const N: usize, const G: usize, const W: usize> {
    family: F,
    params: [F::Params; W],
    lanes: [Option<Lane<F::Params, N, G>>; W],
    k: [[Lanes<W>; N]; 16],
    x: [Lanes<W>; N],
    stats: LaneStats,
}

impl<F: LaneFamily<N, G>, const N: usize, const G: usize, const W: usize> LaneIntegrator<F, N, G, W> {
    fn new(family: F) -> Self {
        Self {
            family,
            params: [F::Params::default(); W],
            lanes: std::array::from_fn(|_| None),
            k: [[Lanes::splat(0.0); N]; 16],
            x: [Lanes::splat(0.0); N],
            stats: LaneStats { width: W as u64, ..LaneStats::default() },
        }
    }

    fn busy(&self, l: usize) -> bool {
        self.lanes[l].is_some()
    }

    /// Starts lane `l` on `req`; the result at once if it ends before its first step.
    fn start(&mut self, l: usize, req: Request<F::Params, N>) -> Option<PhaseResult<F, N, G>> {
        let phase = self.family.phase(&req.params);
        match Stepper::start(&phase, req.t0, req.x0, req.t_end, &req.settings, Dop853::<N>::ORDER) {
            Err(e) => Some(Err(e)),
            Ok(st) => {
                let f0 = phase.derivative(req.t0, &req.x0);
                for i in 0..N {
                    self.x[i].0[l] = req.x0[i];
                    self.k[0][i].0[l] = f0[i];
                }
                self.params[l] = req.params;
                self.lanes[l] = Some(Lane { st, settings: req.settings, params: req.params });
                None
            }
        }
    }

    fn finish(&mut self, l: usize, end: PhaseResult<F, N, G>, done: &mut [Option<PhaseResult<F, N, G>>; W]) {
        self.lanes[l] = None;
        done[l] = Some(end);
    }

    /// One trial step on every busy lane; returns the lanes that ended, with their results.
    #[inline(always)]
    fn step_body(&mut self) -> [Option<PhaseResult<F, N, G>>; W] {
        let mut done: [Option<PhaseResult<F, N, G>>; W] = std::array::from_fn(|_| None);
        let (mut t, mut h, mut t_new) = ([0.0; W], [0.0; W], [0.0; W]);
        let (mut rtol, mut atol) = ([1.0; W], [1.0; W]);
        let mut stepping = [false; W];
        for l in 0..W {
            let Some(lane) = &mut self.lanes[l] else { continue };
            match lane.st.propose(&lane.settings) {
                Ok(Some(h_try)) => {
                    (t[l], h[l], t_new[l]) = (lane.st.t, h_try, lane.st.t_new());
                    (rtol[l], atol[l]) = (lane.settings.rtol, lane.settings.atol);
                    stepping[l] = true;
                }
                Ok(None) => {
                    let end = Ok(lane.st.time_limit());
                    self.finish(l, end, &mut done);
                }
                Err(e) => self.finish(l, Err(e), &mut done),
            }
        }
        if !stepping.iter().any(|&s| s) {
            return done;
        }
        self.stats.vector_steps += 1;
        let (family, params) = (self.family, self.params);
        let (t, h, t_new) = (Lanes(t), Lanes(h), Lanes(t_new));
        let x = self.x;
        let x_new =
            stages(&LaneField::<F, F::Params, G, W> { family: &family, params: &params }, t, &x, h, &mut self.k);
        let (n3, n5) = error_sums(&self.k, &x, &x_new, Lanes(rtol), Lanes(atol));
        let (raw, den) = raw_error(n3, n5, h, N);
        let mut err = [0.0; W];
        for l in 0..W {
            let finite = (0..N).all(|i| x_new[i].0[l].is_finite() && self.k[12][i].0[l].is_finite());
            err[l] = checked_error(raw.0[l], den.0[l], finite);
        }
        let power = eighth_root_inverse(Lanes(err));
        let g_new = family.guards(&params, t_new, &x_new);
        // The Hermite scan of `Stepper::crosses_inside`, on all lanes at once.
        let dt = t_new - t;
        let inside: [[Lanes<W>; G]; LANE_GUARD_SAMPLES - 1] = std::array::from_fn(|j| {
            let s = (j + 1) as f64 / LANE_GUARD_SAMPLES as f64;
            let xs = hermite(&x, &self.k[0], &x_new, &self.k[12], dt, s);
            family.guards(&params, t + Lanes::splat(s) * dt, &xs)
        });
        for l in 0..W {
            if !stepping[l] {
                continue;
            }
            self.stats.lane_steps += 1;
            let lane_of = |v: &[Lanes<W>; N]| -> [f64; N] { std::array::from_fn(|i| v[i].0[l]) };
            let guards_of = |v: &[Lanes<W>; G]| -> [f64; G] { std::array::from_fn(|i| v[i].0[l]) };
            let xn = lane_of(&x_new);
            let (err, power) = (err[l], power.0[l]);
            let Some(lane) = &mut self.lanes[l] else { continue };
            if err > 1.0 {
                if let Err(e) = lane.st.reject(err, power, &lane.settings) {
                    self.finish(l, Err(e), &mut done);
                }
                continue;
            }
            let gn = guards_of(&g_new);
            let crossed = lane.st.crosses(&gn) || {
                let mut ga = lane.st.g;
                inside.iter().any(|g| {
                    let gb = guards_of(g);
                    let c = lane.st.crosses_between(&ga, &gb);
                    ga = gb;
                    c
                })
            };
            let phase = family.phase(&lane.params);
            let (tl, hl, xl) = (t.0[l], h.0[l], lane_of(&x));
            let k = &self.k;
            let dense = || lane_dense(&phase, k, l, tl, hl, xl, xn);
            let trial = Trial { x_new: xn, err };
            let settings = &lane.settings;
            match lane.st.accept::<Dop853<N>, _, _>(&phase, trial, power, gn, crossed, dense, settings, &mut NoObserver)
            {
                Err(e) => self.finish(l, Err(e), &mut done),
                Ok(Some(end)) => self.finish(l, Ok(end), &mut done),
                Ok(None) => {
                    let (ts, xs) = (lane.st.t, lane.st.x);
                    // First same as last, exactly as `RkStages::begin` decides it.
                    let f0 = if ts == tl + hl { lane_of(&self.k[12]) } else { phase.derivative(ts, &xs) };
                    for i in 0..N {
                        self.x[i].0[l] = xs[i];
                        self.k[0][i].0[l] = f0[i];
                    }
                }
            }
        }
        done
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn step_avx512(&mut self) -> [Option<PhaseResult<F, N, G>>; W] {
        self.step_body()
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn step_avx2(&mut self) -> [Option<PhaseResult<F, N, G>>; W] {
        self.step_body()
    }

    fn step(&mut self, isa: Isa) -> [Option<PhaseResult<F, N, G>>; W] {
        match isa {
            // SAFETY: `Isa::detect` chose these only where the CPU reports the features.
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => unsafe { self.step_avx512() },
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => unsafe { self.step_avx2() },
            _ => self.step_body(),
        }
    }
}

/// The dense output of lane `l`'s last trial (a scalar DOP853 from its stages), for its event
/// location (out of line: once per phase).
#[inline(never)]
fn lane_dense<P: Phase<N, G>, const N: usize, const G: usize, const W: usize>(
    phase: &P,
    k: &[[Lanes<W>; N]; 16],
    l: usize,
    t: f64,
    h: f64,
    x: [f64; N],
    x_new: [f64; N],
) -> super::dop853::Dop853Dense<N> {
    let kl: [[f64; N]; 16] = std::array::from_fn(|j| std::array::from_fn(|i| k[j][i].0[l]));
    Dop853::from_trial(t, h, x, x_new, kl).dense(phase)
}

/// The vector instructions the lanes are compiled for, detected at run time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Isa {
    /// 8 lanes of 512-bit vectors.
    Avx512,
    /// 4 lanes of 256-bit vectors.
    Avx2,
    /// 4 lanes on the baseline instruction set (SSE2 on x86-64).
    Baseline,
}

impl Isa {
    pub fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return Isa::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
                return Isa::Avx2;
            }
        }
        Isa::Baseline
    }
    pub fn name(self) -> &'static str {
        match self {
            Isa::Avx512 => "avx512 (8 lanes)",
            Isa::Avx2 => "avx2 (4 lanes)",
            Isa::Baseline => "baseline (4 lanes)",
        }
    }
}

/// How batches integrate: one computation at a time (the scalar path), or in lanes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LaneMode {
    Scalar,
    Lanes(Isa),
}

impl LaneMode {
    /// The process's mode: lanes on the best instruction set found, unless the environment
    /// variable `HOPLAB_LANES` says `scalar` (the forced scalar path), `avx2`, `baseline` or
    /// `avx512`. Results are the same bits in every mode.
    pub fn current() -> Self {
        static MODE: OnceLock<LaneMode> = OnceLock::new();
        *MODE.get_or_init(|| Self::from_env(std::env::var("HOPLAB_LANES").ok().as_deref()))
    }
    pub fn from_env(v: Option<&str>) -> Self {
        let best = Isa::detect();
        match v.map(str::trim) {
            Some("scalar") => LaneMode::Scalar,
            Some("baseline") => LaneMode::Lanes(Isa::Baseline),
            Some("avx2") if best != Isa::Baseline => LaneMode::Lanes(Isa::Avx2),
            Some("avx512") if best == Isa::Avx512 => LaneMode::Lanes(Isa::Avx512),
            _ => LaneMode::Lanes(best),
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            LaneMode::Scalar => "scalar",
            LaneMode::Lanes(isa) => isa.name(),
        }
    }
}

/// Counts of a batch's lane steps: utilisation = lane_steps / (vector_steps x width).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct LaneStats {
    pub width: u64,
    /// Vector steps taken (each advances every busy lane by one trial step).
    pub vector_steps: u64,
    /// Trial steps of busy lanes: the useful share of `vector_steps x width`.
    pub lane_steps: u64,
}

impl LaneStats {
    pub fn utilisation(&self) -> f64 {
        self.lane_steps as f64 / (self.vector_steps * self.width).max(1) as f64
    }
}

static VECTOR_LANE_SLOTS: AtomicU64 = AtomicU64::new(0);
static USEFUL_LANE_STEPS: AtomicU64 = AtomicU64::new(0);

/// Lane-steps offered and used by every lane batch of this process so far: (useful, offered).
pub fn process_lane_steps() -> (u64, u64) {
    (USEFUL_LANE_STEPS.load(Ordering::Relaxed), VECTOR_LANE_SLOTS.load(Ordering::Relaxed))
}

/// Where a computation's integration waits for its lane.
pub struct Slot<F: LaneFamily<N, G>, const N: usize, const G: usize> {
    request: Cell<Option<Request<F::Params, N>>>,
    result: Cell<Option<PhaseResult<F, N, G>>>,
}

impl<F: LaneFamily<N, G>, const N: usize, const G: usize> Default for Slot<F, N, G> {
    fn default() -> Self {
        Self { request: Cell::new(None), result: Cell::new(None) }
    }
}

/// How a computation integrates: at once (scalar), or in a lane of a batch of family `F`.
pub enum Engine<'s, F: LaneFamily<N, G>, const N: usize, const G: usize> {
    Scalar,
    Lane(&'s Slot<F, N, G>, F),
}

impl<F: LaneFamily<N, G>, const N: usize, const G: usize> Clone for Engine<'_, F, N, G> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<F: LaneFamily<N, G>, const N: usize, const G: usize> Copy for Engine<'_, F, N, G> {}

impl<F: LaneFamily<N, G>, const N: usize, const G: usize> Engine<'_, F, N, G> {
    /// Integrates `family.phase(params)` from (t0, x0) to a terminal guard or `t_end`, as
    /// [`solve`] does; in a lane when the batch's family is `family` and the settings are the
    /// lanes' (DOP853, the default guard samples), else at once.
    pub async fn integrate(
        self,
        family: F,
        params: F::Params,
        t0: f64,
        x0: [f64; N],
        t_end: f64,
        settings: &Settings,
    ) -> PhaseResult<F, N, G> {
        match self {
            Engine::Lane(slot, batch)
                if batch == family
                    && settings.method == MethodKind::Dop853
                    && settings.guard_samples == LANE_GUARD_SAMPLES =>
            {
                slot.request.set(Some(Request { params, t0, x0, t_end, settings: *settings }));
                Parked { slot }.await
            }
            _ => solve(&family.phase(&params), t0, x0, t_end, settings, &mut NoObserver),
        }
    }
}

struct Parked<'s, F: LaneFamily<N, G>, const N: usize, const G: usize> {
    slot: &'s Slot<F, N, G>,
}

impl<F: LaneFamily<N, G>, const N: usize, const G: usize> Future for Parked<'_, F, N, G> {
    type Output = PhaseResult<F, N, G>;
    fn poll(self: Pin<&mut Self>, _: &mut Context<'_>) -> Poll<Self::Output> {
        match self.slot.result.take() {
            Some(r) => Poll::Ready(r),
            None => Poll::Pending,
        }
    }
}

/// Runs a computation that awaits only [`Engine::Scalar`] integrations (which never wait).
pub fn block_on<T>(fut: impl Future<Output = T>) -> T {
    let mut fut = std::pin::pin!(fut);
    let mut cx = Context::from_waker(Waker::noop());
    loop {
        if let Poll::Ready(v) = fut.as_mut().poll(&mut cx) {
            return v;
        }
    }
}

/// Most lanes of any instruction set.
const MAX_LANES: usize = 8;

/// A batch of independent computations of one phase family (see the module's text).
pub struct Batch<F: LaneFamily<N, G>, const N: usize, const G: usize> {
    slots: [Slot<F, N, G>; MAX_LANES],
    family: F,
    mode: LaneMode,
}

impl<F: LaneFamily<N, G>, const N: usize, const G: usize> Batch<F, N, G> {
    pub fn new(family: F) -> Self {
        Self::with_mode(family, LaneMode::current())
    }
    pub fn with_mode(family: F, mode: LaneMode) -> Self {
        Self { slots: std::array::from_fn(|_| Slot::default()), family, mode }
    }

    /// `make(i, engine)` for i in 0..n, each run to its end; the results in order of i, the same
    /// bits in every mode. The lane counts of this batch go to [`process_lane_steps`].
    pub fn run<'s, Fut: Future + 's>(
        &'s self,
        n: usize,
        make: impl FnMut(usize, Engine<'s, F, N, G>) -> Fut,
    ) -> (Vec<Fut::Output>, LaneStats) {
        let (out, stats) = match self.mode {
            LaneMode::Scalar => {
                let mut make = make;
                ((0..n).map(|i| block_on(make(i, Engine::Scalar))).collect(), LaneStats::default())
            }
            LaneMode::Lanes(isa @ Isa::Avx512) => self.run_lanes::<8, Fut>(isa, n, make),
            LaneMode::Lanes(isa) => self.run_lanes::<4, Fut>(isa, n, make),
        };
        VECTOR_LANE_SLOTS.fetch_add(stats.vector_steps * stats.width, Ordering::Relaxed);
        USEFUL_LANE_STEPS.fetch_add(stats.lane_steps, Ordering::Relaxed);
        (out, stats)
    }

    fn run_lanes<'s, const W: usize, Fut: Future + 's>(
        &'s self,
        isa: Isa,
        n: usize,
        mut make: impl FnMut(usize, Engine<'s, F, N, G>) -> Fut,
    ) -> (Vec<Fut::Output>, LaneStats) {
        let mut lanes = LaneIntegrator::<F, N, G, W>::new(self.family);
        let mut running: [Option<(usize, Pin<Box<Fut>>)>; W] = std::array::from_fn(|_| None);
        let mut out: Vec<Option<Fut::Output>> = (0..n).map(|_| None).collect();
        let mut next = 0;
        let mut cx = Context::from_waker(Waker::noop());
        loop {
            for l in 0..W {
                // Poll lane l's computation until it waits for an integration, or take the next.
                while !lanes.busy(l) {
                    if running[l].is_none() {
                        if next == n {
                            break;
                        }
                        running[l] = Some((next, Box::pin(make(next, Engine::Lane(&self.slots[l], self.family)))));
                        next += 1;
                    }
                    let Some((i, fut)) = running[l].as_mut() else { break };
                    match fut.as_mut().poll(&mut cx) {
                        Poll::Ready(v) => {
                            out[*i] = Some(v);
                            running[l] = None;
                        }
                        Poll::Pending => {
                            let req = self.slots[l].request.take().expect(
                                "a batched computation may await only its engine's integrations (hybrid::lanes)",
                            );
                            if let Some(end) = lanes.start(l, req) {
                                self.slots[l].result.set(Some(end));
                            }
                        }
                    }
                }
            }
            if !(0..W).any(|l| lanes.busy(l)) {
                break;
            }
            for (l, end) in lanes.step(isa).into_iter().enumerate() {
                if end.is_some() {
                    self.slots[l].result.set(end);
                }
            }
        }
        (out.into_iter().flatten().collect(), lanes.stats)
    }
}

/// The lanes this process integrated its stances in, and their utilisation (docs/lanes.md).
pub fn lane_report() -> String {
    let mode = LaneMode::current();
    let (useful, offered) = process_lane_steps();
    match mode {
        LaneMode::Scalar => "stances one at a time (HOPLAB_LANES=scalar)".into(),
        _ if offered == 0 => format!("lanes: {}", mode.name()),
        _ => format!("lanes: {}, {:.1} % of lane-steps useful", mode.name(), 100.0 * useful as f64 / offered as f64),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::slip::{SlipFamily, SlipStance, StanceTorque};

    /// Touchdown states, torques and tolerances spread over what the sweeps meet: stances that
    /// lift off, fall, or collapse; TD-SLIP torques; tolerances from 1e-12 to the scout's 1e-7.
    fn requests(n: usize) -> Vec<Request<StanceTorque, 4>> {
        (0..n)
            .map(|i| {
                let w = |a: f64| (a * (i as f64 + 1.0)).sin();
                let theta = 0.45 * w(1.3);
                let (ydot, zdot) = (1.5 + 1.4 * w(0.7), -0.2 - 1.8 * (0.5 + 0.5 * w(2.1)));
                let (s, c) = theta.sin_cos();
                let x0 = [-s, c, ydot, zdot];
                let torque = if i % 3 == 0 {
                    StanceTorque::None
                } else {
                    StanceTorque::Linear { tau0: 0.8 * w(0.3), t_f: 0.2 + 0.3 * (0.5 + 0.5 * w(1.9)) }
                };
                let rtol = [1e-10, 1e-12, 1e-7, 1e-9][i % 4];
                Request { params: torque, t0: 0.0, x0, t_end: 20.0, settings: Settings::with_tolerance(rtol, rtol) }
            })
            .collect()
    }

    fn scalar(family: SlipFamily, r: &Request<StanceTorque, 4>) -> PhaseResult<SlipFamily, 4, 2> {
        let phase = SlipStance { k: family.k, c: family.c, torque: r.params };
        solve(&phase, r.t0, r.x0, r.t_end, &r.settings, &mut NoObserver)
    }

    /// Every lane's trajectory is the scalar integrator's, bit for bit, on every instruction set
    /// this machine has, for a batch larger than the lanes (lanes refilled as stances end).
    #[test]
    fn lanes_are_bit_identical_to_the_scalar_integrator() {
        let mut modes = vec![LaneMode::Scalar, LaneMode::Lanes(Isa::Baseline)];
        let best = Isa::detect();
        if best != Isa::Baseline {
            modes.push(LaneMode::Lanes(Isa::Avx2));
        }
        if best == Isa::Avx512 {
            modes.push(LaneMode::Lanes(Isa::Avx512));
        }
        for family in [SlipFamily { k: 36.0, c: 0.0 }, SlipFamily { k: 36.0, c: 0.96 }] {
            let reqs = requests(203);
            let want: Vec<_> = reqs.iter().map(|r| scalar(family, r)).collect();
            let lifted = want.iter().filter(|e| matches!(e, Ok(PhaseEnd::Event(e)) if e.t > 0.05)).count();
            assert!(lifted > 100, "{lifted} of 203 stances ended in an event");
            for mode in &modes {
                let batch = Batch::with_mode(family, *mode);
                let (got, stats) = batch.run(reqs.len(), |i, engine| {
                    let r = reqs[i];
                    async move { engine.integrate(family, r.params, r.t0, r.x0, r.t_end, &r.settings).await }
                });
                assert_eq!(got.len(), want.len());
                for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                    assert_eq!(format!("{g:?}"), format!("{w:?}"), "{mode:?}, stance {i}");
                    if let (Ok(PhaseEnd::Event(a)), Ok(PhaseEnd::Event(b))) = (g, w) {
                        assert_eq!(a.t.to_bits(), b.t.to_bits());
                        assert!(a.x.iter().zip(&b.x).all(|(p, q)| p.to_bits() == q.to_bits()));
                    }
                }
                if let LaneMode::Lanes(_) = mode {
                    assert!(stats.utilisation() > 0.8, "{mode:?}: utilisation {}", stats.utilisation());
                }
            }
        }
    }

    /// A computation awaiting several integrations in turn (as TD-SLIP's t_f iteration does)
    /// gets each from its lane; a family other than the batch's integrates at once.
    #[test]
    fn computations_await_in_turn_and_other_families_run_at_once() {
        let family = SlipFamily { k: 36.0, c: 0.96 };
        let other = SlipFamily { k: 20.0, c: 0.0 };
        let reqs = requests(40);
        async fn chain(
            engine: Engine<'_, SlipFamily, 4, 2>,
            reqs: &[Request<StanceTorque, 4>],
            i: usize,
            family: SlipFamily,
            other: SlipFamily,
        ) -> Vec<String> {
            let mut ts = Vec::new();
            for j in 0..3 {
                let r = reqs[(i + j) % reqs.len()];
                let fam = if j == 1 { other } else { family };
                ts.push(format!("{:?}", engine.integrate(fam, r.params, r.t0, r.x0, r.t_end, &r.settings).await));
            }
            ts
        }
        let want: Vec<_> = (0..reqs.len()).map(|i| block_on(chain(Engine::Scalar, &reqs, i, family, other))).collect();
        let batch = Batch::with_mode(family, LaneMode::Lanes(Isa::detect()));
        let (got, _) = batch.run(reqs.len(), |i, engine| chain(engine, &reqs, i, family, other));
        assert_eq!(got, want);
    }

    #[test]
    fn lane_modes_parse_from_the_environment() {
        assert_eq!(LaneMode::from_env(Some("scalar")), LaneMode::Scalar);
        assert_eq!(LaneMode::from_env(Some("baseline")), LaneMode::Lanes(Isa::Baseline));
        assert_eq!(LaneMode::from_env(None), LaneMode::Lanes(Isa::detect()));
    }
}

//! Observers: what watches an integration without steering it (SciML's saving callbacks).
//! Each is generic over the dense output, so one observer serves every method, and the no-op
//! observer costs nothing. Tuples combine observers: `(a, b)` sees every step and event.

use super::{Dense, Event};

/// Watches an integration: accepted steps (with dense output, if it wants it) and non-terminal
/// events (named `K`, the phase's guard type).
pub trait Observer<const N: usize, D, K> {
    /// Whether `step` needs dense output (building it may cost extra derivative evaluations).
    const WANTS_DENSE: bool;
    /// The part `[ta, tb]` of an accepted step that belongs to the phase (the last one ends at
    /// the terminal event).
    fn step(&mut self, _dense: &D, _ta: f64, _tb: f64) {}
    fn event(&mut self, _event: &Event<N, K>) {}
}

/// Observes nothing.
pub struct NoObserver;
impl<const N: usize, D, K> Observer<N, D, K> for NoObserver {
    const WANTS_DENSE: bool = false;
}

/// Collects the non-terminal events.
#[derive(Debug)]
pub struct EventLog<const N: usize, K>(pub Vec<Event<N, K>>);
impl<const N: usize, K> Default for EventLog<N, K> {
    fn default() -> Self {
        Self(Vec::new())
    }
}
impl<const N: usize, D, K: Copy> Observer<N, D, K> for EventLog<N, K> {
    const WANTS_DENSE: bool = false;
    fn event(&mut self, event: &Event<N, K>) {
        self.0.push(*event)
    }
}

/// Calls `f(t)` at every sample time t = t0 + k dt in [ta, tb], k = next, next + 1, ..., and
/// moves `next` past tb; times before ta (a stretch no observer watched) are skipped, never
/// extrapolated; `dt <= 0` samples nothing. The one sampling rule of every observer.
#[inline]
pub fn each_sample(t0: f64, dt: f64, next: &mut u64, ta: f64, tb: f64, mut f: impl FnMut(f64)) {
    if dt > 0.0 {
        loop {
            let t = t0 + *next as f64 * dt;
            if t > tb {
                break;
            }
            if t >= ta {
                f(t);
            }
            *next += 1;
        }
    }
}

/// Samples the dense output at t0 + k dt, k = next, next + 1, ... (no drift from summing dt),
/// calling `f(t, x)` at each; `dt <= 0` samples nothing. `next` carries over between phases.
pub struct SampleEvery<F> {
    pub t0: f64,
    pub dt: f64,
    pub next: u64,
    pub f: F,
}

impl<F> SampleEvery<F> {
    pub fn new(t0: f64, dt: f64, next: u64, f: F) -> Self {
        Self { t0, dt, next, f }
    }
    /// The time of the next sample.
    pub fn next_time(&self) -> f64 {
        self.t0 + self.next as f64 * self.dt
    }
}

impl<const N: usize, D: Dense<N>, K, F: FnMut(f64, &[f64; N])> Observer<N, D, K> for SampleEvery<F> {
    const WANTS_DENSE: bool = true;
    fn step(&mut self, dense: &D, ta: f64, tb: f64) {
        let f = &mut self.f;
        each_sample(self.t0, self.dt, &mut self.next, ta, tb, |t| f(t, &dense.eval(t)));
    }
}

impl<const N: usize, D, K, A: Observer<N, D, K>, B: Observer<N, D, K>> Observer<N, D, K> for (A, B) {
    const WANTS_DENSE: bool = A::WANTS_DENSE || B::WANTS_DENSE;
    fn step(&mut self, dense: &D, ta: f64, tb: f64) {
        self.0.step(dense, ta, tb);
        self.1.step(dense, ta, tb);
    }
    fn event(&mut self, event: &Event<N, K>) {
        self.0.event(event);
        self.1.event(event);
    }
}

/// Calls a closure with the dense output of every accepted step (for checks against a closed
/// form; the closure names the method's dense type).
pub struct OnStep<F>(pub F);
impl<const N: usize, D, K, F: FnMut(&D, f64, f64)> Observer<N, D, K> for OnStep<F> {
    const WANTS_DENSE: bool = true;
    fn step(&mut self, dense: &D, ta: f64, tb: f64) {
        (self.0)(dense, ta, tb)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sample times are t0 + k dt exactly (no drift from summing dt), each once, and never
    /// before the watched stretch.
    #[test]
    fn samples_fall_on_the_grid_once_and_only_inside_the_watched_steps() {
        let (t0, dt) = (0.25, 0.1);
        let (mut next, mut got) = (0u64, Vec::new());
        for (ta, tb) in [(0.25, 0.4), (0.4, 0.4), (0.4, 1.0)] {
            each_sample(t0, dt, &mut next, ta, tb, |t| got.push(t));
        }
        let want: Vec<f64> = (0..8).map(|k| t0 + k as f64 * dt).collect();
        assert_eq!(got, want);
        // A stretch nobody watched (a flight between contacts) is skipped, not extrapolated.
        let mut later = Vec::new();
        each_sample(t0, dt, &mut next, 2.0, 2.2, |t| later.push(t));
        assert_eq!(later, [t0 + 18.0 * dt, t0 + 19.0 * dt]);
        let mut none = Vec::new();
        each_sample(t0, 0.0, &mut next, 0.0, 10.0, |t| none.push(t));
        assert!(none.is_empty());
    }
}

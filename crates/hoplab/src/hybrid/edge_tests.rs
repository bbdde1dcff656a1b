//! Event-location edges (issue "Reliability"), each with its outcome derived by hand. The flow is
//! x' = v (a constant speed), so the state is a known line and every guard a known function of t.

use super::dop853::Dop853;
use super::*;

/// x' = `v`, guards given as functions of x with their specs.
struct Line<const G: usize> {
    v: f64,
    guards: [fn(f64) -> f64; G],
    specs: [GuardSpec; G],
}

impl<const G: usize> Phase<1, G> for Line<G> {
    type Guard = usize;
    const GUARDS: [usize; G] = indices();
    fn derivative(&self, _t: f64, _x: &[f64; 1]) -> [f64; 1] {
        [self.v]
    }
    fn guards(&self, _t: f64, x: &[f64; 1]) -> [f64; G] {
        self.guards.map(|g| g(x[0]))
    }
    fn guard_specs(&self) -> [GuardSpec; G] {
        self.specs
    }
}

fn run<const G: usize>(p: &Line<G>, x0: f64, t_end: f64, s: &Settings) -> (PhaseEnd<1, usize>, Vec<Event<1, usize>>) {
    let mut log = EventLog::default();
    let end = integrate::<Dop853<1>, _, _, 1, G>(p, 0.0, [x0], t_end, s, &mut log).unwrap();
    (end, log.0)
}

/// Fixed steps of `h` (the flow is exact, so the controller would only grow them).
fn fixed(h: f64) -> Settings {
    Settings { h_initial: Some(h), h_max: h, ..Settings::default() }
}

/// A guard exactly zero at t0 does not fire there, whichever way it then goes: x = t from 0 with
/// g = x (rising) and g = -x (falling) runs to t_end.
#[test]
fn a_guard_exactly_zero_at_t0_does_not_fire_there() {
    let p = Line {
        v: 1.0,
        guards: [|x| x, |x| -x],
        specs: [GuardSpec::terminal(Direction::Rising), GuardSpec::terminal(Direction::Falling)],
    };
    let (end, events) = run(&p, 0.0, 1.0, &Settings::default());
    assert!(matches!(end, PhaseEnd::TimeLimit { t, .. } if t == 1.0), "{end:?}");
    assert!(events.is_empty());
}

/// A state-dependent guard that dips below zero and comes back inside one step, the step's two
/// ends on the same side: g = (x - 0.975)^2 - 1e-4 with x = t is negative on (0.965, 0.985), all
/// inside the step [0.95, 1.0]; the interior samples (every 0.0125) see the dip, and both
/// crossings are located on the dense output.
#[test]
fn two_crossings_of_a_state_guard_inside_one_step_are_both_found() {
    let p =
        Line { v: 1.0, guards: [|x| (x - 0.975) * (x - 0.975) - 1e-4], specs: [GuardSpec::observe(Direction::Either)] };
    let (end, events) = run(&p, 0.0, 1.5, &fixed(0.05));
    assert!(matches!(end, PhaseEnd::TimeLimit { .. }));
    let t: Vec<f64> = events.iter().map(|e| e.t).collect();
    assert_eq!(t.len(), 2, "{t:?}");
    assert!((t[0] - 0.965).abs() < 1e-12 && (t[1] - 0.985).abs() < 1e-12, "{t:?}");
}

/// A guard that touches zero without changing sign (grazing contact) is not an event:
/// g = (x - 1)^2 >= 0 with x = t touches 0 only at t = 1, which no step end or sample hits
/// (steps of 0.03).
#[test]
fn a_grazing_guard_that_does_not_change_sign_is_not_an_event() {
    let p = Line { v: 1.0, guards: [|x| (x - 1.0) * (x - 1.0)], specs: [GuardSpec::terminal(Direction::Either)] };
    let (end, events) = run(&p, 0.0, 2.0, &fixed(0.03));
    assert!(matches!(end, PhaseEnd::TimeLimit { t, .. } if t == 2.0), "{end:?}");
    assert!(events.is_empty());
}

/// Simultaneous guards: g0 = x - 1 (observed) and g1 = x - 1 (terminal), both falling at t = 1
/// from x = 2, x' = -1: the observer sees g0 at t = 1, then g1 ends the phase at the same time;
/// two terminal guards at one time: the first in guard order ends it.
#[test]
fn simultaneous_guards_fire_in_guard_order_at_one_time() {
    let p = Line {
        v: -1.0,
        guards: [|x| x - 1.0, |x| x - 1.0],
        specs: [GuardSpec::observe(Direction::Falling), GuardSpec::terminal(Direction::Falling)],
    };
    let (end, events) = run(&p, 2.0, 5.0, &Settings::default());
    let PhaseEnd::Event(e) = end else { panic!("{end:?}") };
    assert_eq!((e.guard, events.len(), events[0].guard), (1, 1, 0));
    assert!((e.t - 1.0).abs() < 1e-13 && events[0].t == e.t);
    let both_terminal = Line {
        v: -1.0,
        guards: [|x| x - 1.0, |x| 2.0 * x - 2.0],
        specs: [GuardSpec::terminal(Direction::Falling), GuardSpec::terminal(Direction::Falling)],
    };
    let (end, _) = run(&both_terminal, 2.0, 5.0, &Settings::default());
    assert!(matches!(end, PhaseEnd::Event(e) if e.guard == 0 && (e.t - 1.0).abs() < 1e-13), "{end:?}");
}

/// A terminal guard reaching zero exactly at t_end fires (the crossing test includes zero at the
/// step's end): x = t, g = x - 1, t_end = 1, steps of 0.25 landing on 1 exactly.
#[test]
fn a_terminal_event_at_t_end_fires_rather_than_the_time_limit() {
    let p = Line { v: 1.0, guards: [|x| x - 1.0], specs: [GuardSpec::terminal(Direction::Rising)] };
    let (end, _) = run(&p, 0.0, 1.0, &fixed(0.25));
    assert!(matches!(end, PhaseEnd::Event(e) if e.guard == 0 && e.t == 1.0), "{end:?}");
}

use super::dop853::Dop853;
use super::dopri5::Dopri5;
use super::*;
use std::f64::consts::PI;

/// Harmonic oscillator x'' = -x with guards on x (falling) and v (rising, observed).
struct Oscillator;
impl Phase<2, 2> for Oscillator {
    type Guard = usize;
    const GUARDS: [usize; 2] = crate::hybrid::indices();
    fn derivative(&self, _t: f64, x: &[f64; 2]) -> [f64; 2] {
        [x[1], -x[0]]
    }
    fn guards(&self, _t: f64, x: &[f64; 2]) -> [f64; 2] {
        [x[0], x[1]]
    }
    fn guard_specs(&self) -> [GuardSpec; 2] {
        [GuardSpec::terminal(Direction::Falling), GuardSpec::observe(Direction::Rising)]
    }
}

fn run_osc<M: Method<2>>(rtol: f64) -> Event<2, usize> {
    // x = cos t: x falls through zero at t = pi/2.
    match integrate::<M, _, _, 2, 2>(
        &Oscillator,
        0.0,
        [1.0, 0.0],
        10.0,
        &Settings::with_tolerance(rtol, rtol),
        &mut NoObserver,
    )
    .unwrap()
    {
        PhaseEnd::Event(e) => e,
        other => panic!("no event: {other:?}"),
    }
}

#[test]
fn locates_event_time_to_1e_10_at_tight_tolerance() {
    for rtol in [1e-10, 1e-12] {
        for e in [run_osc::<Dopri5<2>>(rtol), run_osc::<Dop853<2>>(rtol)] {
            assert_eq!(e.guard, 0);
            assert!((e.t - PI / 2.0).abs() < 1e-10, "rtol {rtol}: t = {}, err {:e}", e.t, e.t - PI / 2.0);
            // the state at the event carries the integrator's global error (~ rtol)
            assert!((e.x[1] + 1.0).abs() < 10.0 * rtol, "rtol {rtol}: v = {}", e.x[1]);
        }
    }
}

#[test]
fn endpoint_error_converges_at_fifth_order() {
    // Fixed steps h and h/2: the error ratio of a 5th-order method is close to 32.
    let err = |h: f64| {
        let mut m = Dopri5::<2>::default();
        let (mut t, mut x) = (0.0, [0.0, 1.0]);
        while t < 1.0 - 1e-12 {
            let tr = m.try_step(&Oscillator, t, &x, h, 1.0, 1.0);
            x = tr.x_new;
            t += h;
        }
        (x[0] - 1f64.sin()).abs()
    };
    let ratio = err(0.1) / err(0.05);
    assert!(ratio > 25.0 && ratio < 40.0, "ratio {ratio}");
}

#[test]
fn dense_output_is_fourth_order_inside_a_step() {
    let mut m = Dopri5::<2>::default();
    let max_err = |h: f64, m: &mut Dopri5<2>| {
        m.try_step(&Oscillator, 0.0, &[0.0, 1.0], h, 1.0, 1.0);
        let dense = m.dense(&Oscillator);
        (1..10)
            .map(|j| {
                let t = h * j as f64 / 10.0;
                (dense.eval(t)[0] - t.sin()).abs()
            })
            .fold(0.0, f64::max)
    };
    let (e1, e2) = (max_err(0.4, &mut m), max_err(0.2, &mut m));
    // local dense error O(h^5): halving h divides it by about 32
    assert!(e1 / e2 > 20.0, "dense ratio {}", e1 / e2);
    assert!(e2 < 1e-7);
}

#[test]
fn non_terminal_events_are_reported_and_integration_goes_on() {
    // x = cos t crosses zero at pi/2, 3 pi/2, 5 pi/2 before t = 10.
    struct Observe;
    impl Phase<2, 1> for Observe {
        type Guard = usize;
        const GUARDS: [usize; 1] = crate::hybrid::indices();
        fn derivative(&self, _t: f64, x: &[f64; 2]) -> [f64; 2] {
            [x[1], -x[0]]
        }
        fn guards(&self, _t: f64, x: &[f64; 2]) -> [f64; 1] {
            [x[0]]
        }
        fn guard_specs(&self) -> [GuardSpec; 1] {
            [GuardSpec::observe(Direction::Either)]
        }
    }
    let mut log = EventLog::default();
    let end =
        integrate::<Dop853<2>, _, _, 2, 1>(&Observe, 0.0, [1.0, 0.0], 10.0, &Settings::default(), &mut log).unwrap();
    let times: Vec<f64> = log.0.iter().map(|e| e.t).collect();
    assert!(matches!(end, PhaseEnd::TimeLimit { t, .. } if t == 10.0));
    let expect = [0.5 * PI, 1.5 * PI, 2.5 * PI];
    assert_eq!(times.len(), 3);
    for (a, b) in times.iter().zip(expect) {
        assert!((a - b).abs() < 1e-10);
    }
}

#[test]
fn two_crossings_inside_one_step_are_both_found() {
    // A guard sin(20 t) on a trivial flow with one huge step: sub-sampling the dense output
    // must still see both crossings at pi/20 and 2 pi/20 inside the first step.
    struct Fast;
    impl Phase<1, 1> for Fast {
        type Guard = usize;
        const GUARDS: [usize; 1] = crate::hybrid::indices();
        fn derivative(&self, _t: f64, _x: &[f64; 1]) -> [f64; 1] {
            [0.0]
        }
        fn guards(&self, t: f64, _x: &[f64; 1]) -> [f64; 1] {
            [(20.0 * t).sin()]
        }
        fn guard_specs(&self) -> [GuardSpec; 1] {
            [GuardSpec::observe(Direction::Either)]
        }
    }
    let s = Settings { h_initial: Some(0.4), h_max: 0.4, guard_samples: 16, ..Settings::default() };
    let mut log = EventLog::default();
    integrate::<Dop853<1>, _, _, 1, 1>(&Fast, 0.0, [0.0], 0.4, &s, &mut log).unwrap();
    let times: Vec<f64> = log.0.iter().map(|e| e.t).collect();
    assert_eq!(times.len(), 2, "{times:?}");
    assert!((times[0] - PI / 20.0).abs() < 1e-12 && (times[1] - PI / 10.0).abs() < 1e-12);
}

#[test]
fn finite_time_blow_up_is_a_typed_error() {
    // x' = x^2, x(0) = 1 blows up at t = 1.
    struct Blow;
    impl Phase<1, 0> for Blow {
        type Guard = usize;
        const GUARDS: [usize; 0] = crate::hybrid::indices();
        fn derivative(&self, _t: f64, x: &[f64; 1]) -> [f64; 1] {
            [x[0] * x[0]]
        }
        fn guards(&self, _t: f64, _x: &[f64; 1]) -> [f64; 0] {
            []
        }
        fn guard_specs(&self) -> [GuardSpec; 0] {
            []
        }
    }
    let r = integrate::<Dop853<1>, _, _, 1, 0>(&Blow, 0.0, [1.0], 2.0, &Settings::default(), &mut NoObserver);
    assert!(
        matches!(
            r,
            Err(EngineError::StepSizeCollapse { .. }
                | EngineError::NonFinite { .. }
                | EngineError::TooManySteps { .. })
        ),
        "{r:?}"
    );
}

#[test]
fn chattering_is_detected() {
    // A guard oscillating very fast: many non-terminal events within the window.
    struct Zeno;
    impl Phase<1, 1> for Zeno {
        type Guard = usize;
        const GUARDS: [usize; 1] = crate::hybrid::indices();
        fn derivative(&self, _t: f64, _x: &[f64; 1]) -> [f64; 1] {
            [0.0]
        }
        fn guards(&self, t: f64, _x: &[f64; 1]) -> [f64; 1] {
            [(1e9 * t).sin()]
        }
        fn guard_specs(&self) -> [GuardSpec; 1] {
            [GuardSpec::observe(Direction::Either)]
        }
    }
    let s = Settings { h_max: 1e-10, guard_samples: 4, ..Settings::default() };
    let r = integrate::<Dop853<1>, _, _, 1, 1>(&Zeno, 0.0, [0.0], 1e-3, &s, &mut NoObserver);
    assert!(matches!(r, Err(EngineError::Chattering { .. })), "{r:?}");
}

#[test]
fn chatter_monitor_counts_a_window() {
    let mut m = ChatterMonitor::new(3, 1.0);
    for t in [0.0, 0.5, 0.9] {
        m.record(t).unwrap();
    }
    assert!(m.record(0.95).is_err());
    let mut m = ChatterMonitor::new(3, 1.0);
    for t in [0.0, 0.5, 0.9, 1.6, 2.2, 3.0] {
        m.record(t).unwrap();
    }
}

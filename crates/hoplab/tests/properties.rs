//! Property tests (issue "Reliability"): over random inputs in and beyond the papers' ranges, the
//! apex map, fixed points, drops and Detailed-Model runs never panic, an "apex" outcome is finite,
//! the conservative SLIP keeps its energy stride to stride, fixed points return to their target,
//! drops and monopod runs close their work-energy balance, and every failure is typed.
//! The default run is short (CI); `PROPTEST_CASES=1000000 cargo test --release --test properties
//! -- --ignored` is the long one.

use hoplab::analysis::contact::drop::BallDrop;
use hoplab::analysis::gaits::fixed_point::{fixed_points, Options, Unknowns};
use hoplab::analysis::monopod::monopod_run::{GroundSegment, Monopod};
use hoplab::controllers::raibert::{Raibert, RaibertGains};
use hoplab::controllers::SetPoint;
use hoplab::ground::compliant::GroundType;
use hoplab::ground::contact::{Lambda, Viscoplastic};
use hoplab::ground::Flat;
use hoplab::hybrid::Settings;
use hoplab::models::apex_map::Target;
use hoplab::models::apex_map::{stride, Apex};
use hoplab::models::detailed_monopod::DetailedMonopod;
use hoplab::models::{Control, Model, ModelKind};
use proptest::prelude::*;

fn model(kind: ModelKind) -> Model {
    let c = if matches!(kind, ModelKind::Slip | ModelKind::ActiveSlip) { 0.0 } else { 0.96 };
    Model::new(kind, 36.0, c).unwrap()
}

fn any_model() -> impl Strategy<Value = ModelKind> {
    prop::sample::select(ModelKind::ALL.to_vec())
}

/// One stride from a random apex and control: an apex (finite, and for the conservative SLIP
/// with its energy), or a typed fall; never a panic.
fn check_stride(
    kind: ModelKind,
    z: f64,
    vy: f64,
    theta: f64,
    alpha: f64,
    c0: f64,
    c1: f64,
) -> Result<(), TestCaseError> {
    let m = model(kind);
    let control = Control { theta_td: theta, alpha, c0, c1 };
    let start = Apex::new(z, vy).unwrap();
    let s = stride(&m, &Flat, start, &control, &Settings::with_tolerance(1e-10, 1e-10), None);
    if let Ok(a) = s.next {
        prop_assert!(a.z.is_finite() && a.vy.is_finite() && a.t.is_finite() && a.y.is_finite(), "{a:?}");
        if kind == ModelKind::Slip {
            prop_assert!((a.energy() - start.energy()).abs() < 1e-8 * start.energy().max(1.0), "{a:?} from {start:?}");
        }
        prop_assert!(s.touchdown.is_some() && s.liftoff.is_some());
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn strides_are_finite_apexes_or_typed_falls(
        kind in any_model(),
        z in 0.05f64..5.0,
        vy in -3.0f64..6.0,
        theta in -1.5f64..1.5,
        alpha in -2.0f64..2.0,
        c0 in -0.5f64..0.5,
        c1 in -0.5f64..0.5,
    ) {
        let alpha = if kind == ModelKind::TdSlip { alpha } else { 0.0 };
        let (c0, c1) = if kind == ModelKind::MdSlip { (c0, c1) } else { (0.0, 0.0) };
        check_stride(kind, z, vy, theta, alpha, c0, c1)?;
    }

    #[test]
    fn ball_drops_close_their_energy_balance_or_fail_typed(
        mass in 0.01f64..100.0,
        height in 0.001f64..2.0,
        k_g in 1e3f64..1e8,
        lambda in 1.0f64..3.0,
    ) {
        let hc = Viscoplastic::hunt_crossley(k_g, 0.2, 1.5).unwrap();
        let d = BallDrop {
            mass,
            height,
            gravity: 9.81,
            ground: Viscoplastic { lambda: Lambda::Fixed { compression: 1.0, restitution: lambda }, ..hc },
        };
        if let Ok(out) = d.run(&Settings::with_tolerance(1e-10, 1e-12), 0.0) {
            prop_assert!(out.energy_balance_error < 1e-6, "{out:?}");
            prop_assert!(out.residual_depth >= 0.0 && out.residual_depth <= out.max_depth, "{out:?}");
            prop_assert!(out.rebound_velocity > 0.0 && out.rebound_velocity <= out.impact_velocity * (1.0 + 1e-9));
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Every fixed point found returns to its target within the acceptance (re-checked by an
    /// independent stride at a tighter tolerance) and has finite eigenvalues; a target without
    /// a gait is a typed error.
    #[test]
    fn fixed_points_return_to_their_target_or_fail_typed(
        kind in prop::sample::select(vec![ModelKind::Slip, ModelKind::TdSlip, ModelKind::MdSlip]),
        z in 0.5f64..3.0,
        vy in -0.5f64..4.0,
    ) {
        let m = model(kind);
        let o = Options::default();
        let unknowns = Unknowns::natural(&m).unwrap();
        match fixed_points(&m, Target { z, vy }, unknowns, &o) {
            Ok(gaits) => {
                prop_assert!(z >= 1.0 && vy >= 0.0);
                for g in gaits {
                    let start = Apex::new(z, vy).unwrap();
                    let s = stride(&m, &Flat, start, &g.control, &Settings::with_tolerance(1e-13, 1e-13), None);
                    let a = s.next.map_err(|f| TestCaseError::fail(format!("{f:?}")))?;
                    prop_assert!((a.z - z).abs().max((a.vy - vy).abs()) < 1e-8, "{g:?} -> {a:?}");
                    prop_assert!(g.stability.eigenvalues.iter().all(|e| e.re.is_finite() && e.im.is_finite()));
                }
            }
            Err(e) => prop_assert!(!e.reason().is_empty()),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// The Detailed Model under Raibert's controller, from random apexes with random gains on
    /// the three grounds: every stride is finite and the run's work-energy balance closes, or it
    /// falls with a named cause; never a panic or a NaN.
    #[test]
    fn monopod_runs_close_their_energy_balance_or_fall_typed(
        ground in prop::sample::select(vec!["soft", "moderate", "stiff"]),
        h0 in 0.3f64..0.5,
        xdot0 in 0.0f64..1.2,
        k_x in 0.0f64..0.3,
        torque in -3.0f64..3.0,
    ) {
        let segs = [GroundSegment { x_start: f64::NEG_INFINITY, ground: GroundType::preset(ground).unwrap() }];
        let m = Monopod { robot: DetailedMonopod::default(), segments: &segs, kp: 150.0, kd: 2.4, footprint: 0.01, sample_dt: 0.0 };
        let set = SetPoint { h_des: 0.32, xdot_des: 0.8 };
        let mut c = Raibert::new(RaibertGains { k_x, stance_torque: torque }, 0.3, 4.0, 12_000.0, xdot0, set);
        let run = m.run(&mut c, &|_, _| set, h0, xdot0, 3, &Settings::with_tolerance(1e-9, 1e-11));
        let run = run.map_err(|e| TestCaseError::fail(format!("not a fall but an error: {e}")))?;
        for r in &run.strides {
            prop_assert!(r.apex_height.is_finite() && r.forward_speed.is_finite(), "{r:?}");
        }
        if run.fell.is_none() {
            prop_assert_eq!(run.strides.len(), 3);
        }
        prop_assert!(run.energy_balance_error < 1e-6, "energy balance {:e} ({:?})", run.energy_balance_error, run.fell);
    }
}

/// The long run of the stride property (set PROPTEST_CASES, e.g. 1000000).
#[test]
#[ignore]
fn strides_long_run() {
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(100_000);
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig { cases, ..ProptestConfig::default() });
    let strategy = (any_model(), 0.05f64..5.0, -3.0f64..6.0, -1.5f64..1.5, -2.0f64..2.0, -0.5f64..0.5, -0.5f64..0.5);
    runner
        .run(&strategy, |(kind, z, vy, theta, alpha, c0, c1)| {
            let alpha = if kind == ModelKind::TdSlip { alpha } else { 0.0 };
            let (c0, c1) = if kind == ModelKind::MdSlip { (c0, c1) } else { (0.0, 0.0) };
            check_stride(kind, z, vy, theta, alpha, c0, c1)
        })
        .unwrap();
    eprintln!("{cases} strides checked");
}

//! Property tests (issue "Reliability"): over random inputs in and beyond the papers' ranges, the
//! apex map and the drops never panic, an "apex" outcome is finite, the conservative SLIP keeps
//! its energy stride to stride, drops close their work-energy balance, and every failure is typed.
//! The default run is short (CI); `PROPTEST_CASES=1000000 cargo test --release --test properties
//! -- --ignored` is the long one.

use hoplab::analysis::drop::BallDrop;
use hoplab::analysis::{stride, Apex};
use hoplab::ground::contact::{Lambda, Viscoplastic};
use hoplab::ground::Flat;
use hoplab::hybrid::Settings;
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

//! The apex map against ../shared/notes/reference-values.json and against physics.

use super::*;
use crate::ground::Flat;
use crate::hybrid::{dop853::Dop853, integrate, GuardSpec, NoObserver, OnStep, Phase, PhaseEnd};
use crate::models::active_slip::ActiveStance;
use crate::models::md_slip::{symmetric_times, MdStance};
use crate::models::{stance_energy, Leg, Model, ModelKind};

fn reference() -> serde_json::Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/reference-values.json");
    serde_json::from_str(&std::fs::read_to_string(path).expect("reference values")).unwrap()
}

fn tight() -> Settings {
    Settings::with_tolerance(1e-12, 1e-13)
}

fn one(model: &Model, z: f64, vy: f64, control: Control, s: &Settings) -> Stride {
    stride(model, &Flat, Apex::new(z, vy).unwrap(), &control, s, None)
}

#[test]
fn slip_apex_map_matches_reference_values() {
    let refv = reference();
    let rows = refv["slip_apex_map"]["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 36);
    let mut worst = 0.0f64;
    for row in rows {
        let f = |k: &str| row[k].as_f64().unwrap();
        let kind = if f("c") == 0.0 { ModelKind::Slip } else { ModelKind::DissipativeSlip };
        let model = Model::new(kind, f("k"), f("c")).unwrap();
        let s = one(&model, f("za0"), f("yd0"), Control::slip(f("theta_td")), &tight());
        let status = match &s.next {
            Ok(_) => "ok",
            Err(fall) => fall.code().as_str(),
        };
        assert_eq!(status, row["status"].as_str().unwrap(), "row {row}");
        let td = s.touchdown.unwrap();
        let lo = s.liftoff.unwrap();
        let errs = [
            (td.rdot - f("rd_td")).abs(),
            (td.thetadot - f("thd_td")).abs(),
            (s.stance_time().unwrap() - f("t_stance")).abs(),
            (lo.theta - f("theta_lo")).abs(),
        ];
        let mut errs = errs.to_vec();
        if let Ok(a) = s.next {
            errs.push((a.z - f("za1")).abs());
            errs.push((a.vy - f("yd1")).abs());
            errs.push((a.y - f("dy_stride")).abs());
        }
        for e in errs {
            assert!(e < 1e-9, "row {row}: error {e:e}");
            worst = worst.max(e);
        }
    }
    eprintln!("worst deviation from the reference over 36 rows: {worst:.2e}");
}

#[test]
fn conservative_slip_conserves_energy_over_one_and_1000_strides() {
    // A stable SLIP fixed point (reference slip_fixed_points row 3).
    let model = Model::new(ModelKind::Slip, 36.0, 0.0).unwrap();
    let control = Control::slip(0.4349372362269446);
    let start = Apex::new(1.02, 2.3).unwrap();
    let e0 = start.energy();
    let s = stride(&model, &Flat, start, &control, &Settings::default(), None);
    let e1 = s.next.as_ref().unwrap().energy();
    let rel1 = ((e1 - e0) / e0).abs();
    assert!(rel1 <= 1e-10, "one stride: {rel1:e}");
    // Energy is also conserved inside the stance, at touchdown and at liftoff.
    let (td, lo) = (s.touchdown.unwrap(), s.liftoff.unwrap());
    for ev in [td, lo] {
        let es = stance_energy(&ev.polar(), 36.0) + 0.0;
        assert!(((es - e0) / e0).abs() < 1e-10);
    }
    let strides = run_strides(&model, &Flat, start, &control, 1000, &Settings::default());
    assert_eq!(strides.len(), 1000);
    let last = strides.last().unwrap().next.as_ref().unwrap();
    let rel = ((last.energy() - e0) / e0).abs();
    eprintln!("relative energy error: 1 stride {rel1:.2e}, 1000 strides {rel:.2e}");
    assert!(rel <= 1e-8, "1000 strides: {rel:e}");
}

/// Dissipative SLIP stance augmented with the dissipated energy D' = c rdot^2.
struct Dissipation {
    k: f64,
    c: f64,
}
impl Phase<5, 1> for Dissipation {
    type Guard = usize;
    const GUARDS: [usize; 1] = crate::hybrid::indices();
    fn derivative(&self, _t: f64, x: &[f64; 5]) -> [f64; 5] {
        let [r, th, rd, thd, _] = *x;
        [
            rd,
            thd,
            r * thd * thd + self.k * (1.0 - r) - th.cos() - self.c * rd,
            (th.sin() - 2.0 * rd * thd) / r,
            self.c * rd * rd,
        ]
    }
    fn guards(&self, _t: f64, x: &[f64; 5]) -> [f64; 1] {
        [self.k * (1.0 - x[0]) - self.c * x[2]]
    }
    fn guard_specs(&self) -> [GuardSpec; 1] {
        [GuardSpec::terminal(crate::hybrid::Direction::Falling)]
    }
}

#[test]
fn dissipative_slip_loses_exactly_the_damper_work() {
    let (k, c) = (36.0, 0.96);
    let model = Model::new(ModelKind::DissipativeSlip, k, c).unwrap();
    let s = one(&model, 1.5, 1.5, Control::slip(0.4), &tight());
    let td = s.touchdown.unwrap();
    let x0 = [td.r, td.theta, td.rdot, td.thetadot, 0.0];
    let end =
        integrate::<Dop853<5>, _, _, 5, 1>(&Dissipation { k, c }, 0.0, x0, 20.0, &tight(), &mut NoObserver).unwrap();
    let PhaseEnd::Event(e) = end else { panic!() };
    let lost = s.start.energy() - s.next.unwrap().energy();
    // At liftoff k (1 - r) = c rdot > 0: the massless leg leaves with its spring still
    // compressed, and that elastic energy is lost from the body too.
    let r_lo = s.liftoff.unwrap().r;
    assert!(r_lo < 1.0);
    let spring = 0.5 * k * (1.0 - r_lo).powi(2);
    assert!((lost - e.x[4] - spring).abs() < 1e-10, "lost {lost} vs damper {} + spring {spring}", e.x[4]);
}

#[test]
fn event_times_agree_with_a_1e_13_tolerance_run() {
    let mut worst = 0.0f64;
    for (kind, c) in [(ModelKind::Slip, 0.0), (ModelKind::DissipativeSlip, 0.96), (ModelKind::TdSlip, 0.96)] {
        let model = Model::new(kind, 36.0, c).unwrap();
        let alpha = if kind == ModelKind::TdSlip { 0.3 } else { 0.0 };
        for (z, vy, th) in [(1.1, 0.5, 0.1), (1.5, 1.5, 0.4), (2.0, 3.0, 0.4), (1.02, 2.3, 0.4349372362269446)] {
            let control = Control { theta_td: th, alpha, ..Control::default() };
            let loose = one(&model, z, vy, control, &Settings::with_tolerance(1e-10, 1e-10));
            let fine = one(&model, z, vy, control, &Settings::with_tolerance(1e-13, 1e-14));
            for (a, b) in [
                (loose.touchdown.unwrap().t, fine.touchdown.unwrap().t),
                (loose.liftoff.unwrap().t, fine.liftoff.unwrap().t),
            ] {
                assert!((a - b).abs() <= 1e-10, "{kind:?} z {z} vy {vy}: {a} vs {b}, {:e}", (a - b).abs());
                worst = worst.max((a - b).abs());
            }
        }
    }
    eprintln!("event times at rtol 1e-10 vs 1e-13: worst difference {worst:.2e}");
}

/// Integrates `phase` at rtol 1e-13 over [0, t_end] and returns the largest difference to the
/// closed form `exact(t)`, sampled five times per step.
fn max_difference_to_closed_form<P: Phase<4, 0>>(
    phase: &P,
    x0: [f64; 4],
    t_end: f64,
    exact: impl Fn(f64) -> [f64; 4],
) -> f64 {
    let mut worst = 0.0f64;
    let mut compare = |d: &crate::hybrid::dop853::Dop853Dense<4>, ta: f64, tb: f64| {
        for j in 0..=4 {
            let t = ta + (tb - ta) * j as f64 / 4.0;
            let (a, b) = (crate::hybrid::Dense::eval(d, t), exact(t));
            for i in 0..4 {
                worst = worst.max((a[i] - b[i]).abs());
            }
        }
    };
    integrate::<Dop853<4>, _, _, 4, 0>(
        phase,
        0.0,
        x0,
        t_end,
        &Settings::with_tolerance(1e-13, 1e-14),
        &mut OnStep(&mut compare),
    )
    .unwrap();
    worst
}

/// MD-SLIP stance by numerical integration of eqs. 11-12 under laws 13 and 21.
struct MdNumeric(MdStance);
impl Phase<4, 0> for MdNumeric {
    type Guard = usize;
    const GUARDS: [usize; 0] = crate::hybrid::indices();
    fn derivative(&self, t: f64, x: &[f64; 4]) -> [f64; 4] {
        let st = &self.0;
        let [r, th, rd, thd] = *x;
        let dr_act = st.dr_act(t, x); // eq. 13
        let tau = st.torque(x); // eq. 21
        [
            rd,
            thd,
            r * thd * thd + st.k * (1.0 - r + dr_act) - th.cos() - st.c * rd, // eq. 11
            (th.sin() - 2.0 * rd * thd) / r + tau / (r * r),                  // eq. 12
        ]
    }
    fn guards(&self, _t: f64, _x: &[f64; 4]) -> [f64; 0] {
        []
    }
    fn guard_specs(&self) -> [GuardSpec; 0] {
        []
    }
}

fn max_md_difference(control: Control, z: f64, vy: f64) -> f64 {
    let leg = Leg::new(36.0, 0.96).unwrap();
    let model = Model::MdSlip(crate::models::MdSlip { leg });
    let s = one(&model, z, vy, control, &tight());
    let td = s.touchdown.unwrap();
    let st = MdStance::new(leg, &td.polar(), &control).unwrap();
    let t_lo = s.stance_time().unwrap();
    max_difference_to_closed_form(&MdNumeric(st), td.polar(), t_lo, |t| st.state(t))
}

#[test]
fn md_slip_closed_form_matches_integration_of_eqs_11_12() {
    let sym = max_md_difference(Control { theta_td: 0.49531462848264696, ..Control::default() }, 1.02, 2.3);
    let asym = max_md_difference(Control { theta_td: 0.45, c0: 0.3, c1: -0.1, alpha: 0.0 }, 1.3, 1.8);
    eprintln!("MD-SLIP closed form vs integration: symmetric {sym:.2e}, asymmetric {asym:.2e}");
    assert!(sym <= 1e-9 && asym <= 1e-9, "{sym:e} {asym:e}");
}

#[test]
fn md_slip_symmetric_fixed_point_matches_reference() {
    let refv = reference();
    let row = &refv["md_slip_symmetric_fixed_points"]["rows"][0];
    let f = |k: &str| row[k].as_f64().unwrap();
    let model = Model::new(ModelKind::MdSlip, f("k"), 0.96).unwrap();
    let s = one(&model, f("za"), f("yd"), Control { theta_td: f("theta_td"), ..Control::default() }, &tight());
    let a = s.next.as_ref().unwrap();
    assert!((a.z - f("za")).abs() < 1e-9 && (a.vy - f("yd")).abs() < 1e-9, "{a:?}");
    assert!((s.stance_time().unwrap() - f("t_stance")).abs() < 1e-9);
    // eq. 36: t_b = t_theta0 = t_s / 2 at the symmetric fixed point.
    let (t_b, t_th0) = symmetric_times(Leg::new(36.0, 0.96).unwrap(), &s.touchdown.unwrap().polar()).unwrap();
    assert!((t_b - t_th0).abs() < 1e-9 && (2.0 * t_b - f("t_stance")).abs() < 1e-9);
    // Symmetric: liftoff angle mirrors touchdown.
    assert!((s.liftoff.unwrap().theta + f("theta_td")).abs() < 1e-9);
}

#[test]
fn md_slip_damping_cancels() {
    // The closed loop does not depend on c (eq. 15): same stride for c = 0 and c = 0.96.
    let a = one(
        &Model::new(ModelKind::MdSlip, 36.0, 0.0).unwrap(),
        1.3,
        1.8,
        Control { theta_td: 0.45, c0: 0.3, c1: -0.1, alpha: 0.0 },
        &tight(),
    );
    let b = one(
        &Model::new(ModelKind::MdSlip, 36.0, 0.96).unwrap(),
        1.3,
        1.8,
        Control { theta_td: 0.45, c0: 0.3, c1: -0.1, alpha: 0.0 },
        &tight(),
    );
    assert_eq!(a.next.unwrap(), b.next.unwrap());
}

/// Active SLIP stance by integration of eqs. 11 and 6 with the actuator law of eq. 8.
struct ActiveNumeric(ActiveStance);
impl Phase<4, 0> for ActiveNumeric {
    type Guard = usize;
    const GUARDS: [usize; 0] = crate::hybrid::indices();
    fn derivative(&self, _t: f64, x: &[f64; 4]) -> [f64; 4] {
        let st = &self.0;
        let [r, th, rd, thd] = *x;
        let dr_act = st.dr_act(x);
        [
            rd,
            thd,
            r * thd * thd + st.leg.k * (1.0 - r + dr_act) - th.cos() - st.leg.c * rd,
            (th.sin() - 2.0 * rd * thd) / r,
        ]
    }
    fn guards(&self, _t: f64, _x: &[f64; 4]) -> [f64; 0] {
        []
    }
    fn guard_specs(&self) -> [GuardSpec; 0] {
        []
    }
}

#[test]
fn active_slip_closed_form_matches_integration_and_map_is_identity() {
    let leg = Leg::new(36.0, 0.96).unwrap();
    let model = Model::ActiveSlip(crate::models::ActiveSlip { leg });
    let s = one(&model, 1.3, 1.5, Control::slip(0.35), &tight());
    let a = s.next.as_ref().unwrap();
    // Sect. 4.1: the active SLIP enforces a symmetric gait, so its apex map is the identity.
    assert!((a.z - 1.3).abs() < 1e-12 && (a.vy - 1.5).abs() < 1e-12, "{a:?}");
    let td = s.touchdown.unwrap();
    let st = ActiveStance::new(leg, &td.polar()).unwrap();
    let t_lo = s.stance_time().unwrap();
    let worst = max_difference_to_closed_form(&ActiveNumeric(st), td.polar(), t_lo, |t| st.state(t));
    eprintln!("active SLIP closed form vs integration: {worst:.2e}");
    assert!(worst < 1e-9, "{worst:e}");
}

#[test]
fn td_slip_torque_vanishes_at_liftoff_and_alpha_zero_is_dissipative_slip() {
    let td_model = Model::new(ModelKind::TdSlip, 36.0, 0.96).unwrap();
    let dslip = Model::new(ModelKind::DissipativeSlip, 36.0, 0.96).unwrap();
    let c0 = Control { theta_td: 0.4, ..Control::default() };
    let a = one(&td_model, 1.5, 1.5, c0, &tight()).next.unwrap();
    let b = one(&dslip, 1.5, 1.5, c0, &tight()).next.unwrap();
    assert_eq!(a, b);
    // With alpha > 0 the torque does positive work: more energy at the next apex.
    let ca = Control { alpha: 0.5, ..c0 };
    let s = one(&td_model, 1.5, 1.5, ca, &tight());
    assert!(s.next.as_ref().unwrap().energy() > b.energy());
    // t_f equals the stance's own liftoff time.
    let crate::models::Model::TdSlip(m) = td_model else { unreachable!() };
    let x_td = s.touchdown.unwrap().polar();
    let (tf, _, _) = m.consistent_tf(x_td, 0.5 / x_td[3], &tight(), Default::default()).unwrap();
    assert!((tf - s.stance_time().unwrap()).abs() < 1e-11);
}

#[test]
fn falls_are_typed() {
    let slip = Model::new(ModelKind::Slip, 36.0, 0.0).unwrap();
    assert_eq!(one(&slip, 0.9, 1.0, Control::slip(0.2), &tight()).next, Err(Fall::NoTouchdown));
    assert_eq!(one(&slip, 1.1, 3.0, Control::slip(0.1), &tight()).next, Err(Fall::NoAscent));
    assert_eq!(one(&slip, 1.1, 0.5, Control::slip(0.4), &tight()).next, Err(Fall::Backward));
    // Very soft leg: hopping in place the body reaches the ground; running, the leg is
    // swept past the horizontal first.
    let soft = Model::new(ModelKind::Slip, 2.0, 0.0).unwrap();
    assert_eq!(one(&soft, 1.5, 0.0, Control::slip(0.0), &tight()).next, Err(Fall::FallGround));
    assert_eq!(one(&soft, 1.5, 1.0, Control::slip(0.3), &tight()).next, Err(Fall::LegPastHorizontal));
}

/// The paper's polar stance equations 5-6, as printed (with the liftoff guard).
struct PolarSlip {
    k: f64,
    c: f64,
}
impl Phase<4, 1> for PolarSlip {
    type Guard = usize;
    const GUARDS: [usize; 1] = crate::hybrid::indices();
    fn derivative(&self, _t: f64, x: &[f64; 4]) -> [f64; 4] {
        let [r, th, rd, thd] = *x;
        [rd, thd, r * thd * thd + self.k * (1.0 - r) - th.cos() - self.c * rd, (th.sin() - 2.0 * rd * thd) / r]
    }
    fn guards(&self, _t: f64, x: &[f64; 4]) -> [f64; 1] {
        [self.k * (1.0 - x[0]) - self.c * x[2]]
    }
    fn guard_specs(&self) -> [GuardSpec; 1] {
        [GuardSpec::terminal(crate::hybrid::Direction::Falling)]
    }
}

#[test]
fn cartesian_stance_agrees_with_the_polar_equations_5_6() {
    for (c, z, vy, th) in [(0.0, 1.1, 0.5, 0.1), (0.96, 1.5, 1.5, 0.4), (0.96, 2.0, 3.0, 0.4)] {
        let kind = if c == 0.0 { ModelKind::Slip } else { ModelKind::DissipativeSlip };
        let s = one(&Model::new(kind, 36.0, c).unwrap(), z, vy, Control::slip(th), &tight());
        let (td, lo) = (s.touchdown.unwrap(), s.liftoff.unwrap());
        let end = integrate::<Dop853<4>, _, _, 4, 1>(
            &PolarSlip { k: 36.0, c },
            0.0,
            td.polar(),
            20.0,
            &tight(),
            &mut NoObserver,
        )
        .unwrap();
        let PhaseEnd::Event(e) = end else { panic!() };
        assert!((e.t - (lo.t - td.t)).abs() < 1e-10, "stance time {} vs {}", e.t, lo.t - td.t);
        for (a, b) in e.x.iter().zip(lo.polar()) {
            assert!((a - b).abs() < 1e-10, "{:?} vs {:?}", e.x, lo.polar());
        }
    }
}

#[test]
fn a_wall_ahead_of_the_toe_stops_the_body() {
    use crate::ground::profiles::{Profile, Table};
    let model = Model::new(ModelKind::Slip, 36.0, 0.0).unwrap();
    let (start, control) = (Apex::new(1.2, 2.0).unwrap(), Control::slip(0.4));
    let flat = stride(&model, &Flat, start, &control, &tight(), None);
    let (y_toe, _) = flat.toe.unwrap();
    let y_lo = flat.liftoff.unwrap().y;
    assert!(flat.next.is_ok());
    // A step 1.2 high between the toe and the body's liftoff position.
    let wall = y_toe + 0.5 * (y_lo - y_toe);
    let terrain = Profile::Table(Table {
        y: vec![-10.0, wall - 0.01, wall, 20.0],
        height: vec![0.0, 0.0, 1.2, 1.2],
        periodic: false,
    });
    let s = stride(&model, &terrain, start, &control, &tight(), None);
    assert_eq!(s.next, Err(Fall::BodyHitsTerrain));
    // The same wall far behind the hopper changes nothing.
    let behind =
        Profile::Table(Table { y: vec![-10.0, -5.01, -5.0, 20.0], height: vec![0.8, 0.8, 0.0, 0.0], periodic: false });
    let (a, b) = (stride(&model, &behind, start, &control, &tight(), None).next.unwrap(), flat.next.unwrap());
    assert!((a.z - b.z).abs() < 1e-12 && (a.vy - b.vy).abs() < 1e-12, "{a:?} vs {b:?}");
}

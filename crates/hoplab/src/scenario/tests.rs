use super::*;

const FIG4: &str = include_str!("../../../../scenarios/paper1-fig4.toml");

#[test]
fn the_committed_scenarios_parse() {
    for text in [
        FIG4,
        include_str!("../../../../scenarios/paper1-fig5-6.toml"),
        include_str!("../../../../scenarios/paper1-fig7.toml"),
        include_str!("../../../../scenarios/hopper-10s.toml"),
        include_str!("../../../../scenarios/ground-memory.toml"),
        include_str!("../../../../scenarios/friction-block.toml"),
        include_str!("../../../../scenarios/paper1-fig10.toml"),
        include_str!("../../../../scenarios/paper1-fig12.toml"),
        include_str!("../../../../scenarios/paper1-fig2.toml"),
    ] {
        Scenario::parse(text).unwrap();
    }
    // Every paper-2 scenario parses, whatever its kind.
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.file_name().unwrap().to_string_lossy().starts_with("paper2-") {
            let s = Scenario::parse(&std::fs::read_to_string(&path).unwrap());
            assert!(matches!(s, Ok(Scenario::Paper2(_))), "{}: {s:?}", path.display());
            n += 1;
        }
    }
    assert!(n >= 10, "{n} paper-2 scenarios");
}

/// Paper-2 kinds refuse unknown fields and bad values, naming the field.
#[test]
fn paper2_scenarios_name_the_field() {
    let base = include_str!("../../../../scenarios/paper2-fig2.toml");
    let err = |t: &str| Scenario::parse(t).unwrap_err().to_string();
    assert!(err(&base.replace("theta = ", "theta_td = ")).contains("theta_td"));
    assert!(err(&base.replace("model = \"slip\"", "model = \"unicycle\"")).contains("unicycle"));
    assert!(err(&base.replace("z = 1.02", "z = 1.02\nk = -3")).contains("k = -3"));
    assert!(err(&base.replace("theta = 0.4349372362269446", "theta = 2.0")).contains("theta = 2"));
    let map = include_str!("../../../../scenarios/paper2-fig5.toml");
    assert!(err(&map.replace("100x100", "100by100")).contains("grid"));
    let sweep = include_str!("../../../../scenarios/paper2-tables4-6.toml");
    assert!(err(&sweep.replace("steps = 1000", "steps = 0")).contains("steps"));
    // The sweeps' own fields: each kind refuses the other's (its config has no such field,
    // so the TOML error names it with its line), and bad values name the field.
    let e = err(&sweep.replace("steps = 1000", "steps = 1000\ndesired = \"1.5,3.2\""));
    assert!(e.contains("unknown field `desired`") && e.contains("line"), "{e}");
    assert!(err(&sweep.replace("steps = 1000", "steps = 1000\nperturb = 0.5")).contains("perturb"));
    let table7 = include_str!("../../../../scenarios/paper2-table7.toml");
    assert!(err(&table7.replace("steps = 1000", "steps = 1000\ndesired = \"1.5\"")).contains("desired"));
    assert!(err(&table7.replace("steps = 1000", "steps = 1000\nperturb = 1e-6")).contains("perturb"));
    let ok = table7.replace("steps = 1000", "steps = 1000\ndesired = \"1.5,3.2\"\nensemble = 2\nseed = 4");
    assert!(Scenario::parse(&ok).is_ok());
}

#[test]
fn malformed_scenarios_name_the_field() {
    let err = |t: &str| match Scenario::parse(t) {
        Ok(_) => panic!("accepted:\n{t}"),
        Err(e) => e.to_string(),
    };
    let e = err("kind = \"drops\"\ntitle = 3");
    assert!(e.contains("line"), "TOML errors carry their position: {e}");
    let e = err(&FIG4.replace("height = 0.5", "height = 0.5\nheigth = 1.0"));
    assert!(e.contains("heigth"), "{e}");
    let e = err(&FIG4.replacen("mass = 1.0", "mass = -1.0", 1));
    assert!(e.starts_with("line 16: drop[0].mass = -1"), "the value's line: {e}");
    let e = err(&FIG4.replacen("model = \"viscoplastic\", k_g = 8e4", "model = \"viscoplastic\", k_g = 0.0", 1));
    assert!(e.contains("drop[0].kg = 0"), "{e}");
    let e = err(&FIG4.replacen("ball = { mass = 1.0 }", "", 1));
    assert!(e.contains("exactly one of"), "{e}");
    let e = err(&FIG4.replace("[solver]\nrtol = 1e-12", "[solver]\nrtol = 0.5"));
    assert!(e.starts_with("line 10: solver.rtol = 0.5"), "{e}");
}

/// A run that falls: the region where it fell says so, the regions after it are "not
/// reached" (not fallen, no strides), and without `[solver] sample_dt` no series is sampled.
#[test]
fn a_fall_marks_its_region_and_leaves_the_rest_unreached() {
    let text = include_str!("../../../../scenarios/paper1-fig10.toml")
        .replace("k_x = 0.05", "k_x = 0.15")
        .replace("stance_torque = -2.0", "stance_torque = -1.0")
        .replace("sample_dt = 1e-3\n", "");
    let Scenario::Monopod(s) = Scenario::parse(&text).unwrap() else { panic!("monopod") };
    let run = s.run(ControllerName::Raibert).unwrap();
    assert!(run.fell.is_some() && run.samples.is_empty());
    let r = s.regions(&run);
    assert!(r[0].reached && !r[0].fell && r[0].strides > 0);
    assert!(r[1].reached && r[1].fell, "{:?}", r[1]);
    assert!(!r[2].reached && !r[2].fell && r[2].strides == 0, "{:?}", r[2]);
}

/// `[solver] method` chooses the integrator: Fig. 2's MP run under DOPRI5 ends at the same
/// apex as under DOP853 to the tolerance (and not bit for bit: the method really changed).
#[test]
fn the_solver_section_chooses_the_method() {
    let text = include_str!("../../../../scenarios/paper1-fig2.toml");
    let run = |t: &str| {
        let Scenario::SimpleMonopod(s) = Scenario::parse(t).unwrap() else { panic!("simple-monopod") };
        let r = s.run(ControllerName::Mp).unwrap();
        let last = *r.strides.last().unwrap();
        (last.apex_height, last.forward_speed)
    };
    let a = run(text);
    let b = run(&text.replace("[solver]\nrtol = 1e-10", "[solver]\nmethod = \"dopri5\"\nrtol = 1e-10"));
    assert!(a != b, "the method did not change");
    assert!((a.0 - b.0).abs() < 1e-7 && (a.1 - b.1).abs() < 1e-7, "{a:?} vs {b:?}");
    let e = Scenario::parse(&text.replace("[solver]\nrtol = 1e-10", "[solver]\nmethod = \"euler\""));
    assert!(e.unwrap_err().to_string().contains("euler"));
}

#[test]
fn friction_coefficients_are_checked() {
    let text = include_str!("../../../../scenarios/friction-block.toml");
    let e = Scenario::parse(&text.replace("mu_c = 0.5", "mu_c = 0.8")).unwrap_err().to_string();
    assert!(e.contains("slide.mu_c = 0.8") && e.contains("must not exceed the static one"), "{e}");
}

/// hoplab's departures from Table 2 switched on one by one (eq. 41 solved numerically
/// throughout): the worst steady speed error on the Fig. 10 course shrinks at every step, from
/// about 12 % (eqs. 45-47 as printed) to within 2 % (docs/paper-deviations.md, "Energies"); the
/// runs in between are named x-mp-ii-custom.
#[test]
fn xmp2_switches_close_the_speed_gap_step_by_step() {
    let Scenario::Monopod(mut s) =
        Scenario::parse(include_str!("../../../../scenarios/paper1-fig10-as-printed.toml")).unwrap()
    else {
        panic!("monopod scenario")
    };
    s.solver.sample_dt = None;
    s.x_mp_ii.eq41 = Some(true);
    let mut worst = Vec::new();
    for step in 0..5 {
        let o = &mut s.x_mp_ii;
        o.full_energies = Some(step >= 1);
        o.ringing = Some(step >= 2);
        o.apex_to_apex = Some(step >= 3);
        o.measured_leg_length = Some(step >= 4);
        let run = s.run(ControllerName::XMpIi).unwrap();
        assert!(run.fell.is_none());
        assert_eq!(run.controller, "x-mp-ii-custom");
        let w = s.regions(&run).iter().map(|r| (r.xdot_mean / r.xdot_des - 1.0).abs()).fold(0.0, f64::max);
        worst.push(w);
    }
    eprintln!(
        "worst speed error by step: {:?}",
        worst.iter().map(|w| format!("{:.2}%", 100.0 * w)).collect::<Vec<_>>()
    );
    assert!(worst.windows(2).all(|w| w[1] < w[0]), "{worst:?}");
    assert!(worst[0] > 0.08 && worst[4] < 0.02, "{worst:?}");
}

/// x-MP-II as printed (Table 2, scenarios/paper1-fig10-as-printed.toml) on the Fig. 10 course:
/// it hops through, its heights within 1 %, but its speed 8-15 % short on every ground (eqs.
/// 45-46 leave out the leg, eq. 47 sets an apex energy against a liftoff one;
/// docs/paper-deviations.md); the region summary names the variant.
#[test]
fn fig10_xmp2_as_printed_falls_short_in_speed() {
    let Scenario::Monopod(s) =
        Scenario::parse(include_str!("../../../../scenarios/paper1-fig10-as-printed.toml")).unwrap()
    else {
        panic!("monopod scenario")
    };
    assert_eq!(s.x_mp_ii.variant, XMpIiVariant::AsPrinted);
    let run = s.run(ControllerName::XMpIi).unwrap();
    assert!(run.fell.is_none() && run.energy_balance_error < 1e-6);
    for r in s.regions(&run) {
        assert_eq!(r.controller, "x-mp-ii-as-printed");
        let (eh, ev) = (r.h_mean / r.h_des - 1.0, r.xdot_mean / r.xdot_des - 1.0);
        eprintln!("as printed, {}: height {:+.2}%, speed {:+.2}%", r.ground, 100.0 * eh, 100.0 * ev);
        assert!(eh.abs() < 0.01 && (-0.15..-0.08).contains(&ev), "{r:?}");
    }
    let bad =
        include_str!("../../../../scenarios/paper1-fig10-as-printed.toml").replace("\"as-printed\"", "\"printed\"");
    assert!(Scenario::parse(&bad).unwrap_err().to_string().contains("as-printed"));
}

/// Paper 1, Fig. 10 (scenarios/paper1-fig10.toml): x-MP-II holds the commanded apex height
/// within 1% and the speed within 2% on stiff, moderate and soft ground (last five strides of
/// each region); MP's height error grows as the ground softens; Raibert's controller (with
/// the gains chosen from scenarios/paper1-raibert-gains.toml) misses the speed on the stiff
/// ground and falls on the moderate one; no run exceeds tau_max; every run closes its energy
/// balance.
#[test]
fn fig10_xmp2_holds_the_apex_height_and_mp_drifts_as_the_ground_softens() {
    let Scenario::Monopod(s) = Scenario::parse(include_str!("../../../../scenarios/paper1-fig10.toml")).unwrap() else {
        panic!("monopod scenario")
    };
    let mut mp_err = Vec::new();
    for c in [ControllerName::Raibert, ControllerName::Mp, ControllerName::XMpIi] {
        let run = s.run(c).unwrap();
        assert!(run.max_torque <= s.robot.tau_max + 1e-12, "{}: {}", c.as_str(), run.max_torque);
        assert!(run.strides.iter().all(|r| r.stance.torque.abs() <= s.robot.tau_max));
        assert!(run.energy_balance_error < 1e-6, "{}: {}", c.as_str(), run.energy_balance_error);
        for r in s.regions(&run) {
            eprintln!(
                "{:8} {:9} h_mean {:.4} ({:+.2}%) xdot_mean {:.4} ({:+.2}%), {} strides",
                r.controller,
                r.ground,
                r.h_mean,
                100.0 * (r.h_mean / r.h_des - 1.0),
                r.xdot_mean,
                100.0 * (r.xdot_mean / r.xdot_des - 1.0),
                r.strides
            );
            let h_err = (r.h_mean / r.h_des - 1.0).abs();
            if c == ControllerName::Raibert {
                match r.region {
                    0 => assert!(!r.fell && r.xdot_mean < 0.9 * r.xdot_des, "Raibert on stiff ground: {r:?}"),
                    1 => assert!(r.fell, "Raibert falls on the moderate ground: {r:?}"),
                    _ => assert!(!r.reached, "{r:?}"),
                }
                continue;
            }
            assert!(r.strides >= 5 && !r.fell, "{} fell or too few strides on {}", r.controller, r.ground);
            match c {
                ControllerName::XMpIi => {
                    assert!(h_err < 0.01, "x-MP-II height error {h_err} on {}", r.ground);
                    let v_err = (r.xdot_mean / r.xdot_des - 1.0).abs();
                    assert!(v_err < 0.02, "x-MP-II speed error {v_err} on {}", r.ground);
                }
                _ => mp_err.push(h_err),
            }
        }
    }
    assert!(mp_err.windows(2).all(|w| w[1] > w[0]), "MP's height error grows as the ground softens: {mp_err:?}");
}

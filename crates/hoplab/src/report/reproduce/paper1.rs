//! The report's entries for paper 1 (Vasilopoulos et al., RAS 2018): the Simple Model, the drops
//! on compliant ground, the monopod's runs, gains, set points and noise.

use super::*;
use crate::hybrid::Settings;
use crate::report::figure::{self as plot, Panel, Series, Style};
use anyhow::{Context, Result};

/// A committed scenario file's drops, run (one definition for `hoplab run` and the report).
pub fn scenario_drops(text: &str) -> Result<(crate::scenario::DropsScenario, Vec<crate::report::paper1::DropRow>)> {
    match crate::scenario::Scenario::parse(text)? {
        crate::scenario::Scenario::Drops(s) => {
            let (rows, _) = crate::report::paper1::drops(&s)?;
            Ok((s, rows))
        }
        _ => anyhow::bail!("not a drops scenario"),
    }
}

pub fn paper1_fig4(ctx: &Ctx) -> Result<Outcome> {
    use crate::report::paper1::{force_depth, DropRow};
    let (s, rows) = scenario_drops(include_str!("../../../../../scenarios/paper1-fig4.toml"))?;
    let mut runs: Vec<(f64, &DropRow)> = Vec::new();
    for (spec, row) in s.drop.iter().zip(&rows) {
        let law = spec.ground.law()?.context("compliant ground")?;
        runs.push((law.lambda_r(1), row));
    }
    let mut body = String::from("| lambda | max depth [mm] | permanent depth [mm] | energy lost [J] | max force [N] | contact [ms] | energy balance |\n|---|---|---|---|---|---|---|\n");
    for (l, o) in &runs {
        let _ = writeln!(
            body,
            "| {l} | {:.4} | {:.4} | {:.4} | {:.2} | {:.3} | {:.1e} |",
            1e3 * o.max_depth,
            1e3 * o.residual_depth,
            o.energy_lost,
            o.max_force,
            1e3 * o.impact_duration,
            o.energy_balance_error
        );
    }
    // The shared notes' independent values (lambda = 1 and 2).
    let refv: serde_json::Value =
        serde_json::from_str(include_str!("../../../../../tests/data/reference-values.json"))?;
    let mut worst: f64 = 0.0;
    for row in refv["viscoplastic_ball_drop"]["rows"].as_array().context("reference rows")? {
        let l = row["lambda"].as_f64().context("lambda")?;
        let Some((_, o)) = runs.iter().find(|r| r.0 == l) else { continue };
        for (ours, key) in [
            (o.max_depth, "y_cmax_m"),
            (o.residual_depth, "y_e_m"),
            (o.energy_lost, "energy_lost_J"),
            (o.max_force, "max_force_N"),
            (o.impact_duration, "contact_duration_s"),
        ] {
            let r = row[key].as_f64().context("value")?;
            worst = worst.max((ours - r).abs() / r.abs().max(1e-3));
        }
    }
    let increasing = |f: fn(&DropRow) -> f64| runs.windows(2).all(|w| f(w[1].1) > f(w[0].1));
    let same_compression = runs.iter().all(|r| (r.1.max_depth - runs[0].1.max_depth).abs() < 1e-12);
    let files = ctx.out.figure(
        &ctx.dir,
        "paper1-fig4",
        &[force_depth("Impact curves for several lambda (paper 1, Fig. 4)", &rows)],
        1,
        (900, 600),
    )?;
    body += &animation(ctx, "paper1-fig4", &crate::report::paper1::drops_page(&s, &rows))?;
    Ok(Outcome {
        parameters: "scenarios/paper1-fig4.toml: 1 kg, dropped from rest at 0.5 m, g = 9.81; k_g = 8e4 N/m^1.5, n = 1.5, b_g = 1.5 c_a k_g with c_a = 0.2; lambda_c = 1, lambda_r = lambda fixed; DOP853 at rtol 1e-12 with every switch event-located".into(),
        body,
        figures: names(&files),
        checks: vec![
            check("Against the shared notes' reference values (lambda = 1, 2)", format!("worst relative difference {worst:.1e}"), "independent SciPy solution", worst < 1e-6),
            check("Permanent deformation grows with lambda", "see the table".into(), "with lambda increasing, the permanent deformation increases", increasing(|o| o.residual_depth)),
            check("Losses grow with lambda", "see the table".into(), "the area under the curve corresponds to interaction losses; these increase with lambda", increasing(|o| o.energy_lost)),
            check("The compression phase is the same for every lambda", format!("max depth {:.4} mm for all", 1e3 * runs[0].1.max_depth), "even though the compression phase is the same", same_compression),
        ],
    })
}

pub fn paper1_fig5_6(ctx: &Ctx) -> Result<Outcome> {
    use crate::analysis::contact::two_body_drop::TwoBodyDrop;
    let text = include_str!("../../../../../scenarios/paper1-fig5-6.toml");
    let crate::scenario::Scenario::Drops(s) = crate::scenario::Scenario::parse(text)? else {
        anyhow::bail!("paper1-fig5-6.toml is not a drops scenario")
    };
    let crate::scenario::Drop::TwoBody(base) = s.drop[0].build(0)? else {
        anyhow::bail!("paper1-fig5-6.toml: expected a two-body drop")
    };
    let drop = |b: f64| TwoBodyDrop { damping: b, ..base };
    let (loose, tight) = (Settings::with_tolerance(1e-10, 1e-12), Settings::with_tolerance(1e-12, 1e-14));
    let mut body = String::from("| leg damping B [N s/m] | recompressions | rebounds | remaining compression [mm] | max depth [mm] | max force [N] | ground / damper loss [mJ] | energy balance | same at rtol x 1/100 |\n|---|---|---|---|---|---|---|---|---|\n");
    let mut worst_balance: f64 = 0.0;
    let mut stable_tol = true;
    let mut at3 = None;
    for b in [0.0, 1.0, 3.0, 6.0, 10.0] {
        let o = drop(b).run(&loose, 1e-5)?;
        let t = drop(b).run(&tight, 0.0)?;
        let same = t.recompressions == o.recompressions && (t.residual_depth - o.residual_depth).abs() < 1e-9;
        stable_tol &= same;
        worst_balance = worst_balance.max(o.energy_balance_error);
        let _ = writeln!(
            body,
            "| {b} | {} | {} | {:.4} | {:.4} | {:.2} | {:.3} / {:.3} | {:.1e} | {} |",
            o.recompressions,
            o.rebounds,
            1e3 * o.residual_depth,
            1e3 * o.max_depth,
            o.max_force,
            1e3 * o.energy_lost,
            1e3 * o.damper_loss,
            o.energy_balance_error,
            if same { "yes" } else { "no" }
        );
        if b == 3.0 {
            at3 = Some(o);
        }
    }
    let o = at3.context("B = 3 run")?;
    // Sect. 5: the paper's simulations end an impact when the force drops below 5 N. The depth at
    // the last fall through 5 N (linear between the 10 us samples) is its remaining compression.
    let at_5n = o
        .samples
        .windows(2)
        .rfind(|w| w[0].force >= 5.0 && w[1].force < 5.0)
        .map(|w| w[0].depth + (w[1].depth - w[0].depth) * (w[0].force - 5.0) / (w[0].force - w[1].force))
        .context("the force never fell through 5 N")?;
    let _ = write!(
        body,
        "\nThe paper does not state the leg damping; B = 3 N s/m is the leg damping b of its simple model (Sect. 2). The remaining compression at force zero is {:.3} mm against the paper's \"about 0.45 mm\", for every damping tried (0-10 N s/m). The paper ends an impact when the force drops below 5 N (Sect. 5): read there, the foot is {:.3} mm deep (B = 3 N s/m).\n",
        1e3 * o.residual_depth,
        1e3 * at_5n
    );
    let panel = Panel {
        title: "Two-body drop, B = 3 N s/m: ground force against the foot's depth (paper 1, Fig. 6)".into(),
        x_label: "penetration depth [mm]".into(),
        y_label: "ground force [N]".into(),
        series: vec![Series::line(
            "ground force",
            plot::BLUE,
            o.samples.iter().map(|s| (1e3 * s.depth, s.force)).collect(),
        )],
        equal_aspect: false,
    };
    let files = ctx.out.figure(&ctx.dir, "paper1-fig6", &[panel], 1, (900, 600))?;
    Ok(Outcome {
        parameters: "scenarios/paper1-fig5-6.toml: upper 4 kg, lower 0.1 kg, leg spring 12,000 N/m of rest length 0.30 m, dropped from rest with the foot 1 cm above the ground; k_g = 1e6 N/m^1.5, n = 1.5, c_a = 0.2, eq. 20 with a = 0.5, beta = 1; DOP853 at rtol 1e-10 (and 1e-12 for the check)".into(),
        body,
        figures: names(&files),
        checks: vec![
            check("Recompressions at B = 3 N s/m", format!("{}", o.recompressions), "5 recompressions (Fig. 6)", o.recompressions == 5),
            check(
                "Remaining compression under the paper's 5 N end-of-impact reading, within 25 % of 0.45 mm",
                format!("{:.3} mm at 5 N ({:.3} mm at force zero)", 1e3 * at_5n, 1e3 * o.residual_depth),
                "about 0.45 mm remaining compression (Fig. 6)",
                (at_5n / 0.45e-3 - 1.0).abs() < 0.25,
            ),
            check("Work-energy balance of every drop", format!("worst {worst_balance:.1e}"), "closes to 1e-6 (issue)", worst_balance < 1e-6),
            check("Counts and depth unchanged with the tolerance tightened 100 times", if stable_tol { "unchanged".into() } else { "changed".into() }, "insensitive to the integrator", stable_tol),
        ],
    })
}

pub fn paper1_fig7(ctx: &Ctx) -> Result<Outcome> {
    let (_, rows) = scenario_drops(include_str!("../../../../../scenarios/paper1-fig7.toml"))?;
    let files = ctx.out.figure(&ctx.dir, "paper1-fig7", &crate::report::paper1::force_time(&rows), 1, (900, 800))?;
    let mut body = String::from("| case | recompressions | rebounds | rebound intervals [ms from first contact] | stance [ms] |\n|---|---|---|---|---|\n");
    for r in &rows {
        let t0 = r.samples.first().map(|x| x.t).unwrap_or(0.0);
        let iv: Vec<String> =
            r.rebound_intervals.iter().map(|[a, b]| format!("{:.2}-{:.2}", 1e3 * (a - t0), 1e3 * (b - t0))).collect();
        let _ = writeln!(
            body,
            "| {} | {} | {} | {} | {:.2} |",
            r.label,
            r.recompressions,
            r.rebounds,
            if iv.is_empty() { "none".into() } else { iv.join(", ") },
            1e3 * r.impact_duration
        );
    }
    let (a, b) = (&rows[0], &rows[1]);
    // The rebound ends long before the stance: the lower body lands again and the stance goes on.
    let later = b.rebound_intervals.first().map(|iv| iv[1] - b.samples[0].t < 0.5 * b.impact_duration).unwrap_or(false);
    Ok(Outcome {
        parameters: "scenarios/paper1-fig7.toml: the Fig. 6 two-body system (k = 12,000 N/m, 1 cm), and a softer leg (3,000 N/m) dropped from 5 cm, both on k_g = 1e6 N/m^1.5 with eq. 20 (a = 0.5, beta = 1), B = 3 N s/m; the paper does not give its two cases' parameters".into(),
        body,
        figures: names(&files),
        checks: vec![
            check("Case 1: successive recompressions without liftoff", format!("{} recompressions, {} rebounds", a.recompressions, a.rebounds), "the lower body undergoes a number of successive recompressions, without liftoff", a.recompressions > 0 && a.rebounds == 0),
            check("Case 2: the lower body lifts off, the stance ends much later", format!("{} rebound(s), stance {:.1} ms", b.rebounds, 1e3 * b.impact_duration), "a liftoff of the lower body occurs, without liftoff of the system CoM, which occurs much later", b.rebounds > 0 && later),
        ],
    })
}

/// One region of a monopod run as a row of Fig. 10's table (errors in %).
pub fn region_row(body: &mut String, r: &crate::scenario::RegionSummary) {
    let _ = writeln!(
        body,
        "| {} | {} | {:.3} | {:.4} | {:+.2}% | {:.2} | {:.4} | {:+.2}% | {} | {} |",
        r.controller,
        r.ground,
        r.h_des,
        r.h_mean,
        100.0 * (r.h_mean / r.h_des - 1.0),
        r.xdot_des,
        r.xdot_mean,
        100.0 * (r.xdot_mean / r.xdot_des - 1.0),
        r.strides,
        r.fell
    );
}

pub fn paper1_fig10(ctx: &Ctx) -> Result<Outcome> {
    use crate::scenario::{ControllerName, Scenario};
    let Scenario::Monopod(s) = Scenario::parse(include_str!("../../../../../scenarios/paper1-fig10.toml"))? else {
        anyhow::bail!("paper1-fig10.toml is not a monopod scenario")
    };
    let mut body = String::from("| controller | ground | h_des [m] | h_mean [m] | error | xdot_des [m/s] | xdot_mean [m/s] | error | strides | fell |\n|---|---|---|---|---|---|---|---|---|---|\n");
    let (mut h_ok, mut v_ok, mut mp_err, mut raibert_fell, mut torque_ok) = (true, true, Vec::new(), false, true);
    let (mut worst_h, mut worst_v) = (0.0f64, 0.0f64);
    let (mut strides, mut views) = (Vec::new(), Vec::new());
    let mut stiff_speed: Vec<(&str, f64)> = Vec::new();
    // x-MP-II as printed (Table 2) runs beside hoplab's energy-balanced x-MP-II.
    let mut printed = s.clone();
    printed.x_mp_ii.variant = crate::scenario::XMpIiVariant::AsPrinted;
    let (mut printed_h, mut printed_v, mut printed_fell) = (0.0f64, 0.0f64, false);
    for (c, printed_run) in [
        (ControllerName::Raibert, false),
        (ControllerName::Mp, false),
        (ControllerName::XMpIi, false),
        (ControllerName::XMpIi, true),
    ] {
        let sc = if printed_run { &printed } else { &s };
        let run = sc.run(c)?;
        if printed_run {
            for r in sc.regions(&run) {
                region_row(&mut body, &r);
                printed_h = printed_h.max((r.h_mean / r.h_des - 1.0).abs());
                printed_v = printed_v.max((r.xdot_mean / r.xdot_des - 1.0).abs());
                printed_fell |= r.fell;
            }
            strides.push((run.controller, run.strides));
            continue;
        }
        views.push(crate::report::paper1::monopod_view(&s, c, &run));
        torque_ok &= run.max_torque <= s.robot.tau_max + 1e-12;
        for r in s.regions(&run) {
            let (eh, ev) = (r.h_mean / r.h_des - 1.0, r.xdot_mean / r.xdot_des - 1.0);
            region_row(&mut body, &r);
            match c {
                ControllerName::XMpIi => {
                    h_ok &= eh.abs() < 0.01;
                    v_ok &= ev.abs() < 0.02;
                    worst_h = worst_h.max(eh.abs());
                    worst_v = worst_v.max(ev.abs());
                }
                ControllerName::Mp => mp_err.push(eh.abs()),
                ControllerName::Raibert => raibert_fell |= r.fell,
            }
            if r.region == 0 && c != ControllerName::XMpIi && !r.fell {
                stiff_speed.push((c.as_str(), ev));
            }
        }
        strides.push((c.as_str().to_string(), run.strides));
    }
    // Fig. 10's panels: (a) apex height and (b) forward speed per stride, the commanded values
    // dashed, the region boundaries (stiff / moderate / soft) dotted.
    let animations = views;
    let views: Vec<(&str, &[crate::analysis::monopod::monopod_run::StrideRow])> =
        strides.iter().map(|(n, r)| (n.as_str(), r.as_slice())).collect();
    let files = crate::report::paper1::apex_plot(ctx.out, &ctx.dir, "paper1-fig10", "Paper 1, Fig. 10", &views)?;
    body += &animation(ctx, "paper1-fig10", &crate::report::paper1::monopod_page(&s, animations))?;
    body += "\nMeans over the last five strides of each region. Region lengths (4 m each) and MP's reading are hoplab's choices; Raibert's gains (k_x = 0.125 s, stance torque -1 N m) come from the gain map of entry paper1-raibert-gains (docs/paper-deviations.md). x-mp-ii is hoplab's energy-balanced x-MP-II (the default); x-mp-ii-as-printed is Table 2 as printed (`[x_mp_ii] variant = \"as-printed\"`, scenarios/paper1-fig10-as-printed.toml), whose eqs. 45-46 leave out the leg's mass and eq. 47 sets an apex energy against a liftoff one.\n";
    let mp_grows = mp_err.windows(2).all(|w| w[1] > w[0]);
    Ok(Outcome {
        parameters: "scenarios/paper1-fig10.toml: the DM of Table 4 on Table 3's stiff, moderate and soft ground (Hunt-Crossley, c_a = 0.2, n = 1.5; friction mu_s / mu_c), h_des 0.32 / 0.33 / 0.34 m, xdot_des = 0.8 m/s, from h0 = 0.32 m, xdot0 = 1.0 m/s, 60 strides per controller, DOP853 at rtol 1e-8".into(),
        body,
        figures: names(&files),
        checks: vec![
            check("x-MP-II apex height within 1% on every ground", format!("worst {:.2}%", 100.0 * worst_h), "the x-MP-II always converges to the desired apex height", h_ok),
            check("x-MP-II forward speed within 2% on every ground", format!("worst {:.2}%", 100.0 * worst_v), "... and forward speed", v_ok),
            check(
                "x-MP-II as printed (Table 2: eqs. 42, 45-47) within 1% / 2% on every ground",
                format!("worst height {:.2}%, speed {:.2}%{}", 100.0 * printed_h, 100.0 * printed_v, if printed_fell { ", fell" } else { "" }),
                "the x-MP-II always converges to the desired apex height and forward speed",
                !printed_fell && printed_h < 0.01 && printed_v < 0.02,
            ),
            check("MP's errors grow as the ground softens", format!("height errors {:?}", mp_err.iter().map(|e| format!("{:.1}%", 100.0 * e)).collect::<Vec<_>>()), "the deviation from the desired goals increases", mp_grows),
            check(
                "Raibert's and MP's speeds miss 0.8 m/s on the stiff ground (by more than 2 %)",
                stiff_speed.iter().map(|(c, e)| format!("{c} {:+.1}%", 100.0 * e)).collect::<Vec<_>>().join(", "),
                "when the ground is stiff, Raibert's and the MP fail to reach the desired velocities",
                stiff_speed.len() == 2 && stiff_speed.iter().all(|(_, e)| e.abs() > 0.02),
            ),
            check("Raibert's controller fails on the moderate ground", if raibert_fell { "fell".into() } else { "did not fall (its height drifts instead)".into() }, "fails to maintain stability", raibert_fell),
            check("Torque never exceeds tau_max", if torque_ok { "within 4 N m".into() } else { "exceeded".into() }, "never violates the torque bounds (Fig. 13)", torque_ok),
        ],
    })
}

/// A committed setpoint-map scenario.
pub fn map_scenario(text: &str) -> Result<crate::scenario::MonopodScenario> {
    match crate::scenario::Scenario::parse(text)? {
        crate::scenario::Scenario::Monopod(s) if s.map.is_some() => Ok(s),
        _ => anyhow::bail!("not a setpoint-map scenario"),
    }
}

pub fn paper1_raibert_gains(ctx: &Ctx) -> Result<Outcome> {
    use crate::scenario::Scenario;
    let s = map_scenario(include_str!("../../../../../scenarios/paper1-raibert-gains.toml"))?;
    let (cells, _) = crate::report::paper1::run_map(&s, &|| {})?;
    let m = s.map.as_ref().context("map")?;
    let mut body = String::from("Each cell: where the 60-stride run fell (region 0 stiff, 1 moderate, 2 soft), or its apex height / speed error on the last region reached [%].\n\n| stance torque [N m] \\ k_x [s] |");
    for i in 0..m.x.n {
        let _ = write!(body, " {:.3} |", m.x.value(i));
    }
    body += "\n|---|";
    body += &"---|".repeat(m.x.n);
    for j in (0..m.y.n).rev() {
        let _ = write!(body, "\n| {:.1} |", m.y.value(j));
        for c in cells.iter().filter(|c| c.y == m.y.value(j)) {
            let _ = match c.fell_region {
                Some(r) => write!(body, " fell in {r} |"),
                None => write!(body, " {:+.0} / {:+.0} |", c.h_err_pct, c.xdot_err_pct),
            };
        }
    }
    let narrative = cells.iter().filter(|c| c.fell_region == Some(1)).count();
    let _ = write!(body, "\n\n{narrative} of {} gain pairs give the paper's narrative (survive the stiff ground, fall on the moderate one). scenarios/paper1-fig10.toml uses k_x = 0.125 s, stance torque -1 N m, the middle of the widest such band.\n", cells.len());
    let Scenario::Monopod(fig10) = Scenario::parse(include_str!("../../../../../scenarios/paper1-fig10.toml"))? else {
        anyhow::bail!("paper1-fig10.toml is not a monopod scenario")
    };
    let (kx, tau) = (fig10.raibert.k_x, fig10.raibert.stance_torque);
    let chosen = cells.iter().find(|c| (c.x - kx).abs() < 1e-9 && (c.y - tau).abs() < 1e-9);
    let files = crate::report::paper1::map_figures(ctx.out, &s, &cells, &ctx.dir, "paper1-raibert-gains")?;
    Ok(Outcome {
        parameters: "scenarios/paper1-raibert-gains.toml: Raibert's controller on the Fig. 10 course (scenarios/paper1-fig10.toml's regions), k_x 0 to 0.25 s x stance torque -3 to 0 N m, 60 strides per cell, DOP853 at rtol 1e-8".into(),
        body,
        figures: names(&files),
        checks: vec![check(
            "Fig. 10's Raibert gains fall on the moderate ground, from a band of the map",
            format!("k_x = {kx} s, torque {tau} N m: {}", chosen.map_or("not a cell of the map".into(), |c| c.fall.map_or("did not fall".into(), |f| f.to_string()))),
            "Raibert's controller fails upon transition to terrain with moderate stiffness",
            chosen.is_some_and(|c| c.fell_region == Some(1)) && narrative >= 3,
        )],
    })
}

pub fn paper1_setpoint_map(ctx: &Ctx) -> Result<Outcome> {
    let s = map_scenario(include_str!("../../../../../scenarios/paper1-setpoint-map.toml"))?;
    let (cells, _) = crate::report::paper1::run_map(&s, &|| {})?;
    let mut body = String::from("| controller | ground | cells | fell | on target (1 % / 2 %) | on-target h_des [m] | on-target xdot_des [m/s] |\n|---|---|---|---|---|---|---|\n");
    let keys = crate::report::paper1::map_keys(&cells);
    let on_target =
        |c: &str, g: &str| cells.iter().filter(|x| x.controller == c && x.ground == g && x.on_target()).count();
    let span = |v: Vec<f64>| match (v.iter().copied().reduce(f64::min), v.iter().copied().reduce(f64::max)) {
        (Some(a), Some(b)) => format!("{a:.2} to {b:.2}"),
        _ => "none".into(),
    };
    for (c, g) in &keys {
        let mine: Vec<_> = cells.iter().filter(|x| x.controller == *c && x.ground == *g).collect();
        let ok: Vec<_> = mine.iter().filter(|x| x.on_target()).collect();
        let _ = writeln!(
            body,
            "| {c} | {g} | {} | {} | {} | {} | {} |",
            mine.len(),
            mine.iter().filter(|x| x.fell).count(),
            ok.len(),
            span(ok.iter().map(|x| x.h_des).collect()),
            span(ok.iter().map(|x| x.xdot_des).collect())
        );
    }
    body += "\nFrom h0 = 0.32 m, xdot0 = 1.0 m/s, 30 strides on each ground alone. Fig. 12's \"always achieves the control objectives\" holds near the paper's set points only: x-MP-II falls for every h_des of 0.37 m and above, and misses the speed at 0.4 m/s. `map.from_set_point = true` starts each cell at its own set point instead.\n";
    let paper = |x: &&crate::scenario::MapCell| {
        x.controller == "x-mp-ii" && (x.xdot_des - 0.8).abs() < 1e-9 && (0.319..0.341).contains(&x.h_des)
    };
    let at_paper: Vec<_> = cells.iter().filter(paper).collect();
    let wider = ["stiff", "moderate", "soft"]
        .iter()
        .all(|g| on_target("x-mp-ii", g) > on_target("mp", g).max(on_target("raibert", g)));
    let xmp: Vec<_> = cells.iter().filter(|x| x.controller == "x-mp-ii").cloned().collect();
    let files = crate::report::paper1::map_figures(ctx.out, &s, &xmp, &ctx.dir, "paper1-setpoint-map")?;
    Ok(Outcome {
        parameters: "scenarios/paper1-setpoint-map.toml: the DM of Table 4 under Raibert (Fig. 10's gains), MP and x-MP-II on Table 3's stiff, moderate and soft ground, h_des 0.31 to 0.39 m x xdot_des 0.4 to 1.2 m/s, 30 strides per cell, DOP853 at rtol 1e-8; the figures are x-MP-II's maps".into(),
        body,
        figures: names(&files),
        checks: vec![
            check(
                "x-MP-II on target at Figs. 10 / 12's set points (h_des 0.32-0.34 m, 0.8 m/s) on every ground",
                format!("{} of {} cells", at_paper.iter().filter(|x| x.on_target()).count(), at_paper.len()),
                "the robot follows the set points (Fig. 12)",
                !at_paper.is_empty() && at_paper.iter().all(|x| x.on_target()),
            ),
            check(
                "x-MP-II's on-target region is the largest on every ground",
                ["stiff", "moderate", "soft"].iter().map(|g| format!("{g}: {} vs MP {} / Raibert {}", on_target("x-mp-ii", g), on_target("mp", g), on_target("raibert", g))).collect::<Vec<_>>().join("; "),
                "x-MP-II achieves the objectives where Raibert's and MP fail (Sect. 5)",
                wider,
            ),
        ],
    })
}

pub fn paper1_noise(ctx: &Ctx) -> Result<Outcome> {
    use crate::scenario::Scenario;
    let Scenario::Monopod(s) = Scenario::parse(include_str!("../../../../../scenarios/paper1-noise.toml"))? else {
        anyhow::bail!("paper1-noise.toml is not a monopod scenario")
    };
    let levels = s.run_monte_carlo(&|| {})?;
    let mut body = crate::scenario::monte_carlo::levels_markdown(&levels);
    body += "\nLevels (standard deviations): low = 0.5 mm, 5 mrad, 0.01 m/s, ground 10 %, mass 2 %; medium = 1 mm, 10 mrad, 0.02 m/s, 25 %, 5 %; high = 2 mm, 20 mrad, 0.05 m/s, 50 %, 10 % (scenarios/paper1-noise.toml). The energy-balanced x-MP-II is the more accurate one at low noise and the more noise-sensitive in speed: its apex-to-apex balance differences sensed energies of consecutive gaits.\n";
    let files = crate::report::paper1::noise_figure(ctx.out, &s, &levels, &ctx.dir, "paper1-noise")?;
    let of = |c: &str| levels.iter().filter(|l| l.controller == c).collect::<Vec<_>>();
    let xmp = of("x-mp-ii");
    let monotone = xmp.windows(2).all(|w| w[1].success_pct <= w[0].success_pct);
    Ok(Outcome {
        parameters: "scenarios/paper1-noise.toml: x-MP-II, energy-balanced and as printed, on the Fig. 10 course, 60 strides, 40 seeded runs per level (seed 2026; the same draws for both variants), DOP853 at rtol 1e-8".into(),
        body,
        figures: names(&files),
        checks: vec![
            check(
                "x-MP-II keeps hopping under low and medium noise (every run)",
                xmp.iter().map(|l| format!("{} {:.0}%", l.name, l.success_pct)).collect::<Vec<_>>().join(", "),
                "it is expected that this controller would demonstrate robustness in measurement noise and uncertainties",
                xmp.len() >= 3 && xmp[..3].iter().all(|l| l.success_pct == 100.0),
            ),
            check(
                "x-MP-II's success does not grow with the noise",
                format!("noiseless {:.0}%, noisiest {:.0}%", xmp.first().map_or(f64::NAN, |l| l.success_pct), xmp.last().map_or(f64::NAN, |l| l.success_pct)),
                "(consistency)",
                monotone,
            ),
        ],
    })
}

pub fn paper1_fig12(ctx: &Ctx) -> Result<Outcome> {
    use crate::scenario::{ControllerName, Scenario};
    let Scenario::Monopod(s) = Scenario::parse(include_str!("../../../../../scenarios/paper1-fig12.toml"))? else {
        anyhow::bail!("paper1-fig12.toml is not a monopod scenario")
    };
    let run = s.run(ControllerName::XMpIi)?;
    let mut body = String::from("| ground | h_des [m] | h_mean [m] | xdot_des [m/s] | xdot_mean [m/s] | strides | fell |\n|---|---|---|---|---|---|---|\n");
    let (mut ok, mut worst) = (run.fell.is_none(), 0.0f64);
    for r in s.regions(&run) {
        let (eh, ev) = (r.h_mean / r.h_des - 1.0, r.xdot_mean / r.xdot_des - 1.0);
        ok &= eh.abs() < 0.01 && ev.abs() < 0.02;
        worst = worst.max(eh.abs()).max(ev.abs());
        let _ = writeln!(
            body,
            "| {} | {:.3} | {:.4} | {:.2} | {:.4} | {} | {} |",
            r.ground, r.h_des, r.h_mean, r.xdot_des, r.xdot_mean, r.strides, r.fell
        );
    }
    body += "\nThe crater memory is on (footprint 1 cm); the paper gives neither the stiffness nor the set points (docs/paper-deviations.md).\n";
    let view = crate::report::paper1::monopod_view(&s, ControllerName::XMpIi, &run);
    body += &animation(ctx, "paper1-fig12", &crate::report::paper1::monopod_page(&s, vec![view]))?;
    let files = crate::report::paper1::apex_plot(
        ctx.out,
        &ctx.dir,
        "paper1-fig12",
        "Paper 1, Fig. 12: x-MP-II on viscoplastic grounds",
        &[("x-mp-ii", &run.strides)],
    )?;
    Ok(Outcome {
        parameters: "scenarios/paper1-fig12.toml: the DM of Table 4 with x-MP-II on viscoplastic grounds (k_g = 2e5 N/m^1.5, friction 0.6 / 0.5, eq. 20 with a = 0.5, 1, 2, beta = 1), set points 0.33 / 0.8, 0.34 / 0.9, 0.33 / 0.8".into(),
        body,
        figures: names(&files),
        checks: vec![check(
            "x-MP-II reaches every set point on every deforming ground",
            format!("worst error {:.2}%{}", 100.0 * worst, run.fell.as_ref().map(|f| format!("; fell: {f}")).unwrap_or_default()),
            "our controller always achieves the control objectives on terrains of various characteristics",
            ok,
        )],
    })
}

pub fn paper1_fig2(ctx: &Ctx) -> Result<Outcome> {
    use crate::scenario::{ControllerName, Scenario};
    let Scenario::SimpleMonopod(s) = Scenario::parse(include_str!("../../../../../scenarios/paper1-fig2.toml"))? else {
        anyhow::bail!("paper1-fig2.toml is not a simple-monopod scenario")
    };
    let (ra, mp) = (s.run(ControllerName::Raibert)?, s.run(ControllerName::Mp)?);
    let mean = |r: &crate::analysis::monopod::simple_run::SimpleRun,
                f: fn(&crate::analysis::monopod::monopod_run::StrideRow) -> f64| {
        let tail = &r.strides[r.strides.len().saturating_sub(5)..];
        tail.iter().map(f).sum::<f64>() / tail.len().max(1) as f64
    };
    let (mh, mv) = (mean(&mp, |r| r.apex_height), mean(&mp, |r| r.forward_speed));
    let (rh, rv) = (mean(&ra, |r| r.apex_height), mean(&ra, |r| r.forward_speed));
    // Strides until the speed enters a 2 % band around `target` for good (None: never).
    let settle = |r: &crate::analysis::monopod::simple_run::SimpleRun, target: f64| {
        let off = |x: &crate::analysis::monopod::monopod_run::StrideRow| (x.forward_speed / target - 1.0).abs() >= 0.02;
        match r.strides.iter().rposition(off) {
            None => Some(0),
            Some(i) if i + 1 < r.strides.len() => Some(r.strides[i + 1].stride),
            Some(_) => None,
        }
    };
    let show = |n: Option<u32>| n.map_or("never".to_string(), |n| format!("stride {n}"));
    let (ra_des, mp_des) = (settle(&ra, s.xdot_des), settle(&mp, s.xdot_des));
    let (ra_own, mp_own) = (settle(&ra, rv), settle(&mp, mv));
    let faster = matches!((ra_des, mp_des), (Some(a), Some(b)) if a < b);
    let mut body = format!("| controller | apex height [m] (h_des {}) | forward speed [m/s] (xdot_des {}) |\n|---|---|---|\n| Raibert | {rh:.4} | {rv:.4} |\n| MP | {mh:.4} | {mv:.4} |\n\nMeans over the last five of 30 strides; set point and initial apex are hoplab's choice (the paper gives neither).\n", s.h_des, s.xdot_des);
    let _ = write!(
        body,
        "\nSpeed within 2 % for good: of xdot_des, Raibert {} and MP {}; of its own final speed, Raibert {} and MP {}. Raibert's settles {:+.1} % off the command (its constant stance torque pushes on; k_x = {} s, torque {} N m are hoplab's choice).\n",
        show(ra_des),
        show(mp_des),
        show(ra_own),
        show(mp_own),
        100.0 * (rv / s.xdot_des - 1.0),
        s.raibert.k_x,
        s.raibert.stance_torque
    );
    let n = ra.strides.len().max(mp.strides.len()) as f64;
    let series = |f: fn(&crate::analysis::monopod::monopod_run::StrideRow) -> f64, commanded: f64| {
        let mut c = Series::line("commanded", plot::GRAY, vec![(1.0, commanded), (n, commanded)]);
        c.style = Style::Dashed;
        vec![
            Series::line("Raibert", plot::RED, ra.strides.iter().map(|r| (r.stride as f64, f(r))).collect()),
            Series::line("MP", plot::BLUE, mp.strides.iter().map(|r| (r.stride as f64, f(r))).collect()),
            c,
        ]
    };
    let panels = [
        Panel {
            title: "(a) apex height (paper 1, Fig. 2)".into(),
            x_label: "stride".into(),
            y_label: "apex height [m]".into(),
            series: series(|r| r.apex_height, s.h_des),
            equal_aspect: false,
        },
        Panel {
            title: "(b) forward velocity".into(),
            x_label: "stride".into(),
            y_label: "forward speed [m/s]".into(),
            series: series(|r| r.forward_speed, s.xdot_des),
            equal_aspect: false,
        },
    ];
    let files = ctx.out.figure(&ctx.dir, "paper1-fig2", &panels, 1, (900, 700))?;
    Ok(Outcome {
        parameters: "scenarios/paper1-fig2.toml: m_b = 4 kg, L = 0.30 m, k = 12,000 N/m, b = 3 N s/m, g = 9.81; rigid ground; h_des = 0.35 m, xdot_des = 1.0 m/s from 0.32 m, 0.8 m/s; Raibert k_x = 0.05 s, stance torque -0.6 N m".into(),
        body,
        figures: names(&files),
        checks: vec![
            check("MP regulates the apex height", format!("{mh:.4} m"), "the MP controller is capable of regulating both the forward speed and the apex height", (mh / s.h_des - 1.0).abs() < 0.01),
            check("MP regulates the forward speed", format!("{mv:.4} m/s"), "(same)", (mv / s.xdot_des - 1.0).abs() < 0.02),
            check("Raibert's controller does not regulate the height", format!("{rh:.4} m"), "its goal here is the forward velocity only", (rh / s.h_des - 1.0).abs() > 0.01),
            check(
                "Raibert's speed reaches xdot_des (within 2 % for good) in fewer strides than MP's",
                format!("Raibert {}, MP {}", show(ra_des), show(mp_des)),
                "Raibert's controller converges faster to the desired forward speed",
                faster,
            ),
        ],
    })
}

pub fn paper1_fig9_11_13(ctx: &Ctx) -> Result<Outcome> {
    use crate::report::paper1::{fig9, files_gait};
    use crate::scenario::{ControllerName, Scenario};
    let Scenario::Monopod(s) = Scenario::parse(include_str!("../../../../../scenarios/paper1-fig10.toml"))? else {
        anyhow::bail!("paper1-fig10.toml is not a monopod scenario")
    };
    let (xmp, mp) = (s.run(ControllerName::XMpIi)?, s.run(ControllerName::Mp)?);
    files_gait(ctx.out, &ctx.dir, "x-mp-ii", &xmp)?;
    files_gait(ctx.out, &ctx.dir, "mp", &mp)?;
    let row = fig9(ctx.out, &ctx.dir, &s.robot, &xmp)?.context("prediction")?;
    let f = |k: &str| row[k].as_f64().unwrap_or(f64::NAN);
    let dh = (f("liftoff_height_predicted") - f("liftoff_height_actual")).abs();
    // Fig. 11: MP's gait 10 slips just after touchdown and again just before liftoff.
    let st = &mp.strides[9.min(mp.strides.len() - 1)].stance;
    let stance = st.t_liftoff - st.t_touchdown;
    let late_slip = st.slip_time - st.slip_start;
    let slips = st.slip_start > 0.0 && st.slip_start < 0.2 * stance && late_slip > 0.0 && late_slip < 0.2 * stance;
    let max_tau = xmp.samples.iter().map(|x| x.torque.abs()).fold(0.0, f64::max);
    let body = format!(
        "Fig. 9 (x-MP-II, stride {}): liftoff height predicted by eq. 39 {:.5} m, simulated {:.5} m; liftoff velocity of eq. 40 {:.4} m/s, simulated {:.4} m/s; eq. 38 itself ends at {:.5} m.\n\nFig. 11 (MP, stride 10): stance {:.1} ms, slip {:.2} ms after touchdown and {:.2} ms before liftoff.\n\nFig. 13 (x-MP-II): largest |torque| over the run {:.3} N m (tau_max {}).\n",
        row["stride"], f("liftoff_height_predicted"), f("liftoff_height_actual"), f("liftoff_velocity_predicted"), f("liftoff_velocity_actual"), f("liftoff_height_eq38"),
        1e3 * stance, 1e3 * st.slip_start, 1e3 * late_slip, max_tau, s.robot.tau_max
    );
    Ok(Outcome {
        parameters: "scenarios/paper1-fig10.toml (the stiff region for stride 10), time series every 1 ms".into(),
        body,
        figures: vec!["x-mp-ii-prediction.png".into(), "mp-gait.png".into(), "x-mp-ii-gait.png".into()],
        checks: vec![
            check(
                "Fig. 9: predicted liftoff height (eq. 39) within 1 mm",
                format!("{:.2} mm off", 1e3 * dh),
                "the predicted motion of the body over the next stance",
                dh < 1e-3,
            ),
            check(
                "Fig. 9: eq. 40's liftoff velocity within 5 % of the simulated one",
                format!(
                    "{:.4} vs {:.4} m/s ({:+.1} %)",
                    f("liftoff_velocity_predicted"),
                    f("liftoff_velocity_actual"),
                    100.0 * (f("liftoff_velocity_predicted") / f("liftoff_velocity_actual") - 1.0)
                ),
                "the velocity needed to reach h_des (eq. 40) is what the stance delivers",
                (f("liftoff_velocity_predicted") / f("liftoff_velocity_actual") - 1.0).abs() < 0.05,
            ),
            check(
                "Fig. 11: the foot slips just after touchdown and just before liftoff",
                format!("{:.2} ms / {:.2} ms of a {:.1} ms stance", 1e3 * st.slip_start, 1e3 * late_slip, 1e3 * stance),
                "the leg slips for a short time just after its touchdown and just before its liftoff",
                slips,
            ),
            check(
                "Fig. 13: the torque stays within tau_max",
                format!("{max_tau:.3} N m"),
                "never violates the pre-determined torque bounds",
                max_tau <= s.robot.tau_max + 1e-12,
            ),
        ],
    })
}

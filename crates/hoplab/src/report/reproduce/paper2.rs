//! The report's entries for paper 2 (Hamzacebi & Morgul, Nonlinear Dyn. 2017): the SLIP family's
//! strides, gaits, stability maps, gait optimisation, terrains, Tables 4-7 and Fig. 14.

use super::*;
use crate::analysis::gaits::fixed_point::Options as FpOptions;
use crate::analysis::gaits::stability_map::Grid;
use crate::analysis::gaits::trajectory::{simulate, PhaseName, Trajectory};
use crate::ground::Flat;
use crate::hybrid::Settings;
use crate::models::apex_map::Apex;
use crate::models::apex_map::Target;
use crate::models::md_slip::symmetric_times;
use crate::models::{Control, Leg, Model, ModelKind};
use crate::report::figure::{self as plot, Panel, Series, Style};
use crate::report::gait_figures as og;
use crate::report::maps::{self as sm, stable_share, MapRow, ModelMap};
use crate::report::slip_figures::path_panel;
use crate::study::grid::GridSize;
use crate::study::kinds::Kind;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

pub fn fig2(ctx: &Ctx) -> Result<Outcome> {
    let th = 0.4349372362269446;
    let traj = run_model(ModelKind::Slip, 0.0, 1.02, 2.3, Control::slip(th), 1)?;
    let s = &traj.strides[0];
    let (td, lo) = (s.touchdown.context("no touchdown")?, s.liftoff.context("no liftoff")?);
    let next = s.next.clone().map_err(|f| anyhow::anyhow!("{f}"))?;
    let bottom = traj
        .samples
        .iter()
        .filter(|p| p.phase == PhaseName::Stance)
        .min_by(|a, b| a.r.total_cmp(&b.r))
        .context("no stance samples")?;
    let mut body = String::new();
    writeln!(body, "| event | t | y | z | note |\n|---|---|---|---|---|")?;
    writeln!(body, "| apex | 0 | 0 | {:.6} | start, ydot = {:.6} |", s.start.z, s.start.vy)?;
    writeln!(
        body,
        "| touchdown | {:.6} | {:.6} | {:.6} | r = 1, theta = {:.6}, rdot = {:.6} |",
        td.t, td.y, td.z, td.theta, td.rdot
    )?;
    writeln!(
        body,
        "| bottom | {:.4} | {:.4} | {:.4} | r_min = {:.4} (sampled every 0.002) |",
        bottom.t, bottom.y, bottom.z, bottom.r
    )?;
    writeln!(body, "| liftoff | {:.6} | {:.6} | {:.6} | theta = {:.6} |", lo.t, lo.y, lo.z, lo.theta)?;
    writeln!(body, "| apex | {:.6} | {:.6} | {:.6} | ydot = {:.6} |", next.t, next.y, next.z, next.vy)?;
    let figures = ctx.out.figure(
        &ctx.dir,
        "paper2-fig2",
        &[path_panel("SLIP stride: descent, compression, decompression, ascent", &traj, plot::BLUE, &Flat)],
        1,
        (1000, 450),
    )?;
    // The periodic gait over six strides, to watch.
    let six = run_model(ModelKind::Slip, 0.0, 1.02, 2.3, Control::slip(th), 6)?;
    let page = crate::report::animation::slip_page("SLIP periodic gait, k = 36, c = 0", &six, 36.0, 0.0, th, &Flat);
    body += &animation(ctx, "paper2-fig2", &page)?;
    let dz = (next.z - s.start.z).abs().max((next.vy - s.start.vy).abs());
    Ok(Outcome {
        parameters: format!("conservative SLIP, k = 36, c = 0, apex z_a = 1.02, ydot_a = 2.3, theta_td = {th} (the SLIP fixed point of the independent reference values, tests/data/reference-values.json in the hoplab repository)"),
        body,
        figures: names(&figures),
        checks: vec![
            check("periodic: next apex equals the first", format!("max deviation {dz:.1e}"), "a periodic gait has equal initial and final apex states (Sect. 2.1)", dz < 1e-9),
            check("phase order", format!("descent {:.4}, stance {:.4}, ascent {:.4}", td.t, lo.t - td.t, next.t - lo.t), "descent, compression, decompression, ascent (Fig. 2)", td.t > 0.0 && lo.t > td.t && next.t > lo.t),
        ],
    })
}

pub fn fig3(ctx: &Ctx) -> Result<Outcome> {
    let th = 0.4349372362269446;
    let sym = run_model(ModelKind::Slip, 0.0, 1.02, 2.3, Control::slip(th), 1)?;
    let asym = run_model(ModelKind::Slip, 0.0, 1.5, 1.5, Control::slip(0.4), 1)?;
    let angles = |t: &Trajectory| -> Result<(f64, f64)> {
        let s = &t.strides[0];
        Ok((s.touchdown.context("no touchdown")?.theta, s.liftoff.context("no liftoff")?.theta))
    };
    let (a_td, a_lo) = angles(&sym)?;
    let (b_td, b_lo) = angles(&asym)?;
    let panels = [
        path_panel("(a) symmetric gait: z_a = 1.02, ydot_a = 2.3, theta_td = 0.4349", &sym, plot::BLUE, &Flat),
        path_panel("(b) asymmetric: z_a = 1.5, ydot_a = 1.5, theta_td = 0.4", &asym, plot::ORANGE, &Flat),
    ];
    let figures = ctx.out.figure(&ctx.dir, "paper2-fig3", &panels, 1, (1000, 800))?;
    let body = format!(
        "| gait | theta_td | theta_lo | theta_td + theta_lo |\n|---|---|---|---|\n| symmetric | {a_td:.6} | {a_lo:.6} | {:.1e} |\n| asymmetric | {b_td:.6} | {b_lo:.6} | {:.4} |\n",
        a_td + a_lo,
        b_td + b_lo
    );
    Ok(Outcome {
        parameters: "conservative SLIP, k = 36, c = 0".into(),
        body,
        figures: names(&figures),
        checks: vec![
            check(
                "symmetric gait: leg angle odd about the bottom",
                format!("theta_td + theta_lo = {:.1e}", a_td + a_lo),
                "symmetric: leg angle odd-symmetric about the bottom event (Sect. 2.1)",
                (a_td + a_lo).abs() < 1e-9,
            ),
            check(
                "asymmetric gait",
                format!("theta_td + theta_lo = {:.4}", b_td + b_lo),
                "otherwise asymmetric (Fig. 3b)",
                (b_td + b_lo).abs() > 1e-3,
            ),
        ],
    })
}

pub fn stance_panels(traj: &Trajectory, label: &str) -> Vec<Panel> {
    let st: Vec<_> = traj.samples.iter().filter(|p| p.phase == PhaseName::Stance && p.stride == 0).collect();
    let t0 = st.first().map(|p| p.t).unwrap_or(0.0);
    let series = |f: &dyn Fn(&crate::analysis::gaits::trajectory::PathSample) -> f64, name: &str, color| {
        Series::line(name, color, st.iter().map(|p| (p.t - t0, f(p))).collect())
    };
    vec![
        path_panel(&format!("{label}: body path"), traj, plot::BLUE, &Flat),
        Panel {
            title: "leg length".into(),
            x_label: "t since touchdown [sqrt(r0/g)]".into(),
            y_label: "r [r0]".into(),
            series: vec![series(&|p| p.r, "r(t), eq. 19", plot::BLUE)],
            equal_aspect: false,
        },
        Panel {
            title: "leg angle".into(),
            x_label: "t since touchdown [sqrt(r0/g)]".into(),
            y_label: "theta [rad]".into(),
            series: vec![series(&|p| p.theta, "theta(t), eq. 27", plot::ORANGE)],
            equal_aspect: false,
        },
        Panel {
            title: "actuators".into(),
            x_label: "t since touchdown [sqrt(r0/g)]".into(),
            y_label: "tau [m g r0], Delta r_act [r0]".into(),
            series: vec![
                series(&|p| p.torque, "hip torque tau, eq. 21", plot::GREEN),
                series(&|p| p.dr_act, "Delta r_act, eq. 13", plot::RED),
            ],
            equal_aspect: false,
        },
    ]
}

pub fn md_symmetric(ctx: &Ctx) -> Result<Outcome> {
    let th = 0.49531462848264696; // reference-values.json, md_slip_symmetric_fixed_points
    let t_ref = 0.44458537681735466;
    let traj = run_model(ModelKind::MdSlip, 0.96, 1.02, 2.3, Control::slip(th), 1)?;
    let s = &traj.strides[0];
    let next = s.next.clone().map_err(|f| anyhow::anyhow!("{f}"))?;
    let td = s.touchdown.context("no touchdown")?;
    let (t_b, t_th0) = symmetric_times(Leg::new(36.0, 0.96)?, &td.polar()).map_err(|f| anyhow::anyhow!("{f}"))?;
    let ts = s.stance_time().context("no stance")?;
    let figures = ctx.out.figure(
        &ctx.dir,
        "paper2-mdslip-symmetric",
        &stance_panels(&traj, "MD-SLIP, C0 = C1 = 0"),
        2,
        (1200, 800),
    )?;
    let dz = (next.z - 1.02).abs().max((next.vy - 2.3).abs());
    let lo = s.liftoff.context("no liftoff")?;
    Ok(Outcome {
        parameters: format!("MD-SLIP, k = 36, c = 0.96, C0 = C1 = 0, apex z_a = 1.02, ydot_a = 2.3, theta_td = {th}"),
        body: format!("stance time {ts:.12} (eq. 33 root); t_b = {t_b:.12} (eq. 34), t_theta0 = {t_th0:.12} (eq. 35); theta_lo = {:.12}\n", lo.theta),
        figures: names(&figures),
        checks: vec![
            check("periodic at the reference touchdown angle", format!("max deviation {dz:.1e}"), "theta_td = 0.495315 makes (1.02, 2.3) a fixed point (notes, reference values)", dz < 1e-9),
            check("stance time", format!("{ts:.10}"), &format!("{t_ref:.10} (notes, reference values)"), (ts - t_ref).abs() < 1e-9),
            check("eq. 36: t_s = 2 t_b = 2 t_theta0", format!("2 t_b = {:.10}, 2 t_theta0 = {:.10}", 2.0 * t_b, 2.0 * t_th0), "equal at a symmetric gait (eq. 36)", (2.0 * t_b - ts).abs() < 1e-9 && (2.0 * t_th0 - ts).abs() < 1e-9),
        ],
    })
}

pub fn md_asymmetric(ctx: &Ctx) -> Result<Outcome> {
    let control = Control { c0: 0.1, c1: 0.05, ..Control::slip(0.49531462848264696) };
    let traj = run_model(ModelKind::MdSlip, 0.96, 1.02, 2.3, control, 1)?;
    let s = &traj.strides[0];
    let next = s.next.clone().map_err(|f| anyhow::anyhow!("{f}"))?;
    let (td, lo) = (s.touchdown.context("no touchdown")?, s.liftoff.context("no liftoff")?);
    let figures = ctx.out.figure(
        &ctx.dir,
        "paper2-mdslip-asymmetric",
        &stance_panels(&traj, "MD-SLIP, C0 = 0.1, C1 = 0.05"),
        2,
        (1200, 800),
    )?;
    let torque_td = traj.samples.iter().find(|p| p.phase == PhaseName::Stance).map(|p| p.torque).unwrap_or(f64::NAN);
    Ok(Outcome {
        parameters: "MD-SLIP, k = 36, c = 0.96, C0 = 0.1, C1 = 0.05, apex z_a = 1.02, ydot_a = 2.3, theta_td = 0.495315".into(),
        body: format!(
            "next apex z = {:.10}, ydot = {:.10}; stance time {:.10}; theta_td = {:.6}, theta_lo = {:.6}; torque at touchdown {:.1e}\n",
            next.z, next.vy, lo.t - td.t, td.theta, lo.theta, torque_td
        ),
        figures: names(&figures),
        checks: vec![
            check("asymmetric stance", format!("theta_td + theta_lo = {:.4}", td.theta + lo.theta), "C0 != 0 or C1 != 0 gives an asymmetric gait (Sect. 4.2)", (td.theta + lo.theta).abs() > 1e-3),
            check("no torque jump at touchdown", format!("tau(0) = {torque_td:.1e}"), "tau = 0 at touchdown fixes B0 (eq. 22)", torque_td.abs() < 1e-12),
        ],
    })
}

/// Grid of the stability maps: 20 x 20 in quick mode, the paper's 100 x 100 in full mode.
pub fn map_grid(ctx: &Ctx) -> Grid {
    let n = if ctx.full { 100 } else { 20 };
    Grid::paper(n, n)
}

pub fn map_of(kind: ModelKind, c: f64, grid: &Grid) -> Result<ModelMap> {
    let model = Model::new(kind, 36.0, c)?;
    sm::compute(kind, &model, c, grid, &FpOptions::default(), &|| {})
}

pub fn grid_text(g: &Grid) -> String {
    format!("grid {} x {}: z_a in [{}, {}], ydot_a in [{}, {}]", g.nz, g.nvy, g.z_min, g.z_max, g.vy_min, g.vy_max)
}

pub fn fig5(ctx: &Ctx) -> Result<Outcome> {
    let grid = map_grid(ctx);
    let md = map_of(ModelKind::MdSlip, 0.96, &grid)?;
    let files = ctx.out.heatmap(&ctx.dir, "paper2-fig5", &sm::theta_heatmap(&grid, &md), (1000, 650))?;
    // Proportionality of theta_td to ydot_a: correlation over the cells with a gait.
    let pts: Vec<(f64, f64)> = md.rows.iter().filter(|r| r.has_gait()).map(|r| (r.ydot_a, r.theta_td)).collect();
    let r = correlation(&pts);
    let no_gait = md.rows.len() - pts.len();
    Ok(Outcome {
        parameters: format!("MD-SLIP, k = 36, c = 0.96, C0 = C1 = 0 (theta_td from t_b = t_theta0, eqs. 34-36); {}", grid_text(&grid)),
        body: format!("{} cells with a periodic gait, {no_gait} without (ydot_a = 0: hopping in place makes eq. 22 singular). Data: `md-slip` columns of the stability-map tables (`hoplab stability-map --model md-slip --grid {}x{} --out DIR`).\n", pts.len(), grid.nz, grid.nvy),
        figures: names(&files),
        checks: vec![check(
            "theta_td against ydot_a",
            format!("correlation {r:.4}"),
            "theta_td is more or less proportional to ydot_a (Sect. 4.1)",
            r > 0.95,
        )],
    })
}

pub fn versus_entry(
    ctx: &Ctx,
    stem: &str,
    other: ModelKind,
    other_c: f64,
    claims: &dyn Fn(&ModelMap, &ModelMap, &Grid) -> Vec<Check>,
) -> Result<Outcome> {
    let grid = map_grid(ctx);
    let md = map_of(ModelKind::MdSlip, 0.96, &grid)?;
    let ot = map_of(other, other_c, &grid)?;
    let mut files = ctx.out.heatmap(&ctx.dir, stem, &sm::versus_heatmap(&grid, &md, &ot), (1000, 650))?;
    files.extend(
        sm::write(ctx.out, &ctx.dir.join(format!("{stem}-data")), &grid, &ot)?
            .into_iter()
            .filter(|f| f.extension().is_some_and(|e| e == "csv")),
    );
    let share = |m: &ModelMap| 100.0 * stable_share(&m.rows);
    let n = md.rows.len() as f64;
    let count = |f: &dyn Fn(usize) -> bool| (0..md.rows.len()).filter(|&i| f(i)).count();
    let both = count(&|i| md.rows[i].stable && ot.rows[i].stable);
    let only_md = count(&|i| md.rows[i].stable && !ot.rows[i].stable);
    let only_ot = count(&|i| !md.rows[i].stable && ot.rows[i].stable);
    let body = format!(
        "| | cells | share |\n|---|---|---|\n| stable MD-SLIP | {} | {:.1}% |\n| stable {} | {} | {:.1}% |\n| both stable | {both} | {:.1}% |\n| only MD-SLIP | {only_md} | {:.1}% |\n| only {} | {only_ot} | {:.1}% |\n| neither | {} | {:.1}% |\n\nMap timing: MD-SLIP {:.2} s, {} {:.2} s (all cores).\n",
        count(&|i| md.rows[i].stable),
        share(&md),
        other.name(),
        count(&|i| ot.rows[i].stable),
        share(&ot),
        100.0 * both as f64 / n,
        100.0 * only_md as f64 / n,
        other.name(),
        100.0 * only_ot as f64 / n,
        md.rows.len() - both - only_md - only_ot,
        100.0 * (md.rows.len() - both - only_md - only_ot) as f64 / n,
        md.seconds,
        other.name(),
        ot.seconds
    );
    Ok(Outcome {
        parameters: format!("k = 36; MD-SLIP c = 0.96 with C0 = C1 = 0; {} c = {other_c}; {}; colours as in the paper: green both stable, blue only MD-SLIP, black only the other model, red neither (cells without a periodic gait count as unstable)", other.name(), grid_text(&grid)),
        body,
        figures: names(&files),
        checks: claims(&md, &ot, &grid),
    })
}

pub fn fig6(ctx: &Ctx) -> Result<Outcome> {
    versus_entry(ctx, "paper2-fig6", ModelKind::Slip, 0.0, &|md, sl, _| {
        let (a, b) = (stable_share(&md.rows), stable_share(&sl.rows));
        let only_slip = (0..md.rows.len()).filter(|&i| !md.rows[i].stable && sl.rows[i].stable).count();
        vec![
            check(
                "MD-SLIP enlarges the stable region",
                format!("stable {:.1}% (MD-SLIP) vs {:.1}% (SLIP)", 100.0 * a, 100.0 * b),
                "MD-SLIP increases the stable region (Fig. 6)",
                a > b,
            ),
            check(
                "SLIP-only stable cells",
                format!("{only_slip}"),
                "none shown in Fig. 6",
                only_slip as f64 <= 0.01 * md.rows.len() as f64,
            ),
        ]
    })
}

pub fn fig7(ctx: &Ctx) -> Result<Outcome> {
    versus_entry(ctx, "paper2-fig7", ModelKind::TdSlip, 0.96, &|md, td, _| {
        let (a, b) = (stable_share(&md.rows), stable_share(&td.rows));
        let only_td: Vec<&MapRow> =
            (0..md.rows.len()).filter(|&i| !md.rows[i].stable && td.rows[i].stable).map(|i| &td.rows[i]).collect();
        let corner = only_td.iter().all(|c| c.z_a < 1.25 && c.ydot_a < 1.0);
        vec![
            check(
                "MD-SLIP enlarges the stable region",
                format!("stable {:.1}% (MD-SLIP) vs {:.1}% (TD-SLIP)", 100.0 * a, 100.0 * b),
                "MD-SLIP increases the region of stable motion (Fig. 7)",
                a > b,
            ),
            check(
                "TD-SLIP-only stable cells",
                format!(
                    "{} cells ({:.1}%), {}",
                    only_td.len(),
                    100.0 * only_td.len() as f64 / md.rows.len() as f64,
                    if corner { "all at z_a < 1.25, ydot_a < 1" } else { "some outside the corner" }
                ),
                "a very small portion with heights very close to the leg length and very small speeds (Sect. 4.1)",
                corner && (only_td.len() as f64) < 0.03 * md.rows.len() as f64,
            ),
        ]
    })
}

pub fn md_model() -> Result<Model> {
    Ok(Model::new(ModelKind::MdSlip, 36.0, 0.96)?)
}

pub fn fig8(ctx: &Ctx) -> Result<Outcome> {
    let model = md_model()?;
    let target = Target { z: 1.02, vy: 2.3 };
    let s = og::sweep(&model, target, 0.01, &FpOptions::default())?;
    let files = ctx.out.figure(&ctx.dir, "paper2-fig8", &[og::sweep_panel(&s, target)], 1, (1000, 600))?;
    let at_sym = s
        .gaits
        .iter()
        .filter_map(|(t, g)| g.map(|g| (*t, g)))
        .min_by(|a, b| (a.0 - s.theta_sym).abs().total_cmp(&(b.0 - s.theta_sym).abs()));
    let below_unstable =
        s.gaits.iter().filter(|(t, _)| *t < s.theta_sym - 1e-3).all(|(_, g)| g.is_none_or(|g| !g.stability.stable));
    let top = s.top.context("no stable asymmetric gait")?;
    let best = s.best.context("eq. 43 found no optimum")?;
    let mut body = format!(
        "symmetric gait theta* = {:.6}; stable for theta_td in ({:.6}, {:.6}] ({:.2} deg wide); eq. 43 optimum theta_td = {:.6}, C0 = {:.6}, C1 = {:.6}, max |lambda| = {:.6} (argmin's Brent method over the stable range).\n",
        s.theta_sym,
        s.theta_sym,
        top.control.theta_td,
        (top.control.theta_td - s.theta_sym).to_degrees(),
        best.control.theta_td,
        best.control.c0,
        best.control.c1,
        best.stability.max_abs
    );
    if let Some((t, g)) = at_sym {
        body += &format!(
            "At theta_td = {t:.4} (nearest sample to theta*) |lambda| = {:.4}, {:.4}.\n",
            g.stability.eigenvalues[0].abs(),
            g.stability.eigenvalues[1].abs()
        );
    }
    let one_at_sym = at_sym.is_some_and(|(_, g)| {
        (g.stability.eigenvalues[0].abs() - 1.0).abs() < 0.01 || (g.stability.eigenvalues[1].abs() - 1.0).abs() < 0.01
    });
    Ok(Outcome {
        parameters: "MD-SLIP, k = 36, c = 0.96, w* = (1.02, 2.3); for each theta_td, C0 and C1 solved by Newton's method (continuation from C0 = C1 = 0 at theta*); Jacobian by forward differences, step 1e-5".into(),
        body,
        figures: names(&files),
        checks: vec![
            check("an eigenvalue crosses 1 at the symmetric gait", if one_at_sym { "yes".into() } else { "no".into() }, "the symmetric gait has the trivial eigenvalue 1 (Sect. 4.1)", one_at_sym),
            check("smallest stable touchdown angle", format!("theta* = {:.4}; all sampled gaits below it unstable: {below_unstable}", s.theta_sym), "minimizing theta_td within the unit circle gives C0 = C1 = 0 (Sect. 4.2)", below_unstable),
            check("eq. 43 optimum inside the stable range", format!("max |lambda| = {:.4} at theta_td = {:.4}", best.stability.max_abs, best.control.theta_td), "C0, C1 != 0 improve the stability measure (Sect. 4.2)", best.stability.max_abs < 1.0 && best.control.theta_td > s.theta_sym),
        ],
    })
}

pub fn optimized(ctx: &Ctx) -> Result<og::Optimized> {
    og::optimize_grid(&md_model()?, map_grid(ctx), 0.01, &FpOptions::default(), &|| {})
}

pub fn fig9(ctx: &Ctx) -> Result<Outcome> {
    let r = optimized(ctx)?;
    let files = ctx.out.heatmap(&ctx.dir, "paper2-fig9", &og::fig9_heatmap(&r), (1000, 650))?;
    let (gain, z, vy) = og::max_gain_deg(&r).context("no stable asymmetric gait on the grid")?;
    let gains: Vec<f64> = r.cells.iter().filter_map(|c| Some((c.3?.control.theta_td - c.2?).to_degrees())).collect();
    let mean = gains.iter().sum::<f64>() / gains.len().max(1) as f64;
    Ok(Outcome {
        parameters: format!("MD-SLIP, k = 36, c = 0.96; from the symmetric theta* upwards in steps of 0.01 rad while the gait (C0, C1 solved) is stable, then bisection to 1e-4 rad; {}", grid_text(&r.grid)),
        body: format!("{} of {} cells have a stable asymmetric gait; gain of the largest stable touchdown angle over the symmetric one: mean {mean:.2} deg, largest {gain:.2} deg (at z_a = {z:.3}, ydot_a = {vy:.3}). Computed in {:.2} s.\n", gains.len(), r.cells.len(), r.seconds),
        figures: names(&files),
        checks: vec![check(
            "widening of the stable touchdown-angle range",
            format!("up to {gain:.1} deg"),
            "the range for stable touchdown angle can go up to 10 degrees (Figs. 5 and 9)",
            (5.0..=15.0).contains(&gain),
        )],
    })
}

pub fn fig10(ctx: &Ctx) -> Result<Outcome> {
    let r = optimized(ctx)?;
    let files = ctx.out.heatmap(&ctx.dir, "paper2-fig10", &og::fig10_heatmap(&r), (1000, 650))?;
    let pts: Vec<(f64, f64)> = r.cells.iter().filter_map(|c| c.3.map(|g| (g.control.theta_td, g.bisector))).collect();
    let corr = correlation(&pts);
    let max_b = pts.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
    Ok(Outcome {
        parameters: format!("MD-SLIP, k = 36, c = 0.96, the gaits of Fig. 9; bisector (theta_td + theta_lo)/2 (0 for a symmetric gait in hoplab's angle convention); {}", grid_text(&r.grid)),
        body: format!("largest |bisector| {max_b:.4} rad ({:.2} deg); correlation of the bisector with the touchdown angle over the grid {corr:.3}.\n", max_b.to_degrees()),
        figures: names(&files),
        checks: vec![check(
            "asymmetry grows with the touchdown angle",
            format!("correlation {corr:.3}"),
            "maximum values of the angle bisector around maximum touchdown angles (Sect. 4.2)",
            corr > 0.5,
        )],
    })
}

pub fn fig11_table3(ctx: &Ctx) -> Result<Outcome> {
    use crate::ground::profiles::{Profile, PAPER_PERIOD, TABLE_3};
    use crate::ground::Terrain;
    let mut body = String::from("| terrain | mean (ours / paper) | variance (ours / paper) | average power (ours / paper) |\n|---|---|---|---|\n");
    let mut series = Vec::new();
    let mut worst: f64 = 0.0;
    let colours = [plot::GRAY, plot::BLUE, plot::BLUE, plot::ORANGE, plot::ORANGE, plot::GREEN, plot::GREEN];
    for i in 1..=7 {
        let p = Profile::paper(i)?;
        let (m, v, pw) = p.statistics(20_000);
        let (rm, rv, rp) = TABLE_3[i - 1];
        body += &format!("| {i} | {m:.5} / {rm:.5} | {v:.5} / {rv:.5} | {pw:.5} / {rp:.5} |\n");
        worst = worst.max((m - rm).abs()).max((v - rv).abs());
        if i != 3 {
            worst = worst.max((pw - rp).abs());
        }
        let pts = (0..=1000).map(|k| {
            let y = PAPER_PERIOD * k as f64 / 1000.0;
            (y, p.height(y) - 0.6 * (i - 1) as f64)
        });
        let style = if i % 2 == 1 && i > 1 { Style::Dashed } else { Style::Line };
        series.push(Series {
            label: Some(format!("terrain {i} (offset -{:.1})", 0.6 * (i - 1) as f64)),
            points: pts.collect(),
            color: colours[i - 1],
            style,
            width: 2,
        });
    }
    body += "\nTerrain 3's average power in Table 3 (0.02322) disagrees with its own mean and variance: 0.03438^2 + 0.02207 = 0.02325; hoplab keeps the mean and variance (docs/paper-deviations.md).\n";
    let panel = Panel {
        title: "Paper 2 terrains over one period (terrains 3, 5, 7 dashed: 2, 4, 6 scaled by two)".into(),
        x_label: "y [r0]".into(),
        y_label: "height (offset per terrain) [r0]".into(),
        series,
        equal_aspect: false,
    };
    let files = ctx.out.figure(&ctx.dir, "paper2-fig11", &[panel], 1, (1000, 700))?;
    Ok(Outcome {
        parameters: format!("period {PAPER_PERIOD} leg lengths; terrains 2, 4, 6: four harmonics each (shapes in `ground/profiles.rs`); 3, 5, 7 = 2 x (2, 4, 6); statistics over one period, 20000 points"),
        body,
        figures: names(&files),
        checks: vec![check("Table 3 to its printed digits", format!("largest deviation {worst:.1e}"), "mean, variance, average power of Table 3", worst <= 5.0e-6 + 1e-12)],
    })
}

pub fn fig12(ctx: &Ctx) -> Result<Outcome> {
    use crate::ground::profiles::{Profile, PAPER_PERIOD};
    use crate::ground::spectrum::{terrain_psd, TERRAIN_DX as dx, TERRAIN_SAMPLES as n};
    let colours = [plot::BLUE, plot::BLUE, plot::ORANGE, plot::ORANGE, plot::GREEN, plot::GREEN];
    let mut series = Vec::new();
    let mut body = String::from("| terrain | variance | integral of the PSD | peak at [1/r0] |\n|---|---|---|---|\n");
    let mut worst: f64 = 0.0;
    for i in 2..=7 {
        let p = Profile::paper(i)?;
        let psd = terrain_psd(&p).map_err(|e| anyhow::anyhow!(e))?;
        let df = psd.frequency[1] - psd.frequency[0];
        let integral: f64 = psd.density.iter().sum::<f64>() * df;
        let (_, var, _) = p.statistics(20_000);
        let k = (1..psd.density.len()).max_by(|&a, &b| psd.density[a].total_cmp(&psd.density[b])).unwrap_or(1);
        body += &format!("| {i} | {var:.5} | {integral:.5} | {:.3} |\n", psd.frequency[k]);
        worst = worst.max((integral - var).abs() / var);
        let pts = crate::report::slip_figures::psd_points(&psd);
        let style = if i % 2 == 1 { Style::Dashed } else { Style::Line };
        series.push(Series {
            label: Some(format!("terrain {i}")),
            points: pts,
            color: colours[i - 2],
            style,
            width: 2,
        });
    }
    let panel = Panel {
        title: "Welch PSD of terrains 2-7 (Hann, 2048-sample segments, 50% overlap)".into(),
        x_label: "spatial frequency [1/r0]".into(),
        y_label: "log10 PSD [r0^2 / (1/r0)]".into(),
        series,
        equal_aspect: false,
    };
    let files = ctx.out.figure(&ctx.dir, "paper2-fig12", &[panel], 1, (1000, 600))?;
    Ok(Outcome {
        parameters: format!("terrains of Fig. 11 (period {PAPER_PERIOD}), sampled every {dx} over {} leg lengths; Welch's method (ground::spectrum, FFT by rustfft)", n as f64 * dx),
        body,
        figures: names(&files),
        checks: vec![check("Parseval: the PSD integrates to the variance", format!("largest relative difference {worst:.1e}"), "PSD by Welch's method (Fig. 12)", worst < 0.02)],
    })
}

/// Pearson correlation of (x, y) pairs.
pub fn correlation(pts: &[(f64, f64)]) -> f64 {
    let n = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let cov: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let vx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let vy: f64 = pts.iter().map(|p| (p.1 - my).powi(2)).sum();
    cov / (vx * vy).sqrt()
}

/// The Sect. 5 sweeps of a reproduction: the paper's grid and strides in full mode, a 10 x 10
/// grid and 100 strides in quick mode. Sweeps resume in DIR/SUBDIR-MODE, so an interrupted full
/// reproduction continues where it stopped.
pub fn sweep_size(ctx: &Ctx) -> (GridSize, usize) {
    if ctx.full {
        (GridSize { nz: 100, nvy: 100 }, 1000)
    } else {
        (GridSize { nz: 10, nvy: 10 }, 100)
    }
}

pub fn sweep_dir(ctx: &Ctx, subdir: &str) -> PathBuf {
    ctx.dir.join(format!("{subdir}-{}", if ctx.full { "full" } else { "quick" }))
}

/// Figure names under a sub-folder of the report.
pub fn names_in(sub: &Path, paths: &[PathBuf]) -> Vec<String> {
    names(paths)
        .into_iter()
        .map(|n| format!("{}/{n}", sub.file_name().map(|s| s.to_string_lossy()).unwrap_or_default()))
        .collect()
}

pub fn tables4_6(ctx: &Ctx) -> Result<Outcome> {
    use crate::analysis::terrain::rough_terrain::PAPER_TABLE_4;
    use crate::study::rough_sweep::{tables_markdown, RoughSweepConfig};
    use crate::study::sweep::paper_column;
    let (grid, steps) = sweep_size(ctx);
    let config = RoughSweepConfig { grid, steps, ..Default::default() };
    let out = sweep_dir(ctx, Kind::RoughSweep.name());
    let (report, files) = crate::report::sweeps::rough_sweep(ctx.out, &config, &out, ctx.stop_after_chunks)?
        .context("the sweep did not complete")?;
    let (r, s) = (&report, &report.summary);
    let terrains = &r.setup.terrains;
    let get = |m: ModelKind, t: usize| s[(m, t)];
    let md_least = |pick: fn(&crate::analysis::terrain::rough_terrain::Rates) -> f64| {
        terrains.iter().all(|&t| {
            pick(&get(ModelKind::MdSlip, t)) < pick(&get(ModelKind::Slip, t)).min(pick(&get(ModelKind::TdSlip, t)))
        })
    };
    let worst_md = terrains.iter().map(|&t| get(ModelKind::MdSlip, t).fail_pct_robust).fold(0.0, f64::max);
    let mut checks = vec![
        check(
            "MD-SLIP fails least on every terrain (Table 4, hoplab's reading)",
            format!("MD-SLIP at most {worst_md:.2}% failed"),
            "MD-SLIP outperforms SLIP and TD-SLIP on all seven terrains",
            md_least(|r| r.fail_pct_robust),
        ),
        check(
            "MD-SLIP fails least after the flat continuation (Table 5, hoplab's reading)",
            "see Table 5 above".into(),
            "MD-SLIP outperforms the other models",
            md_least(|r| r.fail_after_flat_pct_robust),
        ),
    ];
    if ctx.full {
        // Paper 2, Table 4, on every terrain: within 3 points (SLIP, MD-SLIP) or 6 (TD-SLIP,
        // whose gait search the paper does not describe); the plain run beside it.
        for &t in terrains {
            for kind in r.models() {
                let r = get(kind, t);
                let Some(c) = paper_column(kind) else { continue };
                let theirs = PAPER_TABLE_4[t - 1][c];
                let tol = if kind == ModelKind::TdSlip { 6.0 } else { 3.0 };
                checks.push(check(
                    &format!("Table 4, terrain {t}, {kind}: hoplab's reading within {tol} points"),
                    format!("{:.2}% (plain run {:.2}%)", r.fail_pct_robust, r.fail_pct),
                    &format!("{theirs:.2}%"),
                    (r.fail_pct_robust - theirs).abs() <= tol,
                ));
            }
        }
    }
    let mut body = tables_markdown(&r.models(), terrains, s);
    let _ = writeln!(body, "{} strides (this run: {:.1} s; chunks already on disk are merged, not recomputed). Data: `{}` (CSV, Parquet), per cell and terrain; failure maps below: colour = number of terrains finished, grey = no flat-ground gait.", r.strides, r.seconds, out.display());
    let figures = names_in(
        &out,
        &files.iter().filter(|p| p.extension().is_some_and(|e| e == "png")).cloned().collect::<Vec<_>>(),
    );
    Ok(Outcome {
        parameters: format!("models slip (c = 0), td-slip and md-slip (k = 36, c = 0.96); grid {} of z_a in [1.01, 2] x ydot_a in [0.032, 3.2]; {} strides on each terrain, then {} on flat ground; control of each cell's flat-ground gait (`rough_terrain::gait_for`); rtol 1e-10; readings: MD-SLIP's symmetric gaits, TD-SLIP's controls as solved, the rest-length rule from the datum (the defaults: the Sect. 5 hypotheses that would change them were tested and not confirmed, docs/paper-deviations.md, \"Sect. 5 hypotheses\")", grid, steps, steps),
        body,
        figures,
        checks,
    })
}

pub fn table7(ctx: &Ctx) -> Result<Outcome> {
    use crate::study::deadbeat::DeadbeatConfig;
    let (grid, steps) = sweep_size(ctx);
    let config = DeadbeatConfig { grid, steps, ..Default::default() };
    let out = sweep_dir(ctx, Kind::Deadbeat.name());
    let (report, _) = crate::report::sweeps::deadbeat(ctx.out, &config, &out, ctx.stop_after_chunks)?
        .context("the sweep did not complete")?;
    let (s, terrains) = (&report.summary, &report.setup.terrains);
    let pa = |m: ModelKind, t: usize| s[(m, t)].p_a.mean;
    let (slip, td, md) = (ModelKind::Slip, ModelKind::TdSlip, ModelKind::MdSlip);
    let best = terrains.iter().all(|&t| pa(md, t) < pa(slip, t).min(pa(td, t)));
    let worst = terrains.iter().map(|&t| pa(md, t)).fold(0.0, f64::max);
    Ok(Outcome {
        parameters: format!("desired apex = initial apex of each cell, apex height from the datum, falls excluded (hoplab's reading; the others are in the readings table), grid {}, {} strides per run on terrains 2-7; controller: inverse flat-ground apex map (`controllers::deadbeat`), terrain-blind (`--apex-height datum`: the terrain-aware reading was tested and not confirmed, docs/paper-deviations.md, \"Sect. 5 hypotheses\"), rtol 1e-10", grid, steps),
        body: report.markdown().lines().filter(|l| !l.starts_with("# ")).collect::<Vec<_>>().join("\n"),
        figures: vec![],
        checks: {
            let mut checks = vec![check(
                "MD-SLIP tracks best on every terrain (mean P_a)",
                format!("MD-SLIP mean P_a at most {worst:.3}%"),
                "MD-SLIP outperforms TD-SLIP and SLIP (Table 7)",
                best,
            )];
            if terrains.contains(&6) {
                for m in [slip, td, md] {
                    let lowest = terrains.iter().copied().min_by(|a, b| pa(m, *a).total_cmp(&pa(m, *b)));
                    checks.push(check(
                        &format!("Table 7, {m}: terrain 6 has the lowest mean P_a (the paper's pattern)"),
                        format!("lowest on terrain {}", lowest.map_or("-".into(), |t| t.to_string())),
                        "terrain 6",
                        lowest == Some(6),
                    ));
                }
            }
            checks
        },
    })
}

/// Tables 4-7 on terrains drawn with Table 3's statistics (random phases): 4 members on a 20 x 20
/// grid in full mode, 2 on 5 x 5 with 100 strides in quick mode.
pub fn ensemble(ctx: &Ctx) -> Result<Outcome> {
    use crate::study::{deadbeat::DeadbeatConfig, rough_sweep::RoughSweepConfig};
    let (members, grid, steps) =
        if ctx.full { (4, GridSize { nz: 20, nvy: 20 }, 1000) } else { (2, GridSize { nz: 5, nvy: 5 }, 100) };
    let out = |sub: &str| ctx.dir.join(format!("{sub}-ensemble-{}", if ctx.full { "full" } else { "quick" }));
    let rough = RoughSweepConfig { grid, steps, ensemble: members, ..Default::default() };
    let dir = out(Kind::RoughSweep.name());
    let (r, _) = crate::report::sweeps::rough_sweep(ctx.out, &rough, &dir, ctx.stop_after_chunks)?
        .context("the sweep did not complete")?;
    let db = DeadbeatConfig { grid, steps, ensemble: members, ..Default::default() };
    let dir = out(Kind::Deadbeat.name());
    let (d, _) = crate::report::sweeps::deadbeat(ctx.out, &db, &dir, ctx.stop_after_chunks)?
        .context("the sweep did not complete")?;
    let d_markdown = d.markdown();
    let mut body = format!("{members} terrains per paper terrain (seed 1), grid {grid}, {steps} strides. The paper gives only Table 3's statistics of its terrains; these members keep them and vary the shape. Where the paper's value lies outside the members' range, the shape alone does not explain the difference.\n\n");
    body.push_str(&r.ensemble_markdown);
    let start = d_markdown.find("**Terrain ensemble**").unwrap_or(d_markdown.len());
    body.push_str(&d_markdown[start..]);
    let inside = |json: &serde_json::Value| {
        let (mut n, mut k) = (0, 0);
        for per in json.as_object().into_iter().flat_map(|m| m.values()) {
            for cell in per.as_object().into_iter().flat_map(|t| t.values()) {
                for v in cell["ensemble"]["paper_inside_range"].as_object().into_iter().flat_map(|o| o.values()) {
                    n += 1;
                    k += usize::from(v.as_bool() == Some(true));
                }
            }
        }
        (k, n)
    };
    let (k4, n4) = r.ensemble.as_ref().map_or((0, 0), inside);
    let (k7, n7) = d.ensemble.as_ref().map_or((0, 0), inside);
    let _ = writeln!(body, "The paper's value lies inside the ensemble's range in {k4} of {n4} percentages of Tables 4-6 and {k7} of {n7} of Table 7 (means and stds).");
    Ok(Outcome {
        parameters: format!(
            "rough-sweep and deadbeat with --ensemble {members} --seed 1, grid {grid}, {steps} strides, rtol 1e-10"
        ),
        body,
        figures: vec![],
        checks: vec![],
    })
}

pub fn fig14(ctx: &Ctx) -> Result<Outcome> {
    use crate::analysis::terrain::deadbeat::closed_loop;
    use crate::analysis::terrain::rough_terrain::gait_for;
    use crate::ground::profiles::Profile;
    use crate::ground::Terrain;
    let terrain = Profile::paper(3)?;
    let desired = Target { z: 1.5, vy: 3.2 };
    let settings = Settings::with_tolerance(1e-10, 1e-10);
    let options = FpOptions { settings, ..FpOptions::default() };
    let mut series = Vec::new();
    let mut body = String::from(
        "| model | strides | P_z [%] | P_ydot [%] | P_a [%] | apex heights |\n|---|---|---|---|---|---|\n",
    );
    let mut pa = Vec::new();
    let mut y_end: f64 = 0.0;
    for (kind, c, colour, style) in [
        (ModelKind::Slip, 0.0, plot::BLUE, Style::Dashed),
        (ModelKind::TdSlip, 0.96, plot::ORANGE, Style::Dashed),
        (ModelKind::MdSlip, 0.96, plot::RED, Style::Line),
    ] {
        let model = Model::new(kind, 36.0, c)?;
        let gait = gait_for(&model, desired, &options).map_err(|e| anyhow::anyhow!("{}: {e}", kind.name()))?;
        let mut steps: Vec<(Apex, Control)> = Vec::new();
        let mut apex = Apex::new(desired.z, desired.vy)?;
        let r = closed_loop(&model, &terrain, desired, &gait.control, 5, &settings, |a, u| {
            steps.push((apex, *u));
            apex = *a;
        })
        .map_err(|e| anyhow::anyhow!(e))?;
        let mut path = Vec::new();
        let mut apexes = vec![(0.0, desired.z)];
        for (a, u) in &steps {
            let t = simulate(&model, &terrain, *a, u, 1, 0.01, &settings);
            path.extend(t.samples.iter().map(|p| (p.y, p.z)));
            if let Some(Ok(n)) = t.strides.last().map(|s| s.next.clone()) {
                apexes.push((n.y, n.z));
            }
        }
        y_end = y_end.max(path.last().map_or(0.0, |p| p.0));
        let _ = writeln!(
            body,
            "| {} | {} | {:.4} | {:.4} | {:.4} | {} |",
            kind.name(),
            r.steps,
            r.p_z,
            r.p_vy,
            r.p_a,
            apexes.iter().skip(1).map(|p| format!("{:.4}", p.1)).collect::<Vec<_>>().join(", ")
        );
        pa.push((kind, r.p_a, r.fall));
        series.push(Series { label: Some(kind.name().into()), points: path, color: colour, style, width: 2 });
        series.push(Series { label: None, points: apexes, color: colour, style: Style::Points, width: 4 });
    }
    let ground: Vec<(f64, f64)> = (0..=2000)
        .map(|k| {
            let y = y_end * k as f64 / 2000.0;
            (y, terrain.height(y))
        })
        .collect();
    series.push(Series {
        label: Some("terrain 3".into()),
        points: ground,
        color: plot::BLACK_RGB,
        style: Style::Line,
        width: 2,
    });
    series.push(Series {
        label: Some("desired apex height".into()),
        points: vec![(0.0, desired.z), (y_end, desired.z)],
        color: plot::BLACK_RGB,
        style: Style::Dashed,
        width: 1,
    });
    let panel = Panel {
        title: "Deadbeat control on terrain 3: desired z_a = 1.5, ydot_a = 3.2 (Fig. 14)".into(),
        x_label: "y [r0]".into(),
        y_label: "z [r0]".into(),
        series,
        equal_aspect: false,
    };
    let files = ctx.out.figure(&ctx.dir, "paper2-fig14", &[panel], 1, (1200, 500))?;
    let md = pa.iter().find(|p| p.0 == ModelKind::MdSlip).map_or(f64::NAN, |p| p.1);
    let others = pa.iter().filter(|p| p.0 != ModelKind::MdSlip).map(|p| p.1).fold(f64::INFINITY, f64::min);
    Ok(Outcome {
        parameters: "k = 36; c = 0 (slip), 0.96 (td-slip, md-slip); start at the desired apex with the flat-ground gait's control; 5 strides; rtol 1e-10".into(),
        body,
        figures: names(&files),
        checks: vec![check(
            "MD-SLIP holds the desired apex best over the five strides",
            format!("P_a: md-slip {md:.4}%, best other {others:.4}%"),
            "MD-SLIP preserves the desired apex states with a negligible error compared to TD-SLIP and SLIP",
            md < others && pa.iter().all(|p| p.2.is_none()),
        )],
    })
}

//! `hoplab reproduce`: a registry of reproductions of the papers' figures and tables, written to
//! DIR/report.md with the figures beside it. Each entry states the paper's item, the parameters,
//! our numbers, and the paper's numbers or claims where it states them.

use super::figure::{self as plot, Panel, Series, Style};
use super::gait_figures as og;
use super::maps::{self as sm, ModelMap};
use super::output::Output;
use super::slip_figures::path_panel;
use crate::analysis::gaits::apex_map::Apex;
use crate::analysis::gaits::fixed_point::{Options as FpOptions, Target};
use crate::analysis::gaits::stability_map::{stable_share, Grid};
use crate::analysis::gaits::trajectory::{simulate, PhaseName, Trajectory};
use crate::ground::Flat;
use crate::hybrid::Settings;
use crate::models::md_slip::symmetric_times;
use crate::models::{Control, Leg, Model, ModelKind};
use crate::study::sweep::GridSize;
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Context handed to every entry: the report's folder, the mode, and the front end's writer of
/// figures and tables.
pub struct Ctx<'a> {
    pub dir: PathBuf,
    pub full: bool,
    pub out: &'a dyn Output,
    /// The sweeps stop after this many chunks (the interruption tests' hook; None: run all).
    pub stop_after_chunks: Option<usize>,
}

/// A check of ours against the paper: what, our value, the paper's value or claim, verdict.
pub struct Check {
    pub what: String,
    pub ours: String,
    pub paper: String,
    pub pass: bool,
}

/// What an entry produced.
#[derive(Default)]
pub struct Outcome {
    pub parameters: String,
    pub body: String,
    pub figures: Vec<String>,
    pub checks: Vec<Check>,
}

pub struct Entry {
    pub id: &'static str,
    pub item: &'static str,
    pub title: &'static str,
    pub run: fn(&Ctx) -> Result<Outcome>,
}

/// All registered reproductions, in paper order.
pub fn registry() -> Vec<Entry> {
    vec![
        Entry {
            id: "paper1-fig2",
            item: "Paper 1, Fig. 2 (Sect. 2)",
            title: "The Simple Model on rigid ground: Raibert's controller and MP",
            run: paper1_fig2,
        },
        Entry {
            id: "paper1-fig4",
            item: "Paper 1, Fig. 4 and eqs. 18-22",
            title: "Viscoplastic impact of a 1 kg ball dropped from 0.5 m on k_g = 8e4 N/m, for several lambda",
            run: paper1_fig4,
        },
        Entry {
            id: "paper1-fig5-6",
            item: "Paper 1, Figs. 5-6 and eq. 20",
            title: "The falling two-body system on stiff viscoplastic ground: recompressions and remaining compression",
            run: paper1_fig5_6,
        },
        Entry {
            id: "paper1-fig7",
            item: "Paper 1, Fig. 7",
            title: "Stance instances with recompressions and rebounds (two-body system, two cases)",
            run: paper1_fig7,
        },
        Entry {
            id: "paper1-fig10",
            item: "Paper 1, Fig. 10 (Sect. 5)",
            title: "Raibert, MP and x-MP-II on stiff, moderate and soft ground with stepping apex commands",
            run: paper1_fig10,
        },
        Entry {
            id: "paper1-raibert-gains",
            item: "Paper 1, Fig. 10 (Raibert's gains)",
            title: "Where Raibert's controller falls on the Fig. 10 course, over k_x and the stance torque",
            run: paper1_raibert_gains,
        },
        Entry {
            id: "paper1-setpoint-map",
            item: "Paper 1, Figs. 10 and 12 (set points)",
            title: "Set-point feasibility: where each controller holds h_des / xdot_des on each ground",
            run: paper1_setpoint_map,
        },
        Entry {
            id: "paper1-noise",
            item: "Paper 1, Sect. 4 (Discussion: robustness)",
            title: "x-MP-II (both variants) under sensor noise, ground and mass error on the Fig. 10 course",
            run: paper1_noise,
        },
        Entry {
            id: "paper1-fig9-11-13",
            item: "Paper 1, Figs. 9, 11 and 13",
            title: "x-MP-II's stance prediction, MP's friction and leg angle over a gait, the motor torque",
            run: paper1_fig9_11_13,
        },
        Entry {
            id: "paper1-fig12",
            item: "Paper 1, Fig. 12",
            title: "x-MP-II on grounds with permanent deformation (eq. 20, a = max lambda - 1) and changing set points",
            run: paper1_fig12,
        },
        Entry {
            id: "paper2-fig2",
            item: "Paper 2, Fig. 2",
            title: "Phases of locomotion: one SLIP stride, apex to apex",
            run: fig2,
        },
        Entry { id: "paper2-fig3", item: "Paper 2, Fig. 3", title: "Symmetric and asymmetric SLIP gaits", run: fig3 },
        Entry {
            id: "paper2-mdslip-symmetric",
            item: "Paper 2, Sect. 3.4 (eqs. 19, 27, 33-36)",
            title: "A symmetric MD-SLIP stride (C0 = C1 = 0) at its periodic gait",
            run: md_symmetric,
        },
        Entry {
            id: "paper2-mdslip-asymmetric",
            item: "Paper 2, Sect. 3.2-3.3 (eqs. 13-27)",
            title: "An asymmetric MD-SLIP stride (C0, C1 != 0)",
            run: md_asymmetric,
        },
        Entry {
            id: "paper2-fig5",
            item: "Paper 2, Fig. 5",
            title: "Touchdown angle of the symmetric MD-SLIP periodic gait over the apex grid",
            run: fig5,
        },
        Entry {
            id: "paper2-fig6",
            item: "Paper 2, Fig. 6",
            title: "Stability regions: SLIP vs MD-SLIP (k = 36)",
            run: fig6,
        },
        Entry {
            id: "paper2-fig7",
            item: "Paper 2, Fig. 7",
            title: "Stability regions: TD-SLIP vs MD-SLIP (k = 36, c = 0.96)",
            run: fig7,
        },
        Entry {
            id: "paper2-fig8",
            item: "Paper 2, Fig. 8 and eq. 43",
            title: "Eigenvalue magnitudes against the touchdown angle (C0, C1 solved), z* = 1.02, ydot* = 2.3",
            run: fig8,
        },
        Entry {
            id: "paper2-fig9",
            item: "Paper 2, Fig. 9",
            title: "Largest touchdown angle with a stable MD-SLIP gait (C0, C1 optimized) over the apex grid",
            run: fig9,
        },
        Entry {
            id: "paper2-fig11-table3",
            item: "Paper 2, Fig. 11 and Table 3",
            title: "The seven terrains and their mean, variance and average power",
            run: fig11_table3,
        },
        Entry {
            id: "paper2-fig12",
            item: "Paper 2, Fig. 12",
            title: "Power spectral density of terrains 2-7 (Welch's method)",
            run: fig12,
        },
        Entry {
            id: "paper2-tables4-6",
            item: "Paper 2, Tables 4, 5 and 6",
            title: "Open-loop robustness on the seven terrains: failures, failures after flat ground, returns",
            run: tables4_6,
        },
        Entry {
            id: "paper2-fig14",
            item: "Paper 2, Figs. 13-14",
            title: "Deadbeat control, five strides on terrain 3 towards z_a = 1.5, ydot_a = 3.2",
            run: fig14,
        },
        Entry {
            id: "paper2-table7",
            item: "Paper 2, Table 7 (eqs. 44-46)",
            title: "Deadbeat tracking errors P_z, P_ydot, P_a on terrains 2-7",
            run: table7,
        },
        Entry {
            id: "paper2-ensemble",
            item: "Paper 2, Tables 3-7 (terrain shapes)",
            title: "Terrain ensembles: how far Tables 4-7 move with the terrain's shape at Table 3's statistics",
            run: ensemble,
        },
        Entry {
            id: "paper2-fig10",
            item: "Paper 2, Fig. 10",
            title: "Angle bisector of touchdown and liftoff angles at the largest stable touchdown angle",
            run: fig10,
        },
        Entry {
            id: "robustness-viability",
            item: "Beyond the papers: viability (Heim & Sproewitz 2019)",
            title: "The SLIP's viable set and kernel on vibly's regression set-up",
            run: super::reproduce_robustness::viability,
        },
        Entry {
            id: "robustness-basins",
            item: "Beyond the papers: paper 2, Remark 3",
            title: "The basin of attraction of a stable TD-SLIP gait under its fixed control",
            run: super::reproduce_robustness::basins,
        },
        Entry {
            id: "robustness-mfpt",
            item: "Beyond the papers: metastability (Byl & Tedrake 2009)",
            title: "Mean first-passage time to a fall on stochastic ground: Markov chain against Monte Carlo",
            run: super::reproduce_robustness::mfpt,
        },
    ]
}

fn tight() -> Settings {
    Settings::with_tolerance(1e-12, 1e-13)
}

fn run_model(kind: ModelKind, c: f64, z: f64, vy: f64, control: Control, strides: usize) -> Result<Trajectory> {
    let model = Model::new(kind, 36.0, c)?;
    Ok(simulate(&model, &Flat, Apex::new(z, vy)?, &control, strides, 0.002, &tight()))
}

/// Writes an entry's animation page into DIR/animations/ID/ and returns the report line linking it.
fn animation(ctx: &Ctx, id: &str, page: &crate::report::animation::Page) -> Result<String> {
    let dir = ctx.dir.join("animations").join(id);
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    crate::report::animation::write(&dir, page)?;
    Ok(format!(
        "\nAnimation: [animations/{id}/animation.html](animations/{id}/animation.html) (one self-contained page; open it in a browser, offline).\n"
    ))
}

pub fn check(what: &str, ours: String, paper: &str, pass: bool) -> Check {
    Check { what: what.into(), ours, paper: paper.into(), pass }
}

fn fig2(ctx: &Ctx) -> Result<Outcome> {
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

fn fig3(ctx: &Ctx) -> Result<Outcome> {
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

fn stance_panels(traj: &Trajectory, label: &str) -> Vec<Panel> {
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

fn md_symmetric(ctx: &Ctx) -> Result<Outcome> {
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

fn md_asymmetric(ctx: &Ctx) -> Result<Outcome> {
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
fn map_grid(ctx: &Ctx) -> Grid {
    let n = if ctx.full { 100 } else { 20 };
    Grid::paper(n, n)
}

fn map_of(kind: ModelKind, c: f64, grid: &Grid) -> Result<ModelMap> {
    let model = Model::new(kind, 36.0, c)?;
    sm::compute(kind, &model, c, grid, &FpOptions::default(), &|| {})
}

fn grid_text(g: &Grid) -> String {
    format!("grid {} x {}: z_a in [{}, {}], ydot_a in [{}, {}]", g.nz, g.nvy, g.z_min, g.z_max, g.vy_min, g.vy_max)
}

fn fig5(ctx: &Ctx) -> Result<Outcome> {
    let grid = map_grid(ctx);
    let md = map_of(ModelKind::MdSlip, 0.96, &grid)?;
    let files = ctx.out.heatmap(&ctx.dir, "paper2-fig5", &sm::theta_heatmap(&grid, &md), (1000, 650))?;
    // Proportionality of theta_td to ydot_a: correlation over the cells with a gait.
    let pts: Vec<(f64, f64)> =
        md.cells.iter().filter_map(|c| c.gait.as_ref().ok().map(|g| (c.vy, g.control.theta_td))).collect();
    let r = correlation(&pts);
    let no_gait = md.cells.len() - pts.len();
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

fn versus_entry(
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
    let share = |m: &ModelMap| 100.0 * stable_share(&m.cells);
    let n = md.cells.len() as f64;
    let count = |f: &dyn Fn(usize) -> bool| (0..md.cells.len()).filter(|&i| f(i)).count();
    let both = count(&|i| md.cells[i].stable() && ot.cells[i].stable());
    let only_md = count(&|i| md.cells[i].stable() && !ot.cells[i].stable());
    let only_ot = count(&|i| !md.cells[i].stable() && ot.cells[i].stable());
    let body = format!(
        "| | cells | share |\n|---|---|---|\n| stable MD-SLIP | {} | {:.1}% |\n| stable {} | {} | {:.1}% |\n| both stable | {both} | {:.1}% |\n| only MD-SLIP | {only_md} | {:.1}% |\n| only {} | {only_ot} | {:.1}% |\n| neither | {} | {:.1}% |\n\nMap timing: MD-SLIP {:.2} s, {} {:.2} s (all cores).\n",
        count(&|i| md.cells[i].stable()),
        share(&md),
        other.name(),
        count(&|i| ot.cells[i].stable()),
        share(&ot),
        100.0 * both as f64 / n,
        100.0 * only_md as f64 / n,
        other.name(),
        100.0 * only_ot as f64 / n,
        md.cells.len() - both - only_md - only_ot,
        100.0 * (md.cells.len() - both - only_md - only_ot) as f64 / n,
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

fn fig6(ctx: &Ctx) -> Result<Outcome> {
    versus_entry(ctx, "paper2-fig6", ModelKind::Slip, 0.0, &|md, sl, _| {
        let (a, b) = (stable_share(&md.cells), stable_share(&sl.cells));
        let only_slip = (0..md.cells.len()).filter(|&i| !md.cells[i].stable() && sl.cells[i].stable()).count();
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
                only_slip as f64 <= 0.01 * md.cells.len() as f64,
            ),
        ]
    })
}

fn fig7(ctx: &Ctx) -> Result<Outcome> {
    versus_entry(ctx, "paper2-fig7", ModelKind::TdSlip, 0.96, &|md, td, _| {
        let (a, b) = (stable_share(&md.cells), stable_share(&td.cells));
        let only_td: Vec<&crate::analysis::gaits::stability_map::Cell> = (0..md.cells.len())
            .filter(|&i| !md.cells[i].stable() && td.cells[i].stable())
            .map(|i| &td.cells[i])
            .collect();
        let corner = only_td.iter().all(|c| c.z < 1.25 && c.vy < 1.0);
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
                    100.0 * only_td.len() as f64 / md.cells.len() as f64,
                    if corner { "all at z_a < 1.25, ydot_a < 1" } else { "some outside the corner" }
                ),
                "a very small portion with heights very close to the leg length and very small speeds (Sect. 4.1)",
                corner && (only_td.len() as f64) < 0.03 * md.cells.len() as f64,
            ),
        ]
    })
}

fn md_model() -> Result<Model> {
    Ok(Model::new(ModelKind::MdSlip, 36.0, 0.96)?)
}

fn fig8(ctx: &Ctx) -> Result<Outcome> {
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

fn optimized(ctx: &Ctx) -> Result<og::Optimized> {
    og::optimize_grid(&md_model()?, map_grid(ctx), 0.01, &FpOptions::default(), &|| {})
}

fn fig9(ctx: &Ctx) -> Result<Outcome> {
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

fn fig10(ctx: &Ctx) -> Result<Outcome> {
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

fn fig11_table3(ctx: &Ctx) -> Result<Outcome> {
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

fn fig12(ctx: &Ctx) -> Result<Outcome> {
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
        let pts = super::slip_figures::psd_points(&psd);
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
fn correlation(pts: &[(f64, f64)]) -> f64 {
    let n = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let cov: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let vx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let vy: f64 = pts.iter().map(|p| (p.1 - my).powi(2)).sum();
    cov / (vx * vy).sqrt()
}

/// A committed scenario file's drops, run (one definition for `hoplab run` and the report).
fn scenario_drops(text: &str) -> Result<(crate::scenario::DropsScenario, Vec<super::paper1::DropRow>)> {
    match crate::scenario::Scenario::parse(text)? {
        crate::scenario::Scenario::Drops(s) => {
            let (rows, _) = super::paper1::drops(&s)?;
            Ok((s, rows))
        }
        _ => anyhow::bail!("not a drops scenario"),
    }
}

fn paper1_fig4(ctx: &Ctx) -> Result<Outcome> {
    use super::paper1::{force_depth, DropRow};
    let (s, rows) = scenario_drops(include_str!("../../../../scenarios/paper1-fig4.toml"))?;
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
    let refv: serde_json::Value = serde_json::from_str(include_str!("../../../../tests/data/reference-values.json"))?;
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
    body += &animation(ctx, "paper1-fig4", &super::paper1::drops_page(&s, &rows))?;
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

fn paper1_fig5_6(ctx: &Ctx) -> Result<Outcome> {
    use crate::analysis::contact::two_body_drop::TwoBodyDrop;
    let text = include_str!("../../../../scenarios/paper1-fig5-6.toml");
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
        let o = drop(b).run(&loose, 1e-5).map_err(|e| anyhow::anyhow!("{e}"))?;
        let t = drop(b).run(&tight, 0.0).map_err(|e| anyhow::anyhow!("{e}"))?;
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

fn paper1_fig7(ctx: &Ctx) -> Result<Outcome> {
    let (_, rows) = scenario_drops(include_str!("../../../../scenarios/paper1-fig7.toml"))?;
    let files = ctx.out.figure(&ctx.dir, "paper1-fig7", &super::paper1::force_time(&rows), 1, (900, 800))?;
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
fn region_row(body: &mut String, r: &crate::scenario::RegionSummary) {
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

fn paper1_fig10(ctx: &Ctx) -> Result<Outcome> {
    use crate::scenario::{ControllerName, Scenario};
    let Scenario::Monopod(s) = Scenario::parse(include_str!("../../../../scenarios/paper1-fig10.toml"))? else {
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
        views.push(super::paper1::monopod_view(&s, c, &run));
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
        strides.push((c.as_str(), run.strides));
    }
    // Fig. 10's panels: (a) apex height and (b) forward speed per stride, the commanded values
    // dashed, the region boundaries (stiff / moderate / soft) dotted.
    let animations = views;
    let views: Vec<(&str, &[crate::analysis::monopod::monopod_run::StrideRow])> =
        strides.iter().map(|(n, r)| (*n, r.as_slice())).collect();
    let files = super::paper1::apex_plot(ctx.out, &ctx.dir, "paper1-fig10", "Paper 1, Fig. 10", &views)?;
    body += &animation(ctx, "paper1-fig10", &super::paper1::monopod_page(&s, animations))?;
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
fn map_scenario(text: &str) -> Result<crate::scenario::MonopodScenario> {
    match crate::scenario::Scenario::parse(text)? {
        crate::scenario::Scenario::Monopod(s) if s.map.is_some() => Ok(s),
        _ => anyhow::bail!("not a setpoint-map scenario"),
    }
}

fn paper1_raibert_gains(ctx: &Ctx) -> Result<Outcome> {
    use crate::scenario::Scenario;
    let s = map_scenario(include_str!("../../../../scenarios/paper1-raibert-gains.toml"))?;
    let (cells, _) = super::paper1::run_map(&s, &|| {})?;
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
    let Scenario::Monopod(fig10) = Scenario::parse(include_str!("../../../../scenarios/paper1-fig10.toml"))? else {
        anyhow::bail!("paper1-fig10.toml is not a monopod scenario")
    };
    let (kx, tau) = (fig10.raibert.k_x, fig10.raibert.stance_torque);
    let chosen = cells.iter().find(|c| (c.x - kx).abs() < 1e-9 && (c.y - tau).abs() < 1e-9);
    let files = super::paper1::map_figures(ctx.out, &s, &cells, &ctx.dir, "paper1-raibert-gains")?;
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

fn paper1_setpoint_map(ctx: &Ctx) -> Result<Outcome> {
    let s = map_scenario(include_str!("../../../../scenarios/paper1-setpoint-map.toml"))?;
    let (cells, _) = super::paper1::run_map(&s, &|| {})?;
    let mut body = String::from("| controller | ground | cells | fell | on target (1 % / 2 %) | on-target h_des [m] | on-target xdot_des [m/s] |\n|---|---|---|---|---|---|---|\n");
    let keys = super::paper1::map_keys(&cells);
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
    let files = super::paper1::map_figures(ctx.out, &s, &xmp, &ctx.dir, "paper1-setpoint-map")?;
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

fn paper1_noise(ctx: &Ctx) -> Result<Outcome> {
    use crate::scenario::Scenario;
    let Scenario::Monopod(s) = Scenario::parse(include_str!("../../../../scenarios/paper1-noise.toml"))? else {
        anyhow::bail!("paper1-noise.toml is not a monopod scenario")
    };
    let levels = s.run_monte_carlo(&|| {}).map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut body = crate::scenario::monte_carlo::levels_markdown(&levels);
    body += "\nLevels (standard deviations): low = 0.5 mm, 5 mrad, 0.01 m/s, ground 10 %, mass 2 %; medium = 1 mm, 10 mrad, 0.02 m/s, 25 %, 5 %; high = 2 mm, 20 mrad, 0.05 m/s, 50 %, 10 % (scenarios/paper1-noise.toml). The energy-balanced x-MP-II is the more accurate one at low noise and the more noise-sensitive in speed: its apex-to-apex balance differences sensed energies of consecutive gaits.\n";
    let files = super::paper1::noise_figure(ctx.out, &s, &levels, &ctx.dir, "paper1-noise")?;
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

fn paper1_fig12(ctx: &Ctx) -> Result<Outcome> {
    use crate::scenario::{ControllerName, Scenario};
    let Scenario::Monopod(s) = Scenario::parse(include_str!("../../../../scenarios/paper1-fig12.toml"))? else {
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
    let view = super::paper1::monopod_view(&s, ControllerName::XMpIi, &run);
    body += &animation(ctx, "paper1-fig12", &super::paper1::monopod_page(&s, vec![view]))?;
    let files = super::paper1::apex_plot(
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

fn paper1_fig2(ctx: &Ctx) -> Result<Outcome> {
    use crate::scenario::{ControllerName, Scenario};
    let Scenario::SimpleMonopod(s) = Scenario::parse(include_str!("../../../../scenarios/paper1-fig2.toml"))? else {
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

fn paper1_fig9_11_13(ctx: &Ctx) -> Result<Outcome> {
    use super::paper1::{fig9, files_gait};
    use crate::scenario::{ControllerName, Scenario};
    let Scenario::Monopod(s) = Scenario::parse(include_str!("../../../../scenarios/paper1-fig10.toml"))? else {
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

/// The Sect. 5 sweeps of a reproduction: the paper's grid and strides in full mode, a 10 x 10
/// grid and 100 strides in quick mode. Sweeps resume in DIR/SUBDIR-MODE, so an interrupted full
/// reproduction continues where it stopped.
fn sweep_size(ctx: &Ctx) -> (GridSize, usize) {
    if ctx.full {
        (GridSize { nz: 100, nvy: 100 }, 1000)
    } else {
        (GridSize { nz: 10, nvy: 10 }, 100)
    }
}

fn sweep_dir(ctx: &Ctx, subdir: &str) -> PathBuf {
    ctx.dir.join(format!("{subdir}-{}", if ctx.full { "full" } else { "quick" }))
}

/// Figure names under a sub-folder of the report.
fn names_in(sub: &Path, paths: &[PathBuf]) -> Vec<String> {
    names(paths)
        .into_iter()
        .map(|n| format!("{}/{n}", sub.file_name().map(|s| s.to_string_lossy()).unwrap_or_default()))
        .collect()
}

fn tables4_6(ctx: &Ctx) -> Result<Outcome> {
    use crate::analysis::terrain::rough_terrain::PAPER_TABLE_4;
    use crate::study::rough_sweep::{tables_markdown, RoughSweepConfig};
    use crate::study::sweep::paper_column;
    let (grid, steps) = sweep_size(ctx);
    let config = RoughSweepConfig { grid, steps, ..Default::default() };
    let out = sweep_dir(ctx, "rough-sweep");
    let (report, files) = super::sweeps::rough_sweep(ctx.out, &config, &out, ctx.stop_after_chunks)?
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
        parameters: format!("models slip (c = 0), td-slip and md-slip (k = 36, c = 0.96); grid {} of z_a in [1.01, 2] x ydot_a in [0.032, 3.2]; {} strides on each terrain, then {} on flat ground; control of each cell's flat-ground gait (`rough_terrain::gait_for`); rtol 1e-10", grid, steps, steps),
        body,
        figures,
        checks,
    })
}

fn table7(ctx: &Ctx) -> Result<Outcome> {
    use crate::study::deadbeat::DeadbeatConfig;
    let (grid, steps) = sweep_size(ctx);
    let config = DeadbeatConfig { grid, steps, ..Default::default() };
    let out = sweep_dir(ctx, "deadbeat");
    let (report, _) = super::sweeps::deadbeat(ctx.out, &config, &out, ctx.stop_after_chunks)?
        .context("the sweep did not complete")?;
    let (s, terrains) = (&report.summary, &report.setup.terrains);
    let pa = |m: ModelKind, t: usize| s[(m, t)].p_a.mean;
    let (slip, td, md) = (ModelKind::Slip, ModelKind::TdSlip, ModelKind::MdSlip);
    let best = terrains.iter().all(|&t| pa(md, t) < pa(slip, t).min(pa(td, t)));
    let worst = terrains.iter().map(|&t| pa(md, t)).fold(0.0, f64::max);
    Ok(Outcome {
        parameters: format!("desired apex = initial apex of each cell, apex height from the datum, falls excluded (hoplab's reading; the others are in the readings table), grid {}, {} strides per run on terrains 2-7; controller: inverse flat-ground apex map (`controllers::deadbeat`), rtol 1e-10", grid, steps),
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
fn ensemble(ctx: &Ctx) -> Result<Outcome> {
    use crate::study::{deadbeat::DeadbeatConfig, rough_sweep::RoughSweepConfig};
    let (members, grid, steps) =
        if ctx.full { (4, GridSize { nz: 20, nvy: 20 }, 1000) } else { (2, GridSize { nz: 5, nvy: 5 }, 100) };
    let out = |sub: &str| ctx.dir.join(format!("{sub}-ensemble-{}", if ctx.full { "full" } else { "quick" }));
    let rough = RoughSweepConfig { grid, steps, ensemble: members, ..Default::default() };
    let dir = out("rough-sweep");
    let (r, _) = super::sweeps::rough_sweep(ctx.out, &rough, &dir, ctx.stop_after_chunks)?
        .context("the sweep did not complete")?;
    let db = DeadbeatConfig { grid, steps, ensemble: members, ..Default::default() };
    let dir = out("deadbeat");
    let (d, _) =
        super::sweeps::deadbeat(ctx.out, &db, &dir, ctx.stop_after_chunks)?.context("the sweep did not complete")?;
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

fn fig14(ctx: &Ctx) -> Result<Outcome> {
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

fn names(paths: &[PathBuf]) -> Vec<String> {
    paths.iter().filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned())).collect()
}

/// The report (report.md) of the entries that ran: a summary table, then each entry's parameters,
/// body, checks and figures.
pub fn report_markdown(full: bool, done: &[(Entry, Result<Outcome>, f64)]) -> Result<String> {
    let mut md = String::new();
    writeln!(md, "# hoplab reproduction report\n")?;
    writeln!(md, "hoplab {}, mode: {}. Paper 1: Vasilopoulos et al., *Monopod hopping on compliant terrains* (RAS 2018). Paper 2: Hamzacebi & Morgul, *On the periodic gait stability of a multi-actuated spring-mass hopper model via partial feedback linearization* (Nonlinear Dyn. 2017). Quantities of paper 2 are non-dimensional (Table 1).\n", env!("CARGO_PKG_VERSION"), if full { "full" } else { "quick" })?;
    let (mut failed, mut total) = (0, 0);
    for (_, r, _) in done {
        if let Ok(o) = r {
            total += o.checks.len();
            failed += o.checks.iter().filter(|c| !c.pass).count();
        }
    }
    let errors = done.iter().filter(|d| d.1.is_err()).count();
    writeln!(md, "**{} of {total} checks pass; {failed} FAIL; {errors} entries ended in an error.** Every FAIL is a deviation from the paper, explained in the hoplab repository's docs/paper-deviations.md.\n", total - failed)?;
    if !full {
        writeln!(md, "**Quick mode** runs coarse grids (10 x 10 and 20 x 20 instead of 100 x 100, 100 strides instead of 1000), so it cannot make the checks that need the paper's resolution: Table 4's value per terrain and model, the flat-ground comparison of Tables 4-6, the full-grid stability shares and Table 7's values. `hoplab reproduce --full` makes them; the last full results are in the hoplab repository's docs/results/ (README.md there, with the date and the time they took). The quick checks are orderings and shapes; passing them does not mean the full-grid numbers agree.\n")?;
    }
    writeln!(md, "| entry | paper item | checks | time [s] |\n|---|---|---|---|")?;
    for (e, r, secs) in done {
        let status = match r {
            Ok(o) => {
                let pass = o.checks.iter().filter(|c| c.pass).count();
                let fail = o.checks.len() - pass;
                if fail > 0 {
                    format!("**FAIL {fail}**, {pass}/{} pass", o.checks.len())
                } else {
                    format!("{pass}/{} pass", o.checks.len())
                }
            }
            Err(err) => format!("**ERROR**: {err}"),
        };
        writeln!(md, "| [{}](#{}) | {} | {} | {:.2} |", e.id, e.id, e.item, status, secs)?;
    }
    for (e, r, _) in done {
        writeln!(md, "\n## {}\n\n**{}**: {}\n", e.id, e.item, e.title)?;
        match r {
            Err(err) => writeln!(md, "Failed: {err:#}")?,
            Ok(o) => {
                writeln!(md, "Parameters: {}\n", o.parameters)?;
                writeln!(md, "{}", o.body)?;
                writeln!(md, "| check | ours | paper | verdict |\n|---|---|---|---|")?;
                let cell = |t: &str| t.replace('|', "\\|");
                for c in &o.checks {
                    let verdict = if c.pass { "pass" } else { "FAIL" };
                    writeln!(md, "| {} | {} | {} | {verdict} |", cell(&c.what), cell(&c.ours), cell(&c.paper))?;
                }
                for f in o.figures.iter().filter(|f| f.ends_with(".png")) {
                    writeln!(md, "\n![{}]({})", e.id, f)?;
                }
            }
        }
    }
    Ok(md)
}

/// Runs `entries` side by side on every core (they are independent: each writes its own files),
/// calling `done(entry, result, seconds)` as each finishes; returns them in registry order.
pub fn run_entries(
    ctx: &Ctx,
    entries: Vec<Entry>,
    done: &(dyn Fn(&Entry, &Result<Outcome>, f64) + Sync),
) -> Vec<(Entry, Result<Outcome>, f64)> {
    use rayon::prelude::*;
    entries
        .into_par_iter()
        .map(|e| {
            let t0 = Instant::now();
            let r = (e.run)(ctx);
            let secs = t0.elapsed().as_secs_f64();
            done(&e, &r, secs);
            (e, r, secs)
        })
        .collect()
}

//! Paper 2, Sect. 4.2's asymmetric MD-SLIP gaits as figures and tables: the family of gaits
//! at one apex against the touchdown angle with the optimum of eq. 43 (Fig. 8), and over a grid
//! the largest stable touchdown angle (Fig. 9) and the angle bisector of that gait (Fig. 10).

use super::figure::*;
use super::maps::{grid_frame, grid_rects, NO_GAIT};
use crate::analysis::gaits::fixed_point::Options;
use crate::analysis::gaits::gait_optimization::{family, max_stable_theta, optimal_gait, symmetric_theta, FamilyGait};
use crate::analysis::gaits::stability_map::{grid_map, Grid};
use crate::models::apex_map::Target;
use crate::models::Model;
use crate::study::columns::{Column, Table};
use anyhow::{Context, Result};

/// Fig. 8 data at one apex.
pub struct Sweep {
    pub theta_sym: f64,
    pub gaits: Vec<(f64, Option<FamilyGait>)>,
    pub top: Option<FamilyGait>,
    pub best: Option<FamilyGait>,
}

pub fn sweep(model: &Model, target: Target, step: f64, o: &Options) -> Result<Sweep> {
    let theta_sym = symmetric_theta(model, target, o)
        .with_context(|| format!("no symmetric MD-SLIP gait at z* = {}, ydot* = {}", target.z, target.vy))?;
    let thetas: Vec<f64> = (0..=160).map(|i| theta_sym - 0.1 + 0.35 * i as f64 / 160.0).collect();
    let fam = family(model, target, &thetas, o);
    let top = max_stable_theta(model, target, step, o);
    let best = optimal_gait(model, target, step, o);
    Ok(Sweep { theta_sym, gaits: thetas.into_iter().zip(fam).collect(), top, best })
}

pub fn sweep_panel(s: &Sweep, target: Target) -> Panel {
    let mag = |i: usize| -> Vec<(f64, f64)> {
        s.gaits.iter().filter_map(|(t, g)| g.map(|g| (*t, g.stability.eigenvalues[i].abs()))).collect()
    };
    let (lo, hi) = (s.gaits.first().map(|g| g.0).unwrap_or(0.0), s.gaits.last().map(|g| g.0).unwrap_or(1.0));
    let mut series = vec![
        Series::line("|lambda_1|", GREEN, mag(0)),
        Series::line("|lambda_2|", BLUE, mag(1)),
        Series {
            label: Some("stability boundary".into()),
            ..Series::unlabelled(RED, Style::Dashed, vec![(lo, 1.0), (hi, 1.0)])
        },
        Series {
            label: Some("symmetric gait (C0 = C1 = 0)".into()),
            ..Series::unlabelled(GRAY, Style::Dashed, vec![(s.theta_sym, 0.0), (s.theta_sym, 1.5)])
        },
    ];
    if let Some(t) = s.top {
        series.push(Series {
            label: Some("largest stable theta_td".into()),
            ..Series::unlabelled(ORANGE, Style::Dashed, vec![(t.control.theta_td, 0.0), (t.control.theta_td, 1.5)])
        });
    }
    if let Some(b) = s.best {
        series.push(Series {
            label: Some("eq. 43 optimum".into()),
            width: 2,
            ..Series::unlabelled(BLACK_RGB, Style::Points, vec![(b.control.theta_td, b.stability.max_abs)])
        });
    }
    Panel {
        title: format!("MD-SLIP eigenvalue magnitudes along the gait family, z* = {}, ydot* = {}", target.z, target.vy),
        x_label: "touchdown angle theta_td [rad] (C0, C1 solved)".into(),
        y_label: "|lambda|".into(),
        series,
        equal_aspect: false,
    }
}

pub fn sweep_table(s: &Sweep) -> Table {
    let col = |f: &dyn Fn(&FamilyGait) -> f64| {
        Column::F64(s.gaits.iter().map(|(_, g)| g.as_ref().map(f).unwrap_or(f64::NAN)).collect())
    };
    let mut t = Table::default();
    t.push("theta_td", Column::F64(s.gaits.iter().map(|g| g.0).collect()));
    t.push("c0", col(&|g| g.control.c0));
    t.push("c1", col(&|g| g.control.c1));
    t.push("abs_lambda1", col(&|g| g.stability.eigenvalues[0].abs()));
    t.push("abs_lambda2", col(&|g| g.stability.eigenvalues[1].abs()));
    t.push("theta_lo", col(&|g| g.theta_lo));
    t.push("bisector", col(&|g| g.bisector));
    t.push("stable", Column::Bool(s.gaits.iter().map(|(_, g)| g.is_some_and(|g| g.stability.stable)).collect()));
    t
}

/// Figs. 9-10 over a grid: (theta*, largest stable gait) per cell.
pub struct Optimized {
    pub grid: Grid,
    pub cells: Vec<(f64, f64, Option<f64>, Option<FamilyGait>)>,
    pub seconds: f64,
}

/// Figs. 9-10 over `grid`, `tick()` once per cell.
pub fn optimize_grid(model: &Model, grid: Grid, step: f64, o: &Options, tick: &(dyn Fn() + Sync)) -> Result<Optimized> {
    let t0 = std::time::Instant::now();
    let cells = grid_map(
        &grid,
        &|z, vy| {
            let t = Target { z, vy };
            (z, vy, symmetric_theta(model, t, o), max_stable_theta(model, t, step, o))
        },
        tick,
        &crate::study::Executor::default(),
    )?;
    Ok(Optimized { grid, cells, seconds: t0.elapsed().as_secs_f64() })
}

fn frame(grid: &Grid, title: String, label: &str, values: &[Option<f64>]) -> Heatmap {
    let (lo, hi) = values.iter().flatten().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &v| (a.0.min(v), a.1.max(v)));
    let (lo, hi) = if lo.is_finite() { (lo, hi.max(lo + 1e-9)) } else { (0.0, 1.0) };
    let mut h = grid_frame(grid, title);
    h.cells = grid_rects(grid, |k| values[k].map(|x| viridis((x - lo) / (hi - lo))).unwrap_or(NO_GAIT));
    h.legend = vec![("no stable asymmetric gait".into(), NO_GAIT)];
    h.colorbar = Some(ColorBar { min: lo, max: hi, label: label.into() });
    h
}

pub fn fig9_heatmap(r: &Optimized) -> Heatmap {
    let v: Vec<Option<f64>> = r.cells.iter().map(|c| c.3.map(|g| g.control.theta_td)).collect();
    frame(
        &r.grid,
        "MD-SLIP: largest touchdown angle with a stable periodic gait (C0, C1 optimized)".into(),
        "theta_td [rad]",
        &v,
    )
}

pub fn fig10_heatmap(r: &Optimized) -> Heatmap {
    let v: Vec<Option<f64>> = r.cells.iter().map(|c| c.3.map(|g| g.bisector)).collect();
    frame(&r.grid, "MD-SLIP: angle bisector (theta_td + theta_lo)/2 of that gait".into(), "bisector [rad]", &v)
}

pub fn grid_table(r: &Optimized) -> Table {
    let g = |f: &dyn Fn(&FamilyGait) -> f64| {
        Column::F64(r.cells.iter().map(|c| c.3.as_ref().map(f).unwrap_or(f64::NAN)).collect())
    };
    let mut t = Table::default();
    t.push("z_a", Column::F64(r.cells.iter().map(|c| c.0).collect()));
    t.push("ydot_a", Column::F64(r.cells.iter().map(|c| c.1).collect()));
    t.push("theta_symmetric", Column::F64(r.cells.iter().map(|c| c.2.unwrap_or(f64::NAN)).collect()));
    t.push("theta_max_stable", g(&|f| f.control.theta_td));
    t.push("c0", g(&|f| f.control.c0));
    t.push("c1", g(&|f| f.control.c1));
    t.push("theta_lo", g(&|f| f.theta_lo));
    t.push("bisector", g(&|f| f.bisector));
    t.push("max_abs_eigenvalue", g(&|f| f.stability.max_abs));
    t
}

/// Largest gain of the stable touchdown angle over the symmetric one, in degrees, and where.
pub fn max_gain_deg(r: &Optimized) -> Option<(f64, f64, f64)> {
    r.cells
        .iter()
        .filter_map(|c| Some(((c.3?.control.theta_td - c.2?).to_degrees(), c.0, c.1)))
        .max_by(|a, b| a.0.total_cmp(&b.0))
}

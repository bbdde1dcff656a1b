//! Paper 2's stability maps (Figs. 5-7) as tables and heatmaps: one model's periodic gaits over
//! an apex grid, and two models compared cell by cell.

use super::figure::{viridis, ColorBar, Heatmap, Rgb, BLUE, GREEN, RED};
use super::output::Output;
use crate::analysis::gaits::fixed_point::{FixedPoint, Options, Unknowns};
use crate::analysis::gaits::stability_map::{stability_map, Cell, Grid};
use crate::models::{Model, ModelKind};
use crate::study::columns::{Column, Table};
use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One computed map: a row per cell, row-major in z.
pub struct ModelMap {
    pub kind: ModelKind,
    pub c: f64,
    pub rows: Vec<MapRow>,
    pub seconds: f64,
}

/// A cell of a map as its table row (and its chunk row: `hoplab stability-map` resumes from
/// these): the gait's control, stability and residual, NaN where the cell has no gait, and
/// why it has none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapRow {
    pub z_a: f64,
    pub ydot_a: f64,
    pub theta_td: f64,
    pub alpha: f64,
    pub c0: f64,
    pub c1: f64,
    pub theta_lo: f64,
    pub stance_time: f64,
    pub eig1_re: f64,
    pub eig1_im: f64,
    pub eig2_re: f64,
    pub eig2_im: f64,
    pub max_abs_eigenvalue: f64,
    pub residual: f64,
    pub stable: bool,
    pub n_gaits: u64,
    /// Why the cell has no periodic gait (`FixedPointError::reason`); empty when it has one.
    pub reason: Option<String>,
}

impl MapRow {
    pub fn has_gait(&self) -> bool {
        self.reason.is_none()
    }
}

impl From<&Cell> for MapRow {
    fn from(c: &Cell) -> Self {
        let g = |f: &dyn Fn(&FixedPoint) -> f64| c.gait.as_ref().map(f).unwrap_or(f64::NAN);
        MapRow {
            z_a: c.z,
            ydot_a: c.vy,
            theta_td: g(&|f| f.control.theta_td),
            alpha: g(&|f| f.control.alpha),
            c0: g(&|f| f.control.c0),
            c1: g(&|f| f.control.c1),
            theta_lo: g(&|f| f.theta_lo),
            stance_time: g(&|f| f.stance_time),
            eig1_re: g(&|f| f.stability.eigenvalues[0].re),
            eig1_im: g(&|f| f.stability.eigenvalues[0].im),
            eig2_re: g(&|f| f.stability.eigenvalues[1].re),
            eig2_im: g(&|f| f.stability.eigenvalues[1].im),
            max_abs_eigenvalue: g(&|f| f.stability.max_abs),
            residual: g(&|f| f.residual),
            stable: c.stable(),
            n_gaits: c.n_gaits as u64,
            reason: c.gait.as_ref().err().map(|e| e.reason()),
        }
    }
}

/// Share of a map's cells that are stable.
pub fn stable_share(rows: &[MapRow]) -> f64 {
    rows.iter().filter(|r| r.stable).count() as f64 / rows.len().max(1) as f64
}

/// Computes a model's map, `tick()` once per cell.
pub fn compute(
    kind: ModelKind,
    model: &Model,
    c: f64,
    grid: &Grid,
    options: &Options,
    tick: &(dyn Fn() + Sync),
) -> Result<ModelMap> {
    let unknowns = Unknowns::natural(model).map_err(|e| anyhow::anyhow!("--model {}: {e}", kind.name()))?;
    let t0 = std::time::Instant::now();
    let cells = stability_map(model, unknowns, grid, options, tick, &crate::study::Executor::default())?;
    Ok(ModelMap { kind, c, rows: cells.iter().map(MapRow::from).collect(), seconds: t0.elapsed().as_secs_f64() })
}

/// The map's rows: one per cell.
pub fn table(m: &ModelMap) -> Table {
    let r = &m.rows;
    let f = |g: fn(&MapRow) -> f64| Column::F64(r.iter().map(g).collect());
    let mut t = Table::default();
    t.push("z_a", f(|x| x.z_a));
    t.push("ydot_a", f(|x| x.ydot_a));
    t.push("theta_td", f(|x| x.theta_td));
    t.push("alpha", f(|x| x.alpha));
    t.push("c0", f(|x| x.c0));
    t.push("c1", f(|x| x.c1));
    t.push("theta_lo", f(|x| x.theta_lo));
    t.push("stance_time", f(|x| x.stance_time));
    t.push("eig1_re", f(|x| x.eig1_re));
    t.push("eig1_im", f(|x| x.eig1_im));
    t.push("eig2_re", f(|x| x.eig2_re));
    t.push("eig2_im", f(|x| x.eig2_im));
    t.push("max_abs_eigenvalue", f(|x| x.max_abs_eigenvalue));
    t.push("residual", f(|x| x.residual));
    t.push("stable", Column::Bool(r.iter().map(|x| x.stable).collect()));
    t.push("n_gaits", Column::U64(r.iter().map(|x| x.n_gaits).collect()));
    t.push("reason", Column::Str(r.iter().map(|x| x.reason.clone()).collect()));
    t
}

// The shared colour-blind-safe palette (plot.rs): bluish green, vermillion, blue, black.
pub const STABLE: Rgb = GREEN;
pub const UNSTABLE: Rgb = RED;
pub const ONLY_FIRST: Rgb = BLUE;
pub const ONLY_SECOND: Rgb = Rgb(30, 30, 30);
pub const NO_GAIT: Rgb = Rgb(215, 215, 215);

fn spacing(grid: &Grid) -> (f64, f64) {
    let dz = if grid.nz > 1 { (grid.z_max - grid.z_min) / (grid.nz - 1) as f64 } else { 1.0 };
    let dv = if grid.nvy > 1 { (grid.vy_max - grid.vy_min) / (grid.nvy - 1) as f64 } else { 1.0 };
    (dz, dv)
}

/// One rectangle per grid cell (row-major in z, as the maps' cells), coloured by cell index.
pub fn grid_rects(grid: &Grid, colour: impl Fn(usize) -> Rgb) -> Vec<(f64, f64, f64, f64, Rgb)> {
    let (dz, dv) = spacing(grid);
    (0..grid.cells())
        .map(|k| {
            let (z, v) = (grid.z(k / grid.nvy), grid.vy(k % grid.nvy));
            (v - dv / 2.0, v + dv / 2.0, z - dz / 2.0, z + dz / 2.0, colour(k))
        })
        .collect()
}

/// Axes of a map over the apex grid: speed across, height up.
pub fn grid_frame(grid: &Grid, title: String) -> Heatmap {
    let (dz, dv) = spacing(grid);
    Heatmap {
        title,
        x_label: "apex speed ydot_a [sqrt(g r0)]".into(),
        y_label: "apex height z_a [r0]".into(),
        x_range: (grid.vy_min - dv / 2.0, grid.vy_max + dv / 2.0),
        y_range: (grid.z_min - dz / 2.0, grid.z_max + dz / 2.0),
        ..Heatmap::default()
    }
}

/// Stable / unstable / no gait for one model.
pub fn stability_heatmap(grid: &Grid, m: &ModelMap) -> Heatmap {
    let mut h = grid_frame(
        grid,
        format!(
            "{} (k = 36, c = {}): stability of the periodic gait, {:.1}% stable",
            m.kind.name(),
            m.c,
            100.0 * stable_share(&m.rows)
        ),
    );
    h.cells = grid_rects(grid, |i| match &m.rows[i] {
        r if r.stable => STABLE,
        r if r.has_gait() => UNSTABLE,
        _ => NO_GAIT,
    });
    h.legend = vec![("stable".into(), STABLE), ("unstable".into(), UNSTABLE), ("no periodic gait".into(), NO_GAIT)];
    h
}

/// The touchdown angle of the periodic gait (paper 2, Fig. 5 for MD-SLIP).
pub fn theta_heatmap(grid: &Grid, m: &ModelMap) -> Heatmap {
    let thetas: Vec<f64> = m.rows.iter().filter(|r| r.has_gait()).map(|r| r.theta_td).collect();
    let (lo, hi) = thetas.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &t| (a.0.min(t), a.1.max(t)));
    let (lo, hi) = if lo.is_finite() { (lo, hi.max(lo + 1e-9)) } else { (0.0, 1.0) };
    let mut h = grid_frame(grid, format!("{}: touchdown angle of the periodic gait", m.kind.name()));
    h.cells = grid_rects(grid, |i| match &m.rows[i] {
        r if r.has_gait() => viridis((r.theta_td - lo) / (hi - lo)),
        _ => NO_GAIT,
    });
    h.legend = vec![("no periodic gait".into(), NO_GAIT)];
    h.colorbar = Some(ColorBar { min: lo, max: hi, label: "theta_td [rad]".into() });
    h
}

/// Cell-by-cell comparison of two models (paper 2, Figs. 6-7).
pub fn versus_heatmap(grid: &Grid, a: &ModelMap, b: &ModelMap) -> Heatmap {
    let mut h = grid_frame(
        grid,
        format!(
            "{} vs {}: stable {:.1}% vs {:.1}%",
            a.kind.name(),
            b.kind.name(),
            100.0 * stable_share(&a.rows),
            100.0 * stable_share(&b.rows)
        ),
    );
    h.cells = grid_rects(grid, |i| match (a.rows[i].stable, b.rows[i].stable) {
        (true, true) => STABLE,
        (true, false) => ONLY_FIRST,
        (false, true) => ONLY_SECOND,
        (false, false) => UNSTABLE,
    });
    h.legend = vec![
        ("both stable".into(), STABLE),
        (format!("only {}", a.kind.name()), ONLY_FIRST),
        (format!("only {}", b.kind.name()), ONLY_SECOND),
        ("neither".into(), UNSTABLE),
    ];
    h
}

/// Writes the map's table (CSV, Parquet) and its plots; returns the files.
pub fn write(out: &dyn Output, dir: &Path, grid: &Grid, m: &ModelMap) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let name = m.kind.name();
    let mut files = out.table(&dir.join(name), &table(m))?;
    files.extend(out.heatmap(dir, &format!("{name}-stability"), &stability_heatmap(grid, m), (1000, 650))?);
    files.extend(out.heatmap(dir, &format!("{name}-theta"), &theta_heatmap(grid, m), (1000, 650))?);
    Ok(files)
}

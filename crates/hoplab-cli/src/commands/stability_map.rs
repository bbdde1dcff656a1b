//! `hoplab stability-map`: periodic gaits and their stability over a grid of apex states
//! (paper 2, Figs. 5-7), as CSV/Parquet tables and PNG/SVG maps.

use crate::args::LegArgs;
use crate::plot::{self, ColorBar, Heatmap};
use crate::table::{Column, Table, TableFiles};
use anyhow::{Context, Result};
use clap::Args;
use hoplab::analysis::gaits::fixed_point::{Options, Unknowns};
use hoplab::analysis::gaits::stability_map::{stability_map, stable_share, Cell, Grid};
use hoplab::models::{Model, ModelKind};
use hoplab::study::gaits::StabilityMapConfig;
use crate::plot::Rgb;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Debug, Args)]
pub struct StabilityMapArgs {
    #[command(flatten)]
    pub leg: LegArgs,
    /// A second model to compare with, cell by cell (paper 2, Fig. 6: slip vs md-slip; Fig. 7:
    /// td-slip vs md-slip). It uses the same k, and its own default damping unless --c is given.
    #[arg(long, value_parser = crate::args::model_parser())]
    pub versus: Option<ModelKind>,
    /// Grid as NZxNVY: NZ apex heights in [z-min, z-max] by NVY apex speeds in [vy-min, vy-max].
    #[arg(long, default_value = "100x100")]
    pub grid: String,
    /// Lowest apex height z_a of the grid, in leg rest lengths (at least 1; paper 2 uses [1, 2]).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub z_min: f64,
    /// Highest apex height z_a of the grid.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub z_max: f64,
    /// Lowest apex speed ydot_a of the grid, in sqrt(g r0) (paper 2 uses [0, 3.2]).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub vy_min: f64,
    /// Highest apex speed ydot_a of the grid.
    #[arg(long, default_value_t = 3.2, allow_negative_numbers = true)]
    pub vy_max: f64,
    /// Worker threads (default: all cores). The result does not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Print one JSON object (each model's cells, stable share and files) instead of text; it is
    /// also written to OUT/summary.json.
    #[arg(long)]
    pub json: bool,
}

/// One model's line of the summary.
#[derive(Debug, serde::Serialize)]
struct MapSummary {
    model: &'static str,
    c: f64,
    cells: usize,
    stable_pct: f64,
    seconds: f64,
}

/// One computed map.
pub struct ModelMap {
    pub kind: ModelKind,
    pub c: f64,
    pub cells: Vec<Cell>,
    pub seconds: f64,
}

/// Computes a model's map with a progress bar on stderr.
pub fn compute(kind: ModelKind, model: &Model, c: f64, grid: &Grid, options: &Options) -> Result<ModelMap> {
    let unknowns = Unknowns::natural(model).map_err(|e| anyhow::anyhow!("--model {}: {e}", kind.name()))?;
    let bar = crate::output::progress_bar(grid.cells() as u64, kind.name(), "cells");
    let t0 = Instant::now();
    let cells = stability_map(model, unknowns, grid, options, &|| bar.inc(1)).map_err(|e| anyhow::anyhow!("{e}"))?;
    bar.finish_and_clear();
    let seconds = t0.elapsed().as_secs_f64();
    errln!(
        "{}: {} cells in {seconds:.2} s ({:.3} ms per cell)",
        kind.name(),
        cells.len(),
        seconds * 1e3 / cells.len() as f64
    );
    Ok(ModelMap { kind, c, cells, seconds })
}

/// The map's rows: one per cell.
pub fn table(m: &ModelMap) -> Table {
    let g = |f: &dyn Fn(&hoplab::analysis::gaits::fixed_point::FixedPoint) -> f64| -> Column {
        Column::F64(m.cells.iter().map(|c| c.gait.as_ref().map(f).unwrap_or(f64::NAN)).collect())
    };
    let mut t = Table::default();
    t.push("z_a", Column::F64(m.cells.iter().map(|c| c.z).collect()));
    t.push("ydot_a", Column::F64(m.cells.iter().map(|c| c.vy).collect()));
    t.push("theta_td", g(&|f| f.control.theta_td));
    t.push("alpha", g(&|f| f.control.alpha));
    t.push("c0", g(&|f| f.control.c0));
    t.push("c1", g(&|f| f.control.c1));
    t.push("theta_lo", g(&|f| f.theta_lo));
    t.push("stance_time", g(&|f| f.stance_time));
    t.push("eig1_re", g(&|f| f.stability.eigenvalues[0].re));
    t.push("eig1_im", g(&|f| f.stability.eigenvalues[0].im));
    t.push("eig2_re", g(&|f| f.stability.eigenvalues[1].re));
    t.push("eig2_im", g(&|f| f.stability.eigenvalues[1].im));
    t.push("max_abs_eigenvalue", g(&|f| f.stability.max_abs));
    t.push("residual", g(&|f| f.residual));
    t.push("stable", Column::Bool(m.cells.iter().map(|c| c.stable()).collect()));
    t.push("n_gaits", Column::U64(m.cells.iter().map(|c| c.n_gaits as u64).collect()));
    t.push("reason", Column::Str(m.cells.iter().map(|c| c.gait.as_ref().err().map(|e| e.reason())).collect()));
    t
}

// The shared colour-blind-safe palette (plot.rs): bluish green, vermillion, blue, black.
pub const STABLE: Rgb = plot::GREEN;
pub const UNSTABLE: Rgb = plot::RED;
pub const ONLY_FIRST: Rgb = plot::BLUE;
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
            100.0 * stable_share(&m.cells)
        ),
    );
    h.cells = grid_rects(grid, |i| match &m.cells[i].gait {
        Ok(g) if g.stability.stable => STABLE,
        Ok(_) => UNSTABLE,
        Err(_) => NO_GAIT,
    });
    h.legend = vec![("stable".into(), STABLE), ("unstable".into(), UNSTABLE), ("no periodic gait".into(), NO_GAIT)];
    h
}

/// The touchdown angle of the periodic gait (paper 2, Fig. 5 for MD-SLIP).
pub fn theta_heatmap(grid: &Grid, m: &ModelMap) -> Heatmap {
    let thetas: Vec<f64> = m.cells.iter().filter_map(|c| c.gait.as_ref().ok().map(|g| g.control.theta_td)).collect();
    let (lo, hi) = thetas.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &t| (a.0.min(t), a.1.max(t)));
    let (lo, hi) = if lo.is_finite() { (lo, hi.max(lo + 1e-9)) } else { (0.0, 1.0) };
    let mut h = grid_frame(grid, format!("{}: touchdown angle of the periodic gait", m.kind.name()));
    h.cells = grid_rects(grid, |i| match &m.cells[i].gait {
        Ok(g) => plot::viridis((g.control.theta_td - lo) / (hi - lo)),
        Err(_) => NO_GAIT,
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
            100.0 * stable_share(&a.cells),
            100.0 * stable_share(&b.cells)
        ),
    );
    h.cells = grid_rects(grid, |i| match (a.cells[i].stable(), b.cells[i].stable()) {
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
pub fn write(dir: &Path, grid: &Grid, m: &ModelMap) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let name = m.kind.name();
    let t = table(m);
    let (csv, pq) = (dir.join(format!("{name}.csv")), dir.join(format!("{name}.parquet")));
    t.write_csv(&csv)?;
    t.write_parquet(&pq)?;
    let mut files = vec![csv, pq];
    files.extend(plot::save_heatmap(dir, &format!("{name}-stability"), &stability_heatmap(grid, m), (1000, 650))?);
    files.extend(plot::save_heatmap(dir, &format!("{name}-theta"), &theta_heatmap(grid, m), (1000, 650))?);
    Ok(files)
}

impl StabilityMapArgs {
    /// The study the flags describe.
    pub fn config(&self) -> Result<StabilityMapConfig> {
        Ok(StabilityMapConfig {
            kind: None,
            title: None,
            description: None,
            model: self.leg.model,
            versus: self.versus,
            k: self.leg.k,
            c: self.leg.c,
            rtol: self.leg.rtol,
            grid: self.grid.parse().map_err(|e: hoplab::params::ParamError| anyhow::anyhow!("--{e}"))?,
            z_min: self.z_min,
            z_max: self.z_max,
            vy_min: self.vy_min,
            vy_max: self.vy_max,
        })
    }
}

pub fn run(args: &StabilityMapArgs) -> Result<()> {
    run_config(&args.config()?, &args.out, args.threads, args.json)
}

/// The command's work for a config (flags or a scenario file).
pub fn run_config(config: &StabilityMapConfig, out: &Path, threads: Option<usize>, json: bool) -> Result<()> {
    let grid = config.grid().map_err(crate::args::flag_error)?;
    let (model, c, settings) =
        hoplab::study::gaits::leg(config.model, config.k, config.c, config.rtol).map_err(crate::args::flag_error)?;
    let kind = config.model;
    // Fail on an unwritable folder before the long computation.
    std::fs::create_dir_all(out).with_context(|| format!("--out {}: cannot create the folder", out.display()))?;
    let probe = out.join(".hoplab-write-test");
    std::fs::write(&probe, b"").with_context(|| format!("--out {}: the folder is not writable", out.display()))?;
    let _ = std::fs::remove_file(&probe);
    let options = Options::with_settings(settings);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads.unwrap_or(0)).build()?;
    let versus = match config.versus {
        Some(vk) => {
            let vc = hoplab::experiment::versus_c(vk, config.c);
            Some((vk, Model::new(vk, config.k, vc).map_err(|e| anyhow::anyhow!("--versus: {e}"))?, vc))
        }
        None => None,
    };
    let mut files = Vec::new();
    let mut maps = Vec::new();
    // Compute, write and report one model's map.
    let mut map_of = |kind: ModelKind, model: &Model, c: f64| -> Result<ModelMap> {
        let m = pool.install(|| compute(kind, model, c, &grid, &options))?;
        files.extend(write(out, &grid, &m)?);
        let (share, n) = (100.0 * stable_share(&m.cells), m.cells.len());
        if !json {
            outln!("{}: {share:.1}% of {n} cells stable ({:.2} s)", kind.name(), m.seconds);
        }
        maps.push(MapSummary { model: kind.name(), c, cells: n, stable_pct: share, seconds: m.seconds });
        Ok(m)
    };
    let first = map_of(kind, &model, c)?;
    if let Some((vk, vm, vc)) = versus {
        let second = map_of(vk, &vm, vc)?;
        let stem = format!("{}-vs-{}", kind.name(), vk.name());
        files.extend(plot::save_heatmap(out, &stem, &versus_heatmap(&grid, &first, &second), (1000, 650))?);
    }
    let summary = serde_json::json!({ "grid": grid, "maps": maps, "files": files });
    let text = serde_json::to_string_pretty(&summary)?;
    crate::sweep_store::write_atomic(&out.join("summary.json"), text.as_bytes())?;
    if json {
        outln!("{text}");
    } else {
        for f in files {
            outln!("  {}", f.display());
        }
    }
    Ok(())
}

//! Paper 2, Sect. 5's sweeps as files: Tables 4-6's rows (CSV, Parquet), tables.md,
//! summary.json and the failure maps; Table 7's rows, table7.md and summary.json.

use super::figure::*;
use super::output::{text, Output};
use crate::analysis::gaits::stability_map::Grid;
use crate::analysis::terrain::rough_terrain::RoughRow;
use crate::models::ModelKind;
use crate::study::deadbeat::{DeadbeatConfig, DeadbeatReport};
use crate::study::kinds::Kind;
use crate::study::rough_sweep::{RoughSweepConfig, RoughSweepReport};
use crate::study::{DirStore, Executor, Outcome};
use anyhow::Result;
use std::path::{Path, PathBuf};

/// Colour of a cell in the failure maps: terrains failed out of those run.
pub fn failure_map(kind: ModelKind, grid: &Grid, terrains: &[usize], rows: &[RoughRow]) -> Heatmap {
    let (dz, dv) = (
        (grid.z_max - grid.z_min) / (grid.nz.max(2) - 1) as f64,
        (grid.vy_max - grid.vy_min) / (grid.nvy.max(2) - 1) as f64,
    );
    let n = terrains.len() as f64;
    // (gait, terrains failed) per cell of this model.
    let mut per_cell = vec![(true, 0usize); grid.cells()];
    for r in rows.iter().filter(|r| r.model == kind) {
        let c = &mut per_cell[r.iz * grid.nvy + r.ivy];
        c.0 &= r.gait;
        c.1 += usize::from(r.failed_rough());
    }
    let mut cells = Vec::new();
    for iz in 0..grid.nz {
        for ivy in 0..grid.nvy {
            let (z, v) = (grid.z(iz), grid.vy(ivy));
            let (gait, failed) = per_cell[iz * grid.nvy + ivy];
            let colour = if gait { viridis(1.0 - failed as f64 / n) } else { Rgb(200, 200, 200) };
            cells.push((v - dv / 2.0, v + dv / 2.0, z - dz / 2.0, z + dz / 2.0, colour));
        }
    }
    Heatmap {
        title: format!("{kind}: terrains survived (of {})", terrains.len()),
        x_label: "apex speed ydot_a [sqrt(g r0)]".into(),
        y_label: "apex height z_a [r0]".into(),
        x_range: (grid.vy_min - dv / 2.0, grid.vy_max + dv / 2.0),
        y_range: (grid.z_min - dz / 2.0, grid.z_max + dz / 2.0),
        cells,
        legend: vec![("no flat-ground gait".into(), Rgb(200, 200, 200))],
        colorbar: Some(ColorBar { min: 0.0, max: n, label: "terrains finished".into() }),
    }
}

/// Writes a finished rough sweep into `dir`: rough-sweep.csv and .parquet, tables.md,
/// summary.json, one failure map per model; returns the files.
pub fn write_rough_sweep(out: &dyn Output, r: &RoughSweepReport, dir: &Path) -> Result<Vec<PathBuf>> {
    let mut files = out.table(&dir.join(Kind::RoughSweep.name()), &r.table())?;
    files.push(text(&dir.join("tables.md"), &r.markdown())?);
    files.push(text(&dir.join("summary.json"), &r.summary_json())?);
    let grid = &r.setup.grid;
    for kind in r.models() {
        let stem = format!("failure-map-{kind}");
        files.extend(out.heatmap(dir, &stem, &failure_map(kind, grid, &r.setup.terrains, &r.rows), (900, 650))?);
    }
    Ok(files)
}

/// Writes a finished deadbeat sweep into `dir`: deadbeat.csv and .parquet, table7.md,
/// summary.json; returns the files.
pub fn write_deadbeat(out: &dyn Output, r: &DeadbeatReport, dir: &Path) -> Result<Vec<PathBuf>> {
    let mut files = out.table(&dir.join(Kind::Deadbeat.name()), &r.table())?;
    files.push(text(&dir.join("table7.md"), &r.markdown())?);
    files.push(text(&dir.join("summary.json"), &r.summary_json())?);
    Ok(files)
}

/// Runs (or resumes) a rough sweep in `dir` on all cores and writes its files; None while chunks
/// are missing (`stop_after_chunks`: the interruption tests' hook).
pub fn rough_sweep(
    out: &dyn Output,
    config: &RoughSweepConfig,
    dir: &Path,
    stop_after_chunks: Option<usize>,
) -> Result<Option<(RoughSweepReport, Vec<PathBuf>)>> {
    let exec = Executor { resume: true, stop_after_chunks, ..Default::default() };
    let Outcome::Complete(r) = config.run(&exec, &DirStore::new(dir, Kind::RoughSweep.name()))? else {
        return Ok(None);
    };
    let files = write_rough_sweep(out, &r, dir)?;
    Ok(Some((r, files)))
}

/// Runs (or resumes) a deadbeat sweep in `dir` on all cores and writes its files.
pub fn deadbeat(
    out: &dyn Output,
    config: &DeadbeatConfig,
    dir: &Path,
    stop_after_chunks: Option<usize>,
) -> Result<Option<(DeadbeatReport, Vec<PathBuf>)>> {
    let exec = Executor { resume: true, stop_after_chunks, ..Default::default() };
    let Outcome::Complete(r) = config.run(&exec, &DirStore::new(dir, Kind::Deadbeat.name()))? else { return Ok(None) };
    let files = write_deadbeat(out, &r, dir)?;
    Ok(Some((r, files)))
}

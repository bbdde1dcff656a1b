//! `hoplab rough-sweep`: open-loop robustness on the seven terrains (paper 2, Sect. 5.1,
//! Tables 4-6). The flags fill `hoplab::study::rough_sweep::RoughSweepConfig`; the library runs
//! it; this file writes the Parquet table and the failure maps beside the library's files.

use crate::args::{flag_error, SweepArgs};
use crate::plot::{self, ColorBar, Heatmap};
use crate::table::TableFiles;
use anyhow::Result;
use clap::Args;
use hoplab::analysis::gaits::stability_map::Grid;
use hoplab::analysis::terrain::rough_terrain::RoughRow;
use hoplab::models::ModelKind;
use hoplab::study::rough_sweep::{RoughSweepConfig, RoughSweepReport};
use crate::plot::Rgb;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct RoughSweepArgs {
    #[command(flatten)]
    pub sweep: SweepArgs,
    /// Strides on flat ground after the terrain (Table 5; default: --steps).
    #[arg(long)]
    pub flat_steps: Option<usize>,
    /// Perturbation of the four extra runs per cell (+-EPS in z_a and in ydot_a) that make the
    /// robust verdict `fail_pct_robust` (hoplab's reading of Tables 4-6, independent of rounding);
    /// 0 runs none (the robust columns then read the plain run and the rest-length rule only).
    #[arg(long, default_value_t = 1e-6)]
    pub perturb: f64,
    /// Also run the sweep on N terrains drawn per paper terrain (Table 3's mean, variance and
    /// power, the 2x relation of 3, 5, 7, random phases of the same spectrum), and report each
    /// percentage's `ensemble: {mean, std, min, max}` and whether the paper's value is inside.
    #[arg(long, default_value_t = 0)]
    pub ensemble: u64,
    /// Seed of the ensemble's terrains: the same seed, the same numbers.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

impl RoughSweepArgs {
    /// The study the flags describe.
    pub fn config(&self) -> Result<RoughSweepConfig> {
        let a = &self.sweep;
        let mut c = RoughSweepConfig {
            models: a.models()?,
            grid: a.grid()?,
            steps: a.steps,
            k: a.k,
            c: a.c,
            rtol: a.rtol,
            flat_steps: self.flat_steps,
            perturb: self.perturb,
            ensemble: self.ensemble,
            seed: self.seed,
            chunk: a.chunk,
            ..Default::default()
        };
        if let Some(t) = a.terrains()? {
            c.terrains = t;
        }
        Ok(c)
    }
}

/// A finished sweep and the files written.
pub struct Finished {
    pub report: RoughSweepReport,
    pub files: Vec<PathBuf>,
}

/// Runs (or resumes, or merges) `config` into `run.out`; `None` when this shard is done but
/// others are missing.
pub fn execute(config: &RoughSweepConfig, run: &crate::sweep_store::Run) -> Result<Option<Finished>> {
    let units = config.units().map_err(flag_error)?;
    let Some(report) = run.study(units, config.chunk, |exec, store| config.run(exec, store))? else {
        return Ok(None);
    };
    let files = write_outputs(run.out, &report)?;
    Ok(Some(Finished { report, files }))
}

pub fn run(args: &RoughSweepArgs) -> Result<()> {
    let config = args.config()?;
    run_config(&config, &args.sweep.run("rough-sweep")?, args.sweep.json)
}

/// The command's work for a config (flags or a scenario file).
pub fn run_config(config: &RoughSweepConfig, run: &crate::sweep_store::Run, json: bool) -> Result<()> {
    let Some(f) = execute(config, run)? else {
        if json {
            crate::sweep_store::partial_json(run.out)?;
        }
        return Ok(());
    };
    if json {
        outln!("{}", serde_json::to_string_pretty(&f.report.json())?);
    } else {
        let r = &f.report;
        outln!("{}", hoplab::study::rough_sweep::tables_markdown(&r.models(), &r.setup.terrains, &r.summary));
        outln!("{}", r.ensemble_markdown);
        outln!("{} strides in {:.1} s (this run); files:", r.strides, r.seconds);
        crate::sweep_store::print_files(&f.files);
    }
    Ok(())
}

/// Colour of a cell in the failure maps: terrains failed out of those run.
fn failure_map(kind: ModelKind, grid: &Grid, terrains: &[usize], rows: &[RoughRow]) -> Heatmap {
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
            let colour = if gait { plot::viridis(1.0 - failed as f64 / n) } else { Rgb(200, 200, 200) };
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

fn write_outputs(dir: &Path, r: &RoughSweepReport) -> Result<Vec<PathBuf>> {
    let mut files = r.write(dir)?;
    let parquet = dir.join("rough-sweep.parquet");
    r.table().write_parquet(&parquet)?;
    files.insert(1, parquet);
    let grid = &r.setup.grid;
    for kind in r.models() {
        let stem = format!("failure-map-{kind}");
        files.extend(plot::save_heatmap(dir, &stem, &failure_map(kind, grid, &r.setup.terrains, &r.rows), (900, 650))?);
    }
    Ok(files)
}

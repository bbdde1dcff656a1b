//! `kind = "rough-sweep"`, `hoplab rough-sweep`, `hoplab.rough_sweep`: open-loop robustness on
//! the seven terrains (paper 2, Sect. 5.1, Tables 4-6). Every initial apex of the grid runs with
//! the control of its own flat-ground gait.

use super::columns::{Columns, Table};
use super::executor::{ChunkStore, Executor, Outcome, StudyError};
use super::grid::GridSize;
use super::sweep::{self, paper_column, CellRuns, SweepFields, SweepSetup, TerrainSet};
use crate::analysis::gaits::fixed_point::MdGait;
use crate::analysis::terrain::rough_terrain::{
    summarize, terrain_row_on, OpenLoopSpec, PerturbOn, Rates, RoughRow, Summary, PAPER_TABLE_4, PAPER_TABLE_5,
    PAPER_TABLE_6,
};
use crate::analysis::terrain::Height;
use crate::ground::Profile;
use crate::hybrid::lanes::Batch;
use crate::models::slip::SlipFamily;
use crate::models::ModelKind;
use crate::models::Stance;
use crate::params::ParamError;
use crate::study::kinds::Kind;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

mod tables;
pub use tables::*;

fn all_terrains() -> TerrainSet {
    TerrainSet((1..=7).collect())
}
fn perturb6() -> f64 {
    1e-6
}

/// Tables 4-6's sweep. Defaults are the paper's (Sect. 5.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoughSweepConfig {
    /// A scenario file's `kind`, `title` and `description` (the study ignores them).
    #[serde(default, skip_serializing)]
    pub kind: Option<String>,
    #[serde(default, skip_serializing)]
    pub title: Option<String>,
    #[serde(default, skip_serializing)]
    pub description: Option<String>,
    /// slip (c = 0), td-slip and md-slip (damping `c`).
    #[serde(default = "sweep::sweep_models")]
    pub models: Vec<ModelKind>,
    #[serde(default = "all_terrains")]
    pub terrains: TerrainSet,
    /// Initial conditions: z_a in [1.01, 2] by ydot_a in [0.032, 3.2] (paper: 100x100).
    #[serde(default = "sweep::grid100")]
    pub grid: GridSize,
    /// Strides on each terrain (paper: 1000).
    #[serde(default = "sweep::steps1000")]
    pub steps: usize,
    #[serde(default = "sweep::k36")]
    pub k: f64,
    #[serde(default = "sweep::c096")]
    pub c: f64,
    #[serde(default = "sweep::rtol10")]
    pub rtol: f64,
    /// Strides on flat ground after the terrain (Table 5; default: `steps`).
    #[serde(default)]
    pub flat_steps: Option<usize>,
    /// The +-eps of the four perturbed runs of the robust verdict; 0 runs none.
    #[serde(default = "perturb6")]
    pub perturb: f64,
    /// Where the perturbed runs run: `flat` (terrain 1, where the plain run starts on a fixed
    /// point of its own map; the default) or `all` (every terrain, the reading before).
    #[serde(default)]
    pub perturb_on: PerturbOn,
    /// Where the robust reading's rest-length rule measures an apex from: `datum` (z_a < 1, the
    /// default) or `ground` (z_a - h(y_a) < 1, the ground below the apex).
    #[serde(default)]
    pub rest_from: Height,
    /// Terrains drawn per paper terrain (0: none), and their seed.
    #[serde(default)]
    pub ensemble: u64,
    #[serde(default = "sweep::seed1")]
    pub seed: u64,
    /// Initial conditions per chunk.
    #[serde(default = "sweep::chunk50")]
    pub chunk: usize,
    /// The MD-SLIP gait each cell holds: `symmetric` (C0 = C1 = 0, the default) or `optimal`
    /// (eq. 43, as `hoplab optimize-gait`).
    #[serde(default)]
    pub md_gait: MdGait,
    /// TD-SLIP gaits' (theta_td, alpha) rounded to this precision (0: as solved, the default).
    #[serde(default)]
    pub td_precision: f64,
    /// Terrain profiles as data (`Profile`: harmonics, a table or spectral), run as terrains 8,
    /// 9, ... beside `terrains` (which may then be empty).
    #[serde(default)]
    pub terrain_profiles: Vec<Profile>,
}

impl Default for RoughSweepConfig {
    fn default() -> Self {
        Self {
            kind: None,
            title: None,
            description: None,
            models: sweep::sweep_models(),
            terrains: all_terrains(),
            grid: sweep::grid100(),
            steps: sweep::steps1000(),
            k: sweep::k36(),
            c: sweep::c096(),
            rtol: sweep::rtol10(),
            flat_steps: None,
            perturb: perturb6(),
            perturb_on: PerturbOn::default(),
            rest_from: Height::Datum,
            ensemble: 0,
            seed: 1,
            chunk: sweep::chunk50(),
            md_gait: MdGait::Symmetric,
            td_precision: 0.0,
            terrain_profiles: Vec::new(),
        }
    }
}

/// Checks the perturbation of the robust verdict.
pub fn check_perturb(e: f64) -> Result<f64, ParamError> {
    if e.is_finite() && (0.0..=1e-2).contains(&e) {
        Ok(e)
    } else {
        Err(ParamError::new("perturb", e, "give a perturbation in [0, 1e-2] (default 1e-6; 0 runs none)"))
    }
}

/// A finished sweep.
pub struct RoughSweepReport {
    pub setup: SweepSetup,
    pub rows: Vec<RoughRow>,
    pub summary: Summary,
    /// Strides run (terrain and flat continuation) over all rows.
    pub strides: usize,
    /// Seconds this run computed (chunks already in the store are merged, not recomputed).
    pub seconds: f64,
    /// With an ensemble: the summary as JSON with each entry's ensemble statistics.
    pub ensemble: Option<serde_json::Value>,
    /// The ensemble table (empty without an ensemble).
    pub ensemble_markdown: String,
    /// The readings the sweep ran under, for the report's heading.
    pub note: String,
}

impl super::Study for RoughSweepConfig {
    type Error = ParamError;
    fn plan(&self) -> Result<super::plan::Plan, ParamError> {
        let setup = self.validate()?;
        self.fields().plan(setup.models.len(), setup.terrains.len())
    }
}

impl RoughSweepConfig {
    fn fields(&self) -> SweepFields<'_> {
        SweepFields {
            models: &self.models,
            terrains: &self.terrains.0,
            grid: self.grid,
            steps: self.steps,
            k: self.k,
            c: self.c,
            rtol: self.rtol,
            chunk: self.chunk,
            md_gait: self.md_gait,
            td_precision: self.td_precision,
            profiles: &self.terrain_profiles,
            ensemble: self.ensemble,
            // The plain run and four perturbed ones, each `steps` on its terrain then
            // `flat_steps` on flat ground (rough_terrain::run_open_loop).
            run_strides: 5.0 * (self.steps as f64 + self.flat_steps.unwrap_or(self.steps) as f64),
        }
    }

    pub fn validate(&self) -> Result<SweepSetup, ParamError> {
        check_perturb(self.perturb)?;
        if self.flat_steps == Some(0) {
            return Err(ParamError::new("flat_steps", 0.0, "give at least one stride (default: steps)"));
        }
        self.fields().setup()
    }

    /// The parameters that define the result.
    pub fn manifest(&self, setup: &SweepSetup) -> serde_json::Value {
        let mut extra = serde_json::json!({
            "flat_steps": self.flat_steps.unwrap_or(self.steps),
            "perturb": self.perturb,
            "perturb_on": self.perturb_on,
        });
        if self.rest_from != Height::Datum {
            extra["rest_from"] = serde_json::json!(self.rest_from); // absent: today's rule
        }
        self.fields().manifest(setup, Kind::RoughSweep.name(), extra)
    }

    /// Units of work (model x cell): for a progress bar.
    pub fn units(&self) -> Result<usize, ParamError> {
        Ok(self.validate()?.units())
    }

    /// Runs (or resumes, or merges) the sweep in `store`; `Partial` when this shard is done but
    /// others are missing, or the run was stopped.
    pub fn run(&self, exec: &Executor, store: &dyn ChunkStore) -> Result<Outcome<RoughSweepReport>, StudyError> {
        let setup = self.validate()?;
        let exec = Executor { chunk: self.chunk, ..*exec };
        let terrains = setup.terrain_profiles()?;
        let options = setup.options();
        let run = OpenLoopSpec {
            steps: self.steps,
            flat_steps: self.flat_steps.unwrap_or(self.steps),
            perturb: self.perturb,
            perturb_on: self.perturb_on,
            rest_from: self.rest_from,
        };
        let manifest = self.manifest(&setup);
        // A chunk's cells of one model run as one lane batch: their gaits first, then every
        // (cell, terrain) run in a lane, the next run taking the lane when one ends.
        let compute = |profiles: &[(usize, Profile)], range: std::ops::Range<usize>, progress: &dyn Fn(usize)| {
            let mut rows = Vec::new();
            for (units, model) in setup.model_runs(range) {
                let runs = CellRuns::new(&setup, units, profiles.len(), |cell| cell.target, &options);
                let batch = Batch::with_mode(SlipFamily::of(model.leg()), model.lane_mode());
                let (out, _) = batch.run(runs.len(), |i, engine| {
                    let ((kind, model), cell, gait, t, last) = runs.run(i);
                    let (id, terrain) = &profiles[t];
                    let (options, run) = (&options, &run);
                    async move {
                        let row = terrain_row_on(engine, *kind, model, cell, gait, (*id, terrain), options, run).await;
                        if last {
                            progress(1); // one per cell, as its runs end
                        }
                        row
                    }
                });
                rows.extend(out);
            }
            rows
        };
        let t0 = std::time::Instant::now();
        let rows: Vec<RoughRow> =
            match exec.run_blocks(store, &manifest, setup.units(), |r, p| compute(&terrains, r, p))? {
                Outcome::Complete(rows) => rows,
                Outcome::Partial { present, total, stop } => return Ok(Outcome::Partial { present, total, stop }),
            };
        let seconds = t0.elapsed().as_secs_f64();
        let strides: usize = rows.iter().map(|r| r.steps_rough + r.steps_flat.unwrap_or(0)).sum();
        let kinds: Vec<ModelKind> = setup.models.iter().map(|m| m.0).collect();
        let summary = summarize(&kinds, &setup.terrains, &rows);
        let (mut ensemble, mut ensemble_markdown) = (None, String::new());
        if self.ensemble > 0 {
            let mut json = serde_json::to_value(&summary).map_err(|e| StudyError::Store(e.to_string()))?;
            let members =
                sweep::ensemble_members(&setup, &exec, store, &manifest, self.ensemble, self.seed, compute, |rows| {
                    serde_json::to_value(summarize(&kinds, &setup.terrains, rows)).unwrap_or_default()
                })?;
            sweep::ensemble_statistics(&setup, &members, self.seed, |k| k.contains("_pct"), paper_value, &mut json);
            let fields = [
                ("Table 4 (robust)", "fail_pct_robust"),
                ("Table 5 (robust)", "fail_after_flat_pct_robust"),
                ("Table 6 returned (robust)", "returned_pct_robust"),
            ];
            ensemble_markdown = sweep::ensemble_markdown(&setup, &json, &fields, |cell, f| cell[f].as_f64());
            ensemble = Some(json);
        }
        let note = setup.note(match self.rest_from {
            Height::Datum => None,
            Height::Ground => Some("the rest-length rule from the ground below (z_a - h(y_a) < 1)"),
        });
        Ok(Outcome::Complete(RoughSweepReport {
            setup,
            rows,
            summary,
            strides,
            seconds,
            ensemble,
            ensemble_markdown,
            note,
        }))
    }
}

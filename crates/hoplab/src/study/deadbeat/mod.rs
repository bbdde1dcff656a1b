//! `kind = "deadbeat"`, `hoplab deadbeat`, `hoplab.deadbeat`: closed-loop apex tracking on rough
//! terrain with the deadbeat controller of paper 2, Sect. 5.2 (Fig. 13, Table 7). The controller
//! inverts the flat-ground apex map at every apex.

use super::columns::{Columns, Table};
use super::executor::{ChunkStore, Executor, Outcome, StudyError};
use super::grid::GridSize;
use super::sweep::{self, paper_column, CellRuns, SweepFields, SweepSetup, TerrainSet};
use crate::analysis::gaits::fixed_point::MdGait;
use crate::analysis::terrain::deadbeat::{
    deadbeat_row_on, summarize, DeadbeatRow, Metrics, Stat, Summary, Tracking, PAPER_TABLE_7,
};
use crate::analysis::terrain::Height;
use crate::ground::Profile;
use crate::hybrid::lanes::Batch;
use crate::models::apex_map::Target;
use crate::models::slip::SlipFamily;
use crate::models::{ModelKind, Stance};
use crate::params::ParamError;
use crate::study::kinds::Kind;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

mod desired;
mod tables;
pub use desired::Desired;
pub use tables::*;

fn terrains2_7() -> TerrainSet {
    TerrainSet((2..=7).collect())
}

/// Table 7's sweep. Defaults are the paper's (Sect. 5.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeadbeatConfig {
    /// A scenario file's `kind`, `title` and `description` (the study ignores them).
    #[serde(default, skip_serializing)]
    pub kind: Option<String>,
    #[serde(default, skip_serializing)]
    pub title: Option<String>,
    #[serde(default, skip_serializing)]
    pub description: Option<String>,
    #[serde(default = "sweep::sweep_models")]
    pub models: Vec<ModelKind>,
    #[serde(default = "terrains2_7")]
    pub terrains: TerrainSet,
    #[serde(default = "sweep::grid100")]
    pub grid: GridSize,
    #[serde(default = "sweep::steps1000")]
    pub steps: usize,
    #[serde(default = "sweep::k36")]
    pub k: f64,
    #[serde(default = "sweep::c096")]
    pub c: f64,
    #[serde(default = "sweep::rtol10")]
    pub rtol: f64,
    #[serde(default)]
    pub desired: Desired,
    /// Terrains drawn per paper terrain (0: none), and their seed.
    #[serde(default)]
    pub ensemble: u64,
    #[serde(default = "sweep::seed1")]
    pub seed: u64,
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
    /// Where the controller measures its state's and target's apex heights from, and Table 7's
    /// main entries with it: `datum` (terrain-blind, as the paper's controller; the default) or
    /// `ground` (terrain-aware: the height above the ground below the apex).
    #[serde(default)]
    pub apex_height: Height,
}

impl Default for DeadbeatConfig {
    fn default() -> Self {
        Self {
            kind: None,
            title: None,
            description: None,
            models: sweep::sweep_models(),
            terrains: terrains2_7(),
            grid: sweep::grid100(),
            steps: sweep::steps1000(),
            k: sweep::k36(),
            c: sweep::c096(),
            rtol: sweep::rtol10(),
            desired: Desired::Initial,
            ensemble: 0,
            seed: 1,
            chunk: sweep::chunk50(),
            md_gait: MdGait::Symmetric,
            td_precision: 0.0,
            terrain_profiles: Vec::new(),
            apex_height: Height::Datum,
        }
    }
}

/// A finished deadbeat sweep.
pub struct DeadbeatReport {
    pub setup: SweepSetup,
    pub desired: Desired,
    pub steps: usize,
    pub rows: Vec<DeadbeatRow>,
    pub summary: Summary,
    pub seconds: f64,
    /// With an ensemble: the summary as JSON with each entry's ensemble statistics.
    pub ensemble: Option<serde_json::Value>,
    pub ensemble_markdown: String,
    /// The readings the sweep ran under, for the report's heading.
    pub note: String,
}

impl super::Study for DeadbeatConfig {
    type Error = ParamError;
    fn plan(&self) -> Result<super::plan::Plan, ParamError> {
        let setup = self.validate()?;
        self.fields().plan(setup.models.len(), setup.terrains.len())
    }
}

impl DeadbeatConfig {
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
            // Each step's control solve evaluates up to about 100 strides (Newton with line
            // search and Jacobians: controllers::deadbeat).
            run_strides: 100.0 * self.steps as f64,
        }
    }
    pub fn validate(&self) -> Result<SweepSetup, ParamError> {
        self.fields().setup()
    }
    pub fn manifest(&self, setup: &SweepSetup) -> serde_json::Value {
        let mut extra = serde_json::json!({ "desired": self.desired.to_string() });
        if self.apex_height != Height::Datum {
            extra["apex_height"] = serde_json::json!(self.apex_height); // absent: today's controller
        }
        self.fields().manifest(setup, Kind::Deadbeat.name(), extra)
    }
    pub fn units(&self) -> Result<usize, ParamError> {
        Ok(self.validate()?.units())
    }

    /// Runs (or resumes, or merges) the sweep in `store`.
    pub fn run(&self, exec: &Executor, store: &dyn ChunkStore) -> Result<Outcome<DeadbeatReport>, StudyError> {
        let setup = self.validate()?;
        let exec = Executor { chunk: self.chunk, ..*exec };
        let terrains = setup.terrain_profiles()?;
        let options = setup.options();
        let manifest = self.manifest(&setup);
        let (steps, fixed, sense) = (self.steps, self.desired.fixed(), self.apex_height);
        // A chunk's (cell, terrain) runs of one model run as one lane batch, each cell's gait
        // searched once (as the rough sweep's): runs, not cells, refill the lanes.
        let compute = |profiles: &[(usize, Profile)], range: std::ops::Range<usize>, progress: &dyn Fn(usize)| {
            let mut rows = Vec::new();
            for (units, model) in setup.model_runs(range) {
                let runs = CellRuns::new(&setup, units, profiles.len(), |cell| fixed.unwrap_or(cell.target), &options);
                let batch = Batch::with_mode(SlipFamily::of(model.leg()), model.lane_mode());
                let (out, _) = batch.run(runs.len(), |i, engine| {
                    let ((kind, model), cell, gait, t, last) = runs.run(i);
                    let (id, terrain) = &profiles[t];
                    let options = &options;
                    async move {
                        let terrain = (*id, terrain);
                        let row =
                            deadbeat_row_on(engine, *kind, model, cell, gait, terrain, options, steps, fixed, sense)
                                .await;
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
        let rows: Vec<DeadbeatRow> =
            match exec.run_blocks(store, &manifest, setup.units(), |r, p| compute(&terrains, r, p))? {
                Outcome::Complete(rows) => rows,
                Outcome::Partial { present, total, stop } => return Ok(Outcome::Partial { present, total, stop }),
            };
        let seconds = t0.elapsed().as_secs_f64();
        let kinds: Vec<ModelKind> = setup.models.iter().map(|m| m.0).collect();
        let summary = summarize(&kinds, &setup.terrains, &rows, sense);
        let (mut ensemble, mut ensemble_markdown) = (None, String::new());
        if self.ensemble > 0 {
            let mut json = serde_json::to_value(&summary).map_err(|e| StudyError::Store(e.to_string()))?;
            let members =
                sweep::ensemble_members(&setup, &exec, store, &manifest, self.ensemble, self.seed, compute, |rows| {
                    flat_table7(&summarize(&kinds, &setup.terrains, rows, sense))
                })?;
            sweep::ensemble_statistics(&setup, &members, self.seed, |k| k.starts_with("p_"), paper_value, &mut json);
            let fields = [("P_z mean", "p_z_mean"), ("P_ydot mean", "p_ydot_mean"), ("P_a mean", "p_a_mean")];
            ensemble_markdown = sweep::ensemble_markdown(&setup, &json, &fields, |cell, f| {
                let (metric, _) = f.rsplit_once('_')?;
                cell[metric]["mean"].as_f64()
            });
            ensemble = Some(json);
        }
        let note = setup.note(match sense {
            Height::Datum => None,
            Height::Ground => Some(
                "a terrain-aware controller (state, target and Table 7's entries: apex heights above the ground below)",
            ),
        });
        Ok(Outcome::Complete(DeadbeatReport {
            note,
            setup,
            desired: self.desired,
            steps: self.steps,
            rows,
            summary,
            seconds,
            ensemble,
            ensemble_markdown,
        }))
    }
}

//! `kind = "deadbeat"`, `hoplab deadbeat`, `hoplab.deadbeat`: closed-loop apex tracking on rough
//! terrain with the deadbeat controller of paper 2, Sect. 5.2 (Fig. 13, Table 7). The controller
//! inverts the flat-ground apex map at every apex.

use super::columns::{Columns, Table};
use super::executor::{write_atomic, ChunkStore, Executor, Outcome, StudyError};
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
use std::path::{Path, PathBuf};

/// Which apex each run tracks: `initial` (every cell's apex is its run's start and desired
/// apex; hoplab's reading of Table 7) or `Z,VY` (every run starts at its cell and tracks this
/// one apex, e.g. Fig. 14's `1.5,3.2`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum Desired {
    #[default]
    Initial,
    Fixed(Target),
}

impl Desired {
    pub fn fixed(self) -> Option<Target> {
        match self {
            Desired::Initial => None,
            Desired::Fixed(t) => Some(t),
        }
    }
}

impl std::str::FromStr for Desired {
    type Err = ParamError;
    /// `"initial"`, or `"Z,VY"` with both positive and finite.
    fn from_str(text: &str) -> Result<Self, ParamError> {
        if text == "initial" {
            return Ok(Desired::Initial);
        }
        let bad = || {
            ParamError::choice(
                "desired",
                format!(
                    "{text:?}: give \"initial\" or \"Z,VY\" with both positive and finite, for example \"1.5,3.2\""
                ),
            )
        };
        let (z, vy) = text.split_once(',').ok_or_else(bad)?;
        let (z, vy): (f64, f64) = (z.trim().parse().map_err(|_| bad())?, vy.trim().parse().map_err(|_| bad())?);
        if !(z > 0.0 && vy > 0.0 && z.is_finite() && vy.is_finite()) {
            return Err(bad());
        }
        Ok(Desired::Fixed(Target { z, vy }))
    }
}

impl TryFrom<String> for Desired {
    type Error = ParamError;
    fn try_from(s: String) -> Result<Self, ParamError> {
        s.parse()
    }
}

impl std::fmt::Display for Desired {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Desired::Initial => f.write_str("initial"),
            Desired::Fixed(t) => write!(f, "{},{}", t.z, t.vy),
        }
    }
}

impl From<Desired> for String {
    fn from(d: Desired) -> String {
        d.to_string()
    }
}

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
                Outcome::Partial { present, total } => return Ok(Outcome::Partial { present, total }),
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

/// One member's Table 7 flattened for the ensemble statistics: `p_z_mean`, `p_z_std`, ... per
/// model and terrain.
fn flat_table7(s: &Summary) -> serde_json::Value {
    let mut out = serde_json::Map::new();
    for ((model, t), r) in &s.0 {
        let mut o = serde_json::Map::new();
        for (name, st) in [("p_z", r.p_z), ("p_ydot", r.p_ydot), ("p_a", r.p_a)] {
            o.insert(format!("{name}_mean"), st.mean.into());
            o.insert(format!("{name}_std"), st.std.into());
        }
        o.insert("runs".into(), r.runs.into());
        o.insert("falls".into(), r.falls.into());
        let m = out.entry(model.name()).or_insert_with(|| serde_json::Map::new().into());
        if let Some(m) = m.as_object_mut() {
            m.insert(t.to_string(), o.into());
        }
    }
    out.into()
}

/// The paper's Table 7 value of a flattened field (`p_a_mean`, ...).
fn paper_value(kind: ModelKind, terrain: usize, field: &str) -> Option<f64> {
    let metric = ["p_z", "p_ydot", "p_a"]
        .iter()
        .position(|m| field.strip_prefix(m).is_some_and(|r| r == "_mean" || r == "_std"))?;
    let (mean, std) = PAPER_TABLE_7[paper_column(kind)?][metric].get(terrain.checked_sub(2)?)?;
    Some(if field.ends_with("_mean") { *mean } else { *std })
}

impl DeadbeatReport {
    pub fn models(&self) -> Vec<ModelKind> {
        self.setup.models.iter().map(|m| m.0).collect()
    }

    /// The rows as columns (`deadbeat.csv`, `.parquet`, Python's arrays).
    pub fn table(&self) -> Table {
        Columns::of(&self.rows)
            .str("model", |r| Some(r.model.to_string()))
            .u64("terrain", |r| r.terrain)
            .u64("iz", |r| r.iz)
            .u64("ivy", |r| r.ivy)
            .f64("z", |r| Some(r.z))
            .f64("vy", |r| Some(r.vy))
            .bool("gait", |r| r.gait)
            .u64("steps", |r| r.steps)
            .str("fall", |r| r.fall.map(|f| f.to_string()))
            .f64("p_z", |r| r.p_z)
            .f64("p_ydot", |r| r.p_ydot)
            .f64("p_a", |r| r.p_a)
            .f64("p_z_ground", |r| r.p_z_ground)
            .f64("p_a_ground", |r| r.p_a_ground)
            .f64("evaluations_per_step", |r| r.evaluations_per_step)
            .table()
    }

    /// `summary.json`: Table 7 by model and terrain (with the ensemble's statistics), every
    /// object's keys in text order.
    pub fn summary_json(&self) -> String {
        let json = match &self.ensemble {
            Some(json) => json.clone(),
            None => serde_json::to_value(&self.summary).unwrap_or_default(),
        };
        serde_json::to_string_pretty(&json).unwrap_or_default()
    }

    /// `table7.md`.
    pub fn markdown(&self) -> String {
        let g = &self.setup.grid;
        let mut md = format!(
            "# Deadbeat control on rough terrain (paper 2, Sect. 5.2)\n\n{} x {} cells, {} strides per run, {}, desired apex: {}; the run that wrote this file took {:.1} s (chunks already on disk are merged, not recomputed).\n\n{}",
            g.nz,
            g.nvy,
            self.steps,
            self.note,
            match self.desired {
                Desired::Initial => "each cell's own (the run starts on its flat-ground gait)".to_string(),
                Desired::Fixed(t) => format!("z_a = {}, ydot_a = {} for every cell (each run starts at its cell)", t.z, t.vy),
            },
            self.seconds,
            table7_markdown(&self.models(), &self.setup.terrains, &self.summary)
        );
        md.push_str(&self.ensemble_markdown);
        md
    }

    /// Writes `deadbeat.csv`, `table7.md` and `summary.json` into `dir`; returns their paths.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let files = [
            ("deadbeat.csv", self.table().to_csv()),
            ("table7.md", self.markdown().into_bytes()),
            ("summary.json", self.summary_json().into_bytes()),
        ];
        files
            .into_iter()
            .map(|(name, bytes)| {
                let p = dir.join(name);
                write_atomic(&p, &bytes).map(|_| p)
            })
            .collect()
    }
}

/// A markdown table's head: the `lead` columns, one per terrain, then the `extra` columns.
fn terrain_head(lead: &[&str], terrains: &[usize], extra: &[&str]) -> String {
    let names: Vec<String> = lead
        .iter()
        .map(|s| s.to_string())
        .chain(terrains.iter().map(|t| format!("terrain {t}")))
        .chain(extra.iter().map(|s| s.to_string()))
        .collect();
    format!("| {} |\n|{}\n", names.join(" | "), "---|".repeat(names.len()))
}

/// Table 7 as markdown: "ours mean ± std / paper mean ± std" per model, metric and terrain.
pub fn table7_markdown(models: &[ModelKind], terrains: &[usize], s: &Summary) -> String {
    let mut md = String::from("**Table 7: tracking error [%] of the apex states, mean ± std (hoplab / paper)**\n\n");
    md.push_str(&terrain_head(&["model", "metric"], terrains, &[]));
    let g3 = |v: f64| format!("{v:.3}");
    for &kind in models {
        let col = paper_column(kind);
        for (mi, (name, get)) in [
            ("P_z", (|t: &Tracking| t.p_z) as fn(&Tracking) -> Stat),
            ("P_ydot", |t: &Tracking| t.p_ydot),
            ("P_a", |t: &Tracking| t.p_a),
        ]
        .into_iter()
        .enumerate()
        {
            let _ = write!(md, "| {kind} | {name} |");
            for &t in terrains {
                let ours = get(&s[(kind, t)]);
                let paper = match (col, t) {
                    (Some(c), 2..=7) => {
                        let (m, sd) = PAPER_TABLE_7[c][mi][t - 2];
                        format!("{m} ± {sd}")
                    }
                    _ => "-".into(),
                };
                let _ = write!(md, " {} ± {} / {paper} |", g3(ours.mean), g3(ours.std));
            }
            md.push('\n');
        }
    }
    md.push_str(&readings_markdown(models, terrains, s));
    md.push_str("\nRuns per cell: those with a flat-ground gait that finished every stride; falls and cells without a gait are counted apart:\n\n| model | terrain | runs | falls | no gait |\n|---|---|---|---|---|\n");
    for &kind in models {
        for &t in terrains {
            let r = &s[(kind, t)];
            let _ = writeln!(md, "| {kind} | {t} | {} | {} | {} |", r.runs, r.falls, r.no_gait);
        }
    }
    md
}

/// Mean P_z and P_a under each reading of eq. 44 (apex height from the datum or from the ground
/// below; fallen runs excluded or included), with the terrain of the lowest error: the paper's
/// Table 7 has terrain 6 lowest for every model and metric.
pub fn readings_markdown(models: &[ModelKind], terrains: &[usize], s: &Summary) -> String {
    let mut md = String::from("\n**Readings of Table 7: mean P_z / mean P_a [%] per terrain, and the terrain where P_a is lowest (paper: terrain 6 for every model)**\n\n");
    md.push_str(&terrain_head(&["model", "reading"], terrains, &["lowest P_a"]));
    type Pick = fn(&Tracking) -> Metrics;
    let readings: [(&str, Pick); 4] = [
        ("datum, falls excluded", |t| {
            t.readings.datum.unwrap_or(Metrics { p_z: t.p_z, p_ydot: t.p_ydot, p_a: t.p_a, runs: t.runs })
        }),
        ("ground below, falls excluded", |t| t.readings.ground),
        ("datum, falls included", |t| t.readings.datum_with_falls),
        ("ground below, falls included", |t| t.readings.ground_with_falls),
    ];
    let lowest = |vals: &[(usize, f64)]| {
        vals.iter()
            .filter(|v| v.1.is_finite())
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or("-".into(), |v| v.0.to_string())
    };
    for &kind in models {
        if let Some(c) = paper_column(kind) {
            let _ = write!(md, "| {kind} | paper |");
            let vals: Vec<(usize, f64)> =
                terrains.iter().filter(|t| (2..=7).contains(*t)).map(|&t| (t, PAPER_TABLE_7[c][2][t - 2].0)).collect();
            for &t in terrains {
                match t {
                    2..=7 => {
                        let _ = write!(md, " {} / {} |", PAPER_TABLE_7[c][0][t - 2].0, PAPER_TABLE_7[c][2][t - 2].0);
                    }
                    _ => md.push_str(" - |"),
                }
            }
            let _ = writeln!(md, " {} |", lowest(&vals));
        }
        for (name, pick) in readings {
            let _ = write!(md, "| {kind} | {name} |");
            let mut vals = Vec::new();
            for &t in terrains {
                let m = pick(&s[(kind, t)]);
                vals.push((t, m.p_a.mean));
                let _ = write!(md, " {:.3} / {:.3} |", m.p_z.mean, m.p_a.mean);
            }
            let _ = writeln!(md, " {} |", lowest(&vals));
        }
    }
    md
}

//! What paper 2's Sect. 5 sweeps share (`rough-sweep`, Tables 4-6; `deadbeat`, Table 7): the
//! models, terrains and apex grid as types, the validated set-up, the cell schedule (models
//! outer, grid cells inner), the manifest that defines a result, and terrain ensembles.

use super::executor::{Executor, StudyError};
use super::grid::GridSize;
use super::plan::{self, Plan};
use crate::analysis::gaits::fixed_point::{FixedPoint, FixedPointError, MdGait, Options};
use crate::analysis::gaits::stability_map::Grid;
use crate::analysis::terrain::rough_terrain::{gait_for, Cell};
use crate::experiment;
use crate::ground::Profile;
use crate::models::apex_map::Target;
use crate::models::{Model, ModelKind};
use crate::params::ParamError;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};
use std::fmt::Write as _;

/// Terrains of paper 2 (Fig. 11, Table 3) by number: "1-7", "2,3,5" or "4" (or a list).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "TerrainText", into = "String")]
pub struct TerrainSet(pub Vec<usize>);

#[derive(Deserialize)]
#[serde(untagged)]
enum TerrainText {
    Text(String),
    List(Vec<usize>),
}

impl TryFrom<TerrainText> for TerrainSet {
    type Error = ParamError;
    fn try_from(t: TerrainText) -> Result<Self, ParamError> {
        match t {
            TerrainText::Text(s) => s.parse(),
            TerrainText::List(v) if v.is_empty() => Ok(TerrainSet(v)), // profiles alone
            TerrainText::List(v) => {
                let text = v.iter().map(|t| t.to_string()).collect::<Vec<_>>().join(",");
                text.parse()
            }
        }
    }
}

impl std::str::FromStr for TerrainSet {
    type Err = ParamError;
    fn from_str(s: &str) -> Result<Self, ParamError> {
        experiment::terrains(s).map(TerrainSet)
    }
}

impl From<TerrainSet> for String {
    fn from(t: TerrainSet) -> String {
        t.0.iter().map(|t| t.to_string()).collect::<Vec<_>>().join(",")
    }
}

/// The models of Sect. 5's sweeps.
pub const SWEEP_MODELS: [ModelKind; 3] = [ModelKind::Slip, ModelKind::TdSlip, ModelKind::MdSlip];

pub(crate) fn sweep_models() -> Vec<ModelKind> {
    SWEEP_MODELS.to_vec()
}
pub(crate) fn grid100() -> GridSize {
    GridSize { nz: 100, nvy: 100 }
}
pub(crate) fn steps1000() -> usize {
    1000
}
pub(crate) fn k36() -> f64 {
    experiment::DEFAULT_K
}
pub(crate) fn c096() -> f64 {
    0.96
}
pub(crate) fn rtol10() -> f64 {
    1e-10
}
pub(crate) fn chunk50() -> usize {
    50
}
pub(crate) fn seed1() -> u64 {
    1
}

/// The column of a model in paper 2's Tables 4-7.
pub fn paper_column(kind: ModelKind) -> Option<usize> {
    SWEEP_MODELS.iter().position(|&m| m == kind)
}

/// A validated sweep set-up.
#[derive(Debug, Clone)]
pub struct SweepSetup {
    pub models: Vec<(ModelKind, Model)>,
    pub terrains: Vec<usize>,
    pub grid: Grid,
    pub settings: crate::hybrid::Settings,
    pub md_gait: MdGait,
    /// The control precision of the TD-SLIP gaits (0: as solved).
    pub td_precision: f64,
    /// Terrain profiles given as data, numbered `FIRST_PROFILE_TERRAIN`, ... in `terrains`.
    pub profiles: Vec<Profile>,
}

/// The number of the first terrain profile given as data (after paper 2's terrains 1-7).
pub const FIRST_PROFILE_TERRAIN: usize = 8;

/// The fields every sweep has, borrowed from its config.
pub struct SweepFields<'a> {
    pub models: &'a [ModelKind],
    pub terrains: &'a [usize],
    pub grid: GridSize,
    pub steps: usize,
    pub k: f64,
    pub c: f64,
    pub rtol: f64,
    pub chunk: usize,
    pub md_gait: MdGait,
    pub td_precision: f64,
    /// Terrain profiles as data (terrains 8, 9, ... of the sweep).
    pub profiles: &'a [Profile],
    /// Terrain ensemble members per paper terrain (0: none).
    pub ensemble: u64,
    /// The most strides one (cell, terrain) run evaluates, for the plan.
    pub run_strides: f64,
}

impl SweepFields<'_> {
    /// The checks every sweep makes, naming the field.
    pub fn setup(&self) -> Result<SweepSetup, ParamError> {
        if self.models.is_empty() {
            return Err(ParamError::choice("models", "give at least one model"));
        }
        let mut models: Vec<(ModelKind, Model)> = Vec::new();
        for &kind in self.models {
            if !SWEEP_MODELS.contains(&kind) {
                return Err(ParamError::choice(
                    "models",
                    format!("{kind} is not one of slip, td-slip, md-slip (the models of paper 2, Sect. 5)"),
                ));
            }
            if !models.iter().any(|m| m.0 == kind) {
                models.push((kind, experiment::sweep_model(kind, self.k, self.c)?));
            }
        }
        let settings = experiment::settings(self.rtol)?;
        if self.steps == 0 {
            return Err(ParamError::new("steps", 0.0, "give at least one stride (paper: 1000)"));
        }
        if self.chunk == 0 {
            return Err(ParamError::new("chunk", 0.0, "give at least one initial condition per chunk"));
        }
        let grid = crate::analysis::terrain::rough_terrain::paper_grid(self.grid.nz, self.grid.nvy);
        for (i, p) in self.profiles.iter().enumerate() {
            p.validate().map_err(|e| ParamError {
                why: format!("terrain profile {} ({}): {}", i + 1, e.field, e.why),
                field: "terrain_profiles",
                ..e
            })?;
        }
        if self.ensemble > 0 && !self.profiles.is_empty() {
            return Err(ParamError::choice(
                "ensemble",
                "an ensemble redraws paper 2's terrains; run terrain profiles without it",
            ));
        }
        let mut terrains = self.terrains.to_vec();
        terrains.extend((0..self.profiles.len()).map(|i| FIRST_PROFILE_TERRAIN + i));
        if terrains.is_empty() {
            return Err(ParamError::choice("terrains", "give at least one terrain (paper 2's 1-7 or a profile)"));
        }
        if !(self.td_precision.is_finite() && (0.0..=1e-2).contains(&self.td_precision)) {
            return Err(ParamError::new(
                "td_precision",
                self.td_precision,
                "give a control precision in [0, 1e-2] rad (0: as solved)",
            ));
        }
        self.plan(models.len(), terrains.len())?;
        let (md_gait, td_precision, profiles) = (self.md_gait, self.td_precision, self.profiles.to_vec());
        Ok(SweepSetup { models, terrains, grid, settings, md_gait, td_precision, profiles })
    }

    /// The sweep's bound: every (model, cell) a gait search, then on each terrain (and each
    /// ensemble member) a run of at most `run_strides` strides. The field named is the one
    /// furthest past the paper's (grid 100x100, 1000 strides, no ensemble).
    pub(crate) fn plan(&self, models: usize, terrains: usize) -> Result<Plan, ParamError> {
        let cells = self.grid.cells() as f64;
        let units = models * self.grid.cells();
        let runs = terrains as f64 * (1.0 + self.ensemble as f64);
        let factors = [
            ("steps", self.steps as f64, self.steps as f64 / 1000.0),
            ("grid", cells, cells / 1e4),
            ("ensemble", self.ensemble as f64, 1.0 + self.ensemble as f64),
        ];
        let (field, value, _) = factors.into_iter().fold(factors[0], |a, b| if b.2 > a.2 { b } else { a });
        Plan::units(units)
            .work(field, value, units as f64 * plan::GAIT_SEARCH, "the gait searches")?
            .work(field, value, units as f64 * runs * self.run_strides, "the sweep")?
            // An ensemble member's rows are summarised and dropped before the next member runs.
            .memory(field, value, units as f64 * terrains as f64 * plan::ROW_BYTES, "the sweep's rows")
    }

    /// The parameters that define a sweep's result (a resumed or merged run must match them),
    /// plus `extra`.
    pub fn manifest(&self, setup: &SweepSetup, command: &str, extra: Value) -> Value {
        let mut manifest = serde_json::json!({
            "command": command,
            "hoplab": env!("CARGO_PKG_VERSION"),
            "models": setup.models.iter().map(|m| m.0.name()).collect::<Vec<_>>(),
            "terrains": setup.terrains,
            "grid": setup.grid,
            "steps": self.steps,
            "k": self.k,
            "c": self.c,
            "rtol": self.rtol,
            "chunk": self.chunk,
        });
        if !self.profiles.is_empty() {
            manifest["terrain_profiles"] = serde_json::json!(self.profiles); // the data, not a path
        }
        if self.td_precision > 0.0 {
            manifest["td_precision"] = serde_json::json!(self.td_precision);
        }
        if self.md_gait != MdGait::Symmetric {
            manifest["md_gait"] = serde_json::json!(self.md_gait); // absent: today's gait, so old stores resume
        }
        if let (Some(m), Some(e)) = (manifest.as_object_mut(), extra.as_object()) {
            m.extend(e.clone());
        }
        manifest
    }
}

impl SweepSetup {
    /// The readings of the sweep, for its report's heading: the MD-SLIP gait, TD-SLIP's control
    /// precision, the study's own `reading` and what the terrains given as data are.
    pub fn note(&self, reading: Option<&str>) -> String {
        let has = |kind: ModelKind| self.models.iter().any(|m| m.0 == kind);
        let mut parts: Vec<String> = Vec::new();
        if has(ModelKind::MdSlip) {
            parts.push(match self.md_gait {
                MdGait::Symmetric => "MD-SLIP on its symmetric gaits (C0 = C1 = 0)".into(),
                MdGait::Optimal => "MD-SLIP on eq. 43's gaits (`--md-gait optimal`)".into(),
            });
        }
        if self.td_precision > 0.0 && has(ModelKind::TdSlip) {
            parts.push(format!("TD-SLIP controls rounded to {:e}", self.td_precision));
        }
        parts.extend(reading.map(str::to_string));
        let mut note = parts.join("; ");
        for (i, p) in self.profiles.iter().enumerate() {
            let (mean, var, power) = p.moments();
            let _ = write!(
                note,
                "{}terrain {}: profile {} (mean {mean:.5}, variance {var:.5}, average power {power:.5})",
                if note.is_empty() { "" } else { "; " },
                FIRST_PROFILE_TERRAIN + i,
                i + 1
            );
        }
        if note.is_empty() {
            note.push_str("default readings");
        }
        note
    }
    /// The gait searches of the sweep's cells: its tolerance and MD-SLIP gait.
    pub fn options(&self) -> Options {
        Options { md_gait: self.md_gait, td_precision: self.td_precision, ..Options::with_settings(self.settings) }
    }
    /// The terrains of the sweep, by number: paper 2's 1-7, then the profiles given as data.
    pub fn terrain_profiles(&self) -> Result<Vec<(usize, Profile)>, ParamError> {
        self.terrains
            .iter()
            .map(|&i| match i.checked_sub(FIRST_PROFILE_TERRAIN) {
                Some(j) => self.profiles.get(j).map(|p| (i, p.clone())).ok_or_else(|| {
                    ParamError::choice(
                        "terrains",
                        format!("terrain {i} is a profile given as data; give {} profile(s)", j + 1),
                    )
                }),
                None => Profile::paper(i).map(|p| (i, p)),
            })
            .collect()
    }
    /// Units of work: every model at every grid cell.
    pub fn units(&self) -> usize {
        self.models.len() * self.grid.cells()
    }
    /// Unit `u` of the sweep (models outer, grid cells inner): the model and its cell.
    pub fn unit(&self, u: usize) -> (&(ModelKind, Model), Cell) {
        let cells = self.grid.cells();
        let cell = u % cells;
        let (iz, ivy) = (cell / self.grid.nvy, cell % self.grid.nvy);
        let target = Target { z: self.grid.z(iz), vy: self.grid.vy(ivy) };
        (&self.models[u / cells], Cell { iz, ivy, target })
    }
    /// The units of `range` split into runs of one model each (a lane batch integrates one
    /// model's stances), in unit order.
    pub fn model_runs(&self, range: std::ops::Range<usize>) -> Vec<(std::ops::Range<usize>, &Model)> {
        let cells = self.grid.cells().max(1);
        let mut out = Vec::new();
        let mut u = range.start;
        while u < range.end {
            let end = ((u / cells + 1) * cells).min(range.end);
            out.push((u..end, &self.models[u / cells].1));
            u = end;
        }
        out
    }
}

/// One model's cells of a chunk as the runs a lane batch takes: (cell, terrain) pairs in cell
/// order, each cell's flat-ground gait searched once, before its runs are queued.
pub struct CellRuns<'a> {
    cells: Vec<(&'a (ModelKind, Model), Cell)>,
    gaits: Vec<Result<FixedPoint, FixedPointError>>,
    terrains: usize,
}

/// Run `i` of [`CellRuns`]: its model, cell, gait, the index of its terrain, and whether it is
/// its cell's last run (one progress tick per cell).
pub type CellRun<'r, 'a> = (&'a (ModelKind, Model), Cell, &'r Result<FixedPoint, FixedPointError>, usize, bool);

impl<'a> CellRuns<'a> {
    /// The cells of `units` on `terrains` terrains; `desired(cell)` is the apex whose gait the
    /// cell's runs start from.
    pub fn new(
        setup: &'a SweepSetup,
        units: std::ops::Range<usize>,
        terrains: usize,
        desired: impl Fn(&Cell) -> Target,
        options: &Options,
    ) -> Self {
        let cells: Vec<_> = units.map(|u| setup.unit(u)).collect();
        let gaits = cells.iter().map(|((_, model), cell)| gait_for(model, desired(cell), options)).collect();
        Self { cells, gaits, terrains }
    }
    pub fn len(&self) -> usize {
        self.cells.len() * self.terrains
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    pub fn run(&self, i: usize) -> CellRun<'_, 'a> {
        let (c, t) = (i / self.terrains, i % self.terrains);
        (self.cells[c].0, self.cells[c].1, &self.gaits[c], t, t + 1 == self.terrains)
    }
}

/// Runs the sweep's units on each of `n` terrain ensembles (seeded by `seed`: Table 3's mean,
/// variance and power, random phases, `Profile::paper_ensemble`) and returns each member's
/// summary (model -> terrain -> object of numbers). Each finished member is kept in the store
/// as `ensemble/seed-S-member-M.json` beside the manifest; a resumed run reads it back.
#[allow(clippy::too_many_arguments)]
pub fn ensemble_members<R: Send>(
    setup: &SweepSetup,
    exec: &Executor,
    store: &dyn super::executor::ChunkStore,
    manifest: &Value,
    n: u64,
    seed: u64,
    compute: impl Fn(&[(usize, Profile)], std::ops::Range<usize>, &dyn Fn(usize)) -> Vec<R> + Sync + Send,
    summarize: impl Fn(&[R]) -> Value,
) -> Result<Vec<Value>, StudyError> {
    use crate::parallel::Parallel;
    let units = setup.units();
    let mut out = Vec::new();
    for m in 0..n {
        let name = format!("ensemble/seed-{seed}-member-{m}.json");
        if exec.resume {
            let kept: Option<Value> = store.record(&name).and_then(|t| serde_json::from_slice(&t).ok());
            if let Some(k) = kept.filter(|k| &k["manifest"] == manifest) {
                if let Some(p) = exec.progress {
                    p(units);
                }
                out.push(k["summary"].clone());
                continue;
            }
        }
        let profiles: Vec<(usize, Profile)> = setup
            .terrains
            .iter()
            .map(|&t| Profile::paper_ensemble(t, seed, m).map(|p| (t, p)))
            .collect::<Result<_, _>>()?;
        let progress = |n: usize| {
            if let Some(p) = exec.progress {
                p(n);
            }
        };
        let rows: Vec<R> = exec.map_blocks(units, exec.chunk, |range| compute(&profiles, range, &progress));
        let summary = summarize(&rows);
        let kept = serde_json::json!({ "manifest": manifest, "seed": seed, "member": m, "summary": summary });
        store.put_record(&name, serde_json::to_string_pretty(&kept).unwrap_or_default().as_bytes())?;
        out.push(summary);
    }
    Ok(out)
}

/// Puts under `json[model][terrain]["ensemble"]` the mean, std (n - 1), min and max over the
/// members of every numeric field `keep` selects, the paper's value where `paper` has one, and
/// whether it lies inside [min, max].
pub fn ensemble_statistics(
    setup: &SweepSetup,
    members: &[Value],
    seed: u64,
    keep: impl Fn(&str) -> bool,
    paper: impl Fn(ModelKind, usize, &str) -> Option<f64>,
    json: &mut Value,
) {
    for (kind, _) in &setup.models {
        for &t in &setup.terrains {
            let key = (kind.name(), t.to_string());
            let per: Vec<&Map<String, Value>> = members.iter().filter_map(|v| v[key.0][&key.1].as_object()).collect();
            let Some(first) = per.first() else { continue };
            let (mut mean, mut std, mut min, mut max, mut theirs, mut inside) =
                (Map::new(), Map::new(), Map::new(), Map::new(), Map::new(), Map::new());
            for field in first.keys().filter(|k| keep(k)) {
                let v: Vec<f64> = per.iter().filter_map(|o| o[field].as_f64()).collect();
                if v.is_empty() {
                    continue;
                }
                let k = v.len() as f64;
                let mu = v.iter().sum::<f64>() / k;
                let sd = if v.len() > 1 {
                    (v.iter().map(|x| (x - mu).powi(2)).sum::<f64>() / (k - 1.0)).sqrt()
                } else {
                    0.0
                };
                let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
                mean.insert(field.clone(), mu.into());
                std.insert(field.clone(), sd.into());
                min.insert(field.clone(), lo.into());
                max.insert(field.clone(), hi.into());
                if let Some(p) = paper(*kind, t, field) {
                    theirs.insert(field.clone(), p.into());
                    inside.insert(field.clone(), (lo <= p && p <= hi).into());
                }
            }
            json[key.0][&key.1]["ensemble"] = serde_json::json!({
                "members": members.len(), "seed": seed, "mean": mean, "std": std, "min": min, "max": max,
                "paper": theirs, "paper_inside_range": inside,
            });
        }
    }
}

/// The ensemble statistics of `json` (after [`ensemble_statistics`]) as a markdown table: for
/// each model, terrain and field, the paper terrain's value, the members' mean ± std [min, max],
/// the paper's value and whether it lies inside the range.
pub fn ensemble_markdown(
    setup: &SweepSetup,
    json: &Value,
    fields: &[(&str, &str)],
    value: impl Fn(&Value, &str) -> Option<f64>,
) -> String {
    use std::fmt::Write as _;
    let mut md = String::new();
    let Some(first) =
        setup.models.first().and_then(|m| setup.terrains.first().map(|t| &json[m.0.name()][t.to_string()]["ensemble"]))
    else {
        return md;
    };
    if first.is_null() {
        return md;
    }
    let _ = writeln!(
        md,
        "**Terrain ensemble** ({} members per paper terrain, seed {}: Table 3's mean, variance and power, random phases): the paper terrain's value, the members' mean ± std [min, max], the paper's value, and whether it lies inside the range\n",
        first["members"], first["seed"]
    );
    md.push_str(
        "| model | terrain | quantity | hoplab terrain | ensemble | paper | inside |\n|---|---|---|---|---|---|---|\n",
    );
    let num = |v: &Value| v.as_f64().map_or("-".to_string(), |x| format!("{x:.3}"));
    for (kind, _) in &setup.models {
        for &t in &setup.terrains {
            let cell = &json[kind.name()][t.to_string()];
            let e = &cell["ensemble"];
            for (label, field) in fields {
                let inside = match e["paper_inside_range"][*field].as_bool() {
                    Some(true) => "yes",
                    Some(false) => "no",
                    None => "-",
                };
                let _ = writeln!(
                    md,
                    "| {} | {t} | {label} | {} | {} ± {} [{}, {}] | {} | {inside} |",
                    kind.name(),
                    value(cell, field).map_or("-".to_string(), |x| format!("{x:.3}")),
                    num(&e["mean"][*field]),
                    num(&e["std"][*field]),
                    num(&e["min"][*field]),
                    num(&e["max"][*field]),
                    num(&e["paper"][*field]),
                );
            }
        }
    }
    md.push('\n');
    md
}

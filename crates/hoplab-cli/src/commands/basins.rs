//! `hoplab basins`: basins of attraction of paper 2's gaits under their fixed control, for one
//! gait (its basin over a grid of initial apex states) or for every cell's gait of the Fig. 6/7
//! grid (the basin share as a map, chunked and resumable like the sweeps), and paper 2's Remark 3
//! tested on its own data: the rank correlation between a cell's basin share and its survival of
//! Table 4's rough terrains (robust reading) from a rough-sweep's rows.

use crate::plot::{self, ColorBar, Heatmap};
use crate::table::{Column, Table, TableFiles};
use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use hoplab::analysis::robustness::basins::{spearman, Arrival, BasinRule, BasinStates, RankCorrelation};
use hoplab::analysis::terrain::rough_terrain::RoughRow;
use hoplab::models::{Control, ModelKind};
use hoplab::study::robustness::{AxisSpec, BasinsConfig, BasinsStudy, GaitBasin};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Debug, Args)]
pub struct BasinsArgs {
    /// Model: slip (basins on the gait's energy level), td-slip or md-slip (damping --c).
    #[arg(long, value_parser = crate::args::model_parser(), default_value = "td-slip")]
    pub model: ModelKind,
    #[arg(long, default_value_t = 36.0)]
    pub k: f64,
    #[arg(long, allow_negative_numbers = true)]
    pub c: Option<f64>,
    #[arg(long, default_value_t = 1e-10)]
    pub rtol: f64,
    /// The gait's apex (one gait). Default 1.8, 1.0 (a stable TD-SLIP gait) unless --cells is given.
    #[arg(long)]
    pub z: Option<f64>,
    #[arg(long)]
    pub vy: Option<f64>,
    /// Every cell's gait of the Fig. 6/7 grid, as NZxNVY over z in [1.01, 2], ydot in [0.032, 3.2].
    #[arg(long)]
    pub cells: Option<String>,
    /// Initial states (FROM:TO:N or a list): z_a and ydot_a for td-slip and md-slip (default 10 x
    /// 10 over the paper's domain), normalised heights s for slip (default 40 over [0.1, 0.99]).
    #[arg(long)]
    pub states_z: Option<String>,
    #[arg(long)]
    pub states_vy: Option<String>,
    #[arg(long)]
    pub states_s: Option<String>,
    /// N: strides from every state.
    #[arg(long, default_value_t = 100)]
    pub strides: usize,
    /// Distance from the gait's apex that counts as arrived (Table 6's threshold).
    #[arg(long, default_value_t = 1e-4)]
    pub tolerance: f64,
    /// With --cells: a rough-sweep.csv of the same grid. Its gaits are used (no new search), and
    /// the Remark 3 correlations are written to remark3.{json,md}.
    #[arg(long)]
    pub rough_sweep: Option<PathBuf>,
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long)]
    pub resume: bool,
    #[arg(long)]
    pub shard: Option<String>,
    /// Cells per chunk file (with --cells).
    #[arg(long, default_value_t = 50)]
    pub chunk: usize,
    #[arg(long)]
    pub threads: Option<usize>,
    #[arg(long)]
    pub json: bool,
}

impl BasinsArgs {
    pub fn config(&self) -> Result<BasinsConfig> {
        let axis = |name: &'static str, s: &Option<String>| {
            s.as_deref().map(|t| AxisSpec::parse(name, t).map_err(|e| anyhow!("--{e}"))).transpose()
        };
        let cells = self.cells.as_deref().map(crate::args::parse_grid).transpose()?.map(|g| (g.nz, g.nvy));
        let (z, vy) = match (self.z, self.vy, cells) {
            (None, None, None) => (Some(1.8), Some(1.0)),
            (z, vy, _) => (z, vy),
        };
        Ok(BasinsConfig {
            kind: None,
            title: None,
            model: self.model,
            k: self.k,
            c: self.c,
            rtol: self.rtol,
            z,
            vy,
            cells,
            states_z: axis("states-z", &self.states_z)?,
            states_vy: axis("states-vy", &self.states_vy)?,
            states_s: axis("states-s", &self.states_s)?,
            rule: BasinRule { strides: self.strides, tolerance: self.tolerance },
        })
    }
}

pub fn run(a: &BasinsArgs) -> Result<()> {
    let config = a.config()?;
    run_config(&config, &a.out, a.rough_sweep.as_deref(), a.resume, a.shard.as_deref(), a.chunk, a.threads, a.json)
}

/// The gaits of a rough sweep's rows for `kind`, by cell: (control, max eigenvalue, stable), or
/// `None` where the cell had no gait; and each cell's rows by terrain.
type SweepGaits = BTreeMap<(usize, usize), Option<(Control, f64, bool)>>;

fn read_rough(path: &Path, kind: ModelKind) -> Result<(SweepGaits, Vec<RoughRow>)> {
    let mut r = csv::Reader::from_path(path).with_context(|| format!("reading {}", path.display()))?;
    let mut gaits = BTreeMap::new();
    let mut rows = Vec::new();
    for row in r.deserialize::<RoughRow>() {
        let row = row.with_context(|| format!("reading {}", path.display()))?;
        if row.model != kind {
            continue;
        }
        let gait = match (row.gait, row.theta_td, row.max_eigenvalue, row.stable) {
            (true, Some(theta_td), Some(m), Some(s)) => Some((
                Control {
                    theta_td,
                    alpha: row.alpha.unwrap_or(0.0),
                    c0: row.c0.unwrap_or(0.0),
                    c1: row.c1.unwrap_or(0.0),
                },
                m,
                s,
            )),
            _ => None,
        };
        gaits.insert((row.iz, row.ivy), gait);
        rows.push(row);
    }
    if rows.is_empty() {
        bail!("{}: no rows of model {}", path.display(), kind.name());
    }
    Ok((gaits, rows))
}

/// One Remark 3 line: the correlation of basin share with survival on one terrain (or with the
/// number of rough terrains survived, `terrain` = None), over the cells with a gait.
#[derive(Debug, serde::Serialize)]
struct Remark3 {
    model: &'static str,
    /// Which basin: of the gait itself, or of any periodic gait.
    basin: &'static str,
    terrain: Option<usize>,
    #[serde(flatten)]
    correlation: RankCorrelation,
    survived_pct: f64,
    mean_share_survivors: f64,
    mean_share_fallen: f64,
}

/// The Remark 3 lines of both basin measures: to the gait itself (`share`) and to any periodic
/// gait (`settled_share`, the basin of the gait's family).
fn remark3(kind: ModelKind, basins: &[GaitBasin], rows: &[RoughRow]) -> Vec<Remark3> {
    let mut out = remark3_of(kind, basins, rows, "gait", |b| b.share);
    out.extend(remark3_of(kind, basins, rows, "any periodic gait", |b| b.settled_share));
    out
}

fn remark3_of(
    kind: ModelKind,
    basins: &[GaitBasin],
    rows: &[RoughRow],
    measure: &'static str,
    of: fn(&GaitBasin) -> f64,
) -> Vec<Remark3> {
    let share: BTreeMap<(usize, usize), f64> =
        basins.iter().filter(|b| b.control.is_some()).map(|b| ((b.iz, b.ivy), of(b))).collect();
    let mut terrains: Vec<usize> = rows.iter().map(|r| r.terrain).filter(|&t| t >= 2).collect();
    terrains.sort_unstable();
    terrains.dedup();
    let mut out = Vec::new();
    let mut survived_count: BTreeMap<(usize, usize), f64> = BTreeMap::new();
    for &t in &terrains {
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for r in rows.iter().filter(|r| r.terrain == t) {
            if let Some(&s) = share.get(&(r.iz, r.ivy)) {
                let ok = if r.failed_robust() { 0.0 } else { 1.0 };
                x.push(s);
                y.push(ok);
                *survived_count.entry((r.iz, r.ivy)).or_default() += ok;
            }
        }
        out.push(line(kind, measure, Some(t), &x, &y));
    }
    let (x, y): (Vec<f64>, Vec<f64>) = survived_count.iter().map(|(c, n)| (share[c], *n)).unzip();
    out.push(line(kind, measure, None, &x, &y));
    out
}

fn line(kind: ModelKind, measure: &'static str, terrain: Option<usize>, x: &[f64], y: &[f64]) -> Remark3 {
    let mean = |v: Vec<f64>| if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 };
    let survivor = |yi: f64| if terrain.is_some() { yi > 0.5 } else { yi > 0.0 };
    Remark3 {
        model: kind.name(),
        basin: measure,
        terrain,
        correlation: spearman(x, y),
        survived_pct: 100.0 * y.iter().filter(|&&v| survivor(v)).count() as f64 / y.len().max(1) as f64,
        mean_share_survivors: mean(x.iter().zip(y).filter(|(_, &v)| survivor(v)).map(|(s, _)| *s).collect()),
        mean_share_fallen: mean(x.iter().zip(y).filter(|(_, &v)| !survivor(v)).map(|(s, _)| *s).collect()),
    }
}

#[allow(clippy::too_many_arguments)]
pub fn run_config(
    config: &BasinsConfig,
    out: &Path,
    rough: Option<&Path>,
    resume: bool,
    shard: Option<&str>,
    chunk: usize,
    threads: Option<usize>,
    json: bool,
) -> Result<()> {
    let study = config.build().map_err(|e| anyhow!("--{e}"))?;
    std::fs::create_dir_all(out)?;
    let started = Instant::now();
    if config.cells.is_none() {
        if rough.is_some() {
            bail!("--rough-sweep needs --cells (the grid of the sweep)");
        }
        return single(&study, out, threads, json, started);
    }
    let (gaits, rows) = match rough {
        Some(p) => {
            let (g, r) = read_rough(p, study.kind)?;
            (Some(g), r)
        }
        None => (None, Vec::new()),
    };
    if let Some(g) = &gaits {
        if let Some(&(iz, ivy, _)) = study.gaits.iter().find(|(iz, ivy, _)| !g.contains_key(&(*iz, *ivy))) {
            bail!("--rough-sweep has no row for cell ({iz}, {ivy}): give the sweep of the same --cells grid");
        }
    }
    let run = crate::sweep_store::Run {
        name: "basins",
        out,
        resume,
        shard: shard.map(crate::sweep_store::parse_shard).transpose()?,
        threads,
    };
    let manifest = serde_json::json!({ "command": "basins", "hoplab": env!("CARGO_PKG_VERSION"), "config": config, "gaits_from": rough.map(|p| p.display().to_string()), "chunk": chunk });
    let outcome = run.units(&manifest, study.gaits.len(), chunk, |i| {
        let (iz, ivy, _) = study.gaits[i];
        let row = match gaits.as_ref().map(|g| g[&(iz, ivy)]) {
            Some(None) => study.no_gait(i),
            Some(given) => study.basin_of(i, given).0,
            None => study.basin_of(i, None).0,
        };
        vec![CellRow::from(&row)]
    })?;
    let Some(cell_rows) = outcome else {
        return if json { crate::sweep_store::partial_json(out) } else { Ok(()) };
    };
    let cells: Vec<GaitBasin> = cell_rows.into_iter().map(CellRow::into_basin).collect();
    let mut files = write_map(&study, &cells, out)?;
    let with_gait: Vec<&GaitBasin> = cells.iter().filter(|c| c.control.is_some()).collect();
    let mean_share = with_gait.iter().map(|c| c.share).sum::<f64>() / with_gait.len().max(1) as f64;
    let correlations = (!rows.is_empty()).then(|| remark3(study.kind, &cells, &rows));
    if let Some(c) = &correlations {
        let p = out.join("remark3.json");
        std::fs::write(&p, serde_json::to_string_pretty(c)?)?;
        files.push(p);
        let mut md = format!("**Paper 2, Remark 3, on its own data: basin share of each cell's gait against surviving Table 4's rough terrains (robust reading), {}**\n\nSpearman's rho over the cells with a gait, 95 % interval (Fisher's z, variance 1.06 / (n - 3)).\n\nBasin of the gait: initial states that come to the gait's apex (to the tolerance); of any periodic gait: those that end on one (the gait's family, for MD-SLIP's symmetric gaits).\n\n| basin | terrain | n | rho | 95 % interval | survived [%] | mean share, survivors | mean share, fallen |\n|---|---|---|---|---|---|---|---|\n", study.kind.name());
        for l in c {
            md.push_str(&format!(
                "| {} | {} | {} | {:.3} | [{:.3}, {:.3}] | {:.2} | {:.3} | {:.3} |\n",
                l.basin,
                l.terrain.map_or("terrains survived (0-6)".into(), |t| t.to_string()),
                l.correlation.n,
                l.correlation.rho,
                l.correlation.low,
                l.correlation.high,
                l.survived_pct,
                l.mean_share_survivors,
                l.mean_share_fallen
            ));
        }
        let p = out.join("remark3.md");
        std::fs::write(&p, md)?;
        files.push(p);
    }
    let seconds = started.elapsed().as_secs_f64();
    let summary = serde_json::json!({
        "model": study.kind.name(), "cells": cells.len(), "cells_with_gait": with_gait.len(), "mean_share": mean_share,
        "states_per_gait": study.states.len(), "rule": study.rule, "remark3": correlations, "seconds": seconds, "files": files,
    });
    std::fs::write(out.join("summary.json"), serde_json::to_string_pretty(&summary)?)?;
    if json {
        outln!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        outln!("{}: {} cells, {} with a gait, mean basin share {:.4} ({} initial states each, {} strides, tolerance {}); {seconds:.1} s", study.kind.name(), cells.len(), with_gait.len(), mean_share, study.states.len(), study.rule.strides, study.rule.tolerance);
        if let Some(c) = &correlations {
            for l in c {
                outln!(
                    "  Remark 3, basin of {}, terrain {}: rho {:.3} [{:.3}, {:.3}] over {} cells",
                    l.basin,
                    l.terrain.map_or("all (count)".into(), |t| t.to_string()),
                    l.correlation.rho,
                    l.correlation.low,
                    l.correlation.high,
                    l.correlation.n
                );
            }
        }
        for f in &files {
            outln!("  {}", f.display());
        }
    }
    Ok(())
}

/// A map cell as a chunk row.
#[derive(Debug, serde::Serialize, serde::Deserialize)]
struct CellRow {
    iz: usize,
    ivy: usize,
    z: f64,
    vy: f64,
    gait: bool,
    theta_td: Option<f64>,
    alpha: Option<f64>,
    c0: Option<f64>,
    c1: Option<f64>,
    max_eigenvalue: Option<f64>,
    stable: Option<bool>,
    share: f64,
    fell_share: f64,
    settled_share: f64,
}

impl From<&GaitBasin> for CellRow {
    fn from(b: &GaitBasin) -> Self {
        let u = b.control;
        CellRow {
            iz: b.iz,
            ivy: b.ivy,
            z: b.z,
            vy: b.vy,
            gait: u.is_some(),
            theta_td: u.map(|u| u.theta_td),
            alpha: u.map(|u| u.alpha),
            c0: u.map(|u| u.c0),
            c1: u.map(|u| u.c1),
            max_eigenvalue: b.max_eigenvalue,
            stable: b.stable,
            share: b.share,
            fell_share: b.fell_share,
            settled_share: b.settled_share,
        }
    }
}

impl CellRow {
    fn into_basin(self) -> GaitBasin {
        let control = self.theta_td.map(|theta_td| Control {
            theta_td,
            alpha: self.alpha.unwrap_or(0.0),
            c0: self.c0.unwrap_or(0.0),
            c1: self.c1.unwrap_or(0.0),
        });
        GaitBasin {
            iz: self.iz,
            ivy: self.ivy,
            z: self.z,
            vy: self.vy,
            control,
            max_eigenvalue: self.max_eigenvalue,
            stable: self.stable,
            share: self.share,
            fell_share: self.fell_share,
            settled_share: self.settled_share,
        }
    }
}

fn write_map(study: &BasinsStudy, cells: &[GaitBasin], out: &Path) -> Result<Vec<PathBuf>> {
    let mut t = Table::default();
    let f = |g: fn(&GaitBasin) -> f64| Column::F64(cells.iter().map(g).collect());
    t.push("iz", Column::U64(cells.iter().map(|c| c.iz as u64).collect()));
    t.push("ivy", Column::U64(cells.iter().map(|c| c.ivy as u64).collect()));
    t.push("z", f(|c| c.z));
    t.push("vy", f(|c| c.vy));
    t.push("gait", Column::Bool(cells.iter().map(|c| c.control.is_some()).collect()));
    t.push("stable", Column::OptBool(cells.iter().map(|c| c.stable).collect()));
    t.push("max_eigenvalue", f(|c| c.max_eigenvalue.unwrap_or(f64::NAN)));
    t.push("theta_td", f(|c| c.control.map_or(f64::NAN, |u| u.theta_td)));
    t.push("share", f(|c| c.share));
    t.push("fell_share", f(|c| c.fell_share));
    t.push("settled_share", f(|c| c.settled_share));
    let mut files = Vec::new();
    for (ext, w) in [("csv", Table::write_csv as fn(&Table, &Path) -> Result<()>), ("parquet", Table::write_parquet)] {
        let p = out.join(format!("basins.{ext}"));
        w(&t, &p)?;
        files.push(p);
    }
    let nvy = cells.iter().map(|c| c.ivy).max().unwrap_or(0) + 1;
    let nz = cells.iter().map(|c| c.iz).max().unwrap_or(0) + 1;
    let g = hoplab::analysis::terrain::rough_terrain::paper_grid(nz, nvy);
    let (dz, dv) = ((g.z_max - g.z_min) / (nz.max(2) - 1) as f64, (g.vy_max - g.vy_min) / (nvy.max(2) - 1) as f64);
    let h = Heatmap {
        title: format!(
            "{}: basin share of every cell's gait ({} initial states, {} strides)",
            study.kind.name(),
            study.states.len(),
            study.rule.strides
        ),
        x_label: "apex speed ydot_a [sqrt(g r0)]".into(),
        y_label: "apex height z_a [r0]".into(),
        x_range: (g.vy_min - dv / 2.0, g.vy_max + dv / 2.0),
        y_range: (g.z_min - dz / 2.0, g.z_max + dz / 2.0),
        cells: cells
            .iter()
            .map(|c| {
                (
                    c.vy - dv / 2.0,
                    c.vy + dv / 2.0,
                    c.z - dz / 2.0,
                    c.z + dz / 2.0,
                    if c.control.is_some() { plot::viridis(c.share) } else { plot::GRAY },
                )
            })
            .collect(),
        legend: vec![("no gait".into(), plot::GRAY)],
        colorbar: Some(ColorBar { min: 0.0, max: 1.0, label: "basin share".into() }),
    };
    files.extend(plot::save_heatmap(out, &format!("basin-share-{}", study.kind.name()), &h, (1000, 700))?);
    Ok(files)
}

/// One gait's basin: per initial state, where it went; a picture of the basin.
fn single(study: &BasinsStudy, out: &Path, threads: Option<usize>, json: bool, started: Instant) -> Result<()> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads.unwrap_or(0)).build()?;
    let (row, basin) = pool.install(|| study.basin_of(0, None));
    let (_, _, target) = study.gaits[0];
    let Some(basin) = basin else {
        bail!("no flat-ground gait of {} through (z = {}, vy = {}): choose another apex (hoplab fixed-point lists the gaits)", study.kind.name(), target.z, target.vy);
    };
    let files = write_single(study, &basin, out)?;
    let n = study.states.len();
    let seconds = started.elapsed().as_secs_f64();
    let summary = serde_json::json!({ "model": study.kind.name(), "gait": row, "share": basin.share, "fell_share": basin.fell_share, "states": n, "rule": study.rule, "seconds": seconds, "files": files });
    std::fs::write(out.join("summary.json"), serde_json::to_string_pretty(&summary)?)?;
    if json {
        outln!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        outln!(
            "{}: basin of the gait at (z {}, vy {}) holds {:.2} % of {n} initial states ({:.2} % fell); {seconds:.1} s",
            study.kind.name(),
            target.z,
            target.vy,
            100.0 * basin.share,
            100.0 * basin.fell_share
        );
        for f in &files {
            outln!("  {}", f.display());
        }
    }
    Ok(())
}

/// One gait's basin as basin.csv and a picture.
pub(crate) fn write_single(
    study: &BasinsStudy,
    basin: &hoplab::analysis::robustness::basins::Basin,
    out: &Path,
) -> Result<Vec<PathBuf>> {
    let (_, _, target) = study.gaits[0];
    let n = study.states.len();
    let apex: Vec<(f64, f64)> = (0..n).map(|i| study.states.apex(i, target)).collect();
    let mut t = Table::default();
    t.push("z", Column::F64(apex.iter().map(|a| a.0).collect()));
    t.push("vy", Column::F64(apex.iter().map(|a| a.1).collect()));
    if let BasinStates::Energy { s } = &study.states {
        t.push("s", Column::F64(s.clone()));
    }
    let name = |a: &Arrival| match a {
        Arrival::Converged => "converged",
        Arrival::Settled => "settled",
        Arrival::Elsewhere => "elsewhere",
        Arrival::Fell => "fell",
    };
    t.push("arrival", Column::Str(basin.arrivals.iter().map(|a| Some(name(a).to_string())).collect()));
    t.push("strides", Column::U64(basin.strides.iter().map(|&s| s as u64).collect()));
    let mut files = vec![out.join("basin.csv")];
    t.write_csv(&files[0])?;
    let colour = |a: &Arrival| match a {
        Arrival::Converged => plot::BLUE,
        Arrival::Settled => plot::GREEN,
        Arrival::Elsewhere => plot::ORANGE,
        Arrival::Fell => plot::GRAY,
    };
    let legend = vec![
        ("converged".into(), plot::BLUE),
        ("another periodic gait".into(), plot::GREEN),
        ("elsewhere after N".into(), plot::ORANGE),
        ("fell".into(), plot::GRAY),
    ];
    let h = match &study.states {
        BasinStates::Apex { z, vy } => {
            let step = |v: &[f64]| if v.len() > 1 { (v[v.len() - 1] - v[0]) / (v.len() - 1) as f64 } else { 0.1 };
            let (dz, dv) = (step(z), step(vy));
            let mut cells: Vec<_> = (0..n)
                .map(|i| {
                    (
                        apex[i].1 - dv / 2.0,
                        apex[i].1 + dv / 2.0,
                        apex[i].0 - dz / 2.0,
                        apex[i].0 + dz / 2.0,
                        colour(&basin.arrivals[i]),
                    )
                })
                .collect();
            cells.push((
                target.vy - dv / 6.0,
                target.vy + dv / 6.0,
                target.z - dz / 6.0,
                target.z + dz / 6.0,
                plot::BLACK_RGB,
            ));
            Heatmap {
                title: format!(
                    "{}: basin of the gait at (z {}, ydot {}): {:.1} % of the states (black: the gait)",
                    study.kind.name(),
                    target.z,
                    target.vy,
                    100.0 * basin.share
                ),
                x_label: "initial apex speed ydot_a [sqrt(g r0)]".into(),
                y_label: "initial apex height z_a [r0]".into(),
                x_range: (vy[0] - dv / 2.0, vy[vy.len() - 1] + dv / 2.0),
                y_range: (z[0] - dz / 2.0, z[z.len() - 1] + dz / 2.0),
                cells,
                legend,
                colorbar: None,
            }
        }
        BasinStates::Energy { s } => {
            let ds = if s.len() > 1 { (s[s.len() - 1] - s[0]) / (s.len() - 1) as f64 } else { 0.01 };
            Heatmap {
                title: format!(
                    "slip: basin of the gait at (z {}, ydot {}) on its energy level: {:.1} % of the states",
                    target.z,
                    target.vy,
                    100.0 * basin.share
                ),
                x_label: "normalised apex height s = z / E".into(),
                y_label: "".into(),
                x_range: (s[0] - ds / 2.0, s[s.len() - 1] + ds / 2.0),
                y_range: (0.0, 1.0),
                cells: (0..n)
                    .map(|i| (s[i] - ds / 2.0, s[i] + ds / 2.0, 0.0, 1.0, colour(&basin.arrivals[i])))
                    .collect(),
                legend,
                colorbar: None,
            }
        }
    };
    files.extend(plot::save_heatmap(out, "basin", &h, (1000, 600))?);
    Ok(files)
}

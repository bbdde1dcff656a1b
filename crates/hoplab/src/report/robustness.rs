//! The robustness studies' files: viability's pairs, states and maps, the MFPT table and curves,
//! basins' arrival maps and Remark 3's rank correlations (docs/robustness.md).

use super::figure::*;
use super::output::{csv, Output};
use crate::analysis::robustness::basins::{spearman, Arrival, BasinStates, RankCorrelation};
use crate::analysis::robustness::census::{auc, partial_spearman, BlockBootstrap, Estimate};
use crate::analysis::terrain::rough_terrain::RoughRow;
use crate::models::{Control, ModelKind};
use crate::study::columns::{Column, Table};
use crate::study::kinds::Kind;
use crate::study::robustness::{BasinsStudy, GaitBasin, MfptReport, PolicyKind, ViabilityReport};
use anyhow::{bail, Context, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

// ---- viability
/// A viability grid axis as a figure label, with its unit (paper 2, Table 1: non-dimensional).
fn axis_label(name: &str) -> String {
    match name {
        "s" => "s = z_a / E (apex height over energy)".into(),
        "z" => "apex height z_a [r0]".into(),
        "vy" => "apex speed ydot_a [sqrt(g r0)]".into(),
        "theta" => "touchdown angle theta [rad]".into(),
        "alpha" => "TD-SLIP torque parameter alpha [-]".into(),
        other => format!("{other} [-]"),
    }
}

/// Per-state and per-pair tables, and the pictures: Q over state x action (failed / not viable /
/// viable) with S_M beside it for one state axis; S_M over (z, ydot) for two.
pub fn write_viability(w: &dyn Output, r: &ViabilityReport, out: &Path) -> Result<Vec<PathBuf>> {
    let g = &r.grids;
    let (ns, na, ds, da) = (g.n_states(), g.n_actions(), g.states.len(), g.actions.len());
    let mut files = Vec::new();
    let mut states = Table::default();
    let mut x = [0.0; 2];
    let coords: Vec<[f64; 2]> = (0..ns)
        .map(|s| {
            g.state(s, &mut x[..ds]);
            x
        })
        .collect();
    states.push("state", Column::U64((0..ns as u64).collect()));
    for d in 0..ds {
        states.push(g.states[d].name, Column::F64(coords.iter().map(|c| c[d]).collect()));
    }
    states.push("s_viable", Column::Bool(r.viability.s_viable.clone()));
    states.push("s_measure", Column::F64(r.viability.s_measure.clone()));
    files.extend(w.table(&out.join("states"), &states)?);
    let mut pairs = Table::default();
    let np = g.n_pairs();
    pairs.push("state", Column::U64((0..np as u64).map(|q| q / na as u64).collect()));
    pairs.push("action", Column::U64((0..np as u64).map(|q| q % na as u64).collect()));
    let mut u = [0.0; 3];
    let actions: Vec<[f64; 3]> = (0..na)
        .map(|a| {
            g.action(a, &mut u[..da]);
            u
        })
        .collect();
    for (d, axis) in g.actions.iter().enumerate() {
        pairs.push(axis.name, Column::F64((0..np).map(|q| actions[q % na][d]).collect()));
    }
    pairs.push("failed", Column::Bool(r.map.fail.clone()));
    pairs.push("next_bin", Column::U64(r.map.next_bin.iter().map(|&b| b as u64).collect()));
    pairs.push("viable", Column::Bool(r.viability.q_viable.clone()));
    pairs.push("q_measure", Column::F64(r.viability.q_measure.clone()));
    let p = out.join("pairs.parquet");
    w.parquet(&p, &pairs)?;
    files.push(p);
    if np <= 500_000 {
        let p = out.join("pairs.csv");
        csv(&p, &pairs)?;
        files.push(p);
    }
    let model = r.summary.model.name();
    if ds == 1 && da == 1 {
        // Q over (action, state), vibly's picture, and S_M beside it.
        let (sv, av) = (&g.states[0].values, &g.actions[0].values);
        let half = |v: &[f64], i: usize| {
            let lo = if i == 0 { v[0] - 0.5 * (v[1.min(v.len() - 1)] - v[0]) } else { 0.5 * (v[i - 1] + v[i]) };
            let hi =
                if i + 1 == v.len() { v[i] + 0.5 * (v[i] - v[i.saturating_sub(1)]) } else { 0.5 * (v[i] + v[i + 1]) };
            (lo, hi)
        };
        let mut cells = Vec::with_capacity(np);
        for q in 0..np {
            let (s, a) = (q / na, q % na);
            let (x0, x1) = half(av, a);
            let (y0, y1) = half(sv, s);
            let c = if r.map.fail[q] {
                GRAY
            } else if r.viability.q_viable[q] {
                BLUE
            } else {
                ORANGE
            };
            cells.push((x0, x1, y0, y1, c));
        }
        let h = Heatmap {
            title: format!(
                "{model}: viable set Q_V over state x action ({:.1} % of the pairs, kernel {:.1} % of the states)",
                100.0 * r.summary.viable_share,
                100.0 * r.summary.kernel_share
            ),
            x_label: axis_label(g.actions[0].name),
            y_label: axis_label(g.states[0].name),
            x_range: (half(av, 0).0, half(av, av.len() - 1).1),
            y_range: (half(sv, 0).0, half(sv, sv.len() - 1).1),
            cells,
            legend: vec![("failed (Q_F)".into(), GRAY), ("not viable".into(), ORANGE), ("viable (Q_V)".into(), BLUE)],
            colorbar: None,
        };
        files.extend(w.heatmap(out, Kind::Viability.name(), &h, (1000, 700))?);
        let panel = Panel {
            title: format!("{model}: viability measure S_M (share of viable actions per state)"),
            x_label: axis_label(g.states[0].name),
            y_label: "S_M".into(),
            series: vec![Series::line(
                "S_M",
                BLUE,
                sv.iter().zip(&r.viability.s_measure).map(|(s, m)| (*s, *m)).collect(),
            )],
            equal_aspect: false,
        };
        files.extend(w.figure(out, "measure", &[panel], 1, (900, 500))?);
    } else if ds == 2 {
        let (zv, vv) = (&g.states[0].values, &g.states[1].values);
        let step = |v: &[f64]| if v.len() > 1 { (v[v.len() - 1] - v[0]) / (v.len() - 1) as f64 } else { 1.0 };
        let (dz, dv) = (step(zv), step(vv));
        let cells = (0..ns)
            .map(|s| {
                let (i, j) = (s / vv.len(), s % vv.len());
                let c = if r.viability.s_viable[s] { viridis(r.viability.s_measure[s]) } else { GRAY };
                (vv[j] - dv / 2.0, vv[j] + dv / 2.0, zv[i] - dz / 2.0, zv[i] + dz / 2.0, c)
            })
            .collect();
        let h = Heatmap {
            title: format!(
                "{model}: viability measure S_M over apex states (kernel {:.1} % of the states)",
                100.0 * r.summary.kernel_share
            ),
            x_label: "apex speed ydot_a [sqrt(g r0)]".into(),
            y_label: "apex height z_a [r0]".into(),
            x_range: (vv[0] - dv / 2.0, vv[vv.len() - 1] + dv / 2.0),
            y_range: (zv[0] - dz / 2.0, zv[zv.len() - 1] + dz / 2.0),
            cells,
            legend: vec![("outside S_V".into(), GRAY)],
            colorbar: Some(ColorBar { min: 0.0, max: 1.0, label: "S_M".into() }),
        };
        files.extend(w.heatmap(out, "measure", &h, (1000, 700))?);
    }
    Ok(files)
}

// ---- mfpt
pub fn write_mfpt(w: &dyn Output, r: &MfptReport, out: &Path) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let mut t = Table::default();
    let rows = &r.rows;
    let f = |g: fn(&crate::study::robustness::MfptRow) -> f64| Column::F64(rows.iter().map(g).collect());
    t.push("sigma", f(|x| x.sigma));
    t.push("policy", Column::Str(rows.iter().map(|x| Some(x.policy.name().to_string())).collect()));
    t.push("mfpt", f(|x| x.mfpt));
    t.push("lambda2", f(|x| x.lambda2));
    t.push("mfpt_from_lambda2", f(|x| x.mfpt_from_lambda2));
    t.push("mfpt_fine", f(|x| x.mfpt_fine.unwrap_or(f64::NAN)));
    t.push("log10_change", f(|x| x.log10_change.unwrap_or(f64::NAN)));
    t.push("mc_mean", f(|x| x.monte_carlo.map_or(f64::NAN, |m| m.mean)));
    t.push("mc_low", f(|x| x.monte_carlo.map_or(f64::NAN, |m| m.low)));
    t.push("mc_high", f(|x| x.monte_carlo.map_or(f64::NAN, |m| m.high)));
    t.push("mc_censored", Column::U64(rows.iter().map(|x| x.monte_carlo.map_or(0, |m| m.censored as u64)).collect()));
    t.push("qsd_mean_z", f(|x| x.qsd_mean_z));
    t.push("theta_at_start", f(|x| x.theta_at_start));
    let p = out.join("mfpt.csv");
    csv(&p, &t)?;
    files.push(p);
    let mut c = Table::default();
    let n: usize = r.curves.iter().map(|c| c.z.len()).sum();
    let mut cols: [Vec<f64>; 5] = Default::default();
    let mut pol = Vec::with_capacity(n);
    for cv in &r.curves {
        for i in 0..cv.z.len() {
            for (k, v) in [cv.sigma, cv.z[i], cv.mfpt[i], cv.qsd[i], cv.theta[i]].into_iter().enumerate() {
                cols[k].push(v);
            }
            pol.push(Some(cv.policy.name().to_string()));
        }
    }
    let [sigma, z, m, q, th] = cols;
    c.push("sigma", Column::F64(sigma));
    c.push("policy", Column::Str(pol));
    c.push("z", Column::F64(z));
    c.push("mfpt", Column::F64(m));
    c.push("qsd", Column::F64(q));
    c.push("theta", Column::F64(th));
    let p = out.join("curves.csv");
    csv(&p, &c)?;
    files.push(p);
    let colors = [BLUE, ORANGE, GREEN, RED, GRAY];
    let mut sigmas: Vec<f64> = r.curves.iter().map(|c| c.sigma).collect();
    sigmas.dedup();
    let series = |value: fn(&crate::study::robustness::MfptCurve, usize) -> f64| -> Vec<Series> {
        r.curves
            .iter()
            .map(|cv| {
                // One colour per sigma, one line style per policy.
                let k = sigmas.iter().position(|&s| s == cv.sigma).unwrap_or(0);
                let mut s = Series::line(
                    &format!("sigma {} {}", cv.sigma, cv.policy.name()),
                    colors[k % colors.len()],
                    (0..cv.z.len()).map(|i| (cv.z[i], value(cv, i))).collect(),
                );
                s.style = match cv.policy {
                    PolicyKind::Fixed => Style::Line,
                    PolicyKind::Deadbeat => Style::Dashed,
                    PolicyKind::Optimal => Style::Points,
                    PolicyKind::Safest => Style::Crosses,
                };
                s
            })
            .collect()
    };
    let panels = [
        Panel {
            title: format!("MFPT to a fall from every apex height (E = {:.3})", r.energy),
            x_label: "apex height z_a [r0]".into(),
            y_label: "log10 MFPT [strides]".into(),
            series: series(|c, i| c.mfpt[i].max(1.0).log10()),
            equal_aspect: false,
        },
        Panel {
            title: "quasi-stationary distribution".into(),
            x_label: "apex height z_a [r0]".into(),
            y_label: "probability per node".into(),
            series: series(|c, i| c.qsd[i]),
            equal_aspect: false,
        },
        Panel {
            title: "touchdown angle of the policy".into(),
            x_label: "apex height z_a [r0]".into(),
            y_label: "theta [rad]".into(),
            series: series(|c, i| c.theta[i]),
            equal_aspect: false,
        },
    ];
    files.extend(w.figure(out, Kind::Mfpt.name(), &panels, 1, (1000, 1200))?);
    Ok(files)
}

// ---- basins
/// The gaits of a rough sweep's rows for `kind`, by cell: (control, max eigenvalue, stable), or
/// `None` where the cell had no gait; and each cell's rows by terrain.
pub type SweepGaits = BTreeMap<(usize, usize), Option<(Control, f64, bool)>>;

pub fn read_rough(path: &Path, kind: ModelKind) -> Result<(SweepGaits, Vec<RoughRow>)> {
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

/// One Remark 3 line: how basin share goes with survival on one terrain (or with the number of
/// rough terrains survived, `terrain` = None), over the cells with a gait. Intervals by a
/// spatial block bootstrap (`census::BlockBootstrap::for_grid`): the cells are a smooth census,
/// not independent samples, so Fisher's z interval (`correlation`, kept for comparison) is far
/// too narrow.
#[derive(Debug, serde::Serialize)]
pub struct Remark3 {
    pub model: &'static str,
    /// Which basin: of the gait itself, or of any periodic gait.
    pub basin: &'static str,
    pub terrain: Option<usize>,
    #[serde(flatten)]
    pub correlation: RankCorrelation,
    /// Spearman's rho with its block-bootstrap interval.
    pub rho: Estimate,
    /// AUC of basin share for survival (one terrain's lines).
    pub auc: Option<Estimate>,
    /// The same within the strictly stable gaits (max |lambda| < 1 - 1e-6): stable against
    /// unstable is not what it re-measures there.
    pub n_stable: usize,
    pub auc_stable: Option<Estimate>,
    pub rho_stable: Estimate,
    /// Spearman's partial rho of basin share and survival given max |lambda|.
    pub partial_rho: Estimate,
    pub survived_pct: f64,
    pub mean_share_survivors: f64,
    pub mean_share_fallen: f64,
}

/// The Remark 3 lines of both basin measures: to the gait itself (`share`) and to any periodic
/// gait (`settled_share`, the basin of the gait's family).
pub fn remark3(kind: ModelKind, basins: &[GaitBasin], rows: &[RoughRow]) -> Vec<Remark3> {
    let mut out = remark3_of(kind, basins, rows, "gait", |b| b.share);
    out.extend(remark3_of(kind, basins, rows, "any periodic gait", |b| b.settled_share));
    out
}

/// One sample of a Remark 3 line: a cell with a gait.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    pub cell: (usize, usize),
    pub share: f64,
    /// 1 survived (0/1 on one terrain; the count of terrains on the count line).
    pub survived: f64,
    pub max_eigenvalue: f64,
    pub stable: bool,
}

pub fn remark3_of(
    kind: ModelKind,
    basins: &[GaitBasin],
    rows: &[RoughRow],
    measure: &'static str,
    of: fn(&GaitBasin) -> f64,
) -> Vec<Remark3> {
    let gait: BTreeMap<(usize, usize), &GaitBasin> =
        basins.iter().filter(|b| b.control.is_some()).map(|b| ((b.iz, b.ivy), b)).collect();
    let grid = basins.iter().map(|b| b.iz.max(b.ivy) + 1).max().unwrap_or(1);
    let boot = BlockBootstrap::for_grid(grid);
    let mut terrains: Vec<usize> = rows.iter().map(|r| r.terrain).filter(|&t| t >= 2).collect();
    terrains.sort_unstable();
    terrains.dedup();
    let mut out = Vec::new();
    let mut survived_count: BTreeMap<(usize, usize), f64> = BTreeMap::new();
    let sample = |b: &GaitBasin, survived: f64| Sample {
        cell: (b.iz, b.ivy),
        share: of(b),
        survived,
        max_eigenvalue: b.max_eigenvalue.unwrap_or(f64::NAN),
        stable: b.max_eigenvalue.is_some_and(|m| m < 1.0 - 1e-6),
    };
    for &t in &terrains {
        let mut samples = Vec::new();
        for r in rows.iter().filter(|r| r.terrain == t) {
            if let Some(b) = gait.get(&(r.iz, r.ivy)) {
                let ok = if r.failed_robust() { 0.0 } else { 1.0 };
                samples.push(sample(b, ok));
                *survived_count.entry((r.iz, r.ivy)).or_default() += ok;
            }
        }
        out.push(line(kind, measure, Some(t), &samples, &boot));
    }
    let samples: Vec<Sample> = survived_count.iter().map(|(c, n)| sample(gait[c], *n)).collect();
    out.push(line(kind, measure, None, &samples, &boot));
    out
}

/// One line's statistics over its samples.
pub fn line(
    kind: ModelKind,
    measure: &'static str,
    terrain: Option<usize>,
    samples: &[Sample],
    boot: &BlockBootstrap,
) -> Remark3 {
    let mean = |v: Vec<f64>| if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 };
    let survivor = |yi: f64| if terrain.is_some() { yi > 0.5 } else { yi > 0.0 };
    let cells: Vec<(usize, usize)> = samples.iter().map(|s| s.cell).collect();
    let pick = |idx: &[usize], f: fn(&Sample) -> f64| idx.iter().map(|&i| f(&samples[i])).collect::<Vec<f64>>();
    let rho = |idx: &[usize]| spearman(&pick(idx, |s| s.share), &pick(idx, |s| s.survived)).rho;
    let area = |idx: &[usize]| {
        let won: Vec<bool> = idx.iter().map(|&i| survivor(samples[i].survived)).collect();
        auc(&pick(idx, |s| s.share), &won)
    };
    let partial = |idx: &[usize]| {
        partial_spearman(&pick(idx, |s| s.share), &pick(idx, |s| s.survived), &pick(idx, |s| s.max_eigenvalue))
    };
    let stable: Vec<usize> = (0..samples.len()).filter(|&i| samples[i].stable).collect();
    let stable_cells: Vec<(usize, usize)> = stable.iter().map(|&i| cells[i]).collect();
    // A resample of the stable cells, as indices into all samples.
    let of_stable = |idx: &[usize]| idx.iter().map(|&j| stable[j]).collect::<Vec<usize>>();
    let x = pick(&(0..samples.len()).collect::<Vec<_>>(), |s| s.share);
    let y = pick(&(0..samples.len()).collect::<Vec<_>>(), |s| s.survived);
    Remark3 {
        model: kind.name(),
        basin: measure,
        terrain,
        correlation: spearman(&x, &y),
        rho: boot.estimate(&cells, rho),
        auc: terrain.map(|_| boot.estimate(&cells, area)),
        n_stable: stable.len(),
        auc_stable: terrain.map(|_| boot.estimate(&stable_cells, |idx| area(&of_stable(idx)))),
        rho_stable: boot.estimate(&stable_cells, |idx| rho(&of_stable(idx))),
        partial_rho: boot.estimate(&cells, partial),
        survived_pct: 100.0 * y.iter().filter(|&&v| survivor(v)).count() as f64 / y.len().max(1) as f64,
        mean_share_survivors: mean(x.iter().zip(&y).filter(|(_, &v)| survivor(v)).map(|(s, _)| *s).collect()),
        mean_share_fallen: mean(x.iter().zip(&y).filter(|(_, &v)| !survivor(v)).map(|(s, _)| *s).collect()),
    }
}

/// Remark 3's lines as a markdown table.
pub fn remark3_markdown(kind: ModelKind, lines: &[Remark3]) -> String {
    use std::fmt::Write as _;
    let mut md = format!(
        "**Paper 2, Remark 3, on its own data: basin share of each cell's gait against surviving Table 4's rough terrains (robust reading), {}**\n\n\
         Over the cells with a gait: Spearman's rho, the AUC of basin share for survival (the chance that a surviving cell's basin is larger than a fallen one's), both again within the strictly stable gaits, and the partial rho given max |lambda|; 95 % intervals by a spatial block bootstrap (blocks of a tenth of the grid's side, 1000 resamples, seed 1: the cells are a smooth census, not independent samples). Fisher's z interval of rho, which treats them as independent, is in remark3.json (`low`, `high`).\n\n\
         Basin of the gait: initial states that come to the gait's apex (to the tolerance); of any periodic gait: those that end on one (the gait's family, for MD-SLIP's symmetric gaits).\n\n\
         | basin | terrain | n | rho [95 %] | AUC [95 %] | stable n | AUC, stable gaits [95 %] | rho, stable gaits [95 %] | partial rho given max abs lambda [95 %] | survived [%] | mean share, survivors | mean share, fallen |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        kind.name()
    );
    let e = |x: &Estimate| format!("{:.3} [{:.3}, {:.3}]", x.value, x.low, x.high);
    for l in lines {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.2} | {:.3} | {:.3} |",
            l.basin,
            l.terrain.map_or("terrains survived (0-6)".into(), |t| t.to_string()),
            l.correlation.n,
            e(&l.rho),
            l.auc.as_ref().map_or("-".into(), e),
            l.n_stable,
            l.auc_stable.as_ref().map_or("-".into(), e),
            e(&l.rho_stable),
            e(&l.partial_rho),
            l.survived_pct,
            l.mean_share_survivors,
            l.mean_share_fallen
        );
    }
    md
}

/// A map cell as a chunk row.
#[derive(Debug, serde::Serialize, serde::Deserialize)]
pub struct CellRow {
    pub iz: usize,
    pub ivy: usize,
    pub z: f64,
    pub vy: f64,
    pub gait: bool,
    pub theta_td: Option<f64>,
    pub alpha: Option<f64>,
    pub c0: Option<f64>,
    pub c1: Option<f64>,
    pub max_eigenvalue: Option<f64>,
    pub stable: Option<bool>,
    pub share: f64,
    pub fell_share: f64,
    pub settled_share: f64,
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
    pub fn into_basin(self) -> GaitBasin {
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

pub fn write_map(w: &dyn Output, study: &BasinsStudy, cells: &[GaitBasin], out: &Path) -> Result<Vec<PathBuf>> {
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
    files.extend(w.table(&out.join(Kind::Basins.name()), &t)?);
    let nvy = cells.iter().map(|c| c.ivy).max().unwrap_or(0) + 1;
    let nz = cells.iter().map(|c| c.iz).max().unwrap_or(0) + 1;
    let g = crate::analysis::terrain::rough_terrain::paper_grid(nz, nvy);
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
                    if c.control.is_some() { viridis(c.share) } else { GRAY },
                )
            })
            .collect(),
        legend: vec![("no gait".into(), GRAY)],
        colorbar: Some(ColorBar { min: 0.0, max: 1.0, label: "basin share".into() }),
    };
    files.extend(w.heatmap(out, &format!("basin-share-{}", study.kind.name()), &h, (1000, 700))?);
    Ok(files)
}

/// One gait's basin as basin.csv and a picture.
pub fn write_single(
    w: &dyn Output,
    study: &BasinsStudy,
    basin: &crate::analysis::robustness::basins::Basin,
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
    csv(&files[0], &t)?;
    let colour = |a: &Arrival| match a {
        Arrival::Converged => BLUE,
        Arrival::Settled => GREEN,
        Arrival::Elsewhere => ORANGE,
        Arrival::Fell => GRAY,
    };
    let legend = vec![
        ("converged".into(), BLUE),
        ("another periodic gait".into(), GREEN),
        ("elsewhere after N".into(), ORANGE),
        ("fell".into(), GRAY),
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
                BLACK_RGB,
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
    files.extend(w.heatmap(out, "basin", &h, (1000, 600))?);
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::terrain::Failure;
    use crate::models::FallCode;

    fn row(terrain: usize, iz: usize, ivy: usize, survived: bool) -> RoughRow {
        let mut r =
            RoughRow::failed(ModelKind::Slip, terrain, iz, ivy, crate::models::apex_map::Target { z: 1.0, vy: 1.0 });
        (r.gait, r.theta_td, r.steps_rough, r.below_rest) = (true, Some(0.4), 1000, Some(false));
        r.fall_rough = (!survived).then_some(Failure::Fall(FallCode::NoTouchdown));
        r
    }

    /// The table's code on a census whose answers are known: on 20 x 20 cells, share = iz / 20,
    /// stable where ivy < 10 (max |lambda| rising with ivy, independent of share). Terrain 2:
    /// survival is share > 0.5, so the AUC is 1 overall and within the stable gaits, and the
    /// partial rho stays high. Terrain 3: survival is stability itself, share independent of it,
    /// so the AUC is 0.5, and within the stable gaits (all surviving) it is undefined.
    #[test]
    fn remark3_lines_on_a_known_census() {
        let n = 20;
        let cells: Vec<(usize, usize)> = (0..n * n).map(|i| (i / n, i % n)).collect();
        let basins: Vec<GaitBasin> = cells
            .iter()
            .map(|&(iz, ivy)| GaitBasin {
                iz,
                ivy,
                z: 1.0,
                vy: 1.0,
                control: Some(Control::slip(0.4)),
                max_eigenvalue: Some(0.5 + ivy as f64 / 20.0 + 1e-4 * iz as f64),
                stable: Some(ivy < 10),
                share: iz as f64 / n as f64,
                fell_share: 0.0,
                settled_share: iz as f64 / n as f64,
            })
            .collect();
        let rows: Vec<RoughRow> = cells
            .iter()
            .flat_map(|&(iz, ivy)| [row(2, iz, ivy, iz as f64 / n as f64 > 0.5), row(3, iz, ivy, ivy < 10)])
            .collect();
        let lines = remark3_of(ModelKind::Slip, &basins, &rows, "gait", |b| b.share);
        assert_eq!(lines.len(), 3);
        let (t2, t3, count) = (&lines[0], &lines[1], &lines[2]);
        assert_eq!((t2.terrain, t3.terrain, count.terrain), (Some(2), Some(3), None));
        assert_eq!(t2.n_stable, 200);
        assert_eq!(t2.auc.unwrap().value, 1.0);
        assert_eq!(t2.auc_stable.unwrap().value, 1.0);
        assert!(t2.rho.value > 0.8 && t2.partial_rho.value > 0.8, "{t2:?}");
        assert!((t3.auc.unwrap().value - 0.5).abs() < 1e-12, "{t3:?}");
        assert!(t3.auc_stable.unwrap().value.is_nan());
        assert!(t3.rho.value.abs() < 1e-12);
        assert!((t2.survived_pct - 45.0).abs() < 1e-12 && (t3.survived_pct - 50.0).abs() < 1e-12);
        // The intervals hold their values, and the count line has no AUC.
        assert!(t2.rho.low <= t2.rho.value && t2.rho.value <= t2.rho.high);
        assert!(count.auc.is_none() && count.auc_stable.is_none());
        let md = remark3_markdown(ModelKind::Slip, &lines);
        assert_eq!(md.matches("\n| gait |").count(), 3, "{md}");
        assert!(md.contains("| gait | 2 | 400 |"), "{md}");
    }
}

//! The deadbeat sweep's report as tables: the rows' columns, Table 7 as markdown beside the
//! paper's values, the readings side by side, and the summary.

use super::*;

/// One member's Table 7 flattened for the ensemble statistics: `p_z_mean`, `p_z_std`, ... per
/// model and terrain.
pub(super) fn flat_table7(s: &Summary) -> serde_json::Value {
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
pub fn paper_value(kind: ModelKind, terrain: usize, field: &str) -> Option<f64> {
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

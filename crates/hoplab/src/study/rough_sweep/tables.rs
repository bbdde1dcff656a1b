//! The rough sweep's report as tables: the rows' columns, Tables 4-6 as markdown beside the
//! paper's values, and the summary.

use super::*;

/// The paper's value of a percentage field (Tables 4-6), if it has one.
pub fn paper_value(kind: ModelKind, terrain: usize, field: &str) -> Option<f64> {
    let table = if field.starts_with("fail_after_flat") {
        &PAPER_TABLE_5
    } else if field.starts_with("fail") {
        &PAPER_TABLE_4
    } else if field.starts_with("returned") || field.starts_with("periodic") {
        &PAPER_TABLE_6
    } else {
        return None;
    };
    Some(table.get(terrain.checked_sub(1)?)?[paper_column(kind)?])
}

impl RoughSweepReport {
    pub fn models(&self) -> Vec<ModelKind> {
        self.setup.models.iter().map(|m| m.0).collect()
    }

    /// The rows as columns (`rough-sweep.csv`, `.parquet`, Python's arrays).
    pub fn table(&self) -> Table {
        let count = |g: fn(&RoughRow) -> Option<u8>| move |r: &RoughRow| g(r).map(f64::from);
        Columns::of(&self.rows)
            .str("model", |r| Some(r.model.to_string()))
            .u64("terrain", |r| r.terrain)
            .u64("iz", |r| r.iz)
            .u64("ivy", |r| r.ivy)
            .f64("z", |r| Some(r.z))
            .f64("vy", |r| Some(r.vy))
            .bool("gait", |r| r.gait)
            .opt_bool("stable", |r| r.stable)
            .f64("max_eigenvalue", |r| r.max_eigenvalue)
            .f64("theta_td", |r| r.theta_td)
            .f64("alpha", |r| r.alpha)
            .f64("c0", |r| r.c0)
            .f64("c1", |r| r.c1)
            .u64("steps_rough", |r| r.steps_rough)
            .str("fall_rough", |r| r.fall_rough.map(|f| f.to_string()))
            .f64("steps_flat", |r| r.steps_flat.map(|v| v as f64))
            .str("fall_flat", |r| r.fall_flat.map(|f| f.to_string()))
            .f64("z_final", |r| r.z_final)
            .f64("vy_final", |r| r.vy_final)
            .f64("distance", |r| r.distance)
            .f64("last_step", |r| r.last_step)
            .opt_bool("below_rest", |r| r.below_rest)
            .opt_bool("below_rest_flat", |r| r.below_rest_flat)
            .f64("perturbed_falls", count(|r| r.perturbed_falls))
            .f64("perturbed_low", count(|r| r.perturbed_low))
            .f64("perturbed_low_after_flat", count(|r| r.perturbed_low_after_flat))
            .f64("perturbed_returned", count(|r| r.perturbed_returned))
            .f64("perturbed_periodic", count(|r| r.perturbed_periodic))
            .table()
    }

    /// `summary.json`: Tables 4-6 by model and terrain (with the ensemble's statistics).
    pub fn summary_json(&self) -> String {
        match &self.ensemble {
            Some(json) => serde_json::to_string_pretty(json),
            None => serde_json::to_string_pretty(&self.summary),
        }
        .unwrap_or_default()
    }

    /// The summary as a JSON value (every object's keys in text order): what `--json` prints.
    pub fn json(&self) -> serde_json::Value {
        self.ensemble.clone().unwrap_or_else(|| serde_json::to_value(&self.summary).unwrap_or_default())
    }

    /// `tables.md`: the heading, Tables 4-6 and the ensemble table.
    pub fn markdown(&self) -> String {
        let g = &self.setup.grid;
        let mut md = format!(
            "# Rough-terrain sweep (paper 2, Sect. 5.1)\n\n{} x {} initial conditions, {} strides; {}; the run that wrote this file took {:.1} s (chunks already on disk are merged, not recomputed).\n\n",
            g.nz, g.nvy, self.strides, self.note, self.seconds
        );
        md.push_str(&tables_markdown(&self.models(), &self.setup.terrains, &self.summary));
        md.push_str(&self.ensemble_markdown);
        md
    }
}

/// Tables 4-6 as markdown: hoplab's robust reading, the plain run in brackets, the paper's;
/// then every reading of Table 4 side by side.
pub fn tables_markdown(models: &[ModelKind], terrains: &[usize], s: &Summary) -> String {
    let mut md = String::from("Each entry: **hoplab's reading** (the plain run) / paper. hoplab's reading (docs/paper-deviations.md): a cell fails when its plain run or one of the four runs from its apex perturbed by +-eps falls or reaches an apex below the leg's rest length (it does not depend on rounding); the plain run is the one run from the gait's apex.\n\n");
    type Column<'a> = (&'a str, &'a [[f64; 3]; 7], fn(&Rates) -> (f64, f64));
    let tables: [Column; 4] = [
        ("Table 4: % of initial conditions that failed to finish the strides on the terrain", &PAPER_TABLE_4, |r| {
            (r.fail_pct_robust, r.fail_pct)
        }),
        ("Table 5: % that failed on the terrain or on the flat ground after it", &PAPER_TABLE_5, |r| {
            (r.fail_after_flat_pct_robust, r.fail_after_flat_pct)
        }),
        ("Table 6 (its text): % that returned to their initial apex, ||w_i - w_f|| < 1e-4", &PAPER_TABLE_6, |r| {
            (r.returned_pct_robust, r.returned_pct)
        }),
        (
            "Table 6 (its title, \"accepted as fixed point periodic gaits\"): % that ended on a periodic gait, ||w_2000 - w_1999|| < 1e-4",
            &PAPER_TABLE_6,
            |r| (r.periodic_pct_robust, r.periodic_pct),
        ),
    ];
    let header = |md: &mut String, first: &str| {
        let _ = write!(md, "| {first} |");
        for k in models {
            let _ = write!(md, " {k} |");
        }
        let _ = write!(md, "\n|---|");
        for _ in models {
            let _ = write!(md, "---|");
        }
        md.push('\n');
    };
    for (title, paper, get) in tables {
        let _ = writeln!(md, "**{title}** (hoplab's reading (plain run) / paper)\n");
        header(&mut md, "terrain");
        for &t in terrains {
            let _ = write!(md, "| {t} |");
            for &k in models {
                let (robust, plain) = get(&s[(k, t)]);
                let theirs = paper_column(k).and_then(|c| Some(paper.get(t.checked_sub(1)?)?[c]));
                let _ = write!(
                    md,
                    " **{robust:.2}** ({plain:.2}) / {} |",
                    theirs.map_or("-".into(), |v| format!("{v:.2}"))
                );
            }
            md.push('\n');
        }
        md.push('\n');
    }
    md.push_str("**Readings of Table 4** (% failed): plain fall / plain fall or apex below rest length / plain or perturbed fall / **hoplab's reading** (any of the five runs falls or goes below rest length)\n\n");
    header(&mut md, "terrain");
    for &t in terrains {
        let _ = write!(md, "| {t} |");
        for &k in models {
            let r = s[(k, t)];
            let _ = write!(
                md,
                " {:.2} / {:.2} / {:.2} / **{:.2}** |",
                r.fail_pct, r.fail_pct_below_rest, r.fail_pct_perturbed, r.fail_pct_robust
            );
        }
        md.push('\n');
    }
    md.push('\n');
    if terrains.contains(&1) {
        md.push_str("**Table 4 on flat ground, explained**: a run fails only by falling. A run from an unstable gait leaves it, but on flat ground it mostly settles on another periodic gait instead of falling; the paper's flat-ground failures track the share of cells whose gait is not stable.\n\n| model | failed (hoplab) | failed (paper) | gait not stable or none (hoplab) |\n|---|---|---|---|\n");
        for &k in models {
            let r = s[(k, 1)];
            let paper = paper_column(k).map_or("-".into(), |c| format!("{:.2}", PAPER_TABLE_4[0][c]));
            let _ = writeln!(md, "| {k} | {:.2} | {paper} | {:.2} |", r.fail_pct, r.not_stable_pct);
        }
        md.push('\n');
    }
    md
}

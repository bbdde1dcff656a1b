//! Terrain ensembles of the Sect. 5 sweeps (`--ensemble N --seed S`): the sweep run again on N
//! terrains drawn per paper terrain (`Profile::paper_ensemble`: Table 3's mean, variance and
//! power, random phases), and every percentage's spread over the members beside the paper's.

use crate::args::SweepSetup;
use anyhow::Result;
use hoplab::ground::Profile;
use hoplab::models::ModelKind;
use rayon::prelude::*;
use serde_json::{Map, Value};

/// Runs the sweep's units on each of `n` members (seeded by `seed`) and returns each member's
/// summary (model -> terrain -> object of numbers) as made by `summarize`. Each finished member
/// is kept in `spec.out/ensemble/` with the sweep's manifest; with `--resume` a member already
/// there for the same manifest and seed is read back instead of recomputed.
pub fn members<R: Send>(
    setup: &SweepSetup,
    spec: &crate::sweep_store::Spec,
    n: u64,
    seed: u64,
    threads: Option<usize>,
    compute: impl Fn(&[(usize, Profile)], usize) -> Vec<R> + Sync,
    summarize: impl Fn(&[R]) -> Result<Value>,
) -> Result<Vec<Value>> {
    let dir = spec.out.join("ensemble");
    std::fs::create_dir_all(&dir)?;
    let units = setup.models.len() * setup.grid.cells();
    let bar = indicatif::ProgressBar::new(units as u64 * n);
    bar.set_message("ensemble");
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads.unwrap_or(0)).build()?;
    let mut out = Vec::new();
    for m in 0..n {
        let path = dir.join(format!("seed-{seed}-member-{m}.json"));
        if spec.resume {
            let kept: Option<Value> = std::fs::read_to_string(&path).ok().and_then(|t| serde_json::from_str(&t).ok());
            if let Some(k) = kept.filter(|k| k["manifest"] == spec.manifest) {
                bar.inc(units as u64);
                out.push(k["summary"].clone());
                continue;
            }
        }
        let profiles: Vec<(usize, Profile)> = setup
            .terrains
            .iter()
            .map(|&t| Profile::paper_ensemble(t, seed, m).map(|p| (t, p)))
            .collect::<Result<_, _>>()
            .map_err(|e| anyhow::anyhow!("--terrains: {e}"))?;
        let rows: Vec<R> = pool.install(|| {
            (0..units)
                .into_par_iter()
                .flat_map_iter(|u| {
                    bar.inc(1);
                    compute(&profiles, u)
                })
                .collect()
        });
        let summary = summarize(&rows)?;
        let kept = serde_json::json!({ "manifest": spec.manifest, "seed": seed, "member": m, "summary": summary });
        crate::sweep_store::write_atomic(&path, serde_json::to_string_pretty(&kept)?.as_bytes())?;
        out.push(summary);
    }
    bar.finish_and_clear();
    Ok(out)
}

/// Puts under `json[model][terrain]["ensemble"]` the mean, std (n - 1), min and max over the
/// members of every numeric field `keep` selects, the paper's value where `paper` has one, and
/// whether it lies inside [min, max].
pub fn statistics(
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

/// The ensemble statistics of `json` (after [`statistics`]) as a markdown table: for each model,
/// terrain and field, the paper terrain's value, the members' mean ± std [min, max], the paper's
/// value and whether it lies inside the range.
pub fn markdown(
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

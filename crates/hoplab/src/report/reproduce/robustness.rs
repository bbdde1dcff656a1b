//! The report's robustness entries (docs/robustness.md): vibly's viability regression set-up, a
//! TD-SLIP gait's basin, and the MFPT chain against its Monte Carlo. Quick mode runs small sizes;
//! `--full` the studies' defaults.

use super::{check, Ctx, Outcome};
use crate::study::robustness::{BasinsConfig, MfptConfig, PolicyKind, ViabilityConfig};
use anyhow::Result;
use std::path::PathBuf;

fn rel(ctx: &Ctx, files: &[PathBuf]) -> Vec<String> {
    files.iter().filter_map(|p| p.strip_prefix(&ctx.dir).ok()).map(|p| p.display().to_string()).collect()
}

fn sub(ctx: &Ctx, name: &str) -> Result<PathBuf> {
    let d = ctx.dir.join(name);
    std::fs::create_dir_all(&d)?;
    Ok(d)
}

/// vibly's SLIP regression set-up: the fixture's counts (23,909 failed pairs, 5,066 viable, 170
/// viable states); the cell-for-cell comparison is a test (crates/hoplab/tests/viability_vibly.rs).
pub fn viability(ctx: &Ctx) -> Result<Outcome> {
    let config = ViabilityConfig::vibly_slip();
    let study = config.build()?;
    let started = std::time::Instant::now();
    let r = study.run(config.model, &|| {});
    let seconds = started.elapsed().as_secs_f64();
    let out = sub(ctx, "robustness-viability")?;
    let files = crate::report::robustness::write_viability(ctx.out, &r, &out)?;
    let count = |v: &[bool]| v.iter().filter(|&&b| b).count();
    let (failed, viable, kernel) = (count(&r.map.fail), count(&r.viability.q_viable), count(&r.viability.s_viable));
    let body = format!(
        "vibly's SLIP (80 kg, 8200 N/m, 1 m, apex 0.85 m at 5.5 m/s) made non-dimensional: k = {:.6}, E = {:.6}; 180 normalised heights x 161 touchdown angles ({seconds:.2} s).\n\n| set | hoplab | vibly's fixture |\n|---|---|---|\n| Q_F (pairs) | {failed} | 23909 |\n| Q_V (pairs) | {viable} | 5066 |\n| S_V (states) | {kernel} | 170 |\n",
        config.k,
        config.energy.unwrap_or(f64::NAN)
    );
    Ok(Outcome {
        parameters: "hoplab viability (its default: vibly's regression set-up), rtol 1e-12".into(),
        body,
        figures: rel(ctx, &files).into_iter().filter(|f| f.ends_with(".png")).collect(),
        checks: vec![check(
            "Q_F, Q_V, S_V counts",
            format!("{failed}, {viable}, {kernel}"),
            "vibly's fixture: 23909, 5066, 170",
            (failed, viable, kernel) == (23_909, 5_066, 170),
        )],
    })
}

/// A stable TD-SLIP gait's basin over the paper's apex domain.
pub fn basins(ctx: &Ctx) -> Result<Outcome> {
    let n = if ctx.full { 40 } else { 20 };
    use crate::analysis::robustness::basins::BasinRule;
    use crate::study::grid::AxisSpec;
    let config = BasinsConfig {
        kind: None,
        title: None,
        model: crate::models::ModelKind::TdSlip,
        k: 36.0,
        c: None,
        rtol: 1e-10,
        z: Some(1.8),
        vy: Some(1.0),
        cells: None,
        states_z: Some(AxisSpec::Range { from: 1.01, to: 2.0, n }),
        states_vy: Some(AxisSpec::Range { from: 0.032, to: 3.2, n }),
        states_s: None,
        rule: BasinRule { strides: 200, tolerance: 1e-4 },
    };
    let study = config.build()?;
    let (row, basin) = study.basin_of(0, None);
    let basin = basin.ok_or_else(|| anyhow::anyhow!("no TD-SLIP gait at (1.8, 1.0)"))?;
    let out = sub(ctx, "robustness-basins")?;
    let files = crate::report::robustness::write_single(ctx.out, &study, &basin, &out)?;
    // The gait's own apex is in the grid's neighbourhood: the nearest state must converge.
    let nearest = (0..study.states.len())
        .min_by(|&a, &b| {
            let d = |i: usize| {
                let (z, vy) = study.states.apex(i, crate::models::apex_map::Target { z: 1.8, vy: 1.0 });
                (z - 1.8).hypot(vy - 1.0)
            };
            d(a).total_cmp(&d(b))
        })
        .unwrap_or(0);
    let near_ok = basin.arrivals[nearest] == crate::analysis::robustness::basins::Arrival::Converged;
    let body = format!(
        "TD-SLIP (k = 36, c = 0.96), the flat-ground gait through (z, ydot) = (1.8, 1.0): theta = {:.6}, alpha = {:.6}, max |lambda| = {:.4}. Of {} initial apex states over [1.01, 2] x [0.032, 3.2], {:.1} % converge to the gait within 200 strides (to 1e-4) and {:.1} % fall.\n",
        row.control.map_or(f64::NAN, |u| u.theta_td),
        row.control.map_or(f64::NAN, |u| u.alpha),
        row.max_eigenvalue.unwrap_or(f64::NAN),
        study.states.len(),
        100.0 * basin.share,
        100.0 * basin.fell_share
    );
    Ok(Outcome {
        parameters: format!("hoplab basins --model td-slip --z 1.8 --vy 1.0 --states-z 1.01:2:{n} --states-vy 0.032:3.2:{n} --strides 200"),
        body,
        figures: rel(ctx, &files).into_iter().filter(|f| f.ends_with(".png")).collect(),
        checks: vec![check("a stable gait attracts its neighbourhood", format!("nearest state converged: {near_ok}; share {:.3}", basin.share), "basin non-empty around the gait", near_ok && basin.share > 0.0)],
    })
}

/// The MFPT chain of the conservative SLIP against its Monte Carlo.
pub fn mfpt(ctx: &Ctx) -> Result<Outcome> {
    let mut config = MfptConfig::default();
    if !ctx.full {
        config.sigmas = vec![0.06];
        config.nodes = 300;
        config.cells = 100;
        config.episodes = 3000;
    }
    config.policies = vec![PolicyKind::Fixed, PolicyKind::Deadbeat];
    config.refine = true;
    let report = config.run(&|_| {})?;
    let out = sub(ctx, "robustness-mfpt")?;
    let files = crate::report::robustness::write_mfpt(ctx.out, &report, &out)?;
    let mut body = format!(
        "Conservative SLIP (k = 36) at E = {:.4} from the apex (1.02, 2.3); ground height per stride from N(0, sigma^2); mesh {} nodes x {} ground cells.\n\n| sigma | policy | MFPT (chain) | 1/(1 - lambda_2) | Monte Carlo mean [95 %] | log10 change, 2x mesh |\n|---|---|---|---|---|---|\n",
        report.energy, report.mesh.nodes, report.mesh.cells
    );
    let mut checks = Vec::new();
    for r in &report.rows {
        let mc = r.monte_carlo.map_or("-".into(), |m| format!("{:.3} [{:.3}, {:.3}]", m.mean, m.low, m.high));
        body += &format!(
            "| {} | {} | {:.3} | {:.3} | {mc} | {:.4} |\n",
            r.sigma,
            r.policy.name(),
            r.mfpt,
            r.mfpt_from_lambda2,
            r.log10_change.unwrap_or(f64::NAN)
        );
        if let Some(a) = r.agrees {
            checks.push(check(
                &format!("chain vs Monte Carlo, sigma {}, {}", r.sigma, r.policy.name()),
                format!("{:.3} vs {mc}", r.mfpt),
                "within 5 % or the Monte Carlo's 95 % interval",
                a,
            ));
        }
        checks.push(check(
            &format!("mesh convergence, sigma {}, {}", r.sigma, r.policy.name()),
            format!("{:.4}", r.log10_change.unwrap_or(f64::NAN)),
            "|log10 MFPT change| < 0.1 on a mesh twice as fine",
            r.log10_change.is_some_and(|c| c < 0.1),
        ));
    }
    Ok(Outcome {
        parameters: format!(
            "hoplab mfpt --sigmas {} --policies fixed,deadbeat --nodes {} --cells {} --episodes {} --refine",
            config.sigmas.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(","),
            config.nodes,
            config.cells,
            config.episodes
        ),
        body,
        figures: rel(ctx, &files).into_iter().filter(|f| f.ends_with(".png")).collect(),
        checks,
    })
}

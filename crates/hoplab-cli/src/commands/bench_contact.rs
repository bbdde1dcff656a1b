//! `hoplab bench --contact`: the stiff-contact benchmarks of paper 1's ground (k_g = 1e6 N/m
//! against a 0.1 kg foot): the two-body drop of Figs. 5-6 and a 10 s vertical hopping run, timed
//! in hoplab (DOP853 with located events) and, in the same run, with SciPy's stiff solvers
//! (solve_ivp Radau and LSODA with event functions, bench/scipy_contact.py) on the same model.
//! Errors are against hoplab at rtol 1e-12.

use super::bench::BenchArgs;
use anyhow::{Context, Result};
use hoplab::analysis::contact::two_body_drop::TwoBodyDrop;
use hoplab::analysis::contact::vertical_hopper::VerticalHopper;
use hoplab::analysis::monopod::monopod_run::{GroundSegment, Monopod, StanceEnd};
use hoplab::controllers::StanceRecord;
use hoplab::ground::compliant::GroundType;
use hoplab::ground::contact::Spot;
use hoplab::hybrid::Settings;
use hoplab::models::detailed_monopod::DetailedMonopod;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Debug, Serialize)]
struct ContactRow {
    case: &'static str,
    solver: String,
    rtol: f64,
    atol: f64,
    wall_s_per_run: f64,
    /// Simulated seconds per wall second.
    real_time_factor: f64,
    /// hoplab's speed over this solver's (1 for hoplab itself).
    hoplab_speedup: f64,
    /// The case's key number (residual depth [m] or mean of the last five apex heights [m]) and
    /// its error against hoplab at rtol 1e-12.
    value: f64,
    error: f64,
    counts: String,
}

/// Best wall time per call of `f` over about `seconds`.
fn time<T>(seconds: f64, mut f: impl FnMut() -> Result<T>) -> Result<(f64, T)> {
    let t0 = Instant::now();
    let mut best = f64::INFINITY;
    loop {
        let tb = Instant::now();
        let out = f()?;
        best = best.min(tb.elapsed().as_secs_f64());
        if t0.elapsed().as_secs_f64() >= seconds {
            return Ok((best, out));
        }
    }
}

fn scipy_script() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../bench/scipy_contact.py")
}

fn scipy(args: &BenchArgs, case: &str, method: &str, rtol: f64, atol: f64) -> Result<serde_json::Value> {
    let flags = ["--case", case, "--method", method, "--rtol", &rtol.to_string(), "--atol", &atol.to_string()];
    let out = super::bench::run_peer(args, &scipy_script(), &flags, &["--seconds", &args.seconds.to_string()])?;
    serde_json::from_slice(&out).context("parsing the SciPy peer's JSON")
}

/// The Detailed Model stance of bench/scipy_dm_stance.py: stiff ground (Table 3), tau = -1.3 N m,
/// touchdown with the leg at rest length and gamma = 0.1129, body (and foot) at (0.76, -0.60) m/s.
/// Returns the liftoff time from touchdown and the friction switches.
fn dm_stance(settings: &Settings) -> Result<(f64, u32, [f64; 12])> {
    let ground = GroundType::preset("stiff")?;
    let segs = [GroundSegment { x_start: f64::NEG_INFINITY, ground }];
    let m = Monopod {
        robot: DetailedMonopod::default(),
        segments: &segs,
        kp: 150.0,
        kd: 2.4,
        footprint: 0.01,
        sample_dt: 0.0,
    };
    let mut x = [0.0; 12];
    x[..8].copy_from_slice(&[0.3, 0.1129, 0.0, 0.0, 0.0, 0.0, 0.76, -0.60]);
    let mut rec = StanceRecord { y_min: f64::INFINITY, ..Default::default() };
    let mut t = 0.0;
    match m.stance(0, Spot::default(), -1.3, (0.0, 0.0), &mut rec, &mut t, &mut x, settings)? {
        StanceEnd::Liftoff(_) => Ok((t, rec.friction_switches, x)),
        other => anyhow::bail!("the benchmark stance did not lift off: {other:?}"),
    }
}

fn mean_last5(a: &[f64]) -> f64 {
    let tail = &a[a.len().saturating_sub(5)..];
    tail.iter().sum::<f64>() / tail.len().max(1) as f64
}

pub fn run(args: &BenchArgs) -> Result<()> {
    let (rtol, atol) = (args.rtol, 1e-2 * args.rtol);
    let settings = Settings::with_tolerance(rtol, atol);
    let tight = Settings::with_tolerance(1e-12, 1e-14);
    let (drop, hop) = (TwoBodyDrop::paper1(3.0), VerticalHopper::benchmark(10.0));
    let drop_ref = drop.run(&tight, 0.0)?.residual_depth;
    let hop_ref = mean_last5(&hop.run(&tight, 0.0)?.apex_heights);
    let mut rows = Vec::new();
    let (dm_ref, _, _) = dm_stance(&tight)?;
    let (wall, (t_lo, sw, _)) = time(args.seconds, || dm_stance(&settings))?;
    let dm_wall = wall;
    rows.push(ContactRow {
        case: "DM stance (stiff ground)",
        solver: "hoplab DOP853".into(),
        rtol,
        atol,
        wall_s_per_run: wall,
        real_time_factor: t_lo / wall,
        hoplab_speedup: 1.0,
        value: t_lo,
        error: (t_lo - dm_ref).abs(),
        counts: format!("{sw} stick-slip switches"),
    });

    let (wall, d) = time(args.seconds, || Ok(drop.run(&settings, 0.0)?))?;
    let drop_wall = wall;
    let stance = d.impact_duration;
    rows.push(ContactRow {
        case: "two-body drop (Figs. 5-6)",
        solver: "hoplab DOP853".into(),
        rtol,
        atol,
        wall_s_per_run: wall,
        real_time_factor: stance / wall,
        hoplab_speedup: 1.0,
        value: d.residual_depth,
        error: (d.residual_depth - drop_ref).abs(),
        counts: format!("{} recompressions, {} rebounds", d.recompressions, d.rebounds),
    });
    let (wall, h) = time(args.seconds, || Ok(hop.run(&settings, 0.0)?))?;
    let hop_wall = wall;
    let apex = mean_last5(&h.apex_heights);
    rows.push(ContactRow {
        case: "vertical hopper, 10 s",
        solver: "hoplab DOP853".into(),
        rtol,
        atol,
        wall_s_per_run: wall,
        real_time_factor: hop.duration / wall,
        hoplab_speedup: 1.0,
        value: apex,
        error: (apex - hop_ref).abs(),
        counts: format!("{} hops, {} recompressions, {} impacts", h.hops, h.recompressions, h.impacts),
    });
    if !args.no_scipy {
        for method in ["Radau", "LSODA"] {
            let flags = ["--method", method, "--rtol", &rtol.to_string(), "--atol", &atol.to_string()];
            let dm_script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../bench/scipy_dm_stance.py");
            let out = super::bench::run_peer(args, &dm_script, &flags, &["--seconds", &args.seconds.to_string()])?;
            let p: serde_json::Value = serde_json::from_slice(&out).context("parsing the DM stance peer's JSON")?;
            let f = |k: &str| p[k].as_f64().unwrap_or(f64::NAN);
            let wall = f("wall_s_best");
            rows.push(ContactRow {
                case: "DM stance (stiff ground)",
                solver: format!("SciPy {method}"),
                rtol,
                atol,
                wall_s_per_run: wall,
                real_time_factor: f("t_liftoff") / wall,
                hoplab_speedup: wall / dm_wall,
                value: f("t_liftoff"),
                error: (f("t_liftoff") - dm_ref).abs(),
                counts: format!("{} stick-slip switches", p["switches"]),
            });
            let p = scipy(args, "two-body", method, rtol, atol)?;
            let f = |k: &str| p[k].as_f64().unwrap_or(f64::NAN);
            let wall = f("wall_s_best");
            rows.push(ContactRow {
                case: "two-body drop (Figs. 5-6)",
                solver: format!("SciPy {method}"),
                rtol,
                atol,
                wall_s_per_run: wall,
                real_time_factor: stance / wall,
                hoplab_speedup: wall / drop_wall,
                value: f("residual_depth"),
                error: (f("residual_depth") - drop_ref).abs(),
                counts: format!("{} recompressions, {} rebounds", p["recompressions"], p["rebounds"]),
            });
            let p = scipy(args, "hopper", method, rtol, atol)?;
            let f = |k: &str| p[k].as_f64().unwrap_or(f64::NAN);
            let wall = f("wall_s_best");
            rows.push(ContactRow {
                case: "vertical hopper, 10 s",
                solver: format!("SciPy {method}"),
                rtol,
                atol,
                wall_s_per_run: wall,
                real_time_factor: hop.duration / wall,
                hoplab_speedup: wall / hop_wall,
                value: f("mean_last_apex_height"),
                error: (f("mean_last_apex_height") - hop_ref).abs(),
                counts: format!("{} hops, {} recompressions, {} impacts", p["hops"], p["recompressions"], p["impacts"]),
            });
        }
    }
    outln!("stiff contact: k_g = 1e6 N/m^1.5, 0.1 kg foot, 4 kg body; rtol = {rtol:e}, atol = {atol:e}");
    outln!(
        "{:<26} {:<14} {:>11} {:>10} {:>9} {:>12} {:>9}  counts",
        "case",
        "solver",
        "wall s/run",
        "real-time",
        "hoplab x",
        "value [m]",
        "error"
    );
    for r in &rows {
        outln!(
            "{:<26} {:<14} {:>11.2e} {:>10.1} {:>9.0} {:>12.9} {:>9.1e}  {}",
            r.case,
            r.solver,
            r.wall_s_per_run,
            r.real_time_factor,
            r.hoplab_speedup,
            r.value,
            r.error,
            r.counts
        );
    }
    outln!("(value: liftoff time [s] for the DM stance, residual depth for the drop, mean of the last five apex heights for the hopper; error against hoplab at rtol 1e-12, atol 1e-14; wall: best run; real-time: simulated s per wall s, the drop's simulated time is its stance)");
    if let Some(path) = &args.json {
        let doc = serde_json::json!({ "contact": rows, "rtol": rtol, "atol": atol });
        std::fs::write(path, serde_json::to_string_pretty(&doc)?)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

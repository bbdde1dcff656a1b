//! `hoplab bench`: strides per second of every model, single-threaded, and in the same run the
//! same conservative and dissipative SLIP strides with SciPy's `solve_ivp` and event functions
//! (bench/scipy_slip.py). Prints the ratio hoplab/SciPy and each one's error against a
//! tight-tolerance reference. A benchmark, not a test: nothing here runs in CI.

use anyhow::{Context, Result};
use clap::Args;
use hoplab::ground::Flat;
use hoplab::hybrid::Settings;
use hoplab::models::apex_map::{stride, Apex};
use hoplab::models::{Control, Model, ModelKind};
use serde::Serialize;
use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Wall time per measurement [s].
    #[arg(long, default_value_t = 2.0)]
    pub seconds: f64,
    /// Tolerance (rtol = atol) for hoplab and SciPy alike.
    #[arg(long, default_value_t = 1e-10)]
    pub rtol: f64,
    /// Skip the SciPy peer (it needs `pip install -r bench/requirements.txt`).
    #[arg(long)]
    pub no_scipy: bool,
    /// Python interpreter for the SciPy peer.
    #[arg(long, default_value = "python3")]
    pub python: String,
    /// The stiff-contact benchmarks instead (paper 1's ground: two-body drop and a 10 s hopping
    /// run, against SciPy Radau and LSODA).
    #[arg(long)]
    pub contact: bool,
    /// The apex map over this many different initial conditions instead, one at a time and
    /// lane-batched, on one thread and on two (e.g. `--batch 1000000`).
    #[arg(long, value_name = "N")]
    pub batch: Option<usize>,
    /// Write the results as JSON to this file as well.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

struct Case {
    kind: ModelKind,
    c: f64,
    control: Control,
    label: &'static str,
}

/// The benchmark stride: apex z = 1.02, ydot = 2.3, k = 36 (a stable SLIP gait of paper 2's range).
const Z: f64 = 1.02;
const VY: f64 = 2.3;
pub(crate) const K: f64 = 36.0;
pub(crate) const THETA_SLIP: f64 = 0.4349372362269446;
pub(crate) const THETA_MD: f64 = 0.49531462848264696;

fn cases() -> Vec<Case> {
    let th = Control::slip(THETA_SLIP);
    vec![
        Case { kind: ModelKind::Slip, c: 0.0, control: th, label: "SLIP (c = 0), numerical stance" },
        Case {
            kind: ModelKind::DissipativeSlip,
            c: 0.96,
            control: th,
            label: "dissipative SLIP (c = 0.96), numerical stance",
        },
        Case { kind: ModelKind::ActiveSlip, c: 0.0, control: th, label: "active SLIP, closed-form stance" },
        Case {
            kind: ModelKind::TdSlip,
            c: 0.96,
            control: Control { alpha: 0.3, ..th },
            label: "TD-SLIP (alpha = 0.3), numerical stance + t_f iteration",
        },
        Case {
            kind: ModelKind::MdSlip,
            c: 0.96,
            control: Control::slip(THETA_MD),
            label: "MD-SLIP (C0 = C1 = 0), closed-form stance",
        },
        Case {
            kind: ModelKind::MdSlip,
            c: 0.96,
            control: Control { c0: 0.1, c1: 0.05, ..Control::slip(THETA_MD) },
            label: "MD-SLIP (C0 = 0.1, C1 = 0.05), closed-form stance",
        },
    ]
}

#[derive(Debug, Serialize)]
struct ModelResult {
    model: &'static str,
    label: &'static str,
    strides_per_second: f64,
    microseconds_per_stride: f64,
    za1: f64,
    yd1: f64,
    /// max(|dz|, |dvy|) against the same stride at rtol 1e-13.
    error_vs_tight: f64,
}

#[derive(Debug, Serialize, serde::Deserialize, Clone)]
struct ScipyRun {
    method: String,
    strides_per_second: f64,
    strides_per_second_best: f64,
    za1: Option<f64>,
    yd1: Option<f64>,
    reference: serde_json::Value,
    cases: Vec<ScipyCase>,
    scipy_version: String,
    python_version: String,
}

#[derive(Debug, Serialize, serde::Deserialize, Clone)]
struct ScipyCase {
    za1: Option<f64>,
    yd1: Option<f64>,
    reference: serde_json::Value,
}

#[derive(Debug, Serialize)]
struct PeerComparison {
    model: &'static str,
    scipy_method: String,
    strides_in_set: usize,
    hoplab_rtol: f64,
    hoplab_strides_per_second: f64,
    scipy_strides_per_second: f64,
    scipy_strides_per_second_mean: f64,
    ratio: f64,
    hoplab_error: f64,
    scipy_error: f64,
    scipy_version: String,
}

/// Times one pass over a set of strides (each case: apex z, ydot, and the control), repeatedly,
/// and returns the best rate in strides per second with the next apex of every case.
fn time_strides(
    model: &Model,
    cases: &[(Apex, Control)],
    settings: &Settings,
    seconds: f64,
) -> Result<(f64, Vec<Apex>)> {
    let run = || -> Vec<Result<Apex, hoplab::models::Fall>> {
        cases.iter().map(|(a, c)| stride(model, &Flat, *a, c, settings, None).next).collect()
    };
    let next =
        run().into_iter().collect::<Result<Vec<_>, _>>().map_err(|f| anyhow::anyhow!("benchmark stride fell: {f}"))?;
    // Calibrate a batch of about 10 ms, then time batches until `seconds` have passed; the best
    // batch's rate is reported (the least disturbed measurement on a shared machine), as the
    // SciPy peer does with its chunks.
    let mut batch = 1usize;
    loop {
        let t0 = Instant::now();
        for _ in 0..batch {
            std::hint::black_box(run());
        }
        if t0.elapsed().as_secs_f64() > 0.01 {
            break;
        }
        batch *= 2;
    }
    let t0 = Instant::now();
    let mut best = 0.0f64;
    while t0.elapsed().as_secs_f64() < seconds {
        let tb = Instant::now();
        for _ in 0..batch {
            std::hint::black_box(run());
        }
        best = best.max((batch * cases.len()) as f64 / tb.elapsed().as_secs_f64());
    }
    Ok((best, next))
}

/// The peer comparison's stride set for damping c: every stride of the reference values with this
/// c that reaches an apex, plus the benchmark's fixed point.
fn peer_cases(c: f64) -> Result<Vec<(Apex, Control)>> {
    let refv: serde_json::Value = serde_json::from_str(REFERENCE)?;
    let rows = refv["slip_apex_map"]["rows"].as_array().context("reference rows")?;
    let mut cases = vec![(Apex::new(Z, VY)?, Control::slip(THETA_SLIP))];
    for row in rows.iter().filter(|r| r["c"].as_f64() == Some(c) && r["status"] == "ok") {
        let f = |k: &str| row[k].as_f64().context("reference field");
        cases.push((Apex::new(f("za0")?, f("yd0")?)?, Control::slip(f("theta_td")?)));
    }
    Ok(cases)
}

const REFERENCE: &str = include_str!("../../../../tests/data/reference-values.json");

fn scipy_script() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../bench/scipy_slip.py")
}

fn run_scipy(args: &BenchArgs, model: &str, c: f64, method: &str, cases: &[(Apex, Control)]) -> Result<ScipyRun> {
    let list: Vec<[f64; 3]> = cases.iter().map(|(a, ctl)| [a.z, a.vy, ctl.theta_td]).collect();
    let (k, c, cases) = (K.to_string(), c.to_string(), serde_json::to_string(&list)?);
    let flags = ["--model", model, "--k", &k, "--c", &c, "--method", method, "--cases", &cases];
    let (rtol, seconds) = (args.rtol.to_string(), args.seconds.to_string());
    let out = run_peer(args, &scipy_script(), &flags, &["--rtol", &rtol, "--atol", &rtol, "--seconds", &seconds])?;
    serde_json::from_slice(&out).context("parsing the SciPy peer's JSON")
}

/// Runs a SciPy peer script with `flags` and `more`; its stdout, or an error that says how to
/// install the peer.
pub(crate) fn run_peer(args: &BenchArgs, script: &std::path::Path, flags: &[&str], more: &[&str]) -> Result<Vec<u8>> {
    let out = Command::new(&args.python)
        .arg(script)
        .args(flags)
        .args(more)
        .output()
        .with_context(|| format!("running {} {}", args.python, script.display()))?;
    if !out.status.success() {
        anyhow::bail!(
            "the SciPy peer failed ({}): {}\ninstall it with: pip install -r bench/requirements.txt (or run with --no-scipy)",
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    Ok(out.stdout)
}

/// The CPU and core count.
pub(crate) fn machine_name() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    format!("{cpu}, {cores} cores visible")
}

fn machine() -> String {
    format!(
        "{}, single-threaded, best of ~10 ms batches (hoplab) and ~0.1 s chunks (SciPy), {} build",
        machine_name(),
        if cfg!(debug_assertions) { "DEBUG" } else { "release" }
    )
}

pub fn run(args: &BenchArgs) -> Result<()> {
    if !(args.seconds.is_finite() && args.seconds > 0.0) {
        anyhow::bail!("--seconds = {}: must be a positive duration", args.seconds);
    }
    if !(args.rtol.is_finite() && args.rtol > 0.0 && args.rtol < 1e-2) {
        anyhow::bail!("--rtol = {}: must be a tolerance between 0 and 1e-2", args.rtol);
    }
    if args.contact {
        outln!("machine: {}", machine());
        return super::bench_contact::run(args);
    }
    if let Some(n) = args.batch {
        return super::bench_batch::run(args, n);
    }
    let settings = Settings::with_tolerance(args.rtol, args.rtol);
    let tight = Settings::with_tolerance(1e-13, 1e-14);
    outln!("machine: {}", machine());
    outln!("stride: apex z = {Z}, ydot = {VY}, k = {K}; tolerance rtol = atol = {:e}\n", args.rtol);
    outln!("{:<58} {:>14} {:>12} {:>12}", "model", "strides/s", "us/stride", "err vs 1e-13");
    let mut results = Vec::new();
    for case in cases() {
        let model = Model::new(case.kind, K, case.c)?;
        let (sps, next) = time_strides(&model, &[(Apex::new(Z, VY)?, case.control)], &settings, args.seconds)?;
        let a = next[0];
        let r = stride(&model, &Flat, Apex::new(Z, VY)?, &case.control, &tight, None)
            .next
            .map_err(|f| anyhow::anyhow!("{f}"))?;
        let err = (a.z - r.z).abs().max((a.vy - r.vy).abs());
        outln!("{:<58} {:>14.0} {:>12.3} {:>12.2e}", case.label, sps, 1e6 / sps, err);
        results.push(ModelResult {
            model: case.kind.name(),
            label: case.label,
            strides_per_second: sps,
            microseconds_per_stride: 1e6 / sps,
            za1: a.z,
            yd1: a.vy,
            error_vs_tight: err,
        });
    }
    let mut peers = Vec::new();
    if !args.no_scipy {
        outln!("\nSciPy peer (solve_ivp with terminal event functions, closed-form flight), same strides:");
        outln!("SciPy at rtol = atol = {:e}; hoplab at the loosest tolerance (10 x that x 0.8^n) whose worst error over the set is at most SciPy's.", args.rtol);
        outln!(
            "{:<18} {:<7} {:>10} {:>12} {:>12} {:>9} {:>13} {:>13}",
            "model",
            "method",
            "hoplab tol",
            "hoplab/s",
            "scipy/s",
            "ratio",
            "hoplab err",
            "scipy err"
        );
        for (kind, c) in [(ModelKind::Slip, 0.0), (ModelKind::DissipativeSlip, 0.96)] {
            let model = Model::new(kind, K, c)?;
            let cases = peer_cases(c)?;
            for method in ["DOP853", "RK45"] {
                let peer = run_scipy(args, kind.name(), c, method, &cases)?;
                // Max error over the set, against SciPy DOP853 at rtol 1e-13 for each stride.
                let refs: Vec<(f64, f64)> = peer
                    .cases
                    .iter()
                    .map(|pc| {
                        (
                            pc.reference["za1"].as_f64().unwrap_or(f64::NAN),
                            pc.reference["yd1"].as_f64().unwrap_or(f64::NAN),
                        )
                    })
                    .collect();
                let max_err =
                    |got: &mut dyn Iterator<Item = (f64, f64)>| {
                        got.zip(&refs)
                            .map(|((z, v), (rz, rv))| (z - rz).abs().max((v - rv).abs()))
                            .fold(0.0f64, |m, e| if e.is_nan() { f64::INFINITY } else { m.max(e) })
                    };
                let scipy_error =
                    max_err(&mut peer.cases.iter().map(|pc| (pc.za1.unwrap_or(f64::NAN), pc.yd1.unwrap_or(f64::NAN))));
                // Equal or better accuracy (a point of the work-precision diagram): from ten times
                // SciPy's tolerance, tighten hoplab's by 0.8 until its worst error over the set is at
                // most SciPy's, then time it.
                let mut rtol = 10.0 * args.rtol;
                let (sps, hoplab_error) = loop {
                    let settings = Settings::with_tolerance(rtol, rtol);
                    let next = cases
                        .iter()
                        .map(|(a, ctl)| stride(&model, &Flat, *a, ctl, &settings, None).next)
                        .collect::<Result<Vec<_>, _>>();
                    let err = next.map(|n| max_err(&mut n.iter().map(|a| (a.z, a.vy)))).unwrap_or(f64::INFINITY);
                    if err <= scipy_error || rtol < args.rtol * 1e-3 {
                        break (time_strides(&model, &cases, &settings, args.seconds)?.0, err);
                    }
                    rtol *= 0.8;
                };
                let ratio = sps / peer.strides_per_second_best;
                outln!(
                    "{:<18} {:<7} {:>10.1e} {:>12.0} {:>12.0} {:>8.0}x {:>13.2e} {:>13.2e}",
                    kind.name(),
                    method,
                    rtol,
                    sps,
                    peer.strides_per_second_best,
                    ratio,
                    hoplab_error,
                    scipy_error
                );
                peers.push(PeerComparison {
                    model: kind.name(),
                    scipy_method: method.into(),
                    strides_in_set: cases.len(),
                    hoplab_rtol: rtol,
                    hoplab_strides_per_second: sps,
                    scipy_strides_per_second: peer.strides_per_second_best,
                    scipy_strides_per_second_mean: peer.strides_per_second,
                    ratio,
                    hoplab_error,
                    scipy_error,
                    scipy_version: format!("scipy {} / python {}", peer.scipy_version, peer.python_version),
                });
            }
        }
        outln!("(set: the benchmark stride and every reference-values stride of that model that reaches an apex; errors: worst max(|dz|, |dvy|) of the next apex over the set, against SciPy DOP853 at rtol 1e-13, atol 1e-14)");
    }
    if let Some(path) = &args.json {
        let doc = serde_json::json!({ "machine": machine(), "rtol": args.rtol, "models": results, "scipy": peers });
        std::fs::write(path, serde_json::to_string_pretty(&doc)?)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

//! `hoplab bench --batch N`: the apex map over N different initial conditions, as
//! `hoplab.apex_map` computes it on arrays: one initial condition at a time (the scalar path,
//! today's `run_strides` per input) and lane-batched (`hybrid::lanes`), on one thread and on two,
//! in the same run. Both paths give the same bits (checked here on every input).

use anyhow::{Context, Result};
use hoplab::ground::Flat;
use hoplab::hybrid::lanes::{process_lane_steps, LaneMode};
use hoplab::hybrid::Settings;
use hoplab::models::apex_map::{run_strides_batch, Apex, Stride};
use hoplab::models::{Control, Model, ModelKind};
use serde::Serialize;
use std::time::Instant;

use super::bench::{BenchArgs, THETA_MD, THETA_SLIP};

/// Timed passes per path.
const ROUNDS: usize = 3;

#[derive(Serialize)]
struct BatchResult {
    model: &'static str,
    threads: usize,
    inputs: usize,
    reached_apex: usize,
    scalar_strides_per_second: f64,
    lane_strides_per_second: f64,
    ratio: f64,
    lane_utilisation: f64,
    identical: bool,
}

/// Initial apexes on an n-point grid z in [1.0, 1.3] x ydot in [1.8, 2.8] around the benchmark
/// stride, every one with the model's benchmark control.
fn inputs(n: usize, control: Control) -> Result<Vec<(Apex, Control)>> {
    let side = (n as f64).sqrt().ceil() as usize;
    (0..n)
        .map(|i| {
            let (a, b) = ((i / side) as f64 / side as f64, (i % side) as f64 / side as f64);
            Ok((Apex::new(1.0 + 0.3 * a, 1.8 + b)?, control))
        })
        .collect()
}

fn key(runs: &[Vec<Stride>]) -> Vec<(u64, u64)> {
    runs.iter()
        .map(|r| match r.last().map(|s| &s.next) {
            Some(Ok(a)) => (a.z.to_bits(), a.vy.to_bits()),
            _ => (u64::MAX, u64::MAX),
        })
        .collect()
}

pub fn run(args: &BenchArgs, n: usize) -> Result<()> {
    if n == 0 {
        anyhow::bail!("--batch 0: give the number of initial conditions (e.g. --batch 1000000)");
    }
    let settings = Settings::with_tolerance(args.rtol, args.rtol);
    let lanes = match LaneMode::current() {
        LaneMode::Scalar => LaneMode::Lanes(hoplab::hybrid::lanes::Isa::detect()),
        m => m,
    };
    outln!("machine: {}", super::bench::machine_name());
    outln!(
        "apex map over {n} initial conditions (z in [1, 1.3] x ydot in [1.8, 2.8]), rtol = atol = {:e}; lanes: {}\n",
        args.rtol,
        lanes.name()
    );
    outln!(
        "{:<18} {:>7} {:>11} {:>14} {:>14} {:>7} {:>12} {:>9}",
        "model",
        "threads",
        "apex share",
        "scalar str/s",
        "lanes str/s",
        "ratio",
        "utilisation",
        "same bits"
    );
    let th = Control::slip(THETA_SLIP);
    let cases = [
        (ModelKind::Slip, 0.0, th),
        (ModelKind::DissipativeSlip, 0.96, th),
        (ModelKind::TdSlip, 0.96, Control { alpha: 0.3, ..th }),
        (ModelKind::MdSlip, 0.96, Control::slip(THETA_MD)),
    ];
    let mut results = Vec::new();
    for (kind, c, control) in cases {
        let model = Model::new(kind, super::bench::K, c)?;
        let inputs = inputs(n, control)?;
        for threads in [1, 2] {
            let exec = hoplab::study::Executor { threads: Some(threads), ..Default::default() };
            let timed = |mode: LaneMode| {
                let t0 = Instant::now();
                let out = run_strides_batch(&model, &Flat, &inputs, 1, &settings, mode, &exec);
                (t0.elapsed().as_secs_f64(), out)
            };
            // Alternating, best of ROUNDS each: the first pass also pays for the first touch of
            // the result memory.
            let (mut ts, mut tl, mut utilisation) = (f64::INFINITY, f64::INFINITY, 0.0);
            let (mut scalar, mut batched) = (Vec::new(), Vec::new());
            for _ in 0..ROUNDS {
                drop(std::mem::take(&mut scalar));
                let (t, out) = timed(LaneMode::Scalar);
                (ts, scalar) = (ts.min(t), out);
                drop(std::mem::take(&mut batched));
                let (useful0, offered0) = process_lane_steps();
                let (t, out) = timed(lanes);
                let (useful1, offered1) = process_lane_steps();
                utilisation = (useful1 - useful0) as f64 / (offered1 - offered0).max(1) as f64;
                (tl, batched) = (tl.min(t), out);
            }
            let (ks, kl) = (key(&scalar), key(&batched));
            let reached = ks.iter().filter(|k| k.0 != u64::MAX).count();
            let r = BatchResult {
                model: kind.name(),
                threads,
                inputs: n,
                reached_apex: reached,
                scalar_strides_per_second: n as f64 / ts,
                lane_strides_per_second: n as f64 / tl,
                ratio: ts / tl,
                lane_utilisation: utilisation,
                identical: ks == kl,
            };
            outln!(
                "{:<18} {:>7} {:>10.1}% {:>14.0} {:>14.0} {:>6.2}x {:>11.1}% {:>9}",
                r.model,
                threads,
                100.0 * reached as f64 / n as f64,
                r.scalar_strides_per_second,
                r.lane_strides_per_second,
                r.ratio,
                100.0 * utilisation,
                if r.identical { "yes" } else { "NO" }
            );
            results.push(r);
        }
    }
    outln!("(strides/s: initial conditions mapped per second of wall time, one stride each, best of 3 alternating passes; the scalar path is one initial condition at a time, as before the lanes; utilisation: share of lane-steps doing useful work)");
    if let Some(path) = &args.json {
        let doc = serde_json::json!({ "machine": super::bench::machine_name(), "rtol": args.rtol, "lanes": lanes.name(), "batch": results });
        std::fs::write(path, serde_json::to_string_pretty(&doc)?)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    if results.iter().any(|r| !r.identical) {
        anyhow::bail!("the lane-batched apex map differs from the scalar path (a bug: please report it)");
    }
    Ok(())
}

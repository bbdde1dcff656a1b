//! The 2-D disturbed chain of TD-SLIP and MD-SLIP against its Monte Carlo (issue 35;
//! docs/robustness.md, C11): an experiment, not a test (it reports a verdict either way).
//!
//!     cargo run --release -p hoplab --example chain2d -- registered   # C11, about 40 min
//!     cargo run --release -p hoplab --example chain2d -- explore      # the pilot that chose its cases
//!     KIND=md-slip Z=1.2 VY=1 TERRAIN=4 cargo run --release -p hoplab --example chain2d -- one-case
//!     KIND=md-slip Z=1.2 VY=1 TERRAIN=4 cargo run --release -p hoplab --example chain2d -- fall-codes
//!
//! `one-case` also reads N, NV, CELLS, EPISODES, WIDEN, REFINE from the environment.

// An experiment's driver: a panic is its report of a broken set-up.
#![allow(clippy::unwrap_used)]

use hoplab::analysis::gaits::fixed_point::Options;
use hoplab::analysis::gaits::stability_map::Grid;
use hoplab::analysis::robustness::absorption::Iterations;
use hoplab::analysis::robustness::chain2d::{monte_carlo2, Chain2, Disturbed, Mesh2};
use hoplab::analysis::robustness::metastability::MonteCarlo;
use hoplab::analysis::terrain::rough_terrain::gait_for;
use hoplab::experiment::settings;
use hoplab::ground::profiles::paper_statistics;
use hoplab::models::apex_map::Target;
use hoplab::models::{Model, ModelKind};
use hoplab::random::SplitMix64;
use hoplab::study::Executor;
use std::time::Instant;

/// `episodes` pilot runs of the chain's own stride from (z, ydot), at most `max` strides each,
/// episode e on stream e of `seed`: the mean strides to the fall (a run still standing counted
/// at `max`) and the box of apexes visited, the start included.
fn pilot(sys: &Disturbed, (z, vy): (f64, f64), episodes: u64, max: usize, seed: u64) -> (f64, [f64; 4]) {
    let (mut b, mut total) = ([z, z, vy, vy], 0usize);
    for e in 0..episodes {
        let mut rng = SplitMix64::stream(seed, e);
        let (mut zz, mut vv) = (z, vy);
        let mut k = 0;
        while k < max {
            k += 1;
            let Some(n) = sys.step(zz, vv, sys.sigma * rng.gaussian()) else { break };
            (zz, vv) = n;
            b = [b[0].min(zz), b[1].max(zz), b[2].min(vv), b[3].max(vv)];
        }
        total += k;
    }
    (total as f64 / episodes as f64, b)
}

/// The stable gaits of a 6 x 6 target grid and their pilots on terrains 4 and 6 (C11's rule
/// picks its cases from these lines).
fn explore() {
    let s = settings(1e-10).unwrap();
    let options = Options::with_settings(s);
    for kind in [ModelKind::TdSlip, ModelKind::MdSlip] {
        let model = Model::new(kind, 36.0, 0.96).unwrap();
        let zs = [1.01, 1.03, 1.06, 1.1, 1.2, 1.4];
        let vs = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0];
        for (z, vy) in zs.iter().flat_map(|&z| vs.iter().map(move |&v| (z, v))) {
            let Ok(g) = gait_for(&model, Target { z, vy }, &options) else {
                println!("{kind} ({z}, {vy}): no gait");
                continue;
            };
            if !g.stability.stable {
                continue;
            }
            print!(
                "{kind} ({z}, {vy}): theta {:.4} alpha {:.4} |l| {:.3}",
                g.control.theta_td, g.control.alpha, g.stability.max_abs
            );
            for terrain in [4, 6] {
                let (mean, var) = paper_statistics(terrain).unwrap();
                let sys = Disturbed::new(model, g.control, mean, var.sqrt(), s).unwrap();
                let (t, [zlo, zhi, vlo, vhi]) = pilot(&sys, (z, vy), 100, 3000, 7);
                print!(" | t{terrain}: mean T {t:.1}, z [{zlo:.3}, {zhi:.3}] vy [{vlo:.3}, {vhi:.3}]");
            }
            println!();
        }
    }
}

/// The box of apexes 200 pilot episodes visit (2000 strides at most), widened by `w` of its size
/// on each side.
fn pilot_box(sys: &Disturbed, z: f64, vy: f64, w: f64) -> (f64, f64, f64, f64) {
    let (_, [zlo, zhi, vlo, vhi]) = pilot(sys, (z, vy), 200, 2000, 11);
    let (dz, dv) = ((zhi - zlo).max(0.02), (vhi - vlo).max(0.02));
    ((zlo - dz * w).max(0.05), zhi + dz * w, (vlo - dv * w).max(0.0), vhi + dv * w)
}

/// One case's numbers.
struct Case {
    chain: f64,
    refined: Option<f64>,
    build: f64,
    solve: f64,
    mc: MonteCarlo,
}

#[allow(clippy::too_many_arguments)]
fn case(
    kind: ModelKind,
    z: f64,
    vy: f64,
    terrain: usize,
    (n, nv): (usize, usize),
    cells: usize,
    episodes: usize,
    widen: f64,
    refine: bool,
) -> Case {
    let exec = Executor::default();
    let s = settings(1e-10).unwrap();
    let model = Model::new(kind, 36.0, 0.96).unwrap();
    let g = gait_for(&model, Target { z, vy }, &Options::with_settings(s)).unwrap();
    let (mean, var) = paper_statistics(terrain).unwrap();
    let sys = Disturbed::new(model, g.control, mean, var.sqrt(), s).unwrap();
    let (z_min, z_max, vy_min, vy_max) = pilot_box(&sys, z, vy, widen);
    let states = Grid { z_min, z_max, nz: n, vy_min, vy_max, nvy: nv };
    let mesh = Mesh2 { states, cells, span: 6.0 };
    let t = Instant::now();
    let chain = Chain2::build(&sys, &mesh, &|| {}, &exec).unwrap();
    let build = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let a = chain.solve(&sys, &[(z, vy)], &Iterations::default(), &exec).unwrap();
    let solve = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let mc = monte_carlo2(&sys, &mesh, z, vy, episodes, 200_000, 5, &exec);
    let mc_s = t.elapsed().as_secs_f64();
    let outside = chain.outside.iter().zip(&a.qsd).map(|(o, p)| o * p).sum::<f64>() / a.gap;
    println!(
        "{kind} ({z}, {vy}) t{terrain}: box z [{z_min:.3}, {z_max:.3}] vy [{vy_min:.3}, {vy_max:.3}] {n}x{nv}x{cells}: nnz {} build {build:.1} s solve {solve:.2} s ({} sweeps) mfpt {:.4} 1/(1-l2) {:.2} P(T>1000) {:.4} falls beyond the box {:.1} %; MC {:.4} [{:.4}, {:.4}] censored {} ({mc_s:.1} s)",
        chain.q.value.len(), a.iterations, a.start_mfpt[0], 1.0 / a.gap, a.survival_at(0, 1000), 100.0 * outside, mc.mean, mc.low, mc.high, mc.censored
    );
    let refined = refine.then(|| {
        let fine = Chain2::build(&sys, &mesh.refined(), &|| {}, &exec).unwrap();
        let m = fine.solve(&sys, &[(z, vy)], &Iterations::default(), &exec).unwrap().start_mfpt[0];
        println!("    doubled {}x{}x{}: mfpt {m:.4}", 2 * n - 1, 2 * nv - 1, 2 * cells);
        m
    });
    Case { chain: a.start_mfpt[0], refined, build, solve, mc }
}

/// C11 (docs/robustness.md): the registered cases and clauses.
fn registered() {
    let cases = [
        (ModelKind::TdSlip, 1.01, 2.5, 4),
        (ModelKind::TdSlip, 1.06, 3.0, 4),
        (ModelKind::TdSlip, 1.06, 0.5, 6),
        (ModelKind::TdSlip, 1.03, 2.5, 6),
        (ModelKind::MdSlip, 1.2, 0.5, 4),
        (ModelKind::MdSlip, 1.01, 2.5, 4),
        (ModelKind::MdSlip, 1.06, 0.5, 6),
        (ModelKind::MdSlip, 1.01, 1.0, 6),
    ];
    let mut failed = Vec::new();
    for (kind, z, vy, terrain) in cases {
        let c = case(kind, z, vy, terrain, (120, 120), 64, 10_000, 0.2, true);
        let name = format!("{kind} ({z}, {vy}) terrain {terrain}");
        let band = (0.5 * (c.mc.high - c.mc.low)).max(0.03 * c.mc.mean);
        if c.chain <= 2000.0 && (c.chain - c.mc.mean).abs() > band {
            failed.push(format!("{name}: (a) chain {:.2} vs Monte Carlo {:.2} +- {band:.2}", c.chain, c.mc.mean));
        }
        let moved = (c.refined.unwrap() / c.chain).log10().abs();
        if moved > 0.02 {
            failed.push(format!("{name}: (b) the doubled mesh moves log10 MFPT by {moved:.4}"));
        }
        if c.build > 60.0 || c.solve > 10.0 {
            failed.push(format!("{name}: (c) build {:.1} s, solve {:.1} s", c.build, c.solve));
        }
    }
    println!(
        "C11: {}",
        if failed.is_empty() { "confirmed".to_string() } else { format!("rejected:\n{}", failed.join("\n")) }
    );
}

/// A case of one's own, from the environment.
fn one_case() {
    let kind: ModelKind = std::env::var("KIND").unwrap_or("td-slip".into()).parse().unwrap();
    let f = |k: &str, d: f64| std::env::var(k).ok().and_then(|v| v.parse().ok()).unwrap_or(d);
    let n = f("N", 120.0) as usize;
    let (z, vy, terrain) = (f("Z", 1.5), f("VY", 1.5), f("TERRAIN", 4.0) as usize);
    let (nv, cells, episodes) =
        (f("NV", n as f64) as usize, f("CELLS", 64.0) as usize, f("EPISODES", 10000.0) as usize);
    case(kind, z, vy, terrain, (n, nv), cells, episodes, f("WIDEN", 0.2), f("REFINE", 0.0) > 0.0);
}

/// Which fall ends each of 2,000 runs, and where (the frame shift of `ground_stride` written
/// out, to keep the fall's code).
fn fall_codes() {
    use hoplab::models::apex_map::{stride, Apex};
    let kind: ModelKind = std::env::var("KIND").unwrap_or("md-slip".into()).parse().unwrap();
    let f = |k: &str, d: f64| std::env::var(k).ok().and_then(|v| v.parse().ok()).unwrap_or(d);
    let (z, vy, terrain) = (f("Z", 1.2), f("VY", 1.0), f("TERRAIN", 4.0) as usize);
    let s = settings(1e-10).unwrap();
    let model = Model::new(kind, 36.0, 0.96).unwrap();
    let g = gait_for(&model, Target { z, vy }, &Options::with_settings(s)).unwrap();
    let (mean, var) = paper_statistics(terrain).unwrap();
    let mut codes = std::collections::BTreeMap::new();
    let mut lengths = Vec::new();
    for e in 0..2000 {
        let mut rng = SplitMix64::stream(3, e);
        let mut a = Apex { t: 0.0, y: 0.0, z, vy };
        for k in 1..=100_000 {
            let h = mean + var.sqrt() * rng.gaussian();
            let st =
                stride(&model, &hoplab::ground::Flat, Apex { z: a.z - h, t: 0.0, y: 0.0, ..a }, &g.control, &s, None);
            match st.next {
                Ok(n) if n.vy > 0.0 => a = Apex { z: n.z + h, ..n },
                Ok(_) => {
                    *codes.entry("slow".to_string()).or_insert(0) += 1;
                    lengths.push(k);
                    break;
                }
                Err(fall) => {
                    *codes
                        .entry(format!(
                            "{:?} at z {:.3} vy {:.3} h {:.3}",
                            fall.code(),
                            (a.z * 50.0).round() / 50.0,
                            (a.vy * 50.0).round() / 50.0,
                            (h * 20.0).round() / 20.0
                        ))
                        .or_insert(0) += 1;
                    lengths.push(k);
                    break;
                }
            }
        }
    }
    let over = lengths.iter().filter(|&&l| l > 1000).count();
    println!("mean {:.1}, P(T>1000) {:.4}", lengths.iter().sum::<usize>() as f64 / 2000.0, over as f64 / 2000.0);
    for (k, v) in codes {
        println!("{v:6} {k}");
    }
}

fn main() {
    match std::env::args().nth(1).as_deref() {
        Some("registered") => registered(),
        Some("explore") => explore(),
        Some("one-case") => one_case(),
        Some("fall-codes") => fall_codes(),
        _ => {
            eprintln!("usage: chain2d registered | explore | one-case | fall-codes (module doc)");
            std::process::exit(2);
        }
    }
}

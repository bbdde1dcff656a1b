//! Bounded ground against the sweep (issue 35; docs/robustness.md, C9): a SLIP cell of paper 2's
//! rough-terrain sweep whose start apex lies in the robust kernel of its gait's touchdown angle
//! for ground heights within mean +- H (H = max |h - mean| of the terrain) never falls in that
//! terrain's 1000-stride run. The kernel knows only the touchdown height's bounds; the sweep
//! runs the terrain's profile.
//!
//! `cargo test --release -p hoplab --test bounded_ground -- --ignored --nocapture` (about a
//! minute on 2 cores: 30 x 30 cells, terrains 2-7).

use hoplab::analysis::robustness::bounded::{robust_kernel, RobustMesh};
use hoplab::analysis::robustness::metastability::StochasticSlip;
use hoplab::experiment::settings;
use hoplab::ground::{Profile, Terrain};
use hoplab::models::{Model, ModelKind};
use hoplab::study::executor::{MemoryStore, Outcome};
use hoplab::study::grid::GridSize;
use hoplab::study::rough_sweep::RoughSweepConfig;
use hoplab::study::sweep::TerrainSet;
use hoplab::study::Executor;

/// The terrain's mean and H = max |h - mean| over its period, sampled every 1e-4 leg lengths.
fn bounds(profile: &Profile) -> (f64, f64) {
    let n = 100_000;
    let h: Vec<f64> = (0..n).map(|i| profile.height(10.0 * i as f64 / n as f64)).collect();
    let mean = h.iter().sum::<f64>() / n as f64;
    let (lo, hi) = h.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    (mean, (hi - mean).max(mean - lo))
}

#[test]
#[ignore = "about a minute: run with --ignored (docs/robustness.md, C9)"]
fn a_start_in_the_robust_kernel_never_falls_on_its_terrain() {
    let config = RoughSweepConfig {
        models: vec![ModelKind::Slip],
        terrains: TerrainSet((2..=7).collect()),
        grid: GridSize { nz: 30, nvy: 30 },
        steps: 1000,
        flat_steps: Some(1),
        perturb: 0.0,
        ..Default::default()
    };
    let exec = Executor::default();
    let Outcome::Complete(report) = config.run(&exec, &MemoryStore::new()).expect("sweep") else {
        panic!("the sweep did not complete")
    };
    let model = Model::new(ModelKind::Slip, config.k, 0.0).unwrap();
    let s = settings(config.rtol).unwrap();
    let mut broken = Vec::new();
    // The control: the kernel of the mean height alone (no bound) holds cells that fall.
    let mut unbounded_fell = 0;
    for terrain in 2..=7 {
        let profile = Profile::paper(terrain).unwrap();
        let (mean, h) = bounds(&profile);
        let (mut inside, mut gaits, mut fell) = (0, 0, 0);
        for row in report.rows.iter().filter(|r| r.terrain == terrain) {
            let Some(theta) = row.theta_td else { continue };
            gaits += 1;
            fell += row.failed_rough() as usize;
            let energy = row.z + 0.5 * row.vy * row.vy;
            let sys = StochasticSlip::new(model, energy, 1.0, s).unwrap();
            let mesh = RobustMesh::on_energy(energy, 200, 33);
            let k = robust_kernel(&sys, theta, mean - h, mean + h, &mesh, &exec).unwrap();
            let flat = robust_kernel(&sys, theta, mean, mean, &RobustMesh { samples: 2, ..mesh }, &exec).unwrap();
            unbounded_fell += (flat.contains(row.z) && row.failed_rough()) as usize;
            if k.contains(row.z) {
                inside += 1;
                if row.failed_rough() {
                    broken
                        .push(format!("terrain {terrain}, cell ({}, {}): z {} vy {}", row.iz, row.ivy, row.z, row.vy));
                }
            }
        }
        println!(
            "terrain {terrain}: mean {mean:.5}, H {h:.5}; {gaits} cells with a gait, {fell} fell; {inside} start in the robust kernel"
        );
    }
    assert!(broken.is_empty(), "cells inside the robust kernel that fell:\n{}", broken.join("\n"));
    println!("the mean height's kernel (no bound) holds {unbounded_fell} cells that fell");
    assert!(unbounded_fell > 0, "without the bound no start inside falls: the test would not see a wrong bound");
}

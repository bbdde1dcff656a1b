//! Timing aid: open-loop and deadbeat runs on an n x n paper grid, terrain 3
//! (`cargo run --release --example sweep_timing -- 6 1000`).
use hoplab::analysis::gaits::fixed_point::Options;
use hoplab::analysis::terrain::deadbeat::closed_loop;
use hoplab::analysis::terrain::rough_terrain::{gait_for, open_loop, paper_grid};
use hoplab::ground::Profile;
use hoplab::hybrid::Settings;
use hoplab::models::apex_map::Target;
use hoplab::models::{Model, ModelKind};
fn main() {
    let a: Vec<usize> = std::env::args().skip(1).filter_map(|s| s.parse().ok()).collect();
    let (n, steps) = (a.first().copied().unwrap_or(6), a.get(1).copied().unwrap_or(1000));
    let s = Settings::with_tolerance(1e-10, 1e-10);
    let o = Options { settings: s, ..Options::default() };
    let terrain = Profile::paper(3).unwrap();
    let g = paper_grid(n, n);
    for (kind, c) in [(ModelKind::Slip, 0.0), (ModelKind::MdSlip, 0.96), (ModelKind::TdSlip, 0.96)] {
        let m = Model::new(kind, 36.0, c).unwrap();
        let (mut t_gait, mut t_open, mut t_db, mut strides, mut db_steps, mut evals) = (0.0, 0.0, 0.0, 0, 0, 0.0);
        for k in 0..g.cells() {
            let target = Target { z: g.z(k / n), vy: g.vy(k % n) };
            let t0 = std::time::Instant::now();
            let Ok(gait) = gait_for(&m, target, &o) else { continue };
            t_gait += t0.elapsed().as_secs_f64();
            let t0 = std::time::Instant::now();
            let r = open_loop(&m, &terrain, target, &gait.control, steps, steps, &s);
            t_open += t0.elapsed().as_secs_f64();
            strides += r.rough.steps + r.flat.map_or(0, |f| f.steps);

            let t0 = std::time::Instant::now();
            let d = closed_loop(&m, &terrain, target, &gait.control, steps, &s, |_, _| {}).unwrap();
            t_db += t0.elapsed().as_secs_f64();
            db_steps += d.steps;
            evals += d.evaluations_per_step * d.steps as f64;
        }
        println!(
            "{kind:?}: gaits {:.1} ms/cell; open loop {strides} strides {:.2} us/stride; deadbeat {db_steps} steps {:.2} us/step, {:.2} evals/step",
            t_gait / g.cells() as f64 * 1e3,
            t_open / strides as f64 * 1e6,
            t_db / db_steps as f64 * 1e6,
            evals / db_steps as f64
        );
    }
}

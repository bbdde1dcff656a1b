//! Timing aid: stability maps of each model on an n x n grid (`cargo run --release --example map_timing -- 20`).
use hoplab::analysis::gaits::fixed_point::{Options, Unknowns};
use hoplab::analysis::gaits::stability_map::{stability_map, stable_share, Grid};
use hoplab::models::{Model, ModelKind};
fn main() {
    let n: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(20);
    for (kind, c) in [(ModelKind::Slip, 0.0), (ModelKind::MdSlip, 0.96), (ModelKind::TdSlip, 0.96)] {
        let m = Model::new(kind, 36.0, c).unwrap();
        let u = Unknowns::natural(&m).unwrap();
        let t0 = std::time::Instant::now();
        let rtol: f64 = std::env::var("RTOL").ok().and_then(|s| s.parse().ok()).unwrap_or(1e-12);
        let o = Options { settings: hoplab::hybrid::Settings::with_tolerance(rtol, rtol), ..Options::default() };
        let cells = stability_map(&m, u, &Grid::paper(n, n), &o, &|| {}, &hoplab::study::Executor::default()).unwrap();
        let secs = t0.elapsed().as_secs_f64();
        let gaits = cells.iter().filter(|c| c.gait.is_ok()).count();
        let th_max = cells.iter().filter_map(|c| c.gait.as_ref().ok()).map(|g| g.control.theta_td).fold(0.0, f64::max);
        println!("max theta {th_max:.3}");
        println!(
            "{:?}: {n}x{n} in {secs:.2} s ({:.3} ms/cell), gaits {gaits}, stable share {:.3}",
            kind,
            secs / (n * n) as f64 * 1e3,
            stable_share(&cells)
        );
    }
}

//! Profiling aid: one SLIP stride in a loop (`perf record` target).
use hoplab::ground::Flat;
use hoplab::hybrid::Settings;
use hoplab::models::apex_map::{stride, Apex};
use hoplab::models::{Control, Model, ModelKind};
fn main() {
    let kind = match std::env::args().nth(1).as_deref() {
        Some("md") => ModelKind::MdSlip,
        _ => ModelKind::Slip,
    };
    let c = if kind == ModelKind::Slip { 0.0 } else { 0.96 };
    let th = if kind == ModelKind::Slip { 0.4349372362269446 } else { 0.49531462848264696 };
    let m = Model::new(kind, 36.0, c).unwrap();
    let s = Settings::with_tolerance(1e-10, 1e-10);
    let a = Apex::new(1.02, 2.3).unwrap();
    let t0 = std::time::Instant::now();
    let n: usize = std::env::var("N").ok().and_then(|s| s.parse().ok()).unwrap_or(200_000);
    for _ in 0..n {
        std::hint::black_box(stride(&m, &Flat, a, &Control::slip(th), &s, None));
    }
    println!("{:.3} us/stride", t0.elapsed().as_secs_f64() / n as f64 * 1e6);
}

//! Timing aid: mean stride time of each model at one fixed point, flat and terrain 3
//! (`cargo run --release --example stride_timing`; RTOL=1e-10 to change the tolerance).
use hoplab::analysis::gaits::fixed_point::{fixed_points, Options, Unknowns};
use hoplab::ground::{Flat, Profile};
use hoplab::hybrid::Settings;
use hoplab::models::apex_map::Target;
use hoplab::models::apex_map::{run_strides, Apex};
use hoplab::models::{Model, ModelKind};
fn main() {
    let rtol: f64 = std::env::var("RTOL").ok().and_then(|s| s.parse().ok()).unwrap_or(1e-12);
    let s = Settings::with_tolerance(rtol, rtol);
    let terrain = Profile::paper(3).unwrap();
    for (kind, c) in [(ModelKind::Slip, 0.0), (ModelKind::MdSlip, 0.96), (ModelKind::TdSlip, 0.96)] {
        let m = Model::new(kind, 36.0, c).unwrap();
        let target = Target { z: 1.3, vy: 1.5 };
        let fp = fixed_points(&m, target, Unknowns::natural(&m).unwrap(), &Options::default()).unwrap();
        let fp = fp.iter().find(|f| f.stability.stable).unwrap_or(&fp[0]);
        let start = Apex::new(target.z, target.vy).unwrap();
        for (name, n) in [("flat", 2000usize), ("terrain3", 2000)] {
            let t0 = std::time::Instant::now();
            let v = if name == "flat" {
                run_strides(&m, &Flat, start, &fp.control, n, &s)
            } else {
                run_strides(&m, &terrain, start, &fp.control, n, &s)
            };
            let secs = t0.elapsed().as_secs_f64();
            println!(
                "{kind:?} {name}: {} strides, {:.2} us/stride, stable {}",
                v.len(),
                secs / v.len() as f64 * 1e6,
                fp.stability.stable
            );
        }
    }
}

//! Times the 10 s vertical-hopper run (docs/performance.md) and prints its outcome.
//! `cargo run --release -p hoplab --example hopper_timing -- [thrust] [stroke] [duration] [rtol]`

use hoplab::analysis::contact::vertical_hopper::VerticalHopper;
use hoplab::hybrid::Settings;
use std::time::Instant;

fn main() {
    let arg = |i: usize, d: f64| std::env::args().nth(i).and_then(|s| s.parse().ok()).unwrap_or(d);
    let h = VerticalHopper {
        thrust: arg(1, 60.0),
        stroke: arg(2, 0.01),
        duration: arg(3, 10.0),
        ..VerticalHopper::benchmark(10.0)
    };
    let rtol = arg(4, 1e-8);
    let s = Settings::with_tolerance(rtol, 1e-2 * rtol);
    let t0 = Instant::now();
    let mut runs = 0;
    let out = loop {
        let out = h.run(&s, 0.0).expect("run");
        runs += 1;
        if t0.elapsed().as_secs_f64() > 1.0 {
            break out;
        }
    };
    let wall = t0.elapsed().as_secs_f64() / runs as f64;
    let last: Vec<_> = out.apex_heights.iter().rev().take(5).rev().map(|a| format!("{a:.5}")).collect();
    println!(
        "{} hops, {} contacts, {} rebounds, {} recompressions, crater {:.5} mm / {} impacts, max force {:.1} N, last apexes {:?}, energy error {:.1e}",
        out.hops, out.contacts, out.rebounds, out.recompressions, 1e3 * out.crater_depth, out.impacts, out.max_force, last, out.energy_balance_error
    );
    println!("wall {:.4} s per run ({runs} runs), real-time factor {:.0}", wall, h.duration / wall);
}

//! Prints the bounds of the paper terrains (`cargo run --release --example terrain_bounds`).
use hoplab::ground::{Profile, Terrain};
fn main() {
    for i in 1..=7 {
        let p = Profile::paper(i).unwrap();
        let b = p.bounds();
        println!(
            "terrain {i}: max height {:.3} slope {:.3} curvature {:.2} safe angle {:.3} rad",
            b.max_height,
            b.max_slope,
            b.max_curvature,
            b.safe_leg_angle()
        );
    }
}

//! N-step capture basins of the kernel machinery against a closed form that shares none of its
//! code: Koolen, de Boer, Rebula, Goswami & Pratt, "Capturability-based analysis and control of
//! legged locomotion, Part 1" (IJRR 31(10), 2012), Sect. 5's point-foot linear inverted pendulum.
//!
//! The model (test-only): x'' = omega^2 x about the stance foot; a step at the minimum step time
//! dt_s to a foot offset u, |u| <= l_max, from the stance foot. With the instantaneous capture
//! point xi = x + x'/omega, xi(t) = xi_0 e^(omega t) about a point foot, so the state is N-step
//! capturable exactly when |xi| <= d_N, d_0 = 0, d_N = (d_(N-1) + l_max) e^(-omega dt_s)
//! (stepping as early as allowed is best), d_inf = l_max b / (1 - b), b = e^(-omega dt_s).
//!
//! On a (x, x') grid with nearest binning (a next state snaps to its nearest node; leaving the
//! grid is a fall), the target the nodes with |xi| within half a cell: each level's boundary
//! must lie within one cell (dx + dv / omega in xi) of d_N, N = 0..4 and infinity.

use hoplab::analysis::robustness::basins::linspace;
use hoplab::analysis::robustness::kernel::{capture_levels, NextIndex, StateShape, Successors, NEVER};
use hoplab::analysis::robustness::viability::Axis;

const OMEGA: f64 = 1.0;
const DT_S: f64 = 0.7;
const L_MAX: f64 = 1.0;

#[test]
fn lip_capture_basins_match_koolens_closed_form() {
    let xs = Axis::new("x", linspace(-2.0, 2.0, 161)).unwrap();
    let vs = Axis::new("v", linspace(-2.0, 2.0, 161)).unwrap();
    let us = linspace(-L_MAX, L_MAX, 161);
    let (dx, dv) = (xs.values[1] - xs.values[0], vs.values[1] - vs.values[0]);
    let cell = dx + dv / OMEGA;
    let (ch, sh) = ((OMEGA * DT_S).cosh(), (OMEGA * DT_S).sinh());
    let (nx, nv, na) = (xs.len(), vs.len(), us.len());
    let mut next = Vec::with_capacity(nx * nv * na);
    let mut fail = Vec::with_capacity(nx * nv * na);
    for &x in &xs.values {
        for &v in &vs.values {
            for &u in &us {
                // The pendulum over one step time about the stance foot, then the new foot at u.
                let (x1, v1) = (x * ch + v / OMEGA * sh - u, x * OMEGA * sh + v * ch);
                let out = x1.abs() > 2.0 + dx / 2.0 || v1.abs() > 2.0 + dv / 2.0;
                fail.push(out);
                next.push((xs.nearest(x1) * nv + vs.nearest(v1)) as u64);
            }
        }
    }
    let shape = StateShape::new(vec![nx, nv]).unwrap();
    let succ = Successors::new(&shape, next, &fail, |_| NextIndex::Node).unwrap();
    let xi = |s: usize| xs.values[s / nv] + vs.values[s % nv] / OMEGA;
    let target: Vec<bool> = (0..nx * nv).map(|s| xi(s).abs() <= cell / 2.0).collect();
    let level = capture_levels(&succ, na, &target);

    let b = (-OMEGA * DT_S).exp();
    let mut d = vec![0.0];
    for n in 1..=4 {
        d.push((d[n - 1] + L_MAX) * b);
    }
    let d_inf = L_MAX * b / (1.0 - b);
    let mut checked = 0;
    for (n, &dn) in d.iter().enumerate() {
        for (s, &l) in level.iter().enumerate() {
            let r = xi(s).abs();
            if r <= dn - cell {
                assert!(l <= n as u32, "N = {n}: xi {r:.4} inside d_N {dn:.4} has level {l}");
                checked += 1;
            }
            if r >= dn + cell {
                assert!(l > n as u32, "N = {n}: xi {r:.4} outside d_N {dn:.4} has level {l}");
                checked += 1;
            }
        }
    }
    for (s, &l) in level.iter().enumerate() {
        let r = xi(s).abs();
        if r <= d_inf - cell {
            assert!(l != NEVER, "xi {r:.4} inside d_inf {d_inf:.4} is never captured");
        }
        if r >= d_inf + cell {
            assert_eq!(l, NEVER, "xi {r:.4} outside d_inf {d_inf:.4} is captured at level {l}");
        }
    }
    // Every level is reached, and the deepest finite level is bounded (the basins nest to d_inf).
    for n in 0..=4u32 {
        assert!(level.contains(&n), "no state at level {n}");
    }
    assert!(checked > 50_000, "{checked}");
}

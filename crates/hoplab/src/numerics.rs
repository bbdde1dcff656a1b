//! General solvers used across the analyses (the gait searches, the deadbeat controller): small
//! fixed-size problems where a dense crate would add allocation and nothing else. Brent's root
//! finder lives with the engine (`hybrid::root`), which locates events with it.

/// Damped Newton iteration on two unknowns with a forward-difference Jacobian.
pub fn newton2(f: &dyn Fn([f64; 2]) -> Option<[f64; 2]>, x0: [f64; 2], tol: f64) -> Option<[f64; 2]> {
    let fd = |x: [f64; 2], r: [f64; 2]| -> Option<[[f64; 2]; 2]> {
        let h = 1e-7;
        let c0 = f([x[0] + h, x[1]])?;
        let c1 = f([x[0], x[1] + h])?;
        Some([[(c0[0] - r[0]) / h, (c1[0] - r[0]) / h], [(c0[1] - r[1]) / h, (c1[1] - r[1]) / h]])
    };
    newton2_with(f, &fd, x0, tol)
}

/// Damped Newton iteration on two unknowns with the Jacobian `jac(x, f(x))`.
pub fn newton2_with(
    f: &dyn Fn([f64; 2]) -> Option<[f64; 2]>,
    jac: &dyn Fn([f64; 2], [f64; 2]) -> Option<[[f64; 2]; 2]>,
    x0: [f64; 2],
    tol: f64,
) -> Option<[f64; 2]> {
    let norm = |r: [f64; 2]| r[0].abs().max(r[1].abs());
    let mut x = x0;
    let mut r = f(x)?;
    for _ in 0..40 {
        if norm(r) <= tol {
            return Some(x);
        }
        let j = jac(x, r)?;
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let dx = [(j[1][1] * r[0] - j[0][1] * r[1]) / det, (-j[1][0] * r[0] + j[0][0] * r[1]) / det];
        // Halve the step until the residual decreases.
        let mut lambda = 1.0;
        loop {
            let xn = [x[0] - lambda * dx[0], x[1] - lambda * dx[1]];
            if let Some(rn) = f(xn) {
                if norm(rn) < norm(r) {
                    x = xn;
                    r = rn;
                    break;
                }
            }
            lambda *= 0.5;
            if lambda < 1e-4 {
                return None;
            }
        }
    }
    (norm(r) <= tol).then_some(x)
}

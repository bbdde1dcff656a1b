//! Scalar root finding on a bracket: Brent's method (inverse quadratic interpolation, secant and
//! bisection), used to locate guard crossings on dense output and on closed-form phases.
//!
//! Hand-written because it runs on closures over stack data inside the stepping loop (no allocation,
//! no trait objects); tested against known roots in this file.

/// Finds `t` in `[a, b]` with `f(t) = 0`, given `fa = f(a)` and `fb = f(b)` of opposite signs (or
/// one of them zero). Returns the end of the final bracket on the side where `f` has the sign of
/// `fb` (the side "after" the crossing when `a < b`), so that a located event never lies before
/// its crossing. Stops when the bracket is narrower than `xtol`.
pub fn brent<F: FnMut(f64) -> f64>(mut f: F, a: f64, b: f64, fa: f64, fb: f64, xtol: f64) -> Option<f64> {
    if fa == 0.0 {
        return Some(a);
    }
    if fb == 0.0 {
        return Some(b);
    }
    if fa.signum() == fb.signum() || !fa.is_finite() || !fb.is_finite() {
        return None;
    }
    let after_sign = fb.signum();
    // Brent's zeroin: b is the best estimate, [b, c] brackets the root, a is the previous b.
    let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..300 {
        if fb.signum() == fc.signum() {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * xtol;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            // Return the end of the final bracket on the far side of the crossing.
            return Some(if fb == 0.0 || fb.signum() == after_sign { b } else { c });
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q) = if a == c {
                (2.0 * xm * s, 1.0 - s) // secant
            } else {
                let qq = fa / fc;
                let r = fb / fc; // inverse quadratic interpolation
                (s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0)), (qq - 1.0) * (r - 1.0) * (s - 1.0))
            };
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * xm * q - (tol1 * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = f(b);
        if !fb.is_finite() {
            return None;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_simple_roots_to_tolerance() {
        type Case = (fn(f64) -> f64, f64, f64, f64);
        let cases: [Case; 4] = [
            (|x| x * x - 2.0, 0.0, 2.0, std::f64::consts::SQRT_2),
            (|x| x.cos() - x, 0.0, 1.0, 0.739_085_133_215_160_6),
            (|x| (x - 1.0).powi(3), 0.0, 3.0, 1.0),
            (|x| (-x).exp() - 0.5, 0.0, 5.0, std::f64::consts::LN_2),
        ];
        for (f, a, b, root) in cases {
            let r = brent(f, a, b, f(a), f(b), 1e-14).unwrap();
            assert!((r - root).abs() < 1e-12, "root {r} vs {root}");
        }
    }

    #[test]
    fn returned_point_lies_after_the_crossing() {
        let f = |x: f64| 0.3 - x;
        let r = brent(f, 0.0, 1.0, f(0.0), f(1.0), 1e-13).unwrap();
        assert!(r >= 0.3 && r - 0.3 < 1e-12);
    }

    #[test]
    fn rejects_a_bracket_without_sign_change() {
        assert!(brent(|x| x * x + 1.0, -1.0, 1.0, 2.0, 2.0, 1e-12).is_none());
    }

    #[test]
    fn counts_few_evaluations_on_smooth_functions() {
        let mut n = 0;
        let f = |x: f64| {
            n += 1;
            x.sin() - 0.5
        };
        let r = brent(f, 0.0, 1.5, -0.5, 1.5f64.sin() - 0.5, 1e-14).unwrap();
        assert!((r - std::f64::consts::FRAC_PI_6).abs() < 1e-13);
        assert!(n < 20, "{n} evaluations");
    }
}

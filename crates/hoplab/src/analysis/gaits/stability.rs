//! Linear stability of periodic gaits (paper 2, eqs. 38-42): the Jacobian of the apex map by
//! finite differences, its eigenvalues, and the verdict.

use crate::ground::Flat;
use crate::hybrid::Settings;
use crate::models::apex_map::{stride, Apex};
use crate::models::{Control, Fall, Stance};

/// A complex eigenvalue.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Eigenvalue {
    pub re: f64,
    pub im: f64,
}

impl Eigenvalue {
    pub fn abs(&self) -> f64 {
        self.re.hypot(self.im)
    }
}

/// Eigenvalues of a 2x2 matrix, from its trace and determinant (larger real part first).
pub fn eigenvalues(j: &[[f64; 2]; 2]) -> [Eigenvalue; 2] {
    let tr = j[0][0] + j[1][1];
    let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
    let disc = 0.25 * tr * tr - det;
    if disc >= 0.0 {
        // Stable form: the larger root first, the other from the product det.
        let big = 0.5 * tr + disc.sqrt().copysign(tr);
        let other = if big != 0.0 { det / big } else { 0.5 * tr - disc.sqrt() };
        let (a, b) = if big >= other { (big, other) } else { (other, big) };
        [Eigenvalue { re: a, im: 0.0 }, Eigenvalue { re: b, im: 0.0 }]
    } else {
        let im = (-disc).sqrt();
        [Eigenvalue { re: 0.5 * tr, im }, Eigenvalue { re: 0.5 * tr, im: -im }]
    }
}

/// Finite-difference scheme for the Jacobian.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Difference {
    /// Eq. 39: (F(w + h e_i) - F(w)) / h.
    Forward,
    /// (F(w + h e_i) - F(w - h e_i)) / (2 h).
    Central,
}

/// The Jacobian d(z_a1, ydot_a1)/d(z_a0, ydot_a0) of the apex map on flat ground (eq. 38),
/// by finite differences with step `h` (the paper uses 1e-5).
pub fn apex_jacobian<S: Stance>(
    model: &S,
    z: f64,
    vy: f64,
    control: &Control,
    settings: &Settings,
    h: f64,
    scheme: Difference,
) -> Result<[[f64; 2]; 2], Fall> {
    let map = |z: f64, vy: f64| -> Result<(f64, f64), Fall> {
        let a = stride(model, &Flat, Apex { t: 0.0, y: 0.0, z, vy }, control, settings, None).next?;
        Ok((a.z, a.vy))
    };
    let mut j = [[0.0; 2]; 2];
    let base = if scheme == Difference::Forward { Some(map(z, vy)?) } else { None };
    for col in 0..2 {
        let (dz, dv) = if col == 0 { (h, 0.0) } else { (0.0, h) };
        let plus = map(z + dz, vy + dv)?;
        let (minus, width) = match base {
            Some(b) => (b, h),
            None => (map(z - dz, vy - dv)?, 2.0 * h),
        };
        j[0][col] = (plus.0 - minus.0) / width;
        j[1][col] = (plus.1 - minus.1) / width;
    }
    Ok(j)
}

/// Stability of a periodic gait.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Stability {
    pub eigenvalues: [Eigenvalue; 2],
    /// Index of the trivial eigenvalue 1 of a gait family (conservative SLIP, symmetric MD-SLIP),
    /// which the verdict ignores (paper 2, Sect. 4.1).
    pub trivial: Option<usize>,
    /// The largest magnitude that decides stability.
    pub max_abs: f64,
    pub stable: bool,
}

/// Verdict: stable when every eigenvalue that counts has magnitude < 1. For a model whose
/// periodic gaits come in a one-parameter family, the eigenvalue closest to 1 is the trivial one
/// along the family and does not count.
pub fn classify(eigenvalues: [Eigenvalue; 2], family: bool) -> Stability {
    let trivial = family.then(|| {
        let d = |e: &Eigenvalue| (e.re - 1.0).hypot(e.im);
        if d(&eigenvalues[0]) <= d(&eigenvalues[1]) {
            0
        } else {
            1
        }
    });
    let max_abs = (0..2).filter(|&i| Some(i) != trivial).map(|i| eigenvalues[i].abs()).fold(0.0, f64::max);
    Stability { eigenvalues, trivial, max_abs, stable: max_abs < 1.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvalues_of_known_matrices() {
        let e = eigenvalues(&[[2.0, 0.0], [0.0, 0.5]]);
        assert_eq!((e[0].re, e[1].re), (2.0, 0.5));
        let e = eigenvalues(&[[0.0, -1.0], [1.0, 0.0]]); // rotation: +-i
        assert!((e[0].im.abs() - 1.0).abs() < 1e-15 && e[0].re == 0.0);
        let e = eigenvalues(&[[1.0, 2.0], [3.0, 4.0]]); // (5 +- sqrt(33))/2
        assert!((e[0].re - (5.0 + 33f64.sqrt()) / 2.0).abs() < 1e-14);
        assert!((e[1].re - (5.0 - 33f64.sqrt()) / 2.0).abs() < 1e-14);
    }

    #[test]
    fn family_verdict_ignores_the_trivial_eigenvalue() {
        let e = [Eigenvalue { re: 1.0000001, im: 0.0 }, Eigenvalue { re: 0.4, im: 0.0 }];
        let s = classify(e, true);
        assert_eq!(s.trivial, Some(0));
        assert!(s.stable && (s.max_abs - 0.4).abs() < 1e-15);
        assert!(!classify(e, false).stable);
    }
}

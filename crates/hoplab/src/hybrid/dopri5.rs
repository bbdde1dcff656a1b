//! Dormand-Prince 5(4) with FSAL and Shampine's 4th-order continuous extension (dense output),
//! on fixed-size arrays: no heap allocation per step. Coefficients from Hairer, Norsett & Wanner,
//! *Solving ODEs I*, Table 5.2 and the `dopri5` dense-output coefficients.

use super::{Dense, Method, Phase, RkStages, Trial};

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error estimate: 5th-order minus embedded 4th-order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Shampine).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Dormand-Prince 5(4). Keeps the stages of its last trial for dense output and FSAL.
#[derive(Debug, Clone)]
pub struct Dopri5<const N: usize> {
    s: RkStages<N, 7>,
}

impl<const N: usize> Default for Dopri5<N> {
    fn default() -> Self {
        Self { s: RkStages::default() }
    }
}

/// Dense output over one accepted step `[t0, t0 + h]`.
#[derive(Debug, Clone, Copy)]
pub struct Dopri5Dense<const N: usize> {
    t0: f64,
    h: f64,
    r: [[f64; N]; 5],
}

impl<const N: usize> Dense<N> for Dopri5Dense<N> {
    fn t_start(&self) -> f64 {
        self.t0
    }
    fn t_end(&self) -> f64 {
        self.t0 + self.h
    }
    #[inline]
    fn eval(&self, t: f64) -> [f64; N] {
        let s = (t - self.t0) / self.h;
        let s1 = 1.0 - s;
        let r = &self.r;
        let mut y = [0.0; N];
        for i in 0..N {
            y[i] = r[0][i] + s * (r[1][i] + s1 * (r[2][i] + s * (r[3][i] + s1 * r[4][i])));
        }
        y
    }
}

#[inline(always)]
fn stage<const N: usize, const M: usize>(x: &[f64; N], h: f64, k: &[[f64; N]; 7], a: [(usize, f64); M]) -> [f64; N] {
    let mut y = *x;
    for (j, c) in a {
        for i in 0..N {
            y[i] += h * c * k[j][i];
        }
    }
    y
}

impl<const N: usize> Method<N> for Dopri5<N> {
    type Dense = Dopri5Dense<N>;
    const ORDER: f64 = 5.0;

    fn reset(&mut self) {
        self.s.fsal = false;
    }

    fn try_step<P: Phase<N, G>, const G: usize>(
        &mut self,
        phase: &P,
        t: f64,
        x: &[f64; N],
        h: f64,
        rtol: f64,
        atol: f64,
    ) -> Trial<N> {
        self.s.begin(phase, t, x, h, 6);
        let k = &mut self.s.k;
        k[1] = phase.derivative(t + C2 * h, &stage(x, h, k, [(0, A21)]));
        k[2] = phase.derivative(t + C3 * h, &stage(x, h, k, [(0, A31), (1, A32)]));
        k[3] = phase.derivative(t + C4 * h, &stage(x, h, k, [(0, A41), (1, A42), (2, A43)]));
        k[4] = phase.derivative(t + C5 * h, &stage(x, h, k, [(0, A51), (1, A52), (2, A53), (3, A54)]));
        k[5] = phase.derivative(t + h, &stage(x, h, k, [(0, A61), (1, A62), (2, A63), (3, A64), (4, A65)]));
        let x_new = stage(x, h, k, [(0, A71), (2, A73), (3, A74), (4, A75), (5, A76)]);
        k[6] = phase.derivative(t + h, &x_new);
        self.s.x_new = x_new;
        self.s.fsal = true;
        let mut err2 = 0.0;
        let mut finite = true;
        for i in 0..N {
            let e = h * (E1 * k[0][i] + E3 * k[2][i] + E4 * k[3][i] + E5 * k[4][i] + E6 * k[5][i] + E7 * k[6][i]);
            let sc = atol + rtol * x[i].abs().max(x_new[i].abs());
            err2 += (e / sc) * (e / sc);
            finite &= x_new[i].is_finite() && k[6][i].is_finite();
        }
        let err = (err2 / N as f64).sqrt();
        Trial { x_new, err: if err.is_finite() && finite { err } else { f64::INFINITY } }
    }

    fn end_slopes(&self) -> (&[f64; N], &[f64; N]) {
        (&self.s.k[0], &self.s.k[6])
    }

    fn dense<P: Phase<N, G>, const G: usize>(&mut self, _phase: &P) -> Dopri5Dense<N> {
        let (k, h) = (&self.s.k, self.s.h);
        let mut r = [[0.0; N]; 5];
        for i in 0..N {
            let dy = self.s.x_new[i] - self.s.x[i];
            let bspl = h * k[0][i] - dy;
            r[0][i] = self.s.x[i];
            r[1][i] = dy;
            r[2][i] = bspl;
            r[3][i] = dy - h * k[6][i] - bspl;
            r[4][i] = h * (D1 * k[0][i] + D3 * k[2][i] + D4 * k[3][i] + D5 * k[4][i] + D6 * k[5][i] + D7 * k[6][i]);
        }
        Dopri5Dense { t0: self.s.t, h, r }
    }
}

//! DOP853: Dormand & Prince's explicit Runge-Kutta method of order 8 with a 5(3) combined error
//! estimate and a 7th-order dense output that costs three extra stages, built only for steps
//! that need it (Hairer, Norsett & Wanner, *Solving ODEs I*, 2nd ed., Sect. II.10; coefficients
//! of the published tableau, checked by the order tests at the end of this file). The default
//! method of hoplab's smooth stance phases: at tolerances of 1e-10 and below it takes about a
//! quarter of the steps of Dopri5 (docs/integrator.md).

use super::{Dense, Method, Phase, RkStages, Trial};
use crate::real::{Norm, Real};

/// Nodes c_i of the 16 stages (12 for the step, FSAL stage 12 at c = 1, 3 for dense output).
const C: [f64; 16] = [
    0.0,
    0.05260015195876773,
    0.0789002279381516,
    0.1183503419072274,
    0.2816496580927726,
    0.3333333333333333,
    0.25,
    0.3076923076923077,
    0.6512820512820513,
    0.6,
    0.8571428571428571,
    1.0,
    1.0,
    0.1,
    0.2,
    0.7777777777777778,
];
/// Non-zero a_ij of each stage row: (j, a_ij). Row 12 holds the weights b_j of the 8th-order solution.
const A1: [(usize, f64); 1] = [(0, 0.05260015195876773)];
const A2: [(usize, f64); 2] = [(0, 0.0197250569845379), (1, 0.0591751709536137)];
const A3: [(usize, f64); 2] = [(0, 0.02958758547680685), (2, 0.08876275643042054)];
const A4: [(usize, f64); 3] = [(0, 0.2413651341592667), (2, -0.8845494793282861), (3, 0.924834003261792)];
const A5: [(usize, f64); 3] = [(0, 0.037037037037037035), (3, 0.17082860872947386), (4, 0.12546768756682242)];
const A6: [(usize, f64); 4] = [(0, 0.037109375), (3, 0.17025221101954405), (4, 0.06021653898045596), (5, -0.017578125)];
const A7: [(usize, f64); 5] = [
    (0, 0.03709200011850479),
    (3, 0.17038392571223998),
    (4, 0.10726203044637328),
    (5, -0.015319437748624402),
    (6, 0.008273789163814023),
];
const A8: [(usize, f64); 6] = [
    (0, 0.6241109587160757),
    (3, -3.3608926294469414),
    (4, -0.868219346841726),
    (5, 27.59209969944671),
    (6, 20.154067550477894),
    (7, -43.48988418106996),
];
const A9: [(usize, f64); 7] = [
    (0, 0.47766253643826434),
    (3, -2.4881146199716677),
    (4, -0.590290826836843),
    (5, 21.230051448181193),
    (6, 15.279233632882423),
    (7, -33.28821096898486),
    (8, -0.020331201708508627),
];
const A10: [(usize, f64); 8] = [
    (0, -0.9371424300859873),
    (3, 5.186372428844064),
    (4, 1.0914373489967295),
    (5, -8.149787010746927),
    (6, -18.52006565999696),
    (7, 22.739487099350505),
    (8, 2.4936055526796523),
    (9, -3.0467644718982196),
];
const A11: [(usize, f64); 9] = [
    (0, 2.273310147516538),
    (3, -10.53449546673725),
    (4, -2.0008720582248625),
    (5, -17.9589318631188),
    (6, 27.94888452941996),
    (7, -2.8589982771350235),
    (8, -8.87285693353063),
    (9, 12.360567175794303),
    (10, 0.6433927460157636),
];
const A12: [(usize, f64); 8] = [
    (0, 0.054293734116568765),
    (5, 4.450312892752409),
    (6, 1.8915178993145003),
    (7, -5.801203960010585),
    (8, 0.3111643669578199),
    (9, -0.1521609496625161),
    (10, 0.20136540080403034),
    (11, 0.04471061572777259),
];
const A13: [(usize, f64); 8] = [
    (0, 0.056167502283047954),
    (6, 0.25350021021662483),
    (7, -0.2462390374708025),
    (8, -0.12419142326381637),
    (9, 0.15329179827876568),
    (10, 0.00820105229563469),
    (11, 0.007567897660545699),
    (12, -0.008298),
];
const A14: [(usize, f64); 8] = [
    (0, 0.03183464816350214),
    (5, 0.028300909672366776),
    (6, 0.053541988307438566),
    (7, -0.05492374857139099),
    (10, -0.00010834732869724932),
    (11, 0.0003825710908356584),
    (12, -0.00034046500868740456),
    (13, 0.1413124436746325),
];
const A15: [(usize, f64); 8] = [
    (0, -0.42889630158379194),
    (5, -4.697621415361164),
    (6, 7.683421196062599),
    (7, 4.06898981839711),
    (8, 0.3567271874552811),
    (12, -0.0013990241651590145),
    (13, 2.9475147891527724),
    (14, -9.15095847217987),
];
const E3: [(usize, f64); 8] = [
    (0, -0.18980075407240762),
    (5, 4.450312892752409),
    (6, 1.8915178993145003),
    (7, -5.801203960010585),
    (8, -0.4226823213237919),
    (9, -0.1521609496625161),
    (10, 0.20136540080403034),
    (11, 0.02265179219836082),
];
const E5: [(usize, f64); 8] = [
    (0, 0.01312004499419488),
    (5, -1.2251564463762044),
    (6, -0.4957589496572502),
    (7, 1.6643771824549864),
    (8, -0.35032884874997366),
    (9, 0.3341791187130175),
    (10, 0.08192320648511571),
    (11, -0.022355307863886294),
];
const D0: [(usize, f64); 12] = [
    (0, -8.428938276109013),
    (5, 0.5667149535193777),
    (6, -3.0689499459498917),
    (7, 2.38466765651207),
    (8, 2.117034582445028),
    (9, -0.871391583777973),
    (10, 2.2404374302607883),
    (11, 0.6315787787694688),
    (12, -0.08899033645133331),
    (13, 18.148505520854727),
    (14, -9.194632392478356),
    (15, -4.436036387594894),
];
const D1: [(usize, f64); 12] = [
    (0, 10.427508642579134),
    (5, 242.28349177525817),
    (6, 165.20045171727028),
    (7, -374.5467547226902),
    (8, -22.113666853125306),
    (9, 7.733432668472264),
    (10, -30.674084731089398),
    (11, -9.332130526430229),
    (12, 15.697238121770845),
    (13, -31.139403219565178),
    (14, -9.35292435884448),
    (15, 35.81684148639408),
];
const D2: [(usize, f64); 12] = [
    (0, 19.985053242002433),
    (5, -387.0373087493518),
    (6, -189.17813819516758),
    (7, 527.8081592054236),
    (8, -11.57390253995963),
    (9, 6.8812326946963),
    (10, -1.0006050966910838),
    (11, 0.7777137798053443),
    (12, -2.778205752353508),
    (13, -60.19669523126412),
    (14, 84.32040550667716),
    (15, 11.99229113618279),
];
const D3: [(usize, f64); 12] = [
    (0, -25.69393346270375),
    (5, -154.18974869023643),
    (6, -231.5293791760455),
    (7, 357.6391179106141),
    (8, 93.40532418362432),
    (9, -37.45832313645163),
    (10, 104.0996495089623),
    (11, 29.8402934266605),
    (12, -43.53345659001114),
    (13, 96.32455395918828),
    (14, -39.17726167561544),
    (15, -149.72683625798564),
];

/// DOP853 with the stages of its last trial.
#[derive(Debug, Clone)]
pub struct Dop853<const N: usize> {
    s: RkStages<N, 16>,
}

impl<const N: usize> Default for Dop853<N> {
    fn default() -> Self {
        Self { s: RkStages::default() }
    }
}

/// 7th-order dense output over one step.
#[derive(Debug, Clone, Copy)]
pub struct Dop853Dense<const N: usize> {
    t0: f64,
    h: f64,
    x0: [f64; N],
    f: [[f64; N]; 7],
}

impl<const N: usize> Dense<N> for Dop853Dense<N> {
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
        let mut y = [0.0; N];
        // Horner-like nesting in s and (1 - s), innermost coefficient last.
        for (n, row) in self.f.iter().rev().enumerate() {
            let w = if n % 2 == 0 { s } else { s1 };
            for i in 0..N {
                y[i] = (y[i] + row[i]) * w;
            }
        }
        for i in 0..N {
            y[i] += self.x0[i];
        }
        y
    }
}

/// x + h sum_j a_j k_j. Alternate terms go into two partial sums held in registers (named
/// locals, no dynamic indexing), which halves the dependency chain at no extra instructions.
/// Generic over the scalar: lanes ([`super::lanes::Lanes`]) run the same arithmetic.
#[inline(always)]
fn combine<R: Real, const N: usize, const M: usize>(
    x: &[R; N],
    h: R,
    k: &[[R; N]; 16],
    a: &[(usize, f64); M],
) -> [R; N] {
    let mut even = [R::constant(0.0); N];
    let mut odd = [R::constant(0.0); N];
    let mut n = 0;
    while n + 1 < M {
        let ((j0, c0), (j1, c1)) = (a[n], a[n + 1]);
        for i in 0..N {
            even[i] = even[i] + R::constant(c0) * k[j0][i];
            odd[i] = odd[i] + R::constant(c1) * k[j1][i];
        }
        n += 2;
    }
    if n < M {
        let (j, c) = a[n];
        for i in 0..N {
            even[i] = even[i] + R::constant(c) * k[j][i];
        }
    }
    let mut y = *x;
    for i in 0..N {
        y[i] = y[i] + h * (even[i] + odd[i]);
    }
    y
}

#[inline(always)]
fn weighted<R: Real, const N: usize, const M: usize>(k: &[[R; N]; 16], a: &[(usize, f64); M]) -> [R; N] {
    combine(&[R::constant(0.0); N], R::constant(1.0), k, a)
}

/// A vector field evaluated inside the stages (always inlined: in a lane step, compiled for its
/// vector instructions).
pub(crate) trait Field<R, const N: usize> {
    fn f(&self, t: R, x: &[R; N]) -> [R; N];
}

/// A phase's vector field, for the scalar step.
struct PhaseField<'a, P, const G: usize>(&'a P);

impl<P: Phase<N, G>, const N: usize, const G: usize> Field<f64, N> for PhaseField<'_, P, G> {
    #[inline(always)]
    fn f(&self, t: f64, x: &[f64; N]) -> [f64; N] {
        self.0.derivative(t, x)
    }
}

/// Stages 1-12 of a step from (t, x) with step h, k[0] = f(t, x) given: returns the 8th-order
/// solution x_new, with k[12] = f(t + h, x_new) (first same as last).
#[inline(always)]
pub(crate) fn stages<R: Real, const N: usize>(
    f: &impl Field<R, N>,
    t: R,
    x: &[R; N],
    h: R,
    k: &mut [[R; N]; 16],
) -> [R; N] {
    macro_rules! stage {
        ($i:expr, $a:expr) => {
            k[$i] = f.f(t + R::constant(C[$i]) * h, &combine(x, h, k, &$a));
        };
    }
    stage!(1, A1);
    stage!(2, A2);
    stage!(3, A3);
    stage!(4, A4);
    stage!(5, A5);
    stage!(6, A6);
    stage!(7, A7);
    stage!(8, A8);
    stage!(9, A9);
    stage!(10, A10);
    stage!(11, A11);
    let x_new = combine(x, h, k, &A12);
    k[12] = f.f(t + h, &x_new);
    x_new
}

/// The sums of squares of the scaled 3rd- and 5th-order error estimates (Hairer's n3, n5).
#[inline(always)]
pub(crate) fn error_sums<R: Norm, const N: usize>(
    k: &[[R; N]; 16],
    x: &[R; N],
    x_new: &[R; N],
    rtol: R,
    atol: R,
) -> (R, R) {
    let (e3, e5) = (weighted(k, &E3), weighted(k, &E5));
    let (mut n3, mut n5) = (R::constant(0.0), R::constant(0.0));
    for i in 0..N {
        let sc = atol + rtol * x[i].abs().max(x_new[i].abs());
        let (a, b) = (e3[i] / sc, e5[i] / sc);
        n3 = n3 + a * a;
        n5 = n5 + b * b;
    }
    (n3, n5)
}

/// Hairer's combined estimate |h| n5 / sqrt(N (n5 + 0.01 n3)), before the checks of
/// [`checked_error`] (generic: lanes compute it as vectors).
#[inline(always)]
pub(crate) fn raw_error<R: Norm>(n3: R, n5: R, h: R, n: usize) -> (R, R) {
    let den = n5 + R::constant(0.01) * n3;
    (h.abs() * n5 / (R::constant(n as f64) * den).sqrt(), den)
}

/// The estimate of [`raw_error`]: 0 without an error term; infinite when the step produced
/// non-finite values.
#[inline(always)]
pub(crate) fn checked_error(raw: f64, den: f64, finite: bool) -> f64 {
    let err = if den > 0.0 { raw } else { 0.0 };
    if err.is_finite() && finite {
        err
    } else {
        f64::INFINITY
    }
}

/// err^(-1/8) as three square roots (generic: lanes take it as vectors).
#[inline(always)]
pub(crate) fn eighth_root_inverse<R: Real>(err: R) -> R {
    R::constant(1.0) / err.sqrt().sqrt().sqrt()
}

impl<const N: usize> Dop853<N> {
    /// The method holding a finished trial from (t, x) with step h (stages 0-12): a lane's step,
    /// for its dense output.
    pub(crate) fn from_trial(t: f64, h: f64, x: [f64; N], x_new: [f64; N], k: [[f64; N]; 16]) -> Self {
        Self { s: RkStages { t, h, x, x_new, k, fsal: true } }
    }
}

impl<const N: usize> Method<N> for Dop853<N> {
    type Dense = Dop853Dense<N>;
    const ORDER: f64 = 8.0;

    /// err^(-1/8) as three square roots: cheaper than `powf` in the stepping loop.
    #[inline]
    fn err_power(err: f64) -> f64 {
        eighth_root_inverse(err)
    }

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
        self.s.begin(phase, t, x, h, 12);
        let x_new = stages(&PhaseField::<P, G>(phase), t, x, h, &mut self.s.k);
        self.s.x_new = x_new;
        self.s.fsal = true;
        let (n3, n5) = error_sums(&self.s.k, x, &x_new, rtol, atol);
        let finite = (0..N).all(|i| x_new[i].is_finite() && self.s.k[12][i].is_finite());
        let (raw, den) = raw_error(n3, n5, h, N);
        Trial { x_new, err: checked_error(raw, den, finite) }
    }

    fn end_slopes(&self) -> (&[f64; N], &[f64; N]) {
        (&self.s.k[0], &self.s.k[12])
    }

    fn dense<P: Phase<N, G>, const G: usize>(&mut self, phase: &P) -> Dop853Dense<N> {
        let (t, h, x) = (self.s.t, self.s.h, self.s.x);
        self.s.k[13] = phase.derivative(t + C[13] * h, &combine(&x, h, &self.s.k, &A13));
        self.s.k[14] = phase.derivative(t + C[14] * h, &combine(&x, h, &self.s.k, &A14));
        self.s.k[15] = phase.derivative(t + C[15] * h, &combine(&x, h, &self.s.k, &A15));
        let mut f = [[0.0; N]; 7];
        let d =
            [weighted(&self.s.k, &D0), weighted(&self.s.k, &D1), weighted(&self.s.k, &D2), weighted(&self.s.k, &D3)];
        for i in 0..N {
            let dy = self.s.x_new[i] - x[i];
            f[0][i] = dy;
            f[1][i] = h * self.s.k[0][i] - dy;
            f[2][i] = 2.0 * dy - h * (self.s.k[12][i] + self.s.k[0][i]);
            for r in 0..4 {
                f[3 + r][i] = h * d[r][i];
            }
        }
        Dop853Dense { t0: t, h, x0: x, f }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hybrid::{GuardSpec, Method};

    struct Osc;
    impl Phase<2, 0> for Osc {
        type Guard = usize;
        const GUARDS: [usize; 0] = crate::hybrid::indices();
        fn derivative(&self, _t: f64, x: &[f64; 2]) -> [f64; 2] {
            [x[1], -x[0]]
        }
        fn guards(&self, _t: f64, _x: &[f64; 2]) -> [f64; 0] {
            []
        }
        fn guard_specs(&self) -> [GuardSpec; 0] {
            []
        }
    }

    #[test]
    fn weights_are_consistent() {
        // Row sums of A equal the nodes c; the weights sum to 1.
        let rows: [&[(usize, f64)]; 15] =
            [&A1, &A2, &A3, &A4, &A5, &A6, &A7, &A8, &A9, &A10, &A11, &A12, &A13, &A14, &A15];
        for (i, row) in rows.iter().enumerate() {
            let sum: f64 = row.iter().map(|p| p.1).sum();
            assert!((sum - C[i + 1]).abs() < 1e-14, "row {}: {sum} vs {}", i + 1, C[i + 1]);
        }
    }

    #[test]
    fn endpoint_converges_at_eighth_order() {
        let err = |h: f64| {
            let mut m = Dop853::<2>::default();
            let (mut t, mut x) = (0.0, [0.0, 1.0]);
            let n = (2.0 / h).round() as usize;
            for _ in 0..n {
                x = m.try_step(&Osc, t, &x, h, 1.0, 1.0).x_new;
                t += h;
            }
            (x[0] - t.sin()).abs()
        };
        let ratio = err(0.4) / err(0.2);
        assert!(ratio > 180.0 && ratio < 400.0, "ratio {ratio} (2^8 = 256)");
    }

    #[test]
    fn dense_output_is_seventh_order() {
        let max_err = |h: f64| {
            let mut m = Dop853::<2>::default();
            m.try_step(&Osc, 0.0, &[0.0, 1.0], h, 1.0, 1.0);
            let d = m.dense(&Osc);
            (1..10).map(|j| h * j as f64 / 10.0).map(|t| (d.eval(t)[0] - t.sin()).abs()).fold(0.0, f64::max)
        };
        let (e1, e2) = (max_err(0.8), max_err(0.4));
        // local error O(h^8): halving h divides it by about 256
        assert!(e1 / e2 > 120.0, "dense ratio {}", e1 / e2);
        assert!(e2 < 1e-9, "{e2}");
    }
}

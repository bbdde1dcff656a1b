//! Metastability on stochastic ground (Byl & Tedrake, "Metastable walking machines", IJRR 2009):
//! the ground height under every touchdown is drawn afresh from N(0, sigma^2), a policy picks the
//! touchdown angle at every apex, and a Markov chain over a mesh of the apex state, with one
//! absorbing "fallen" state, gives the mean first-passage time (MFPT) to a fall from every state,
//! its second eigenvalue lambda_2 (MFPT ~ 1 / (1 - lambda_2)) and the quasi-stationary
//! distribution. The chain is checked against direct Monte Carlo of the same runs.
//!
//! The model is paper 2's conservative SLIP. A stride with the ground at height h is the flat
//! map in the ground's frame, (z - h, ydot) -> (z' - h, ydot'), and keeps the energy
//! E = z + ydot^2 / 2 about the datum, so the chain's state is the apex height z alone on that
//! energy level (ydot = sqrt(2 (E - z))).
//!
//! Discretisation (docs/robustness.md):
//! - the mesh: `nodes` apex heights evenly spaced over [z_min, z_max];
//! - the ground height: `cells` equal-width cells over +-`H_SPAN` sigma, each with its exact
//!   normal probability (the tails beyond go to the end cells), evaluated at its centre; where
//!   two neighbouring cells differ in falling, the boundary height is located by bisection and the
//!   probability between it and the cell edge moved to the side it belongs to, so fall
//!   probabilities in the tails (the whole MFPT) are exact to the bisection's width;
//! - next states: linear interpolation onto the two mesh nodes around them (barycentric in one
//!   dimension); a next state beyond the mesh is absorbed as a fall (the mesh is the state space
//!   studied: sending it to the end node instead would make a reflecting wall that a policy can
//!   exploit), and that mass is reported.

use super::absorption::Transitions;
use crate::analysis::terrain::deadbeat::Deadbeat;
use crate::ground::Flat;
use crate::hybrid::Settings;
use crate::models::apex_map::Target;
use crate::models::apex_map::{stride, Apex};
use crate::models::{Control, Model};
use crate::parallel::Parallel;
use crate::params::{positive, ParamError};
use crate::random::SplitMix64;

/// The ground cells cover +-H_SPAN sigma by default; the tails beyond (2e-9 of the mass) are
/// pieces of their own, split at their first failing height (`outcomes`).
pub const H_SPAN: f64 = 6.0;
/// The farthest ground height a tail is searched to [sigma]: the normal tail beyond it, 1e-300,
/// is below any fall mass a double can add to a row.
pub const TAIL_END: f64 = 37.0;
/// Bisection steps on a fall boundary: its height to 2^-40 of a cell.
const BISECTIONS: usize = 40;

/// The normal CDF.
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}

/// The normal probability of [a, b], from the side of the distribution where it is small (no
/// 1 - Phi cancellation in the upper tail).
pub fn normal_mass(a: f64, b: f64) -> f64 {
    if a >= 0.0 {
        normal_cdf(-a) - normal_cdf(-b)
    } else {
        normal_cdf(b) - normal_cdf(a)
    }
}

/// The mean of a standard normal variable given a <= u < b (0 <= a < b): (phi(a) - phi(b)) /
/// P(a <= u < b); the midpoint where the mass underflows.
fn conditional_mean(a: f64, b: f64) -> f64 {
    let pdf = |u: f64| (-0.5 * u * u).exp() / (2.0 * std::f64::consts::PI).sqrt();
    let m = (pdf(a) - pdf(b)) / normal_mass(a, b);
    if m.is_finite() && m >= a && m <= b {
        m
    } else {
        0.5 * (a + b)
    }
}

/// A policy: the touchdown angle at an apex.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Policy {
    /// One touchdown angle at every apex.
    Fixed { theta: f64 },
    /// Paper 2's deadbeat controller (Sect. 5.2): the flat-ground inverse apex map towards the
    /// desired apex, blind to the ground height.
    Deadbeat { desired: Target },
    /// A touchdown angle per mesh node (the value iteration's answer); between nodes the nearest.
    Table { theta: Vec<f64> },
}

/// The conservative SLIP on ground whose height is drawn per stride.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StochasticSlip {
    pub model: Model,
    /// E = z + ydot^2 / 2 about the datum.
    pub energy: f64,
    /// The ground height per stride: N(`mean`, `sigma`^2) (leg lengths, from the datum).
    pub mean: f64,
    pub sigma: f64,
    pub settings: Settings,
}

impl StochasticSlip {
    pub fn new(model: Model, energy: f64, sigma: f64, settings: Settings) -> Result<Self, ParamError> {
        Ok(Self { model, energy: positive("energy", energy)?, mean: 0.0, sigma: positive("sigma", sigma)?, settings })
    }
    /// The same with the ground's mean height at `mean` (Table 3's means; 0 by default).
    pub fn with_mean(self, mean: f64) -> Result<Self, ParamError> {
        Ok(Self { mean: crate::params::finite("ground_means", mean)?, ..self })
    }
    /// ydot at apex height z on the energy level.
    pub fn speed(&self, z: f64) -> f64 {
        (2.0 * (self.energy - z)).max(0.0).sqrt()
    }
    /// One stride from apex (z, ydot) with touchdown angle `theta` over ground at height `h`: the
    /// next apex (datum frame), or `None` for a fall (the foot below the ground at the apex, any
    /// fall of the stride, a next apex not moving forward).
    pub fn step(&self, z: f64, vy: f64, theta: f64, h: f64) -> Option<(f64, f64)> {
        ground_stride(&self.model, &Control::slip(theta), &self.settings, z, vy, h)
    }
}

/// One stride of any model from apex (z, ydot) (datum frame) over ground at height `h`: the flat
/// map in the ground's frame, (z - h, ydot) -> (z' - h, ydot'), back in the datum frame; `None`
/// for a fall (the apex at or below the ground, any fall of the stride, a next apex not moving
/// forward).
pub fn ground_stride(
    model: &Model,
    control: &Control,
    settings: &Settings,
    z: f64,
    vy: f64,
    h: f64,
) -> Option<(f64, f64)> {
    if control.validate().is_err() || z - h <= 0.0 {
        return None;
    }
    let start = Apex { t: 0.0, y: 0.0, z: z - h, vy };
    let next = stride(model, &Flat, start, control, settings, None).next.ok()?;
    (next.vy > 0.0).then_some((next.z + h, next.vy))
}

/// The mesh over the apex height.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Mesh {
    pub z_min: f64,
    pub z_max: f64,
    pub nodes: usize,
    /// Ground-height cells per stride.
    pub cells: usize,
    /// The cells cover +-`span` sigma; each tail beyond is a piece of its own (`outcomes`).
    #[serde(default = "default_span")]
    pub span: f64,
}

fn default_span() -> f64 {
    H_SPAN
}

impl Mesh {
    pub fn validate(&self, energy: f64) -> Result<(), ParamError> {
        if !(self.z_min.is_finite() && self.z_min > 0.0) {
            return Err(ParamError::new("z_min", self.z_min, "the mesh's lowest apex height must be above the datum"));
        }
        if !(self.z_max > self.z_min && self.z_max < energy) {
            return Err(ParamError::new(
                "z_max",
                self.z_max,
                format!("must lie between z_min and the energy E = {energy} (the apex needs forward speed)"),
            ));
        }
        if !(3..=20_000).contains(&self.nodes) {
            return Err(ParamError::new("nodes", self.nodes as f64, "the mesh needs 3 to 20000 nodes"));
        }
        if !(4..=10_000).contains(&self.cells) {
            return Err(ParamError::new("cells", self.cells as f64, "the ground needs 4 to 10000 cells per stride"));
        }
        if !(self.span >= 1.0 && self.span <= TAIL_END / 2.0) {
            return Err(ParamError::new("span", self.span, format!("give 1 to {} sigma", TAIL_END / 2.0)));
        }
        Ok(())
    }
    pub fn z(&self, i: usize) -> f64 {
        self.z_min + (self.z_max - self.z_min) * i as f64 / (self.nodes - 1) as f64
    }
    /// The same range with twice as fine a mesh and ground (each direction halved).
    pub fn refined(&self) -> Self {
        Self { nodes: 2 * self.nodes - 1, cells: 2 * self.cells, ..*self }
    }
    /// Linear interpolation weights of z onto the nodes: (lower node, weight of the upper), clamped.
    fn locate(&self, z: f64) -> (usize, f64, bool) {
        let u = (z - self.z_min) / (self.z_max - self.z_min) * (self.nodes - 1) as f64;
        if u <= 0.0 {
            return (0, 0.0, u < 0.0);
        }
        if u >= (self.nodes - 1) as f64 {
            return (self.nodes - 2, 1.0, u > (self.nodes - 1) as f64);
        }
        let i = u.floor() as usize;
        (i, u - i as f64, false)
    }
    /// The value of `f` (one per node) at z, interpolated as the chain does.
    pub fn interpolate(&self, f: &[f64], z: f64) -> f64 {
        let (i, w, _) = self.locate(z);
        (1.0 - w) * f[i] + w * f[i + 1]
    }
    /// The nearest node of z.
    pub fn nearest(&self, z: f64) -> usize {
        let (i, w, _) = self.locate(z);
        if w < 0.5 {
            i
        } else {
            i + 1
        }
    }
}

/// One stride's outcomes from a state: (probability, next apex height) pairs inside the mesh,
/// the fall probability, and the probability of a next apex beyond the mesh (absorbed as a fall:
/// it is counted in `fall` too).
#[derive(Debug, Clone, PartialEq)]
pub struct Outcomes<S = f64> {
    pub next: Vec<(f64, S)>,
    pub fall: f64,
    pub outside: f64,
    /// A tail beyond the span that does not fail out to `TAIL_END` (its fall mass, if any, is
    /// below 1e-300: a tail where the ground drops away, typically).
    pub open_tail: bool,
}

impl<S> Default for Outcomes<S> {
    fn default() -> Self {
        Self { next: Vec::new(), fall: 0.0, outside: 0.0, open_tail: false }
    }
}

/// Where a stride over one ground height goes.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Fate<S> {
    Next(S),
    Fall,
    Outside,
}

impl<S> Fate<S> {
    fn fails(&self) -> bool {
        !matches!(self, Fate::Next(_))
    }
}

impl<S> Outcomes<S> {
    fn add(&mut self, p: f64, fate: Fate<S>) {
        match fate {
            Fate::Next(zn) => self.next.push((p, zn)),
            Fate::Fall => self.fall += p,
            Fate::Outside => {
                self.outside += p;
                self.fall += p;
            }
        }
    }
}

/// The outcomes of one stride from apex height z with `theta`, integrated over the ground height
/// (module doc): `mesh.cells` cells over +-`mesh.span` sigma, each at its centre; between two
/// neighbours that differ in failing (a fall, or a next apex beyond the mesh) the boundary is
/// bisected and the probability beyond it moved to its side; each tail beyond the span, up to its
/// first failing height (searched outward to `TAIL_END`, then bisected), in pieces doubling from
/// the cell width, each at its conditional mean height, and fails beyond it, its mass from the
/// tail's own side (`normal_mass`).
pub fn outcomes(sys: &StochasticSlip, z: f64, vy: f64, theta: f64, mesh: &Mesh) -> Outcomes {
    outcomes_of(&|h| sys.step(z, vy, theta, sys.mean + h).map(|n| n.0), sys.sigma, mesh)
}

/// [`outcomes`] of any one-dimensional map disturbed by a normal ground height: `step(h)` is the
/// next state after a stride over height h (None: a fall), `sigma` the height's spread.
pub fn outcomes_of(step: &dyn Fn(f64) -> Option<f64>, sigma: f64, mesh: &Mesh) -> Outcomes {
    outcomes_over(step, &|zn: &f64| mesh.locate(*zn).2, sigma, mesh.cells, mesh.span)
}

/// [`outcomes_of`] for a next state of any kind `S` (an apex height, an (z, ydot) pair):
/// `outside(s)` says when a next state lies beyond the mesh (absorbed as a fall); the ground in
/// `cells` cells over +-`span` sigma.
pub fn outcomes_over<S: Copy>(
    step: &dyn Fn(f64) -> Option<S>,
    outside: &dyn Fn(&S) -> bool,
    sigma: f64,
    cells: usize,
    span: f64,
) -> Outcomes<S> {
    let s = sigma;
    let fate = |u: f64| match step(s * u) {
        None => Fate::Fall,
        Some(zn) if outside(&zn) => Fate::Outside,
        Some(zn) => Fate::Next(zn),
    };
    let width = 2.0 * span / cells as f64;
    let edge = |j: usize| -span + width * j as f64;
    let centre = |j: usize| -span + width * (j as f64 + 0.5);
    // Bisection between a height that fails as `fa` says and one that does not.
    let boundary = |mut a: f64, mut b: f64, fa: bool| {
        for _ in 0..BISECTIONS {
            let m = 0.5 * (a + b);
            if fate(m).fails() == fa {
                a = m;
            } else {
                b = m;
            }
        }
        0.5 * (a + b)
    };
    let result: Vec<Fate<S>> = (0..cells).map(|j| fate(centre(j))).collect();
    let mut mass: Vec<f64> = (0..cells).map(|j| normal_mass(edge(j), edge(j + 1))).collect();
    let mut o = Outcomes::default();
    for j in 0..cells - 1 {
        if result[j].fails() == result[j + 1].fails() {
            continue;
        }
        let b = boundary(centre(j), centre(j + 1), result[j].fails());
        let e = edge(j + 1);
        // Probability between the cells' shared edge and the boundary: it belongs to cell j's
        // outcome when the boundary lies above the edge, to cell j + 1's otherwise.
        let (amount, from, to) = if b > e { (normal_mass(e, b), j + 1, j) } else { (normal_mass(b, e), j, j + 1) };
        mass[from] -= amount;
        o.add(amount, result[to]);
    }
    for j in 0..cells {
        o.add(mass[j], result[j]);
    }
    // The tails: direction +1 above the span, -1 below it.
    for (dir, end) in [(1.0, cells - 1), (-1.0, 0)] {
        let tail = |a: f64, b: f64| if dir > 0.0 { normal_mass(a, b) } else { normal_mass(-b, -a) };
        let here = result[end];
        if here.fails() {
            o.add(tail(span, f64::INFINITY), here);
            continue;
        }
        // Outward from the end cell's centre, doubling the step, to the first failing height.
        let (mut inner, mut step) = (dir * centre(end), width);
        let mut outer = None;
        while inner < TAIL_END {
            let u = (inner + step).min(TAIL_END);
            let f = fate(dir * u);
            if f.fails() {
                outer = Some((u, f));
                break;
            }
            inner = u;
            step *= 2.0;
        }
        // The tail's non-failing part, from the span to its first failing height, in pieces
        // doubling from the cell width, each taking the outcome at its conditional mean height.
        let mut pieces = |end: f64| {
            let (mut lo, mut w) = (span, width);
            while lo < end {
                let hi = (lo + w).min(end);
                let m = tail(lo, hi);
                if m > 0.0 {
                    o.add(m, fate(dir * conditional_mean(lo, hi)));
                }
                lo = hi;
                w *= 2.0;
            }
        };
        match outer {
            None => {
                pieces(TAIL_END);
                o.open_tail = true;
            }
            Some((u, f)) => {
                let b = dir * boundary(dir * inner, dir * u, false);
                let b = b.max(span);
                pieces(b);
                o.add(tail(b, f64::INFINITY), f);
            }
        }
    }
    o
}

/// The touchdown angle a policy gives at mesh node i (apex height z).
fn policy_theta(sys: &StochasticSlip, policy: &Policy, mesh: &Mesh, z: f64, base: &Control) -> f64 {
    match policy {
        Policy::Fixed { theta } => *theta,
        Policy::Table { theta } => theta[mesh.nearest(z)],
        Policy::Deadbeat { desired } => {
            let Ok(mut db) = Deadbeat::new(&sys.model, *desired, sys.settings) else { return base.theta_td };
            db.control(Apex { t: 0.0, y: 0.0, z, vy: sys.speed(z) }, base).theta_td
        }
    }
}

/// One node's row of the chain: its sparse transitions, fall probability, probability of leaving
/// the mesh, and the touchdown angle used.
type NodeRow = (Vec<(usize, f64)>, f64, f64, f64, bool);
/// One node's row under one action (the angle is the action's).
type ActionRow = (Vec<(usize, f64)>, f64, f64, bool);

/// The transient part Q of the chain in compressed rows, and every node's fall probability.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    pub mesh: Mesh,
    /// Q's rows and every node's fall mass (`absorption` reads them as they are).
    pub q: Transitions,
    /// Every node's probability of a next state beyond the mesh (absorbed).
    pub outside: Vec<f64>,
    /// Every node's `Outcomes::open_tail`.
    pub open_tail: Vec<bool>,
    /// The touchdown angle used at every node.
    pub theta: Vec<f64>,
}

/// Adds the outcomes of a stride (next states inside the mesh) to a dense row, interpolated
/// onto the mesh.
fn scatter(mesh: &Mesh, o: &Outcomes, row: &mut [f64]) {
    for &(p, zn) in &o.next {
        let (i, w, _) = mesh.locate(zn);
        row[i] += (1.0 - w) * p;
        row[i + 1] += w * p;
    }
}

fn sparse_row(row: &[f64]) -> Vec<(usize, f64)> {
    row.iter().enumerate().filter(|(_, &v)| v != 0.0).map(|(k, &v)| (k, v)).collect()
}

impl Chain {
    /// Builds the chain of `policy` (in parallel over nodes; deterministic).
    pub fn build(
        sys: &StochasticSlip,
        mesh: &Mesh,
        policy: &Policy,
        base: &Control,
        tick: &(dyn Fn() + Sync),
        runner: &impl Parallel,
    ) -> Self {
        let rows: Vec<NodeRow> = runner.map_units(mesh.nodes, |i| {
            let z = mesh.z(i);
            let theta = policy_theta(sys, policy, mesh, z, base);
            let o = outcomes(sys, z, sys.speed(z), theta, mesh);
            let mut row = vec![0.0; mesh.nodes];
            scatter(mesh, &o, &mut row);
            tick();
            (sparse_row(&row), o.fall, o.outside, theta, o.open_tail)
        });
        Self::from_rows(*mesh, rows)
    }
    /// The chain of any one-dimensional map on `mesh`: `step(x, h)` is the next state from node
    /// state x over ground height h ~ N(0, sigma^2) (None: a fall; a next state beyond the mesh
    /// is absorbed as one). The outside oracles' door (an AR(1) map against a Nystrom solve).
    pub fn of_map(
        mesh: &Mesh,
        sigma: f64,
        step: &(dyn Fn(f64, f64) -> Option<f64> + Sync),
        runner: &impl Parallel,
    ) -> Self {
        let rows: Vec<NodeRow> = runner.map_units(mesh.nodes, |i| {
            let x = mesh.z(i);
            let o = outcomes_of(&|h| step(x, h), sigma, mesh);
            let mut row = vec![0.0; mesh.nodes];
            scatter(mesh, &o, &mut row);
            (sparse_row(&row), o.fall, o.outside, f64::NAN, o.open_tail)
        });
        Self::from_rows(*mesh, rows)
    }
    fn from_rows(mesh: Mesh, rows: Vec<NodeRow>) -> Self {
        let outside = rows.iter().map(|r| r.2).collect();
        let theta = rows.iter().map(|r| r.3).collect();
        let open_tail = rows.iter().map(|r| r.4).collect();
        let q = Transitions::from_rows(rows.into_iter().map(|(row, fall, ..)| (row, fall)));
        Chain { mesh, q, outside, open_tail, theta }
    }
    /// The GTH factors of I - Q (dense: the mesh is one dimension, a few thousand nodes at most).
    pub fn factors(&self) -> Result<Gth, MfptError> {
        let n = self.mesh.nodes;
        let mut q = vec![0.0; n * n];
        for i in 0..n {
            for (k, v) in self.q.row(i) {
                if k != i {
                    q[i * n + k] += v;
                }
            }
        }
        Gth::factor(n, q, self.q.fall.clone())
    }
    /// The MFPT from every node: the solution of (I - Q) m = 1 on the GTH factors, subtraction-free:
    /// its relative accuracy holds however rarely the chain falls (1e20 strides and beyond); no
    /// floor is added.
    pub fn mfpt(&self) -> Result<Vec<f64>, MfptError> {
        let m = self.factors()?.solve(&vec![1.0; self.mesh.nodes]);
        if m.iter().any(|v| !v.is_finite()) {
            return Err(MfptError::NeverFalls);
        }
        Ok(m)
    }
    /// The quasi-stationary distribution (Q's left eigenvector for its spectral radius lambda_2,
    /// summing to 1) by inverse iteration on the GTH factors, pi <- pi (I - Q)^-1 normalised:
    /// each step multiplies the other eigen-directions by (1 - lambda_2) / (1 - lambda_k), and its
    /// solves are subtraction-free, so the distribution's small entries keep their relative
    /// accuracy. Returns (1 - lambda_2 as the distribution's fall mass sum_i pi_i fall_i, the
    /// distribution, the iterations).
    pub fn quasi_stationary(&self) -> Result<(f64, Vec<f64>, usize), MfptError> {
        let n = self.mesh.nodes;
        let f = self.factors()?;
        let mut pi = vec![1.0 / n as f64; n];
        for it in 1..=QSD_ITERATIONS {
            let x = f.solve_left(&pi);
            let total: f64 = x.iter().sum();
            if !total.is_finite() || total <= 0.0 {
                return Err(MfptError::NeverFalls);
            }
            let next: Vec<f64> = x.iter().map(|v| v / total).collect();
            let change: f64 = next.iter().zip(&pi).map(|(a, b)| (a - b).abs()).sum();
            pi = next;
            if change < 1e-15 {
                let gap = pi.iter().zip(&self.q.fall).map(|(p, e)| p * e).sum();
                return Ok((gap, pi, it));
            }
        }
        let gap = pi.iter().zip(&self.q.fall).map(|(p, e)| p * e).sum();
        Ok((gap, pi, QSD_ITERATIONS))
    }
    /// The first stride from an apex off the mesh as a sparse row over the nodes.
    pub fn start_row(&self, sys: &StochasticSlip, z: f64, vy: f64, theta: f64) -> Vec<(usize, f64)> {
        let mut row = vec![0.0; self.mesh.nodes];
        scatter(&self.mesh, &outcomes(sys, z, vy, theta, &self.mesh), &mut row);
        sparse_row(&row)
    }
    /// The MFPT from an apex off the mesh: its first stride exactly, then the nodes' MFPT.
    pub fn mfpt_from(&self, sys: &StochasticSlip, m: &[f64], z: f64, vy: f64, theta: f64) -> f64 {
        1.0 + self.start_row(sys, z, vy, theta).iter().map(|&(k, p)| p * m[k]).sum::<f64>()
    }
}

/// Grassmann-Taksar-Heyman factors of I - Q = L U for a substochastic Q: eliminating node p
/// from row i adds c_ip = q_ip / d_p times row p to it and c_ip exit_p to its exit, and each pivot
/// d_p = exit_p + the sum of row p's remaining off-diagonals (never 1 - Q_ii). Every solve with the
/// factors adds and multiplies non-negative numbers only, so results keep their relative accuracy
/// however rarely the chain falls (docs/robustness.md, "Why these numerics are written here").
#[derive(Debug, Clone)]
pub struct Gth {
    n: usize,
    /// Row-major: above the diagonal U's off-diagonal magnitudes q_pk, below it the multipliers c_ip.
    a: Vec<f64>,
    pivot: Vec<f64>,
}

impl Gth {
    /// Factors I - Q from Q's off-diagonal entries `q` (row-major n x n, the diagonal ignored)
    /// and every row's exit mass `exit` (1 - its row sum, known without subtraction). A pivot of
    /// 0 is a set of nodes the chain never leaves.
    pub fn factor(n: usize, mut q: Vec<f64>, mut exit: Vec<f64>) -> Result<Self, MfptError> {
        let mut pivot = vec![0.0; n];
        for p in 0..n {
            let d = exit[p] + q[p * n + p + 1..(p + 1) * n].iter().sum::<f64>();
            if d <= 0.0 || !d.is_finite() {
                return Err(MfptError::NeverFalls);
            }
            pivot[p] = d;
            for i in p + 1..n {
                let c = q[i * n + p] / d;
                q[i * n + p] = c;
                if c == 0.0 {
                    continue;
                }
                for k in p + 1..n {
                    if k != i {
                        q[i * n + k] += c * q[p * n + k];
                    }
                }
                exit[i] += c * exit[p];
            }
        }
        Ok(Self { n, a: q, pivot })
    }
    /// x with (I - Q) x = b (b >= 0): L y = b, then U x = y.
    pub fn solve(&self, b: &[f64]) -> Vec<f64> {
        let (n, a) = (self.n, &self.a);
        let mut y = b.to_vec();
        for i in 0..n {
            y[i] += (0..i).map(|p| a[i * n + p] * y[p]).sum::<f64>();
        }
        for p in (0..n).rev() {
            let tail: f64 = (p + 1..n).map(|k| a[p * n + k] * y[k]).sum();
            y[p] = (y[p] + tail) / self.pivot[p];
        }
        y
    }
    /// x with x^T (I - Q) = w^T (w >= 0): U^T z = w, then L^T x = z.
    pub fn solve_left(&self, w: &[f64]) -> Vec<f64> {
        let (n, a) = (self.n, &self.a);
        let mut z = vec![0.0; n];
        for p in 0..n {
            z[p] = (w[p] + (0..p).map(|k| a[k * n + p] * z[k]).sum::<f64>()) / self.pivot[p];
        }
        for p in (0..n).rev() {
            z[p] += (p + 1..n).map(|i| a[i * n + p] * z[i]).sum::<f64>();
        }
        z
    }
}

/// Solves (I - Q) m = 1 (`Gth`); an infinite entry is a chain that never falls.
pub fn gth_solve(n: usize, q: &mut [f64], exit: Vec<f64>) -> Result<Vec<f64>, MfptError> {
    let m = Gth::factor(n, q.to_vec(), exit)?.solve(&vec![1.0; n]);
    if m.iter().any(|v| !v.is_finite()) {
        return Err(MfptError::NeverFalls);
    }
    Ok(m)
}

/// Why the MFPT has no finite value.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum MfptError {
    #[error("the chain never falls from some mesh states, however far the ground's tails reach (I - Q is singular): widen the mesh or raise sigma")]
    NeverFalls,
    #[error("policy iteration did not settle in {sweeps} sweeps: give fewer actions or a coarser mesh")]
    PolicyUnsettled { sweeps: usize },
    #[error("the survival curves did not settle in {sweeps} sweeps (two slow quasi-invariant sets, or lambda_3 near lambda_2): give a coarser mesh or fewer nodes outside the gait's basin")]
    SurvivalUnsettled { sweeps: usize },
}

/// The most sweeps of policy iteration (each an exact evaluation); it settles in a few.
pub const POLICY_SWEEPS: usize = 100;
/// The most steps of the quasi-stationary distribution's inverse iteration (it converges in a
/// few when falls are rare).
pub const QSD_ITERATIONS: usize = 1000;

/// Direct Monte Carlo of the same stochastic runs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MonteCarlo {
    pub episodes: usize,
    /// Mean strides to the fall (the falling stride counted, as the chain's MFPT counts it).
    pub mean: f64,
    /// Its 95 % interval (normal approximation, mean +- 1.96 sd / sqrt(n)).
    pub low: f64,
    pub high: f64,
    /// Episodes still standing at `max_strides` (counted at that length: a lower bound then).
    pub censored: usize,
    pub max_strides: usize,
}

/// `episodes` runs from apex (z, vy) (a next apex beyond the mesh's heights ends a run as a fall,
/// as the chain absorbs it), the ground height of every stride drawn from seeded streams
/// (episode e uses stream e of `seed`: any thread count gives the same numbers).
#[allow(clippy::too_many_arguments)]
pub fn monte_carlo(
    sys: &StochasticSlip,
    policy: &Policy,
    mesh: &Mesh,
    base: &Control,
    z: f64,
    vy: f64,
    episodes: usize,
    max_strides: usize,
    seed: u64,
    tick: &(dyn Fn() + Sync),
    runner: &impl Parallel,
) -> MonteCarlo {
    let lengths: Vec<(usize, bool)> = runner.map_units(episodes, |e| {
        let mut rng = SplitMix64::stream(seed, e as u64);
        let (mut z, mut vy) = (z, vy);
        let mut deadbeat = match policy {
            Policy::Deadbeat { desired } => Deadbeat::new(&sys.model, *desired, sys.settings).ok(),
            _ => None,
        };
        let mut prev = *base;
        let mut out = (max_strides, true);
        for k in 1..=max_strides {
            let theta = match (policy, deadbeat.as_mut()) {
                (Policy::Fixed { theta }, _) => *theta,
                (Policy::Table { theta }, _) => theta[mesh.nearest(z)],
                (Policy::Deadbeat { .. }, Some(db)) => db.control(Apex { t: 0.0, y: 0.0, z, vy }, &prev).theta_td,
                (Policy::Deadbeat { .. }, None) => base.theta_td,
            };
            prev = Control::slip(theta);
            let h = sys.mean + sys.sigma * rng.gaussian();
            // A next state beyond the mesh counts as a fall, as in the chain.
            match sys.step(z, vy, theta, h).filter(|n| !mesh.locate(n.0).2) {
                Some(n) => (z, vy) = n,
                None => {
                    out = (k, false);
                    break;
                }
            }
        }
        tick();
        out
    });
    MonteCarlo::of_lengths(episodes, max_strides, &lengths)
}

impl MonteCarlo {
    /// The statistics of episodes' (strides, censored) lengths.
    pub fn of_lengths(episodes: usize, max_strides: usize, lengths: &[(usize, bool)]) -> Self {
        let n = lengths.len().max(1) as f64;
        let mean = lengths.iter().map(|l| l.0 as f64).sum::<f64>() / n;
        let var = lengths.iter().map(|l| (l.0 as f64 - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
        let half = 1.96 * (var / n).sqrt();
        MonteCarlo {
            episodes,
            mean,
            low: mean - half,
            high: mean + half,
            censored: lengths.iter().filter(|l| l.1).count(),
            max_strides,
        }
    }
}

/// The MFPT-optimal table of touchdown angles over `actions`: value iteration on the Bellman
/// equation m(x) = max_theta [1 + sum Q_theta(x, x') m(x')], each greedy update followed by the
/// exact evaluation of its policy (Howard's policy iteration: the same fixed point in a few
/// sweeps, where plain value iteration converges at the rate lambda_2 ~ 1 - 1/MFPT, i.e. needs
/// thousands of sweeps). Starts from `start` (a policy table), stops when the policy repeats.
pub fn optimal_policy(
    sys: &StochasticSlip,
    mesh: &Mesh,
    actions: &[f64],
    start: &[f64],
    tick: &(dyn Fn() + Sync),
    runner: &impl Parallel,
) -> Result<(Vec<f64>, Vec<f64>, usize), MfptError> {
    let n = mesh.nodes;
    // Every node's row under every action, once.
    let rows: Vec<Vec<ActionRow>> = runner.map_units(n, |i| {
        let z = mesh.z(i);
        let r = actions
            .iter()
            .map(|&th| {
                let o = outcomes(sys, z, sys.speed(z), th, mesh);
                let mut row = vec![0.0; n];
                scatter(mesh, &o, &mut row);
                (sparse_row(&row), o.fall, o.outside, o.open_tail)
            })
            .collect();
        tick();
        r
    });
    let chain_of = |choice: &[usize]| {
        let rows: Vec<_> = (0..n)
            .map(|i| {
                let (r, f, o, open) = rows[i][choice[i]].clone();
                (r, f, o, actions[choice[i]], open)
            })
            .collect();
        Chain::from_rows(*mesh, rows)
    };
    let nearest_action = |th: f64| {
        (0..actions.len()).min_by(|&a, &b| (actions[a] - th).abs().total_cmp(&(actions[b] - th).abs())).unwrap_or(0)
    };
    let mut choice: Vec<usize> = start.iter().map(|&th| nearest_action(th)).collect();
    let mut m = chain_of(&choice).mfpt()?;
    for sweep in 1..=POLICY_SWEEPS {
        let mut changed = false;
        for i in 0..n {
            let value = |a: usize| 1.0 + rows[i][a].0.iter().map(|&(k, v)| v * m[k]).sum::<f64>();
            let current = value(choice[i]);
            let (best, best_value) =
                (0..actions.len())
                    .map(|a| (a, value(a)))
                    .fold((choice[i], current), |acc, x| if x.1 > acc.1 { x } else { acc });
            // Keep the current action unless another is better by more than rounding.
            if best != choice[i] && best_value > current * (1.0 + 1e-12) {
                choice[i] = best;
                changed = true;
            }
        }
        if !changed {
            return Ok((choice.iter().map(|&a| actions[a]).collect(), m, sweep));
        }
        m = chain_of(&choice).mfpt()?;
    }
    Err(MfptError::PolicyUnsettled { sweeps: POLICY_SWEEPS })
}

/// vibly's safest action (Heim & Sproewitz 2019): at each mesh node, the touchdown angle of
/// `actions` whose pair has the largest Q_M on the deterministic map over ground at the mean
/// height (the viability kernel over the mesh's heights, a next apex beyond the mesh a failure),
/// ties to the angle nearest `fallback`; `fallback` itself at nodes outside the kernel. Returns
/// the table and whether each node lies in the kernel.
pub fn safest_policy(
    sys: &StochasticSlip,
    mesh: &Mesh,
    actions: &[f64],
    fallback: f64,
    runner: &impl Parallel,
) -> Result<(Vec<f64>, Vec<bool>), ParamError> {
    use super::viability::{viable_sets, Axis, Grids, Transition, TransitionMap, MAX_STATE_DIMS};
    let grids = Grids::new(
        vec![Axis::new("z", (0..mesh.nodes).map(|i| mesh.z(i)).collect())?],
        vec![Axis::new("theta", actions.to_vec())?],
    )?;
    let rows: Vec<Vec<Transition>> = runner.map_units(mesh.nodes, |i| {
        let z = mesh.z(i);
        actions
            .iter()
            .map(|&th| {
                let next = sys.step(z, sys.speed(z), th, sys.mean).filter(|n| !mesh.locate(n.0).2);
                let mut x = [0.0; MAX_STATE_DIMS];
                Transition {
                    next: next.map(|n| {
                        x[0] = n.0;
                        x
                    }),
                }
            })
            .collect()
    });
    let map = TransitionMap::from_transitions(&grids, rows.into_iter().flatten());
    let v = viable_sets(&grids, &map);
    let na = actions.len();
    let table = (0..mesh.nodes)
        .map(|i| {
            if !v.s_viable[i] {
                return fallback;
            }
            let best = (0..na)
                .filter(|&a| v.q_viable[i * na + a])
                .max_by(|&a, &b| {
                    let (qa, qb) = (v.q_measure[i * na + a], v.q_measure[i * na + b]);
                    // Larger Q_M wins; between equals, the angle nearer the fallback.
                    qa.total_cmp(&qb).then((actions[b] - fallback).abs().total_cmp(&(actions[a] - fallback).abs()))
                })
                .expect("a state in the kernel has a viable action");
            actions[best]
        })
        .collect();
    Ok((table, v.s_viable))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::ModelKind;

    /// The safest table takes a viable action of largest Q_M at every node of the kernel (its
    /// flat-ground stride lands in the kernel), the fallback elsewhere.
    #[test]
    fn safest_policy_takes_the_largest_measure() {
        let (sys, theta) = slip(0.06);
        let m = mesh(&sys, 150, 40);
        let actions = crate::analysis::robustness::basins::linspace(theta - 0.15, theta + 0.15, 31);
        let exec = crate::study::Executor::default();
        let (table, kernel) = safest_policy(&sys, &m, &actions, theta, &exec).unwrap();
        assert!(kernel.iter().any(|&k| k) && kernel.iter().any(|&k| !k));
        for i in 0..m.nodes {
            let z = m.z(i);
            if !kernel[i] {
                assert_eq!(table[i], theta);
                continue;
            }
            let (zn, _) = sys.step(z, sys.speed(z), table[i], 0.0).expect("a safest action stands");
            let (j, w, out) = m.locate(zn);
            assert!(!out && kernel[j] && (w == 0.0 || kernel[j + 1]), "node {i}: next {zn} leaves the kernel");
        }
        // Differs from the fixed angle somewhere: it is a policy of its own.
        assert!(table.iter().zip(&kernel).any(|(&t, &k)| k && t != theta));
    }

    #[test]
    fn normal_cdf_matches_reference_values() {
        // scipy.stats.norm.cdf at 0, 1, -3, -6.
        for (x, p) in [
            (0.0, 0.5),
            (1.0, 0.841_344_746_068_542_9),
            (-3.0, 0.001_349_898_031_630_094_6),
            (-6.0, 9.865_876_450_376_98e-10),
        ] {
            assert!((normal_cdf(x) - p).abs() <= 1e-15 + 1e-13 * p, "{x}: {}", normal_cdf(x));
        }
    }

    /// The outcomes of a stride sum to one, and the fall probability with the boundary located
    /// equals the normal tail beyond the located boundary (a state that falls when the ground
    /// rises past z - cos(theta), the foot then below the ground at the apex).
    #[test]
    fn outcome_mass_is_one_and_tails_are_exact() {
        let model = Model::new(ModelKind::Slip, 36.0, 0.0).unwrap();
        let sys =
            StochasticSlip::new(model, 1.02 + 0.5 * 2.3 * 2.3, 0.05, Settings::with_tolerance(1e-10, 1e-10)).unwrap();
        let (z, th) = (1.02, 0.4349372362269446);
        for cells in [16, 64, 256] {
            let o = outcomes(&sys, z, sys.speed(z), th, &mesh(&sys, 400, cells));
            let total: f64 = o.fall + o.next.iter().map(|p| p.0).sum::<f64>();
            assert!((total - 1.0).abs() < 1e-13, "{cells}: {total}");
            // Coarse and fine cells agree on the fall probability to the bisection's accuracy
            // where the falls come from one boundary.
            let fine = outcomes(&sys, z, sys.speed(z), th, &mesh(&sys, 400, 1024));
            assert!((o.fall - fine.fall).abs() < 1e-9 + 1e-6 * fine.fall, "{cells}: {} vs {}", o.fall, fine.fall);
        }
        // The falls are the ground rising past z - cos(theta): P = 1 - Phi(2.26205...) = 0.01184..,
        // whether the boundary lies inside the cells (span 6) or in the tail beyond them (span 2).
        let analytic = normal_cdf(-(z - th.cos()) / sys.sigma);
        for span in [6.0, 2.0] {
            let o = outcomes(&sys, z, sys.speed(z), th, &Mesh { span, ..mesh(&sys, 400, 64) });
            assert!((o.fall - o.outside - analytic).abs() < 1e-10, "span {span}: {} vs {analytic}", o.fall - o.outside);
        }
        assert!((analytic - 0.0118465).abs() < 1e-7, "{analytic}");
    }

    fn slip(sigma: f64) -> (StochasticSlip, f64) {
        let model = Model::new(ModelKind::Slip, 36.0, 0.0).unwrap();
        let sys =
            StochasticSlip::new(model, 1.02 + 0.5 * 2.3 * 2.3, sigma, Settings::with_tolerance(1e-10, 1e-10)).unwrap();
        (sys, 0.434_937_236_226_944_6)
    }

    fn mesh(sys: &StochasticSlip, nodes: usize, cells: usize) -> Mesh {
        Mesh { z_min: 0.05 * sys.energy, z_max: 0.995 * sys.energy, nodes, cells, span: H_SPAN }
    }

    /// The chain's MFPT from the gait's apex agrees with a Monte Carlo of the same runs (within
    /// its 95 % interval or 5 %), with 1 / (1 - lambda_2), and with a mesh twice as fine
    /// (log10 within 0.1): sigma = 0.06, where the MFPT is about 16 strides.
    #[test]
    fn chain_agrees_with_monte_carlo_lambda2_and_a_finer_mesh() {
        let (sys, theta) = slip(0.06);
        let (z, vy) = (1.02, 2.3);
        let policy = Policy::Fixed { theta };
        let base = Control::slip(theta);
        let m = mesh(&sys, 400, 100);
        let chain = Chain::build(&sys, &m, &policy, &base, &|| {}, &crate::study::Executor::default());
        let v = chain.mfpt().unwrap();
        let mfpt = chain.mfpt_from(&sys, &v, z, vy, theta);
        let mc =
            monte_carlo(&sys, &policy, &m, &base, z, vy, 4000, 100_000, 3, &|| {}, &crate::study::Executor::default());
        assert_eq!(mc.censored, 0);
        let tol = (0.05 * mc.mean).max(mc.high - mc.mean);
        assert!((mfpt - mc.mean).abs() <= tol, "chain {mfpt}, Monte Carlo {} [{}, {}]", mc.mean, mc.low, mc.high);
        let (gap, qsd, _) = chain.quasi_stationary().unwrap();
        assert!((qsd.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        // From the quasi-stationary distribution the MFPT is exactly 1 / (1 - lambda_2); the
        // gait's apex lies inside it, so the two agree closely.
        let from_qsd: f64 = qsd.iter().zip(&v).map(|(p, m)| p * m).sum();
        assert!((from_qsd * gap - 1.0).abs() < 1e-6, "{from_qsd} vs {}", 1.0 / gap);
        assert!((mfpt * gap - 1.0).abs() < 0.1);
        let fine_mesh = m.refined();
        let fine = Chain::build(&sys, &fine_mesh, &policy, &base, &|| {}, &crate::study::Executor::default());
        let fv = fine.mfpt().unwrap();
        let fine_mfpt = fine.mfpt_from(&sys, &fv, z, vy, theta);
        assert!((fine_mfpt.log10() - mfpt.log10()).abs() < 0.1, "{mfpt} vs {fine_mfpt}");
        // The survival curves' route (power iterations, no factors) gives the same MFPT, lambda_2
        // and distribution; P(T > n) from the start matches the Monte Carlo's median.
        let start = chain.start_row(&sys, z, vy, theta);
        let it = super::super::absorption::Iterations::default();
        let a = chain.q.absorption(&[start], &it, &crate::study::Executor::default()).unwrap();
        assert!((a.start_mfpt[0] / mfpt - 1.0).abs() < 1e-8, "{} vs {mfpt}", a.start_mfpt[0]);
        assert!((a.gap / gap - 1.0).abs() < 1e-8, "{} vs {gap}", a.gap);
        assert!(a.qsd.iter().zip(&qsd).all(|(p, q)| (p - q).abs() < 1e-9));
        let sum: f64 = (0..5000).map(|n| a.survival_at(0, n)).sum();
        assert!((sum / mfpt - 1.0).abs() < 1e-8, "sum of P(T > n) {sum} vs {mfpt}");
    }

    /// Policy iteration never lowers the MFPT of any node below the policy it starts from, and
    /// the result is greedy: no single action improves any node by more than rounding.
    #[test]
    fn optimal_policy_dominates_the_fixed_angle() {
        let (sys, theta) = slip(0.08);
        let m = mesh(&sys, 120, 60);
        let actions = crate::analysis::robustness::basins::linspace(theta - 0.1, theta + 0.1, 9);
        let fixed = Chain::build(
            &sys,
            &m,
            &Policy::Fixed { theta: actions[4] },
            &Control::slip(theta),
            &|| {},
            &crate::study::Executor::default(),
        )
        .mfpt()
        .unwrap();
        let (table, best, sweeps) =
            optimal_policy(&sys, &m, &actions, &vec![actions[4]; m.nodes], &|| {}, &crate::study::Executor::default())
                .unwrap();
        assert!(sweeps < 100);
        for i in 0..m.nodes {
            assert!(best[i] >= fixed[i] * (1.0 - 1e-9), "node {i}: {} < {}", best[i], fixed[i]);
        }
        let again = Chain::build(
            &sys,
            &m,
            &Policy::Table { theta: table },
            &Control::slip(theta),
            &|| {},
            &crate::study::Executor::default(),
        )
        .mfpt()
        .unwrap();
        for i in 0..m.nodes {
            assert!((again[i] - best[i]).abs() <= 1e-9 * best[i], "node {i}");
        }
    }

    /// C1 (docs/robustness.md): a two-node chain that falls with 1e-25 per stride from node 1
    /// and 1e-20 from node 2, moving 1 -> 2 with 1e-3 and 2 -> 1 with 0.5 (the rest stays put):
    /// the elimination gives the closed form to 1e-12 relative, an MFPT near 5e22 (an LU of
    /// I - Q cannot: its diagonal 1 - Q_ii is 1e-3 + 1e-25 and 0.5 + 1e-20 in rounding).
    #[test]
    fn the_subtraction_free_solve_keeps_rare_falls() {
        let (e1, p12, e2, p21) = (1e-25, 1e-3, 1e-20, 0.5);
        // m1 (e1 + p12) = 1 + p12 m2 and m2 (e2 + p21) = 1 + p21 m1, solved without subtraction.
        let m1 = (1.0 + p12 / (e2 + p21)) / (e1 + p12 * e2 / (e2 + p21));
        let m2 = (1.0 + p21 * m1) / (e2 + p21);
        let mut q = vec![0.0, p12, p21, 0.0];
        let m = gth_solve(2, &mut q, vec![e1, e2]).unwrap();
        assert!((m[0] / m1 - 1.0).abs() < 1e-12 && (m[1] / m2 - 1.0).abs() < 1e-12, "{m:?} vs {m1} {m2}");
        assert!(m1 > 4e22 && m1 < 6e22, "{m1}");
        // A node that never leaves: no finite MFPT.
        assert_eq!(gth_solve(1, &mut [0.0], vec![0.0]), Err(MfptError::NeverFalls));
    }

    /// The chain against an outside oracle without SLIP: the AR(1) map x' = 0.5 x + sigma e,
    /// failing at |x'| > 1, whose MFPT from x = 0 bench/ar1_mfpt_nystrom.py computes by Nystrom's
    /// method on Gauss-Legendre nodes (SciPy): a dense solve up to 1.3e8 (converged to 3e-6
    /// between 200 and 400 nodes), and from 1.3e8 the dominant eigenpair with the fall rate from
    /// the normal tails (converged to 5e-12 between 200 and 800 nodes; the dense solve has lost
    /// 1e-3 by 3.7e10). The chain (801 nodes over [-1, 1], 800 cells over +-6 sigma, the tails
    /// beyond resolved) is within 1e-3 relative from an MFPT of 15 to 1.6e21: no floor.
    #[test]
    fn the_chain_matches_an_ar1_nystrom_oracle() {
        let mesh = Mesh { z_min: -1.0, z_max: 1.0, nodes: 801, cells: 800, span: H_SPAN };
        for (sigma, oracle) in [
            (0.5, 14.810895721127928),
            (0.3, 278.6171806091935),
            (0.2, 67754.23489536355),
            (0.15, 128881996.68126479),
            (0.14, 1619840338.272585),
            (0.13, 36956067919.85947),
            (0.09, 1.5564819776903127e21),
        ] {
            let chain = Chain::of_map(&mesh, sigma, &|x, h| Some(0.5 * x + h), &crate::study::Executor::default());
            let m = chain.mfpt().unwrap()[400];
            assert!((m / oracle - 1.0).abs() < 1e-3, "sigma {sigma}: chain {m}, Nystrom {oracle}");
        }
    }

    /// P(T > s) from x = 0 of the same AR(1) map against the Nystrom kernel's own iteration
    /// (bench/ar1_mfpt_nystrom.py, `survival`: 400 Gauss-Legendre nodes, 2e-11 from 200), at
    /// s = 1, 10, 100, 1000: the chain's survival curve (its rows, the power iterations, the
    /// geometric tail) within 1e-3.
    #[test]
    fn the_survival_curve_matches_the_ar1_nystrom_oracle() {
        let mesh = Mesh { z_min: -1.0, z_max: 1.0, nodes: 801, cells: 800, span: H_SPAN };
        let exec = crate::study::Executor::default();
        for (sigma, oracle) in [
            (0.5, [0.9544997361036616, 0.501519794687133, 0.0007834059782733697, 6.776023520399906e-32]),
            (0.3, [0.999141879333633, 0.9681882111410274, 0.6996676375915211, 0.027177640189356575]),
        ] {
            let chain = Chain::of_map(&mesh, sigma, &|x, h| Some(0.5 * x + h), &exec);
            let start: Vec<(usize, f64)> = chain.q.row(400).collect();
            let a = chain.q.absorption(&[start], &super::super::absorption::Iterations::default(), &exec).unwrap();
            for (s, want) in [1, 10, 100, 1000].into_iter().zip(oracle) {
                let got = a.survival_at(0, s);
                assert!((got / want - 1.0).abs() < 1e-3, "sigma {sigma}, P(T > {s}): chain {got}, Nystrom {want}");
            }
        }
    }

    /// The open-tail flag: a map that fails when the ground rises past 0.5 but never when it
    /// falls has an open lower tail at every node (its MFPT is finite, from the upper tail), one
    /// that fails on both sides none.
    #[test]
    fn open_tails_are_flagged() {
        let mesh = Mesh { z_min: -1.0, z_max: 1.0, nodes: 41, cells: 40, span: H_SPAN };
        let exec = crate::study::Executor::default();
        let one_sided = Chain::of_map(&mesh, 0.05, &|x, h| (h < 0.5).then(|| 0.5 * x + 0.1 * h.tanh()), &exec);
        assert!(one_sided.open_tail.iter().all(|&o| o));
        assert!(one_sided.mfpt().unwrap().iter().all(|m| m.is_finite() && *m > 1e10));
        let both = Chain::of_map(&mesh, 0.05, &|x, h| (h.abs() < 0.5).then(|| 0.5 * x + 0.1 * h.tanh()), &exec);
        assert!(both.open_tail.iter().all(|&o| !o));
    }
}

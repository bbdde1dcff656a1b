//! The disturbed return-map chain on the apex state (z, ydot) of any of paper 2's templates
//! (TD-SLIP and MD-SLIP change energy, so their apex is two-dimensional): a fixed control, the
//! ground under every stride at a height drawn afresh from N(mean, sigma^2), and a Markov chain
//! over a (z, ydot) mesh with one absorbing fall, solved by `absorption` (MFPT, lambda_2, the
//! quasi-stationary distribution, survival curves).
//!
//! Discretisation (docs/robustness.md, "The 2-D chain"): the ground as the 1-D chain's
//! (`metastability::outcomes_over`: cells over +-span sigma, fall boundaries bisected, the tails
//! in pieces at their conditional means); next apexes bilinearly interpolated onto the four
//! nodes around them; a next apex beyond the mesh absorbed as a fall and reported.
//!
//! The Monte Carlo here does not use the chain's stride: it runs `apex_map::stride` over level
//! ground at the drawn height in the datum frame (the terrain's own touchdown search and body
//! checks, no frame shift), so it checks the ground shift, the fall rules and the
//! discretisation at once; bench/independent_mfpt_mc.py checks the stance too (SLIP).

use super::absorption::{Absorption, Iterations, Transitions};
use super::metastability::{ground_stride, outcomes_over, MfptError, MonteCarlo, Outcomes, TAIL_END};
use crate::analysis::gaits::stability_map::Grid;
use crate::ground::profiles::{Harmonics, Profile};
use crate::hybrid::Settings;
use crate::models::apex_map::{stride, Apex};
use crate::models::{Control, Model};
use crate::parallel::Parallel;
use crate::params::{finite, positive, ParamError};
use crate::random::SplitMix64;

/// A model with a fixed control on ground whose height is drawn per stride.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disturbed {
    pub model: Model,
    pub control: Control,
    /// The ground height per stride: N(`mean`, `sigma`^2) (leg lengths, from the datum).
    pub mean: f64,
    pub sigma: f64,
    pub settings: Settings,
}

impl Disturbed {
    pub fn new(model: Model, control: Control, mean: f64, sigma: f64, settings: Settings) -> Result<Self, ParamError> {
        control.validate()?;
        Ok(Self { model, control, mean: finite("ground_mean", mean)?, sigma: positive("sigma", sigma)?, settings })
    }
    /// One stride from apex (z, ydot) over ground at `mean + h` (the chain's stride).
    pub fn step(&self, z: f64, vy: f64, h: f64) -> Option<(f64, f64)> {
        ground_stride(&self.model, &self.control, &self.settings, z, vy, self.mean + h)
    }
}

/// The mesh over the apex (z, ydot): the nodes of a regular grid (ends included), node (iz,
/// ivy) numbered iz * nvy + ivy, and the ground's cells per stride over +-`span` sigma.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Mesh2 {
    pub states: Grid,
    pub cells: usize,
    pub span: f64,
}

impl Mesh2 {
    pub fn validate(&self) -> Result<(), ParamError> {
        let g = &self.states;
        if !(g.z_min.is_finite() && g.z_max > g.z_min && g.z_max.is_finite()) {
            return Err(ParamError::new("z_max", g.z_max, "give finite z_min < z_max"));
        }
        if !(g.vy_min.is_finite() && g.vy_max > g.vy_min && g.vy_max.is_finite()) {
            return Err(ParamError::new("vy_max", g.vy_max, "give finite vy_min < vy_max"));
        }
        for (name, n) in [("nz", g.nz), ("nvy", g.nvy)] {
            if !(3..=1000).contains(&n) {
                return Err(ParamError::new(name, n as f64, "the mesh needs 3 to 1000 nodes per axis"));
            }
        }
        if !(4..=1000).contains(&self.cells) {
            return Err(ParamError::new("cells", self.cells as f64, "the ground needs 4 to 1000 cells per stride"));
        }
        if !(self.span >= 1.0 && self.span <= TAIL_END / 2.0) {
            return Err(ParamError::new("span", self.span, format!("give 1 to {} sigma", TAIL_END / 2.0)));
        }
        Ok(())
    }
    pub fn nodes(&self) -> usize {
        self.states.cells()
    }
    pub fn node(&self, i: usize) -> (f64, f64) {
        (self.states.z(i / self.states.nvy), self.states.vy(i % self.states.nvy))
    }
    /// Twice as fine in both axes and in the ground.
    pub fn refined(&self) -> Self {
        let g = self.states;
        Self { states: Grid { nz: 2 * g.nz - 1, nvy: 2 * g.nvy - 1, ..g }, cells: 2 * self.cells, ..*self }
    }
    /// Bilinear weights of (z, ydot) on its four nodes; `None` beyond the mesh.
    pub fn weights(&self, z: f64, vy: f64) -> Option<[(usize, f64); 4]> {
        let g = &self.states;
        let u = (z - g.z_min) / (g.z_max - g.z_min) * (g.nz - 1) as f64;
        let v = (vy - g.vy_min) / (g.vy_max - g.vy_min) * (g.nvy - 1) as f64;
        if !(u >= 0.0 && u <= (g.nz - 1) as f64 && v >= 0.0 && v <= (g.nvy - 1) as f64) {
            return None;
        }
        let (i, j) = ((u.floor() as usize).min(g.nz - 2), (v.floor() as usize).min(g.nvy - 2));
        let (a, b) = (u - i as f64, v - j as f64);
        let (k, n) = (i * g.nvy + j, g.nvy);
        Some([(k, (1.0 - a) * (1.0 - b)), (k + 1, (1.0 - a) * b), (k + n, a * (1.0 - b)), (k + n + 1, a * b)])
    }
    fn outside(&self, s: &(f64, f64)) -> bool {
        self.weights(s.0, s.1).is_none()
    }
}

/// One node's row: sparse transitions in column order, the fall mass (beyond-the-mesh mass
/// included), the beyond-the-mesh mass, and whether a tail stays open.
pub type Row2 = (Vec<(usize, f64)>, f64, f64, bool);

/// One stride's outcomes onto the mesh, `step(h)` the next apex over ground height h ~ N(0,
/// sigma^2) (None: a fall), each next apex split bilinearly over its four nodes.
pub fn mesh_row_of(step: &dyn Fn(f64) -> Option<(f64, f64)>, sigma: f64, mesh: &Mesh2) -> Row2 {
    let o: Outcomes<(f64, f64)> = outcomes_over(step, &|s| mesh.outside(s), sigma, mesh.cells, mesh.span);
    let mut row: Vec<(usize, f64)> = Vec::with_capacity(4 * o.next.len());
    for &(p, (zn, vn)) in &o.next {
        if let Some(w) = mesh.weights(zn, vn) {
            row.extend(w.iter().filter(|e| e.1 > 0.0).map(|&(k, wk)| (k, wk * p)));
        }
    }
    row.sort_by_key(|e| e.0);
    let mut merged: Vec<(usize, f64)> = Vec::with_capacity(row.len());
    for (k, v) in row {
        match merged.last_mut() {
            Some(last) if last.0 == k => last.1 += v,
            _ => merged.push((k, v)),
        }
    }
    (merged, o.fall, o.outside, o.open_tail)
}

/// [`mesh_row_of`] for the model's stride from apex (z, ydot).
pub fn mesh_row(sys: &Disturbed, mesh: &Mesh2, z: f64, vy: f64) -> Row2 {
    mesh_row_of(&|h| sys.step(z, vy, h), sys.sigma, mesh)
}

/// The chain: Q over the mesh's nodes with each node's fall mass, and what left the mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain2 {
    pub mesh: Mesh2,
    pub q: Transitions,
    pub outside: Vec<f64>,
    pub open_tail: Vec<bool>,
}

impl Chain2 {
    /// The model's chain (in parallel over nodes; the same bits for any thread count); an
    /// invalid mesh is refused with its field.
    pub fn build(
        sys: &Disturbed,
        mesh: &Mesh2,
        tick: &(dyn Fn() + Sync),
        runner: &impl Parallel,
    ) -> Result<Self, ParamError> {
        let g = &mesh.states;
        if !(g.z_min.is_finite() && g.z_min > 0.0) {
            return Err(ParamError::new("z_min", g.z_min, "apex heights lie above the datum: give z_min > 0"));
        }
        if !(g.vy_min.is_finite() && g.vy_min >= 0.0) {
            return Err(ParamError::new("vy_min", g.vy_min, "forward apex speeds: give vy_min >= 0"));
        }
        Self::of_map(mesh, sys.sigma, &|(z, vy), h| sys.step(z, vy, h), tick, runner)
    }
    /// The chain of any two-dimensional map disturbed by a normal height: `step(x, h)` is the
    /// next state from node state x over h ~ N(0, sigma^2) (the outside oracles' door).
    pub fn of_map(
        mesh: &Mesh2,
        sigma: f64,
        step: &(dyn Fn((f64, f64), f64) -> Option<(f64, f64)> + Sync),
        tick: &(dyn Fn() + Sync),
        runner: &impl Parallel,
    ) -> Result<Self, ParamError> {
        mesh.validate()?;
        let rows = runner.map_units(mesh.nodes(), |i| {
            let x = mesh.node(i);
            let r = mesh_row_of(&|h| step(x, h), sigma, mesh);
            tick();
            r
        });
        let outside = rows.iter().map(|r| r.2).collect();
        let open_tail = rows.iter().map(|r| r.3).collect();
        Ok(Self { mesh: *mesh, q: Transitions::from_rows(rows.into_iter().map(|r| (r.0, r.1))), outside, open_tail })
    }
    /// The MFPT, lambda_2, the quasi-stationary distribution and the survival curves from the
    /// apexes `starts` (each its first stride exactly, then the mesh).
    pub fn solve(
        &self,
        sys: &Disturbed,
        starts: &[(f64, f64)],
        it: &Iterations,
        runner: &impl Parallel,
    ) -> Result<Absorption, MfptError> {
        let rows: Vec<Vec<(usize, f64)>> = starts.iter().map(|&(z, vy)| mesh_row(sys, &self.mesh, z, vy).0).collect();
        self.q.absorption(&rows, it, runner)
    }
}

/// `episodes` runs from apex (z, ydot), each stride over level ground at a height drawn from
/// N(mean, sigma^2) in the datum frame (module doc), a next apex beyond the mesh ending a run as a
/// fall (as the chain absorbs it); episode e draws from stream e of `seed`.
#[allow(clippy::too_many_arguments)]
pub fn monte_carlo2(
    sys: &Disturbed,
    mesh: &Mesh2,
    z: f64,
    vy: f64,
    episodes: usize,
    max_strides: usize,
    seed: u64,
    runner: &impl Parallel,
) -> MonteCarlo {
    let lengths: Vec<(usize, bool)> = runner.map_units(episodes, |e| {
        let mut rng = SplitMix64::stream(seed, e as u64);
        let mut apex = Apex { t: 0.0, y: 0.0, z, vy };
        for k in 1..=max_strides {
            let h = sys.mean + sys.sigma * rng.gaussian();
            let ground = Profile::Harmonics(Harmonics { mean: h, period: 1.0, terms: Vec::new() });
            let start = Apex { t: 0.0, y: 0.0, ..apex };
            match stride(&sys.model, &ground, start, &sys.control, &sys.settings, None).next {
                Ok(n) if n.vy > 0.0 && mesh.weights(n.z, n.vy).is_some() => apex = n,
                _ => return (k, false),
            }
        }
        (max_strides, true)
    });
    MonteCarlo::of_lengths(episodes, max_strides, &lengths)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::robustness::metastability::{Chain, Mesh};
    use crate::study::Executor;

    /// A 2-D map whose first coordinate is the AR(1) map x' = x / 2 + h (failing beyond
    /// |x'| = 1) and whose second contracts without falling: its x-marginal rows are the 1-D
    /// chain's, so the 2-D chain's MFPT at every node (x_i, y_j) is the 1-D chain's at x_i (GTH,
    /// subtraction-free) whatever y_j, from 2e2 to 1.6e21 strides: the bilinear rows, the
    /// transposes and the power iterations against the dense elimination.
    #[test]
    fn a_product_map_gives_the_one_dimensional_chains_mfpt_at_every_node() {
        let exec = Executor::default();
        let (nx, ny) = (81, 5);
        let mesh1 = Mesh { z_min: -1.0, z_max: 1.0, nodes: nx, cells: 80, span: 6.0 };
        let states = Grid { z_min: -1.0, z_max: 1.0, nz: nx, vy_min: 0.0, vy_max: 1.0, nvy: ny };
        let mesh2 = Mesh2 { states, cells: 80, span: 6.0 };
        for sigma in [0.3, 0.2, 0.09] {
            let m1 = Chain::of_map(&mesh1, sigma, &|x, h| Some(0.5 * x + h), &exec).mfpt().unwrap();
            let chain =
                Chain2::of_map(&mesh2, sigma, &|(x, y), h| Some((0.5 * x + h, 0.3 * y + 0.1)), &|| {}, &exec).unwrap();
            let start = vec![(40 * ny + 2, 1.0)];
            let a = chain.q.absorption(&[start], &Iterations { horizon: 10, ..Default::default() }, &exec).unwrap();
            for i in 0..mesh2.nodes() {
                let want = m1[i / ny];
                assert!((a.mfpt[i] / want - 1.0).abs() < 1e-8, "sigma {sigma}, node {i}: {} vs {want}", a.mfpt[i]);
            }
            assert!((a.start_mfpt[0] / (1.0 + m1[40]) - 1.0).abs() < 1e-8);
            // 1 - lambda_2 from the fall masses: the MFPT from the distribution is its inverse.
            let from_qsd: f64 = a.qsd.iter().zip(&a.mfpt).map(|(p, m)| p * m).sum();
            assert!((from_qsd * a.gap - 1.0).abs() < 1e-8, "sigma {sigma}: {from_qsd} x {}", a.gap);
        }
    }

    /// A mesh too small for its bilinear cells is refused, naming the axis.
    #[test]
    fn a_degenerate_mesh_is_refused() {
        let states = Grid { z_min: 0.5, z_max: 1.5, nz: 1, vy_min: 0.0, vy_max: 1.0, nvy: 5 };
        let mesh = Mesh2 { states, cells: 16, span: 6.0 };
        let err = Chain2::of_map(&mesh, 0.1, &|x, _| Some(x), &|| {}, &crate::parallel::Serial).unwrap_err();
        assert!(err.to_string().contains("nz"), "{err}");
    }

    /// The rows are the same bits on one thread and on several.
    #[test]
    fn the_chain_is_the_same_for_any_thread_count() {
        let states = Grid { z_min: -1.0, z_max: 1.0, nz: 21, vy_min: 0.0, vy_max: 1.0, nvy: 7 };
        let mesh = Mesh2 { states, cells: 16, span: 6.0 };
        let step = |(x, y): (f64, f64), h: f64| Some((0.5 * x + (0.3 + y) * h, 0.5 * y + 0.2 * x * x));
        let one = Chain2::of_map(&mesh, 0.2, &step, &|| {}, &crate::parallel::Serial).unwrap();
        let two = Chain2::of_map(&mesh, 0.2, &step, &|| {}, &Executor::default()).unwrap();
        assert_eq!(one, two);
        let it = Iterations { horizon: 5, ..Default::default() };
        let a = one.q.absorption(&[vec![(3, 1.0)]], &it, &crate::parallel::Serial).unwrap();
        let b = two.q.absorption(&[vec![(3, 1.0)]], &it, &Executor::default()).unwrap();
        assert_eq!(a, b);
    }
}

//! Viability of a return map over a state x action grid, with the definitions of Heim &
//! Sproewitz ("Beyond basins of attraction: quantifying robustness of natural dynamics", IEEE T-RO
//! 2019) as their code `vibly` computes them:
//! - the transition map: every pair q = (s, a) of the grid goes to the bin of its next state, bins
//!   as `np.digitize` numbers them (bin b of an axis holds grid[b-1] <= x < grid[b], 0 <= b <= n);
//! - Q_F, the failure set: the pairs whose step fails (infeasible start, a fall, a reversal);
//! - Q_V, the viable set, and S_V, the viability kernel: the largest set of pairs outside Q_F whose
//!   next bin has every grid corner (the grid points b-1 and b of each axis that exist) in S_V,
//!   where S_V is the set of states with at least one viable action (vibly's conservative rule);
//! - S_M, the measure: the share of viable actions of each state, and Q_M its map back to Q (the
//!   mean of S_M over the corners of each viable pair's next bin).
//!
//! vibly removes pairs in repeated sweeps over Q until S_V stops changing; the kernel is the
//! greatest fixed point of that removal, so a worklist over reverse edges (a state that leaves S_V
//! removes exactly the pairs that have it as a corner) gives the same sets in one pass.

use super::kernel::{bin_corners, kernel, q_measure, NextIndex, StateShape, Successors};
use crate::hybrid::lanes::{block_on, Batch, Engine};
use crate::models::slip::SlipFamily;
use crate::models::StanceEngine;
use crate::parallel::Parallel;
use crate::params::ParamError;

/// State dimensions a grid may have (an apex height, or an apex height and speed).
pub const MAX_STATE_DIMS: usize = 2;
/// Action dimensions a grid may have (theta, alpha, c0, c1: at most three at once).
pub const MAX_ACTION_DIMS: usize = 3;

/// One axis of a grid: its name (as a front end spells the parameter) and its values.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Axis {
    pub name: &'static str,
    pub values: Vec<f64>,
}

impl Axis {
    pub fn new(name: &'static str, values: Vec<f64>) -> Result<Self, ParamError> {
        if values.is_empty() {
            return Err(ParamError::choice(name, "the grid needs at least one value"));
        }
        if let Some(v) = values.iter().find(|v| !v.is_finite()) {
            return Err(ParamError::new(name, *v, "every grid value must be a finite number"));
        }
        if let Some(w) = values.windows(2).find(|w| w[1] <= w[0]) {
            return Err(ParamError::new(name, w[1], "grid values must increase strictly (as np.digitize bins them)"));
        }
        Ok(Self { name, values })
    }
    pub fn len(&self) -> usize {
        self.values.len()
    }
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
    /// The nearest grid node, the first of two at equal distance (vibly's nearest binning,
    /// `np.argmin(np.abs(grid - x))`); NaN gives the first node as `argmin` does.
    pub fn nearest(&self, x: f64) -> usize {
        let i = self.values.partition_point(|&g| g < x);
        if i == 0 || x.is_nan() {
            return 0;
        }
        if i == self.values.len() {
            return i - 1;
        }
        if x - self.values[i - 1] <= self.values[i] - x {
            i - 1
        } else {
            i
        }
    }
    /// `np.digitize(x, values)`: the number of grid values <= x (0 ..= n). NaN bins past the end.
    pub fn bin(&self, x: f64) -> usize {
        if x.is_nan() {
            return self.values.len();
        }
        self.values.partition_point(|&g| g <= x)
    }
}

/// A state grid and an action grid; pairs are numbered states first, actions last, each in
/// row-major order (vibly's `itertools.product(*states, *actions)`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Grids {
    pub states: Vec<Axis>,
    pub actions: Vec<Axis>,
}

impl Grids {
    pub fn new(states: Vec<Axis>, actions: Vec<Axis>) -> Result<Self, ParamError> {
        if states.is_empty() || states.len() > MAX_STATE_DIMS {
            return Err(ParamError::choice("states", format!("need 1 or {MAX_STATE_DIMS} state axes")));
        }
        if actions.is_empty() || actions.len() > MAX_ACTION_DIMS {
            return Err(ParamError::choice("actions", format!("need 1 to {MAX_ACTION_DIMS} action axes")));
        }
        Ok(Self { states, actions })
    }
    pub fn n_states(&self) -> usize {
        self.states.iter().map(Axis::len).product()
    }
    pub fn n_actions(&self) -> usize {
        self.actions.iter().map(Axis::len).product()
    }
    pub fn n_pairs(&self) -> usize {
        self.n_states() * self.n_actions()
    }
    /// The grid point of a flat index over `axes` (row-major), into `out`.
    fn point(axes: &[Axis], mut index: usize, out: &mut [f64]) {
        for (d, axis) in axes.iter().enumerate().rev() {
            out[d] = axis.values[index % axis.len()];
            index /= axis.len();
        }
    }
    pub fn state(&self, s: usize, out: &mut [f64]) {
        Self::point(&self.states, s, out)
    }
    pub fn action(&self, a: usize, out: &mut [f64]) {
        Self::point(&self.actions, a, out)
    }
    /// The flat bin index (row-major over bins of n + 1 per axis) of a state.
    pub fn bin(&self, x: &[f64]) -> u32 {
        let mut b = 0usize;
        for (d, axis) in self.states.iter().enumerate() {
            b = b * (axis.len() + 1) + axis.bin(x[d]);
        }
        b as u32
    }
    /// Calls `f` with the flat state index of every grid corner of bin `bin` (vibly's
    /// `get_grid_indices`): per axis the points b - 1 and b that exist.
    pub fn corners(&self, bin: u32, f: impl FnMut(usize)) {
        let mut sizes = [0usize; MAX_STATE_DIMS];
        for (n, axis) in sizes.iter_mut().zip(&self.states) {
            *n = axis.len();
        }
        bin_corners(&sizes[..self.states.len()], bin as usize, f)
    }
    /// The distance of `x` from the nearest bin edge (grid value) over its axes: how far a next
    /// state is from changing bins.
    pub fn edge_distance(&self, x: &[f64]) -> f64 {
        self.states
            .iter()
            .enumerate()
            .map(|(d, axis)| axis.values.iter().map(|g| (x[d] - g).abs()).fold(f64::INFINITY, f64::min))
            .fold(f64::INFINITY, f64::min)
    }
}

/// A return map on a grid's coordinates: the next state of a state-action pair, or its failure.
/// Each state's actions are evaluated in order by one caller, so a model may carry iteration
/// state from one action to the next in `warm` (TD-SLIP's torque duration).
#[allow(async_fn_in_trait)]
pub trait ReturnMap: Sync {
    /// The lane family of its stances (`hybrid::lanes`), and how its batches run.
    fn family(&self) -> SlipFamily;
    fn lane_mode(&self) -> crate::hybrid::lanes::LaneMode {
        crate::hybrid::lanes::LaneMode::current()
    }
    /// The next state of (`s`, `a`) into `next`, or `false` when the pair is in Q_F, the stances
    /// on `engine`.
    async fn next_on(
        &self,
        engine: StanceEngine<'_>,
        s: &[f64],
        a: &[f64],
        warm: &mut crate::models::WarmStart,
        next: &mut [f64],
    ) -> bool;
    /// [`ReturnMap::next_on`] at once.
    fn next(&self, s: &[f64], a: &[f64], warm: &mut crate::models::WarmStart, next: &mut [f64]) -> bool {
        block_on(self.next_on(Engine::Scalar, s, a, warm, next))
    }
}

/// One pair's transition: its next state, or `None` when it fails.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Transition {
    pub next: Option<[f64; MAX_STATE_DIMS]>,
}

/// The transitions of every action of state `s`, in action order.
pub fn state_transitions<M: ReturnMap>(map: &M, grids: &Grids, s: usize) -> Vec<Transition> {
    block_on(state_transitions_on(Engine::Scalar, map, grids, s))
}

/// [`state_transitions`] with the stances on `engine`.
pub async fn state_transitions_on<M: ReturnMap>(
    engine: StanceEngine<'_>,
    map: &M,
    grids: &Grids,
    s: usize,
) -> Vec<Transition> {
    let (mut x, mut a, mut next) = ([0.0; MAX_STATE_DIMS], [0.0; MAX_ACTION_DIMS], [0.0; MAX_STATE_DIMS]);
    let (ds, da) = (grids.states.len(), grids.actions.len());
    grids.state(s, &mut x[..ds]);
    let mut warm = crate::models::WarmStart::default();
    let mut out = Vec::with_capacity(grids.n_actions());
    for ai in 0..grids.n_actions() {
        grids.action(ai, &mut a[..da]);
        let ok = map.next_on(engine, &x[..ds], &a[..da], &mut warm, &mut next[..ds]).await;
        out.push(Transition { next: ok.then_some(next) });
    }
    out
}

/// The transitions of the states `states`, one lane batch (each state's actions in order in
/// one lane, as [`state_transitions`]), in state order.
pub fn states_transitions<M: ReturnMap>(
    map: &M,
    grids: &Grids,
    states: std::ops::Range<usize>,
) -> Vec<Vec<Transition>> {
    let batch = Batch::with_mode(map.family(), map.lane_mode());
    batch.run(states.len(), |i, engine| state_transitions_on(engine, map, grids, states.start + i)).0
}

/// States per lane batch of [`TransitionMap::compute`].
const STATE_BLOCK: usize = 64;

/// The transition map of a grid: next bins, Q_F and the next states.
#[derive(Debug, Clone, PartialEq)]
pub struct TransitionMap {
    /// Next bin of every pair (0 for failed pairs, as vibly stores them).
    pub next_bin: Vec<u32>,
    /// Q_F.
    pub fail: Vec<bool>,
    /// Next state of every pair, `dims` values each (NaN where it failed).
    pub next_state: Vec<f64>,
    pub dims: usize,
}

impl TransitionMap {
    /// Assembles the map from every state's transitions (in state order).
    pub fn from_transitions(grids: &Grids, rows: impl IntoIterator<Item = Transition>) -> Self {
        let dims = grids.states.len();
        let n = grids.n_pairs();
        let (mut next_bin, mut fail, mut next_state) =
            (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n * dims));
        for t in rows {
            match t.next {
                Some(x) => {
                    next_bin.push(grids.bin(&x[..dims]));
                    fail.push(false);
                    next_state.extend_from_slice(&x[..dims]);
                }
                None => {
                    next_bin.push(0);
                    fail.push(true);
                    next_state.extend(std::iter::repeat_n(f64::NAN, dims));
                }
            }
        }
        Self { next_bin, fail, next_state, dims }
    }
    /// Assembles the map from next bins alone (`None`: failed), the next states unknown (NaN):
    /// the form a chunked run stores.
    pub fn from_bins(grids: &Grids, bins: impl IntoIterator<Item = Option<u32>>) -> Self {
        let dims = grids.states.len();
        let (next_bin, fail): (Vec<u32>, Vec<bool>) = bins.into_iter().map(|b| (b.unwrap_or(0), b.is_none())).unzip();
        let next_state = vec![f64::NAN; next_bin.len() * dims];
        Self { next_bin, fail, next_state, dims }
    }
    /// Computes every pair, in parallel over states (deterministic for any thread count: each
    /// state's actions run in order on one thread); `tick` is called once per state.
    pub fn compute<M: ReturnMap>(map: &M, grids: &Grids, tick: &(dyn Fn() + Sync), runner: &impl Parallel) -> Self {
        let n = grids.n_states();
        let rows: Vec<Vec<Transition>> = runner.map_blocks(n, STATE_BLOCK, |states| {
            let rows = states_transitions(map, grids, states);
            rows.iter().for_each(|_| tick());
            rows
        });
        Self::from_transitions(grids, rows.into_iter().flatten())
    }
    pub fn next_state_of(&self, q: usize) -> &[f64] {
        &self.next_state[q * self.dims..(q + 1) * self.dims]
    }
}

/// Q_V, S_V, S_M and Q_M of a transition map.
#[derive(Debug, Clone, PartialEq)]
pub struct Viability {
    pub q_viable: Vec<bool>,
    pub s_viable: Vec<bool>,
    /// S_M: share of each state's actions in Q_V.
    pub s_measure: Vec<f64>,
    /// Q_M: for a viable pair, the mean of S_M over the corners of its next bin; 0 elsewhere.
    pub q_measure: Vec<f64>,
}

impl Viability {
    /// The kernel's share of the state grid.
    pub fn kernel_share(&self) -> f64 {
        self.s_viable.iter().filter(|&&v| v).count() as f64 / self.s_viable.len().max(1) as f64
    }
    /// Q_V's share of the pairs.
    pub fn viable_share(&self) -> f64 {
        self.q_viable.iter().filter(|&&v| v).count() as f64 / self.q_viable.len().max(1) as f64
    }
}

/// Q_V and S_V by a worklist over reverse edges (each pair is removed at most once), then S_M and
/// Q_M, the successors of a pair its next bin's corners. Equal to vibly's `compute_QV`,
/// `project_Q2S(np.mean)` and `map_S2Q`.
pub fn viable_sets(grids: &Grids, map: &TransitionMap) -> Viability {
    let shape = StateShape::new(grids.states.iter().map(Axis::len).collect()).expect("grids have 1 or 2 state axes");
    let succ = Successors::new(&shape, map.next_bin.iter().map(|&b| b as u64), &map.fail, |_| NextIndex::Bin)
        .expect("next bins lie on the grid's bins");
    let k = kernel(&succ, grids.n_actions());
    let q_measure = q_measure(&succ, &k.q_viable, &k.s_measure);
    Viability { q_viable: k.q_viable, s_viable: k.s_viable, s_measure: k.s_measure, q_measure }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// vibly's sweeps, written as they are: remove pairs whose next bin leaves the current S_V,
    /// recompute S_V after each sweep, until it stops changing.
    fn sweeps(grids: &Grids, map: &TransitionMap) -> (Vec<bool>, Vec<bool>) {
        let na = grids.n_actions();
        let mut qv: Vec<bool> = map.fail.iter().map(|f| !f).collect();
        let project = |qv: &[bool]| qv.chunks(na).map(|c| c.iter().any(|&v| v)).collect::<Vec<bool>>();
        let mut sv = project(&qv);
        loop {
            for q in 0..qv.len() {
                if qv[q] {
                    let mut all_in = true;
                    let mut any = false;
                    grids.corners(map.next_bin[q], |c| {
                        any = true;
                        if !sv[c] {
                            all_in = false;
                        }
                    });
                    if !any || !all_in {
                        qv[q] = false;
                    }
                }
            }
            let new = project(&qv);
            if new == sv {
                return (qv, sv);
            }
            sv = new;
        }
    }

    /// A toy system on random bins: the worklist equals vibly's sweeps on 200 random maps, in
    /// one and two state dimensions.
    #[test]
    fn worklist_equals_repeated_sweeps() {
        let mut rng = crate::random::SplitMix64(5);
        for trial in 0..200 {
            let two = trial % 2 == 1;
            let axis = |n: usize, name| Axis::new(name, (0..n).map(|i| i as f64).collect()).unwrap();
            let states = if two { vec![axis(6, "z"), axis(5, "vy")] } else { vec![axis(15, "s")] };
            let grids = Grids::new(states, vec![axis(4, "theta")]).unwrap();
            let n = grids.n_pairs();
            let dims = grids.states.len();
            let fail_rate = 0.05 + 0.3 * rng.unit();
            let rows: Vec<Transition> = (0..n)
                .map(|_| {
                    let fail = rng.unit() < fail_rate;
                    let mut x = [0.0; MAX_STATE_DIMS];
                    for d in 0..dims {
                        x[d] = -1.0 + rng.unit() * (grids.states[d].len() as f64 + 1.0);
                    }
                    Transition { next: (!fail).then_some(x) }
                })
                .collect();
            let map = TransitionMap::from_transitions(&grids, rows);
            let v = viable_sets(&grids, &map);
            let (qv, sv) = sweeps(&grids, &map);
            assert_eq!(v.q_viable, qv, "trial {trial}");
            assert_eq!(v.s_viable, sv, "trial {trial}");
            // Closure and maximality, from the definition alone: a pair is viable exactly when it
            // does not fail and every corner of its next bin (there is one at least) is a state
            // with a viable action; S_V is the states with one.
            let na = grids.n_actions();
            for q in 0..n {
                let mut corners = Vec::new();
                grids.corners(map.next_bin[q], |c| corners.push(c));
                let closed = !map.fail[q] && !corners.is_empty() && corners.iter().all(|&c| v.s_viable[c]);
                assert_eq!(v.q_viable[q], closed, "trial {trial}, pair {q}");
            }
            for st in 0..grids.n_states() {
                assert_eq!(v.s_viable[st], (0..na).any(|a| v.q_viable[st * na + a]), "trial {trial}, state {st}");
            }
        }
    }

    #[test]
    fn bins_and_corners_follow_np_digitize() {
        let a = Axis::new("s", vec![0.0, 1.0, 2.0]).unwrap();
        assert_eq!([a.bin(-0.5), a.bin(0.0), a.bin(0.5), a.bin(1.0), a.bin(2.0), a.bin(7.0)], [0, 1, 1, 2, 3, 3]);
        let g = Grids::new(vec![a.clone(), Axis::new("v", vec![0.0, 1.0]).unwrap()], vec![a]).unwrap();
        // Bin (1, 1): corners (0, 0), (0, 1), (1, 0), (1, 1).
        let mut c = Vec::new();
        g.corners(g.bin(&[0.5, 0.5]), |i| c.push(i));
        assert_eq!(c, vec![0, 1, 2, 3]);
        // Beyond the last value on both axes: only the last corner (2, 1).
        c.clear();
        g.corners(g.bin(&[9.0, 9.0]), |i| c.push(i));
        assert_eq!(c, vec![5]);
        assert!(Axis::new("theta", vec![0.0, 0.0]).unwrap_err().to_string().contains("theta"));
        // Nearest node as np.argmin(np.abs(grid - x)): ties to the first.
        let n = Axis::new("s", vec![0.0, 1.0, 3.0]).unwrap();
        let near: Vec<usize> = [-1.0, 0.5, 0.6, 2.0, 2.1, 9.0].iter().map(|&x| n.nearest(x)).collect();
        assert_eq!(near, vec![0, 0, 1, 1, 2, 2]);
    }
}

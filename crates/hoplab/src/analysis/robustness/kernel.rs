//! The viability kernel and vibly's value iteration over any transition map given as next
//! indices, the form vibly stores (`Q_map`): each state-action pair's next state as a flat index,
//! either a grid node (vibly's `bin_mode="nearest"`, or a pair its `check_grid` found on a node:
//! `Q_on_grid` true) or an `np.digitize` bin over n + 1 bins per axis, whose grid corners are
//! its successors (`get_grid_indices`). [`super::viability`] builds its bins from the model's
//! next states and calls the same kernel; a user's own map (Python `hoplab.kernel`) enters here.
//!
//! Definitions (Heim & Sproewitz, IEEE T-RO 2019): Q_V is the largest set of non-failing pairs
//! whose successors (at least one) all lie in S_V, S_V the states with an action in Q_V; S_M is
//! each state's share of viable actions, Q_M the mean of S_M over a viable pair's successors.

use crate::params::ParamError;

/// State axes a map given as indices may have.
pub const MAX_SHAPE_DIMS: usize = 8;

/// The sizes of a state grid's axes: grid nodes are numbered row-major over the sizes, bins
/// row-major over size + 1 per axis (vibly's `np.unravel_index` over both shapes).
#[derive(Debug, Clone, PartialEq)]
pub struct StateShape {
    sizes: Vec<usize>,
}

impl StateShape {
    pub fn new(sizes: Vec<usize>) -> Result<Self, ParamError> {
        if sizes.is_empty() || sizes.len() > MAX_SHAPE_DIMS {
            return Err(ParamError::choice("s_grid", format!("give 1 to {MAX_SHAPE_DIMS} state axes")));
        }
        if let Some(&n) = sizes.iter().find(|&&n| n == 0) {
            return Err(ParamError::new("s_grid", n as f64, "every state axis needs at least one value"));
        }
        Ok(Self { sizes })
    }
    pub fn sizes(&self) -> &[usize] {
        &self.sizes
    }
    pub fn n_states(&self) -> usize {
        self.sizes.iter().product()
    }
    pub fn n_bins(&self) -> usize {
        self.sizes.iter().map(|n| n + 1).product()
    }
}

/// Calls `f` with the flat node index of every grid corner of bin `bin` over axes of `sizes`
/// (vibly's `get_grid_indices`): per axis the nodes b - 1 and b that exist, in `itertools.product`
/// order.
pub fn bin_corners(sizes: &[usize], bin: usize, mut f: impl FnMut(usize)) {
    let dims = sizes.len();
    let mut idx = [0usize; MAX_SHAPE_DIMS];
    let mut rest = bin;
    for d in (0..dims).rev() {
        idx[d] = rest % (sizes[d] + 1);
        rest /= sizes[d] + 1;
    }
    for corner in 0..(1usize << dims) {
        let mut flat = 0usize;
        let mut inside = true;
        for d in 0..dims {
            // Bit d (from the first axis) picks b - 1 (0) or b (1).
            let take = idx[d] + ((corner >> (dims - 1 - d)) & 1);
            if take == 0 || take > sizes[d] {
                inside = false;
                break;
            }
            flat = flat * sizes[d] + (take - 1);
        }
        if inside {
            f(flat);
        }
    }
}

/// How a pair's next index reads (vibly's `Q_on_grid`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NextIndex {
    /// A bin: its grid corners are the successors.
    Bin,
    /// A grid node: the node itself is the successor.
    Node,
}

/// Every pair's successor states, in compressed rows (a failed pair has none).
#[derive(Debug, Clone, PartialEq)]
pub struct Successors {
    start: Vec<u32>,
    states: Vec<u32>,
    n_states: usize,
}

impl Successors {
    /// From each pair's next index, read as `reading(q)` says; failed pairs are skipped. An index
    /// beyond its shape is an error naming the pair.
    pub fn new(
        shape: &StateShape,
        next: impl IntoIterator<Item = u64>,
        fail: &[bool],
        reading: impl Fn(usize) -> NextIndex,
    ) -> Result<Self, ParamError> {
        let (n_states, n_bins) = (shape.n_states() as u64, shape.n_bins() as u64);
        let mut start = Vec::with_capacity(fail.len() + 1);
        let mut states = Vec::with_capacity(fail.len());
        start.push(0u32);
        let mut count = 0usize;
        for (q, b) in next.into_iter().enumerate() {
            if q >= fail.len() {
                return Err(ParamError::choice("q_map", "q_map and q_fail differ in size"));
            }
            if !fail[q] {
                match reading(q) {
                    NextIndex::Node if b < n_states => states.push(b as u32),
                    NextIndex::Bin if b < n_bins => bin_corners(shape.sizes(), b as usize, |c| states.push(c as u32)),
                    mode => {
                        let limit = if mode == NextIndex::Node { n_states } else { n_bins };
                        return Err(ParamError::new(
                            "q_map",
                            b as f64,
                            format!("pair {q}: a {mode:?} index must be below {limit} for this state grid"),
                        ));
                    }
                }
            }
            start.push(states.len() as u32);
            count = q + 1;
        }
        if count != fail.len() {
            return Err(ParamError::choice("q_map", "q_map and q_fail differ in size"));
        }
        Ok(Self { start, states, n_states: n_states as usize })
    }
    /// From each pair's successor states directly (a failed pair's are skipped), over
    /// `n_states` states.
    pub fn from_lists<L: IntoIterator<Item = usize>>(
        n_states: usize,
        lists: impl IntoIterator<Item = L>,
        fail: &[bool],
    ) -> Self {
        let mut start = vec![0u32];
        let mut states = Vec::new();
        for (q, list) in lists.into_iter().enumerate() {
            if !fail[q] {
                states.extend(list.into_iter().map(|s| {
                    assert!(s < n_states, "successor {s} of pair {q} beyond {n_states} states");
                    s as u32
                }));
            }
            start.push(states.len() as u32);
        }
        Self { start, states, n_states }
    }
    pub fn n_pairs(&self) -> usize {
        self.start.len() - 1
    }
    /// The successor states of pair `q`.
    pub fn of(&self, q: usize) -> &[u32] {
        &self.states[self.start[q] as usize..self.start[q + 1] as usize]
    }
}

/// Q_V, S_V and S_M of a map.
#[derive(Debug, Clone, PartialEq)]
pub struct Kernel {
    pub q_viable: Vec<bool>,
    pub s_viable: Vec<bool>,
    /// S_M: share of each state's actions in Q_V (vibly's `project_Q2S(Q_V, np.mean)`).
    pub s_measure: Vec<f64>,
}

/// The kernel by a worklist over reverse edges: the greatest fixed point of vibly's sweeps
/// (`compute_QV`), reached with each pair removed at most once. Pairs are numbered state-major,
/// `n_actions` per state.
pub fn kernel(succ: &Successors, n_actions: usize) -> Kernel {
    let (np, ns, na) = (succ.n_pairs(), succ.n_states, n_actions);
    // A failed pair has no successor (every bin has a corner: below the grid, node 0).
    let mut viable: Vec<bool> = (0..np).map(|q| !succ.of(q).is_empty()).collect();
    let (start, edges) = reverse_edges(succ);
    let mut actions_left: Vec<u32> =
        (0..ns).map(|s| viable[s * na..(s + 1) * na].iter().filter(|&&v| v).count() as u32).collect();
    let mut s_viable: Vec<bool> = actions_left.iter().map(|&n| n > 0).collect();
    let mut work: Vec<usize> = (0..ns).filter(|&s| !s_viable[s]).collect();
    while let Some(s) = work.pop() {
        for &q in &edges[start[s] as usize..start[s + 1] as usize] {
            let q = q as usize;
            if viable[q] {
                viable[q] = false;
                let owner = q / na;
                actions_left[owner] -= 1;
                if actions_left[owner] == 0 {
                    s_viable[owner] = false;
                    work.push(owner);
                }
            }
        }
    }
    let s_measure = actions_left.iter().map(|&n| n as f64 / na as f64).collect();
    Kernel { q_viable: viable, s_viable, s_measure }
}

/// Q_M: for a viable pair, the mean of S_M over its successors in `succ`;
/// 0 elsewhere (vibly's `map_S2Q`).
pub fn q_measure(succ: &Successors, q_viable: &[bool], s_measure: &[f64]) -> Vec<f64> {
    (0..succ.n_pairs())
        .map(|q| {
            let of = succ.of(q);
            if !q_viable[q] || of.is_empty() {
                return 0.0;
            }
            // Summed in order, then divided: numpy's order for so few terms.
            let mut sum = 0.0;
            for &s in of {
                sum += s_measure[s as usize];
            }
            sum / of.len() as f64
        })
        .collect()
}

/// A state that is never captured (see [`capture_levels`]).
pub const NEVER: u32 = u32::MAX;

/// N-step capture basins (Koolen et al., IJRR 31(10), 2012, Part 1, Sect. 3): each state's
/// level, the least N for which it is N-step capturable. Level 0 is `target`; a state has level
/// n when one of its actions does not fail and has every successor at a level below n (so bins
/// are conservative, as the kernel's are); [`NEVER`] for states outside every basin (the
/// infinity-step basin is the states below [`NEVER`]). Breadth first over reverse edges: each
/// pair is settled once, when its last successor gets a level.
pub fn capture_levels(succ: &Successors, n_actions: usize, target: &[bool]) -> Vec<u32> {
    let (np, ns, na) = (succ.n_pairs(), succ.n_states, n_actions);
    let (start, edges) = reverse_edges(succ);
    let mut waiting: Vec<u32> = (0..np).map(|q| succ.of(q).len() as u32).collect();
    let mut level = vec![NEVER; ns];
    let mut frontier: Vec<usize> = (0..ns).filter(|&s| target[s]).collect();
    for &s in &frontier {
        level[s] = 0;
    }
    let mut n = 0;
    while !frontier.is_empty() {
        n += 1;
        let mut next = Vec::new();
        for &s in &frontier {
            for &q in &edges[start[s] as usize..start[s + 1] as usize] {
                let q = q as usize;
                waiting[q] -= 1;
                let owner = q / na;
                if waiting[q] == 0 && level[owner] == NEVER {
                    level[owner] = n;
                    next.push(owner);
                }
            }
        }
        frontier = next;
    }
    level
}

/// For each state, the pairs that have it as a successor, in compressed rows.
fn reverse_edges(succ: &Successors) -> (Vec<u32>, Vec<u32>) {
    let ns = succ.n_states;
    let mut start = vec![0u32; ns + 1];
    for &s in &succ.states {
        start[s as usize + 1] += 1;
    }
    for s in 0..ns {
        start[s + 1] += start[s];
    }
    let mut fill = start.clone();
    let mut edges = vec![0u32; succ.states.len()];
    for q in 0..succ.n_pairs() {
        for &s in succ.of(q) {
            edges[fill[s as usize] as usize] = q as u32;
            fill[s as usize] += 1;
        }
    }
    (start, edges)
}

/// Where a value iteration stopped.
#[derive(Debug, Clone, PartialEq)]
pub struct ValueIteration {
    pub q_value: Vec<f64>,
    /// Sweeps made (the last one's change below the threshold, or `max_iter` of them).
    pub sweeps: usize,
    pub max_change: f64,
    pub converged: bool,
}

/// The larger of two values, NaN winning (numpy's `max`).
fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// Discounted value iteration as vibly's `control.Q_value_iteration` does it, every pair's next
/// index read the same way (`reading`), failed pairs included as vibly includes them (their
/// stored next index, 0). Q(q) = R(q) + gamma V(next), V(s) = max_a Q(s, a):
/// - `Node` (vibly's `Q_on_grid` given): V over the values at the start of the sweep (Jacobi);
/// - `Bin` (`Q_on_grid=None`): V the mean of max_a Q over the bin's corners, read as the sweep
///   updates them (Gauss-Seidel, in pair order).
///
/// Stops after the first sweep whose largest change is below `threshold`, or after `max_iter`.
#[allow(clippy::too_many_arguments)]
pub fn q_value_iteration(
    shape: &StateShape,
    next: &[u64],
    reading: NextIndex,
    rewards: &[f64],
    gamma: f64,
    start: Option<Vec<f64>>,
    threshold: f64,
    max_iter: usize,
) -> Result<ValueIteration, ParamError> {
    let np = next.len();
    let ns = shape.n_states();
    if rewards.len() != np {
        return Err(ParamError::choice("rewards", format!("need one reward per pair ({np}), got {}", rewards.len())));
    }
    if np == 0 || !np.is_multiple_of(ns) {
        return Err(ParamError::choice(
            "q_map",
            format!("{np} pairs are not a whole number of actions per state ({ns})"),
        ));
    }
    crate::params::finite("gamma", gamma)?;
    crate::params::finite("stopping_threshold", threshold)?;
    let na = np / ns;
    let none_fail = vec![false; np];
    let succ = Successors::new(shape, next.iter().copied(), &none_fail, |_| reading)?;
    let mut q = match start {
        Some(v) if v.len() != np => {
            return Err(ParamError::choice(
                "q_values",
                format!("need one start value per pair ({np}), got {}", v.len()),
            ))
        }
        Some(v) => v,
        None => vec![0.0; np],
    };
    let state_max = |q: &[f64], s: usize| q[s * na..(s + 1) * na].iter().copied().fold(f64::NEG_INFINITY, nan_max);
    let mut v = vec![0.0; ns];
    let (mut sweeps, mut max_change) = (0, 0.0);
    while sweeps < max_iter {
        sweeps += 1;
        max_change = 0.0;
        if reading == NextIndex::Node {
            for (s, vs) in v.iter_mut().enumerate() {
                *vs = state_max(&q, s);
            }
        }
        for p in 0..np {
            let value = match reading {
                NextIndex::Node => v[succ.of(p)[0] as usize],
                NextIndex::Bin => {
                    let of = succ.of(p);
                    let mut sum = 0.0;
                    for &s in of {
                        sum += state_max(&q, s as usize);
                    }
                    sum / of.len() as f64
                }
            };
            let change = (q[p] - rewards[p] - gamma * value).abs();
            if change > max_change {
                max_change = change;
            }
            q[p] = rewards[p] + gamma * value;
        }
        if max_change < threshold {
            return Ok(ValueIteration { q_value: q, sweeps, max_change, converged: true });
        }
    }
    Ok(ValueIteration { q_value: q, sweeps, max_change, converged: false })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corners_follow_get_grid_indices() {
        // sizes (3, 2): bin (1, 1) has corners (0, 0), (0, 1), (1, 0), (1, 1); bin (3, 2) only
        // (2, 1); bin (0, 0), below both grids, only (0, 0).
        let mut c = Vec::new();
        bin_corners(&[3, 2], 3 + 1, |i| c.push(i));
        assert_eq!(c, vec![0, 1, 2, 3]);
        c.clear();
        bin_corners(&[3, 2], 3 * 3 + 2, |i| c.push(i));
        assert_eq!(c, vec![5]);
        c.clear();
        bin_corners(&[3, 2], 0, |i| c.push(i));
        assert_eq!(c, vec![0]);
    }

    #[test]
    fn an_index_beyond_the_grid_is_an_error_naming_the_pair() {
        let shape = StateShape::new(vec![3]).unwrap();
        let e = Successors::new(&shape, [0u64, 3], &[false, false], |_| NextIndex::Node).unwrap_err();
        assert!(e.to_string().contains("pair 1"), "{e}");
        // As a bin, 3 is the last bin (beyond the last node).
        assert!(Successors::new(&shape, [0u64, 3], &[false, false], |_| NextIndex::Bin).is_ok());
        assert!(StateShape::new(vec![]).is_err() && StateShape::new(vec![2, 0]).is_err());
    }

    /// vibly's `compute_QV` on nodes, as written: sweeps against the S_V of the sweep's start.
    fn node_sweeps(next: &[u64], fail: &[bool], na: usize) -> Vec<bool> {
        let mut qv: Vec<bool> = fail.iter().map(|f| !f).collect();
        let project = |qv: &[bool]| qv.chunks(na).map(|c| c.iter().any(|&v| v)).collect::<Vec<bool>>();
        let mut sv = project(&qv);
        loop {
            for q in 0..qv.len() {
                if qv[q] && !sv[next[q] as usize] {
                    qv[q] = false;
                }
            }
            let new = project(&qv);
            if new == sv {
                return qv;
            }
            sv = new;
        }
    }

    #[test]
    fn node_kernel_equals_sweeps_and_is_closed_and_maximal() {
        let mut rng = crate::random::SplitMix64(11);
        for trial in 0..200 {
            let (ns, na) = (5 + trial % 17, 1 + trial % 4);
            let np = ns * na;
            let fail: Vec<bool> = (0..np).map(|_| rng.unit() < 0.2).collect();
            let next: Vec<u64> = (0..np).map(|_| (rng.unit() * ns as f64) as u64).collect();
            let shape = StateShape::new(vec![ns]).unwrap();
            let succ = Successors::new(&shape, next.iter().copied(), &fail, |_| NextIndex::Node).unwrap();
            let k = kernel(&succ, na);
            assert_eq!(k.q_viable, node_sweeps(&next, &fail, na), "trial {trial}");
            for q in 0..np {
                assert_eq!(k.q_viable[q], !fail[q] && k.s_viable[next[q] as usize], "trial {trial}, pair {q}");
            }
        }
    }

    #[test]
    fn value_iteration_reaches_the_discounted_fixed_point() {
        // Two states, one action: 0 -> 1 -> 0, rewards 1 and 0: V0 = 1 / (1 - g^2), V1 = g V0.
        let shape = StateShape::new(vec![2]).unwrap();
        let g = 0.6;
        let r = q_value_iteration(&shape, &[1, 0], NextIndex::Node, &[1.0, 0.0], g, None, 1e-14, 1000).unwrap();
        assert!(r.converged && r.sweeps < 100, "{r:?}");
        let v0 = 1.0 / (1.0 - g * g);
        assert!((r.q_value[0] - v0).abs() < 1e-12 && (r.q_value[1] - g * v0).abs() < 1e-12, "{r:?}");
        // The same map as bins: bin 2 of a 2-node axis has corner 1 only, bin 0 corner 0 only.
        let b = q_value_iteration(&shape, &[2, 0], NextIndex::Bin, &[1.0, 0.0], g, None, 1e-14, 1000).unwrap();
        assert!((b.q_value[0] - v0).abs() < 1e-12 && (b.q_value[1] - g * v0).abs() < 1e-12, "{b:?}");
        let capped = q_value_iteration(&shape, &[1, 0], NextIndex::Node, &[1.0, 0.0], g, None, 1e-14, 3).unwrap();
        assert!(!capped.converged && capped.sweeps == 3);
        assert!(q_value_iteration(&shape, &[1, 0], NextIndex::Node, &[1.0], g, None, 1e-6, 10).is_err());
    }
}

//! The robust viability kernel of a fixed touchdown angle under bounded ground: the largest set of
//! apex heights of the conservative SLIP on its energy level from which a stride over ground at
//! any height h in [h_lo, h_hi] stands and lands in the set again (Heim & Sproewitz's kernel with
//! the disturbance quantified universally, as Koolen's capture regions quantify the worst case).
//! A start apex inside it never falls on a terrain whose touchdown heights stay in the interval,
//! as long as a stride over such a terrain is the stride over flat ground at its touchdown
//! height (the SLIP's stance pivots on its toe, so only where the toe lands matters).
//!
//! Discretised as the kernel is (`kernel`): apex heights on mesh nodes, each node's strides over
//! `samples` heights evenly over the interval (ends included; a fall between two samples is
//! missed), the node's successors every grid corner of the bins its next apexes span. A node is
//! inside when no sample falls or leaves the mesh and every successor is inside.

use super::kernel::{kernel, Successors};
use super::metastability::StochasticSlip;
use crate::parallel::Parallel;
use crate::params::ParamError;

/// The apex-height mesh and the ground samples of a robust kernel.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RobustMesh {
    pub z_min: f64,
    pub z_max: f64,
    pub nodes: usize,
    /// Ground heights per node's strides, evenly over [h_lo, h_hi] (ends included).
    pub samples: usize,
}

impl RobustMesh {
    /// The chain's range on energy level `energy`: 0.05 E to 0.995 E.
    pub fn on_energy(energy: f64, nodes: usize, samples: usize) -> Self {
        Self { z_min: 0.05 * energy, z_max: 0.995 * energy, nodes, samples }
    }
    pub fn validate(&self) -> Result<(), ParamError> {
        if !(self.z_min.is_finite() && self.z_max > self.z_min) {
            return Err(ParamError::new("z_max", self.z_max, "the mesh needs z_min < z_max"));
        }
        if !(3..=100_000).contains(&self.nodes) {
            return Err(ParamError::new("nodes", self.nodes as f64, "give 3 to 100000 mesh nodes"));
        }
        if !(2..=10_000).contains(&self.samples) {
            return Err(ParamError::new("samples", self.samples as f64, "give 2 to 10000 ground samples"));
        }
        Ok(())
    }
    pub fn z(&self, i: usize) -> f64 {
        self.z_min + (self.z_max - self.z_min) * i as f64 / (self.nodes - 1) as f64
    }
    /// `np.digitize` of z over the nodes (0 ..= nodes).
    fn bin(&self, z: f64) -> usize {
        let u = (z - self.z_min) / (self.z_max - self.z_min) * (self.nodes - 1) as f64;
        if u < 0.0 {
            0
        } else {
            (u.floor() as usize + 1).min(self.nodes)
        }
    }
}

/// The kernel: which mesh nodes are inside.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustKernel {
    pub mesh: RobustMesh,
    pub inside: Vec<bool>,
}

impl RobustKernel {
    /// Whether apex height z lies inside: both nodes around it (the one node it is on) inside.
    pub fn contains(&self, z: f64) -> bool {
        let b = self.mesh.bin(z);
        if b == 0 || z > self.mesh.z_max {
            return false;
        }
        let lower = self.inside[b - 1];
        if b == self.mesh.nodes || self.mesh.z(b - 1) == z {
            return lower;
        }
        lower && self.inside[b]
    }
    pub fn share(&self) -> f64 {
        self.inside.iter().filter(|&&v| v).count() as f64 / self.inside.len() as f64
    }
}

/// The robust kernel of `theta` over ground heights in [`h_lo`, `h_hi`] (nodes in parallel; the
/// same result for any thread count).
pub fn robust_kernel(
    sys: &StochasticSlip,
    theta: f64,
    h_lo: f64,
    h_hi: f64,
    mesh: &RobustMesh,
    runner: &impl Parallel,
) -> Result<RobustKernel, ParamError> {
    mesh.validate()?;
    if !(h_lo.is_finite() && h_hi >= h_lo) {
        return Err(ParamError::new("h_hi", h_hi, "the ground interval needs h_lo <= h_hi, both finite"));
    }
    let n = mesh.nodes;
    // Each node's successor span (first and last node), or None when a sample falls.
    let spans: Vec<Option<(usize, usize)>> = runner.map_blocks(n, 16, |nodes| {
        nodes
            .map(|i| {
                let z = mesh.z(i);
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                for j in 0..mesh.samples {
                    let h = h_lo + (h_hi - h_lo) * j as f64 / (mesh.samples - 1) as f64;
                    let (zn, _) = sys.step(z, sys.speed(z), theta, h)?;
                    (lo, hi) = (lo.min(zn), hi.max(zn));
                }
                if lo < mesh.z_min || hi > mesh.z_max {
                    return None;
                }
                // Corners of every bin from lo's to hi's: nodes bin(lo) - 1 ..= bin(hi), clamped.
                let (a, b) = (mesh.bin(lo).max(1) - 1, mesh.bin(hi).min(n - 1));
                Some((a, b))
            })
            .collect()
    });
    let fail: Vec<bool> = spans.iter().map(Option::is_none).collect();
    let succ = Successors::from_lists(n, spans.iter().map(|s| s.map_or(0..0, |(a, b)| a..b + 1)), &fail);
    Ok(RobustKernel { mesh: *mesh, inside: kernel(&succ, 1).s_viable })
}

/// Each node's robust margin about ground height `center`: the largest H of `ladder` (increasing,
/// from 0) such that the node lies in the robust kernel of [center - H', center + H'] for every
/// H' of the ladder up to H; `None` where it is outside even the first. A start apex's margin is
/// the worst ground bound under which this discretisation says it never falls.
pub fn robust_margins(
    sys: &StochasticSlip,
    theta: f64,
    center: f64,
    ladder: &[f64],
    mesh: &RobustMesh,
    runner: &impl Parallel,
) -> Result<Vec<Option<f64>>, ParamError> {
    if let Some(w) = ladder.windows(2).find(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater)) {
        return Err(ParamError::new("ladder", w[1], "the bounds must increase"));
    }
    if ladder.first().is_some_and(|&h| h.is_nan() || h < 0.0) {
        return Err(ParamError::new("ladder", ladder[0], "the bounds must be 0 or more"));
    }
    let mut margin = vec![None; mesh.nodes];
    let mut alive = vec![true; mesh.nodes];
    for &h in ladder {
        let k = robust_kernel(sys, theta, center - h, center + h, mesh, runner)?;
        for i in 0..mesh.nodes {
            alive[i] &= k.inside[i];
            if alive[i] {
                margin[i] = Some(h);
            }
        }
    }
    Ok(margin)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::{settings, DEFAULT_RTOL};
    use crate::models::{Model, ModelKind};

    fn slip() -> StochasticSlip {
        StochasticSlip::new(
            Model::new(ModelKind::Slip, 36.0, 0.0).unwrap(),
            3.665,
            0.01,
            settings(DEFAULT_RTOL).unwrap(),
        )
        .unwrap()
    }

    /// The kernel shrinks as the interval widens (nested), holds its own closure, and at zero
    /// width holds the flat-ground gait's apex.
    #[test]
    fn robust_kernels_nest_and_are_closed() {
        let sys = slip();
        let theta = 0.4349372362311539;
        let mesh = RobustMesh::on_energy(sys.energy, 120, 9);
        let exec = crate::study::Executor::default();
        let k: Vec<RobustKernel> =
            [0.0, 0.02, 0.05].iter().map(|&h| robust_kernel(&sys, theta, -h, h, &mesh, &exec).unwrap()).collect();
        assert!(k[0].contains(1.02), "the gait's apex is in the zero-width kernel");
        for w in k.windows(2) {
            assert!(w[0].inside.iter().zip(&w[1].inside).all(|(a, b)| a >= b), "kernels nest");
        }
        assert!(k[2].share() < k[0].share(), "{} {}", k[2].share(), k[0].share());
        // Closure, by sampling every inside node's strides afresh.
        for (i, &inside) in k[1].inside.iter().enumerate() {
            if !inside {
                continue;
            }
            let z = mesh.z(i);
            for j in 0..9 {
                let h = -0.02 + 0.04 * j as f64 / 8.0;
                let (zn, _) = sys.step(z, sys.speed(z), theta, h).expect("an inside node stands");
                let b = mesh.bin(zn);
                assert!(k[1].inside[b.max(1) - 1] && k[1].inside[b.min(mesh.nodes - 1)], "node {i}, h {h}");
            }
        }
        assert!(robust_kernel(&sys, theta, 0.1, -0.1, &mesh, &exec).is_err());

        // Margins: a node inside the kernel of +-0.02 has a margin of at least 0.02, one outside
        // the zero-width kernel none, and the gait's apex one between.
        let ladder: Vec<f64> = (0..=10).map(|i| 0.005 * i as f64).collect();
        let m = robust_margins(&sys, theta, 0.0, &ladder, &mesh, &exec).unwrap();
        for i in 0..mesh.nodes {
            if k[1].inside[i] && k[0].inside[i] {
                assert!(m[i].is_some_and(|h| h >= 0.02), "node {i}: {:?}", m[i]);
            }
            if !k[0].inside[i] {
                assert_eq!(m[i], None, "node {i}");
            }
        }
        assert!(robust_margins(&sys, theta, 0.0, &[0.02, 0.01], &mesh, &exec).is_err());
    }
}

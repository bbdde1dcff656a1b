//! How a computation of independent units (grid cells, mesh nodes, episodes, blocks of apex
//! starts) asks for them to run side by side without knowing who runs them. The analyses take a
//! `&impl Parallel`; the one implementation that uses threads is `study::Executor` (its thread
//! count, on rayon), so no loop of the library spawns work of its own. [`Serial`] runs the units
//! one after the other (tests, and callers that want no threads).
//!
//! Every implementation returns the units' results in unit order, so a result never depends on
//! who ran it or on how many threads it had.

/// A runner of independent units.
pub trait Parallel: Sync {
    /// `f(u)` for every unit `u` of `0..n`, in unit order.
    fn map_units<R: Send, F: Fn(usize) -> R + Sync + Send>(&self, n: usize, f: F) -> Vec<R>;

    /// `f(range)` for consecutive blocks of `block` units of `0..n`, concatenated in unit order
    /// (a block is one lane batch, or one thread's share of cheap units).
    fn map_blocks<R: Send, F: Fn(std::ops::Range<usize>) -> Vec<R> + Sync + Send>(
        &self,
        n: usize,
        block: usize,
        f: F,
    ) -> Vec<R> {
        let block = block.max(1);
        self.map_units(n.div_ceil(block), |b| f(b * block..((b + 1) * block).min(n))).into_iter().flatten().collect()
    }
}

/// Runs every unit on the calling thread, in order.
#[derive(Debug, Clone, Copy, Default)]
pub struct Serial;

impl Parallel for Serial {
    fn map_units<R: Send, F: Fn(usize) -> R + Sync + Send>(&self, n: usize, f: F) -> Vec<R> {
        (0..n).map(f).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_cover_every_unit_once_in_order() {
        let v = Serial.map_blocks(10, 3, |r| r.collect::<Vec<_>>());
        assert_eq!(v, (0..10).collect::<Vec<_>>());
        assert_eq!(Serial.map_blocks(0, 3, |r| r.collect::<Vec<usize>>()), Vec::<usize>::new());
        assert_eq!(Serial.map_units(4, |u| u * u), vec![0, 1, 4, 9]);
    }
}

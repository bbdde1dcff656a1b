//! Maps over a grid of apex states (paper 2, Figs. 5-7): for every cell (z_a, ydot_a), the
//! periodic gait of a model and its stability. Cells are independent and computed side by side
//! by the caller's runner (`crate::parallel`); results are in cell order, so the map is
//! bit-identical for any number of threads.

use crate::analysis::gaits::fixed_point::{preferred_gait, FixedPoint, FixedPointError, Options, Unknowns};

use crate::models::apex_map::Target;
use crate::models::Model;
use crate::parallel::Parallel;
use crate::params::{finite, ParamError};

/// A regular grid over apex height and speed (both ends included).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Grid {
    pub z_min: f64,
    pub z_max: f64,
    pub nz: usize,
    pub vy_min: f64,
    pub vy_max: f64,
    pub nvy: usize,
}

impl Grid {
    /// Paper 2, Sect. 4: z_a in [1, 2], ydot_a in [0, 3.2].
    pub fn paper(nz: usize, nvy: usize) -> Self {
        Self { z_min: 1.0, z_max: 2.0, nz, vy_min: 0.0, vy_max: 3.2, nvy }
    }
    pub fn validate(&self) -> Result<(), ParamError> {
        if self.nz == 0 || self.nvy == 0 {
            return Err(ParamError::choice(
                "grid",
                format!("{}x{} has no cells: give at least 1x1 (for example 100x100)", self.nz, self.nvy),
            ));
        }
        for (field, v) in
            [("z_min", self.z_min), ("z_max", self.z_max), ("vy_min", self.vy_min), ("vy_max", self.vy_max)]
        {
            finite(field, v)?;
        }
        if self.z_min < 1.0 {
            return Err(ParamError::new(
                "z_min",
                self.z_min,
                "apex heights of periodic gaits start at the leg rest length 1 (paper 2 uses z_a in [1, 2])",
            ));
        }
        if self.z_max < self.z_min || self.vy_max < self.vy_min || self.vy_min < 0.0 {
            return Err(ParamError::choice(
                "grid",
                "the bounds must satisfy 1 <= z_min <= z_max and 0 <= vy_min <= vy_max",
            ));
        }
        Ok(())
    }
    fn axis(lo: f64, hi: f64, n: usize, i: usize) -> f64 {
        if n == 1 {
            lo
        } else {
            lo + (hi - lo) * i as f64 / (n - 1) as f64
        }
    }
    pub fn z(&self, i: usize) -> f64 {
        Self::axis(self.z_min, self.z_max, self.nz, i)
    }
    pub fn vy(&self, j: usize) -> f64 {
        Self::axis(self.vy_min, self.vy_max, self.nvy, j)
    }
    pub fn cells(&self) -> usize {
        self.nz * self.nvy
    }
}

/// One cell of a map.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    pub iz: usize,
    pub ivy: usize,
    pub z: f64,
    pub vy: f64,
    /// The reported gait: the stable one with the smallest decisive eigenvalue magnitude if any
    /// is stable, otherwise the one with the smallest magnitude.
    pub gait: Result<FixedPoint, FixedPointError>,
    /// How many periodic gaits the search found.
    pub n_gaits: usize,
}

impl Cell {
    pub fn stable(&self) -> bool {
        self.gait.as_ref().is_ok_and(|g| g.stability.stable)
    }
}

/// Evaluates `f(z, ydot)` on every cell of the grid in parallel, in cell order (row-major in z),
/// so the result does not depend on the number of threads; `tick` is called per finished cell.
pub fn grid_map<T: Send>(
    grid: &Grid,
    f: &(dyn Fn(f64, f64) -> T + Sync),
    tick: &(dyn Fn() + Sync),
    runner: &impl Parallel,
) -> Result<Vec<T>, ParamError> {
    grid.validate()?;
    Ok(runner.map_units(grid.cells(), |k| {
        let v = f(grid.z(k / grid.nvy), grid.vy(k % grid.nvy));
        tick();
        v
    }))
}

/// Cell `k` of the grid (row-major in z): the preferred gait through its apex state.
pub fn cell(model: &Model, unknowns: Unknowns, grid: &Grid, options: &Options, k: usize) -> Cell {
    let (iz, ivy) = (k / grid.nvy, k % grid.nvy);
    let (z, vy) = (grid.z(iz), grid.vy(ivy));
    let (gait, n_gaits) = preferred_gait(model, Target { z, vy }, unknowns, options);
    Cell { iz, ivy, z, vy, gait, n_gaits }
}

/// Computes the map; `tick` is called once per finished cell (for progress bars).
pub fn stability_map(
    model: &Model,
    unknowns: Unknowns,
    grid: &Grid,
    options: &Options,
    tick: &(dyn Fn() + Sync),
    runner: &impl Parallel,
) -> Result<Vec<Cell>, ParamError> {
    grid.validate()?;
    Ok(runner.map_units(grid.cells(), |k| {
        let c = cell(model, unknowns, grid, options, k);
        tick();
        c
    }))
}

/// Share of the grid's cells that are stable.
pub fn stable_share(cells: &[Cell]) -> f64 {
    if cells.is_empty() {
        return 0.0;
    }
    cells.iter().filter(|c| c.stable()).count() as f64 / cells.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::ModelKind;

    #[test]
    fn map_is_bit_identical_for_any_thread_count() {
        let model = Model::new(ModelKind::MdSlip, 36.0, 0.96).unwrap();
        let grid = Grid::paper(4, 5);
        let run = |threads: usize| {
            let exec = crate::study::Executor { threads: Some(threads), ..Default::default() };
            stability_map(&model, Unknowns::MdSymmetric, &grid, &Options::default(), &|| {}, &exec).unwrap()
        };
        let (a, b) = (run(1), run(2));
        assert_eq!(a.len(), 20);
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x, y);
        }
    }

    #[test]
    fn empty_or_low_grids_are_rejected() {
        assert!(Grid::paper(0, 10).validate().unwrap_err().to_string().contains("no cells"));
        let low = Grid { z_min: 0.9, ..Grid::paper(3, 3) };
        assert!(low.validate().unwrap_err().to_string().contains("z_min = 0.9"));
    }
}

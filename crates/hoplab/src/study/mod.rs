//! Experiments as typed configs that every front end fills (CLI flags, scenario files, Python
//! keyword arguments): each validates with errors that name the field, and runs on an
//! [`executor::Executor`] to a typed report.
//!
//! - [`executor`]: the one runner of batches of independent units (chunks, stores, shards,
//!   resume, threads, progress, cancellation);
//! - [`kinds`]: the kind table, the one place each experiment's name is spelled;
//! - [`plan`]: a study's bound on its work and memory, checked before it runs;
//! - [`grid`]: grids and ranges (`GridSize`, `AxisSpec`), validated once for every study;
//! - [`columns`]: rows as typed columns (CSV, Parquet, NumPy);
//! - [`sweep`]: what paper 2's Sect. 5 sweeps share; [`rough_sweep`] (Tables 4-6) and
//!   [`deadbeat`] (Table 7);
//! - [`robustness`]: viability, basins, the mean first-passage time.

pub mod columns;
pub mod deadbeat;
pub mod executor;
pub mod gaits;
pub mod grid;
pub mod kinds;
pub mod plan;
pub mod robustness;
pub mod rough_sweep;
pub mod sweep;

pub use executor::{ChunkStore, DirStore, Executor, MemoryStore, Outcome, Shard, StudyError};

/// The contract every experiment (every kind of `study::kinds`) fulfils. Its first step is the
/// plan: validate the config, name its units of work and bound the work and memory it will
/// take, refusing what passes the documented limits (`plan`) with the field to change. Every
/// front end (CLI, scenario files, Python) plans before it computes, so no kind can forget a
/// check. (Compute and finish join this trait as the kinds move onto the executor: issue 33.)
pub trait Study {
    /// A parameter's error, or a scenario's (which names the table of a `[[drop]]` or
    /// `[[hopper]]` it is about).
    type Error: std::error::Error;
    fn plan(&self) -> Result<plan::Plan, Self::Error>;
}

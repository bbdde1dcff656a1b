//! Experiments as typed configs that every front end fills (CLI flags, scenario files, Python
//! keyword arguments): each validates with errors that name the field, and runs on an
//! [`executor::Executor`] to a typed report.
//!
//! - [`executor`]: the one runner of batches of independent units (chunks, stores, shards,
//!   resume, threads, progress, cancellation);
//! - [`columns`]: rows as typed columns (CSV, Parquet, NumPy);
//! - [`sweep`]: what paper 2's Sect. 5 sweeps share; [`rough_sweep`] (Tables 4-6) and
//!   [`deadbeat`] (Table 7);
//! - [`robustness`]: viability, basins, the mean first-passage time.

pub mod columns;
pub mod deadbeat;
pub mod executor;
pub mod gaits;
pub mod robustness;
pub mod rough_sweep;
pub mod sweep;

pub use executor::{ChunkStore, DirStore, Executor, MemoryStore, Outcome, Shard, StudyError};

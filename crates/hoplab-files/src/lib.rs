//! The front ends' writer of the library's figures and tables (`hoplab::report::output::Output`):
//! the CLI and the Python package write through this one crate, so `hoplab run FILE --out A` and
//! Python `hoplab.run(FILE, out=B)` write the same bytes.

pub mod plot;
pub mod table;

pub use table::{Files, TableFiles};

//! Where the report layer's files go: figures and tables are described here and handed to an
//! [`Output`], which the front end implements (the CLI draws PNG and SVG with plotters and writes
//! Parquet beside the CSV); text files are written directly.

use super::figure::{Heatmap, Panel};
use crate::study::columns::Table;
use std::path::{Path, PathBuf};

/// The front end's writer of figures and tables.
pub trait Output: Sync {
    /// Line panels in `columns` columns as `dir/stem.png` and `.svg`; returns the files.
    fn figure(
        &self,
        dir: &Path,
        stem: &str,
        panels: &[Panel],
        columns: usize,
        size: (u32, u32),
    ) -> anyhow::Result<Vec<PathBuf>>;
    /// A heatmap as `dir/stem.png` and `.svg`; returns the files.
    fn heatmap(&self, dir: &Path, stem: &str, h: &Heatmap, size: (u32, u32)) -> anyhow::Result<Vec<PathBuf>>;
    /// A table as `stem.csv` (and `stem.parquet` where the front end writes Parquet); returns the
    /// files.
    fn table(&self, stem: &Path, t: &Table) -> anyhow::Result<Vec<PathBuf>>;
    /// A table as Parquet alone (where the front end writes Parquet).
    fn parquet(&self, path: &Path, t: &Table) -> anyhow::Result<()>;
}

/// A table as CSV alone.
pub fn csv(path: &Path, t: &Table) -> anyhow::Result<()> {
    crate::study::executor::write_atomic(path, &t.to_csv())?;
    Ok(())
}

/// Writes a text file through a temporary name and a rename.
pub fn text(path: &Path, text: &str) -> anyhow::Result<PathBuf> {
    crate::study::executor::write_atomic(path, text.as_bytes())?;
    Ok(path.to_path_buf())
}

/// Writes rows as CSV with a header (through a temporary name and a rename).
pub fn rows_csv<T: serde::Serialize>(path: &Path, rows: &[T]) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)?;
    }
    let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))?;
    crate::study::executor::write_atomic(path, &bytes)?;
    Ok(())
}

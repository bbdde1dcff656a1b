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

#[cfg(test)]
pub(crate) mod testing {
    use super::Output;
    use crate::report::figure::{Heatmap, Panel};
    use crate::study::columns::Table;
    use anyhow::Result;
    use std::path::{Path, PathBuf};

    /// A front end that draws nothing: it records what it was asked to write, and writes the
    /// tables' CSV (the bytes every front end writes).
    pub(crate) struct Recorder(pub std::sync::Mutex<Vec<String>>);

    impl Output for Recorder {
        fn figure(&self, dir: &Path, stem: &str, _: &[Panel], _: usize, _: (u32, u32)) -> Result<Vec<PathBuf>> {
            self.0.lock().unwrap().push(format!("figure {stem}"));
            Ok(vec![dir.join(format!("{stem}.png")), dir.join(format!("{stem}.svg"))])
        }
        fn heatmap(&self, dir: &Path, stem: &str, _: &Heatmap, _: (u32, u32)) -> Result<Vec<PathBuf>> {
            self.0.lock().unwrap().push(format!("heatmap {stem}"));
            Ok(vec![dir.join(format!("{stem}.png"))])
        }
        fn table(&self, stem: &Path, t: &Table) -> Result<Vec<PathBuf>> {
            self.0.lock().unwrap().push(format!("table {}", stem.display()));
            super::csv(&stem.with_extension("csv"), t)?;
            Ok(vec![stem.with_extension("csv")])
        }
        fn parquet(&self, _: &Path, _: &Table) -> Result<()> {
            Ok(())
        }
    }
}

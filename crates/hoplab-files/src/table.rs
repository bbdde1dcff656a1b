//! Column tables written as CSV and Parquet from one description (pandas, polars, Julia and
//! MATLAB read both). Files are written under a temporary name and renamed, so a partial file is
//! never mistaken for a finished one.

use anyhow::{Context, Result};
use arrow_array::{ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt64Array};
use arrow_schema::{DataType, Field, Schema};
use std::path::Path;
use std::sync::Arc;

pub use hoplab::study::columns::{Column, Table};

/// Writes a library table as files.
pub trait TableFiles {
    fn write_csv(&self, path: &Path) -> Result<()>;
    fn write_parquet(&self, path: &Path) -> Result<()>;
}

fn rename(tmp: &Path, path: &Path) -> Result<()> {
    std::fs::rename(tmp, path).with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
}

impl TableFiles for Table {
    fn write_csv(&self, path: &Path) -> Result<()> {
        Ok(hoplab::study::executor::write_atomic(path, &self.to_csv())?)
    }

    fn write_parquet(&self, path: &Path) -> Result<()> {
        let fields: Vec<Field> = self
            .columns
            .iter()
            .map(|(n, c)| {
                let t = match c {
                    Column::F64(_) => DataType::Float64,
                    Column::U64(_) => DataType::UInt64,
                    Column::Bool(_) | Column::OptBool(_) => DataType::Boolean,
                    Column::Str(_) => DataType::Utf8,
                };
                Field::new(*n, t, true)
            })
            .collect();
        let arrays: Vec<ArrayRef> = self
            .columns
            .iter()
            .map(|(_, c)| -> ArrayRef {
                match c {
                    Column::F64(v) => Arc::new(Float64Array::from_iter(v.iter().map(|x| (!x.is_nan()).then_some(*x)))),
                    Column::U64(v) => Arc::new(UInt64Array::from(v.clone())),
                    Column::Bool(v) => Arc::new(BooleanArray::from(v.clone())),
                    Column::OptBool(v) => Arc::new(BooleanArray::from(v.clone())),
                    Column::Str(v) => Arc::new(StringArray::from(v.clone())),
                }
            })
            .collect();
        let batch = RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays)?;
        let tmp = path.with_extension("parquet.part");
        {
            let file = std::fs::File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
            let mut w = parquet::arrow::ArrowWriter::try_new(file, batch.schema(), None)?;
            w.write(&batch)?;
            w.close()?;
        }
        rename(&tmp, path)
    }
}

/// The CLI's writer of the library's figures and tables: plotters for PNG and SVG, CSV and
/// Parquet for tables.
pub struct Files;

impl hoplab::report::output::Output for Files {
    fn figure(
        &self,
        dir: &Path,
        stem: &str,
        panels: &[crate::plot::Panel],
        columns: usize,
        size: (u32, u32),
    ) -> Result<Vec<std::path::PathBuf>> {
        crate::plot::save(dir, stem, panels, columns, size)
    }
    fn heatmap(
        &self,
        dir: &Path,
        stem: &str,
        h: &crate::plot::Heatmap,
        size: (u32, u32),
    ) -> Result<Vec<std::path::PathBuf>> {
        crate::plot::save_heatmap(dir, stem, h, size)
    }
    fn parquet(&self, path: &Path, t: &Table) -> Result<()> {
        t.write_parquet(path)
    }
    fn table(&self, stem: &Path, t: &Table) -> Result<Vec<std::path::PathBuf>> {
        let (csv, parquet) = (stem.with_extension("csv"), stem.with_extension("parquet"));
        t.write_csv(&csv)?;
        t.write_parquet(&parquet)?;
        Ok(vec![csv, parquet])
    }
}

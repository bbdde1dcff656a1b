//! Column tables written as CSV and Parquet from one description (pandas, polars, Julia and
//! MATLAB read both). Files are written under a temporary name and renamed, so a partial file is
//! never mistaken for a finished one.

use anyhow::{Context, Result};
use arrow_array::{ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt64Array};
use arrow_schema::{DataType, Field, Schema};
use std::path::Path;
use std::sync::Arc;

pub enum Column {
    F64(Vec<f64>),
    U64(Vec<u64>),
    Bool(Vec<bool>),
    /// Booleans with missing values (CSV: "true", "false" or empty; Parquet: nullable boolean).
    OptBool(Vec<Option<bool>>),
    Str(Vec<Option<String>>),
}

impl Column {
    fn len(&self) -> usize {
        match self {
            Column::F64(v) => v.len(),
            Column::U64(v) => v.len(),
            Column::Bool(v) => v.len(),
            Column::OptBool(v) => v.len(),
            Column::Str(v) => v.len(),
        }
    }
    fn cell(&self, i: usize) -> String {
        match self {
            Column::F64(v) if v[i].is_nan() => String::new(),
            Column::F64(v) => format!("{}", v[i]),
            Column::U64(v) => v[i].to_string(),
            Column::Bool(v) => v[i].to_string(),
            Column::OptBool(v) => v[i].map(|b| b.to_string()).unwrap_or_default(),
            Column::Str(v) => v[i].clone().unwrap_or_default(),
        }
    }
}

#[derive(Default)]
pub struct Table {
    pub columns: Vec<(&'static str, Column)>,
}

impl Table {
    pub fn push(&mut self, name: &'static str, col: Column) {
        self.columns.push((name, col));
    }
    fn rows(&self) -> usize {
        self.columns.first().map(|c| c.1.len()).unwrap_or(0)
    }

    fn rename(tmp: &Path, path: &Path) -> Result<()> {
        std::fs::rename(tmp, path).with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
    }

    pub fn write_csv(&self, path: &Path) -> Result<()> {
        let tmp = path.with_extension("csv.part");
        {
            let mut w = csv::Writer::from_path(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
            w.write_record(self.columns.iter().map(|c| c.0))?;
            for i in 0..self.rows() {
                w.write_record(self.columns.iter().map(|c| c.1.cell(i)))?;
            }
            w.flush()?;
        }
        Self::rename(&tmp, path)
    }

    pub fn write_parquet(&self, path: &Path) -> Result<()> {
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
        Self::rename(&tmp, path)
    }
}

//! Rows as columns: a study's rows become one typed column per field, which the CLI writes as
//! CSV and Parquet and Python hands over as NumPy arrays (no text in between).

/// One column of a table.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    /// Numbers; NaN stands for a missing value (an empty CSV cell, a Parquet null).
    F64(Vec<f64>),
    U64(Vec<u64>),
    Bool(Vec<bool>),
    /// Booleans with missing values (CSV: "true", "false" or empty; Parquet: nullable boolean).
    OptBool(Vec<Option<bool>>),
    Str(Vec<Option<String>>),
}

impl Column {
    pub fn len(&self) -> usize {
        match self {
            Column::F64(v) => v.len(),
            Column::U64(v) => v.len(),
            Column::Bool(v) => v.len(),
            Column::OptBool(v) => v.len(),
            Column::Str(v) => v.len(),
        }
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Cell `i` as CSV text.
    pub fn cell(&self, i: usize) -> String {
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

/// Named columns of equal length.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    pub columns: Vec<(&'static str, Column)>,
}

impl Table {
    pub fn push(&mut self, name: &'static str, col: Column) {
        self.columns.push((name, col));
    }
    pub fn rows(&self) -> usize {
        self.columns.first().map(|c| c.1.len()).unwrap_or(0)
    }
    /// The table as CSV with a header row.
    pub fn to_csv(&self) -> Vec<u8> {
        let mut w = csv::Writer::from_writer(Vec::new());
        // Writing records into memory cannot fail.
        let _ = w.write_record(self.columns.iter().map(|c| c.0));
        for i in 0..self.rows() {
            let _ = w.write_record(self.columns.iter().map(|c| c.1.cell(i)));
        }
        w.into_inner().unwrap_or_default()
    }
}

/// Builds a [`Table`] from rows, one closure per column.
pub struct Columns<'r, R> {
    rows: &'r [R],
    table: Table,
}

impl<'r, R> Columns<'r, R> {
    pub fn of(rows: &'r [R]) -> Self {
        Self { rows, table: Table::default() }
    }
    pub fn f64(mut self, name: &'static str, g: impl Fn(&R) -> Option<f64>) -> Self {
        self.table.push(name, Column::F64(self.rows.iter().map(|r| g(r).unwrap_or(f64::NAN)).collect()));
        self
    }
    pub fn u64(mut self, name: &'static str, g: impl Fn(&R) -> usize) -> Self {
        self.table.push(name, Column::U64(self.rows.iter().map(|r| g(r) as u64).collect()));
        self
    }
    pub fn bool(mut self, name: &'static str, g: impl Fn(&R) -> bool) -> Self {
        self.table.push(name, Column::Bool(self.rows.iter().map(g).collect()));
        self
    }
    pub fn opt_bool(mut self, name: &'static str, g: impl Fn(&R) -> Option<bool>) -> Self {
        self.table.push(name, Column::OptBool(self.rows.iter().map(g).collect()));
        self
    }
    pub fn str(mut self, name: &'static str, g: impl Fn(&R) -> Option<String>) -> Self {
        self.table.push(name, Column::Str(self.rows.iter().map(g).collect()));
        self
    }
    pub fn table(self) -> Table {
        self.table
    }
}

//! A column-oriented table builder: rows are pushed as (column, value) pairs, columns appear
//! in first-seen order, and missing cells are null. Converted to an Arrow record batch for
//! Parquet.

use arrow::array::{
    ArrayRef, BooleanBuilder, Float64Builder, StringBuilder, UInt32Builder, UInt64Builder,
};
use arrow::datatypes::{DataType, Field, Schema as ArrowSchema};
use arrow::record_batch::RecordBatch;
use std::collections::HashMap;
use std::sync::Arc;

/// A typed output value.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// Float64 column.
    F64(f64),
    /// UInt32 column.
    U32(u32),
    /// UInt64 column.
    U64(u64),
    /// Boolean column.
    Bool(bool),
    /// Utf8 column.
    Str(String),
}

impl Value {
    fn data_type(&self) -> DataType {
        match self {
            Value::F64(_) => DataType::Float64,
            Value::U32(_) => DataType::UInt32,
            Value::U64(_) => DataType::UInt64,
            Value::Bool(_) => DataType::Boolean,
            Value::Str(_) => DataType::Utf8,
        }
    }

    /// The value as f64 for numeric comparisons.
    pub fn as_f64(&self) -> Option<f64> {
        match *self {
            Value::F64(v) => Some(v),
            Value::U32(v) => Some(f64::from(v)),
            Value::U64(v) => Some(v as f64),
            Value::Bool(b) => Some(if b { 1.0 } else { 0.0 }),
            Value::Str(_) => None,
        }
    }
}

/// One output row.
pub type Row = Vec<(String, Value)>;

/// The type of a column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColumnType {
    /// Float64.
    F64,
    /// UInt32.
    U32,
    /// UInt64.
    U64,
    /// Boolean.
    Bool,
    /// Utf8.
    Str,
}

impl ColumnType {
    fn data_type(self) -> DataType {
        match self {
            ColumnType::F64 => DataType::Float64,
            ColumnType::U32 => DataType::UInt32,
            ColumnType::U64 => DataType::UInt64,
            ColumnType::Bool => DataType::Boolean,
            ColumnType::Str => DataType::Utf8,
        }
    }
}

/// Column names and types, in order.
pub type Schema = Vec<(String, ColumnType)>;

/// Rows collected column-wise.
#[derive(Default, Debug, Clone)]
pub struct Table {
    names: Vec<String>,
    types: Vec<DataType>,
    index: HashMap<String, usize>,
    columns: Vec<Vec<Option<Value>>>,
    rows: usize,
    /// Columns are fixed by a schema: a cell of an unknown column is dropped (and logged).
    fixed: bool,
}

impl Table {
    /// An empty table with fixed columns: every part of a dataset then has the same schema,
    /// whatever its rows hold. Cells of columns a row does not give are null.
    pub fn with_schema(schema: &Schema) -> Self {
        let mut t = Table::default();
        for (name, ty) in schema {
            t.index.insert(name.clone(), t.names.len());
            t.names.push(name.clone());
            t.types.push(ty.data_type());
            t.columns.push(Vec::new());
        }
        t.fixed = true;
        t
    }

    /// Append `rows` rows given column by column, each column's cells of the Arrow type
    /// `data_type` (columns not given are null in these rows). A column of another type than
    /// the table's is stored as null, like a mismatched cell in [`Table::push`].
    pub fn append_columns(
        &mut self,
        rows: usize,
        columns: Vec<(&str, DataType, Vec<Option<Value>>)>,
    ) {
        for (name, data_type, cells) in columns {
            let i = match self.index.get(name) {
                Some(&i) => i,
                None if self.fixed => continue,
                None => {
                    let i = self.names.len();
                    self.index.insert(name.to_string(), i);
                    self.names.push(name.to_string());
                    self.types.push(data_type.clone());
                    self.columns.push(Vec::new());
                    i
                }
            };
            let col = &mut self.columns[i];
            col.resize(self.rows, None);
            if data_type == self.types[i] {
                col.extend(cells);
            }
        }
        self.rows += rows;
        for col in &mut self.columns {
            col.resize(self.rows, None);
        }
    }

    /// Append a row; a column's type is set by its first value (a later value of another
    /// type is stored as null, which never happens for stride's own columns).
    pub fn push(&mut self, row: Row) {
        for (name, value) in row {
            let i = match self.index.get(&name) {
                Some(&i) => i,
                None if self.fixed => {
                    tracing::error!(column = %name, "cell of a column outside the table's schema dropped");
                    continue;
                }
                None => {
                    let i = self.names.len();
                    self.index.insert(name.clone(), i);
                    self.names.push(name);
                    self.types.push(value.data_type());
                    self.columns.push(vec![None; self.rows]);
                    i
                }
            };
            let col = &mut self.columns[i];
            col.resize(self.rows, None);
            let ok = value.data_type() == self.types[i];
            col.push(ok.then_some(value));
        }
        self.rows += 1;
        for col in &mut self.columns {
            col.resize(self.rows, None);
        }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.rows
    }

    /// True when there are no rows.
    pub fn is_empty(&self) -> bool {
        self.rows == 0
    }

    /// Row `r` as (column, value) pairs, nulls left out.
    pub fn row(&self, r: usize) -> Row {
        self.names
            .iter()
            .zip(&self.columns)
            .filter_map(|(n, c)| c[r].clone().map(|v| (n.clone(), v)))
            .collect()
    }

    /// Column names in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// A column's cells, if it exists.
    pub fn column(&self, name: &str) -> Option<&[Option<Value>]> {
        self.index.get(name).map(|&i| self.columns[i].as_slice())
    }

    /// Convert to an Arrow record batch (all columns nullable).
    pub fn to_batch(&self) -> RecordBatch {
        let fields: Vec<Field> = self
            .names
            .iter()
            .zip(&self.types)
            .map(|(n, t)| Field::new(n, t.clone(), true))
            .collect();
        let arrays: Vec<ArrayRef> = self
            .columns
            .iter()
            .zip(&self.types)
            .map(|(c, t)| build_array(c, t))
            .collect();
        let schema = Arc::new(ArrowSchema::new(fields));
        if arrays.is_empty() {
            return RecordBatch::new_empty(schema);
        }
        RecordBatch::try_new(schema, arrays).expect("columns have equal length and matching types")
    }
}

fn build_array(cells: &[Option<Value>], t: &DataType) -> ArrayRef {
    macro_rules! fill {
        ($builder:expr, $variant:ident) => {{
            let mut b = $builder;
            for c in cells {
                match c {
                    Some(Value::$variant(v)) => b.append_value(v.clone()),
                    _ => b.append_null(),
                }
            }
            Arc::new(b.finish()) as ArrayRef
        }};
    }
    match t {
        DataType::Float64 => fill!(Float64Builder::with_capacity(cells.len()), F64),
        DataType::UInt32 => fill!(UInt32Builder::with_capacity(cells.len()), U32),
        DataType::UInt64 => fill!(UInt64Builder::with_capacity(cells.len()), U64),
        DataType::Boolean => fill!(BooleanBuilder::with_capacity(cells.len()), Bool),
        _ => fill!(
            StringBuilder::with_capacity(cells.len(), cells.len() * 8),
            Str
        ),
    }
}

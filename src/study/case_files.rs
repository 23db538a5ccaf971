//! Case tables from Parquet (`cases: { parquet: FILE }`), and what a case table written by a
//! calibration holds besides its chosen inputs (docs/study-format.md "Chaining"): so that a
//! calibration's `calibration.parquet`, as it is or converted to CSV, is the `cases:` of the
//! next study; and so is the `crossings.parquet` of `stride gait`.

use super::spec::CellSpec;

/// The columns every `calibration.parquet` has besides its inputs and metrics: a case table
/// with all of them is a calibration's output.
const CALIBRATION_COLUMNS: &[&str] = &[
    "run_id",
    "matched",
    "distance",
    "candidates",
    "valid_candidates",
];

/// The names that label the rows: `label`, or the `case_label` a calibration writes.
pub(super) const LABELS: &[&str] = &["label", "case_label"];

/// A Parquet case table: its column names and, per row, one cell per column (a number, or
/// text; a null is empty text, a boolean `true`/`false` as a CSV writer prints it).
pub(super) struct Sheet {
    /// Column names in file order.
    pub header: Vec<String>,
    /// Cells, row by row.
    pub rows: Vec<Vec<CellSpec>>,
}

/// Read a Parquet case table; the error names the column whose type no case value has.
pub(super) fn read_parquet(bytes: Vec<u8>) -> Result<Sheet, String> {
    use arrow::array::{Array, AsArray};
    use arrow::datatypes::{DataType, Float32Type, Float64Type, Int32Type, Int64Type};
    use arrow::datatypes::{UInt32Type, UInt64Type};
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    let builder = ParquetRecordBatchReaderBuilder::try_new(bytes::Bytes::from(bytes))
        .map_err(|e| format!("not a readable Parquet file: {e}"))?;
    let header: Vec<String> = builder
        .schema()
        .fields()
        .iter()
        .map(|f| f.name().clone())
        .collect();
    let reader = builder
        .build()
        .map_err(|e| format!("not a readable Parquet file: {e}"))?;
    let mut rows: Vec<Vec<CellSpec>> = Vec::new();
    for batch in reader {
        let batch = batch.map_err(|e| format!("not a readable Parquet file: {e}"))?;
        let first = rows.len();
        rows.resize_with(first + batch.num_rows(), || {
            Vec::with_capacity(header.len())
        });
        for (name, col) in header.iter().zip(batch.columns()) {
            let num = |f: &dyn Fn(usize) -> f64| -> Vec<CellSpec> {
                (0..col.len()).map(|r| CellSpec::Num(f(r))).collect()
            };
            let mut cells = match col.data_type() {
                DataType::Float64 => num(&|r| col.as_primitive::<Float64Type>().value(r)),
                DataType::Float32 => {
                    num(&|r| f64::from(col.as_primitive::<Float32Type>().value(r)))
                }
                DataType::UInt32 => num(&|r| f64::from(col.as_primitive::<UInt32Type>().value(r))),
                DataType::Int32 => num(&|r| f64::from(col.as_primitive::<Int32Type>().value(r))),
                DataType::UInt64 => num(&|r| col.as_primitive::<UInt64Type>().value(r) as f64),
                DataType::Int64 => num(&|r| col.as_primitive::<Int64Type>().value(r) as f64),
                DataType::Utf8 => {
                    let c = col.as_string::<i32>();
                    (0..c.len())
                        .map(|r| CellSpec::Str(c.value(r).to_string()))
                        .collect()
                }
                DataType::LargeUtf8 => {
                    let c = col.as_string::<i64>();
                    (0..c.len())
                        .map(|r| CellSpec::Str(c.value(r).to_string()))
                        .collect()
                }
                DataType::Boolean => {
                    let c = col.as_boolean();
                    (0..c.len())
                        .map(|r| CellSpec::Str(c.value(r).to_string()))
                        .collect()
                }
                other => {
                    return Err(format!(
                        "column `{name}` holds {other} values: a case column holds numbers, text or booleans"
                    ));
                }
            };
            for (r, cell) in cells.iter_mut().enumerate() {
                if col.is_null(r) {
                    *cell = CellSpec::Str(String::new());
                }
            }
            for (row, cell) in rows[first..].iter_mut().zip(cells) {
                row.push(cell);
            }
        }
    }
    Ok(Sheet { header, rows })
}

/// Whether a case table with these columns is a calibration's output.
pub(super) fn is_calibration(columns: &[&str]) -> bool {
    CALIBRATION_COLUMNS.iter().all(|c| columns.contains(c))
}

/// The columns every `crossings.parquet` of `stride gait` has (docs/records.md): a case table
/// with all of them is that command's output.
const CROSSINGS_COLUMNS: &[&str] = &["record", "crossing", "status", "exp_fs_hz"];

/// For a table stride wrote (a calibration's output or the crossings of `stride gait`), which
/// columns the next study reads: all but the bookkeeping. `None` for any other table.
/// A crossings table's bookkeeping is the walking `scenario` and the crossing's `status` and
/// `error`, which would clash with the runs' own columns.
pub(super) fn stride_output_read(columns: &[&str]) -> Option<Vec<bool>> {
    if is_calibration(columns) {
        Some(columns.iter().map(|n| !bookkeeping(n, columns)).collect())
    } else if CROSSINGS_COLUMNS.iter().all(|c| columns.contains(c)) {
        let skip = |n: &str| matches!(n, "scenario" | "status" | "error");
        Some(columns.iter().map(|n| !skip(n)).collect())
    } else {
        None
    }
}

/// In `stride gait`'s crossings (`columns`, `rows`), the first crossing that failed and why:
/// it has no figures to read. `None` when every crossing is `ok` or the table is another.
pub(super) fn failed_crossing(columns: &[&str], rows: &[Vec<CellSpec>]) -> Option<(usize, String)> {
    if !CROSSINGS_COLUMNS.iter().all(|c| columns.contains(c)) {
        return None;
    }
    let at = |name: &str| columns.iter().position(|c| *c == name);
    let (status, error, record) = (at("status")?, at("error"), at("record")?);
    let text = |cell: &CellSpec| match cell {
        CellSpec::Str(s) => s.clone(),
        CellSpec::Num(x) => x.to_string(),
    };
    rows.iter().enumerate().find_map(|(i, row)| {
        (text(&row[status]) != "ok").then(|| {
            let why = error.map_or(String::new(), |e| format!(" ({})", text(&row[e])));
            (
                i,
                format!(
                    "crossing {} has no figures: `stride gait` failed on it{why}",
                    text(&row[record])
                ),
            )
        })
    })
}

/// In a calibration's output, the columns of its bookkeeping: the scenario and case it
/// calibrated, the `CALIBRATION_COLUMNS`, each target `target_<m>` and its achieved `<m>`.
/// The next study does not read them (they would clash with its own `runs` columns).
pub(super) fn bookkeeping(name: &str, columns: &[&str]) -> bool {
    matches!(name, "scenario" | "case")
        || CALIBRATION_COLUMNS.contains(&name)
        || name.starts_with("target_")
        || columns.contains(&format!("target_{name}").as_str())
}

//! Rows of stride's parts picked by run id, as Arrow batches read back exactly as written: a
//! `keep: best` calibration copies its chosen candidates out of the candidate parts this way,
//! so each kept row is the bits `keep: all` writes.

use super::{Checksum, Provenance, properties, write_file};
use arrow::array::{Array, AsArray, BooleanArray};
use arrow::compute::{concat_batches, filter_record_batch};
use arrow::datatypes::SchemaRef;
use arrow::record_batch::RecordBatch;
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use std::collections::HashSet;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};

/// The rows of `batch` whose `run_id` is in `ids`, in order.
pub fn rows_with_ids(batch: &RecordBatch, ids: &HashSet<&str>) -> io::Result<RecordBatch> {
    let column = batch
        .column_by_name("run_id")
        .ok_or_else(|| io::Error::other("a part without a run_id column"))?;
    let column = column
        .as_string_opt::<i32>()
        .ok_or_else(|| io::Error::other("a run_id column that is not text"))?;
    let keep: BooleanArray = (0..column.len())
        .map(|r| Some(column.is_valid(r) && ids.contains(column.value(r))))
        .collect();
    filter_record_batch(batch, &keep).map_err(io::Error::other)
}

/// The batches of the Parquet file `path`, each cut to the rows whose `run_id` is in `ids`.
fn matching(path: &Path, ids: &HashSet<&str>) -> io::Result<Vec<RecordBatch>> {
    let reader = ParquetRecordBatchReaderBuilder::try_new(fs::File::open(path)?)
        .and_then(|b| b.build())
        .map_err(|e| io::Error::other(format!("{}: {e}", path.display())))?;
    reader
        .map(|batch| rows_with_ids(&batch.map_err(io::Error::other)?, ids))
        .filter(|b| b.as_ref().map_or(true, |b| b.num_rows() > 0))
        .collect()
}

/// The rows of the Parquet file `path` whose `run_id` is in `ids`, in file order, as one
/// batch of `schema` (the writer's: a part read back carries the same columns and types).
pub fn read_rows_with_ids(
    path: &Path,
    ids: &HashSet<&str>,
    schema: &SchemaRef,
) -> io::Result<RecordBatch> {
    concat(schema, matching(path, ids)?)
}

/// `batches` (each with the columns of `schema`) as one batch of `schema`.
pub fn concat(schema: &SchemaRef, batches: Vec<RecordBatch>) -> io::Result<RecordBatch> {
    let batches: Vec<RecordBatch> = batches
        .into_iter()
        .map(|b| RecordBatch::try_new(schema.clone(), b.columns().to_vec()))
        .collect::<Result<_, _>>()
        .map_err(io::Error::other)?;
    concat_batches(schema, &batches).map_err(io::Error::other)
}

/// Copy the rows of `parts` whose `run_id` is in `ids` to the Parquet file `out`, batch by
/// batch in part order (memory stays bounded by a batch: for `series/` parts), durably like
/// every part; None, and no file, if no row matched.
pub fn copy_rows_with_ids(
    parts: &[PathBuf],
    ids: &HashSet<&str>,
    out: &Path,
    prov: &Provenance,
) -> io::Result<Option<Checksum>> {
    let mut wrote = false;
    let checksum = write_file(out, |w| {
        let mut batches = parts.iter().map(|p| matching(p, ids));
        let mut first = None;
        for b in &mut batches {
            let b = b?;
            if !b.is_empty() {
                first = Some(b);
                break;
            }
        }
        let Some(first) = first else { return Ok(()) };
        wrote = true;
        let props = properties(prov, &[]);
        let mut writer =
            ArrowWriter::try_new(w, first[0].schema(), Some(props)).map_err(io::Error::other)?;
        for b in std::iter::once(Ok(first)).chain(batches) {
            for batch in b? {
                writer.write(&batch).map_err(io::Error::other)?;
            }
        }
        writer.close().map(|_| ()).map_err(io::Error::other)
    })?;
    if wrote {
        return Ok(Some(checksum));
    }
    fs::remove_file(out)?;
    Ok(None)
}

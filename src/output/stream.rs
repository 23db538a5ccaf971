//! Time series streamed to disk in bounded memory. A run hands its samples to a
//! [`SeriesWriter`], which keeps every Nth of them and spills them in wide form (one column a
//! channel) to a temporary file of its own, a batch of [`SPILL_SAMPLES`] at a time; when the
//! runs of a chunk are done, [`write_series_part`] turns their spills, in run order, into the
//! chunk's `series/` part in long form (run_id, channel, t, value: channel by channel, each in
//! time order), [`SERIES_BATCH_ROWS`] rows at a time. Memory stays bounded by these batches
//! whatever the run's length; disk holds the spill (8 bytes a sample and channel) until the
//! part is written.

use super::{Checksum, Provenance, ROW_GROUP_ROWS, properties, write_file};
use arrow::array::{ArrayRef, AsArray, Float64Array, RecordBatch, StringArray};
use arrow::datatypes::{DataType, Field, Float64Type, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::arrow::ProjectionMask;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;
use std::collections::BTreeSet;
use std::fs::{self, File};
use std::io;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Samples a [`SeriesWriter`] holds before it writes them to its spill file.
pub const SPILL_SAMPLES: usize = 16_384;

/// Rows of a batch of the long-form `series/` part (one Parquet row group).
pub const SERIES_BATCH_ROWS: usize = ROW_GROUP_ROWS;

/// Takes one run's samples (every `every`-th kept, the first always) and spills them to a
/// temporary file in bounded batches.
#[derive(Debug)]
pub struct SeriesWriter {
    path: PathBuf,
    run_id: String,
    every: u64,
    /// Samples offered so far (kept or not).
    offered: u64,
    channels: Vec<String>,
    /// The batch being filled: times, then per channel its values.
    t: Vec<f64>,
    columns: Vec<Vec<f64>>,
    /// The spill file and its schema (`t`, then `c0`, `c1`, … one column a channel).
    writer: Option<(ArrowWriter<File>, SchemaRef)>,
    kept: usize,
    first_times: Vec<f64>,
    largest_batch: usize,
    /// The first write error: later samples are dropped and [`SeriesWriter::finish`] returns it.
    error: Option<io::Error>,
}

impl SeriesWriter {
    /// A writer for run `run_id` spilling to `path` (created with the channels), keeping every
    /// `every`-th sample (1: all; 0 counts as 1).
    pub fn new(path: PathBuf, run_id: String, every: u32) -> Self {
        Self {
            path,
            run_id,
            every: u64::from(every.max(1)),
            offered: 0,
            channels: Vec::new(),
            t: Vec::new(),
            columns: Vec::new(),
            writer: None,
            kept: 0,
            first_times: Vec::new(),
            largest_batch: 0,
            error: None,
        }
    }

    /// Declare the channels (once, before the first sample) and create the spill file.
    pub fn begin(&mut self, channels: Vec<String>) {
        let fields: Vec<Field> = std::iter::once("t".to_string())
            .chain((0..channels.len()).map(|c| format!("c{c}")))
            .map(|n| Field::new(n, DataType::Float64, false))
            .collect();
        let spill_props = WriterProperties::builder()
            .set_compression(Compression::UNCOMPRESSED)
            .set_dictionary_enabled(false)
            .set_max_row_group_row_count(Some(SPILL_SAMPLES))
            .build();
        let dir = self.path.parent().unwrap_or(Path::new("."));
        let schema = Arc::new(Schema::new(fields));
        let created = fs::create_dir_all(dir)
            .and_then(|()| File::create(&self.path))
            .and_then(|file| {
                ArrowWriter::try_new(file, schema.clone(), Some(spill_props))
                    .map_err(io::Error::other)
            });
        match created {
            Ok(w) => self.writer = Some((w, schema)),
            Err(e) => self.error = Some(e),
        }
        self.columns = vec![Vec::with_capacity(SPILL_SAMPLES); channels.len()];
        self.t = Vec::with_capacity(SPILL_SAMPLES);
        self.channels = channels;
    }

    /// One sample at `t_s`, one value per channel; kept if it is an `every`-th one.
    pub fn push(&mut self, t_s: f64, values: &[f64]) {
        let keep = self.offered.is_multiple_of(self.every);
        self.offered += 1;
        if !keep || self.error.is_some() {
            return;
        }
        if self.first_times.len() < 2 {
            self.first_times.push(t_s);
        }
        self.kept += 1;
        self.t.push(t_s);
        for (c, v) in self.columns.iter_mut().zip(values) {
            c.push(*v);
        }
        if self.t.len() == SPILL_SAMPLES {
            self.flush();
        }
    }

    /// The most samples held in memory at once so far (at most [`SPILL_SAMPLES`]).
    pub fn largest_batch(&self) -> usize {
        self.largest_batch
    }

    fn flush(&mut self) {
        if self.t.is_empty() {
            return;
        }
        self.largest_batch = self.largest_batch.max(self.t.len());
        let Some((w, schema)) = &mut self.writer else {
            return;
        };
        let arrays: Vec<ArrayRef> = std::iter::once(&mut self.t)
            .chain(&mut self.columns)
            .map(|c| Arc::new(Float64Array::from(std::mem::take(c))) as ArrayRef)
            .collect();
        let written = RecordBatch::try_new(schema.clone(), arrays)
            .map_err(io::Error::other)
            .and_then(|b| w.write(&b).map_err(io::Error::other));
        if let Err(e) = written {
            self.error = Some(e);
        }
        self.t.reserve(SPILL_SAMPLES);
        self.columns
            .iter_mut()
            .for_each(|c| c.reserve(SPILL_SAMPLES));
    }

    /// Write what is held and close the spill: None if no channel was declared.
    pub fn finish(mut self) -> io::Result<Option<SpilledSeries>> {
        self.flush();
        if let Some(e) = self.error.take() {
            self.discard();
            return Err(e);
        }
        let Some((w, _)) = self.writer.take() else {
            return Ok(None);
        };
        if let Err(e) = w.close() {
            self.discard();
            return Err(io::Error::other(e));
        }
        Ok(Some(SpilledSeries {
            path: std::mem::take(&mut self.path),
            run_id: std::mem::take(&mut self.run_id),
            channels: std::mem::take(&mut self.channels),
            samples: self.kept,
            first_times: std::mem::take(&mut self.first_times),
            marks: Vec::new(),
        }))
    }

    /// Drop what was written (the run failed: it has no series).
    pub fn discard(self) {
        drop(self.writer);
        let _ = fs::remove_file(&self.path);
    }
}

/// One run's series on disk, waiting for [`write_series_part`].
#[derive(Debug)]
pub struct SpilledSeries {
    path: PathBuf,
    run_id: String,
    channels: Vec<String>,
    samples: usize,
    first_times: Vec<f64>,
    /// 0/1 channels written after the spilled ones: (name, the samples that are 1).
    marks: Vec<(String, BTreeSet<usize>)>,
}

impl SpilledSeries {
    /// Samples kept.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Times of the first two samples kept (None with fewer than two).
    pub fn first_times(&self) -> Option<(f64, f64)> {
        match self.first_times[..] {
            [t0, t1] => Some((t0, t1)),
            _ => None,
        }
    }

    /// Add a 0/1 channel `name` that is 1 at the kept samples `at` (indices beyond the last
    /// sample are ignored), after the spilled channels.
    pub fn mark(&mut self, name: String, at: BTreeSet<usize>) {
        self.marks.push((name, at));
    }

    /// Its long-form rows, `batch` at a time, to `w`; then remove the spill.
    fn copy_to(
        self,
        w: &mut ArrowWriter<impl io::Write + Send>,
        schema: &SchemaRef,
        batch: usize,
    ) -> io::Result<()> {
        let read = |columns: &[usize]| -> io::Result<_> {
            let b = ParquetRecordBatchReaderBuilder::try_new(File::open(&self.path)?)
                .map_err(io::Error::other)?;
            let mask = ProjectionMask::roots(b.parquet_schema(), columns.iter().copied());
            b.with_projection(mask)
                .with_batch_size(batch)
                .build()
                .map_err(io::Error::other)
        };
        let run_id = self.run_id.as_str();
        let mut emit = |channel: &str, t: &Float64Array, value: ArrayRef| -> io::Result<()> {
            let n = t.len();
            let arrays: Vec<ArrayRef> = vec![
                Arc::new(StringArray::from_iter_values(std::iter::repeat_n(
                    run_id, n,
                ))),
                Arc::new(StringArray::from_iter_values(std::iter::repeat_n(
                    channel, n,
                ))),
                Arc::new(t.clone()),
                value,
            ];
            let b = RecordBatch::try_new(schema.clone(), arrays).map_err(io::Error::other)?;
            w.write(&b).map_err(io::Error::other)
        };
        for (c, name) in self.channels.iter().enumerate() {
            for b in read(&[0, c + 1])? {
                let b = b.map_err(io::Error::other)?;
                emit(
                    name,
                    b.column(0).as_primitive::<Float64Type>(),
                    b.column(1).clone(),
                )?;
            }
        }
        for (name, at) in &self.marks {
            let mut first = 0;
            for b in read(&[0])? {
                let b = b.map_err(io::Error::other)?;
                let t = b.column(0).as_primitive::<Float64Type>();
                let value: Float64Array = (first..first + t.len())
                    .map(|i| if at.contains(&i) { 1.0 } else { 0.0 })
                    .collect::<Vec<f64>>()
                    .into();
                first += t.len();
                emit(name, t, Arc::new(value))?;
            }
        }
        fs::remove_file(&self.path)
    }
}

/// Columns of `series/` parts: pivot on `channel` for a wide table.
fn long_schema() -> SchemaRef {
    let field = |n: &str, t: DataType| Field::new(n, t, true);
    Arc::new(Schema::new(vec![
        field("run_id", DataType::Utf8),
        field("channel", DataType::Utf8),
        field("t", DataType::Float64),
        field("value", DataType::Float64),
    ]))
}

/// Write the `series/` part `path` of one chunk from its runs' spills in run order (nothing
/// if none recorded), durably through [`super::write_file`]; the spills are removed. Returns
/// the part's checksum, if one was written.
pub fn write_series_part(
    path: &Path,
    runs: impl IntoIterator<Item = io::Result<Option<SpilledSeries>>>,
    prov: &Provenance,
) -> io::Result<Option<Checksum>> {
    let runs: Vec<SpilledSeries> = runs
        .into_iter()
        .filter_map(Result::transpose)
        .collect::<io::Result<_>>()?;
    if runs.is_empty() {
        return Ok(None);
    }
    let schema = long_schema();
    write_file(path, |out| {
        let mut w = ArrowWriter::try_new(out, schema.clone(), Some(properties(prov, &[])))
            .map_err(io::Error::other)?;
        for run in runs {
            run.copy_to(&mut w, &schema, SERIES_BATCH_ROWS)?;
        }
        w.close().map_err(io::Error::other)?;
        Ok(())
    })
    .map(Some)
}

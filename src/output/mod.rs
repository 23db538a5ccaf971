//! Outputs: Parquet tables (zstd, provenance in the footer key-value metadata), the manifest,
//! and reading them back for `stride check` and `stride merge`.

pub mod select;
pub mod stream;
pub(crate) mod summary;
pub mod table;

pub use table::{Cells, ColumnType, Columns, Row, Schema, Table, Value};

use arrow::record_batch::RecordBatch;
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use sha2::{Digest, Sha256};
use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// What every output file says about where it came from.
#[derive(Clone, Debug)]
pub struct Provenance {
    /// stride version.
    pub version: String,
    /// Study name.
    pub study: String,
    /// SHA-256 of the study file.
    pub study_hash: String,
    /// Master seed.
    pub seed: u64,
    /// The study file as given (lets `stride merge` find it).
    pub study_file: String,
}

impl Provenance {
    fn key_values(&self) -> Vec<KeyValue> {
        vec![
            KeyValue::new("stride.version".into(), self.version.clone()),
            KeyValue::new("stride.study".into(), self.study.clone()),
            KeyValue::new("stride.study_sha256".into(), self.study_hash.clone()),
            KeyValue::new("stride.seed".into(), self.seed.to_string()),
            KeyValue::new("stride.study_file".into(), self.study_file.clone()),
        ]
    }
}

/// Rows per Parquet row group.
pub const ROW_GROUP_ROWS: usize = 65_536;

/// Size and SHA-256 of a file's bytes: what a chunk record and the manifest list, and what
/// `--resume` and `stride merge` check a kept file against.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Checksum {
    /// Length, bytes.
    pub bytes: u64,
    /// SHA-256 of the content, lowercase hex.
    pub sha256: String,
}

/// A writer that hashes what passes through it, so a file's checksum costs no second read.
pub struct HashingWriter {
    file: io::BufWriter<fs::File>,
    hasher: Sha256,
    bytes: u64,
}

impl Write for HashingWriter {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.file.write(buf)?;
        self.hasher.update(&buf[..n]);
        self.bytes += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.file.flush()
    }
}

/// Write a file durably: `write` fills `path`'s temporary twin, which is flushed to disk
/// (fsync), renamed to `path`, and the folder fsynced, so after a crash or power loss the file
/// under its final name is either absent or complete. Returns the checksum of what was written.
pub fn write_file(
    path: &Path,
    write: impl FnOnce(&mut HashingWriter) -> io::Result<()>,
) -> io::Result<Checksum> {
    let dir = path.parent().unwrap_or(Path::new("."));
    fs::create_dir_all(dir)?;
    let tmp = tmp_name(path);
    let mut w = HashingWriter {
        file: io::BufWriter::new(fs::File::create(&tmp)?),
        hasher: Sha256::new(),
        bytes: 0,
    };
    write(&mut w)?;
    let file = w.file.into_inner().map_err(|e| e.into_error())?;
    file.sync_all()?;
    fs::rename(&tmp, path)?;
    sync_dir(dir)?;
    Ok(Checksum {
        bytes: w.bytes,
        sha256: format!("{:x}", w.hasher.finalize()),
    })
}

/// Flush a folder's entries (new names, renames, removals) to disk; a no-op where folders
/// cannot be opened as files (Windows).
pub fn sync_dir(dir: &Path) -> io::Result<()> {
    if cfg!(unix) {
        fs::File::open(dir)?.sync_all()?;
    }
    Ok(())
}

/// The checksum of a file as it is now on disk (streamed, any size).
pub fn checksum(path: &Path) -> io::Result<Checksum> {
    let mut file = fs::File::open(path)?;
    let mut hasher = Sha256::new();
    let bytes = io::copy(&mut file, &mut hasher)?;
    Ok(Checksum {
        bytes,
        sha256: format!("{:x}", hasher.finalize()),
    })
}

/// Write `table` to `path` as Parquet, with the provenance and `extra` key-value pairs in its
/// footer, durably and atomically ([`write_file`]).
pub fn write_parquet(
    path: &Path,
    table: &Table,
    prov: &Provenance,
    extra: &[(&str, String)],
) -> io::Result<Checksum> {
    write_batch(path, &table.to_batch(), prov, extra)
}

/// Write one record batch (a part's [`Columns`]) to `path` like [`write_parquet`].
pub fn write_batch(
    path: &Path,
    batch: &RecordBatch,
    prov: &Provenance,
    extra: &[(&str, String)],
) -> io::Result<Checksum> {
    let props = properties(prov, extra);
    write_file(path, |out| {
        let mut w =
            ArrowWriter::try_new(out, batch.schema(), Some(props)).map_err(io::Error::other)?;
        w.write(batch).map_err(io::Error::other)?;
        w.close().map_err(io::Error::other)?;
        Ok(())
    })
}

/// How every output part is written: zstd, [`ROW_GROUP_ROWS`] rows a group, the provenance and
/// `extra` in the footer.
fn properties(prov: &Provenance, extra: &[(&str, String)]) -> WriterProperties {
    WriterProperties::builder()
        .set_compression(Compression::ZSTD(ZstdLevel::default()))
        .set_max_row_group_row_count(Some(ROW_GROUP_ROWS))
        .set_key_value_metadata(Some(
            prov.key_values()
                .into_iter()
                .chain(
                    extra
                        .iter()
                        .map(|(k, v)| KeyValue::new(k.to_string(), v.clone())),
                )
                .collect(),
        ))
        .set_created_by(format!("stride {}", prov.version))
        .build()
}

/// The temporary twin of `path`, unique to this process (shards finishing together may both
/// write the summary), ending in `.tmp`.
fn tmp_name(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(format!(".{}.tmp", std::process::id()));
    PathBuf::from(s)
}

/// `manifest.json`: what was run, from which file, and what was written.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Manifest {
    /// stride version.
    pub stride_version: String,
    /// Study name.
    pub study: String,
    /// Study file as given on the command line.
    pub study_file: String,
    /// SHA-256 of the study file.
    pub study_sha256: String,
    /// Master seed.
    pub seed: u64,
    /// Runs in the study.
    pub runs: u64,
    /// Runs whose status is not `ok`.
    pub failed: u64,
    /// Wall time, s.
    pub wall_time_s: f64,
    /// Peak resident memory of the process that wrote the manifest, MB (Linux only).
    pub peak_rss_mb: Option<f64>,
    /// User and system CPU time of that process, s (Linux; None elsewhere): against the wall
    /// time it shows how well the threads were kept busy.
    pub cpu_time_s: Option<f64>,
    /// The solvers' work summed over every run of the dataset (steps by scheme, gait events,
    /// event-location iterations), from the footers of the `runs/` parts.
    pub counters: std::collections::BTreeMap<String, u64>,
    /// Wall time of each stage in the process that wrote the manifest, s (the per-run stages
    /// summed over threads; zero for stages it did not run, e.g. solving in `stride merge`).
    pub stage_seconds: std::collections::BTreeMap<String, f64>,
    /// The dataset's files (every part and the summary), relative to the study's output
    /// folder, with their size and SHA-256.
    pub files: Vec<ManifestFile>,
    /// Each scenario's scheme and step, as `stride validate` prints them.
    pub solvers: Vec<ManifestSolver>,
    /// A calibration's candidates counted apart (a rejected candidate is not a failure).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub calibration: Option<CalibrationCounts>,
}

/// The scheme and step of a scenario's first run (the default rule sets each run's own step
/// from its own values), so a reader knows what solved the dataset without the study file.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct ManifestSolver {
    /// Scenario name.
    pub scenario: String,
    /// `solver.integrator`'s name, e.g. `exact_quadratic`; None when the run has no solver.
    pub scheme: Option<String>,
    /// Time step, s.
    pub dt_s: Option<f64>,
    /// `default rule` (no `solver.dt`) or `solver.dt`.
    pub dt_from: Option<String>,
    /// Expected relative error of peak and RMS, and with SMD bodies of the body peak, against
    /// RK4 at dt/10 (MF/SMD runs).
    pub expected_error: Option<f64>,
    /// Why the run has no scheme (no pedestrians, or its error).
    pub note: Option<String>,
}

/// A calibration's candidates over all its rows, as the manifest and `stride run` give them.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct CalibrationCounts {
    /// Case rows (scenario × case).
    pub rows: u64,
    /// Rows matched.
    pub matched: u64,
    /// Candidate runs, Monte Carlo and optimiser.
    pub candidates: u64,
    /// Candidates that passed the validity rule.
    pub valid: u64,
    /// Candidates rejected: not a valid gait, or refused by their pedestrian model.
    pub rejected: u64,
    /// Candidates that failed for another reason (a run error: exit 1).
    pub run_errors: u64,
    /// Of the candidates, those the optimiser made.
    pub optimiser_runs: u64,
}

/// A file of the dataset as the manifest lists it.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct ManifestFile {
    /// Path relative to the study's output folder, e.g. `runs/part-000000000000.parquet`.
    pub path: String,
    /// Its size and SHA-256.
    #[serde(flatten)]
    pub checksum: Checksum,
}

/// Peak resident set size of this process (VmHWM), MB; None where /proc is not available.
pub fn peak_rss_mb() -> Option<f64> {
    let status = fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// User and system CPU time of this process so far, s, summed over its threads (`utime` and
/// `stime` of /proc/self/stat, in the kernel's fixed 100 ticks a second); None where /proc is
/// not available.
pub fn cpu_time_s() -> Option<f64> {
    let stat = fs::read_to_string("/proc/self/stat").ok()?;
    // The command name, in parentheses, may hold spaces: the fields counted after it.
    let mut fields = stat.rsplit_once(')')?.1.split_whitespace();
    let user: f64 = fields.nth(11)?.parse().ok()?;
    let system: f64 = fields.next()?.parse().ok()?;
    Some((user + system) / 100.0)
}

/// Write `manifest.json` into `dir` (durably and atomically, like the Parquet parts).
pub fn write_manifest(dir: &Path, manifest: &Manifest) -> io::Result<()> {
    let text = serde_json::to_string_pretty(manifest).map_err(io::Error::other)? + "\n";
    write_file(&dir.join("manifest.json"), |w| w.write_all(text.as_bytes())).map(|_| ())
}

/// The part file of a chunk starting at run `first`: names sort in run order.
pub fn part_name(first: u64) -> String {
    format!("part-{first:012}.parquet")
}

/// Complete part files of a dataset folder, as (first run index, path), in run order.
pub fn part_files(dir: &Path) -> io::Result<Vec<(u64, PathBuf)>> {
    numbered_files(dir, ".parquet")
}

/// Files `part-N<suffix>` of a folder (part files, or the chunk records that name theirs), as
/// (N, path), in order of N; none if the folder does not exist.
pub fn numbered_files(dir: &Path, suffix: &str) -> io::Result<Vec<(u64, PathBuf)>> {
    let mut parts = Vec::new();
    let entries = match fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(parts),
        Err(e) => return Err(e),
    };
    for entry in entries {
        let path = entry?.path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if let Some(first) = name
            .strip_prefix("part-")
            .and_then(|r| r.strip_suffix(suffix))
            .and_then(|n| n.parse().ok())
        {
            parts.push((first, path));
        }
    }
    parts.sort();
    Ok(parts)
}

/// Remove leftovers of interrupted writes (`part-N….tmp`, N in `runs`) in a dataset folder;
/// other shards' temporaries are theirs.
pub fn remove_temporaries(dir: &Path, runs: &std::ops::Range<u64>) -> io::Result<()> {
    let Ok(entries) = fs::read_dir(dir) else {
        return Ok(());
    };
    for entry in entries {
        let path = entry?.path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let first = name
            .strip_prefix("part-")
            .and_then(|r| r.get(..12))
            .and_then(|n| n.parse::<u64>().ok());
        if name.ends_with(".tmp") && first.is_some_and(|f| runs.contains(&f)) {
            fs::remove_file(path)?;
        }
    }
    Ok(())
}

/// Footer key-value metadata and row count of a Parquet file.
pub fn footer(path: &Path) -> io::Result<(Vec<(String, String)>, u64)> {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let reader = SerializedFileReader::new(fs::File::open(path)?).map_err(io::Error::other)?;
    let meta = reader.metadata().file_metadata();
    let kv = meta.key_value_metadata().map_or_else(Vec::new, |kv| {
        kv.iter()
            .map(|k| (k.key.clone(), k.value.clone().unwrap_or_default()))
            .collect()
    });
    Ok((kv, meta.num_rows() as u64))
}

/// Read a Parquet file written by stride back into a [`Table`].
pub fn read_parquet(path: &Path) -> io::Result<Table> {
    read_parquet_columns(path, None)
}

/// Read the columns named in `only` (all with `None`) of a Parquet file written by stride
/// into a [`Table`]: the summary of a large study reads only the columns it reduces.
pub fn read_parquet_columns(path: &Path, only: Option<&[&str]>) -> io::Result<Table> {
    use arrow::array::{Array, AsArray};
    use arrow::datatypes::{DataType, Float64Type, UInt32Type, UInt64Type};
    use parquet::arrow::ProjectionMask;
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    let mut builder = ParquetRecordBatchReaderBuilder::try_new(fs::File::open(path)?)
        .map_err(io::Error::other)?;
    if let Some(names) = only {
        // By exact name: a column name may hold a dot (a varying input's key path), which
        // `ProjectionMask::columns` would read as nesting.
        let roots = builder
            .schema()
            .fields()
            .iter()
            .enumerate()
            .filter(|(_, f)| names.contains(&f.name().as_str()))
            .map(|(i, _)| i);
        let mask = ProjectionMask::roots(builder.parquet_schema(), roots);
        builder = builder.with_projection(mask);
    }
    let reader = builder.build().map_err(io::Error::other)?;
    let mut table = Table::default();
    for batch in reader {
        let batch = batch.map_err(io::Error::other)?;
        let schema = batch.schema();
        let mut columns = Vec::new();
        for (f, col) in schema.fields().iter().zip(batch.columns()) {
            let cells = |value: &dyn Fn(usize) -> Value| -> Vec<Option<Value>> {
                (0..col.len())
                    .map(|r| (!col.is_null(r)).then(|| value(r)))
                    .collect()
            };
            let cells = match f.data_type() {
                DataType::Float64 => {
                    let c = col.as_primitive::<Float64Type>();
                    cells(&|r| Value::F64(c.value(r)))
                }
                DataType::UInt32 => {
                    let c = col.as_primitive::<UInt32Type>();
                    cells(&|r| Value::U32(c.value(r)))
                }
                DataType::UInt64 => {
                    let c = col.as_primitive::<UInt64Type>();
                    cells(&|r| Value::U64(c.value(r)))
                }
                DataType::Boolean => {
                    let c = col.as_boolean();
                    cells(&|r| Value::Bool(c.value(r)))
                }
                DataType::Utf8 => {
                    let c = col.as_string::<i32>();
                    cells(&|r| Value::Str(c.value(r).to_string()))
                }
                other => {
                    return Err(io::Error::other(format!(
                        "{}: unexpected column type {other}",
                        path.display()
                    )));
                }
            };
            columns.push((f.name().as_str(), f.data_type().clone(), cells));
        }
        table.append_columns(batch.num_rows(), columns);
    }
    Ok(table)
}

/// Every part of a dataset folder, concatenated in run order.
pub fn read_dataset(dir: &Path) -> io::Result<Table> {
    let mut out = Table::default();
    for (_, path) in part_files(dir)? {
        let t = read_parquet(&path)?;
        for r in 0..t.len() {
            out.push(t.row(r));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A projected read keeps exactly the named columns, dotted names included (a varying
    /// input's key path is a column name, not a nesting).
    #[test]
    fn projected_read_takes_columns_by_exact_name() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.parquet");
        let schema: Schema = vec![
            ("cohorts.w.mass".into(), ColumnType::F64),
            ("cohorts".into(), ColumnType::F64),
            ("status".into(), ColumnType::Str),
        ];
        let mut cols = Columns::with_schema(&schema);
        let mut row = Cells::new(3);
        row.set(0, Value::F64(75.0));
        row.set(1, Value::F64(1.0));
        row.set(2, Value::Str("ok".into()));
        cols.push(row);
        let prov = Provenance {
            version: "test".into(),
            study: "t".into(),
            study_hash: String::new(),
            seed: 0,
            study_file: String::new(),
        };
        write_batch(&path, &cols.to_batch(), &prov, &[]).unwrap();
        let t = read_parquet_columns(&path, Some(&["cohorts.w.mass", "status"])).unwrap();
        assert_eq!(t.names(), ["cohorts.w.mass", "status"]);
        assert_eq!(
            t.column("cohorts.w.mass").unwrap(),
            [Some(Value::F64(75.0))]
        );
        assert_eq!(t.len(), 1);
    }
}

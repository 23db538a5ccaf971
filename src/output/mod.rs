//! Outputs: Parquet tables (zstd, provenance in the footer key-value metadata), the manifest,
//! and reading them back for `stride check` and `stride merge`.

pub mod table;

pub use table::{Row, Table, Value};

use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use std::fs;
use std::io;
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
}

impl Provenance {
    fn key_values(&self) -> Vec<KeyValue> {
        vec![
            KeyValue::new("stride.version".into(), self.version.clone()),
            KeyValue::new("stride.study".into(), self.study.clone()),
            KeyValue::new("stride.study_sha256".into(), self.study_hash.clone()),
            KeyValue::new("stride.seed".into(), self.seed.to_string()),
        ]
    }
}

/// Rows per Parquet row group.
pub const ROW_GROUP_ROWS: usize = 65_536;

/// Write `table` to `path` as Parquet: written to `path.tmp` first and renamed when closed,
/// so a file under its final name is always complete.
pub fn write_parquet(path: &Path, table: &Table, prov: &Provenance) -> io::Result<()> {
    if let Some(dir) = path.parent() {
        fs::create_dir_all(dir)?;
    }
    let tmp = tmp_name(path);
    let file = fs::File::create(&tmp)?;
    let props = WriterProperties::builder()
        .set_compression(Compression::ZSTD(ZstdLevel::default()))
        .set_max_row_group_row_count(Some(ROW_GROUP_ROWS))
        .set_key_value_metadata(Some(prov.key_values()))
        .set_created_by(format!("stride {}", prov.version))
        .build();
    let batch = table.to_batch();
    let mut w = ArrowWriter::try_new(file, batch.schema(), Some(props)).map_err(io::Error::other)?;
    w.write(&batch).map_err(io::Error::other)?;
    w.close().map_err(io::Error::other)?;
    fs::rename(&tmp, path)
}

fn tmp_name(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(".tmp");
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
    /// Files written, relative to the study's output folder.
    pub files: Vec<String>,
}

/// Write `manifest.json` into `dir` (atomically, like the Parquet parts).
pub fn write_manifest(dir: &Path, manifest: &Manifest) -> io::Result<()> {
    fs::create_dir_all(dir)?;
    let path = dir.join("manifest.json");
    let tmp = tmp_name(&path);
    fs::write(
        &tmp,
        serde_json::to_string_pretty(manifest).map_err(io::Error::other)? + "\n",
    )?;
    fs::rename(&tmp, path)
}

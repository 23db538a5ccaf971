//! What a study reads and may ask for: the files it names (cases, mode shape and pacing
//! CSVs), each read once at load, only if it is a regular file and no larger than a limit,
//! with its content in the study hash; and the [`Limits`] that keep a study from asking for
//! more memory than a run can have (docs/study-format.md "Limits").

use super::located::{Loc, StudyError};
use super::spec::{PacingSpec, StudySpec, loc_of};
use crate::pedestrian::linear::PacingHistory;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::fs::FileType;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The most a study may ask for, checked before anything of that size is allocated, so a
/// typo (`length: 1e9`) is a located error instead of an abort.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// Size of the study file and of every file it reads, bytes.
    pub file_bytes: u64,
    /// Values of one `linspace`.
    pub grid_values: u64,
    /// Runs of the whole study.
    pub runs: u64,
    /// Samples of one mode shape table (path length / the 1 mm sampling step).
    pub shape_samples: u64,
    /// Time steps of one run ((duration + tail) / dt).
    pub steps: u64,
    /// Pedestrians of one run: an entry's `count` (checked at load), and every member of
    /// its crowd streams (checked as they arrive).
    pub pedestrians: u64,
}

/// stride's limits: 64 MiB files, 10^6 values per linspace, 10^8 runs, 10^7 samples per mode
/// shape (a 10 km path), 5·10^7 time steps per run (almost 14 h at dt = 1 ms), 10^5
/// pedestrians per run. Every shipped study is far below each.
pub const LIMITS: Limits = Limits {
    file_bytes: 64 << 20,
    grid_values: 1_000_000,
    runs: 100_000_000,
    shape_samples: 10_000_000,
    steps: 50_000_000,
    pedestrians: 100_000,
};

/// The files a study read at load, by the name the study gives them, with the SHA-256 of
/// their content: what the study hash covers besides the YAML.
#[derive(Debug, Default)]
pub struct InputFiles {
    digests: BTreeMap<String, [u8; 32]>,
}

impl InputFiles {
    /// Read the file the study names `name` (relative to the study's folder `dir`) as text,
    /// and record its content for the study hash.
    pub fn read(&mut self, dir: &Path, name: &str) -> Result<String, String> {
        let text = read_text(&dir.join(name))?;
        self.digests
            .insert(name.to_string(), Sha256::digest(text.as_bytes()).into());
        Ok(text)
    }

    /// Read the file the study names `name` as bytes (a Parquet case table), and record its
    /// content for the study hash.
    pub fn read_bytes(&mut self, dir: &Path, name: &str) -> Result<Vec<u8>, String> {
        let bytes = read_bytes(&dir.join(name))?;
        self.digests
            .insert(name.to_string(), Sha256::digest(&bytes).into());
        Ok(bytes)
    }

    /// The study hash, hex: the SHA-256 of the YAML text alone when the study reads no other
    /// file; otherwise of the text followed by each file's name and content digest, by name.
    pub fn hash(&self, text: &str) -> String {
        let mut h = Sha256::new();
        h.update(text.as_bytes());
        for (name, digest) in &self.digests {
            h.update([0u8]);
            h.update(name.as_bytes());
            h.update([0u8]);
            h.update(digest);
        }
        format!("{:x}", h.finalize())
    }
}

/// The content of `path` as UTF-8 text, refusing anything but a regular file of at most
/// [`Limits::file_bytes`]: a FIFO would block, a device (`/dev/zero`) never ends.
pub fn read_text(path: &Path) -> Result<String, String> {
    let bytes = read_bytes(path)?;
    String::from_utf8(bytes).map_err(|e| {
        format!(
            "{} is not UTF-8 text (invalid byte at offset {})",
            path.display(),
            e.utf8_error().valid_up_to()
        )
    })
}

/// The content of `path`, with the refusals of [`read_text`] but any bytes.
fn read_bytes(path: &Path) -> Result<Vec<u8>, String> {
    let shown = path.display();
    let meta = std::fs::metadata(path).map_err(|e| format!("cannot read {shown}: {e}"))?;
    if !meta.is_file() {
        return Err(format!(
            "{shown} is {}, not a regular file: name a file",
            kind(meta.file_type())
        ));
    }
    let cap = LIMITS.file_bytes;
    let too_big = |n: u64| {
        format!(
            "{shown} has {:.1} MiB, more than stride reads ({} MiB, docs/study-format.md \"Limits\")",
            n as f64 / f64::from(1 << 20),
            cap >> 20
        )
    };
    if meta.len() > cap {
        return Err(too_big(meta.len()));
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(cap + 1).read_to_end(&mut bytes))
        .map_err(|e| format!("cannot read {shown}: {e}"))?;
    if bytes.len() as u64 > cap {
        return Err(too_big(bytes.len() as u64));
    }
    Ok(bytes)
}

/// What a file that is not a regular file is, in words.
fn kind(t: FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a folder"
    } else {
        "a special file"
    }
}

/// The pacing history of every cohort that has one, read and checked once at load and
/// shared by all runs; an error points at the CSV row or at the cohort's `pacing` key.
pub fn pacing_tables(
    study_path: &Path,
    text: &str,
    spec: &StudySpec,
    files: &mut InputFiles,
) -> Result<BTreeMap<String, Arc<PacingHistory>>, StudyError> {
    let dir = study_path.parent().unwrap_or(Path::new("."));
    let mut out = BTreeMap::new();
    for (name, c) in &spec.cohorts {
        let Some(p) = &c.pacing else { continue };
        let key = format!("cohorts.{name}.pacing");
        let at_key = |msg: String| {
            StudyError::new(study_path, loc_of(p), key.as_str(), msg).with_source(text)
        };
        // An error in a CSV points at its line: the header is line 1, point i is line i + 2.
        let at_line = |(file, csv_text): &(PathBuf, String), line: usize, msg: String| {
            let loc = Loc {
                line: line as u32,
                column: 1,
            };
            StudyError::new(file, loc, key.as_str(), msg).with_source(csv_text)
        };
        let (points, csv) = match &p.value {
            PacingSpec::History(h) => (h.iter().map(|r| (r[0], r[1])).collect(), None),
            PacingSpec::Csv(csv_name) => {
                let csv_text = files
                    .read(dir, csv_name)
                    .map_err(|e| at_key(format!("pacing CSV: {e}")))?;
                let csv = (dir.join(csv_name), csv_text);
                let points = pacing_csv(&csv.1).map_err(|(line, msg)| at_line(&csv, line, msg))?;
                (points, Some(csv))
            }
        };
        let history = PacingHistory::new(points).map_err(|e| match &csv {
            Some(csv) => at_line(csv, e.point + 2, e.message),
            None => at_key(e.to_string()),
        })?;
        out.insert(name.clone(), Arc::new(history));
    }
    Ok(out)
}

/// The (t, f_s) rows of a pacing CSV with columns `t` and `fs`; an error gives its line.
fn pacing_csv(text: &str) -> Result<Vec<(f64, f64)>, (usize, String)> {
    let mut rdr = csv::Reader::from_reader(text.as_bytes());
    let header = rdr.headers().map_err(|e| (1, e.to_string()))?.clone();
    let col = |n: &str| header.iter().position(|h| h.trim() == n);
    let (Some(ti), Some(fi)) = (col("t"), col("fs")) else {
        return Err((1, "a pacing CSV needs columns `t` and `fs`".into()));
    };
    rdr.records()
        .enumerate()
        .map(|(i, rec)| {
            let rec = rec.map_err(|e| (i + 2, e.to_string()))?;
            let num = |j: usize| rec.get(j).and_then(|v| v.trim().parse::<f64>().ok());
            num(ti)
                .zip(num(fi))
                .ok_or_else(|| (i + 2, "`t` and `fs` must be numbers".to_string()))
        })
        .collect()
}

//! The dataset folder's integrity, kept in `<out>/<study>/.stride/` (out of the table folders,
//! so dataframe tools reading `runs/` see only Parquet):
//! - `study.json`, the one study version the folder holds: created once, race-free (shards
//!   starting together), and checked by every run, shard and merge;
//! - `chunks/part-N.json`, the commit point of the chunk of runs starting at N: written after
//!   its data files, with the size and SHA-256 of each, so a part kept by `--resume` or read by
//!   `stride merge` is verified first;
//! - `locks/A-B.lock`, an advisory lock per slice of runs: one writer per slice, shards of
//!   disjoint slices side by side.

use crate::output::{self, ManifestFile};
use crate::study::Study;
use std::fs;
use std::io;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// The folder of a dataset's integrity records.
pub const META: &str = ".stride";

/// The tables a chunk writes, each in its own folder.
pub const TABLES: [&str; 3] = ["runs", "pedestrians", "series"];

/// The study version a folder holds (`.stride/study.json`).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Version {
    /// Study name.
    pub study: String,
    /// The study file as given when the folder was created.
    pub study_file: String,
    /// The study hash (`study.hash`).
    pub study_sha256: String,
    /// Runs in the study.
    pub runs: u64,
}

impl Version {
    /// The version of `study`.
    pub fn of(study: &Study) -> Version {
        Version {
            study: study.spec.study.value.clone(),
            study_file: study.path.display().to_string(),
            study_sha256: study.hash.clone(),
            runs: study.run_count(),
        }
    }

    /// One line for messages: name, file, hash prefix.
    fn describe(&self) -> String {
        format!(
            "study `{}` from {} (sha256 {})",
            self.study,
            self.study_file,
            short(&self.study_sha256)
        )
    }
}

fn short(hash: &str) -> &str {
    hash.get(..12).unwrap_or(hash)
}

fn meta(dir: &Path) -> PathBuf {
    dir.join(META)
}

/// What a folder holds before a run writes into it.
#[derive(Debug)]
pub enum Holds {
    /// No results.
    Nothing,
    /// Results of the same study version.
    Same,
    /// Results of another study file or another version of it.
    Other(Version),
    /// Results without a version record (an older stride, or not stride).
    Unrecorded,
}

/// The version record of `dir`, if any.
pub fn read_version(dir: &Path) -> Result<Option<Version>, String> {
    let path = meta(dir).join("study.json");
    match fs::read_to_string(&path) {
        Ok(text) => serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| format!("{}: not a stride version record ({e})", path.display())),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(format!("{}: {e}", path.display())),
    }
}

/// What `dir` holds, compared with `study`.
pub fn holds(dir: &Path, study: &Study) -> Result<Holds, String> {
    if let Some(v) = read_version(dir)? {
        return Ok(if v.study_sha256 == study.hash {
            Holds::Same
        } else {
            Holds::Other(v)
        });
    }
    let io = |e: io::Error| format!("{}: {e}", dir.display());
    let mut any = ["summary.parquet", "manifest.json"]
        .iter()
        .any(|f| dir.join(f).exists());
    for t in TABLES {
        any |= !output::part_files(&dir.join(t)).map_err(io)?.is_empty();
    }
    Ok(if any {
        Holds::Unrecorded
    } else {
        Holds::Nothing
    })
}

/// Record `study` as the version `dir` holds, unless a record is there: written whole under a
/// temporary name, then linked to its final name, which fails if it exists, so of shards
/// starting together exactly one creates it and the others check theirs against it.
pub fn record_version(dir: &Path, study: &Study) -> Result<(), String> {
    let path = meta(dir).join("study.json");
    let err = |e: io::Error| format!("cannot record the study version in {}: {e}", path.display());
    let tmp = meta(dir).join(format!("study.json.{}.tmp", std::process::id()));
    let text = serde_json::to_string_pretty(&Version::of(study)).map_err(|e| e.to_string())?;
    output::write_file(&tmp, |w| io::Write::write_all(w, text.as_bytes())).map_err(err)?;
    let linked = fs::hard_link(&tmp, &path);
    fs::remove_file(&tmp).map_err(err)?;
    match linked {
        Ok(()) => output::sync_dir(&meta(dir)).map_err(err),
        Err(e) if e.kind() == io::ErrorKind::AlreadyExists => match read_version(dir)? {
            Some(v) if v.study_sha256 == study.hash => Ok(()),
            Some(v) => Err(refuse_other(dir, study, &v)),
            None => Err(format!("{}: vanished while being read", path.display())),
        },
        Err(e) => Err(err(e)),
    }
}

/// The refusal for a folder that holds another version.
pub fn refuse_other(dir: &Path, study: &Study, v: &Version) -> String {
    let done: u64 = readable(dir).iter().map(|r| r.runs).sum();
    format!(
        "{} holds {}, {done} of {} runs done; {} is sha256 {}. A folder holds one study version.\n  = help: `stride run --overwrite` replaces it (the old results stay until the new ones are complete), or write elsewhere with `-o`",
        dir.display(),
        v.describe(),
        v.runs,
        study.path.display(),
        short(&study.hash)
    )
}

/// The commit record of one chunk of runs (`.stride/chunks/part-N.json`).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct ChunkRecord {
    /// Index of its first run.
    pub first: u64,
    /// Runs in the chunk.
    pub runs: u64,
    /// Of which not `ok`.
    pub failed: u64,
    /// Of the failed, the calibration candidates their pedestrian model refused (0 outside a
    /// calibration, and in records written before it was counted).
    #[serde(default)]
    pub rejected: u64,
    /// The study hash the chunk was solved from.
    pub study_sha256: String,
    /// Its data files with their checksums (`runs/part-N.parquet` last).
    pub files: Vec<ManifestFile>,
}

fn chunk_path(dir: &Path, first: u64) -> PathBuf {
    meta(dir)
        .join("chunks")
        .join(output::part_name(first).replace(".parquet", ".json"))
}

/// Commit a chunk whose files are written (durably, like them).
pub fn write_chunk(dir: &Path, record: &ChunkRecord) -> io::Result<()> {
    let text = serde_json::to_string_pretty(record).map_err(io::Error::other)? + "\n";
    output::write_file(&chunk_path(dir, record.first), |w| {
        io::Write::write_all(w, text.as_bytes())
    })
    .map(|_| ())
}

/// The commit record of the chunk starting at `first`; Err says why there is none to use.
pub fn read_chunk(dir: &Path, first: u64) -> Result<ChunkRecord, String> {
    let path = chunk_path(dir, first);
    let text = fs::read_to_string(&path).map_err(|e| match e.kind() {
        io::ErrorKind::NotFound => {
            "its commit record is missing (the write was interrupted)".into()
        }
        _ => format!("{}: {e}", path.display()),
    })?;
    serde_json::from_str(&text)
        .map_err(|e| format!("{}: damaged commit record ({e})", path.display()))
}

/// First runs of every chunk with a commit record, in run order.
fn chunk_firsts(dir: &Path) -> io::Result<Vec<u64>> {
    let records = output::numbered_files(&meta(dir).join("chunks"), ".json")?;
    Ok(records.into_iter().map(|(first, _)| first).collect())
}

/// Every committed chunk of `dir`, in run order.
pub fn committed(dir: &Path) -> Result<Vec<ChunkRecord>, String> {
    chunk_firsts(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .into_iter()
        .map(|f| read_chunk(dir, f))
        .collect()
}

/// The committed chunks of `dir` whose records can be read, in run order (a damaged record's
/// chunk counts as not done).
pub fn readable(dir: &Path) -> Vec<ChunkRecord> {
    chunk_firsts(dir)
        .unwrap_or_default()
        .into_iter()
        .filter_map(|f| read_chunk(dir, f).ok())
        .collect()
}

/// A committed chunk that crosses an end of the slice `runs`: the folder was written with
/// another shard layout, and writing this slice would duplicate its runs.
pub fn crossing(dir: &Path, runs: &Range<u64>) -> Option<ChunkRecord> {
    readable(dir).into_iter().find(|c| {
        let end = c.first + c.runs;
        c.first < runs.end && runs.start < end && (c.first < runs.start || end > runs.end)
    })
}

/// First runs of everything a slice of `dir` holds: commit records and part files.
pub fn present(dir: &Path, runs: &Range<u64>) -> Result<Vec<u64>, String> {
    let io = |e: io::Error| format!("{}: {e}", dir.display());
    let mut firsts = chunk_firsts(dir).map_err(io)?;
    for t in TABLES {
        firsts.extend(
            output::part_files(&dir.join(t))
                .map_err(io)?
                .into_iter()
                .map(|(f, _)| f),
        );
    }
    firsts.retain(|f| runs.contains(f));
    firsts.sort_unstable();
    firsts.dedup();
    Ok(firsts)
}

/// Check a chunk's files against its record: Err names the file and says what is wrong.
pub fn verify(dir: &Path, record: &ChunkRecord, hash: &str) -> Result<(), String> {
    if record.study_sha256 != hash {
        return Err(format!(
            "chunk {} was solved from another study version (sha256 {})",
            output::part_name(record.first),
            short(&record.study_sha256)
        ));
    }
    verify_files(dir, &record.files)
}

/// Check files of `dir` against their recorded sizes and checksums: Err names the first
/// that differs and says how.
pub fn verify_files(dir: &Path, files: &[ManifestFile]) -> Result<(), String> {
    for f in files {
        let path = dir.join(&f.path);
        let why = match fs::metadata(&path) {
            Err(e) if e.kind() == io::ErrorKind::NotFound => Some("missing".to_string()),
            Err(e) => Some(e.to_string()),
            Ok(m) if m.len() < f.checksum.bytes => Some(format!(
                "truncated ({} of {} bytes)",
                m.len(),
                f.checksum.bytes
            )),
            Ok(m) if m.len() > f.checksum.bytes => Some(format!(
                "grew ({} bytes, {} written)",
                m.len(),
                f.checksum.bytes
            )),
            Ok(_) => match output::checksum(&path) {
                Ok(c) if c == f.checksum => None,
                Ok(_) => Some("checksum mismatch (its bytes changed after it was written)".into()),
                Err(e) => Some(e.to_string()),
            },
        };
        if let Some(why) = why {
            return Err(format!("{}: {why}", f.path));
        }
    }
    Ok(())
}

/// Remove a chunk: its commit record first (it is uncommitted from then on), then its files.
pub fn remove_chunk(dir: &Path, first: u64) -> io::Result<()> {
    let name = output::part_name(first);
    for path in
        std::iter::once(chunk_path(dir, first)).chain(TABLES.map(|t| dir.join(t).join(&name)))
    {
        match fs::remove_file(&path) {
            Err(e) if e.kind() != io::ErrorKind::NotFound => return Err(e),
            _ => {}
        }
    }
    Ok(())
}

/// An advisory lock on a slice of a dataset's runs, held until dropped (or the process dies).
#[derive(Debug)]
pub struct SliceLock {
    _file: Option<fs::File>,
}

/// Lock runs `runs` of `dir` for this process: refused at once if another process holds a
/// lock on an overlapping slice. Each slice has its own lock file, so shards of disjoint
/// slices run side by side; two processes racing for overlapping slices may both be refused,
/// never both admitted.
pub fn lock_slice(dir: &Path, runs: &Range<u64>) -> Result<SliceLock, String> {
    if runs.is_empty() {
        return Ok(SliceLock { _file: None });
    }
    let locks = meta(dir).join("locks");
    let err = |e: io::Error| format!("cannot lock {}: {e}", locks.display());
    fs::create_dir_all(&locks).map_err(err)?;
    let name = |r: &Range<u64>| format!("{}-{}.lock", r.start, r.end);
    let busy = |path: &Path, r: &Range<u64>| {
        format!(
            "{} is in use: another stride process is writing runs {}..{} there (lock {}).\n  = help: wait for it to finish, or write elsewhere with `-o`; shards of one study must take disjoint slices (`--shard I/N` with one N)",
            dir.display(),
            r.start,
            r.end,
            path.display()
        )
    };
    let own = locks.join(name(runs));
    let file = fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&own)
        .map_err(err)?;
    match file.try_lock() {
        Ok(()) => {}
        Err(fs::TryLockError::WouldBlock) => return Err(busy(&own, runs)),
        Err(fs::TryLockError::Error(e)) => return Err(err(e)),
    }
    for entry in fs::read_dir(&locks).map_err(err)? {
        let path = entry.map_err(err)?.path();
        let Some(other) = path
            .file_name()
            .and_then(|n| n.to_str())
            .and_then(|n| n.strip_suffix(".lock"))
            .and_then(|n| n.split_once('-'))
            .and_then(|(a, b)| Some(a.parse::<u64>().ok()?..b.parse::<u64>().ok()?))
        else {
            continue;
        };
        if path == own || other.start >= runs.end || runs.start >= other.end {
            continue;
        }
        let f = fs::File::open(&path).map_err(err)?;
        match f.try_lock_shared() {
            Ok(()) => {}
            Err(fs::TryLockError::WouldBlock) => return Err(busy(&path, &other)),
            Err(fs::TryLockError::Error(e)) => return Err(err(e)),
        }
    }
    Ok(SliceLock { _file: Some(file) })
}

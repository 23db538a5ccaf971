//! `calibrate: { keep: best }` (docs/study-format.md "Calibration"): a dataset whose `runs/`
//! and `pedestrians/` hold only each case row's chosen candidate.
//!
//! The candidates are solved, committed, resumed, sharded and merged as any study's runs, but
//! into a side dataset, `.stride/candidates/` (its own `runs/`, `pedestrians/`, `series/` and
//! commit records), so no committed part is ever pruned under the chunk records that resume,
//! shards and merge rely on. When the study is complete, finalizing picks the chosen rows out
//! of the candidate parts (as Arrow batches: the bits `keep: all` writes), writes them as the
//! dataset's parts, then the summary and the manifest (the commit point), and only then
//! removes the candidate parts. Their commit records stay (a few hundred bytes a chunk): they
//! keep the counts and say which slices were solved. A dataset with a manifest is finished:
//! `--resume` and `merge` verify the manifest's files and solve nothing.

use super::calibrate::Chosen;
use super::dataset::{self, TABLES};
use super::pipeline::{Pipeline, pedestrians_schema};
use crate::output::{self, ManifestFile, Provenance, select};
use crate::study::calibrate::Keep;
use crate::study::{RunPlan, Study};
use std::collections::{BTreeMap, HashSet};
use std::fs;
use std::io;
use std::path::{Path, PathBuf};

/// The side dataset of the candidates, inside the dataset's integrity folder.
const CANDIDATES: &str = "candidates";

/// Whether `study` keeps only the chosen candidates.
pub fn keeps_best(study: &Study) -> bool {
    study
        .spec
        .calibrate
        .as_ref()
        .is_some_and(|c| c.keep == Keep::Best)
}

/// Where the chunks of runs of the dataset `dir` go: `dir` itself, or for `keep: best` the
/// side dataset of the candidates.
pub fn parts_dir(study: &Study, dir: &Path) -> PathBuf {
    if keeps_best(study) {
        dir.join(dataset::META).join(CANDIDATES)
    } else {
        dir.to_path_buf()
    }
}

/// Whether `dir` is a finished `keep: best` dataset of `study` (its manifest is written).
pub fn finished(study: &Study, dir: &Path) -> bool {
    keeps_best(study) && dir.join("manifest.json").is_file()
}

/// Check the files a finished dataset's manifest lists against their sizes and checksums.
pub fn verify_finished(dir: &Path) -> Result<(), String> {
    #[derive(serde::Deserialize)]
    struct Listed {
        files: Vec<ManifestFile>,
    }
    let path = dir.join("manifest.json");
    let text = fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let listed: Listed = serde_json::from_str(&text)
        .map_err(|e| format!("{}: damaged manifest ({e})", path.display()))?;
    dataset::verify_files(dir, &listed.files)
}

/// Hold this lock while finalizing a `keep: best` dataset: the last shards to finish may
/// both finalize, and the first one's removal of the candidate parts must not happen under
/// the other's reading of them.
pub fn lock_finalize(dir: &Path) -> Result<fs::File, String> {
    let locks = dir.join(dataset::META).join("locks");
    let err = |e: io::Error| format!("cannot lock {}: {e}", locks.display());
    fs::create_dir_all(&locks).map_err(err)?;
    let file = fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(locks.join("finalize.lock"))
        .map_err(err)?;
    file.lock().map_err(err)?;
    Ok(file)
}

/// Remove the part files (and temporaries) of the dataset's own tables: a `keep: best`
/// dataset's parts are written by finalizing alone, so any there are stale.
pub fn clear_tables(dir: &Path) -> io::Result<()> {
    for t in TABLES {
        output::remove_temporaries(&dir.join(t), &(0..u64::MAX))?;
        for (_, p) in output::part_files(&dir.join(t))? {
            fs::remove_file(p)?;
        }
    }
    Ok(())
}

/// Remove the candidates' parts once the manifest is written (their commit records stay).
pub fn drop_candidates(parts: &Path) -> io::Result<()> {
    for t in TABLES {
        match fs::remove_dir_all(parts.join(t)) {
            Err(e) if e.kind() != io::ErrorKind::NotFound => return Err(e),
            _ => {}
        }
    }
    match fs::remove_dir_all(parts.join(dataset::META).join("spill")) {
        Err(e) if e.kind() != io::ErrorKind::NotFound => Err(e),
        _ => Ok(()),
    }
}

/// Write the chosen candidates of every row, in row order, as `runs/` and `pedestrians/`
/// parts of `dir` (one part each, starting at 0): a Monte Carlo candidate's rows copied out
/// of its chunk's parts in `parts`, an optimiser evaluation's from its result; and the
/// recorded series of the Monte Carlo ones as a `series/` part. Returns the files and the
/// plans of the kept rows.
pub fn write_best(
    study: &Study,
    dir: &Path,
    parts: &Path,
    chosen: Vec<Chosen>,
    prov: &Provenance,
) -> io::Result<(Vec<ManifestFile>, Vec<RunPlan>)> {
    let pipeline = Pipeline::new(study);
    let schemas = [
        output::Columns::with_schema(pipeline.runs_schema())
            .to_batch()
            .schema(),
        output::Columns::with_schema(&pedestrians_schema())
            .to_batch()
            .schema(),
    ];
    // The chunk of each Monte Carlo choice, and the choices of each chunk.
    let firsts: Vec<u64> = output::part_files(&parts.join("runs"))?
        .into_iter()
        .map(|(f, _)| f)
        .collect();
    let chunk_of = |index: u64| firsts[firsts.partition_point(|&f| f <= index).max(1) - 1];
    let mut by_chunk: BTreeMap<u64, HashSet<String>> = BTreeMap::new();
    for c in &chosen {
        if let Chosen::Candidate(plan) = c {
            let chunk = firsts
                .first()
                .map(|_| chunk_of(plan.index))
                .ok_or_else(|| {
                    io::Error::other(format!("{}: no candidate parts", parts.display()))
                })?;
            by_chunk.entry(chunk).or_default().insert(plan.id_hex());
        }
    }
    // Each chunk's parts read once, cut to its choices.
    let mut picked: BTreeMap<u64, [arrow::record_batch::RecordBatch; 2]> = BTreeMap::new();
    for (&first, ids) in &by_chunk {
        let ids: HashSet<&str> = ids.iter().map(String::as_str).collect();
        let name = output::part_name(first);
        let read = |t: &str, i: usize| {
            select::read_rows_with_ids(&parts.join(t).join(&name), &ids, &schemas[i])
        };
        picked.insert(first, [read("runs", 0)?, read("pedestrians", 1)?]);
    }
    let mut batches = [Vec::new(), Vec::new()];
    let mut plans = Vec::new();
    for c in chosen {
        match c {
            Chosen::Candidate(plan) => {
                let id = plan.id_hex();
                let ids = HashSet::from([id.as_str()]);
                let chunk = &picked[&chunk_of(plan.index)];
                for (out, batch) in batches.iter_mut().zip(chunk) {
                    out.push(select::rows_with_ids(batch, &ids)?);
                }
                plans.push(plan);
            }
            Chosen::Optimised(plan, result) => {
                let mut runs = output::Columns::with_schema(pipeline.runs_schema());
                let mut peds = output::Columns::with_schema(&pedestrians_schema());
                runs.push(result.run);
                result.pedestrians.into_iter().for_each(|p| peds.push(p));
                batches[0].push(runs.to_batch());
                batches[1].push(peds.to_batch());
                plans.push(plan);
            }
        }
    }
    let name = output::part_name(0);
    let mut files = Vec::new();
    for ((t, schema), rows) in ["runs", "pedestrians"].iter().zip(&schemas).zip(batches) {
        let path = format!("{t}/{name}");
        let batch = select::concat(schema, rows)?;
        let checksum = output::write_batch(&dir.join(&path), &batch, prov, &[])?;
        files.push(ManifestFile { path, checksum });
    }
    let series: Vec<PathBuf> = by_chunk
        .keys()
        .map(|&f| parts.join("series").join(output::part_name(f)))
        .filter(|p| p.is_file())
        .collect();
    let ids: HashSet<&str> = by_chunk.values().flatten().map(String::as_str).collect();
    let path = format!("series/{name}");
    if !series.is_empty()
        && let Some(checksum) = select::copy_rows_with_ids(&series, &ids, &dir.join(&path), prov)?
    {
        files.push(ManifestFile { path, checksum });
    }
    Ok((files, plans))
}

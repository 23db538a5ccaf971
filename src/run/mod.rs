//! The batch runner: expands a study into runs, solves them in parallel with rayon, and
//! streams the outputs in run order, a chunk of runs per part file, so results do not depend
//! on the thread count, memory stays flat, and an interrupted study resumes where it stopped.
//!
//! Part files are named by the index of their first run (`part-000000004096.parquet`): a
//! dataset folder read in name order is in run order whatever the shards were. A chunk is done
//! when its commit record exists and its files match it ([`dataset`]).

pub mod calibrate;
pub mod check;
pub mod dataset;
mod derived;
mod keep;
pub mod pipeline;
mod shard;
#[macro_use]
pub mod stdout;
pub mod verdicts;
pub mod work;

pub use shard::Shard;

use crate::output::{self, Provenance};
use crate::study::Study;
use crate::study::param::Cell;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// Runs per part file (and per parallel batch) without time series.
pub const CHUNK_RUNS: u64 = 4096;
/// Runs per part file when time series are recorded (each run writes many rows).
pub const CHUNK_RUNS_SERIES: u64 = 8;

use dataset::TABLES;

/// Runs per part: [`CHUNK_RUNS`] (or [`CHUNK_RUNS_SERIES`]), or `STRIDE_CHUNK_RUNS` if set
/// (smaller parts resume at a finer grain; the tests use it to interrupt small studies).
fn chunk_runs(series: bool) -> u64 {
    std::env::var("STRIDE_CHUNK_RUNS")
        .ok()
        .and_then(|v| v.parse::<u64>().ok())
        .filter(|n| *n > 0)
        .unwrap_or(if series {
            CHUNK_RUNS_SERIES
        } else {
            CHUNK_RUNS
        })
}

/// Set up `tracing` logs from `RUST_LOG` (default: warnings), on stderr.
pub fn init_logging() {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn"));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::stderr().is_terminal())
        .try_init();
}

/// How to run a study.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Output root; the study writes into `<out>/<study>/`.
    pub out: PathBuf,
    /// Worker threads; None = all cores.
    pub threads: Option<usize>,
    /// Record time series for every scenario.
    pub series: bool,
    /// The slice of the runs this process solves.
    pub shard: Shard,
    /// Keep the verified chunks of an interrupted run of the same study version and solve
    /// only the rest.
    pub resume: bool,
    /// Replace a folder holding other results: the new dataset is built beside it and swapped
    /// in when complete.
    pub overwrite: bool,
    /// Print the stage times and solver counters when done.
    pub verbose: bool,
}

/// What a study run did.
#[derive(Clone, Debug)]
pub struct RunReport {
    /// `<out>/<study>/`.
    pub dir: PathBuf,
    /// Runs solved by this process (resumed parts excluded).
    pub solved: u64,
    /// Runs of this shard whose status is not `ok` (resumed parts included).
    pub failed: u64,
    /// Of the failed, the calibration candidates their pedestrian model refused (rejected
    /// candidates, not run errors).
    pub rejected: u64,
    /// Runs of this shard.
    pub runs: u64,
    /// Wall time, s.
    pub wall_s: f64,
    /// Whether the summary and manifest were written (the whole study is complete).
    pub finalized: bool,
    /// Solver counters of the runs this process solved.
    pub counters: crate::solver::Counters,
    /// Wall time of each stage in this process (load excluded: the caller loads the study).
    pub stages: work::Stages,
}

/// Run the runs of `opts.shard` and, if the study is then complete, write the summary and
/// manifest. The folder must hold nothing, or this study version (`--resume` keeps its
/// verified chunks); `--overwrite`, or rerunning a complete folder unsharded, builds the new
/// dataset beside the old one and swaps them when it is complete.
pub fn run_study(study: &Study, opts: &RunOptions) -> Result<RunReport, String> {
    let dir = opts.out.join(&study.spec.study.value);
    let total = study.run_count();
    let range = opts.shard.range(total);
    let sharded = opts.shard.count > 1;
    if opts.overwrite && (opts.resume || sharded) {
        return Err(format!(
            "--overwrite replaces the whole of {} and cannot be combined with {}.\n  = help: {}",
            dir.display(),
            if opts.resume { "--resume" } else { "--shard" },
            if opts.resume {
                "use one: --resume continues the same study version, --overwrite starts over"
            } else {
                "shards write into one folder side by side: remove the folder (or run `stride run --overwrite` once, unsharded) before submitting the shards"
            }
        ));
    }
    let staging = sibling(&dir, "new");
    restore_interrupted_swap(&dir)?;
    let io = |e: std::io::Error| format!("cannot write outputs in {}: {e}", dir.display());
    std::fs::create_dir_all(&dir).map_err(io)?;
    // The lock comes first: nothing is read or removed while another writer may be at work.
    let _lock = dataset::lock_slice(&dir, &range)?;
    let holds = dataset::holds(&dir, study)?;
    let parts = keep::parts_dir(study, &dir);
    if let (dataset::Holds::Same, false, Some(c)) =
        (&holds, opts.overwrite, dataset::crossing(&parts, &range))
    {
        return Err(format!(
            "{} was written with another shard layout: its chunk of runs {}..{} crosses this run's slice {}..{}.\n  = help: use the `--shard I/N` of the run that wrote it (with `--resume`), or replace the folder with `--overwrite` (unsharded)",
            dir.display(),
            c.first,
            c.first + c.runs,
            range.start,
            range.end
        ));
    }
    let replace = match holds {
        dataset::Holds::Nothing => false,
        _ if opts.overwrite => true,
        dataset::Holds::Other(v) => return Err(dataset::refuse_other(&dir, study, &v)),
        dataset::Holds::Unrecorded => {
            return Err(format!(
                "{} holds results without a stride version record (written by an older stride, or not by stride), so which study version they are cannot be told.\n  = help: `--overwrite` replaces them, or write elsewhere with `-o`",
                dir.display()
            ));
        }
        dataset::Holds::Same if opts.resume => false,
        dataset::Holds::Same => {
            let committed: u64 = dataset::readable(&parts)
                .iter()
                .filter(|c| range.contains(&c.first))
                .map(|c| c.runs)
                .sum();
            if !sharded && committed == total && dir.join("manifest.json").exists() {
                // A complete dataset of this version: solving it again gives the same rows,
                // built beside it so it stays whole until the new one is.
                true
            } else if dataset::present(&parts, &range)?.is_empty() {
                false
            } else {
                return Err(format!(
                    "{} already holds {committed} of {} runs{} of this study version.\n  = help: `--resume` continues it (keeping the verified chunks){}",
                    dir.display(),
                    range.end - range.start,
                    if sharded {
                        format!(" of shard {}", opts.shard)
                    } else {
                        String::new()
                    },
                    if sharded {
                        ""
                    } else {
                        "; `--overwrite` starts over"
                    }
                ));
            }
        }
    };
    if !replace {
        dataset::record_version(&dir, study)?;
        return solve_into(study, opts, &dir, range);
    }
    if staging.exists() {
        // Left by an interrupted `--overwrite`: the lock on `dir` says nobody else builds it.
        std::fs::remove_dir_all(&staging).map_err(io)?;
    }
    std::fs::create_dir_all(&staging).map_err(io)?;
    let _staging_lock = dataset::lock_slice(&staging, &range)?;
    dataset::record_version(&staging, study)?;
    let mut report = solve_into(study, opts, &staging, range)?;
    swap(&dir, &staging)?;
    report.dir = dir;
    Ok(report)
}

/// A sibling of a dataset folder used while it is replaced: `.<study>.stride-<what>`.
fn sibling(dir: &Path, what: &str) -> PathBuf {
    let name = dir
        .file_name()
        .map_or_else(Default::default, |n| n.to_string_lossy().into_owned());
    dir.with_file_name(format!(".{name}.stride-{what}"))
}

/// Put the new dataset in place of the old: the old folder is renamed aside, the new one to
/// its name, then the old one is removed. A crash between the two renames leaves the old one
/// aside, which the next run puts back ([`restore_interrupted_swap`]).
fn swap(dir: &Path, staging: &Path) -> Result<(), String> {
    let old = sibling(dir, "old");
    let io = |e: std::io::Error| format!("cannot replace {}: {e}", dir.display());
    if old.exists() {
        std::fs::remove_dir_all(&old).map_err(io)?;
    }
    std::fs::rename(dir, &old).map_err(io)?;
    std::fs::rename(staging, dir).map_err(io)?;
    if let Some(parent) = dir.parent() {
        output::sync_dir(parent).map_err(io)?;
    }
    std::fs::remove_dir_all(&old).map_err(io)
}

/// After a crash between the renames of [`swap`], the dataset folder is missing and the old
/// one is aside: put it back.
fn restore_interrupted_swap(dir: &Path) -> Result<(), String> {
    let old = sibling(dir, "old");
    if !dir.exists() && old.exists() {
        tracing::warn!(
            "{}: restoring it from {} (a replacement was interrupted)",
            dir.display(),
            old.display()
        );
        std::fs::rename(&old, dir).map_err(|e| format!("cannot restore {}: {e}", dir.display()))?;
    }
    Ok(())
}

/// Remove the tables a finish writes from the chunks (manifest, summary, verdicts,
/// calibration and optimiser tables): they describe chunks that are about to change.
fn remove_stale_outputs(dir: &Path) -> std::io::Result<()> {
    for f in [
        "manifest.json",
        "summary.parquet",
        verdicts::FILE,
        calibrate::FILE,
        calibrate::OPTIMISER_RUNS,
        calibrate::OPTIMISER_PEDESTRIANS,
    ] {
        match std::fs::remove_file(dir.join(f)) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(e),
            _ => {}
        }
    }
    Ok(())
}

/// Solve the chunks of `range` that `dir` does not hold verified (all of them without
/// `--resume`), commit each, and finalize when the whole study is there.
fn solve_into(
    study: &Study,
    opts: &RunOptions,
    dir: &Path,
    range: std::ops::Range<u64>,
) -> Result<RunReport, String> {
    let start = Instant::now();
    if opts.resume && keep::finished(study, dir) {
        match keep::verify_finished(dir) {
            Ok(()) => {
                // A finish cut short after its manifest left its candidates: they may go now.
                let _finalizing = keep::lock_finalize(dir)?;
                keep::drop_candidates(&keep::parts_dir(study, dir))
                    .map_err(|e| format!("cannot write outputs in {}: {e}", dir.display()))?;
                return Ok(finished_report(study, dir, range, start));
            }
            Err(why) => {
                tracing::warn!(
                    "{}: picking the chosen rows again, from the candidates still held or by \
                     solving them again: {why}",
                    dir.display()
                );
                // Not finished any more: the candidates' chunks decide what is solved, and
                // finalize picks the rows again from them.
                let _finalizing = keep::lock_finalize(dir)?;
                remove_stale_outputs(dir)
                    .map_err(|e| format!("cannot write outputs in {}: {e}", dir.display()))?;
            }
        }
    }
    let io = |e: std::io::Error| format!("cannot write outputs in {}: {e}", dir.display());
    let total = study.run_count();
    let chunk = chunk_runs(opts.series || study.spec.scenarios.iter().any(|s| s.record));
    // The chunks' parts and records: the dataset's own, or its candidates' (`keep: best`).
    let held = &keep::parts_dir(study, dir);
    let chunk_records = held.join(dataset::META).join("chunks");
    // Each recorded run spills its series here until its chunk's `series/` part is written.
    let spill = held.join(dataset::META).join("spill");
    for folder in TABLES
        .map(|t| held.join(t))
        .iter()
        .chain([&chunk_records, &spill])
    {
        output::remove_temporaries(folder, &range).map_err(io)?;
    }
    let grid: Vec<Span> = (range.start..range.end)
        .step_by(chunk as usize)
        .map(|a| (a, (a + chunk).min(range.end)))
        .collect();
    // Anything in the slice that is not a chunk of this layout (another chunk size) goes.
    for first in dataset::present(held, &range)? {
        if !grid.iter().any(|(a, _)| *a == first) {
            tracing::warn!(
                "{}: removing chunk {} (not a chunk of this run's layout)",
                held.display(),
                output::part_name(first)
            );
            dataset::remove_chunk(held, first).map_err(io)?;
        }
    }
    let present = dataset::present(held, &range)?;
    let (mut failed, mut rejected) = (0, 0);
    let mut chunks = Vec::new();
    for &(a, b) in &grid {
        let kept = if opts.resume {
            dataset::read_chunk(held, a).and_then(|r| {
                if (r.first, r.runs) != (a, b - a) {
                    return Err(format!(
                        "its commit record says runs {}..{}",
                        r.first,
                        r.first + r.runs
                    ));
                }
                dataset::verify(held, &r, &study.hash).map(|()| (r.failed, r.rejected))
            })
        } else {
            Err(String::new())
        };
        match kept {
            Ok((f, r)) => (failed, rejected) = (failed + f, rejected + r),
            Err(why) => {
                if opts.resume && present.binary_search(&a).is_ok() {
                    tracing::warn!("{}: re-solving runs {a}..{b}: {why}", held.display());
                }
                dataset::remove_chunk(held, a).map_err(io)?;
                chunks.push((a, b));
            }
        }
    }
    let todo: u64 = chunks.iter().map(|(a, b)| b - a).sum();
    if todo > 0 {
        // The summary and manifest describe the chunks as they were: stale from now on. A
        // shard finishing a `keep: best` study meanwhile reads the chosen tables: wait for it.
        let _finalizing = keep::keeps_best(study)
            .then(|| keep::lock_finalize(dir))
            .transpose()?;
        remove_stale_outputs(dir).map_err(io)?;
        if keep::keeps_best(study) {
            // The chosen rows of the stale calibration.
            keep::clear_tables(dir).map_err(io)?;
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or(0))
        .build()
        .map_err(|e| e.to_string())?;
    tracing::info!(study = %study.spec.study.value, runs = total, shard = %opts.shard, todo, "running");
    let progress = Progress::new(todo);
    let prov = provenance(study);
    let pipeline = pipeline::Pipeline::new(study).with_lanes(work::lanes_from_env()?);
    let peds_schema = pipeline::pedestrians_schema();
    let mut counters = crate::solver::Counters::default();
    let mut stages = work::Stages {
        load_s: study.load_s,
        ..work::Stages::default()
    };
    // A chunk's parts are written by a thread of their own while the next chunk solves, so
    // the writes' fsync waits overlap the solving instead of adding to it.
    let write_s = std::thread::scope(|scope| {
        let (parts, received) = std::sync::mpsc::sync_channel::<Part>(1);
        let (pipeline, peds_schema, prov, progress) = (&pipeline, &peds_schema, &prov, &progress);
        let writer = scope.spawn(move || {
            let mut write_s = 0.0;
            for part in received {
                let mut lap = work::Lap::start();
                let (a, b) = (part.first, part.end);
                write_part(
                    study,
                    held,
                    prov,
                    (pipeline.runs_schema(), peds_schema),
                    part,
                )?;
                lap.lap(&mut write_s);
                progress.log_chunk(b - range.start, range.end - range.start);
                tracing::debug!(first = a, "part written");
            }
            Ok::<f64, String>(write_s)
        });
        for (a, b) in chunks {
            // Runs go in batches of a few lane widths (consecutive runs, so rows stay in
            // order), among which the solver pairs runs of like length.
            let width = work::handover(pipeline.lanes(), b - a, pool.current_num_threads()) as u64;
            let results: Vec<pipeline::RunResult> = pool.install(|| {
                let batches: Vec<Vec<pipeline::RunResult>> = (a..b)
                    .step_by(width as usize)
                    .collect::<Vec<u64>>()
                    .into_par_iter()
                    .map(|first| {
                        let plans: Vec<_> = (first..(first + width).min(b))
                            .map(|i| study.plan(i))
                            .collect();
                        let r = pipeline.execute_batch(&plans, opts.series, &spill);
                        r.iter().for_each(|_| progress.tick());
                        r
                    })
                    .collect();
                batches.into_iter().flatten().collect()
            });
            let mut part = Part {
                first: a,
                end: b,
                results,
                counters: crate::solver::Counters::default(),
                failed: 0,
                rejected: 0,
            };
            for r in &part.results {
                part.failed += u64::from(!r.ok);
                part.rejected += u64::from(!r.ok && refused(study, pipeline, r));
                part.counters.add(&r.counters);
                stages.add(&r.stages);
            }
            failed += part.failed;
            rejected += part.rejected;
            counters.add(&part.counters);
            if parts.send(part).is_err() {
                // The writer stopped on an error: it says which when joined.
                break;
            }
        }
        drop(parts);
        writer
            .join()
            .unwrap_or_else(|_| Err("the part writer stopped unexpectedly".into()))
    })?;
    stages.write_s += write_s;
    progress.finish();
    // A damaged record of another shard leaves the study incomplete here; `merge` names it.
    let committed: u64 = dataset::readable(held).iter().map(|c| c.runs).sum();
    // Unsharded, the study is complete now (finalize says why if not); a shard finalizes
    // only once every other shard has committed its chunks.
    let complete = opts.shard.count == 1 || committed == total;
    if complete {
        // In the pool, so that `--threads` also bounds a calibration's optimiser stage.
        let (s, all_failed) = pool.install(|| finalize(study, dir, &range, start, stages))?;
        stages = s;
        if opts.shard.count == 1 {
            // Counted from the rows, not from the kept chunks' records.
            failed = all_failed;
        }
    }
    let wall_s = start.elapsed().as_secs_f64();
    tracing::info!(
        study = %study.spec.study.value,
        "stages (s): {}; counters: {}",
        stages
            .named()
            .iter()
            .map(|(n, s)| format!("{n} {s:.3}"))
            .collect::<Vec<_>>()
            .join(", "),
        work::footer_value(&counters)
    );
    Ok(RunReport {
        dir: dir.to_path_buf(),
        solved: todo,
        failed,
        rejected,
        runs: range.end - range.start,
        wall_s,
        finalized: complete,
        counters,
        stages,
    })
}

/// One solved chunk on its way to the part writer.
struct Part {
    first: u64,
    end: u64,
    results: Vec<pipeline::RunResult>,
    counters: crate::solver::Counters,
    failed: u64,
    rejected: u64,
}

/// Whether a failed run is a calibration candidate its pedestrian model refused.
fn refused(study: &Study, pipeline: &pipeline::Pipeline, r: &pipeline::RunResult) -> bool {
    study.spec.calibrate.is_some()
        && matches!(pipeline.run_cell(&r.run, "error"),
            Some(output::Value::Str(e)) if calibrate::refused_by_model(e))
}

/// The report of a `--resume` of a finished `keep: best` dataset: nothing solved, the
/// counts from the commit records of the slice.
fn finished_report(
    study: &Study,
    dir: &Path,
    range: std::ops::Range<u64>,
    start: Instant,
) -> RunReport {
    let records = dataset::readable(&keep::parts_dir(study, dir));
    let of_slice = || records.iter().filter(|c| range.contains(&c.first));
    RunReport {
        dir: dir.to_path_buf(),
        solved: 0,
        failed: of_slice().map(|c| c.failed).sum(),
        rejected: of_slice().map(|c| c.rejected).sum(),
        runs: range.end - range.start,
        wall_s: start.elapsed().as_secs_f64(),
        finalized: true,
        counters: crate::solver::Counters::default(),
        stages: work::Stages {
            load_s: study.load_s,
            ..work::Stages::default()
        },
    }
}

/// Write a solved chunk's parts (`series/`, `pedestrians/`, `runs/`, each durably and with its
/// checksum), then its commit record, which makes the chunk done.
fn write_part(
    study: &Study,
    dir: &Path,
    prov: &Provenance,
    (runs_schema, peds_schema): (&output::Schema, &output::Schema),
    part: Part,
) -> Result<(), String> {
    let io = |e: std::io::Error| format!("{}: {e}", dir.display());
    let mut runs = output::Columns::with_schema(runs_schema);
    let mut peds = output::Columns::with_schema(peds_schema);
    let mut series = Vec::new();
    for r in part.results {
        runs.push(r.run);
        r.pedestrians.into_iter().for_each(|p| peds.push(p));
        series.push(r.series);
    }
    let name = output::part_name(part.first);
    let mut files = Vec::new();
    let series_path = format!("series/{name}");
    let series_part = output::stream::write_series_part(&dir.join(&series_path), series, prov);
    if let Some(checksum) = series_part.map_err(io)? {
        files.push(output::ManifestFile {
            path: series_path,
            checksum,
        });
    }
    let mut write = |table: &str, t: &mut output::Columns, footer: &[(&str, String)]| {
        let path = format!("{table}/{name}");
        let checksum =
            output::write_batch(&dir.join(&path), &t.to_batch(), prov, footer).map_err(io)?;
        files.push(output::ManifestFile { path, checksum });
        Ok::<(), String>(())
    };
    write("pedestrians", &mut peds, &[])?;
    write(
        "runs",
        &mut runs,
        &[(work::FOOTER_KEY, work::footer_value(&part.counters))],
    )?;
    let record = dataset::ChunkRecord {
        first: part.first,
        runs: part.end - part.first,
        failed: part.failed,
        rejected: part.rejected,
        study_sha256: study.hash.clone(),
        files,
    };
    dataset::write_chunk(dir, &record).map_err(io)
}

impl RunReport {
    /// The stage times and counters of this process, as `--verbose` prints them.
    pub fn render_work(&self) -> String {
        let counters = self
            .counters
            .named()
            .iter()
            .map(|(n, c)| (n.to_string(), *c))
            .collect();
        work::render(&counters, &self.stages)
    }
}

/// Runs [first, end) of one part.
type Span = (u64, u64);

/// Check that `dir` holds every run of `study` exactly once, each chunk committed and its
/// files matching their checksums (but those of chunks starting in `checked`, which this
/// process wrote or verified just before), then write `summary.parquet` (streamed in run
/// order) and `manifest.json`, with the wall time since `start` and the process's `stages`;
/// returns them with the summary's own time added, and the failed runs counted from the rows.
pub fn finalize(
    study: &Study,
    dir: &Path,
    checked: &std::ops::Range<u64>,
    start: Instant,
    mut stages: work::Stages,
) -> Result<(work::Stages, u64), String> {
    let mut lap = work::Lap::start();
    let io = |e: std::io::Error| format!("{}: {e}", dir.display());
    let resume = format!(
        "  = help: `stride run {} -o {} --resume` re-solves what is missing or damaged",
        study.path.display(),
        dir.parent().unwrap_or(Path::new(".")).display()
    );
    let best = keep::keeps_best(study);
    let _finalizing = best.then(|| keep::lock_finalize(dir)).transpose()?;
    let parts = keep::parts_dir(study, dir);
    if keep::finished(study, dir) {
        // Finalized by another shard meanwhile, or merged again: its candidates are gone.
        keep::verify_finished(dir).map_err(|why| format!("{}/{why}\n{resume}", dir.display()))?;
        // A finish cut short after its manifest left its candidates: they may go now.
        keep::drop_candidates(&parts).map_err(io)?;
        let failed = dataset::readable(&parts).iter().map(|c| c.failed).sum();
        return Ok((stages, failed));
    }
    let records = dataset::committed(&parts).map_err(|e| format!("{e}\n{resume}"))?;
    let mut counters = std::collections::BTreeMap::new();
    let total = study.run_count();
    let mut next = 0u64;
    let metrics: Vec<String> = pipeline::Pipeline::new(study)
        .runs_schema()
        .iter()
        .map(|(n, _)| n.clone())
        .filter(|n| {
            n.starts_with("a_max_") || n.starts_with("a_rms_") || study.spec.derived.contains_key(n)
        })
        .collect();
    let mut summary = output::summary::SummaryBuilder::new(metrics);
    let mut failed = 0u64;
    let mut files = Vec::new();
    for record in &records {
        let first = record.first;
        if first != next {
            let (what, span) = if first > next {
                ("missing", (next, first))
            } else {
                ("duplicated (chunks overlap)", (first, next))
            };
            return Err(format!(
                "runs {}..{} are {what} in {} (is a shard still running or did it fail?)\n{resume}",
                span.0,
                span.1,
                dir.display()
            ));
        }
        if !checked.contains(&first) {
            dataset::verify(&parts, record, &study.hash)
                .map_err(|why| format!("{}/{why}\n{resume}", parts.display()))?;
        }
        let table = |t: &str| parts.join(t).join(output::part_name(first));
        let (kv, _) = output::footer(&table("runs")).map_err(io)?;
        if let Some((_, v)) = kv.iter().find(|(k, _)| k == work::FOOTER_KEY) {
            work::add_footer_value(v, &mut counters);
        }
        if best {
            // The candidates are summarised by the chosen rows alone, once they are chosen.
            failed += record.failed;
            next = first + record.runs;
            continue;
        }
        files.extend(record.files.iter().cloned());
        let key = |r: usize| group_key_of(study, first + r as u64);
        let (rows, not_ok) =
            summarise_part(&mut summary, &table("runs"), &table("pedestrians"), key).map_err(io)?;
        failed += not_ok;
        next = first + rows;
    }
    if next != total {
        return Err(format!(
            "runs {next}..{total} are missing in {} ({next} of {total} there): run the missing shards first\n{resume}",
            dir.display()
        ));
    }
    let recorded: std::collections::BTreeSet<&str> = records
        .iter()
        .flat_map(|r| r.files.iter().map(|f| f.path.as_str()))
        .collect();
    for t in TABLES {
        for (_, p) in output::part_files(&parts.join(t)).map_err(io)? {
            let rel = format!(
                "{t}/{}",
                p.file_name().and_then(|n| n.to_str()).unwrap_or_default()
            );
            if !recorded.contains(rel.as_str()) {
                return Err(format!(
                    "{}/{rel} belongs to no committed chunk (a write was interrupted)\n{resume}",
                    parts.display()
                ));
            }
        }
    }
    let prov = provenance(study);
    if best {
        keep::clear_tables(dir).map_err(io)?;
    }
    let calibration = calibrate::write(study, dir, &parts, &prov).map_err(io)?;
    if let Some(plans) = calibration.as_ref().and_then(|c| c.kept.as_ref()) {
        let table = |t: &str| dir.join(t).join(output::part_name(0));
        let key = |r: usize| group_key(study, &plans[r]);
        summarise_part(&mut summary, &table("runs"), &table("pedestrians"), key).map_err(io)?;
    }
    let checksum =
        output::write_parquet(&dir.join("summary.parquet"), &summary.finish(), &prov, &[])
            .map_err(io)?;
    files.insert(
        0,
        output::ManifestFile {
            path: "summary.parquet".into(),
            checksum,
        },
    );
    let runs = || output::read_dataset(&dir.join("runs"));
    if let Some(v) = verdicts::table(study, runs).map_err(io)? {
        let checksum =
            output::write_parquet(&dir.join(verdicts::FILE), &v, &prov, &[]).map_err(io)?;
        files.insert(
            1,
            output::ManifestFile {
                path: verdicts::FILE.into(),
                checksum,
            },
        );
    }
    if let Some(c) = &calibration {
        files.splice(1..1, c.files.iter().cloned());
    }
    lap.lap(&mut stages.summary_s);
    let manifest = output::Manifest {
        stride_version: prov.version.clone(),
        study: prov.study.clone(),
        study_file: study.path.display().to_string(),
        study_sha256: prov.study_hash.clone(),
        seed: prov.seed,
        runs: total,
        failed,
        wall_time_s: start.elapsed().as_secs_f64(),
        peak_rss_mb: output::peak_rss_mb(),
        cpu_time_s: output::cpu_time_s(),
        counters,
        stage_seconds: stages
            .named()
            .iter()
            .map(|(n, s)| (n.to_string(), *s))
            .collect(),
        files,
        solvers: manifest_solvers(study),
        calibration: calibration.map(|c| c.counts),
    };
    output::write_manifest(dir, &manifest).map_err(io)?;
    if best {
        // The manifest commits the chosen rows: the candidates' parts may go.
        keep::drop_candidates(&parts).map_err(io)?;
    }
    Ok((stages, failed))
}

/// Add the runs of the part `runs` (and their walkers, in the part `peds`) to `summary`, row
/// r in group `key(r)`; returns the rows and those not `ok`.
fn summarise_part(
    summary: &mut output::summary::SummaryBuilder,
    runs: &Path,
    peds: &Path,
    key: impl Fn(usize) -> output::Row,
) -> std::io::Result<(u64, u64)> {
    let mut wanted = vec!["run_id", "status", "uk_na_limit"];
    wanted.extend(summary.run_metrics().iter().map(String::as_str));
    let t = output::read_parquet_columns(runs, Some(&wanted))?;
    let mut wanted = vec!["run_id"];
    wanted.extend(output::summary::PEDESTRIAN_METRICS);
    let peds = output::read_parquet_columns(peds, Some(&wanted))?;
    let (run_ids, ped_ids) = (t.column("run_id"), peds.column("run_id"));
    let ped_metrics = output::summary::PEDESTRIAN_METRICS.map(|m| peds.column(m));
    let run_metrics: Vec<_> = summary.run_metrics().iter().map(|m| t.column(m)).collect();
    let (status, uk_na_limit) = (t.column("status"), t.column("uk_na_limit"));
    let number = |c: Option<&[Option<output::Value>]>, r: usize| {
        c.and_then(|c| c[r].as_ref())
            .and_then(output::Value::as_f64)
    };
    let (mut p, mut failed) = (0, 0);
    for r in 0..t.len() {
        let ok = matches!(status.map(|c| &c[r]), Some(Some(output::Value::Str(s))) if s == "ok");
        failed += u64::from(!ok);
        let values = run_metrics.iter().map(|c| number(*c, r));
        let limit = number(uk_na_limit, r);
        summary.push(key(r), ok, values, limit);
        let id = run_ids.map(|c| &c[r]);
        while p < peds.len() && ped_ids.map(|c| &c[p]) == id {
            summary.push_pedestrian(ped_metrics.map(|c| number(c, p)));
            p += 1;
        }
    }
    Ok((t.len() as u64, failed))
}

/// Each scenario's scheme and step for the manifest (what `validate` prints).
fn manifest_solvers(study: &Study) -> Vec<output::ManifestSolver> {
    study
        .plans
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let scenario = p.name.clone();
            use crate::study::names::Named;
            match crate::study::build::first_run_choice(study, i) {
                Ok(Ok(c)) => output::ManifestSolver {
                    scenario,
                    scheme: Some(c.scheme.name().to_string()),
                    dt_s: Some(c.dt_s),
                    dt_from: Some(c.dt_from().to_string()),
                    expected_error: c.expected_error,
                    note: None,
                },
                Ok(Err(why)) => output::ManifestSolver {
                    scenario,
                    note: Some(why.to_string()),
                    ..Default::default()
                },
                Err(e) => output::ManifestSolver {
                    scenario,
                    note: Some(format!("the run fails: {e}")),
                    ..Default::default()
                },
            }
        })
        .collect()
}

/// The summary group of a run: scenario, case and grid coordinates (samples pooled).
fn group_key(study: &Study, plan: &crate::study::RunPlan) -> output::Row {
    let sp = &study.plans[plan.scenario];
    let mut key = scenario_key(sp);
    if let (Some(c), Some(cases)) = (plan.case, &study.cases) {
        key.push((
            "case_label".into(),
            output::Value::Str(cases.labels[c].clone()),
        ));
    }
    for (slot, cell) in study.inputs(plan) {
        if sp.axes.contains(&slot) {
            key.push((study.slots[slot].path.clone(), cell_value(&cell)));
        }
    }
    key
}

/// [`group_key`] of run `index`, without planning the run again (its draws are a fifth of the
/// summary's time) when its scenario has no grid axis and no case: then the scenario alone.
fn group_key_of(study: &Study, index: u64) -> output::Row {
    match study.plans.iter().rfind(|p| p.first_run <= index) {
        Some(sp) if sp.axes.is_empty() && !sp.uses_cases => scenario_key(sp),
        _ => group_key(study, &study.plan(index)),
    }
}

/// The first entry of every summary group's key: its scenario.
fn scenario_key(sp: &crate::study::ScenarioPlan) -> output::Row {
    vec![("scenario".into(), output::Value::Str(sp.name.clone()))]
}

/// Progress: a bar with rate and ETA on a terminal, periodic log lines otherwise.
struct Progress {
    bar: Option<ProgressBar>,
    done: AtomicU64,
    start: Instant,
}

impl Progress {
    fn new(total: u64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = ProgressBar::new(total);
            b.set_style(
                ProgressStyle::with_template("{bar:40} {pos}/{len} runs  {per_sec}  ETA {eta}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            b
        });
        Progress {
            bar,
            done: AtomicU64::new(0),
            start: Instant::now(),
        }
    }

    fn tick(&self) {
        self.done.fetch_add(1, Ordering::Relaxed);
        if let Some(b) = &self.bar {
            b.inc(1);
        }
    }

    fn log_chunk(&self, done_in_shard: u64, of: u64) {
        if self.bar.is_none() {
            let n = self.done.load(Ordering::Relaxed);
            let rate = n as f64 / self.start.elapsed().as_secs_f64().max(1e-9);
            tracing::info!("{done_in_shard}/{of} runs, {rate:.0} runs/s");
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// Provenance of a study's outputs.
pub fn provenance(study: &Study) -> Provenance {
    Provenance {
        version: env!("CARGO_PKG_VERSION").to_string(),
        study: study.spec.study.value.clone(),
        study_hash: study.hash.clone(),
        seed: study.spec.seed,
        study_file: study.path.display().to_string(),
    }
}

fn load(path: &Path) -> Result<Study, String> {
    Study::load(path).map_err(|e| e.to_string())
}

/// `stride validate`: parse and check, print scenarios and run counts.
pub fn cli_validate(path: &Path) -> Result<u8, String> {
    let study = load(path)?;
    outln!(
        "{}: ok — study `{}`, {} run(s)",
        path.display(),
        study.spec.study.value,
        study.run_count()
    );
    for (i, p) in study.plans.iter().enumerate() {
        let names = |slots: &[usize]| -> Vec<&str> {
            slots
                .iter()
                .map(|&a| study.slots[a].path.as_str())
                .collect()
        };
        let mut line = format!("  scenario {:<24} {:>8} run(s)", p.name, p.runs);
        for (what, list) in [
            ("grid", names(&p.axes)),
            ("random", names(&p.random)),
            ("expr", names(&p.exprs)),
        ] {
            if !list.is_empty() {
                line += &format!("  {what}: {}", list.join(", "));
            }
        }
        if p.uses_cases {
            let n = study.cases.as_ref().map_or(0, |c| c.labels.len());
            line += &format!("  cases: {n}");
        }
        outln!("{line}");
        match crate::study::build::first_run_solver(&study, i) {
            Ok((solver, warning)) => {
                outln!("    solver (run {}): {solver}", p.first_run);
                if let Some(w) = warning {
                    outln!("    warning: {w}");
                }
            }
            Err(e) => outln!("    solver (run {}): the run fails: {e}", p.first_run),
        }
        for c in &study.copulas {
            if c.slots.iter().any(|s| p.random.contains(s)) {
                outln!("    correlated: {}", names(&c.slots).join(", "));
            }
        }
    }
    Ok(0)
}

/// `stride expand`: print the run table without solving.
pub fn cli_expand(path: &Path, limit: u64) -> Result<u8, String> {
    use std::io::Write;
    let study = load(path)?;
    let n = study.run_count();
    let mut out = std::io::BufWriter::new(stdout::Stdout);
    let mut write = || -> std::io::Result<()> {
        writeln!(out, "run_id\tscenario\tcase\tsample\tinputs")?;
        for i in 0..n.min(limit) {
            let plan = study.plan(i);
            let inputs: Vec<String> = study
                .inputs(&plan)
                .into_iter()
                .map(|(s, c)| format!("{}={}", study.slots[s].path, c))
                .collect();
            let case = plan.case.map_or(String::new(), |c| {
                study
                    .cases
                    .as_ref()
                    .map_or(c.to_string(), |cs| cs.labels[c].clone())
            });
            writeln!(
                out,
                "{}\t{}\t{}\t{}\t{}",
                plan.id_hex(),
                study.plans[plan.scenario].name,
                case,
                plan.sample,
                inputs.join(" ")
            )?;
        }
        if n > limit {
            writeln!(out, "... {} more (use --limit)", n - limit)?;
        }
        out.flush()
    };
    match write() {
        // `stride expand … | head` closes the pipe early: not an error.
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.to_string()),
        _ => Ok(0),
    }
}

/// `stride run`; `on_complete` gets the dataset folder once the study is complete (`--report`
/// writes the report there: a hook, so `run` knows nothing of the modules reading datasets).
pub fn cli_run(
    path: &Path,
    opts: &RunOptions,
    on_complete: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<u8, String> {
    let study = load(path)?;
    for (i, p) in study.plans.iter().enumerate() {
        if let Ok((_, Some(w))) = crate::study::build::first_run_solver(&study, i) {
            tracing::warn!("scenario `{}`: {w}", p.name);
        }
    }
    let report = run_study(&study, opts)?;
    // A calibration's candidates refused by their model are the method at work, not failures.
    let rejected = match study.spec.calibrate {
        Some(_) => format!("{} rejected by their model, ", report.rejected),
        None => String::new(),
    };
    outln!(
        "{}: {} run(s) of {} solved in {:.2} s ({:.0} runs/s), {rejected}{} failed → {}{}",
        study.spec.study.value,
        report.solved,
        report.runs,
        report.wall_s,
        report.solved as f64 / report.wall_s.max(1e-9),
        report.failed - report.rejected,
        report.dir.display(),
        if report.finalized {
            String::new()
        } else {
            format!(
                "  (shard {} done; `stride merge {}` when all shards are)",
                opts.shard,
                report.dir.display()
            )
        }
    );
    print_verdicts(&report.dir)?;
    if report.finalized
        && let Some(text) = calibrate::render(&study, &report.dir).map_err(|e| e.to_string())?
    {
        out!("{text}");
    }
    if opts.verbose {
        eprint!("{}", report.render_work());
    }
    if report.finalized {
        on_complete(&report.dir)?;
    }
    let failed = match calibrate::run_errors(&study, &report).map_err(|e| e.to_string())? {
        Some(errors) => errors,
        None => report.failed,
    };
    Ok(u8::from(failed > 0))
}

/// `stride merge DIR`: after sharded runs, verify every chunk and write summary and manifest.
pub fn cli_merge(dir: &Path, study_file: Option<&Path>) -> Result<u8, String> {
    let version = dataset::read_version(dir)?.ok_or_else(|| {
        format!(
            "{} holds no stride dataset (no {}/study.json): give the folder `stride run` wrote, e.g. results/<study>",
            dir.display(),
            dataset::META
        )
    })?;
    let file = study_file.map_or_else(|| PathBuf::from(&version.study_file), Path::to_path_buf);
    let study = load(&file)?;
    if study.hash != version.study_sha256 {
        return Err(dataset::refuse_other(dir, &study, &version));
    }
    // Refused at once while a shard still writes.
    let _lock = dataset::lock_slice(dir, &(0..study.run_count()))?;
    let start = Instant::now();
    let stages = work::Stages {
        load_s: study.load_s,
        ..work::Stages::default()
    };
    finalize(&study, dir, &(0..0), start, stages)?;
    outln!(
        "{}: merged {} run(s) → {}",
        study.spec.study.value,
        study.run_count(),
        dir.display()
    );
    Ok(0)
}

/// `stride check`.
pub fn cli_check(paths: &[PathBuf], opts: &RunOptions) -> Result<u8, String> {
    let paths: Vec<PathBuf> = if paths.is_empty() {
        let mut v: Vec<PathBuf> = std::fs::read_dir("studies")
            .map_err(|e| format!("no study given and cannot read ./studies: {e}"))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "yaml" || x == "yml"))
            .collect();
        v.sort();
        v
    } else {
        paths.to_vec()
    };
    let mut missed = 0;
    for p in &paths {
        let study = load(p)?;
        let report = run_study(&study, opts)?;
        let runs = output::read_dataset(&report.dir.join("runs")).map_err(|e| e.to_string())?;
        let peds =
            output::read_dataset(&report.dir.join("pedestrians")).map_err(|e| e.to_string())?;
        let mut rows = check::compare(&study, &runs, &peds);
        calibrate::fill_checks(&study, &report.dir, &mut rows).map_err(|e| e.to_string())?;
        out!("{}", check::render(&study, &rows));
        if let Some(text) = calibrate::render(&study, &report.dir).map_err(|e| e.to_string())? {
            out!("{text}");
        }
        let errors = calibrate::run_errors(&study, &report).map_err(|e| e.to_string())?;
        missed += errors.map_or(0, |e| usize::from(e > 0));
        print_verdicts(&report.dir)?;
        if opts.verbose {
            eprint!("{}", report.render_work());
        }
        missed += rows.iter().filter(|r| !r.pass).count();
    }
    Ok(u8::from(missed > 0))
}

/// An input cell as an output value.
pub fn cell_value(c: &Cell) -> output::Value {
    match c {
        Cell::Num(v) => output::Value::F64(*v),
        Cell::Str(s) => output::Value::Str(s.clone()),
    }
}

/// The verdict table of a dataset with guideline runs, on stdout (nothing without one).
fn print_verdicts(dir: &Path) -> Result<(), String> {
    let path = dir.join(verdicts::FILE);
    if path.is_file() {
        let t = output::read_parquet(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        out!("{}", verdicts::render(&t));
    }
    Ok(())
}

//! The batch runner: expands a study into runs, solves them in parallel with rayon, and
//! streams the outputs in run order, a chunk of runs per part file, so results do not depend
//! on the thread count, memory stays flat, and an interrupted study resumes where it stopped.
//!
//! Part files are named by the index of their first run (`part-000000004096.parquet`): a
//! dataset folder read in name order is in run order whatever the shards were. A chunk is done
//! when its `runs/` part exists (written last, under a temporary name then renamed).

pub mod check;
pub mod pipeline;
mod shard;
pub mod work;

pub use shard::Shard;

use crate::output::{self, Provenance, Table};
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

const TABLES: [&str; 3] = ["runs", "pedestrians", "series"];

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
    /// Keep the complete parts of an interrupted run and solve only the rest.
    pub resume: bool,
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
/// manifest.
pub fn run_study(study: &Study, opts: &RunOptions) -> Result<RunReport, String> {
    let start = Instant::now();
    let dir = opts.out.join(&study.spec.study.value);
    let io = |e: std::io::Error| format!("cannot write outputs in {}: {e}", dir.display());
    let total = study.run_count();
    let range = opts.shard.range(total);
    let chunk = chunk_runs(opts.series || study.spec.scenarios.iter().any(|s| s.record));
    for t in TABLES {
        output::remove_temporaries(&dir.join(t)).map_err(io)?;
    }
    let existing: Vec<(u64, PathBuf)> = output::part_files(&dir.join("runs"))
        .map_err(io)?
        .into_iter()
        .filter(|(f, _)| range.contains(f))
        .collect();
    let mut done = std::collections::BTreeMap::new();
    if opts.resume {
        for (first, path) in &existing {
            let (kv, rows) = output::footer(path).map_err(io)?;
            let hash = kv
                .iter()
                .find(|(k, _)| k == "stride.study_sha256")
                .map(|(_, v)| v.as_str());
            if hash != Some(study.hash.as_str()) {
                return Err(format!(
                    "cannot resume: {} was written from a different study file (the study changed since).\n  = help: run again without --resume to start over",
                    path.display()
                ));
            }
            done.insert(*first, rows);
        }
    } else {
        for t in TABLES {
            for (first, path) in output::part_files(&dir.join(t)).map_err(io)? {
                if range.contains(&first) {
                    std::fs::remove_file(path).map_err(io)?;
                }
            }
        }
        for f in ["summary.parquet", "manifest.json"] {
            let _ = std::fs::remove_file(dir.join(f));
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or(0))
        .build()
        .map_err(|e| e.to_string())?;
    let (chunks, kept): (Vec<Span>, Vec<Span>) = (range.start..range.end)
        .step_by(chunk as usize)
        .map(|a| (a, (a + chunk).min(range.end)))
        .partition(|(a, b)| done.get(a) != Some(&(b - a)));
    let kept_parts = kept
        .iter()
        .map(|(a, _)| dir.join("runs").join(output::part_name(*a)));
    let mut failed = count_failed(kept_parts).map_err(io)?;
    let todo: u64 = chunks.iter().map(|(a, b)| b - a).sum();
    tracing::info!(study = %study.spec.study.value, runs = total, shard = %opts.shard, todo, "running");
    let progress = Progress::new(todo);
    let prov = provenance(study);
    let runs_schema = pipeline::runs_schema(study);
    let peds_schema = pipeline::pedestrians_schema();
    let series_dir = dir.join("series");
    let mut counters = crate::solver::Counters::default();
    let mut stages = work::Stages {
        load_s: study.load_s,
        ..work::Stages::default()
    };
    for (a, b) in chunks {
        let results: Vec<pipeline::RunResult> = pool.install(|| {
            (a..b)
                .into_par_iter()
                .map(|i| {
                    let r = pipeline::execute(study, &study.plan(i), opts.series, &series_dir);
                    progress.tick();
                    r
                })
                .collect()
        });
        let mut runs = Table::with_schema(&runs_schema);
        let mut peds = Table::with_schema(&peds_schema);
        let mut series = Vec::new();
        let mut part_counters = crate::solver::Counters::default();
        for r in results {
            failed += u64::from(!r.ok);
            part_counters.add(&r.counters);
            stages.add(&r.stages);
            runs.push(r.run);
            r.pedestrians.into_iter().for_each(|p| peds.push(p));
            series.push(r.series);
        }
        counters.add(&part_counters);
        let mut lap = work::Lap::start();
        let name = output::part_name(a);
        output::stream::write_series_part(&series_dir.join(&name), series, &prov).map_err(io)?;
        output::write_parquet(&dir.join("pedestrians").join(&name), &peds, &prov, &[])
            .map_err(io)?;
        let footer = [(work::FOOTER_KEY, work::footer_value(&part_counters))];
        output::write_parquet(&dir.join("runs").join(&name), &runs, &prov, &footer).map_err(io)?;
        lap.lap(&mut stages.write_s);
        progress.log_chunk(b - range.start, range.end - range.start);
    }
    progress.finish();
    let complete = output::part_files(&dir.join("runs"))
        .map_err(io)?
        .iter()
        .map(|(_, p)| output::footer(p).map(|f| f.1))
        .sum::<std::io::Result<u64>>()
        .map_err(io)?
        == total;
    if complete {
        stages = finalize(study, &dir, start, stages)?;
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
        dir,
        solved: todo,
        failed,
        runs: range.end - range.start,
        wall_s,
        finalized: complete,
        counters,
        stages,
    })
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

/// Failed runs in the complete `runs/` parts `parts` (kept from before a resume).
fn count_failed(parts: impl Iterator<Item = PathBuf>) -> std::io::Result<u64> {
    let mut failed = 0;
    for path in parts {
        let t = output::read_parquet(&path)?;
        if let Some(col) = t.column("status") {
            failed += col
                .iter()
                .filter(|v| !matches!(v, Some(output::Value::Str(s)) if s == "ok"))
                .count() as u64;
        }
    }
    Ok(failed)
}

/// Check that `dir` holds every run of `study` exactly once, then write `summary.parquet`
/// (streamed in run order) and `manifest.json`, with the wall time since `start` and the
/// process's `stages`; returns them with the summary's own time added.
pub fn finalize(
    study: &Study,
    dir: &Path,
    start: Instant,
    mut stages: work::Stages,
) -> Result<work::Stages, String> {
    let mut lap = work::Lap::start();
    let io = |e: std::io::Error| format!("{}: {e}", dir.display());
    let mut counters = std::collections::BTreeMap::new();
    let total = study.run_count();
    let mut next = 0u64;
    let metrics: Vec<String> = pipeline::runs_schema(study)
        .into_iter()
        .map(|(n, _)| n)
        .filter(|n| n.starts_with("a_max_") || n.starts_with("a_rms_"))
        .collect();
    let mut summary = output::summary::SummaryBuilder::new(metrics);
    let mut failed = 0u64;
    for (first, path) in output::part_files(&dir.join("runs")).map_err(io)? {
        let (kv, _) = output::footer(&path).map_err(io)?;
        if let Some((_, v)) = kv.iter().find(|(k, _)| k == work::FOOTER_KEY) {
            work::add_footer_value(v, &mut counters);
        }
        if !kv
            .iter()
            .any(|(k, v)| k == "stride.study_sha256" && *v == study.hash)
        {
            return Err(format!(
                "{} was written from a different study file",
                path.display()
            ));
        }
        if first != next {
            return Err(format!(
                "runs {next}..{first} are missing or duplicated in {} (is a shard still running or did it fail?)",
                dir.display()
            ));
        }
        let t = output::read_parquet(&path).map_err(io)?;
        let peds_path = dir.join("pedestrians").join(output::part_name(first));
        let peds = if peds_path.exists() {
            output::read_parquet(&peds_path).map_err(io)?
        } else {
            output::Table::default()
        };
        let (run_ids, ped_ids) = (t.column("run_id"), peds.column("run_id"));
        let ped_metrics = output::summary::PEDESTRIAN_METRICS.map(|m| peds.column(m));
        let mut p = 0;
        for r in 0..t.len() {
            let row = t.row(r);
            if !matches!(row.iter().find(|(n, _)| n == "status"), Some((_, output::Value::Str(s))) if s == "ok")
            {
                failed += 1;
            }
            summary.push(group_key(study, first + r as u64), &row);
            let id = run_ids.map(|c| &c[r]);
            while p < peds.len() && ped_ids.map(|c| &c[p]) == id {
                summary.push_pedestrian(ped_metrics.map(|c| {
                    c.and_then(|c| c[p].as_ref())
                        .and_then(output::Value::as_f64)
                }));
                p += 1;
            }
        }
        next = first + t.len() as u64;
    }
    if next != total {
        return Err(format!(
            "{} holds {next} of {total} runs: run the missing shards (or --resume) first",
            dir.display()
        ));
    }
    let prov = provenance(study);
    output::write_parquet(&dir.join("summary.parquet"), &summary.finish(), &prov, &[])
        .map_err(io)?;
    let mut files = vec!["summary.parquet".to_string()];
    for t in TABLES {
        for (_, p) in output::part_files(&dir.join(t)).map_err(io)? {
            files.push(format!(
                "{t}/{}",
                p.file_name().and_then(|n| n.to_str()).unwrap_or_default()
            ));
        }
    }
    files.push("manifest.json".into());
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
        counters,
        stage_seconds: stages
            .named()
            .iter()
            .map(|(n, s)| (n.to_string(), *s))
            .collect(),
        files,
    };
    output::write_manifest(dir, &manifest).map_err(io)?;
    Ok(stages)
}

/// The summary group of run `index`: scenario, case and grid coordinates (samples pooled).
fn group_key(study: &Study, index: u64) -> output::Row {
    let plan = study.plan(index);
    let sp = &study.plans[plan.scenario];
    let mut key: output::Row = vec![("scenario".into(), output::Value::Str(sp.name.clone()))];
    if let (Some(c), Some(cases)) = (plan.case, &study.cases) {
        key.push((
            "case_label".into(),
            output::Value::Str(cases.labels[c].clone()),
        ));
    }
    for (slot, cell) in study.inputs(&plan) {
        if sp.axes.contains(&slot) {
            key.push((study.slots[slot].path.clone(), cell_value(&cell)));
        }
    }
    key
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
    println!(
        "{}: ok — study `{}`, {} run(s)",
        path.display(),
        study.spec.study.value,
        study.run_count()
    );
    for p in &study.plans {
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
        println!("{line}");
        for c in &study.copulas {
            if c.slots.iter().any(|s| p.random.contains(s)) {
                println!("    correlated: {}", names(&c.slots).join(", "));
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
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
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

/// `stride run`.
pub fn cli_run(path: &Path, opts: &RunOptions) -> Result<u8, String> {
    let study = load(path)?;
    let report = run_study(&study, opts)?;
    println!(
        "{}: {} run(s) of {} solved in {:.2} s ({:.0} runs/s), {} failed → {}{}",
        study.spec.study.value,
        report.solved,
        report.runs,
        report.wall_s,
        report.solved as f64 / report.wall_s.max(1e-9),
        report.failed,
        report.dir.display(),
        if report.finalized {
            ""
        } else {
            "  (shard done; `stride merge` when all shards are)"
        }
    );
    if opts.verbose {
        eprint!("{}", report.render_work());
    }
    Ok(u8::from(report.failed > 0))
}

/// `stride merge DIR`: after sharded runs, check the parts and write summary and manifest.
pub fn cli_merge(dir: &Path, study_file: Option<&Path>) -> Result<u8, String> {
    let first = output::part_files(&dir.join("runs"))
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .into_iter()
        .next()
        .ok_or_else(|| format!("{} has no runs/part-*.parquet", dir.display()))?;
    let (kv, _) = output::footer(&first.1).map_err(|e| e.to_string())?;
    let file = match study_file {
        Some(p) => p.to_path_buf(),
        None => PathBuf::from(
            kv.iter()
                .find(|(k, _)| k == "stride.study_file")
                .map(|(_, v)| v.clone())
                .ok_or("parts do not name their study file: pass --study")?,
        ),
    };
    let study = load(&file)?;
    let start = Instant::now();
    let stages = work::Stages {
        load_s: study.load_s,
        ..work::Stages::default()
    };
    finalize(&study, dir, start, stages)?;
    println!(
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
        let rows = check::compare(&study, &runs, &peds);
        print!("{}", check::render(&study, &rows));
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

//! The batch runner: expands a study into runs, solves them in parallel with rayon, and
//! writes the outputs in run order (so results do not depend on the thread count).

pub mod check;
pub mod pipeline;

use crate::output::{self, Provenance, Table};
use crate::study::Study;
use crate::study::located::StudyError;
use crate::study::param::Cell;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Set up `tracing` logs from `RUST_LOG` (default: warnings), on stderr.
pub fn init_logging() {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn"));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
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
}

/// What a finished study run wrote.
#[derive(Clone, Debug)]
pub struct RunReport {
    /// `<out>/<study>/`.
    pub dir: PathBuf,
    /// Runs solved.
    pub runs: u64,
    /// Runs whose status is not `ok`.
    pub failed: u64,
    /// Wall time, s.
    pub wall_s: f64,
    /// The runs table (also written to `runs/part-00000.parquet`).
    pub runs_table: Table,
    /// The pedestrians table.
    pub pedestrians_table: Table,
}

/// Run every run of `study` and write its outputs.
pub fn run_study(study: &Study, opts: &RunOptions) -> Result<RunReport, String> {
    let start = Instant::now();
    let dir = opts.out.join(&study.spec.study.value);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or(0))
        .build()
        .map_err(|e| e.to_string())?;
    let n = study.run_count();
    tracing::info!(study = %study.spec.study.value, runs = n, "running");
    let results: Vec<pipeline::RunResult> = pool.install(|| {
        (0..n)
            .into_par_iter()
            .map(|i| pipeline::execute(study, &study.plan(i), opts.series))
            .collect()
    });
    let mut runs_table = Table::default();
    let mut peds = Table::default();
    let mut series = Table::default();
    let mut failed = 0;
    for r in results {
        if !r.ok {
            failed += 1;
        }
        runs_table.push(r.run);
        for p in r.pedestrians {
            peds.push(p);
        }
        for s in r.series {
            series.push(s);
        }
    }
    let prov = provenance(study);
    let io = |e: std::io::Error| format!("cannot write outputs in {}: {e}", dir.display());
    let mut files = Vec::new();
    for (name, table) in [("runs", &runs_table), ("pedestrians", &peds), ("series", &series)] {
        if name == "series" && table.is_empty() {
            continue;
        }
        let rel = format!("{name}/part-00000.parquet");
        output::write_parquet(&dir.join(&rel), table, &prov).map_err(io)?;
        files.push(rel);
    }
    let wall_s = start.elapsed().as_secs_f64();
    files.push("manifest.json".into());
    let manifest = output::Manifest {
        stride_version: prov.version.clone(),
        study: prov.study.clone(),
        study_file: study.path.display().to_string(),
        study_sha256: prov.study_hash.clone(),
        seed: prov.seed,
        runs: n,
        failed,
        wall_time_s: wall_s,
        files,
    };
    output::write_manifest(&dir, &manifest).map_err(io)?;
    Ok(RunReport {
        dir,
        runs: n,
        failed,
        wall_s,
        runs_table,
        pedestrians_table: peds,
    })
}

/// Provenance of a study's outputs.
pub fn provenance(study: &Study) -> Provenance {
    Provenance {
        version: env!("CARGO_PKG_VERSION").to_string(),
        study: study.spec.study.value.clone(),
        study_hash: study.hash.clone(),
        seed: study.spec.seed,
    }
}

fn load(path: &Path) -> Result<Study, String> {
    Study::load(path).map_err(|e: StudyError| e.to_string())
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
        let axes: Vec<String> = p.axes.iter().map(|&a| study.slots[a].path.clone()).collect();
        println!(
            "  scenario {:<24} {:>8} run(s){}{}",
            p.name,
            p.runs,
            if axes.is_empty() {
                String::new()
            } else {
                format!("  grid: {}", axes.join(", "))
            },
            if p.uses_cases {
                format!("  cases: {}", study.cases.as_ref().map_or(0, |c| c.labels.len()))
            } else {
                String::new()
            }
        );
    }
    Ok(0)
}

/// `stride expand`: print the run table without solving.
pub fn cli_expand(path: &Path, limit: u64) -> Result<u8, String> {
    let study = load(path)?;
    let n = study.run_count();
    println!("run_id\tscenario\tcase\tsample\tinputs");
    for i in 0..n.min(limit) {
        let plan = study.plan(i);
        let inputs: Vec<String> = study
            .inputs(&plan)
            .into_iter()
            .map(|(s, c)| format!("{}={}", study.slots[s].path, c))
            .collect();
        let case = plan.case.map_or(String::new(), |c| {
            study.cases.as_ref().map_or(c.to_string(), |cs| cs.labels[c].clone())
        });
        println!(
            "{}\t{}\t{}\t{}\t{}",
            plan.id_hex(),
            study.plans[plan.scenario].name,
            case,
            plan.sample,
            inputs.join(" ")
        );
    }
    if n > limit {
        println!("... {} more (use --limit)", n - limit);
    }
    Ok(0)
}

/// `stride run`.
pub fn cli_run(path: &Path, out: &Path, threads: Option<usize>, series: bool) -> Result<u8, String> {
    let study = load(path)?;
    let report = run_study(
        &study,
        &RunOptions {
            out: out.to_path_buf(),
            threads,
            series,
        },
    )?;
    println!(
        "{}: {} run(s) in {:.2} s, {} failed → {}",
        study.spec.study.value,
        report.runs,
        report.wall_s,
        report.failed,
        report.dir.display()
    );
    Ok(u8::from(report.failed > 0))
}

/// `stride check`.
pub fn cli_check(paths: &[PathBuf], out: &Path, threads: Option<usize>) -> Result<u8, String> {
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
        let report = run_study(
            &study,
            &RunOptions {
                out: out.to_path_buf(),
                threads,
                series: false,
            },
        )?;
        let rows = check::compare(&study, &report);
        print!("{}", check::render(&study, &rows));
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

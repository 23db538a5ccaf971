//! Calibration benchmark (issue 11 item 6), run with `cargo bench --bench calibration`; writes
//! a report to `target/stride-bench-calibration.md`:
//! - the shipped TS1 BM1 calibration (`studies/ts1-calibration-bm1.yaml`: 34 Table A.1 rows ×
//!   5 000 Monte Carlo candidates, 20 s walks), the whole `stride run` on 2 threads (target
//!   < 2 minutes): wall time, runs/s, the rows matched and each stage's share of the time;
//! - its optimiser variant (`studies/ts1-calibration-bm1-nelder-mead.yaml`), the same way:
//!   the runs it used (Monte Carlo stage and optimiser) against the matched rows.
//!
//! `STRIDE_BENCH_CALIBRATION_SAMPLES` sets the Monte Carlo study's candidates per row (e.g.
//! 500) on a slow machine.

mod support;

use std::path::{Path, PathBuf};

/// What one `stride run` of a calibration took and gave.
struct Ran {
    wall_s: f64,
    counts: serde_json::Value,
    stages: Vec<(String, f64)>,
}

fn run(study: &Path, out: &Path) -> Ran {
    let support::Finished {
        wall_s,
        manifest: m,
        ..
    } = support::stride_run(study, out, 2);
    let stages = m["stage_seconds"]
        .as_object()
        .map(|o| {
            o.iter()
                .map(|(n, s)| (n.clone(), s.as_f64().unwrap_or(0.0)))
                .collect()
        })
        .unwrap_or_default();
    Ran {
        wall_s,
        counts: m["calibration"].clone(),
        stages,
    }
}

/// A shipped study copied beside its cases with `edit` applied.
fn study(dir: &Path, name: &str, edit: impl FnOnce(String) -> String) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies");
    std::fs::create_dir_all(dir.join("cases")).unwrap();
    let cases = "cases/table_a1_ts1.csv";
    std::fs::copy(root.join(cases), dir.join(cases)).unwrap();
    let text = edit(std::fs::read_to_string(root.join(name)).unwrap());
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn section(title: &str, r: &Ran) -> String {
    let c = &r.counts;
    let runs = c["candidates"].as_u64().unwrap_or(0);
    let mut out = format!(
        "\n## {title}\n\n| measure | value |\n|---|---|\n\
         | wall time, 2 threads (whole `stride run`) | {:.1} s |\n\
         | candidate runs | {runs} (optimiser {}) |\n\
         | throughput | {:.0} runs/s |\n\
         | rows matched | {} of {} |\n\
         | valid / rejected / run errors | {} / {} / {} |\n\
         \n| stage | s | share |\n|---|---|---|\n",
        r.wall_s,
        c["optimiser_runs"],
        runs as f64 / r.wall_s,
        c["matched"],
        c["rows"],
        c["valid"],
        c["rejected"],
        c["run_errors"],
    );
    let total: f64 = r.stages.iter().map(|(_, s)| s).sum();
    for (name, s) in &r.stages {
        out += &format!("| {name} | {s:.2} | {:.1} % |\n", 100.0 * s / total);
    }
    out
}

fn main() {
    let dir = std::env::temp_dir().join(format!("stride-bench-calibration-{}", std::process::id()));
    let samples = std::env::var("STRIDE_BENCH_CALIBRATION_SAMPLES").ok();
    let mc = study(&dir, "ts1-calibration-bm1.yaml", |t| match &samples {
        Some(n) => t.replace("samples: 5000", &format!("samples: {n}")),
        None => t,
    });
    let nm = study(&dir, "ts1-calibration-bm1-nelder-mead.yaml", |t| t);
    let a = run(&mc, &dir.join("out-mc"));
    let b = run(&nm, &dir.join("out-nm"));
    let cores = std::thread::available_parallelism().map_or(1, |p| p.get());
    let report = format!(
        "# stride calibration benchmark\n\nMachine cores: {cores}; target: the Monte Carlo study in under 120 s.\n{}{}",
        section("TS1 BM1, Monte Carlo (34 rows × 5 000 candidates)", &a),
        section("TS1 BM1, Nelder–Mead", &b),
    );
    print!("{report}");
    let target = Path::new(env!("CARGO_MANIFEST_DIR")).join("target");
    let _ = std::fs::create_dir_all(&target);
    let _ = std::fs::write(target.join("stride-bench-calibration.md"), &report);
    let _ = std::fs::remove_dir_all(&dir);
}

//! Runner benchmarks, run with `cargo bench --bench runner`; writes a report to
//! `target/stride-bench-runner.md`:
//! - scale: a 1 000 000-run study of a cheap model (MF on a short one-mode bridge): runs/s and
//!   the peak resident memory of `stride run` (target < 300 MB);
//! - parallel speed-up: a solver-bound study (600 Aberfeldy SMD crossings) with 1 and 2
//!   threads, alternated three times in the same session, best of each (target ≥ 1.8×);
//! - the million crossings: 1 000 000 seeded Aberfeldy SMD crossings (random step frequency and
//!   mass) with the default solver settings, the whole `stride run` on all cores (target < 60 s),
//!   with its runs/s, peak RSS and written size;
//! - for the cheap and the crossings study, each stage's share of the time and its µs per run
//!   (the manifest's `stage_seconds`: load, build, solve, metrics, rows, write, summary), so a
//!   stage other than the solve that grows with the run count shows; and the CPU time (the
//!   manifest's `cpu_time_s`) beside the wall time, so work lost to idle threads shows.
//!
//! `STRIDE_BENCH_RUNS` scales the cheap study and `STRIDE_BENCH_CROSSINGS` the crossings study
//! down (e.g. 100000) on a slow machine.

mod support;

use std::path::{Path, PathBuf};

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// What one `stride run` took.
struct Ran {
    wall_s: f64,
    peak_rss_mb: f64,
    /// The process's CPU time (user and system, all threads), s; NaN where not recorded.
    cpu_s: f64,
    runs: u64,
    /// Bytes written under the dataset folder.
    bytes: u64,
    /// The manifest's stage seconds, in its order.
    stages: Vec<(String, f64)>,
}

fn folder_bytes(dir: &Path) -> u64 {
    std::fs::read_dir(dir).map_or(0, |entries| {
        entries
            .flatten()
            .map(|e| match e.metadata() {
                Ok(m) if m.is_dir() => folder_bytes(&e.path()),
                Ok(m) => m.len(),
                Err(_) => 0,
            })
            .sum()
    })
}

/// The stages as a Markdown table of seconds, shares and µs per run.
fn stage_table(title: &str, ran: &Ran) -> String {
    let total: f64 = ran.stages.iter().map(|(_, s)| s).sum();
    let mut out = format!(
        "\n### {title}: time by stage\n\n| stage | s | share | µs per run |\n|---|---|---|---|\n"
    );
    for (name, s) in &ran.stages {
        out += &format!(
            "| {name} | {s:.2} | {:.1} % | {:.2} |\n",
            100.0 * s / total,
            1e6 * s / ran.runs as f64
        );
    }
    out
}

fn run(study: &Path, out: &Path, threads: u32) -> Ran {
    let support::Finished {
        wall_s: elapsed_s,
        dir,
        manifest: m,
    } = support::stride_run(study, out, threads);
    const STAGES: [&str; 7] = [
        "load", "build", "solve", "metrics", "rows", "write", "summary",
    ];
    Ran {
        wall_s: elapsed_s,
        peak_rss_mb: m["peak_rss_mb"].as_f64().unwrap_or(f64::NAN),
        cpu_s: m["cpu_time_s"].as_f64().unwrap_or(f64::NAN),
        runs: m["runs"].as_u64().unwrap(),
        bytes: folder_bytes(&dir),
        stages: STAGES
            .iter()
            .map(|n| (n.to_string(), m["stage_seconds"][n].as_f64().unwrap_or(0.0)))
            .collect(),
    }
}

/// Aberfeldy (Table 18's mode, the shape of Eq. 41) with one SMD walker of random step
/// frequency and mass: `samples` crossings, with or without a `solver:` block.
fn aberfeldy(samples: u64, solver: &str) -> String {
    format!(
        "study: crossings\nseed: 1\n{solver}structures:\n  aberfeldy:\n    length: 63.0\n    modes:\n      - {{ mass: 2547, frequency: 1.59, damping: 0.0084, shape: {{ expr: \"0.11867 - 1845.64/(4*pi*(x-31.881)^2 + 513.413*pi)\" }} }}\n    points: {{ midspan: 31.5 }}\ncohorts:\n  w:\n    mass: {{ normal: {{ mean: 75, sd: 10 }} }}\n    step_frequency: {{ uniform: [1.5, 1.65] }}\n    step_length: 0.9\n    model: {{ smd: {{ parameters: silva-pimentel-2011 }} }}\n    dlf: [0.27]\nscenarios:\n  - {{ name: s, structure: aberfeldy, pedestrians: [{{ cohort: w }}] }}\nmonte_carlo: {{ samples: {samples} }}\n"
    )
}

fn main() {
    let dir = std::env::temp_dir().join(format!("stride-bench-runner-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let runs: u64 = std::env::var("STRIDE_BENCH_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1_000_000);
    let samples = runs / 1000;
    let cheap = write(
        &dir,
        "cheap.yaml",
        &format!(
            "study: cheap\nseed: 1\nsolver: {{ dt: 0.005 }}\nstructures:\n  b:\n    length: 2.0\n    modes:\n      - {{ mass: 5000, frequency: 2.0, damping: {{ linspace: [0.005, 0.02, 1000] }}, shape: {{ sine: {{ length: 2 }} }} }}\n    points: {{ mid: 1.0 }}\ncohorts:\n  w:\n    mass: {{ normal: {{ mean: 75, sd: 10 }} }}\n    step_frequency: {{ normal: {{ mean: 1.87, sd: 0.186 }} }}\n    step_length: 0.7\n    model: {{ moving_force: {{}} }}\n    dlf: [0.4]\nscenarios:\n  - {{ name: s, structure: b, pedestrians: [{{ cohort: w }}] }}\nmonte_carlo: {{ samples: {samples} }}\n"
        ),
    );
    let cheap_run = run(&cheap, &dir.join("out-cheap"), 2);
    let (wall, rss, n) = (cheap_run.wall_s, cheap_run.peak_rss_mb, cheap_run.runs);
    let solver_bound = write(
        &dir,
        "bound.yaml",
        &aberfeldy(600, "solver: { dt: 0.001 }\n"),
    );
    // Best of three, alternating thread counts: the shortest time is the least disturbed by
    // other load on a shared machine.
    // The CPU time of each best run shows whether two threads cost more work than one.
    let (mut t1, mut t2, mut c1, mut c2, mut m) = (f64::INFINITY, f64::INFINITY, 0.0, 0.0, 0);
    for _ in 0..3 {
        let a = run(&solver_bound, &dir.join("out-1"), 1);
        let b = run(&solver_bound, &dir.join("out-2"), 2);
        if a.wall_s < t1 {
            (t1, c1) = (a.wall_s, a.cpu_s);
        }
        if b.wall_s < t2 {
            (t2, c2) = (b.wall_s, b.cpu_s);
        }
        m = a.runs;
    }
    let crossings: u64 = std::env::var("STRIDE_BENCH_CROSSINGS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1_000_000);
    let million = write(&dir, "million.yaml", &aberfeldy(crossings, ""));
    let cores = std::thread::available_parallelism().map_or(1, |p| p.get()) as u32;
    let big = run(&million, &dir.join("out-million"), cores);
    let report = format!(
        "# stride runner benchmark\n\n\
         | measure | value |\n|---|---|\n\
         | cheap study runs | {n} |\n\
         | wall time, 2 threads (whole `stride run`: load, solve, write, summary) | {wall:.1} s |\n\
         | throughput | {:.0} runs/s |\n\
         | peak RSS of `stride run` | {rss:.0} MB (target < 300 MB) |\n\
         | solver-bound study (Aberfeldy SMD crossings) | {m} runs |\n\
         | 1 thread (best of 3) | {t1:.2} s ({c1:.2} s CPU) |\n\
         | 2 threads (best of 3) | {t2:.2} s ({c2:.2} s CPU) |\n\
         | speed-up | {:.2}× (target ≥ 1.8×) |\n\
         | Aberfeldy SMD crossings, default solver settings | {} runs |\n\
         | wall time, all cores (whole `stride run`) | {:.1} s (target < 60 s for 10⁶) |\n\
         | CPU time, and its share of wall × cores | {:.1} s, {:.0} % |\n\
         | throughput | {:.0} runs/s |\n\
         | peak RSS | {:.0} MB |\n\
         | written | {:.1} MB |\n\
         | machine cores | {cores} |\n{}{}",
        n as f64 / wall,
        t1 / t2,
        big.runs,
        big.wall_s,
        big.cpu_s,
        100.0 * big.cpu_s / (big.wall_s * f64::from(cores)),
        big.runs as f64 / big.wall_s,
        big.peak_rss_mb,
        big.bytes as f64 / 1e6,
        stage_table("cheap study", &cheap_run),
        stage_table("crossings study", &big),
    );
    print!("{report}");
    let target = Path::new(env!("CARGO_MANIFEST_DIR")).join("target");
    let _ = std::fs::create_dir_all(&target);
    let _ = std::fs::write(target.join("stride-bench-runner.md"), &report);
    let _ = std::fs::remove_dir_all(&dir);
}

//! Runner benchmarks, run with `cargo bench --bench runner`; writes a report to
//! `target/stride-bench-runner.md`:
//! - scale: a 1 000 000-run study of a cheap model (MF on a short one-mode bridge): runs/s and
//!   the peak resident memory of `stride run` (target < 300 MB);
//! - parallel speed-up: a solver-bound study (600 Aberfeldy SMD crossings) with 1 and 2
//!   threads, alternated three times in the same session, best of each (target ≥ 1.8×).
//!
//! `STRIDE_BENCH_RUNS` scales the first study down (e.g. 100000) on a slow machine.

use std::path::{Path, PathBuf};
use std::process::Command;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn run(study: &Path, out: &Path, threads: u32) -> (f64, f64, u64) {
    let _ = std::fs::remove_dir_all(out);
    let start = std::time::Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_stride"))
        .args([
            "run",
            study.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--threads",
            &threads.to_string(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let elapsed_s = start.elapsed().as_secs_f64();
    let dir = std::fs::read_dir(out)
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    (
        elapsed_s,
        m["peak_rss_mb"].as_f64().unwrap_or(f64::NAN),
        m["runs"].as_u64().unwrap(),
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
    let (wall, rss, n) = run(&cheap, &dir.join("out-cheap"), 2);
    let solver_bound = write(
        &dir,
        "bound.yaml",
        "study: bound\nseed: 1\nsolver: { dt: 0.001 }\nstructures:\n  aberfeldy:\n    length: 63.0\n    modes:\n      - { mass: 2547, frequency: 1.59, damping: 0.0084, shape: { expr: \"0.11867 - 1845.64/(4*pi*(x-31.881)^2 + 513.413*pi)\" } }\n    points: { midspan: 31.5 }\ncohorts:\n  w:\n    mass: 80\n    step_frequency: { uniform: [1.5, 1.65] }\n    step_length: 0.9\n    model: { smd: { parameters: silva-pimentel-2011 } }\n    dlf: [0.27]\nscenarios:\n  - { name: s, structure: aberfeldy, pedestrians: [{ cohort: w }] }\nmonte_carlo: { samples: 600 }\n",
    );
    // Best of three, alternating thread counts: the shortest time is the least disturbed by
    // other load on a shared machine.
    let (mut t1, mut t2, mut m) = (f64::INFINITY, f64::INFINITY, 0);
    for _ in 0..3 {
        let (a, _, runs) = run(&solver_bound, &dir.join("out-1"), 1);
        let (b, _, _) = run(&solver_bound, &dir.join("out-2"), 2);
        (t1, t2, m) = (t1.min(a), t2.min(b), runs);
    }
    let report = format!(
        "# stride runner benchmark\n\n\
         | measure | value |\n|---|---|\n\
         | cheap study runs | {n} |\n\
         | wall time, 2 threads (whole `stride run`: load, solve, write, summary) | {wall:.1} s |\n\
         | throughput | {:.0} runs/s |\n\
         | peak RSS of `stride run` | {rss:.0} MB (target < 300 MB) |\n\
         | solver-bound study (Aberfeldy SMD crossings) | {m} runs |\n\
         | 1 thread (best of 3) | {t1:.2} s |\n\
         | 2 threads (best of 3) | {t2:.2} s |\n\
         | speed-up | {:.2}× (target ≥ 1.8×) |\n\
         | machine cores | {} |\n",
        n as f64 / wall,
        t1 / t2,
        std::thread::available_parallelism().map_or(0, |p| p.get()),
    );
    print!("{report}");
    let target = Path::new(env!("CARGO_MANIFEST_DIR")).join("target");
    let _ = std::fs::create_dir_all(&target);
    let _ = std::fs::write(target.join("stride-bench-runner.md"), &report);
    let _ = std::fs::remove_dir_all(&dir);
}

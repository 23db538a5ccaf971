//! The runner at scale: determinism across thread and shard counts, stable random
//! streams, resume after a kill at random moments, Monte Carlo sanity.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;
use stride::output::{Table, read_dataset, read_parquet};
use stride::study::Study;
use stride::study::param::Pick;

/// A cheap Monte Carlo study: MF and SMD pedestrians with random mass and step frequency on
/// a short two-mode bridge, a grid over the damping ratio.
pub(crate) fn study_text(dampings: &str, samples: u32) -> String {
    format!(
        r#"study: mc
seed: 7
solver: {{ dt: 0.002 }}
structures:
  bridge:
    length: 6.0
    modes:
      - {{ mass: 8000, frequency: 2.0, damping: {{ grid: [{dampings}] }}, shape: {{ sine: {{ length: 6 }} }} }}
      - {{ mass: 8000, frequency: 6.5, damping: 0.01, shape: {{ sine: {{ length: 6, half_waves: 2 }} }} }}
    points: {{ mid: 3.0, quarter: 1.5 }}
cohorts:
  mf:
    mass: {{ normal: {{ mean: 75, sd: 10 }} }}
    step_frequency: {{ normal: {{ mean: 1.87, sd: 0.186 }} }}
    step_length: 0.7
    model: {{ moving_force: {{}} }}
    dlf: young-2001
  smd:
    mass: {{ uniform: [55, 95] }}
    step_frequency: {{ truncated_normal: {{ mean: 1.87, sd: 0.186, min: 1.5, max: 2.3 }} }}
    step_length: 0.7
    model: {{ smd: {{ parameters: silva-pimentel-2011 }} }}
    dlf: [0.3]
scenarios:
  - {{ name: mf, structure: bridge, pedestrians: [{{ cohort: mf }}] }}
  - {{ name: smd, structure: bridge, pedestrians: [{{ cohort: smd }}] }}
monte_carlo: {{ samples: {samples} }}
"#
    )
}

pub(crate) fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("stride-runner-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

pub(crate) fn write_study(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("mc.yaml");
    std::fs::write(&p, text).unwrap();
    p
}

pub(crate) fn stride(args: &[&str], chunk: u64) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_stride"))
        .args(args)
        .env("STRIDE_CHUNK_RUNS", chunk.to_string())
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .output()
        .unwrap()
}

pub(crate) fn run_ok(args: &[&str], chunk: u64) {
    let o = stride(args, chunk);
    assert!(
        o.status.success(),
        "stride {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A command's stdout and stderr, as one text.
pub(crate) fn text(o: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// A path as the command line's text.
pub(crate) fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

pub(crate) fn rows(t: &Table) -> Vec<String> {
    (0..t.len()).map(|r| format!("{:?}", t.row(r))).collect()
}

pub(crate) fn outputs(out: &Path) -> (Vec<String>, Vec<String>, Vec<String>) {
    let dir = out.join("mc");
    (
        rows(&read_dataset(&dir.join("runs")).unwrap()),
        rows(&read_dataset(&dir.join("pedestrians")).unwrap()),
        rows(&read_parquet(&dir.join("summary.parquet")).unwrap()),
    )
}

#[test]
fn threads_and_shards_give_identical_rows() {
    let dir = tmp("det");
    let study = write_study(&dir, &study_text("0.005, 0.01", 12));
    let s = study.to_str().unwrap();
    let one = dir.join("one");
    let two = dir.join("two");
    let sharded = dir.join("sharded");
    run_ok(
        &["run", s, "-o", one.to_str().unwrap(), "--threads", "1"],
        10,
    );
    run_ok(
        &["run", s, "-o", two.to_str().unwrap(), "--threads", "2"],
        7,
    );
    for i in 0..4 {
        let shard = format!("{i}/4");
        run_ok(
            &[
                "run",
                s,
                "-o",
                sharded.to_str().unwrap(),
                "--shard",
                &shard,
                "--threads",
                "1",
            ],
            5,
        );
    }
    run_ok(&["merge", sharded.join("mc").to_str().unwrap()], 5);
    let a = outputs(&one);
    assert_eq!(a.0.len(), 48, "2 scenarios × 2 dampings × 12 samples");
    assert!(a.2.len() >= 4, "summary has a row per group and metric");
    assert_eq!(a, outputs(&two), "1 vs 2 threads");
    assert_eq!(a, outputs(&sharded), "unsharded vs 4 shards + merge");

    // The manifest sums the solver's counters over every run, whoever solved them: the same
    // for 1 and 2 threads and for shards merged by another process. Each MF/SMD crossing of
    // the 6 m bridge takes ceil((6 m / v) / dt) steps of the default scheme (no tail).
    let counters = |out: &Path| {
        let text = std::fs::read_to_string(out.join("mc/manifest.json")).unwrap();
        let m: serde_json::Value = serde_json::from_str(&text).unwrap();
        m["counters"].clone()
    };
    let c = counters(&one);
    assert_eq!(c, counters(&two), "counters, 1 vs 2 threads");
    assert_eq!(
        c,
        counters(&sharded),
        "counters, unsharded vs shards + merge"
    );
    let peds = read_dataset(&one.join("mc/pedestrians")).unwrap();
    let expected: u64 = peds
        .column("v")
        .unwrap()
        .iter()
        .map(|v| {
            let v = v.as_ref().and_then(|v| v.as_f64()).unwrap();
            (6.0 / v / 0.002 - 1e-9).ceil() as u64
        })
        .sum();
    assert_eq!(c["steps"], expected, "steps against the crossing times");
    assert_eq!(
        c["exact_steps"], expected,
        "every step is exact_quadratic (the default)"
    );
    assert_eq!(c["gait_events"], 0, "no bipedal walker");
}

#[test]
fn adding_a_grid_value_keeps_existing_draws() {
    let dir = tmp("stable");
    let small = Study::from_text(&dir.join("a.yaml"), study_text("0.005, 0.01", 5)).unwrap();
    let large =
        Study::from_text(&dir.join("b.yaml"), study_text("0.005, 0.0075, 0.01", 5)).unwrap();
    let draws = |s: &Study| -> std::collections::BTreeMap<u64, Vec<String>> {
        (0..s.run_count())
            .map(|i| {
                let p = s.plan(i);
                (
                    p.id,
                    s.inputs(&p)
                        .into_iter()
                        .map(|(k, c)| format!("{}={c}", s.slots[k].path))
                        .collect(),
                )
            })
            .collect()
    };
    let (a, b) = (draws(&small), draws(&large));
    assert_eq!(b.len(), 30);
    for (id, inputs) in &a {
        assert_eq!(
            b.get(id),
            Some(inputs),
            "run {id:016x} changed when a grid value was added"
        );
    }
}

/// Mean and sd of a normal input over 10 000 draws within 3 standard errors.
#[test]
fn monte_carlo_normal_draws() {
    let dir = tmp("mcs");
    let s = Study::from_text(&dir.join("a.yaml"), study_text("0.01", 10_000)).unwrap();
    let slot = s
        .slots
        .iter()
        .position(|x| x.path == "cohorts.mf.step_frequency")
        .unwrap();
    let xs: Vec<f64> = (0..10_000)
        .map(|i| match s.plan(i).picks[slot] {
            Pick::Num(x) => x,
            p => panic!("{p:?}"),
        })
        .collect();
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let sd = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let (mu, sigma) = (1.87, 0.186);
    assert!((mean - mu).abs() < 3.0 * sigma / n.sqrt(), "mean {mean}");
    // SE of the sample sd ≈ σ / sqrt(2(n−1)).
    assert!(
        (sd - sigma).abs() < 3.0 * sigma / (2.0 * (n - 1.0)).sqrt(),
        "sd {sd}"
    );
}

/// Kill `stride run` at random moments, then `--resume`: every run exactly once, and the
/// same rows as an uninterrupted run.
#[test]
fn resume_after_kill_at_random_points() {
    let trials: u64 = if std::env::var("CI").is_ok() { 8 } else { 20 };
    let dir = tmp("resume");
    let study = write_study(&dir, &study_text("0.005, 0.01", 40));
    let s = study.to_str().unwrap();
    let reference = dir.join("reference");
    let t0 = std::time::Instant::now();
    run_ok(
        &[
            "run",
            s,
            "-o",
            reference.to_str().unwrap(),
            "--threads",
            "2",
        ],
        8,
    );
    let full = t0.elapsed().as_secs_f64();
    let expected = outputs(&reference);
    let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
    let mut interrupted = 0;
    for trial in 0..trials {
        let out = dir.join(format!("t{trial}"));
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        let frac = (seed % 1000) as f64 / 1000.0;
        let mut child = Command::new(env!("CARGO_BIN_EXE_stride"))
            .args(["run", s, "-o", out.to_str().unwrap(), "--threads", "2"])
            .env("STRIDE_CHUNK_RUNS", "8")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_secs_f64(full * frac));
        let _ = child.kill();
        let _ = child.wait();
        interrupted += u64::from(!out.join("mc").join("manifest.json").exists());
        run_ok(
            &[
                "run",
                s,
                "-o",
                out.to_str().unwrap(),
                "--resume",
                "--threads",
                "2",
            ],
            8,
        );
        assert_eq!(
            outputs(&out),
            expected,
            "trial {trial} killed at {:.0} % of the run",
            frac * 100.0
        );
    }
    assert!(
        interrupted * 2 >= trials,
        "only {interrupted} of {trials} kills interrupted the run ({full:.3} s)"
    );
}

#[test]
fn resume_refuses_a_changed_study() {
    let dir = tmp("changed");
    let study = write_study(&dir, &study_text("0.005, 0.01", 4));
    let s = study.to_str().unwrap();
    let out = dir.join("out");
    run_ok(&["run", s, "-o", out.to_str().unwrap()], 4);
    write_study(&dir, &study_text("0.005, 0.02", 4));
    let o = stride(&["run", s, "-o", out.to_str().unwrap(), "--resume"], 4);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("A folder holds one study version"), "{err}");
}

/// Copy a folder tree (a dataset with its `.stride/` records).
pub(crate) fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}

/// The part files of every table of a dataset, relative to its folder, in name order.
pub(crate) fn part_paths(dataset: &Path) -> Vec<String> {
    let mut parts = Vec::new();
    for t in ["runs", "pedestrians", "series"] {
        let Ok(entries) = std::fs::read_dir(dataset.join(t)) else {
            continue;
        };
        for e in entries {
            let name = e.unwrap().file_name().into_string().unwrap();
            if name.ends_with(".parquet") {
                parts.push(format!("{t}/{name}"));
            }
        }
    }
    parts.sort();
    parts
}

/// Every row of `runs/`, `pedestrians/`, `series/` and `summary.parquet`.
fn all_outputs(out: &Path) -> [Vec<String>; 4] {
    let (runs, peds, summary) = outputs(out);
    [
        runs,
        peds,
        rows(&read_dataset(&out.join("mc").join("series")).unwrap()),
        summary,
    ]
}

/// Random (seeded) byte flips, truncations and deletions of kept parts of all three tables,
/// and truncations and deletions of their commit records:
/// `stride merge` refuses the damaged folder naming a damaged file, and `--resume` gives
/// exactly the rows of an undamaged run (every value of every table and the summary).
#[test]
fn resume_after_random_damage_to_kept_parts() {
    let trials: u64 = if std::env::var("CI").is_ok() { 6 } else { 12 };
    let dir = tmp("damage");
    let study = write_study(&dir, &study_text("0.005, 0.01", 3));
    let s = study.to_str().unwrap();
    let reference = dir.join("reference");
    let series = ["--series", "--threads", "2"];
    run_ok(
        &[&["run", s, "-o", reference.to_str().unwrap()][..], &series].concat(),
        3,
    );
    let expected = all_outputs(&reference);
    assert_eq!(expected[0].len(), 12);
    assert!(!expected[2].is_empty(), "series rows");
    let mut parts = part_paths(&reference.join("mc"));
    assert_eq!(parts.len(), 12, "4 chunks × 3 tables: {parts:?}");
    parts.extend((0..4).map(|c| format!(".stride/chunks/part-{:012}.json", 3 * c)));
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = |n: u64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed % n
    };
    for trial in 0..trials {
        let out = dir.join(format!("t{trial}"));
        let data = out.join("mc");
        copy_dir(&reference.join("mc"), &data);
        let mut damaged = Vec::new();
        for _ in 0..=next(2) {
            let part = &parts[next(parts.len() as u64) as usize];
            let path = data.join(part);
            let Ok(mut bytes) = std::fs::read(&path) else {
                continue;
            };
            let record = part.starts_with(".stride");
            let how = match next(3) {
                0 if !record => {
                    for _ in 0..=next(4) {
                        let at = next(bytes.len() as u64) as usize;
                        bytes[at] ^= 1 << next(8);
                    }
                    std::fs::write(&path, bytes).unwrap();
                    "flipped"
                }
                1 => {
                    // A record is cut before its closing brace (not just its newline).
                    bytes.truncate(next(bytes.len() as u64 - 2) as usize);
                    std::fs::write(&path, bytes).unwrap();
                    "truncated"
                }
                _ => {
                    std::fs::remove_file(&path).unwrap();
                    "deleted"
                }
            };
            damaged.push(format!("{how} {part}"));
        }
        let o = stride(&["merge", data.to_str().unwrap()], 3);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(
            o.status.code(),
            Some(2),
            "trial {trial} {damaged:?}: merge: {err}"
        );
        assert!(
            damaged.iter().any(|d| {
                let (how, part) = d.split_once(' ').unwrap();
                // A deleted record leaves its runs missing.
                err.contains(part)
                    || how == "deleted"
                        && part.starts_with(".stride")
                        && err.contains("are missing")
            }) && err.contains("--resume"),
            "trial {trial} {damaged:?}: merge names a damaged file and --resume: {err}"
        );
        let o = stride(
            &[
                &["run", s, "-o", out.to_str().unwrap(), "--resume"][..],
                &series,
            ]
            .concat(),
            3,
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "trial {trial} {damaged:?}: {err}");
        assert!(
            err.contains("re-solving"),
            "trial {trial} {damaged:?}: a warning names the damaged part: {err}"
        );
        assert_eq!(all_outputs(&out), expected, "trial {trial}: {damaged:?}");
    }
}
